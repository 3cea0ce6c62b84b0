//! Stage `incidence`: for each particle, the slots of its pairs (contacts or bonds), so pass 2
//! sums each particle's loads in a fixed order without atomics (DESIGN.md "Deterministic
//! forces without atomics").

use crate::model::incidence::Incidence;
use crate::physics::contact::PairLoad;
use glam::DVec3;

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
