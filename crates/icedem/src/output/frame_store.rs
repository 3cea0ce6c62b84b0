//! `frames.bin` + `frames.idx`: a compact binary frame store that a 3D player can stream
//! with bounded memory (one frame in memory at a time, any frame found without a scan).
//!
//! Format version 2. Every number is little-endian; `f32`/`f64` are IEEE 754.
//!
//! **`frames.bin`**, the header:
//!
//! | bytes | content |
//! |-------|---------|
//! | 8 | magic `ICEDEMFR` |
//! | 4 | format version, u32 ([`FORMAT`]) |
//! | 4 | header length H in bytes, u32 (a multiple of 8, the CRC included) |
//! | 8 | particle count N, u64 |
//! | 8 | frame length F in bytes, u64 (= 72 + 48 N) |
//! | 8 | run id, u64 ([`run_id`]; 0 for a store written outside `icedem run`) |
//! | 4 | column count C, u32 |
//! | … | C column descriptors: name length u8, name (ASCII), type u8 (1: f32, 2: u32), components u8, unit length u8, unit (ASCII) |
//! | … | zero bytes up to H − 4 |
//! | 4 | CRC-32 (IEEE) of the H − 4 bytes before it |
//!
//! then frames, one after the other, each F bytes (frame k starts at H + k·F):
//!
//! | bytes | content |
//! |-------|---------|
//! | 8 | time [s], f64 |
//! | 8 | step, u64 |
//! | 24 | structure displacement [m], 3 × f64 |
//! | 24 | origin [m], 3 × f64: the centre of the particles' bounding box in this frame |
//! | 12 N | `position` [m] relative to the origin, 3 × f32 per particle |
//! | 12 N | `velocity` [m/s], 3 × f32 |
//! | 12 N | `angular_velocity` [rad/s], 3 × f32 |
//! | 4 N | `diameter` [m], f32 (0: the particle was removed by crushing) |
//! | 4 N | `body` (ice body id), u32 |
//! | 4 N | `broken_bonds` (damage: broken bonds of the particle), u32 |
//! | 4 | CRC-32 (IEEE) of the frame's bytes before it |
//! | 4 | the frame's number k, u32 |
//!
//! The columns are stored column by column (all positions, then all velocities, …), in the
//! order of the header's column list, particles in storage order (a particle's id is its
//! index). Every field is naturally aligned (H and F are multiples of 8), so a reader may map
//! the file and view a column in place. 48 bytes per particle per frame, plus 72 per frame.
//!
//! **Precision.** A position is `origin + offset` with the offset rounded to f32: the error is
//! at most 2⁻²⁴ of the largest offset, i.e. of half the extent of the ice, wherever the ice
//! lies: ≤ 15 µm for ice spread over 500 m, ≤ 30 µm over 1 km (absolute f32 coordinates would
//! be 4 mm off at 10⁵ m). Velocities, angular velocities and diameters are f32, relative error
//! ≤ 2⁻²⁴ (6·10⁻⁸). Time, step, displacement and origin keep their f64 bits.
//!
//! **`frames.idx`**, the index: 16 bytes of header (magic `ICEDEMFI`, the format version of
//! its data file as u32, the CRC-32 of `frames.bin`'s header as u32, which ties the index to
//! its data file), then one 16-byte entry per frame: the frame's byte offset in `frames.bin`
//! (u64) and its time (f64). It gives a player the whole timeline in one small sequential
//! read (10⁴ frames: 160 kB) without touching the data, and a seek by time is a binary search
//! in it. Frames are all F bytes in this version, so the offset is also H + k·F; the reader
//! checks each entry against it, and each frame's time against its entry.
//!
//! **Values.** A run's frames hold finite numbers only (its guard stops it at the first
//! non-finite state), times that increase from frame to frame, and diameters ≥ 0. The reader
//! checks every frame it reads: a non-finite position, velocity, angular velocity, diameter,
//! displacement or origin, or a negative diameter is an error naming the frame and the
//! particle (the checksum only says the bytes are as written, not that they make sense).
//!
//! **The run id** ties a store to its run: the 64-bit FNV-1a hash of the run's resolved
//! scenario text, the bytes of `scenario.resolved.toml` ([`run_id`]). `summary.json` carries
//! it as `run_id` (16 hex digits, [`format_run_id`]); a checkpoint holds the resolved
//! scenario text itself, so its id is `run_id` of that text. [`FrameStore::open_in`] refuses a
//! store whose id differs from the folder's (its `summary.json`, or the hash of its
//! `scenario.resolved.toml`) or whose particle count differs from `summary.json`'s: another
//! run's `frames.bin` copied into a folder is named as such, not played over its mesh.
//!
//! **Format 1** (before the run id; its header lacks that field, the column count at byte 32)
//! is still read, with a warning that it cannot be tied to its run: only its particle count
//! is checked against the folder's `summary.json`. Writers write format 2 only.
//!
//! **Streaming.** During a run both files grow as `<name>.partial` and take their final names
//! when the run completes. Each frame is appended to `frames.bin` and flushed, then its entry
//! to `frames.idx` and flushed, so an interrupted run leaves at most one frame that is cut
//! short or not yet indexed; [`FrameStore::open`] ignores it with a warning. A checkpoint keeps
//! both files' length and CRC ([`FrameStoreMark`]), so a resumed run appends to exactly the
//! bytes the checkpoint saw.
//!
//! Every file is checked to be a regular file before it is opened ([`crate::files`]): a FIFO
//! as `frames.idx` is refused at once instead of blocking the reader.

use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::atomic::{PartialFile, StreamMark};
use super::OutputError;

/// First bytes of `frames.bin`.
pub const MAGIC: &[u8; 8] = b"ICEDEMFR";
/// First bytes of `frames.idx`.
pub const INDEX_MAGIC: &[u8; 8] = b"ICEDEMFI";
/// The format version this module writes (and the newest it reads).
pub const FORMAT: u32 = 2;
/// The oldest format version this module reads (format 1: no run id, read with a warning).
pub const OLDEST_FORMAT: u32 = 1;
/// The data file's name in a results folder (named with the folder's other files, in
/// [`super::names`]).
pub const FILE_NAME: &str = super::names::FRAME_STORE;
/// The index file's name in a results folder.
pub const INDEX_FILE_NAME: &str = super::names::FRAME_INDEX;
/// Bytes of a frame's header: time, step, displacement, origin.
pub const FRAME_HEADER_BYTES: u64 = 64;
/// Bytes of a frame's trailer: CRC-32 and frame number.
pub const FRAME_TRAILER_BYTES: u64 = 8;
/// Bytes per particle per frame.
pub const BYTES_PER_PARTICLE: u64 = 48;
/// Bytes of the index header, and of each index entry.
pub const INDEX_ENTRY_BYTES: u64 = 16;
/// Largest header a reader accepts [bytes].
const MAX_HEADER: u32 = 1 << 16;
/// Bytes converted per write while a frame is encoded or decoded.
const CHUNK: usize = 1 << 16;

/// The type of a column's components.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// IEEE 754 single precision (code 1).
    F32,
    /// Unsigned 32-bit integer (code 2).
    U32,
}

impl ColumnType {
    fn code(self) -> u8 {
        match self {
            ColumnType::F32 => 1,
            ColumnType::U32 => 2,
        }
    }
}

/// A per-particle column of the frames, as the header lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Name (`position`, `velocity`, …).
    pub name: String,
    /// Component type.
    pub kind: ColumnType,
    /// Components per particle (3 for vectors).
    pub components: u8,
    /// Unit (`m`, `m/s`, `rad/s`, `-`).
    pub unit: String,
}

/// The columns of format versions 1 and 2, in file order.
pub fn columns() -> Vec<Column> {
    let c = |name: &str, kind, components, unit: &str| Column {
        name: name.into(),
        kind,
        components,
        unit: unit.into(),
    };
    vec![
        c("position", ColumnType::F32, 3, "m"),
        c("velocity", ColumnType::F32, 3, "m/s"),
        c("angular_velocity", ColumnType::F32, 3, "rad/s"),
        c("diameter", ColumnType::F32, 1, "m"),
        c("body", ColumnType::U32, 1, "-"),
        c("broken_bonds", ColumnType::U32, 1, "-"),
    ]
}

