//! The names of the files in a results folder (README "The results folder"), in one place:
//! the outputs write them, the run's folder rules ([`crate::run::folder`]) list them, the
//! readers open them.

/// `scenario.resolved.toml`: the scenario with every default filled in.
pub const RESOLVED: &str = "scenario.resolved.toml";
/// `ice_force.csv`.
pub const ICE_FORCE: &str = "ice_force.csv";
/// `ice_force_parts.csv`: the ice force on each part of the structure.
pub const ICE_FORCE_PARTS: &str = "ice_force_parts.csv";
/// `bonds.csv`.
pub const BONDS: &str = "bonds.csv";
/// `bond_breaks.csv`.
pub const BREAKS: &str = "bond_breaks.csv";
/// `crushing.csv` (the crushing contact at the structure, SPEC §2.4b).
pub const CRUSHING: &str = "crushing.csv";
/// `structure.csv` (a moving structure).
pub const STRUCTURE_CSV: &str = "structure.csv";
/// `panels.csv` (a structure with panels).
pub const PANELS: &str = "panels.csv";
/// `ANIMATION_3D.DAT`.
pub const DAT: &str = "ANIMATION_3D.DAT";
/// `frames.bin`: the binary frames ([`crate::output::frame_store`]).
pub const FRAME_STORE: &str = "frames.bin";
/// `frames.idx`: their index.
pub const FRAME_INDEX: &str = "frames.idx";
/// `particles.pvd`.
pub const PVD: &str = "particles.pvd";
/// `structure.vtp`.
pub const STRUCTURE_VTP: &str = "structure.vtp";
/// `summary.json`.
pub const SUMMARY: &str = "summary.json";
/// `frames/`: the ParaView frames.
pub const FRAMES: &str = "frames";
/// `plots/`.
pub const PLOTS: &str = "plots";
