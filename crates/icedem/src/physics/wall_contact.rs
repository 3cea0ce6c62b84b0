//! The contacts of one particle with the structure in one step (SPEC §2.4, §2.4b): each
//! contact's relative velocity, its force under the particle–structure law (held at pc·A of
//! the contact patch with the crushing contact), its torque and rolling resistance, and the
//! tangential history carried in a fixed number of slots per particle, as a pure function of
//! plain data. The CPU engine's `structure` stage (`engine/simulation/structure.rs`) calls it
//! and adds the loads to its sums; the GPU backend's parity tests call it as their reference,
//! so the two cannot drift apart.

use super::contact::{contact_force_capped, rolling_torque, ContactParams};
use super::crushing::{patch_area, CrushingLaw};
use glam::DVec3;

/// An empty history slot.
pub const NO_FEATURE: u32 = u32::MAX;

/// One contact of the sphere with the structure, as the mesh query finds it (in the mesh's
/// own frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallTouch {
    /// Mesh feature (face, edge or vertex id) [-].
    pub feature: u32,
    /// Contact point on the mesh, in the mesh's frame [m].
    pub point: DVec3,
    /// Unit normal from the mesh towards the sphere centre [-].
    pub normal: DVec3,
    /// Overlap δ [m], > 0.
    pub overlap: f64,
}

/// The particle in contact: centre x [m], velocity v [m/s], angular velocity ω [rad/s] and
/// radius r [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallSphere {
    /// Centre x [m].
    pub x: DVec3,
    /// Velocity v [m/s].
    pub v: DVec3,
    /// Angular velocity ω [rad/s].
    pub w: DVec3,
    /// Radius r [m].
    pub radius: f64,
}

/// The structure over the step: its displacement u_s [m] (the mesh only translates) and its
/// velocity v_s [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPose {
    /// Displacement u_s [m].
    pub displacement: DVec3,
    /// Velocity v_s [m/s].
    pub velocity: DVec3,
}

/// What one contact does to the particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLoad {
    /// Contact point, displaced with the structure [m].
    pub point: DVec3,
    /// Velocity of the particle's surface at the point relative to the structure [m/s].
    pub v_rel: DVec3,
    /// Force on the particle fc [N] (the structure takes −fc).
    pub force: DVec3,
    /// Its torque on the particle about the centre, arm × fc [N·m].
    pub torque: DVec3,
    /// Rolling-resistance torque on the particle [N·m] (the structure takes minus it); `None`
    /// for a law without rolling resistance, so that nothing, not even a zero, is added.
    pub roll: Option<DVec3>,
    /// Whether the normal force was held at the crushing limit pc·A [-].
    pub capped: bool,
    /// Area of the contact patch A [m²] (0 without the crushing contact).
    pub area: f64,
}

/// The history a particle carries to the next step: the features of its first `N` contacts
/// and their tangential springs [m], and the contacts that found no slot [-].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallHistory<const N: usize> {
    /// Features of the slots ([`NO_FEATURE`]: empty).
    pub slots: [u32; N],
    /// Tangential springs of the slots [m].
    pub springs: [DVec3; N],
    /// Contacts beyond the `N` slots this step [-].
    pub overflows: u64,
}

/// The contacts `touches` (in the order the mesh query gives them) of `sphere` with the
/// structure at `pose`, under the particle–structure law `params` and time step `dt` [s],
/// with the crushing contact at pressure pc [Pa] where `crushing_pressure` is given: calls
/// `each` with every contact and its load, in order, and returns the history for the next
/// step. A contact whose feature held a slot (`slots`, `springs`: the history of the last
/// step) goes on from its spring; the first `N` contacts take the new slots.
#[allow(clippy::too_many_arguments)]
pub fn wall_contacts<const N: usize>(
    params: &ContactParams,
    sphere: WallSphere,
    pose: WallPose,
    touches: impl IntoIterator<Item = WallTouch>,
    crushing_pressure: Option<f64>,
    dt: f64,
    (slots, springs): (&[u32], &[DVec3]),
    mut each: impl FnMut(&WallTouch, &WallLoad),
) -> WallHistory<N> {
    let WallSphere { x, v, w, radius: r } = sphere;
    let mut next = WallHistory {
        slots: [NO_FEATURE; N],
        springs: [DVec3::ZERO; N],
        overflows: 0,
    };
    let mut used = 0;
    for touch in touches {
        let mut spring = slots
            .iter()
            .position(|&s| s == touch.feature)
            .map_or(DVec3::ZERO, |k| springs[k]);
        let point = touch.point + pose.displacement;
        let arm = point - x;
        let v_rel = v + w.cross(arm) - pose.velocity;
        // SPEC §2.4b: the normal force is held at pc·A of the contact patch. Without crushing
        // the cap is infinite and never acts (the same bits as the uncapped law).
        let (area, cap) = match crushing_pressure {
            Some(pc) => {
                let area = patch_area(r, touch.overlap);
                (area, CrushingLaw::normal_cap(pc, area))
            }
            None => (0.0, f64::INFINITY),
        };
        let (fc, capped) = contact_force_capped(
            params,
            -touch.normal,
            touch.overlap,
            v_rel,
            &mut spring,
            dt,
            cap,
        );
        // Rolling resistance against the structure (it does not rotate).
        let roll = (params.rolling > 0.0)
            .then(|| rolling_torque(params, -touch.normal, fc.dot(touch.normal), w, dt));
        let load = WallLoad {
            point,
            v_rel,
            force: fc,
            torque: arm.cross(fc),
            roll,
            capped,
            area,
        };
        each(&touch, &load);
        if used < N {
            next.slots[used] = touch.feature;
            next.springs[used] = spring;
            used += 1;
        } else {
            next.overflows += 1;
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ContactParams {
        ContactParams {
            kn: 1e6,
            cn: 10.0,
            ks: 5e5,
            cs: 0.0,
            friction: 0.3,
            rolling: 0.0,
            rolling_inertia: 0.0,
        }
    }

    fn touch(feature: u32) -> WallTouch {
        WallTouch {
            feature,
            point: DVec3::new(0.0, 0.0, -0.09),
            normal: DVec3::Z,
            overlap: 0.01,
        }
    }

    #[test]
    fn a_contact_pushes_the_sphere_off_the_wall_and_fills_a_slot() {
        let sphere = WallSphere {
            x: DVec3::ZERO,
            v: DVec3::ZERO,
            w: DVec3::ZERO,
            radius: 0.1,
        };
        let pose = WallPose {
            displacement: DVec3::ZERO,
            velocity: DVec3::ZERO,
        };
        let mut seen = Vec::new();
        let h: WallHistory<2> = wall_contacts(
            &params(),
            sphere,
            pose,
            [touch(3), touch(5), touch(7)],
            None,
            1e-4,
            (&[NO_FEATURE; 2], &[DVec3::ZERO; 2]),
            |t, l| seen.push((t.feature, *l)),
        );
        assert_eq!(seen.len(), 3);
        let l = seen[0].1;
        assert!(l.force.z > 0.0 && !l.capped && l.roll.is_none());
        assert!((l.force.z - 1e6 * 0.01).abs() < 1e-9);
        assert_eq!(h.slots, [3, 5]);
        assert_eq!(h.overflows, 1);
    }
}
