//! `checkpoint.bin`: the whole state of a run, so `icedem run --resume DIR` continues it with
//! the same bits as an uninterrupted run (SPEC §8, DESIGN.md "Checkpoints").
//!
//! Layout (little-endian):
//!
//! | bytes | content |
//! |-------|---------|
//! | 8 | magic `ICEDEMCK` |
//! | 4 | format version ([`FORMAT`]) |
//! | 4 + n | program version (length, UTF-8) |
//! | … | payload: [`Checkpoint`] in postcard encoding |
//! | 8 | trailer: payload length |
//! | 4 | trailer: CRC-32 (IEEE) of the payload |
//!
//! The program version sits outside the payload, so a checkpoint of another version is
//! refused by name even when its payload layout differs. The payload is streamed from the
//! running state (no copy of it in memory) and its length and CRC follow it. The file is
//! written atomically (`.tmp`, sync, rename): a kill during the write leaves the previous
//! checkpoint intact.
//! postcard is a maintained serde format with a stable, documented wire format; the CRC is
//! crc32fast's.

use super::driver::{CheckpointParts, Snapshot};
use super::RunError;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// First bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"ICEDEMCK";
/// Version of the layout and payload; raised when either changes.
pub const FORMAT: u32 = 3;
/// The file name in the results folder.
pub const FILE_NAME: &str = "checkpoint.bin";

/// The payload of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The resolved scenario (`scenario.resolved.toml`) the run was built from.
    pub scenario: String,
    /// The run's state.
    pub snapshot: Snapshot,
}

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file is not a checkpoint.
    #[error("{path}: not an IceDEM checkpoint (the file does not start with {magic:?})", magic = String::from_utf8_lossy(MAGIC))]
    NotACheckpoint {
        /// The file.
        path: String,
    },
    /// The file starts as a checkpoint but ends inside its header.
    #[error("{path}: truncated ({len} bytes; the checkpoint's header alone is longer): the file was cut or damaged")]
    TruncatedHeader {
        /// The file.
        path: String,
        /// Its length [bytes].
        len: usize,
    },
    /// Another layout version.
    #[error("{path}: checkpoint format {found}, this program reads format {FORMAT}")]
    Format {
        /// The file.
        path: String,
        /// Its format version.
        found: u32,
    },
    /// Written by another program version.
    #[error("{path}: written by IceDEM {found}, this is IceDEM {this}; a run resumes only with the version that started it")]
    Version {
        /// The file.
        path: String,
        /// Its program version.
        found: String,
        /// This program's version.
        this: String,
    },
    /// The payload is not as long as its trailer says: the file was cut or damaged.
    #[error("{path}: truncated or damaged ({got} bytes of payload, its trailer says {expected})")]
    Truncated {
        /// The file.
        path: String,
        /// Bytes present.
        got: u64,
        /// Bytes announced.
        expected: u64,
    },
    /// The checksum does not match: the file was damaged.
    #[error("{path}: checksum mismatch (stored {stored:08x}, computed {computed:08x}): the file is damaged")]
    Checksum {
        /// The file.
        path: String,
        /// Stored CRC.
        stored: u32,
        /// CRC of the payload read.
        computed: u32,
    },
    /// The payload does not decode.
    #[error("{path}: the state does not decode ({message})")]
    Decode {
        /// The file.
        path: String,
        /// postcard's message.
        message: String,
    },
}

/// Passes bytes on and keeps their count and CRC, and the first write error: postcard
/// reports any failure of its writer as "the serialize buffer is full", which would hide a
/// full disk behind a message about buffers (issue 22, item 9).
struct Counting<'w> {
    inner: &'w mut dyn Write,
    len: u64,
    crc: crc32fast::Hasher,
    failed: Option<std::io::Error>,
}

impl<'w> Counting<'w> {
    fn new(inner: &'w mut dyn Write) -> Self {
        Counting {
            inner,
            len: 0,
            crc: crc32fast::Hasher::new(),
            failed: None,
        }
    }

    /// postcard's result with the writer's own error in place of postcard's, when there was one.
    fn lift<T>(&mut self, r: Result<T, postcard::Error>) -> std::io::Result<()> {
        match r {
            Ok(_) => Ok(()),
            Err(e) => Err(self
                .failed
                .take()
                .unwrap_or_else(|| std::io::Error::other(format!("encoding the checkpoint: {e}")))),
        }
    }
}