/// The id of the run whose resolved scenario text (the bytes of `scenario.resolved.toml`) is
/// `resolved_scenario`: its 64-bit FNV-1a hash. The one definition of a run's id: the frame
/// store's header, `summary.json` and the readers that compare them all take it from here.
///
/// A hash of the text rather than a random number keeps results deterministic: the same
/// scenario gives the same bytes in every file, the id included.
pub fn run_id(resolved_scenario: &str) -> u64 {
    // FNV-1a, 64 bit: offset basis and prime of the reference (Fowler, Noll, Vo).
    resolved_scenario
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
}

/// A run id as `summary.json` writes it: 16 lower-case hex digits.
pub fn format_run_id(id: u64) -> String {
    format!("{id:016x}")
}

/// A run id written by [`format_run_id`]; `None` for anything but 16 hex digits.
pub fn parse_run_id(text: &str) -> Option<u64> {
    if text.len() != 16 || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u64::from_str_radix(text, 16).ok()
}

/// Bytes of one frame of `particles` particles, or `None` past u64.
pub fn frame_bytes(particles: u64) -> Option<u64> {
    particles
        .checked_mul(BYTES_PER_PARTICLE)?
        .checked_add(FRAME_HEADER_BYTES + FRAME_TRAILER_BYTES)
}

/// The index beside a data file: `frames.bin` → `frames.idx`, `frames.bin.partial` →
/// `frames.idx.partial` (another name `x` gets `x.idx`).
pub fn index_path(data: &Path) -> PathBuf {
    let name = data
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (base, suffix) = match name.strip_suffix(".partial") {
        Some(b) => (b, ".partial"),
        None => (name.as_str(), ""),
    };
    let stem = base.strip_suffix(".bin").unwrap_or(base);
    data.with_file_name(format!("{stem}.idx{suffix}"))
}

/// The header bytes of a store of `particles` particles of run `run_id` (the CRC last).
fn header(particles: u64, run_id: u64) -> io::Result<Vec<u8>> {
    let frame = frame_bytes(particles).ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{particles} particles: a frame would pass 2^64 bytes"),
        )
    })?;
    let cols = columns();
    let mut h = Vec::with_capacity(160);
    h.extend_from_slice(MAGIC);
    h.extend_from_slice(&FORMAT.to_le_bytes());
    h.extend_from_slice(&0u32.to_le_bytes()); // header length, set below
    h.extend_from_slice(&particles.to_le_bytes());
    h.extend_from_slice(&frame.to_le_bytes());
    h.extend_from_slice(&run_id.to_le_bytes());
    h.extend_from_slice(&(cols.len() as u32).to_le_bytes());
    for c in &cols {
        h.push(c.name.len() as u8);
        h.extend_from_slice(c.name.as_bytes());
        h.push(c.kind.code());
        h.push(c.components);
        h.push(c.unit.len() as u8);
        h.extend_from_slice(c.unit.as_bytes());
    }
    while (h.len() + 4) % 8 != 0 {
        h.push(0);
    }
    let len = (h.len() + 4) as u32;
    h[12..16].copy_from_slice(&len.to_le_bytes());
    let crc = crc32fast::hash(&h);
    h.extend_from_slice(&crc.to_le_bytes());
    Ok(h)
}

/// The header of the index of a data file of format `version` whose header has CRC
/// `data_crc`.
fn index_header(version: u32, data_crc: u32) -> [u8; 16] {
    let mut h = [0u8; 16];
    h[..8].copy_from_slice(INDEX_MAGIC);
    h[8..12].copy_from_slice(&version.to_le_bytes());
    h[12..].copy_from_slice(&data_crc.to_le_bytes());
    h
}

/// One frame to write, borrowed from the engine's columns (one entry per particle each).
#[derive(Debug, Clone, Copy)]
pub struct FrameRef<'a> {
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken [-].
    pub step: u64,
    /// Structure displacement [m].
    pub structure_displacement: DVec3,
    /// Particle centres [m].
    pub positions: &'a [DVec3],
    /// Velocities [m/s].
    pub velocities: &'a [DVec3],
    /// Angular velocities [rad/s].
    pub angular_velocities: &'a [DVec3],
    /// Diameters [m].
    pub diameters: &'a [f64],
    /// Ice body of each particle [-].
    pub bodies: &'a [u32],
    /// Broken bonds of each particle [-].
    pub broken_bonds: &'a [u32],
}

impl FrameRef<'_> {
    /// The origin the positions are stored against: the centre of the bounding box of the
    /// finite positions (zero when there is none).
    pub fn origin(&self) -> DVec3 {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in self.positions.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if lo.x > hi.x {
            DVec3::ZERO
        } else {
            0.5 * (lo + hi)
        }
    }

    fn check(&self, particles: usize) -> io::Result<()> {
        let lens = [
            ("positions", self.positions.len()),
            ("velocities", self.velocities.len()),
            ("angular_velocities", self.angular_velocities.len()),
            ("diameters", self.diameters.len()),
            ("bodies", self.bodies.len()),
            ("broken_bonds", self.broken_bonds.len()),
        ];
        match lens.iter().find(|(_, l)| *l != particles) {
            Some((name, l)) => Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "frame store: {name} has {l} entries, the store holds {particles} particles"
                ),
            )),
            None => Ok(()),
        }
    }
}

/// Where a frame store stood when it was last synced: what a checkpoint keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameStoreMark {
    /// `frames.bin`.
    pub data: StreamMark,
    /// `frames.idx`.
    pub index: StreamMark,
    /// Frames written [-].
    pub frames: u64,
}

/// Bytes of a frame being encoded, with the frame's own CRC, written out in chunks.
struct Encoder<'a> {
    out: &'a mut PartialFile,
    buf: &'a mut Vec<u8>,
    crc: crc32fast::Hasher,
}

impl Encoder<'_> {
    fn put(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.buf.extend_from_slice(bytes);
        if self.buf.len() >= CHUNK {
            self.drain()?;
        }
        Ok(())
    }

    fn drain(&mut self) -> io::Result<()> {
        self.crc.update(self.buf);
        self.out.write_all(self.buf)?;
        self.buf.clear();
        Ok(())
    }
}

/// Streams a frame store: the header on creation, then one frame per
/// [`write_frame`](FrameStoreWriter::write_frame).
#[derive(Debug)]
pub struct FrameStoreWriter {
    data: PartialFile,
    index: PartialFile,
    particles: usize,
    header_len: u64,
    frame_len: u64,
    frames: u64,
    buf: Vec<u8>,
}

impl FrameStoreWriter {
    /// Creates `<path>.partial` and its index `<index>.partial` ([`index_path`]) for frames
    /// of `particles` particles of no run (run id 0: a fixture, a benchmark); a run's store
    /// is made by [`create_for_run`](Self::create_for_run).
    pub fn create(path: &Path, particles: usize) -> io::Result<Self> {
        Self::create_for_run(path, particles, 0)
    }

    /// Creates `<path>.partial` and its index `<index>.partial` ([`index_path`]) for frames
    /// of `particles` particles of the run `run_id` ([`run_id`]), and writes their headers.
    pub fn create_for_run(path: &Path, particles: usize, run_id: u64) -> io::Result<Self> {
        let h = header(particles as u64, run_id)?;
        let crc = crc32fast::hash(&h[..h.len() - 4]);
        let mut data = PartialFile::create(path)?;
        let mut index = PartialFile::create(&index_path(path))?;
        data.write_all(&h)?;
        data.flush()?;
        index.write_all(&index_header(FORMAT, crc))?;
        index.flush()?;
        Ok(Self::with(data, index, particles, h.len() as u64, 0))
    }

