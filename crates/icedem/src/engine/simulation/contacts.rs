//! Stages `neighbors` and `contacts` (pass 1a): the candidate pair list with its Verlet skin,
//! and every candidate pair's contact law (SPEC §2.1) evaluated once into the pair's slot,
//! its tangential spring carried over rebuilds.

use super::{Simulation, CHUNK, REMOVED};
use crate::model::incidence::Incidence;
use crate::model::neighbors::pairs_within;
use crate::physics::contact::{sphere_contact, PairLoad};
use glam::DVec3;
use rayon::prelude::*;

impl Simulation {
    /// Rebuilds the candidate pairs (within the skin, not held by an intact bond).
    pub(super) fn rebuild_pairs(&mut self) {
        let bond_inc = &self.bond_inc;
        let bond_pair = &self.bond_pair;
        let bond_intact = &self.bond_intact;
        let flags = &self.flags;
        // Pairs held by an intact bond interact through the bond only (SPEC §2.2: contact
        // takes over after the bond breaks).
        let new_pairs = pairs_within(&self.position, &self.radius, self.skin, |i, j| {
            // A particle crushed away at the structure has no contacts (SPEC §2.4b).
            (flags[i as usize] | flags[j as usize]) & REMOVED == 0
                && !bond_inc.of(i as usize).iter().any(|&e| {
                    let b = (e >> 1) as usize;
                    bond_intact[b] && bond_pair[b][0] == i && bond_pair[b][1] == j
                })
        });
        // Carry each surviving pair's tangential spring over (both lists are sorted).
        let mut springs = vec![DVec3::ZERO; new_pairs.len()];
        let mut k = 0;
        for (s, p) in new_pairs.iter().enumerate() {
            while k < self.pairs.len() && self.pairs[k] < *p {
                k += 1;
            }
            if k < self.pairs.len() && self.pairs[k] == *p {
                springs[s] = self.pair_spring[k];
            }
        }
        self.pair_inc = Incidence::new(self.position.len(), &new_pairs);
        self.pair_load = vec![PairLoad::default(); new_pairs.len()];
        self.pairs = new_pairs;
        self.pair_spring = springs;
        self.reference.copy_from_slice(&self.position);
        self.rebuild = false;
    }

    /// Pass 1a: the contact law of every candidate pair, into its slot.
    pub(super) fn compute_contacts(&mut self) {
        let (dt, law) = (self.dt, self.contact);
        let mut loads = std::mem::take(&mut self.pair_load);
        let mut springs = std::mem::take(&mut self.pair_spring);
        let this = &*self;
        loads
            .par_iter_mut()
            .zip(springs.par_iter_mut())
            .enumerate()
            .with_min_len(CHUNK)
            .for_each(|(s, (load, spring))| {
                let [a, b] = this.pairs[s];
                let (a, b) = (a as usize, b as usize);
                // Most candidate pairs are within the skin but not touching: skip the contact
                // parameters (a logarithm and square roots) for them.
                let reach = this.radius[a] + this.radius[b];
                if (this.position[b] - this.position[a]).length_squared() >= reach * reach
                    || (this.flags[a] | this.flags[b]) & REMOVED != 0
                {
                    *load = PairLoad::default();
                    *spring = DVec3::ZERO;
                    return;
                }
                let params = law.pair(
                    this.radius[a],
                    this.radius[b],
                    this.mass[a],
                    this.mass[b],
                    this.material[a],
                    this.material[b],
                );
                match sphere_contact(&params, &this.body(a), &this.body(b), spring, dt) {
                    Some(l) => *load = l,
                    None => {
                        *load = PairLoad::default();
                        *spring = DVec3::ZERO;
                    }
                }
            });
        self.pair_load = loads;
        self.pair_spring = springs;
    }
}
