//! [`GpuEngine::restore_state`]: a saved [`EngineState`] put back on the device, one function
//! per group of buffers (the particle columns, the bonds, the structure's entries, the pair
//! list, the structure's motion), each writing what it owns, so a new column is restored
//! beside the others of its group.

use super::layouts::MotionState;
use super::GpuEngine;
use crate::kernel;
use crate::physics::crushing::{FIXED, REMOVED};
use crate::position;
use crate::stages::structure::{GpuPose, NO_FEATURE, WALL_SLOTS};
use crate::state::status;
use glam::DVec3;
use icedem::model::backend::CrushingTotals;
use icedem::model::state::{CrushedParticle, EngineState, SnapshotError};

/// A device error as a snapshot's.
fn snap(e: impl std::fmt::Display) -> SnapshotError {
    SnapshotError::new(e.to_string())
}

impl GpuEngine {
    /// Puts a saved state ([`EngineState`]) on the device. The pair list is rebuilt at the
    /// next step, with the saved pairs' tangential springs carried over.
    pub fn restore_state(&mut self, s: &EngineState) -> Result<(), SnapshotError> {
        self.check_fits(s)?;
        let n = self.state.n as usize;
        // What crushing changed of a particle: its radius, mass, volume and inertia in the w
        // lanes, its remaining fraction (the others keep theirs, as the CPU's restore does).
        let mut crushed: Vec<Option<&CrushedParticle>> = vec![None; n];
        for c in &s.crushed {
            crushed[c.particle as usize] = Some(c);
        }
        self.restore_particles(s, &crushed)?;
        self.restore_bonds(s);
        self.restore_entries(s)?;
        self.restore_pairs(s);
        if self.moving {
            self.restore_motion(s);
        }
        let mut words = vec![0u32; status::WORDS];
        words[status::REBUILD] = 1;
        words[status::STEP] = s.step as u32;
        self.gpu
            .queue
            .write_buffer(&self.state.status, 0, bytemuck::cast_slice(&words));
        self.step = s.step;
        self.local_damping = s.local_damping;
        self.bond_intact = s.bond_intact.clone();
        self.broken_bonds = s.broken_bonds.clone();
        self.broken_by_mode = s.broken_by_mode;
        self.breaks = s.breaks.clone();
        self.totals = CrushingTotals {
            volume: s.crushed_volume,
            removed_volume: s.removed_volume,
            removed: s.removed_particles,
        };
        self.probes.clear();
        self.panel_log.clear();
        Ok(())
    }

    /// Refuses a state of another model (its arrays' lengths, its time step) or one whose
    /// pairs the pair list cannot hold.
    fn check_fits(&self, s: &EngineState) -> Result<(), SnapshotError> {
        let n = self.state.n as usize;
        let nb = self.bond_pair.len();
        let fits = s.position.len() == n
            && s.velocity.len() == n
            && s.velocity_half.len() == n
            && s.omega.len() == n
            && s.omega_half.len() == n
            && s.broken_bonds.len() == n
            && s.flags.len() == n
            && s.crushed.iter().all(|c| (c.particle as usize) < n)
            && (self.crushing.on != 0 || s.crushed.is_empty())
            && s.wall_slot.len() == WALL_SLOTS * n
            && s.wall_spring.len() == WALL_SLOTS * n
            && s.bond_state.len() == nb
            && s.bond_intact.len() == nb
            && s.pairs.len() == s.pair_spring.len()
            && s.reference.len() == n
            && s.pairs
                .iter()
                .all(|p| (p[0] as usize) < n && (p[1] as usize) < n && p[0] < p[1])
            && s.step < u32::MAX as u64
            && s.dt == self.dt;
        if !fits {
            return Err(SnapshotError::new(format!(
                "its arrays do not match {n} particles and {nb} bonds, or its time step differs"
            )));
        }
        if s.pairs.len() > self.neighbors.capacity as usize {
            return Err(SnapshotError::new(format!(
                "its {} contact pairs exceed the GPU pair list's {}",
                s.pairs.len(),
                self.neighbors.capacity
            )));
        }
        Ok(())
    }