impl Write for Counting<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = match self.inner.write(buf) {
            Ok(n) => n,
            Err(e) => {
                if self.failed.is_none() {
                    self.failed = Some(std::io::Error::new(e.kind(), e.to_string()));
                }
                return Err(e);
            }
        };
        self.crc.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Streams a checkpoint of `parts`, a run of the resolved `scenario`, into `w`. A postcard
/// struct is its fields one after the other, so writing the scenario, the backend's state,
/// the driver's and the sinks' in turn gives the encoding of [`Checkpoint`].
pub fn encode_into(
    w: &mut dyn Write,
    scenario: &str,
    parts: &mut CheckpointParts,
) -> std::io::Result<()> {
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    w.write_all(MAGIC)?;
    w.write_all(&FORMAT.to_le_bytes())?;
    w.write_all(&(version.len() as u32).to_le_bytes())?;
    w.write_all(version)?;
    let mut c = Counting::new(w);
    let r = postcard::to_io(scenario, &mut c).map(|_| ());
    c.lift(r)?;
    // The backends encode with postcard too: their writer's error, not theirs, is the cause.
    if let Err(e) = parts.backend.write_state(&mut c) {
        return Err(c.failed.take().unwrap_or(e));
    }
    let r = postcard::to_io(parts.driver, &mut c).map(|_| ());
    c.lift(r)?;
    let r = postcard::to_io(&parts.sinks, &mut c).map(|_| ());
    c.lift(r)?;
    let (len, crc) = (c.len, c.crc.finalize());
    w.write_all(&len.to_le_bytes())?;
    w.write_all(&crc.to_le_bytes())
}

/// Bytes the engine's state of `sim` takes in a checkpoint now [bytes] (the header, the
/// scenario and the outputs' states, a few kilobytes, aside). It grows with the contact
/// pairs as the ice breaks.
pub fn engine_bytes(backend: &mut dyn crate::model::backend::Backend) -> u64 {
    let mut sink = std::io::sink();
    let mut c = Counting::new(&mut sink);
    match backend.write_state(&mut c) {
        Ok(()) => c.len,
        Err(_) => 0,
    }
}

/// Writes a checkpoint to `path` atomically: the previous checkpoint stays until the new
/// one is complete. A full disk is said as such, with the space needed and free.
pub fn write(path: &Path, scenario: &str, parts: &mut CheckpointParts) -> Result<(), RunError> {
    match crate::output::atomic::write_atomic_with(path, |w| encode_into(w, scenario, parts)) {
        Ok(()) => Ok(()),
        Err(e) if is_disk_full(&e) => {
            let sinks: usize = parts.sinks.iter().map(|(n, b)| n.len() + b.len()).sum();
            let needed = engine_bytes(parts.backend) + (scenario.len() + sinks) as u64 + 64;
            let folder = path.parent().unwrap_or(Path::new("."));
            Err(RunError::NoSpace {
                path: path.to_path_buf(),
                needed,
                free: fs4::available_space(folder).ok(),
                kept: path.is_file(),
            })
        }
        Err(e) => Err(super::io_err(path)(e)),
    }
}

/// Whether `e` is "no space left on device" (or a quota exceeded).
pub(crate) fn is_disk_full(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
    )
}