    /// Reopens a store this writer streamed, to append frames after `mark` (a checkpoint's
    /// record of it): each file must hold the bytes the mark saw, anything after them is cut
    /// ([`PartialFile::reopen`]).
    pub fn reopen(path: &Path, particles: usize, mark: FrameStoreMark) -> io::Result<Self> {
        // The header's length does not depend on the run id.
        let header_len = header(particles as u64, 0)?.len() as u64;
        let frame_len = frame_bytes(particles as u64).unwrap_or(u64::MAX);
        let expect_data = mark.frames.checked_mul(frame_len).map(|b| b + header_len);
        let expect_index = mark
            .frames
            .checked_mul(INDEX_ENTRY_BYTES)
            .map(|b| b + INDEX_ENTRY_BYTES);
        if expect_data != Some(mark.data.len) || expect_index != Some(mark.index.len) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: the checkpoint's record ({} frames, {} + {} bytes) does not fit frames of {particles} particles",
                    path.display(),
                    mark.frames,
                    mark.data.len,
                    mark.index.len
                ),
            ));
        }
        let data = PartialFile::reopen(path, mark.data)?;
        let index = PartialFile::reopen(&index_path(path), mark.index)?;
        Ok(Self::with(data, index, particles, header_len, mark.frames))
    }

    fn with(
        data: PartialFile,
        index: PartialFile,
        particles: usize,
        header_len: u64,
        frames: u64,
    ) -> Self {
        FrameStoreWriter {
            data,
            index,
            particles,
            header_len,
            frame_len: frame_bytes(particles as u64).unwrap_or(u64::MAX),
            frames,
            buf: Vec::with_capacity(CHUNK + 64),
        }
    }

    /// Frames written so far [-].
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Appends one frame to the data file and flushes it, then its entry to the index and
    /// flushes that. Columns of the wrong length are refused (`InvalidInput`) before anything
    /// is written.
    pub fn write_frame(&mut self, f: &FrameRef) -> io::Result<()> {
        f.check(self.particles)?;
        let k = u32::try_from(self.frames)
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "frame store: 2^32 frames"))?;
        let offset = self.header_len + self.frames * self.frame_len;
        let origin = f.origin();
        self.buf.clear();
        let mut e = Encoder {
            out: &mut self.data,
            buf: &mut self.buf,
            crc: crc32fast::Hasher::new(),
        };
        e.put(&f.time.to_le_bytes())?;
        e.put(&f.step.to_le_bytes())?;
        for v in [f.structure_displacement, origin] {
            for c in v.to_array() {
                e.put(&c.to_le_bytes())?;
            }
        }
        for p in f.positions {
            for c in (*p - origin).to_array() {
                e.put(&(c as f32).to_le_bytes())?;
            }
        }
        for col in [f.velocities, f.angular_velocities] {
            for v in col {
                for c in v.to_array() {
                    e.put(&(c as f32).to_le_bytes())?;
                }
            }
        }
        for d in f.diameters {
            e.put(&(*d as f32).to_le_bytes())?;
        }
        for col in [f.bodies, f.broken_bonds] {
            for v in col {
                e.put(&v.to_le_bytes())?;
            }
        }
        e.drain()?;
        let crc = e.crc.finalize();
        self.data.write_all(&crc.to_le_bytes())?;
        self.data.write_all(&k.to_le_bytes())?;
        self.data.flush()?;
        let mut entry = [0u8; 16];
        entry[..8].copy_from_slice(&offset.to_le_bytes());
        entry[8..].copy_from_slice(&f.time.to_le_bytes());
        self.index.write_all(&entry)?;
        self.index.flush()?;
        self.frames += 1;
        Ok(())
    }

    /// Syncs both files to the disk and returns where they stand (for a checkpoint).
    pub fn sync(&mut self) -> io::Result<FrameStoreMark> {
        Ok(FrameStoreMark {
            data: self.data.sync()?,
            index: self.index.sync()?,
            frames: self.frames,
        })
    }

    /// Flushes both files and gives them their final names (the index last).
    pub fn finish(self) -> io::Result<()> {
        self.data.finish()?;
        self.index.finish()
    }
}

/// One frame read back (every vector one entry per particle, in storage order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken [-].
    pub step: u64,
    /// Structure displacement [m].
    pub structure_displacement: DVec3,
    /// The origin of the positions [m].
    pub origin: DVec3,
    /// Particle centres relative to `origin` [m].
    pub positions: Vec<[f32; 3]>,
    /// Velocities [m/s].
    pub velocities: Vec<[f32; 3]>,
    /// Angular velocities [rad/s].
    pub angular_velocities: Vec<[f32; 3]>,
    /// Diameters [m].
    pub diameters: Vec<f32>,
    /// Ice body of each particle [-].
    pub bodies: Vec<u32>,
    /// Broken bonds of each particle [-].
    pub broken_bonds: Vec<u32>,
}

impl Frame {
    /// Particles in the frame [-].
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the frame holds no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The centre of particle `i` [m] (`origin` + its offset, in f64).
    pub fn position(&self, i: usize) -> DVec3 {
        let [x, y, z] = self.positions[i];
        self.origin + DVec3::new(x as f64, y as f64, z as f64)
    }
}

/// Reads the bytes of one frame in chunks, keeping the frame's CRC.
struct Decoder<'a> {
    r: &'a mut BufReader<File>,
    buf: Vec<u8>,
    crc: crc32fast::Hasher,
}

impl Decoder<'_> {
    /// The next `N` bytes.
    fn take<const N: usize>(&mut self) -> io::Result<[u8; N]> {
        let mut out = [0u8; N];
        self.r.read_exact(&mut out)?;
        self.crc.update(&out);
        Ok(out)
    }

    fn vec3(&mut self) -> io::Result<DVec3> {
        let mut v = [0.0; 3];
        for c in &mut v {
            *c = f64::from_le_bytes(self.take()?);
        }
        Ok(DVec3::from_array(v))
    }

    /// `n` values of `N` bytes each, decoded by `decode`, into `out`.
    fn column<const N: usize, T>(
        &mut self,
        n: usize,
        out: &mut Vec<T>,
        decode: impl Fn([u8; N]) -> T,
    ) -> io::Result<()> {
        out.clear();
        out.reserve(n);
        let per = CHUNK / N;
        let mut left = n;
        while left > 0 {
            let m = left.min(per);
            self.buf.resize(m * N, 0);
            self.r.read_exact(&mut self.buf)?;
            self.crc.update(&self.buf);
            out.extend(
                self.buf
                    .chunks_exact(N)
                    .map(|c| decode(c.try_into().unwrap_or([0; N]))),
            );
            left -= m;
        }
        Ok(())
    }
}

fn f32x3(b: [u8; 12]) -> [f32; 3] {
    let f = |i: usize| f32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    [f(0), f(4), f(8)]
}

/// A frame store opened for reading: its header and index in memory, frames read one at a
/// time from the data file.
#[derive(Debug)]
pub struct FrameStore {
    path: PathBuf,
    index_path: PathBuf,
    file: BufReader<File>,
    particles: u64,
    /// Format version of the files (1 or 2).
    version: u32,
    /// The run id of the header (`None` in format 1).
    run_id: Option<u64>,
    columns: Vec<Column>,
    header_len: u64,
    frame_len: u64,
    /// Offset and time of each complete, indexed frame.
    entries: Vec<(u64, f64)>,
    warnings: Vec<String>,
}

impl FrameStore {
    /// Opens the frame store at `path` (`frames.bin`, or `frames.bin.partial` of a run in
    /// progress or interrupted) and its index ([`index_path`]): reads the header and the
    /// index, not the frames.
    ///
    /// A header or index that is damaged or of another format is an error naming the file
    /// and the byte offset (and the index entry); so are index times that are not finite or
    /// do not increase. A last frame cut short, or written but not yet indexed (an interrupted
    /// run), is left out with a warning ([`warnings`](Self::warnings)); so is a store of format
    /// 1, which has no run id. Either file being anything but a regular file (a FIFO, a
    /// device) is refused before it is opened.
    pub fn open(path: &Path) -> Result<Self, OutputError> {
        let file = crate::files::open_regular(path).map_err(|e| OutputError::io(path, e))?;
        let data_len = file.metadata().map_err(|e| OutputError::io(path, e))?.len();
        let mut file = BufReader::with_capacity(CHUNK, file);
        let header = read_header(&mut file, path, data_len)?;
        let index_path = index_path(path);
        let mut warnings = Vec::new();
        if header.run_id.is_none() {
            warnings.push(format!(
                "{}: frame store format {} (before the run id): it cannot be tied to its run (in a results folder, only its particle count is checked)",
                path.display(),
                header.version
            ));
        }
        let mut entries = read_index(path, &index_path, &header, &mut warnings)?;
        trim_to_data(path, data_len, &header, &mut entries, &mut warnings);
        let Header {
            version,
            particles,
            frame_len,
            run_id,
            columns,
            len: header_len,
            ..
        } = header;
        Ok(FrameStore {
            path: path.to_path_buf(),
            index_path,
            file,
            particles,
            version,
            run_id,
            columns,
            header_len,
            frame_len,
            entries,
            warnings,
        })
    }

