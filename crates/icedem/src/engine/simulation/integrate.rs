//! Stage `integrate` (pass 2): every particle sums its contact and bond slots in a fixed
//! order, adds the water, structure and boundary loads, and advances by the central
//! difference (SPEC §2.6). The structure load is the sum over fixed chunks of particles,
//! added in chunk order, so any thread count gives the same bits.

use super::incidence::sum_slots;
use super::structure::{StructurePose, StructureSum, WALL_SLOTS};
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

/// One chunk's slices of the particle state that pass 2 advances.
struct ChunkState<'a> {
    /// Positions [m].
    x: &'a mut [DVec3],
    /// Velocities at the full step [m/s].
    v: &'a mut [DVec3],
    /// Velocities at the half step [m/s].
    vh: &'a mut [DVec3],
    /// Angular velocities at the full step [rad/s].
    w: &'a mut [DVec3],
    /// Angular velocities at the half step [rad/s].
    wh: &'a mut [DVec3],
    /// Wall contact slots, [`WALL_SLOTS`] per particle.
    slots: &'a mut [u32],
    /// Wall tangential springs [m], [`WALL_SLOTS`] per particle.
    springs: &'a mut [DVec3],
}

/// The load on one particle after all its contributions are summed.
struct ParticleLoad {
    /// Force [N].
    force: DVec3,
    /// Torque [N·m].
    torque: DVec3,
    /// Added mass of the water moving with it [kg].
    added_mass: f64,
}

/// Local (non-viscous) damping: each component of `f` is reduced by `alpha·|f|` against
/// the sign of the matching component of `v` (zero where `v` is zero).
fn local_damping(f: DVec3, v: DVec3, alpha: f64) -> DVec3 {
    f - alpha * f.abs() * DVec3::select(v.cmpne(DVec3::ZERO), v.signum(), DVec3::ZERO)
}

impl Simulation {
    /// Pass 2: per-particle sums, water, structure, boundary and integration.
    pub(super) fn integrate(&mut self, broken: Vec<(u32, FailureMode)>) -> StepProbe {
        let dt = self.dt;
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
                let chunk = ChunkState {
                    x,
                    v,
                    vh,
                    w,
                    wh,
                    slots,
                    springs,
                };
                this.integrate_chunk(c, chunk, &pose)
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
        let max_move2 = self.add_chunk_sums(&sums, &mut probe);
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

    /// Sums the loads on and advances the particles of chunk `c`; returns what the chunk
    /// adds to the structure and its largest squared move since the last pair-list build.
    fn integrate_chunk(&self, c: usize, s: ChunkState<'_>, pose: &StructurePose) -> ChunkSum {
        let n_panels = self.panels.as_ref().map_or(0, |p| p.count());
        let mut sum = ChunkSum {
            structure: StructureSum::new(n_panels, self.part_forces.len()),
            max_move2: 0.0,
        };
        let mut found: Vec<MeshContact> = Vec::new();
        for k in 0..s.x.len() {
            let i = c * CHUNK + k;
            let slot = k * WALL_SLOTS..(k + 1) * WALL_SLOTS;
            let load = self.particle_load(
                i,
                (s.x[k], s.v[k], s.w[k]),
                pose,
                (&mut s.slots[slot.clone()], &mut s.springs[slot]),
                &mut found,
                &mut sum.structure,
            );
            if self.flags[i] & FIXED == 0 {
                let (vel, ang) = ((&mut s.vh[k], &mut s.v[k]), (&mut s.wh[k], &mut s.w[k]));
                self.advance_particle(i, load, &mut s.x[k], vel, ang);
            }
            sum.max_move2 = sum
                .max_move2
                .max((s.x[k] - self.reference[i]).length_squared());
        }
        sum
    }

    /// The load on particle `i` at position `x`, velocity `v` and angular velocity `w`:
    /// its contact and bond slots, the water, the structure (which also fills the wall
    /// `slots` and `springs` and adds to `structure`), its anchor and any external force,
    /// summed in this order (the WGSL twin sums in the same order).
    fn particle_load(
        &self,
        i: usize,
        (x, v, w): (DVec3, DVec3, DVec3),
        pose: &StructurePose,
        (slots, springs): (&mut [u32], &mut [DVec3]),
        found: &mut Vec<MeshContact>,
        structure: &mut StructureSum,
    ) -> ParticleLoad {
        let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
        sum_slots(&self.pair_inc, &self.pair_load, i, &mut f, &mut t);
        sum_slots(&self.bond_inc, &self.bond_load, i, &mut f, &mut t);
        let wl = self.water_on(i, x, v, w, self.time);
        f += wl.force;
        t += wl.torque;
        self.structure_contacts(
            i,
            (x, v, w),
            pose,
            slots,
            springs,
            found,
            (&mut f, &mut t),
            structure,
        );
        if let Some(fa) = self.anchor_force(i, x, v, self.time) {
            f += fa;
        }
        if let Some(fe) = self.external_force(i) {
            f += fe;
        }
        ParticleLoad {
            force: f,
            torque: t,
            added_mass: wl.added_mass,
        }
    }

    /// Advances free particle `i` by one central-difference step (SPEC §2.6) under `load`,
    /// after local damping against the half-step velocities.
    fn advance_particle(
        &self,
        i: usize,
        load: ParticleLoad,
        x: &mut DVec3,
        (vh, v): (&mut DVec3, &mut DVec3),
        (wh, w): (&mut DVec3, &mut DVec3),
    ) {
        let (mut f, mut t) = (load.force, load.torque);
        if self.local_damping > 0.0 {
            f = local_damping(f, *vh, self.local_damping);
            t = local_damping(t, *wh, self.local_damping);
        }
        let m = self.mass[i];
        advance(x, vh, v, f / (m + load.added_mass), self.dt);
        let mut zero = DVec3::ZERO;
        advance(&mut zero, wh, w, t / self.inertia[i], self.dt);
    }

    /// Adds the chunk sums in chunk order into `probe`, the panel, uncovered and part
    /// forces and the wall-slot overflow count; returns the largest squared move [m²].
    fn add_chunk_sums(&mut self, sums: &[ChunkSum], probe: &mut StepProbe) -> f64 {
        let mut max_move2 = 0.0f64;
        self.panel_forces.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.uncovered_force = DVec3::ZERO;
        self.part_forces.iter_mut().for_each(|f| *f = DVec3::ZERO);
        for s in sums {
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
        max_move2
    }
}
