//! How much memory a model needs, and how much this process may use: the one place for the
//! bytes per particle and per bond of a model and its CPU engine state, the hard caps on the
//! counts the engine can index, and the memory limit (`--max-memory`, or the machine's free
//! memory).
//!
//! [`crate::assemble::estimate`] counts particles and bonds from the scenario's geometry before
//! anything is allocated; [`crate::assemble::build`] refuses a model whose [`model_bytes`]
//! exceed [`limit`], so `check`, `preview`, `run` and `calibrate` stop with a figure instead of
//! allocating until the machine kills the process.

use super::state::WALL_SLOTS;
use crate::model::ParticleInit;
use crate::physics::bond::BondState;
use crate::physics::contact::PairLoad;
use glam::DVec3;
use std::mem::size_of;
use std::sync::atomic::{AtomicU64, Ordering};

/// Most cells of a structure's contact grid ([`super::mesh_grid::MeshGrid`]); a finer
/// request is coarsened so a large mesh cannot exhaust memory.
pub const GRID_MAX_CELLS: usize = 4_000_000;
/// Most (cell, triangle) entries of a contact grid; its cells are coarsened further past
/// this.
pub const GRID_MAX_ENTRIES: usize = 64_000_000;

/// Most particles a model may have [-]: ids are u32 in the engine and u32::MAX marks "none".
pub const MAX_PARTICLES: f64 = (u32::MAX - 1) as f64;

/// Most bonds a model may have [-]: the engine's incidence lists store a pair slot as
/// `slot << 1 | side` in a u32.
pub const MAX_BONDS: f64 = (u32::MAX >> 1) as f64;

/// Contact pairs per particle the estimate allows for [-]. At the start only unbonded
/// neighbours within the Verlet skin are candidates (floe edges, rubble); broken ice adds a
/// contact per broken bond where it breaks, which in a run is a part of the sheet. One pair
/// per particle covers a third of the particles in jammed rubble (coordination number 6,
/// 3 pairs each) while the rest is still bonded; measured on the templates it is above what
/// their models hold (see the tests).
pub const CONTACT_PAIRS_PER_PARTICLE: f64 = 1.0;

/// Engine state per particle [bytes]: position, velocity and angular velocity at the step and
/// the half step, the Verlet reference (6 vectors); radius, mass, inertia, volume, height;
/// body, broken-bond count and anchor index (u32); material and flags (u8); the
/// structure-contact history slots (a feature and a tangential spring each); and one offset
/// in each of the two incidence lists.
pub const ENGINE_BYTES_PER_PARTICLE: usize = 6 * size_of::<DVec3>()
    + 5 * size_of::<f64>()
    + 3 * size_of::<u32>()
    + 2 * size_of::<u8>()
    + WALL_SLOTS * (size_of::<u32>() + size_of::<DVec3>())
    + 2 * size_of::<u32>();

/// Engine state per bond [bytes]: the pair, its state (forces and moments), intact flag,
/// class index, its load slot and its two entries in the incidence lists.
pub const ENGINE_BYTES_PER_BOND: usize = size_of::<[u32; 2]>()
    + size_of::<BondState>()
    + size_of::<bool>()
    + size_of::<u32>()
    + size_of::<PairLoad>()
    + 2 * size_of::<u32>();

/// Engine state per contact pair [bytes]: the pair, its tangential spring, its load slot and
/// its two incidence entries.
pub const ENGINE_BYTES_PER_PAIR: usize =
    size_of::<[u32; 2]>() + size_of::<DVec3>() + size_of::<PairLoad>() + 2 * size_of::<u32>();

/// A built model per particle [bytes] (kept while the engine runs).
pub const MODEL_BYTES_PER_PARTICLE: usize = size_of::<ParticleInit>();

/// A built model per bond [bytes]: the pair and its material.
pub const MODEL_BYTES_PER_BOND: usize = size_of::<[u32; 2]>() + size_of::<u8>();

/// Bytes per particle of a running model, its share of contacts included [bytes].
pub fn bytes_per_particle() -> f64 {
    (MODEL_BYTES_PER_PARTICLE + ENGINE_BYTES_PER_PARTICLE) as f64
        + CONTACT_PAIRS_PER_PARTICLE * ENGINE_BYTES_PER_PAIR as f64
}

/// Bytes per bond of a running model [bytes].
pub fn bytes_per_bond() -> f64 {
    (MODEL_BYTES_PER_BOND + ENGINE_BYTES_PER_BOND) as f64
}

/// Memory of a model of `particles` particles and `bonds` bonds with its engine state
/// [bytes] (f64, so absurd counts give a large finite figure or infinity, never an overflow).
pub fn model_bytes(particles: f64, bonds: f64) -> f64 {
    particles * bytes_per_particle() + bonds * bytes_per_bond()
}