    /// The particle columns: positions (the radius in the offset's w lane), velocities and
    /// spins (their w lanes kept but where crushing changed them, `crushed`), the remaining
    /// fractions, the flags the GPU keeps and the motion since the last pair-list build.
    fn restore_particles(
        &self,
        s: &EngineState,
        crushed: &[Option<&CrushedParticle>],
    ) -> Result<(), SnapshotError> {
        let g = &self.gpu;
        let n = self.state.n as usize;
        let l = self.state.l;
        let mut cell = Vec::with_capacity(n);
        let mut offset = Vec::with_capacity(n);
        let old = kernel::read::<[f32; 4]>(g, &self.state.offset, n).map_err(snap)?;
        for ((x, o), k) in s.position.iter().zip(&old).zip(crushed) {
            let (c, mut off) = position::split(*x, l);
            off[3] = k.map_or(o[3], |k| k.radius as f32);
            cell.push(c);
            offset.push(off);
        }
        g.queue
            .write_buffer(&self.state.cell, 0, bytemuck::cast_slice(&cell));
        g.queue
            .write_buffer(&self.state.offset, 0, bytemuck::cast_slice(&offset));
        // The w lanes are kept, except those crushing changed (`lane` of the particle).
        type Lane = Option<fn(&CrushedParticle) -> f64>;
        let keep_w = |buf: &wgpu::Buffer, v: &[DVec3], lane: Lane| -> Result<(), SnapshotError> {
            let old = kernel::read::<[f32; 4]>(g, buf, n).map_err(snap)?;
            let new: Vec<[f32; 4]> = v
                .iter()
                .zip(&old)
                .zip(crushed)
                .map(|((v, o), k)| {
                    let w = match (k, lane) {
                        (Some(k), Some(lane)) => lane(k) as f32,
                        _ => o[3],
                    };
                    [v.x as f32, v.y as f32, v.z as f32, w]
                })
                .collect();
            g.queue.write_buffer(buf, 0, bytemuck::cast_slice(&new));
            Ok(())
        };
        keep_w(&self.state.velocity, &s.velocity, Some(|k| k.mass))?;
        keep_w(
            &self.state.velocity_half,
            &s.velocity_half,
            Some(|k| k.volume),
        )?;
        keep_w(&self.state.omega, &s.omega, Some(|k| k.inertia))?;
        // The prism height, which crushing leaves.
        keep_w(&self.state.omega_half, &s.omega_half, None)?;
        if self.crushing.on != 0 {
            let remaining: Vec<f32> = crushed
                .iter()
                .map(|k| k.map_or(1.0, |k| k.remaining as f32))
                .collect();
            g.queue
                .write_buffer(&self.state.remaining, 0, bytemuck::cast_slice(&remaining));
        }
        // The flags the GPU keeps (a particle crushed away is REMOVED | FIXED).
        let info = kernel::read::<[u32; 2]>(g, &self.state.info, n).map_err(snap)?;
        let info: Vec<[u32; 2]> = info
            .iter()
            .zip(&s.flags)
            .map(|(i, &f)| {
                [
                    (i[0] & 0xff) | (((f & (FIXED | REMOVED)) as u32) << 8),
                    i[1],
                ]
            })
            .collect();
        g.queue
            .write_buffer(&self.state.info, 0, bytemuck::cast_slice(&info));
        let moved: Vec<[f32; 4]> = s
            .position
            .iter()
            .zip(&s.reference)
            .map(|(x, r)| {
                let m = *x - *r;
                [m.x as f32, m.y as f32, m.z as f32, 0.0]
            })
            .collect();
        g.queue
            .write_buffer(&self.state.moved, 0, bytemuck::cast_slice(&moved));
        Ok(())
    }

