//! Stage `bonds` (pass 1b): every intact bond advances its parallel-bond law (SPEC §2.2,
//! §2.2b) from the half-step velocities into its slot; failures are recorded in bond order.

use super::{Simulation, CHUNK, REMOVED};
use crate::model::state::BondBreak;
use crate::physics::bond::{update_bond, FailureMode};
use crate::physics::contact::PairLoad;
use rayon::prelude::*;

impl Simulation {
    /// Pass 1b. Returns the bonds that broke this step, ascending.
    pub(super) fn compute_bonds(&mut self) -> Vec<(u32, FailureMode)> {
        let dt = self.dt;
        let mut loads = std::mem::take(&mut self.bond_load);
        let mut states = std::mem::take(&mut self.bond_state);
        let this = &*self;
        let broken: Vec<Vec<(u32, FailureMode)>> = loads
            .par_chunks_mut(CHUNK)
            .zip(states.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (loads, states))| {
                let mut broken = Vec::new();
                for (k, (load, state)) in loads.iter_mut().zip(states.iter_mut()).enumerate() {
                    let b = c * CHUNK + k;
                    if !this.bond_intact[b] {
                        continue;
                    }
                    let [i, j] = this.bond_pair[b];
                    // A particle crushed away at the structure takes its bonds with it.
                    if (this.flags[i as usize] | this.flags[j as usize]) & REMOVED != 0 {
                        *load = PairLoad::default();
                        broken.push((b as u32, FailureMode::Crushing));
                        continue;
                    }
                    let class = &this.bond_consts[this.bond_class[b] as usize];
                    match update_bond(
                        &this.bond_laws[class.law as usize],
                        &class.konst,
                        state,
                        &this.body_half(i as usize),
                        &this.body_half(j as usize),
                        dt,
                    ) {
                        Ok(l) => *load = l,
                        Err(mode) => {
                            *load = PairLoad::default();
                            broken.push((b as u32, mode));
                        }
                    }
                }
                broken
            })
            .collect();
        self.bond_load = loads;
        self.bond_state = states;
        let broken = broken.concat();
        for &(b, mode) in &broken {
            let [i, j] = self.bond_pair[b as usize];
            self.bond_intact[b as usize] = false;
            self.intact_bonds -= 1;
            self.broken_bonds[i as usize] += 1;
            self.broken_bonds[j as usize] += 1;
            self.broken_by_mode[mode.index()] += 1;
            self.breaks.push(BondBreak {
                time: self.time,
                position: 0.5 * (self.position[i as usize] + self.position[j as usize]),
                mode,
                particles: [i, j],
            });
        }
        if !broken.is_empty() {
            self.rebuild = true;
        }
        broken
    }
}