/// Reads and checks a checkpoint's bytes (`path` only names it in errors).
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
    let name = path.display().to_string();
    let mut at = 0usize;
    let mut take = |n: usize| -> Option<&[u8]> {
        let s = bytes.get(at..at.checked_add(n)?)?;
        at += n;
        Some(s)
    };
    let not_ckpt = || CheckpointError::NotACheckpoint { path: name.clone() };
    if take(8) != Some(MAGIC.as_slice()) {
        // A file cut inside the magic that begins as it should is a truncated checkpoint.
        if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) && !bytes.is_empty() {
            return Err(CheckpointError::TruncatedHeader {
                path: name,
                len: bytes.len(),
            });
        }
        return Err(not_ckpt());
    }
    // From here on the file is ours; a short read is a cut, not another kind of file.
    let not_ckpt = || CheckpointError::TruncatedHeader {
        path: name.clone(),
        len: bytes.len(),
    };
    let u32_at = |s: Option<&[u8]>| s.and_then(|s| s.try_into().ok()).map(u32::from_le_bytes);
    let format = u32_at(take(4)).ok_or_else(not_ckpt)?;
    if format != FORMAT {
        return Err(CheckpointError::Format {
            path: name,
            found: format,
        });
    }
    let vlen = u32_at(take(4)).ok_or_else(not_ckpt)? as usize;
    let version = take(vlen).ok_or_else(not_ckpt)?;
    let version = String::from_utf8_lossy(version).into_owned();
    if version != env!("CARGO_PKG_VERSION") {
        return Err(CheckpointError::Version {
            path: name,
            found: version,
            this: env!("CARGO_PKG_VERSION").into(),
        });
    }
    let rest = &bytes[at..];
    if rest.len() < 12 {
        return Err(CheckpointError::Truncated {
            path: name,
            got: rest.len() as u64,
            expected: 12,
        });
    }
    let (payload, trailer) = rest.split_at(rest.len() - 12);
    let len = u64::from_le_bytes(trailer[..8].try_into().unwrap_or_default());
    let stored = u32::from_le_bytes(trailer[8..].try_into().unwrap_or_default());
    if payload.len() as u64 != len {
        return Err(CheckpointError::Truncated {
            path: name,
            got: payload.len() as u64,
            expected: len,
        });
    }
    let computed = crc32fast::hash(payload);
    if computed != stored {
        return Err(CheckpointError::Checksum {
            path: name,
            stored,
            computed,
        });
    }
    postcard::from_bytes(payload).map_err(|e| CheckpointError::Decode {
        path: name,
        message: e.to_string(),
    })
}

/// Reads the checkpoint at `path`.
pub fn read(path: &Path) -> Result<Checkpoint, RunError> {
    let bytes = crate::files::read_regular(path).map_err(super::io_err(path))?;
    Ok(decode(path, &bytes)?)
}

#[cfg(test)]
mod tests {
    // Rule: a checkpoint reads back to the same state, and any other file is refused with its reason.
    use super::*;
    use crate::engine::Simulation;
    use crate::run::driver::{CheckpointParts, DriverState, Snapshot};
    use crate::run::guard::Guard;

    fn level_cone() -> crate::scenario::Scenario {
        crate::calibrate::default_scenario().unwrap()
    }

    /// A level-cone state 20 steps in, its owned copy, and its checkpoint bytes.
    fn snapshot() -> (String, Snapshot, Vec<u8>) {
        let s = level_cone();
        let model = crate::assemble::build(&s).unwrap();
        let mut sim = Simulation::new(&model, 1).unwrap();
        sim.run(20, |_, _| {});
        let driver = DriverState {
            sums: Default::default(),
            run: Default::default(),
            guard: Guard::new(&sim),
            wall_s: 1.5,
        };
        let sinks = vec![("ice_force".to_string(), vec![1u8, 2, 3])];
        let scenario = crate::scenario::resolved_toml(&s);
        let mut bytes = Vec::new();
        let mut parts = CheckpointParts {
            backend: &mut sim,
            driver: &driver,
            sinks: sinks.clone(),
        };
        encode_into(&mut bytes, &scenario, &mut parts).unwrap();
        // The engine's part as its own encoding reads it back; it must be the state itself.
        let engine: crate::model::state::EngineState =
            postcard::from_bytes(&postcard::to_stdvec(&sim.state_ref()).unwrap()).unwrap();
        assert_eq!(engine.step, 20);
        assert!(engine.position == sim.position && engine.velocity == sim.velocity);
        assert_eq!(engine.time.to_bits(), sim.time.to_bits());
        let snap = Snapshot {
            engine,
            driver,
            sinks,
        };
        (scenario, snap, bytes)
    }

