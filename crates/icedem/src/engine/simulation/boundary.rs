//! Stage `boundary`: the far-edge anchors' springs and dashpots (horizontal only: the far
//! field floats freely), and the external loads virtual tests put on particles.

use super::{Simulation, LOADED};
use glam::DVec3;

impl Simulation {
    /// Force of the far-edge anchor on particle `i` at `x` [m] moving at `v` [m/s] [N];
    /// `None` for a particle without one.
    #[inline]
    pub(super) fn anchor_force(&self, i: usize, x: DVec3, v: DVec3, time: f64) -> Option<DVec3> {
        let a = self.anchor_of[i];
        if a == u32::MAX {
            return None;
        }
        let an = &self.anchors[a as usize];
        let mut d = x - an.position(time);
        let mut dv = v - an.velocity_at(time);
        d.z = 0.0;
        dv.z = 0.0;
        Some(-an.stiffness * d - an.damping * dv)
    }

    /// The external force on particle `i` [N] (tip loads, platens), if it carries one.
    #[inline]
    pub(super) fn external_force(&self, i: usize) -> Option<DVec3> {
        if self.flags[i] & LOADED == 0 {
            return None;
        }
        self.external
            .binary_search_by_key(&(i as u32), |e| e.0)
            .ok()
            .map(|e| self.external[e].1)
    }
}
