//! Stage `incidence`: for each particle, the slots of its pairs (contacts or bonds), so pass 2
//! sums each particle's loads in a fixed order without atomics (DESIGN.md "Deterministic
//! forces without atomics").

use crate::physics::contact::PairLoad;
use glam::DVec3;

/// Incidence lists: for particle i, `entries[offsets[i]..offsets[i+1]]` are the slots of its
/// pairs, each `slot << 1 | (1 if i is the pair's second particle)`, ascending.
#[derive(Debug, Clone, Default)]
pub(super) struct Incidence {
    pub(super) offsets: Vec<u32>,
    pub(super) entries: Vec<u32>,
}

impl Incidence {
    pub(super) fn new(n: usize, pairs: &[[u32; 2]]) -> Self {
        let mut offsets = vec![0u32; n + 1];
        for p in pairs {
            offsets[p[0] as usize + 1] += 1;
            offsets[p[1] as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![0u32; 2 * pairs.len()];
        for (s, p) in pairs.iter().enumerate() {
            for (side, &i) in p.iter().enumerate() {
                entries[fill[i as usize] as usize] = (s as u32) << 1 | side as u32;
                fill[i as usize] += 1;
            }
        }
        Incidence { offsets, entries }
    }

    #[inline]
    pub(super) fn of(&self, i: usize) -> &[u32] {
        &self.entries[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
}

/// The incidence lists of `pairs` over `n` particles as (offsets, entries): for particle i,
/// `entries[offsets[i]..offsets[i + 1]]` are `slot << 1 | side`, ascending (the GPU backend
/// uploads the bond lists in this form).
pub fn incidence_lists(n: usize, pairs: &[[u32; 2]]) -> (Vec<u32>, Vec<u32>) {
    let inc = Incidence::new(n, pairs);
    (inc.offsets, inc.entries)
}

/// Adds the loads of particle i's slots to its force and torque, in slot order.
#[inline]
pub(super) fn sum_slots(
    inc: &Incidence,
    loads: &[PairLoad],
    i: usize,
    f: &mut DVec3,
    t: &mut DVec3,
) {
    for &e in inc.of(i) {
        let l = &loads[(e >> 1) as usize];
        if e & 1 == 0 {
            *f += l.force_a;
            *t += l.torque_a;
        } else {
            *f -= l.force_a;
            *t += l.torque_b;
        }
    }
}