    /// Opens the frame store of a results folder: `frames.bin`, else the `frames.bin.partial`
    /// of a run in progress or interrupted (with a warning that says so); then checks that it
    /// is the store of the folder's run ([`check_run`](Self::check_run)).
    pub fn open_in(dir: &Path) -> Result<Self, OutputError> {
        let done = dir.join(FILE_NAME);
        // `exists`, not `is_file`: a FIFO named `frames.bin` is refused by `open` as what it
        // is, not passed over for a missing `.partial`.
        let s = if done.exists() {
            Self::open(&done)?
        } else {
            let partial = super::atomic::partial_path(&done);
            let mut s = Self::open(&partial)?;
            s.warnings.insert(
                0,
                format!(
                    "{}: the run is unfinished (in progress, stopped or interrupted)",
                    partial.display()
                ),
            );
            s
        };
        s.check_run(dir)?;
        Ok(s)
    }

    /// Checks that this store belongs to the run of the results folder `dir`: its run id is
    /// the `run_id` of `dir/summary.json` (where the file exists and has one) and the
    /// [`run_id`] of `dir/scenario.resolved.toml` (where it exists), and its particle count
    /// is `summary.json`'s `particles`. A store of format 1 has no id: only the count is
    /// checked. Either file being unreadable (not a regular file, not JSON, not UTF-8) is an
    /// error naming it, as is a `run_id` that is not 16 hex digits.
    pub fn check_run(&self, dir: &Path) -> Result<(), OutputError> {
        use super::names::{RESOLVED, SUMMARY};
        let summary = dir.join(SUMMARY);
        let content = |p: &Path, message: String| OutputError::Content {
            path: p.to_path_buf(),
            message,
        };
        // The folder's run as each file gives it: (id, particles, which file said so).
        let mut claims: Vec<(Option<u64>, Option<u64>, String)> = Vec::new();
        if summary.exists() {
            let text = crate::files::read_regular_to_string(&summary)
                .map_err(|e| OutputError::io(&summary, e))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| content(&summary, format!("not JSON: {e}")))?;
            let id = match v.get("run_id") {
                None => None,
                Some(x) => Some(x.as_str().and_then(parse_run_id).ok_or_else(|| {
                    content(
                        &summary,
                        format!("run_id {x} is not a run id (16 hex digits)"),
                    )
                })?),
            };
            let particles = v.get("particles").and_then(|p| p.as_u64());
            claims.push((id, particles, format!("by its {SUMMARY}")));
        }
        let resolved = dir.join(RESOLVED);
        if resolved.exists() {
            let text = crate::files::read_regular_to_string(&resolved)
                .map_err(|e| OutputError::io(&resolved, e))?;
            claims.push((
                Some(run_id(&text)),
                None,
                format!("by the hash of its {RESOLVED}"),
            ));
        }
        let other = |why: String| content(&self.path, format!("belongs to another run ({why})"));
        for (id, particles, source) in claims {
            if let (Some(mine), Some(theirs)) = (self.run_id, id) {
                if mine != theirs {
                    return Err(other(format!(
                        "run id {}, the folder's run is {} {source}",
                        format_run_id(mine),
                        format_run_id(theirs)
                    )));
                }
            }
            if let Some(n) = particles.filter(|&n| n != self.particles) {
                return Err(other(format!(
                    "{} particles, the folder's run has {n} {source}",
                    self.particles
                )));
            }
        }
        Ok(())
    }

    /// The format version of the files (1 or 2).
    pub fn format(&self) -> u32 {
        self.version
    }

    /// The run id of the header ([`run_id`]; `None` for a store of format 1).
    pub fn run_id(&self) -> Option<u64> {
        self.run_id
    }

    /// The data file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The index file.
    pub fn index_path(&self) -> &Path {
        &self.index_path
    }

    /// What [`open`](Self::open) left out, in words, for the caller to print.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Particles per frame [-].
    pub fn particle_count(&self) -> u64 {
        self.particles
    }

    /// The columns the header lists.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Bytes of each frame.
    pub fn frame_bytes(&self) -> u64 {
        self.frame_len
    }

    /// Bytes of the header (where frame 0 starts).
    pub fn header_bytes(&self) -> u64 {
        self.header_len
    }

    /// Complete, indexed frames [-].
    pub fn frame_count(&self) -> usize {
        self.entries.len()
    }

    /// The time of frame `k` [s] (`None` past the last frame).
    pub fn time(&self, k: usize) -> Option<f64> {
        self.entries.get(k).map(|e| e.1)
    }

    /// The byte offset of frame `k` in the data file (`None` past the last frame).
    pub fn offset(&self, k: usize) -> Option<u64> {
        self.entries.get(k).map(|e| e.0)
    }

    /// The last frame at or before `time` [s] (the first frame before it; `None` without
    /// frames).
    pub fn frame_at(&self, time: f64) -> Option<usize> {
        if self.entries.is_empty() {
            return None;
        }
        let after = self.entries.partition_point(|e| e.1 <= time);
        Some(after.saturating_sub(1))
    }

    /// Reads frame `k`.
    pub fn read_frame(&mut self, k: usize) -> Result<Frame, OutputError> {
        let mut f = Frame::default();
        self.read_frame_into(k, &mut f)?;
        Ok(f)
    }

    /// Reads frame `k` into `frame`, reusing its allocations. A frame whose checksum, number
    /// or time does not match, or that holds a value no run writes (module docs, "Values"),
    /// is an error naming the frame and its byte offset (and the particle).
    pub fn read_frame_into(&mut self, k: usize, frame: &mut Frame) -> Result<(), OutputError> {
        let path = self.path.clone();
        let Some(&(offset, time)) = self.entries.get(k) else {
            return Err(OutputError::Content {
                path,
                message: format!(
                    "no frame {k}: the store holds {} frames",
                    self.entries.len()
                ),
            });
        };
        let bad = |why: String| OutputError::Content {
            path: path.clone(),
            message: format!("frame {k} (byte offset {offset}): {why}"),
        };
        let io = |e: io::Error| {
            if e.kind() == io::ErrorKind::UnexpectedEof {
                bad("the file ends inside the frame (it was cut after it was opened)".into())
            } else {
                OutputError::io(&path, e)
            }
        };
        self.file.seek(SeekFrom::Start(offset)).map_err(io)?;
        // Counts are bounded by the file: `open` found the whole frame in it.
        let n = self.particles as usize;
        let mut d = Decoder {
            r: &mut self.file,
            buf: Vec::with_capacity(CHUNK),
            crc: crc32fast::Hasher::new(),
        };
        let read = |d: &mut Decoder, f: &mut Frame| -> io::Result<()> {
            f.time = f64::from_le_bytes(d.take()?);
            f.step = u64::from_le_bytes(d.take()?);
            f.structure_displacement = d.vec3()?;
            f.origin = d.vec3()?;
            d.column(n, &mut f.positions, f32x3)?;
            d.column(n, &mut f.velocities, f32x3)?;
            d.column(n, &mut f.angular_velocities, f32x3)?;
            d.column(n, &mut f.diameters, f32::from_le_bytes)?;
            d.column(n, &mut f.bodies, u32::from_le_bytes)?;
            d.column(n, &mut f.broken_bonds, u32::from_le_bytes)
        };
        read(&mut d, frame).map_err(io)?;
        let computed = d.crc.clone().finalize();
        let stored = u32::from_le_bytes(d.take().map_err(io)?);
        let number = u32::from_le_bytes(d.take().map_err(io)?);
        if stored != computed {
            return Err(bad(format!(
                "checksum mismatch (stored {stored:08x}, computed {computed:08x}): the frame is damaged"
            )));
        }
        if number as usize != k {
            return Err(bad(format!(
                "the frame calls itself frame {number}: the file is damaged"
            )));
        }
        if frame.time.to_bits() != time.to_bits() {
            return Err(bad(format!(
                "time {} s, its index entry says {time} s: the index ({}) is damaged",
                frame.time,
                self.index_path.display()
            )));
        }
        if let Some(why) = impossible(frame) {
            return Err(bad(format!(
                "{why}: no run writes that (the file was altered)"
            )));
        }
        Ok(())
    }
}