    #[test]
    fn round_trip_and_refusals() {
        let (scenario, snap, bytes) = snapshot();
        let p = Path::new("run/checkpoint.bin");
        let back = decode(p, &bytes).unwrap();
        assert_eq!(back.scenario, scenario);
        assert!(back.snapshot == snap, "the state reads back bit for bit");

        let e = decode(p, b"PK\x03\x04 a zip file").unwrap_err().to_string();
        assert!(e.contains("not an IceDEM checkpoint"), "{e}");
        let mut other = bytes.clone();
        other[8] = 9;
        let e = decode(p, &other).unwrap_err().to_string();
        assert!(
            e.contains(&format!(
                "checkpoint format 9, this program reads format {FORMAT}"
            )),
            "{e}"
        );
        // The version string follows the 4-byte length at offset 12.
        let mut other = bytes.clone();
        other[16] = b'7';
        let e = decode(p, &other).unwrap_err().to_string();
        assert!(
            e.contains("written by IceDEM 7")
                && e.contains("only with the version that started it"),
            "{e}"
        );
        let e = decode(p, &bytes[..bytes.len() - 10])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated or damaged"), "{e}");
        let mut other = bytes.clone();
        let mid = other.len() / 2;
        other[mid] ^= 1;
        let e = decode(p, &other).unwrap_err().to_string();
        assert!(e.contains("checksum mismatch"), "{e}");
        assert!(decode(p, &bytes[..5]).is_err());
        // Cut inside the header (issue 22, item 9): it starts with ICEDEMCK, so it is a
        // truncated checkpoint, not another kind of file.
        for n in [5, 8, 12, 16, 20] {
            let e = decode(p, &bytes[..n]).unwrap_err().to_string();
            assert!(
                e.contains(&format!("truncated ({n} bytes;")) && !e.contains("does not start"),
                "{n}: {e}"
            );
        }
    }

    /// A writer that takes `room` bytes and then fails as a full disk does.
    struct FullDisk {
        room: usize,
    }

    impl Write for FullDisk {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.room == 0 {
                return Err(std::io::Error::from(std::io::ErrorKind::StorageFull));
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_disk_is_reported_as_one() {
        // postcard reports a failing writer as "the serialize buffer is full"; the writer's
        // own error must come through, at every point of the file.
        let s = level_cone();
        let model = crate::assemble::build(&s).unwrap();
        let mut sim = Simulation::new(&model, 1).unwrap();
        let driver = DriverState {
            sums: Default::default(),
            run: Default::default(),
            guard: Guard::new(&sim),
            wall_s: 0.0,
        };
        let scenario = crate::scenario::resolved_toml(&s);
        let total = {
            let mut all = Vec::new();
            let mut parts = CheckpointParts {
                backend: &mut sim,
                driver: &driver,
                sinks: vec![("bonds".into(), vec![7u8; 300])],
            };
            encode_into(&mut all, &scenario, &mut parts).unwrap();
            all.len()
        };
        for room in [
            0,
            10,
            100,
            scenario.len() + 40,
            total / 2,
            total - 20,
            total - 1,
        ] {
            let mut parts = CheckpointParts {
                backend: &mut sim,
                driver: &driver,
                sinks: vec![("bonds".into(), vec![7u8; 300])],
            };
            let e = encode_into(&mut FullDisk { room }, &scenario, &mut parts).unwrap_err();
            assert!(is_disk_full(&e), "room {room}: {e}");
        }
        let msg = RunError::NoSpace {
            path: "r/checkpoint.bin".into(),
            needed: 12_000_000,
            free: Some(4096),
            kept: true,
        }
        .to_string();
        assert!(
            msg.starts_with("r/checkpoint.bin: no space left on device (needed about 12")
                && msg.contains("the previous checkpoint is kept"),
            "{msg}"
        );
    }

    #[test]
    fn a_failed_write_keeps_the_previous_checkpoint() {
        let (scenario, _, bytes) = snapshot();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(FILE_NAME);
        std::fs::write(&path, &bytes).unwrap();
        let r = crate::output::atomic::write_atomic_with(&path, |w| {
            w.write_all(&bytes[..100])?;
            Err(std::io::Error::from(std::io::ErrorKind::StorageFull))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        assert_eq!(decode(&path, &bytes).unwrap().scenario, scenario);
        assert!(!crate::output::atomic::tmp_path(&path).exists());
    }

    #[test]
    fn a_state_of_another_model_is_refused() {
        let (_, snap, _) = snapshot();
        let mut s = level_cone();
        if let Some(level) = s.ice.level.as_mut() {
            level.length *= 0.5;
        }
        let model = crate::assemble::build(&s).unwrap();
        let mut sim = Simulation::new(&model, 1).unwrap();
        let e = sim.restore_state(snap.engine).unwrap_err().to_string();
        assert!(
            e.contains("does not fit this model") && e.contains("particles"),
            "{e}"
        );
    }
}
