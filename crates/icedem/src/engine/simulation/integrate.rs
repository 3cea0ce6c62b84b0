//! Stage `integrate` (pass 2): every particle sums its contact and bond slots in a fixed
//! order, adds the water, structure and boundary loads, and advances by the central
//! difference (SPEC §2.6). The structure load is the sum over fixed chunks of particles,
//! added in chunk order, so any thread count gives the same bits.

use super::incidence::sum_slots;
use super::structure::{StructureSum, WALL_SLOTS};
use super::{Simulation, StepProbe, CHUNK, FIXED};
use crate::model::mesh_grid::MeshContact;
use crate::physics::bond::FailureMode;
use crate::physics::integrate::advance;
use glam::DVec3;
use rayon::prelude::*;

/// What a chunk of particles adds up to.
struct ChunkSum {
    structure: StructureSum,
    /// Largest squared move since the last pair-list build [m²].
    max_move2: f64,
}

impl Simulation {
    /// Pass 2: per-particle sums, water, structure, boundary and integration.
    pub(super) fn integrate(&mut self, broken: Vec<(u32, FailureMode)>) -> StepProbe {
        let (dt, time) = (self.dt, self.time);
        let n = self.position.len();
        let mut position = std::mem::take(&mut self.position);
        let mut velocity = std::mem::take(&mut self.velocity);
        let mut velocity_half = std::mem::take(&mut self.velocity_half);
        let mut omega = std::mem::take(&mut self.omega);
        let mut omega_half = std::mem::take(&mut self.omega_half);
        let mut wall_slot = std::mem::take(&mut self.wall_slot);
        let mut wall_spring = std::mem::take(&mut self.wall_spring);
        let this = &*self;
        let pose = self.structure_pose();
        let n_panels = self.panels.as_ref().map_or(0, |p| p.count());
        let n_parts = self.part_forces.len();
        let sums: Vec<ChunkSum> = position
            .par_chunks_mut(CHUNK)
            .zip(velocity.par_chunks_mut(CHUNK))
            .zip(velocity_half.par_chunks_mut(CHUNK))
            .zip(omega.par_chunks_mut(CHUNK))
            .zip(omega_half.par_chunks_mut(CHUNK))
            .zip(wall_slot.par_chunks_mut(CHUNK * WALL_SLOTS))
            .zip(wall_spring.par_chunks_mut(CHUNK * WALL_SLOTS))
            .enumerate()
            .map(|(c, ((((((x, v), vh), w), wh), slots), springs))| {
                let mut sum = ChunkSum {
                    structure: StructureSum::new(n_panels, n_parts),
                    max_move2: 0.0,
                };
                let mut found: Vec<MeshContact> = Vec::new();
                for k in 0..x.len() {
                    let i = c * CHUNK + k;
                    let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
                    sum_slots(&this.pair_inc, &this.pair_load, i, &mut f, &mut t);
                    sum_slots(&this.bond_inc, &this.bond_load, i, &mut f, &mut t);
                    let wl = this.water_on(i, x[k], v[k], w[k], time);
                    f += wl.force;
                    t += wl.torque;
                    let slot = k * WALL_SLOTS..(k + 1) * WALL_SLOTS;
                    this.structure_contacts(
                        i,
                        (x[k], v[k], w[k]),
                        &pose,
                        &mut slots[slot.clone()],
                        &mut springs[slot],
                        &mut found,
                        (&mut f, &mut t),
                        &mut sum.structure,
                    );
                    if let Some(fa) = this.anchor_force(i, x[k], v[k], time) {
                        f += fa;
                    }
                    if let Some(fe) = this.external_force(i) {
                        f += fe;
                    }
                    if this.flags[i] & FIXED != 0 {
                        sum.max_move2 = sum
                            .max_move2
                            .max((x[k] - this.reference[i]).length_squared());
                        continue;
                    }
                    if this.local_damping > 0.0 {
                        let damp = |f: DVec3, v: DVec3| {
                            f - this.local_damping
                                * f.abs()
                                * DVec3::select(v.cmpne(DVec3::ZERO), v.signum(), DVec3::ZERO)
                        };
                        f = damp(f, vh[k]);
                        t = damp(t, wh[k]);
                    }
                    let m = this.mass[i];
                    advance(
                        &mut x[k],
                        &mut vh[k],
                        &mut v[k],
                        f / (m + wl.added_mass),
                        dt,
                    );
                    let mut zero = DVec3::ZERO;
                    advance(&mut zero, &mut wh[k], &mut w[k], t / this.inertia[i], dt);
                    sum.max_move2 = sum
                        .max_move2
                        .max((x[k] - this.reference[i]).length_squared());
                }
                sum
            })
            .collect();
        debug_assert_eq!(n, position.len());
        self.position = position;
        self.velocity = velocity;
        self.velocity_half = velocity_half;
        self.omega = omega;
        self.omega_half = omega_half;
        self.wall_slot = wall_slot;
        self.wall_spring = wall_spring;
        let mut probe = StepProbe {
            breaks: broken.len() as u32,
            ..StepProbe::default()
        };
        let mut max_move2 = 0.0f64;
        self.panel_forces.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.uncovered_force = DVec3::ZERO;
        self.part_forces.iter_mut().for_each(|f| *f = DVec3::ZERO);
        for s in &sums {
            let st = &s.structure;
            probe.force += st.force;
            probe.moment += st.moment;
            probe.structure_contacts += st.contacts;
            max_move2 = max_move2.max(s.max_move2);
            for (total, f) in self.panel_forces.iter_mut().zip(&st.panels) {
                *total += *f;
            }
            self.uncovered_force += st.uncovered;
            for (total, f) in self.part_forces.iter_mut().zip(&st.parts) {
                *total += *f;
            }
            self.wall_slot_overflows += st.overflows;
            probe.crushing_force += st.crushing_force;
            probe.crushing_contacts += st.crushing_contacts;
        }
        if self.crushing.is_some() {
            let structure_sums: Vec<&StructureSum> = sums.iter().map(|s| &s.structure).collect();
            self.apply_crushing(&structure_sums, probe.force);
        }
        self.move_structure(&probe);
        if max_move2 > 0.25 * self.skin * self.skin {
            self.rebuild = true;
        }
        self.time += dt;
        self.step += 1;
        probe
    }
}
