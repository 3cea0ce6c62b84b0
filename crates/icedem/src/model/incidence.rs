//! Incidence lists: for each particle, the slots of its pairs (contacts or bonds) in a fixed
//! order, so that both backends sum each particle's loads without atomics (DESIGN.md
//! "Deterministic forces without atomics").

/// Incidence lists: for particle i, `entries[offsets[i]..offsets[i+1]]` are the slots of its
/// pairs, each `slot << 1 | (1 if i is the pair's second particle)`, ascending.
#[derive(Debug, Clone, Default)]
pub struct Incidence {
    /// Where each particle's entries start (n + 1 values) [-].
    pub offsets: Vec<u32>,
    /// `slot << 1 | side` of every pair of every particle [-].
    pub entries: Vec<u32>,
}

impl Incidence {
    /// The incidence lists of `pairs` over `n` particles.
    pub fn new(n: usize, pairs: &[[u32; 2]]) -> Self {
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

    /// Particle i's entries.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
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
