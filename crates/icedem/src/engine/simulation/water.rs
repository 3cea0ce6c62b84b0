//! Stage `water`: gravity, buoyancy, drag, added mass and waves on one particle (SPEC §2.3),
//! by the pure law of [`crate::physics::water`].

use super::Simulation;
use crate::physics::water::{Floater, WaterLoad};
use glam::DVec3;

impl Simulation {
    /// The water load on particle `i` at position `x` [m], velocity `v` [m/s] and angular
    /// velocity `w` [rad/s], at time `time` [s].
    #[inline]
    pub(super) fn water_on(&self, i: usize, x: DVec3, v: DVec3, w: DVec3, time: f64) -> WaterLoad {
        let floater = Floater {
            position: x,
            radius: self.radius[i],
            volume: self.volume[i],
            height: self.height[i],
            mass: self.mass[i],
        };
        self.water.load(&floater, v, w, time)
    }
}
