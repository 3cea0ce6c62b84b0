//! Stage `structure`: sphere–mesh contacts (SPEC §2.4) with their tangential history in
//! fixed-capacity slots per particle (so a GPU holds them in buffers), the panel each contact
//! belongs to, and the structure's motion in answer to the ice load.

use super::{Simulation, StepProbe};
use crate::model::mesh_grid::{sphere_mesh_contacts, MeshContact};
use crate::model::StructureMotion;
use crate::physics::crushing::crushed_volume;
use crate::physics::wall_contact::{wall_contacts, WallHistory, WallPose, WallSphere, WallTouch};
use glam::{DVec2, DVec3};

pub(crate) use crate::model::state::WALL_SLOTS;
/// An empty history slot.
pub(super) use crate::physics::wall_contact::NO_FEATURE;

/// What the structure contacts of a chunk of particles add up to.
pub(super) struct StructureSum {
    /// Ice force on the structure [N].
    pub force: DVec3,
    /// Its moment about the structure reference point [N·m].
    pub moment: DVec3,
    /// Contacts [-].
    pub contacts: u32,
    /// Force on each panel [N] (empty without panels).
    pub panels: Vec<DVec3>,
    /// Force on the structure outside every panel [N].
    pub uncovered: DVec3,
    /// Force on each part [N].
    pub parts: Vec<DVec3>,
    /// Contacts that found no free history slot [-].
    pub overflows: u64,
    /// Ice force carried by contacts held at the crushing limit [N].
    pub crushing_force: DVec3,
    /// Contacts held at the crushing limit [-].
    pub crushing_contacts: u32,
    /// Horizontal bounds (x, y) of the points of those contacts [m] (the width in contact of
    /// the pressure–area law); empty while `lo` > `hi`.
    pub crushing_lo: DVec2,
    pub crushing_hi: DVec2,
    /// Particles that lost volume to crushing, with the volume [m³] and whether the wall
    /// reached the centre, ascending.
    pub crushed: Vec<(u32, f64, bool)>,
}

impl StructureSum {
    pub(super) fn new(n_panels: usize, n_parts: usize) -> Self {
        StructureSum {
            force: DVec3::ZERO,
            moment: DVec3::ZERO,
            contacts: 0,
            panels: vec![DVec3::ZERO; n_panels],
            uncovered: DVec3::ZERO,
            parts: vec![DVec3::ZERO; n_parts],
            overflows: 0,
            crushing_force: DVec3::ZERO,
            crushing_contacts: 0,
            crushing_lo: DVec2::splat(f64::INFINITY),
            crushing_hi: DVec2::splat(f64::NEG_INFINITY),
            crushed: Vec::new(),
        }
    }
}

/// The structure's displacement and velocity during a step, and its moment reference.
#[derive(Clone, Copy)]
pub(super) struct StructurePose {
    /// Displacement u_s [m]; contacts are found in the mesh's own frame (it only translates).
    pub displacement: DVec3,
    /// Velocity v_s [m/s].
    pub velocity: DVec3,
    /// Reference point of the moments [m].
    pub reference: DVec3,
}

impl Simulation {
    /// The pose of the structure over the coming step.
    pub(super) fn structure_pose(&self) -> StructurePose {
        StructurePose {
            displacement: self.structure_displacement,
            velocity: self.structure_velocity,
            reference: self.structure_reference + self.structure_displacement,
        }
    }

    /// The first vertex of a mesh feature (face, edge or vertex id).
    fn vertex_of_feature(&self, feature: u32) -> u32 {
        let (t, e) = (
            self.mesh.triangles.len() as u32,
            self.mesh.edges.len() as u32,
        );
        if feature < t {
            self.mesh.triangles[feature as usize][0]
        } else if feature < t + e {
            self.mesh.edges[(feature - t) as usize][0]
        } else {
            feature - t - e
        }
    }

    /// The leg a mesh feature (face, edge or vertex id) belongs to.
    pub(super) fn leg_of_feature(&self, feature: u32) -> u32 {
        let vertex = self.vertex_of_feature(feature);
        self.leg_of_vertex
            .get(vertex as usize)
            .copied()
            .unwrap_or(0)
    }

    /// The part a mesh feature belongs to.
    fn part_of_feature(&self, feature: u32) -> usize {
        let vertex = self.vertex_of_feature(feature);
        self.part_of_vertex
            .get(vertex as usize)
            .map_or(0, |&p| p as usize)
    }