/// The first value of `frame` that no run writes (module docs, "Values"), in words.
fn impossible(frame: &Frame) -> Option<String> {
    for (name, v) in [
        ("structure displacement", frame.structure_displacement),
        ("origin", frame.origin),
    ] {
        if !v.is_finite() {
            return Some(format!("{name} {} {} {} [m] is not finite", v.x, v.y, v.z));
        }
    }
    for (name, unit, col) in [
        ("position", "m, from the origin", &frame.positions),
        ("velocity", "m/s", &frame.velocities),
        ("angular velocity", "rad/s", &frame.angular_velocities),
    ] {
        if let Some((i, [x, y, z])) = col
            .iter()
            .enumerate()
            .find(|(_, c)| !c.iter().all(|v| v.is_finite()))
        {
            return Some(format!(
                "particle {i}: {name} {x} {y} {z} [{unit}] is not finite"
            ));
        }
    }
    // 0 is a particle removed by crushing (it keeps its slot), so only < 0 is impossible.
    let (i, d) = frame
        .diameters
        .iter()
        .enumerate()
        .find(|(_, d)| !(d.is_finite() && **d >= 0.0))?;
    Some(if d.is_finite() {
        format!(
            "particle {i}: diameter {d} [m] is negative (0 marks a particle removed by crushing)"
        )
    } else {
        format!("particle {i}: diameter {d} [m] is not finite")
    })
}

/// An error in the content of `p` at byte offset `at`.
fn bad(p: &Path, at: u64, why: String) -> OutputError {
    OutputError::Content {
        path: p.to_path_buf(),
        message: format!("byte offset {at}: {why}"),
    }
}

/// What a frame store's header says, checked.
struct Header {
    /// Format version (1 or 2).
    version: u32,
    /// CRC-32 of the header: the index repeats it to tie itself to its data file.
    crc: u32,
    /// Particles of each frame [-].
    particles: u64,
    /// Bytes of each frame [bytes].
    frame_len: u64,
    /// The run id (`None` in format 1).
    run_id: Option<u64>,
    columns: Vec<Column>,
    /// Bytes of the header, where the first frame starts [bytes].
    len: u64,
}

/// Reads and checks the header at the start of `file` (`path`, of `data_len` bytes): its
/// magic, format, length and checksum, its column list and its frame length.
fn read_header(
    file: &mut BufReader<File>,
    path: &Path,
    data_len: u64,
) -> Result<Header, OutputError> {
    let io = |e: io::Error| OutputError::io(path, e);
    let mut head = [0u8; 16];
    let got = read_up_to(file, &mut head).map_err(io)?;
    let (version, hlen) = check_head(path, &head, got, data_len)?;
    let mut h = vec![0u8; hlen as usize];
    h[..16].copy_from_slice(&head);
    file.read_exact(&mut h[16..]).map_err(io)?;
    let body = &h[..h.len() - 4];
    let stored = u32::from_le_bytes(h[h.len() - 4..].try_into().unwrap_or_default());
    let header_crc = crc32fast::hash(body);
    if stored != header_crc {
        return Err(bad(
            path,
            hlen as u64 - 4,
            format!("header checksum mismatch (stored {stored:08x}, computed {header_crc:08x}): the header is damaged"),
        ));
    }
    let mut r = Bytes { b: body, at: 16 };
    let particles = r.u64().unwrap_or(0);
    let frame_len = r.u64().unwrap_or(0);
    let run_id = if version >= 2 { r.u64().ok() } else { None };
    let columns_at = r.at as u64 + 4;
    let parsed = parse_columns(&mut r);
    let (columns, at) = match parsed {
        Ok(c) => (c, r.at),
        Err((at, why)) => return Err(bad(path, at as u64, why)),
    };
    if body[at..].iter().any(|&b| b != 0) {
        return Err(bad(
            path,
            at as u64,
            "unexpected bytes after the column list".into(),
        ));
    }
    if columns != self::columns() {
        let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        return Err(bad(
            path,
            columns_at,
            format!(
                "columns [{}] with their types and units differ from format {version}'s [position, velocity, angular_velocity, diameter, body, broken_bonds]",
                names.join(", ")
            ),
        ));
    }
    if frame_bytes(particles) != Some(frame_len) {
        return Err(bad(
            path,
            24,
            format!("frame length {frame_len} does not fit {particles} particles"),
        ));
    }
    Ok(Header {
        version,
        crc: header_crc,
        particles,
        frame_len,
        run_id,
        columns,
        len: hlen as u64,
    })
}

/// The format version and header length of a header's first 16 bytes `head` (`got` of them
/// read from a file of `data_len` bytes), checked before the rest of the header is read.
fn check_head(
    path: &Path,
    head: &[u8; 16],
    got: usize,
    data_len: u64,
) -> Result<(u32, u32), OutputError> {
    if got < 8 || &head[..8] != MAGIC {
        return Err(bad(
            path,
            0,
            format!(
                "not an IceDEM frame store (the file does not start with {:?})",
                String::from_utf8_lossy(MAGIC)
            ),
        ));
    }
    if got < 16 {
        return Err(bad(
            path,
            got as u64,
            format!("the file ends inside its header ({got} bytes)"),
        ));
    }
    let version = u32::from_le_bytes(head[8..12].try_into().unwrap_or_default());
    if !(OLDEST_FORMAT..=FORMAT).contains(&version) {
        return Err(bad(
            path,
            8,
            format!("frame store format {version}, this program reads formats {OLDEST_FORMAT} to {FORMAT}"),
        ));
    }
    // Magic to column count, and the CRC; format 2 adds the run id.
    let least = if version >= 2 { 48 } else { 40 };
    let hlen = u32::from_le_bytes(head[12..16].try_into().unwrap_or_default());
    if !(least..=MAX_HEADER).contains(&hlen) || hlen % 8 != 0 {
        return Err(bad(
            path,
            12,
            format!("header length {hlen} is not a multiple of 8 between {least} and {MAX_HEADER}: the header is damaged"),
        ));
    }
    if (hlen as u64) > data_len {
        return Err(bad(
            path,
            data_len,
            format!("the file ends inside its header ({data_len} of {hlen} bytes)"),
        ));
    }
    Ok((version, hlen))
}

/// Reads and checks the index at `index_path` of the data file `path` with `header`: its
/// magic, its format and its tie to the header; returns the entries, and adds a warning for a
/// last entry cut short to `warnings`.
fn read_index(
    path: &Path,
    index_path: &Path,
    header: &Header,
    warnings: &mut Vec<String>,
) -> Result<Vec<(u64, f64)>, OutputError> {
    let (version, header_crc) = (header.version, header.crc);
    let ibytes =
        crate::files::read_regular(index_path).map_err(|e| OutputError::io(index_path, e))?;
    if ibytes.len() < 16 || &ibytes[..8] != INDEX_MAGIC {
        return Err(bad(
            index_path,
            0,
            format!(
                "not the index of a frame store (it does not start with {:?})",
                String::from_utf8_lossy(INDEX_MAGIC)
            ),
        ));
    }
    let iversion = u32::from_le_bytes(ibytes[8..12].try_into().unwrap_or_default());
    if iversion != version {
        return Err(bad(
            index_path,
            8,
            format!(
                "index format {iversion}, its data file {} is of format {version}",
                path.display()
            ),
        ));
    }
    let tie = u32::from_le_bytes(ibytes[12..16].try_into().unwrap_or_default());
    if tie != header_crc {
        return Err(bad(
            index_path,
            12,
            format!(
                "the index belongs to another data file (header CRC {tie:08x}, {} has {header_crc:08x})",
                path.display()
            ),
        ));
    }
    let rest = &ibytes[16..];
    let whole = rest.len() / 16;
    if rest.len() % 16 != 0 {
        warnings.push(format!(
            "{}: ends inside entry {whole} ({} of 16 bytes; the run was interrupted): entry ignored",
            index_path.display(),
            rest.len() % 16
        ));
    }
    index_entries(rest, index_path, header)
}

