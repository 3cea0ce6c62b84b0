//! Stage `structure`: sphere–mesh contacts (SPEC §2.4) with their tangential history in
//! fixed-capacity slots per particle (so a GPU holds them in buffers), the panel each contact
//! belongs to, and the structure's motion in answer to the ice load.

use super::{Simulation, StepProbe};
use crate::build::StructureMotion;
use crate::engine::mesh_grid::{sphere_mesh_contacts, MeshContact};
use crate::physics::contact::contact_force;
use glam::DVec3;

/// Structure contacts whose tangential history a particle keeps [-]. A sphere touches a
/// face, or at a crease or corner two or three features; a contact past the slots still acts
/// but starts its tangential spring afresh each step (counted in
/// [`Simulation::wall_slot_overflows`]).
pub(crate) const WALL_SLOTS: usize = 4;
/// An empty history slot.
pub(super) const NO_FEATURE: u32 = u32::MAX;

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
        let mut next_slots = [NO_FEATURE; WALL_SLOTS];
        let mut next_springs = [DVec3::ZERO; WALL_SLOTS];
        let mut used = 0;
        for mc in found.iter() {
            let mut spring = slots
                .iter()
                .position(|&s| s == mc.feature)
                .map_or(DVec3::ZERO, |k| springs[k]);
            let point = mc.point + u_s;
            let arm = point - x;
            let v_rel = v + w.cross(arm) - pose.velocity;
            let fc = contact_force(&params, -mc.normal, mc.overlap, v_rel, &mut spring, self.dt);
            *f += fc;
            *t += arm.cross(fc);
            sum.force -= fc;
            sum.moment += (point - pose.reference).cross(-fc);
            sum.contacts += 1;
            if let Some(part) = sum.parts.get_mut(self.part_of_feature(mc.feature)) {
                *part -= fc;
            }
            // Credit the contact to the panel holding its contact point.
            match &self.panels {
                Some(layout) => {
                    let leg = self.leg_of_feature(mc.feature);
                    match layout.panel_of(leg, mc.point) {
                        Some(p) => sum.panels[p as usize] -= fc,
                        None => sum.uncovered -= fc,
                    }
                }
                None => sum.uncovered -= fc,
            }
            if used < WALL_SLOTS {
                next_slots[used] = mc.feature;
                next_springs[used] = spring;
                used += 1;
            } else {
                sum.overflows += 1;
            }
        }
        slots.copy_from_slice(&next_slots);
        springs.copy_from_slice(&next_springs);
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