    /// The structure contacts of particle `i` at `x` [m] with velocity `v` [m/s] and angular
    /// velocity `w` [rad/s]: their forces are added to `f` and torques to `t`, the reactions
    /// to `sum`; `slots` and `springs` are the particle's history (features and tangential
    /// springs), updated for the next step.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn structure_contacts(
        &self,
        i: usize,
        (x, v, w): (DVec3, DVec3, DVec3),
        pose: &StructurePose,
        slots: &mut [u32],
        springs: &mut [DVec3],
        found: &mut Vec<MeshContact>,
        (f, t): (&mut DVec3, &mut DVec3),
        sum: &mut StructureSum,
    ) {
        let (r, m) = (self.radius[i], self.mass[i]);
        let u_s = pose.displacement;
        sphere_mesh_contacts(&self.mesh, &self.grid, x - u_s, r, found);
        if found.is_empty() && slots[0] == NO_FEATURE {
            return;
        }
        let params = self.contact.wall(r, m);
        let pc = self.crushing.is_some().then_some(self.crushing_pressure);
        let mut lost = 0.0;
        let mut through = false;
        let touches = found.iter().map(|mc| WallTouch {
            feature: mc.feature,
            point: mc.point,
            normal: mc.normal,
            overlap: mc.overlap,
        });
        let sphere = WallSphere { x, v, w, radius: r };
        let wall = WallPose {
            displacement: pose.displacement,
            velocity: pose.velocity,
        };
        let history: WallHistory<WALL_SLOTS> = wall_contacts(
            &params,
            sphere,
            wall,
            touches,
            pc,
            self.dt,
            (&*slots, &*springs),
            |touch, load| {
                let fc = load.force;
                if load.capped {
                    // A held contact crushes away the volume pressed into the wall (SPEC §2.4b).
                    lost += crushed_volume(load.area, load.v_rel.dot(-touch.normal), self.dt);
                    through |= touch.overlap >= r;
                    sum.crushing_force -= fc;
                    sum.crushing_contacts += 1;
                    let q = load.point.truncate();
                    sum.crushing_lo = sum.crushing_lo.min(q);
                    sum.crushing_hi = sum.crushing_hi.max(q);
                }
                *f += fc;
                *t += load.torque;
                sum.force -= fc;
                sum.moment += (load.point - pose.reference).cross(-fc);
                // The rolling torque on the particle, and its reaction on the structure.
                if let Some(roll) = load.roll {
                    *t += roll;
                    sum.moment -= roll;
                }
                sum.contacts += 1;
                if let Some(part) = sum.parts.get_mut(self.part_of_feature(touch.feature)) {
                    *part -= fc;
                }
                // Credit the contact to the panel holding its contact point.
                match &self.panels {
                    Some(layout) => {
                        let leg = self.leg_of_feature(touch.feature);
                        match layout.panel_of(leg, touch.point) {
                            Some(p) => sum.panels[p as usize] -= fc,
                            None => sum.uncovered -= fc,
                        }
                    }
                    None => sum.uncovered -= fc,
                }
            },
        );
        sum.overflows += history.overflows;
        slots.copy_from_slice(&history.slots);
        springs.copy_from_slice(&history.springs);
        if lost > 0.0 || through {
            sum.crushed.push((i as u32, lost, through));
        }
    }

    /// Applies the volume each particle lost to crushing this step (SPEC §2.4b): its radius,
    /// mass, inertia and represented volume follow, and below the removal fraction, or once
    /// a held contact reaches its centre, it is removed (held still, radius 0, its bonds to break in mode `crushing`). Then the
    /// crushing pressure of the next step: with a pressure–area law, from the nominal area
    /// h × the width in contact across the step's load. Serial, in particle order.
    pub(super) fn apply_crushing(&mut self, sums: &[&StructureSum], force: DVec3) {
        let Some(k) = self.crushing else {
            return;
        };
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for s in sums {
            lo = lo.min(s.crushing_lo);
            hi = hi.max(s.crushing_hi);
            for &(i, lost, through) in &s.crushed {
                self.crush_particle(i as usize, lost, through, k.law.removal_fraction);
            }
        }
        if k.law.exponent != 0.0 {
            let extent = (hi - lo).max(DVec2::ZERO);
            let h = force.truncate();
            let width = if h.length() > 0.0 {
                let u = h.normalize();
                u.x.abs() * extent.y + u.y.abs() * extent.x
            } else {
                extent.x.max(extent.y)
            };
            self.crushing_pressure = k
                .law
                .pressure(k.thickness * width.max(self.crushing_min_width));
        }
    }

    /// Particle `i` loses `lost` [m³] of its sphere volume; `through`: a held contact reached
    /// its centre, and it is removed whatever is left (the wall has crushed its way through
    /// half of it, and what is left cannot be held at the wall: it would be pushed through).
    fn crush_particle(&mut self, i: usize, lost: f64, through: bool, removal_fraction: f64) {
        let r = self.radius[i];
        let s = crate::physics::crushing::shrink(r, self.remaining[i], lost, removal_fraction);
        let v = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        self.crushed_volume += lost.min(v);
        if s.removed || through {
            self.removed_volume += (v - lost).max(0.0);
            self.removed_particles += 1;
            self.remaining[i] = 0.0;
            self.radius[i] = 0.0;
            self.flags[i] |= super::REMOVED;
            self.set_fixed(i, true);
            let slots = i * WALL_SLOTS..(i + 1) * WALL_SLOTS;
            self.wall_slot[slots.clone()].fill(NO_FEATURE);
            self.wall_spring[slots].fill(DVec3::ZERO);
            // Its bonds break in the next bond pass; its pairs drop out at the next build.
            self.rebuild = true;
        } else {
            self.remaining[i] = s.remaining;
            self.radius[i] = s.radius;
            self.mass[i] *= s.scale;
            self.volume[i] *= s.scale;
            let ratio = s.radius / r;
            self.inertia[i] *= s.scale * ratio * ratio;
        }
    }

    /// The structure answers the ice load `probe.force` of this step: springs, towing or
    /// nothing.
    pub(super) fn move_structure(&mut self, probe: &StepProbe) {
        let dt = self.dt;
        match &self.motion {
            StructureMotion::Fixed => {}
            StructureMotion::Springs(osc) => {
                osc.step(&mut self.structure_state, probe.force, dt);
                self.structure_displacement = self.structure_state.displacement;
                self.structure_velocity = self.structure_state.velocity;
            }
            StructureMotion::Towed(v) => {
                self.structure_displacement += *v * dt;
                self.structure_velocity = *v;
                self.structure_state.displacement = self.structure_displacement;
                self.structure_state.velocity = *v;
            }
        }
    }
}