/// The index entries `rest` (whole 16-byte entries; a cut last one is left out), each
/// checked to give the offset its frame has after the header and a time later than the one
/// before.
fn index_entries(
    rest: &[u8],
    index_path: &Path,
    header: &Header,
) -> Result<Vec<(u64, f64)>, OutputError> {
    let (frame_len, header_len) = (header.frame_len, header.len);
    let whole = rest.len() / 16;
    let mut entries: Vec<(u64, f64)> = Vec::with_capacity(whole.min(1 << 20));
    for (k, e) in rest.chunks_exact(16).enumerate() {
        let at = 16 + 16 * k as u64;
        let offset = u64::from_le_bytes(e[..8].try_into().unwrap_or_default());
        let time = f64::from_le_bytes(e[8..].try_into().unwrap_or_default());
        let expected = (k as u64)
            .checked_mul(frame_len)
            .and_then(|b| b.checked_add(header_len));
        if Some(offset) != expected {
            return Err(bad(
                index_path,
                at,
                format!(
                    "entry {k} gives frame offset {offset}, frames of {frame_len} bytes after a {header_len}-byte header put frame {k} at {}: the index is damaged",
                    expected.map_or_else(|| "past 2^64".into(), |b| b.to_string())
                ),
            ));
        }
        // A run's frames are at steps that increase, at time step·Δt.
        let previous = entries.last().map_or(f64::NEG_INFINITY, |e| e.1);
        if !time.is_finite() || time <= previous {
            return Err(bad(
                index_path,
                at + 8,
                format!(
                    "entry {k} gives time {time} s after {previous} s (times are finite and increase): the index is damaged"
                ),
            ));
        }
        entries.push((offset, time));
    }
    Ok(entries)
}

/// Leaves out of `entries` the frames the data file (`path`, of `data_len` bytes) does not
/// hold whole (an interrupted run, or a cut file), and warns of frames written but not
/// indexed and of a cut last frame.
fn trim_to_data(
    path: &Path,
    data_len: u64,
    header: &Header,
    entries: &mut Vec<(u64, f64)>,
    warnings: &mut Vec<String>,
) {
    let (frame_len, header_len) = (header.frame_len, header.len);
    // Frames the data file does not hold whole (an interrupted run, or a cut file).
    let complete = data_len.saturating_sub(header_len) / frame_len.max(1);
    if (entries.len() as u64) > complete {
        let k = complete as usize;
        let (offset, _) = entries[k];
        let held = data_len.saturating_sub(offset);
        warnings.push(format!(
            "{}: ends inside frame {k} ({held} of {frame_len} bytes; the run was interrupted while writing it): {} ignored",
            path.display(),
            if entries.len() - k == 1 {
                format!("frame {k}")
            } else {
                format!("frames {k} to {}", entries.len() - 1)
            }
        ));
        entries.truncate(k);
    } else {
        let n = entries.len() as u64;
        let end = header_len + n * frame_len;
        let extra = complete - n;
        if extra > 0 {
            warnings.push(format!(
                "{}: {extra} complete frame(s) after the last indexed one (frame {n} on; the run was interrupted before indexing them): ignored",
                path.display()
            ));
        }
        let tail = data_len - end - extra * frame_len;
        if tail > 0 {
            warnings.push(format!(
                "{}: ends inside frame {} ({tail} of {frame_len} bytes; the run was interrupted while writing it): ignored",
                path.display(),
                n + extra
            ));
        }
    }
}

/// Reads into `buf` until it is full or the reader ends; returns the bytes read.
fn read_up_to(r: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// A cursor over header bytes; every read fails (with its offset) past the end.
struct Bytes<'a> {
    b: &'a [u8],
    at: usize,
}

impl Bytes<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], usize> {
        let s = self.b.get(self.at..self.at + n).ok_or(self.at)?;
        self.at += n;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, usize> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32, usize> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes(s.try_into().unwrap_or_default()))
    }

    fn u64(&mut self) -> Result<u64, usize> {
        let s = self.take(8)?;
        Ok(u64::from_le_bytes(s.try_into().unwrap_or_default()))
    }

    fn text(&mut self) -> Result<String, usize> {
        let n = self.u8()? as usize;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }
}

/// The column list; `Err` holds the offset of what is wrong and why.
fn parse_columns(r: &mut Bytes) -> Result<Vec<Column>, (usize, String)> {
    let short = |at: usize| {
        (
            at,
            "the column list ends before the header does".to_string(),
        )
    };
    let count = r.u32().map_err(short)?;
    let mut cols = Vec::new();
    for _ in 0..count {
        let name = r.text().map_err(short)?;
        let at = r.at;
        let kind = match r.u8().map_err(short)? {
            1 => ColumnType::F32,
            2 => ColumnType::U32,
            code => {
                return Err((
                    at,
                    format!(
                    "column {name:?} has type code {code}; the format knows 1 (f32) and 2 (u32)"
                ),
                ))
            }
        };
        let components = r.u8().map_err(short)?;
        let unit = r.text().map_err(short)?;
        cols.push(Column {
            name,
            kind,
            components,
            unit,
        });
    }
    Ok(cols)
}

#[cfg(test)]
mod tests {
    // Rule: frames read back as written (f32 rounding aside); a cut last frame is ignored with
    // a warning; a damaged header, index or frame is an error naming the file and where; no
    // file content makes the reader panic.
    use super::*;

    struct Owned {
        time: f64,
        step: u64,
        disp: DVec3,
        pos: Vec<DVec3>,
        vel: Vec<DVec3>,
        omega: Vec<DVec3>,
        dia: Vec<f64>,
        body: Vec<u32>,
        broken: Vec<u32>,
    }

    impl Owned {
        fn new(k: usize, n: usize) -> Self {
            let t = k as f64 * 0.01;
            let v = |i: usize, s: f64| DVec3::new(s * i as f64, -s, 0.5 * s + t);
            Owned {
                time: t,
                step: 100 * k as u64,
                disp: DVec3::new(-t, 0.0, 1e-3 * t),
                pos: (0..n)
                    .map(|i| {
                        DVec3::new(1000.0 + 0.3 * i as f64 + t, -2500.0 + 0.1 * i as f64, -0.1)
                    })
                    .collect(),
                vel: (0..n).map(|i| v(i, 0.7)).collect(),
                omega: (0..n).map(|i| v(i, -3.1)).collect(),
                dia: (0..n).map(|i| 0.1 + 1e-3 * i as f64).collect(),
                body: (0..n).map(|i| (i % 3) as u32).collect(),
                broken: (0..n).map(|i| (i * k % 5) as u32).collect(),
            }
        }