/// A structure mesh per triangle [bytes]: its vertex indices, unit normal and edge indices
/// ([`crate::model::mesh::TriMesh`]).
pub const MESH_BYTES_PER_TRIANGLE: usize =
    size_of::<[u32; 3]>() + size_of::<DVec3>() + size_of::<[u32; 3]>();

/// A structure mesh per vertex [bytes]: its position.
pub const MESH_BYTES_PER_VERTEX: usize = size_of::<DVec3>();

/// A structure mesh per edge [bytes]: its two vertex indices.
pub const MESH_BYTES_PER_EDGE: usize = size_of::<[u32; 2]>();

/// The model's leg and part of each mesh vertex [bytes per vertex].
pub const MODEL_BYTES_PER_MESH_VERTEX: usize = 2 * size_of::<u32>();

/// Contact-grid entries per triangle the estimate allows for [-]: the grid's cells are four
/// particle radii wide and each triangle's box is grown by a radius each way, so the box of
/// a triangle no wider than a particle spans at most two cells along each axis. A mesh of
/// millions of triangles has such small ones (a fine sphere lists each in about 3.5 cells,
/// see the tests of `model::mesh_grid`).
pub const GRID_ENTRIES_PER_TRIANGLE: f64 = 8.0;

/// The contact grid ([`crate::model::mesh_grid::MeshGrid`]) per triangle, edge and vertex
/// [bytes], its cell entries apart: the edge → triangle and vertex → edge lists with their
/// offsets.
const GRID_BYTES_PER_TRIANGLE: f64 = 3.0 * size_of::<u32>() as f64;
const GRID_BYTES_PER_EDGE: f64 = 3.0 * size_of::<u32>() as f64;
const GRID_BYTES_PER_VERTEX: f64 = size_of::<u32>() as f64;

/// Edges of a mesh of `triangles` and `vertices` [-]: V + T − χ by Euler's formula, taken
/// at χ = 0 (a closed surface has χ = 2, a surface with holes less), at most three per
/// triangle (a triangle soup).
pub fn mesh_edges(triangles: f64, vertices: f64) -> f64 {
    (vertices + triangles).min(3.0 * triangles)
}

/// Memory of a structure mesh of `triangles` and `vertices` while a model runs [bytes]: the
/// model's mesh, the engine's copy of it and its contact grid. The grid's cells follow the
/// mesh's size, unknown before it is read: they are counted at one a triangle, at most
/// [`GRID_MAX_CELLS`] (16 MB); its entries at [`GRID_ENTRIES_PER_TRIANGLE`],
/// at most [`GRID_MAX_ENTRIES`]. Reading the file takes less at its peak.
/// Measured: `icedem check` of a closed sphere of 10⁶ triangles (binary STL, 50 MB) peaks
/// 140 MB above that of a small mesh where this gives 408 MB (an STL does not say how many
/// vertices it has: three a triangle are counted, a triangle soup's), of 10⁶ separate
/// triangles 340 MB above. f64, as [`model_bytes`].
pub fn mesh_bytes(triangles: f64, vertices: f64) -> f64 {
    let edges = mesh_edges(triangles, vertices);
    let mesh = triangles * MESH_BYTES_PER_TRIANGLE as f64
        + vertices * MESH_BYTES_PER_VERTEX as f64
        + edges * MESH_BYTES_PER_EDGE as f64;
    let cells = triangles.min(GRID_MAX_CELLS as f64) + 1.0;
    let entries = (triangles * GRID_ENTRIES_PER_TRIANGLE).min(GRID_MAX_ENTRIES as f64);
    let grid = (entries + cells) * size_of::<u32>() as f64
        + triangles * GRID_BYTES_PER_TRIANGLE
        + edges * GRID_BYTES_PER_EDGE
        + vertices * GRID_BYTES_PER_VERTEX;
    2.0 * mesh + vertices * MODEL_BYTES_PER_MESH_VERTEX as f64 + grid
}

/// Memory limit assumed where the free memory cannot be read (not Linux, no /proc) [bytes].
pub const FALLBACK_LIMIT: u64 = 16_000_000_000;

/// Where a memory limit comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// The user's `--max-memory`.
    Flag,
    /// The machine's free memory (MemAvailable of /proc/meminfo).
    Available,
    /// [`FALLBACK_LIMIT`]: the free memory is unknown.
    Fallback,
}