    /// The bonds' states and their intact flags.
    fn restore_bonds(&self, s: &EngineState) {
        let g = &self.gpu;
        let bs: Vec<crate::physics::bond::GpuBondState> =
            s.bond_state.iter().map(|b| b.into()).collect();
        g.queue
            .write_buffer(&self.state.bond_state, 0, bytemuck::cast_slice(&bs));
        // Bonds broken before the checkpoint: any non-zero code (their step and mode are in
        // the breaks already recorded).
        let intact: Vec<u32> = s
            .bond_intact
            .iter()
            .map(|&b| if b { 0 } else { u32::MAX })
            .collect();
        g.queue
            .write_buffer(&self.state.bond_broken, 0, bytemuck::cast_slice(&intact));
    }

    /// The structure's entries: one for each particle with history; the first step builds
    /// the list again. A list too small for them is enlarged (its kernels bound again).
    fn restore_entries(&mut self, s: &EngineState) -> Result<(), SnapshotError> {
        let n = self.state.n as usize;
        let mut particles = Vec::new();
        let mut slots: Vec<[u32; 4]> = Vec::new();
        let mut springs: Vec<[f32; 3]> = Vec::new();
        for i in 0..n {
            let sl: [u32; 4] = std::array::from_fn(|k| s.wall_slot[WALL_SLOTS * i + k]);
            if sl.iter().all(|&f| f == NO_FEATURE) {
                continue;
            }
            particles.push(i as u32);
            slots.push(sl);
            springs.extend(
                s.wall_spring[WALL_SLOTS * i..WALL_SLOTS * (i + 1)]
                    .iter()
                    .map(|v| [v.x as f32, v.y as f32, v.z as f32]),
            );
        }
        if self
            .structure
            .set_entries(&self.gpu, &particles, &slots, &springs)
            .map_err(snap)?
        {
            self.rebind_entries().map_err(snap)?;
        }
        Ok(())
    }

    /// The saved pairs as the current list (CSR by the first particle); the rebuild at the
    /// next step keeps the springs of those still in reach.
    fn restore_pairs(&self, s: &EngineState) {
        let g = &self.gpu;
        let n = self.state.n as usize;
        let mut start = vec![0u32; n + 1];
        for p in &s.pairs {
            start[p[0] as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let j: Vec<u32> = s.pairs.iter().map(|p| p[1]).collect();
        let sp: Vec<[f32; 4]> = s
            .pair_spring
            .iter()
            .map(|v| [v.x as f32, v.y as f32, v.z as f32, 0.0])
            .collect();
        g.queue
            .write_buffer(&self.neighbors.pair_start, 0, bytemuck::cast_slice(&start));
        if !j.is_empty() {
            g.queue
                .write_buffer(&self.neighbors.pair_j, 0, bytemuck::cast_slice(&j));
            g.queue
                .write_buffer(&self.neighbors.pair_spring, 0, bytemuck::cast_slice(&sp));
        }
    }

    /// The moving structure's state (`motion`'s) and its pose over the coming step.
    fn restore_motion(&mut self, s: &EngineState) {
        let g = &self.gpu;
        let f4 = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
        let st = &s.structure_state;
        let m = MotionState {
            displacement: f4(s.structure_displacement),
            velocity: f4(s.structure_velocity),
            velocity_half: f4(st.velocity_half),
            acceleration: f4(st.acceleration),
        };
        g.queue
            .write_buffer(&self.motion_state, 0, bytemuck::cast_slice(&[m]));
        let pose = GpuPose::new(
            s.structure_displacement,
            s.structure_velocity,
            self.structure_reference,
            self.state.l,
        );
        g.queue
            .write_buffer(&self.structure.pose, 0, bytemuck::bytes_of(&pose));
        self.structure_state = icedem::physics::structure_dynamics::StructureState {
            displacement: s.structure_displacement,
            velocity: s.structure_velocity,
            ..*st
        };
    }
}