        fn as_ref(&self) -> FrameRef<'_> {
            FrameRef {
                time: self.time,
                step: self.step,
                structure_displacement: self.disp,
                positions: &self.pos,
                velocities: &self.vel,
                angular_velocities: &self.omega,
                diameters: &self.dia,
                bodies: &self.body,
                broken_bonds: &self.broken,
            }
        }
    }

    /// A finished store of `frames` frames of `n` particles in `dir`.
    fn store(dir: &Path, n: usize, frames: usize) -> PathBuf {
        let path = dir.join(FILE_NAME);
        let mut w = FrameStoreWriter::create(&path, n).unwrap();
        for k in 0..frames {
            w.write_frame(&Owned::new(k, n).as_ref()).unwrap();
        }
        w.finish().unwrap();
        path
    }

    #[test]
    fn frames_read_back_within_f32_rounding() {
        let dir = tempfile::tempdir().unwrap();
        let (n, frames) = (5000, 4);
        let path = store(dir.path(), n, frames);
        assert!(dir.path().join(INDEX_FILE_NAME).is_file());
        let len = std::fs::metadata(&path).unwrap().len();
        let mut s = FrameStore::open(&path).unwrap();
        assert!(s.warnings().is_empty(), "{:?}", s.warnings());
        assert_eq!(s.frame_count(), frames);
        assert_eq!(s.particle_count(), n as u64);
        assert_eq!(s.frame_bytes(), 72 + 48 * n as u64);
        assert_eq!(len, s.header_bytes() + frames as u64 * s.frame_bytes());
        assert_eq!(s.header_bytes() % 8, 0);
        assert_eq!(s.columns(), columns().as_slice());
        for k in (0..frames).rev() {
            let want = Owned::new(k, n);
            assert_eq!(s.time(k), Some(want.time));
            let f = s.read_frame(k).unwrap();
            assert_eq!(
                (f.time, f.step, f.structure_displacement),
                (want.time, want.step, want.disp)
            );
            assert_eq!(f.len(), n);
            for i in 0..n {
                // Offsets up to 750 m from the origin: f32 spacing 6.1e-5 m there.
                assert!((f.position(i) - want.pos[i]).abs().max_element() <= 3.1e-5);
                let close = |a: [f32; 3], b: DVec3| {
                    let a = DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
                    (a - b).abs().max_element() <= 6e-8 * b.abs().max_element()
                };
                assert!(close(f.velocities[i], want.vel[i]));
                assert!(close(f.angular_velocities[i], want.omega[i]));
                assert_eq!(f.diameters[i], want.dia[i] as f32);
                assert_eq!(f.bodies[i], want.body[i]);
                assert_eq!(f.broken_bonds[i], want.broken[i]);
            }
        }
        assert_eq!(s.frame_at(0.015), Some(1));
        assert_eq!(s.frame_at(-1.0), Some(0));
        assert_eq!(s.frame_at(9.0), Some(frames - 1));
        assert!(s.time(frames).is_none());
        let e = s.read_frame(frames).unwrap_err().to_string();
        assert!(e.contains("no frame 4"), "{e}");
    }

    #[test]
    fn a_resumed_writer_appends_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        store(dir.path(), 7, 5);
        let other = tempfile::tempdir().unwrap();
        let path = other.path().join(FILE_NAME);
        let mut w = FrameStoreWriter::create(&path, 7).unwrap();
        for k in 0..3 {
            w.write_frame(&Owned::new(k, 7).as_ref()).unwrap();
        }
        let mark = w.sync().unwrap();
        w.write_frame(&Owned::new(9, 7).as_ref()).unwrap(); // after the checkpoint
        drop(w);
        let mut w = FrameStoreWriter::reopen(&path, 7, mark).unwrap();
        for k in 3..5 {
            w.write_frame(&Owned::new(k, 7).as_ref()).unwrap();
        }
        w.finish().unwrap();
        for name in [FILE_NAME, INDEX_FILE_NAME] {
            assert_eq!(
                std::fs::read(dir.path().join(name)).unwrap(),
                std::fs::read(other.path().join(name)).unwrap(),
                "{name}"
            );
        }
        assert!(!crate::output::atomic::partial_path(&path).exists());
        let e = FrameStoreWriter::reopen(&path, 8, mark).unwrap_err();
        assert!(
            e.to_string().contains("does not fit frames of 8 particles"),
            "{e}"
        );
    }

    #[test]
    fn a_truncated_last_frame_is_ignored_with_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        let path = store(dir.path(), 10, 3);
        let bytes = std::fs::read(&path).unwrap();
        // Cut inside the last frame: the index still lists it.
        std::fs::write(&path, &bytes[..bytes.len() - 100]).unwrap();
        let mut s = FrameStore::open(&path).unwrap();
        assert_eq!(s.frame_count(), 2);
        assert_eq!(s.warnings().len(), 1);
        let w = &s.warnings()[0];
        assert!(
            w.contains("frames.bin") && w.contains("ends inside frame 2"),
            "{w}"
        );
        assert!(w.contains("452 of 552 bytes"), "{w}");
        s.read_frame(1).unwrap();
        // A frame written but not yet indexed, and a cut index entry.
        std::fs::write(&path, &bytes).unwrap();
        let idx = dir.path().join(INDEX_FILE_NAME);
        let ibytes = std::fs::read(&idx).unwrap();
        std::fs::write(&idx, &ibytes[..ibytes.len() - 5]).unwrap();
        let s = FrameStore::open(&path).unwrap();
        assert_eq!(s.frame_count(), 2);
        let all = s.warnings().join("\n");
        assert!(all.contains("frames.idx: ends inside entry 2"), "{all}");
        assert!(
            all.contains("1 complete frame(s) after the last indexed one"),
            "{all}"
        );
    }

    #[test]
    fn a_damaged_index_header_or_frame_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = store(dir.path(), 10, 3);
        let idx = dir.path().join(INDEX_FILE_NAME);
        let (bytes, ibytes) = (std::fs::read(&path).unwrap(), std::fs::read(&idx).unwrap());
        let err = |data: &[u8], index: &[u8]| -> String {
            std::fs::write(&path, data).unwrap();
            std::fs::write(&idx, index).unwrap();
            match FrameStore::open(&path) {
                Err(e) => e.to_string(),
                Ok(mut s) => (0..s.frame_count())
                    .find_map(|k| s.read_frame(k).err())
                    .map(|e| e.to_string())
                    .unwrap_or_default(),
            }
        };
        // The offset of entry 1 (at byte 32 of the index).
        let mut i = ibytes.clone();
        i[33] ^= 0x10;
        let e = err(&bytes, &i);
        assert!(
            e.contains("frames.idx")
                && e.contains("byte offset 32")
                && e.contains("entry 1")
                && e.contains("the index is damaged"),
            "{e}"
        );
        // The time of entry 2: a decreasing time, or one that differs from the frame's.
        let mut i = ibytes.clone();
        i[16 + 32 + 15] ^= 0x80;
        let e = err(&bytes, &i);
        assert!(
            e.contains("byte offset 56") && e.contains("entry 2 gives time"),
            "{e}"
        );
        let mut i = ibytes.clone();
        i[16 + 32 + 8] ^= 0x01;
        let e = err(&bytes, &i);
        assert!(
            e.contains("frame 2 (byte offset") && e.contains("index entry says"),
            "{e}"
        );
        let e = err(&bytes, b"ICEDEMCK something else");
        assert!(
            e.contains("frames.idx") && e.contains("not the index"),
            "{e}"
        );
        // The header.
        let mut d = bytes.clone();
        d[20] ^= 1; // the particle count
        let e = err(&d, &ibytes);
        assert!(
            e.contains("frames.bin") && e.contains("header checksum mismatch"),
            "{e}"
        );
        let mut d = bytes.clone();
        d[8] = 3;
        let e = err(&d, &ibytes);
        assert!(
            e.contains("byte offset 8: frame store format 3, this program reads formats 1 to 2"),
            "{e}"
        );
        let e = err(&bytes[..30], &ibytes);
        assert!(e.contains("ends inside its header"), "{e}");
        let e = err(b"PK\x03\x04", &ibytes);
        assert!(e.contains("not an IceDEM frame store"), "{e}");
        // A frame's bytes: the checksum catches it.
        std::fs::write(&path, &bytes).unwrap();
        std::fs::write(&idx, &ibytes).unwrap();
        let h = FrameStore::open(&path).unwrap();
        let (at, len) = (h.offset(1).unwrap() as usize, h.frame_bytes() as usize);
        assert_eq!(at as u64, h.header_bytes() + h.frame_bytes());
        let mut d = bytes.clone();
        d[at + 200] ^= 4;
        let e = err(&d, &ibytes);
        assert!(
            e.contains("frames.bin")
                && e.contains(&format!("frame 1 (byte offset {at})"))
                && e.contains("checksum mismatch"),
            "{e}"
        );
        let mut d = bytes.clone();
        d[at + len - 2] ^= 1; // the frame number
        let e = err(&d, &ibytes);
        assert!(e.contains("calls itself frame"), "{e}");
    }

    #[test]
    fn the_run_id_is_the_fnv_1a_hash_of_the_resolved_text() {
        // The reference values of 64-bit FNV-1a.
        assert_eq!(run_id(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(run_id("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(run_id("foobar"), 0x8594_4171_f739_67e8);
        assert_eq!(format_run_id(0xaf63_dc4c_8601_ec8c), "af63dc4c8601ec8c");
        assert_eq!(format_run_id(1), "0000000000000001");
        assert_eq!(
            parse_run_id("af63dc4c8601ec8c"),
            Some(0xaf63_dc4c_8601_ec8c)
        );
        for bad in [
            "",
            "af63dc4c8601ec8",
            "+f63dc4c8601ec8c",
            "af63dc4c8601ec8cc",
            "xyz",
        ] {
            assert_eq!(parse_run_id(bad), None, "{bad}");
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(FILE_NAME);
        let mut w = FrameStoreWriter::create_for_run(&path, 2, 0x0123_4567_89ab_cdef).unwrap();
        w.write_frame(&Owned::new(0, 2).as_ref()).unwrap();
        w.finish().unwrap();
        let s = FrameStore::open(&path).unwrap();
        assert_eq!((s.format(), s.run_id()), (2, Some(0x0123_4567_89ab_cdef)));
        assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    }

    /// Rewrites the store at `path` with `edit` applied to frame `k` (the writer recomputes
    /// every checksum, as someone altering the file would).
    fn rewrite(path: &Path, n: usize, frames: usize, edit: impl Fn(usize, &mut Owned)) {
        let mut w = FrameStoreWriter::create(path, n).unwrap();
        for k in 0..frames {
            let mut f = Owned::new(k, n);
            edit(k, &mut f);
            w.write_frame(&f.as_ref()).unwrap();
        }
        w.finish().unwrap();
    }

    /// The error of opening the store at `path` and reading every frame.
    fn first_error(path: &Path) -> String {
        match FrameStore::open(path) {
            Err(e) => e.to_string(),
            Ok(mut s) => (0..s.frame_count())
                .find_map(|k| s.read_frame(k).err())
                .map(|e| e.to_string())
                .unwrap_or_default(),
        }
    }

    #[test]
    fn impossible_values_are_errors_naming_frame_and_particle() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(FILE_NAME);
        type Edit = fn(&mut Owned);
        let cases: [(&str, Edit); 8] = [
            ("particle 3: position NaN", |f| f.pos[3].x = f64::NAN),
            ("particle 4: velocity 2.8 -0.7 inf", |f| f.vel[4].z = 1e300), // past f32
            ("particle 2: velocity", |f| f.vel[2].z = f64::INFINITY),
            ("particle 1: angular velocity", |f| f.omega[1].x = f64::NAN),
            ("particle 0: diameter -5 [m] is negative", |f| {
                f.dia[0] = -5.0
            }),
            ("particle 5: diameter NaN [m] is not finite", |f| {
                f.dia[5] = f64::NAN
            }),
            ("structure displacement NaN", |f| f.disp.x = f64::NAN),
            ("particle 0: position NaN NaN NaN", |f| {
                // Every position non-finite: the origin is 0 and the offsets carry the NaN.
                f.pos.iter_mut().for_each(|p| *p = DVec3::NAN)
            }),
        ];
        for (want, edit) in cases {
            rewrite(&path, 6, 3, |k, f| {
                if k == 1 {
                    edit(f)
                }
            });
            let e = first_error(&path);
            assert!(
                e.contains("frames.bin: frame 1 (byte offset") && e.contains(want),
                "{want}: {e}"
            );
        }
        // Diameter 0 is a particle removed by crushing: it reads.
        rewrite(&path, 6, 3, |_, f| f.dia[2] = 0.0);
        assert_eq!(first_error(&path), "");
        // Frame times that do not increase (equal, or decreasing).
        for t in [0.01, 0.005] {
            rewrite(&path, 6, 3, |k, f| {
                if k == 2 {
                    f.time = t
                }
            });
            let e = first_error(&path);
            assert!(
                e.contains("frames.idx")
                    && e.contains(&format!("entry 2 gives time {t} s after 0.01 s")),
                "{e}"
            );
        }
        rewrite(&path, 6, 3, |k, f| {
            if k == 0 {
                f.time = f64::NAN
            }
        });
        assert!(first_error(&path).contains("entry 0 gives time NaN s"));
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_as_either_file_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        store(dir.path(), 3, 2);
        for name in [INDEX_FILE_NAME, FILE_NAME] {
            let p = dir.path().join(name);
            std::fs::remove_file(&p).unwrap();
            let made = std::process::Command::new("mkfifo").arg(&p).status();
            if !made.is_ok_and(|s| s.success()) {
                return;
            }
            let e = FrameStore::open_in(dir.path()).unwrap_err().to_string();
            assert_eq!(
                e,
                format!("{} is a FIFO (named pipe), not a regular file", p.display())
            );
        }
    }

    /// A small deterministic generator (xorshift), so the fuzzing repeats.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    /// Opens the store and reads every frame; whether anything was reported.
    fn read_all(path: &Path) -> bool {
        match FrameStore::open(path) {
            Err(_) => true,
            Ok(mut s) => {
                let mut reported = !s.warnings().is_empty();
                for k in 0..s.frame_count() {
                    reported |= s.read_frame(k).is_err();
                }
                reported
            }
        }
    }

    #[test]
    fn no_damage_makes_the_reader_panic_and_every_one_is_reported() {
        let dir = tempfile::tempdir().unwrap();
        let path = store(dir.path(), 6, 3);
        let idx = dir.path().join(INDEX_FILE_NAME);
        let (bytes, ibytes) = (std::fs::read(&path).unwrap(), std::fs::read(&idx).unwrap());
        assert!(!read_all(&path), "the intact store reads without a report");
        // Every truncation of either file.
        for cut in 0..bytes.len() {
            std::fs::write(&path, &bytes[..cut]).unwrap();
            assert!(read_all(&path), "data cut at {cut}");
        }
        std::fs::write(&path, &bytes).unwrap();
        for cut in 0..ibytes.len() {
            std::fs::write(&idx, &ibytes[..cut]).unwrap();
            assert!(read_all(&path), "index cut at {cut}");
        }
        // Random byte flips in either file.
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for _ in 0..1000 {
            let (mut d, mut i) = (bytes.clone(), ibytes.clone());
            let flips = 1 + rng.next() % 3;
            let mut done: Vec<(bool, usize)> = Vec::new();
            for _ in 0..flips {
                let in_index = rng.next() % 4 == 0;
                let target = if in_index { &mut i } else { &mut d };
                let at = (rng.next() % target.len() as u64) as usize;
                if !done.contains(&(in_index, at)) {
                    target[at] ^= 1 + (rng.next() % 255) as u8;
                    done.push((in_index, at));
                }
            }
            std::fs::write(&path, &d).unwrap();
            std::fs::write(&idx, &i).unwrap();
            assert!(read_all(&path), "flips went unreported");
        }
        // Garbage of every small length, and a header announcing a huge store.
        for len in 0..64 {
            let junk: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
            std::fs::write(&path, &junk).unwrap();
            assert!(read_all(&path));
        }
        // A valid header announcing 2^40 particles per frame: nothing is allocated for them.
        assert!(header(u64::MAX / 48, 0).is_err());
        let h = header(1 << 40, 0).unwrap();
        std::fs::write(&path, &h).unwrap();
        let mut i = index_header(FORMAT, crc32fast::hash(&h[..h.len() - 4])).to_vec();
        i.extend_from_slice(&(h.len() as u64).to_le_bytes());
        i.extend_from_slice(&0f64.to_le_bytes());
        std::fs::write(&idx, &i).unwrap();
        let s = FrameStore::open(&path).unwrap();
        assert_eq!((s.frame_count(), s.warnings().len()), (0, 1));
        // A header length past the file.
        let mut h = bytes[..16].to_vec();
        h[12..16].copy_from_slice(&MAX_HEADER.to_le_bytes());
        std::fs::write(&path, &h).unwrap();
        assert!(read_all(&path));
    }
}