/// The memory a model may use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The limit [bytes].
    pub bytes: f64,
    /// Where it comes from.
    pub source: LimitSource,
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = format_bytes(self.bytes);
        match self.source {
            LimitSource::Flag => write!(f, "--max-memory allows {b}"),
            LimitSource::Available => write!(f, "this machine has {b} free"),
            LimitSource::Fallback => write!(
                f,
                "the free memory is unknown here and the default limit is {b}"
            ),
        }
    }
}

/// `--max-memory` of this process [bytes]; 0 when not set. A property of the process (the
/// user's flag on this machine), not of a scenario: `run`, `calibrate` and `validate` reach
/// the builder through library calls that should not each carry it.
static MAX_MEMORY: AtomicU64 = AtomicU64::new(0);

/// Sets the memory limit of this process (`--max-memory`) [bytes]; `None` returns to the
/// machine's free memory.
pub fn set_max_memory(bytes: Option<u64>) {
    MAX_MEMORY.store(bytes.unwrap_or(0), Ordering::Relaxed);
}

/// The memory a model may use now: `--max-memory` when set, else the machine's free memory,
/// else [`FALLBACK_LIMIT`].
pub fn limit() -> Limit {
    match MAX_MEMORY.load(Ordering::Relaxed) {
        0 => match available_bytes() {
            Some(b) => Limit {
                bytes: b as f64,
                source: LimitSource::Available,
            },
            None => Limit {
                bytes: FALLBACK_LIMIT as f64,
                source: LimitSource::Fallback,
            },
        },
        b => Limit {
            bytes: b as f64,
            source: LimitSource::Flag,
        },
    }
}

/// The machine's free memory: MemAvailable of /proc/meminfo (what can be allocated without
/// swapping, page cache included) [bytes]; `None` where it cannot be read.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// MemAvailable from the text of /proc/meminfo (`MemAvailable:   3212345 kB`) [bytes].
fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut words = line.split_whitespace().skip(1);
    let value: u64 = words.next()?.parse().ok()?;
    match words.next() {
        Some("kB") => value.checked_mul(1024),
        None => Some(value),
        Some(_) => None,
    }
}

/// Parses a size in bytes with an optional suffix: `8G`, `512M`, `1.5T`, `4000000000`; k, M,
/// G, T are powers of 1000 (also written kB, MB, GB, TB), Ki, Mi, Gi, Ti (or KiB…) powers of
/// 1024. The error says what is wrong.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (number, suffix) = t.split_at(number_end(t));
    let multiplier: f64 = match suffix.trim() {
        "" | "B" => 1.0,
        "k" | "K" | "kB" | "KB" => 1e3,
        "M" | "MB" => 1e6,
        "G" | "GB" => 1e9,
        "T" | "TB" => 1e12,
        "Ki" | "KiB" => 1024.0,
        "Mi" | "MiB" => 1024.0 * 1024.0,
        "Gi" | "GiB" => 1024.0 * 1024.0 * 1024.0,
        "Ti" | "TiB" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        other => {
            return Err(format!(
            "`{text}`: unknown unit `{other}` (use a number of bytes with k, M, G or T, e.g. 8G)"
        ))
        }
    };
    let value: f64 = number.parse().map_err(|_| {
        format!("`{text}` is not a size in bytes (use a number with k, M, G or T, e.g. 8G)")
    })?;
    let bytes = value * multiplier;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!(
            "`{text}` must be at least 1 byte and finite [bytes]"
        ));
    }
    Ok(bytes as u64)
}

/// Where the number at the start of `t` ends: digits and a point, a sign in front or right
/// after the exponent's `e` (`1e-320` is a number, not 1e with the unit `-320`).
fn number_end(t: &str) -> usize {
    let b = t.as_bytes();
    let mut end = 0;
    while let Some(&c) = b.get(end) {
        let sign = (c == b'-' || c == b'+') && (end == 0 || matches!(b[end - 1], b'e' | b'E'));
        if !(c.is_ascii_digit() || c == b'.' || c == b'e' || c == b'E' || sign) {
            break;
        }
        end += 1;
    }
    end
}

/// A size for people: `7.1 GB`, `350 MB`, `12 kB` (powers of 1000, as [`parse_size`]).
pub fn format_bytes(bytes: f64) -> String {
    if !bytes.is_finite() {
        return "more bytes than can be counted".to_string();
    }
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if bytes >= scale {
            let v = bytes / scale;
            return if v >= 1e4 {
                format!("{v:.2e} {unit}")
            } else if v >= 100.0 {
                format!("{v:.0} {unit}")
            } else {
                format!("{v:.1} {unit}")
            };
        }
    }
    format!("{bytes:.0} bytes")
}

/// A value as written for ordinary figures (`0.125`, `300`), in e-notation where that is
/// long (`1e-300`, `7.5e8`): for messages that quote an input.
pub fn format_value(v: f64) -> String {
    let short = format!("{v}");
    if short.len() <= 12 {
        short
    } else {
        format!("{v:e}")
    }
}

/// A count for people: `11.5 M`, `3,072` below a million, `8.0e15` beyond a trillion.
pub fn format_count(n: f64) -> String {
    if !n.is_finite() {
        "more than can be counted".to_string()
    } else if n >= 1e12 {
        format!("{n:.1e}")
    } else if n >= 1e9 {
        format!("{:.1} G", n / 1e9)
    } else if n >= 1e6 {
        format!("{:.1} M", n / 1e6)
    } else {
        format!("{n:.0}")
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: sizes parse with their units and refuse nonsense, MemAvailable is read in
    // bytes, and the per-particle figure is the sum of the model's and the engine's columns.
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_size("8G"), Ok(8_000_000_000));
        assert_eq!(parse_size("8GB"), Ok(8_000_000_000));
        assert_eq!(parse_size("512M"), Ok(512_000_000));
        assert_eq!(parse_size("1.5T"), Ok(1_500_000_000_000));
        assert_eq!(parse_size("2GiB"), Ok(2 * 1024 * 1024 * 1024));
        assert_eq!(parse_size("4000"), Ok(4000));
        assert_eq!(parse_size(" 1e9 "), Ok(1_000_000_000));
        assert_eq!(parse_size("1e+3k"), Ok(1_000_000));
        assert_eq!(parse_size("2.5e-3G"), Ok(2_500_000));
        for bad in ["", "G", "8X", "-1G", "0", "1e300G", "nan", "8 potatoes"] {
            assert!(parse_size(bad).is_err(), "{bad:?} parsed");
        }
        // An exponent's sign belongs to the number (issue 22, item 9: once "unknown unit
        // `-320`"); the value is then refused by the rule for sizes.
        let refused = |t: &str| format!("`{t}` must be at least 1 byte and finite [bytes]");
        assert_eq!(parse_size("1e-320"), Err(refused("1e-320")));
        assert_eq!(parse_size("-1G"), Err(refused("-1G")));
    }

    #[test]
    fn meminfo_is_read_in_bytes() {
        let text = "MemTotal:       16316412 kB\nMemFree:         1000000 kB\nMemAvailable:    3200000 kB\n";
        assert_eq!(parse_meminfo(text), Some(3_200_000 * 1024));
        assert_eq!(parse_meminfo("MemTotal: 5 kB\n"), None);
        assert_eq!(parse_meminfo("MemAvailable: lots kB\n"), None);
    }

    #[test]
    fn figures_add_up_and_print() {
        assert!(
            bytes_per_particle() > (MODEL_BYTES_PER_PARTICLE + ENGINE_BYTES_PER_PARTICLE) as f64
        );
        assert_eq!(model_bytes(2.0, 0.0), 2.0 * bytes_per_particle());
        assert_eq!(format_bytes(7.1e9), "7.1 GB");
        assert_eq!(format_bytes(350e6), "350 MB");
        assert_eq!(format_bytes(512.0), "512 bytes");
        assert_eq!(format_count(11.52e6), "11.5 M");
        assert_eq!(format_count(3072.0), "3072");
        assert_eq!(format_value(0.125), "0.125");
        assert_eq!(format_value(1e-300), "1e-300");
        assert_eq!(format_value(750000000.375), "7.50000000375e8");
        assert_eq!(format_count(f64::INFINITY), "more than can be counted");
        assert!(model_bytes(1e306, 1e306).is_infinite());
    }

    #[test]
    fn a_mesh_is_counted_in_the_model_the_engine_and_the_grid() {
        // A closed surface of 2 M triangles has 1 M vertices and 3 M edges.
        assert_eq!(mesh_edges(2e6, 1e6), 3e6);
        // A triangle soup: three vertices and three edges a triangle.
        assert_eq!(mesh_edges(1e6, 3e6), 3e6);
        // 2 × (48·T + 24·V + 8·E) + 8·V + (4·(8·T + cells) + 12·T + 12·E + 4·V).
        let expected = 2.0 * (48.0 * 2e6 + 24.0 * 1e6 + 8.0 * 3e6)
            + 8.0 * 1e6
            + (4.0 * (8.0 * 2e6 + 2e6 + 1.0) + 12.0 * 2e6 + 12.0 * 3e6 + 4.0 * 1e6);
        assert_eq!(mesh_bytes(2e6, 1e6), expected);
        assert!(mesh_bytes(f64::INFINITY, 0.0).is_infinite());
    }
}
