//! What the player plays: a results folder (its binary frame store, the structure mesh from
//! the head of its `ANIMATION_3D.DAT`, the time histories, the bond breaks), its `frames.bin`
//! named as a file (the same), an `ANIMATION_3D.DAT` file on its own, or a frame store of
//! another name on its own. A file is told by its first bytes, not its name; one that is
//! neither is refused saying what is expected. Anything but a folder or a regular file (a
//! FIFO, a device) is refused before it is opened, and a folder's frame store must be the
//! one of the folder's run ([`FrameStore::open_in`]).
//!
//! A folder's frames are streamed: the store's header and index are in memory, one frame at
//! a time is read ([`Results::read_frame`]). A DAT file is text with no index, so it is read
//! whole (about 240 bytes per particle per frame); the frame store is the format for big
//! runs. A folder still being written is followed: [`Results::refresh`] reopens the store's
//! index when it has grown.
//!
//! The crushed fraction needs each particle's diameter at the start of the run
//! ([`Results::initial_diameters`]). A frame store has it in its frame 0: a run writes that
//! frame before its first step (and a resumed run appends to the same store), every frame
//! holds every particle in its slot (a particle's id is its index; a removed one keeps its
//! slot with diameter 0), so frame 0's diameters are d0 in every frame's order. A DAT frame
//! lists only the particles it holds (a removed one is left out), by id, so d0 is taken by id
//! from the file's first frame: the start of the run for a file of `icedem run`; for a DAT
//! whose first frame is not the start of its run the fraction is relative to that frame, and
//! a particle whose id is not in the first frame has none.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use glam::DVec3;
use icedem::model::Model;
use icedem::output::frame_store::{Frame, FrameRef};
use icedem::output::plots::{result_figures, Figure};
use icedem::output::{
    read_animation, read_animation_structure, read_csv, Animation, FrameStore, OutputError, Table,
};
use icedem::physics::wave::WaveKinematics;
use icedem::run::folder;

/// Why a results folder or file cannot be played.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// A file is missing, damaged or of another format.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The path holds neither a results folder nor a DAT file.
    #[error("{path}: {why}")]
    NotResults {
        /// The path given.
        path: PathBuf,
        /// What is missing, in words.
        why: String,
    },
    /// A frame number past the end.
    #[error("frame {frame} does not exist: there are {count} frames")]
    NoFrame {
        /// The frame asked for.
        frame: usize,
        /// Frames available.
        count: usize,
    },
}

/// One bond break: where and when, and its mode (`bond_breaks.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Break {
    /// Time of the break [s].
    pub time: f64,
    /// The bond's midpoint at the break [m].
    pub position: DVec3,
    /// 1 tension, 2 shear, 3 compression, 4 crushing (`bond_breaks.csv`'s `mode`).
    pub mode: u8,
}

enum Frames {
    /// The store and the diameters of its frame 0 [m]: taken at the first frame read (`None`
    /// before), or why frame 0 could not be read.
    Store(FrameStore, Option<Result<Vec<f32>, String>>),
    /// The frames and the diameter of each particle id in the first frame [m].
    Dat(Animation, HashMap<u32, f32>),
    /// A built model before it runs: one frame at t = 0.
    Model(Frame),
}

/// A results folder or DAT file opened for playing.
pub struct Results {
    path: PathBuf,
    frames: Frames,
    /// The structure's nodes at rest [m].
    pub vertices: Vec<DVec3>,
    /// The structure's triangles (0-based node indices).
    pub triangles: Vec<[u32; 3]>,
    /// Time histories (ice force, broken bonds, structure motion), as `icedem plot` draws them.
    pub figures: Vec<Figure>,
    /// Bond breaks in time order (empty for a DAT file on its own).
    pub breaks: Vec<Break>,
    /// Panel pressures (`panels.csv`: `time_s`, then one column per panel [Pa]), if any.
    pub panels: Option<Table>,
    /// The scenario's regular wave and its start-up ramp [s], if it has one (from
    /// `scenario.resolved.toml`): the water is drawn as its surface.
    pub wave: Option<(WaveKinematics, f64)>,
    /// What the readers noticed (an unfinished run, a skipped last frame), for the user.
    pub warnings: Vec<String>,
    /// When the frame index was last read, to notice that it grew.
    index_stamp: Option<(u64, SystemTime)>,
}

impl Results {
    /// Opens a results folder, its `frames.bin`, an `ANIMATION_3D.DAT` file or a frame store
    /// of another name (module docs).
    pub fn open(path: &Path) -> Result<Results, SourceError> {
        let io = |e: std::io::Error| {
            SourceError::Output(OutputError::Io {
                path: path.to_path_buf(),
                source: e,
            })
        };
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => return Self::open_folder(path),
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(SourceError::NotResults {
                    path: path.to_path_buf(),
                    why: "no such file or folder".into(),
                })
            }
            Err(e) => return Err(io(e)),
        }
        let mut head = Vec::with_capacity(64);
        {
            use std::io::Read;
            let f = icedem::files::open_regular(path).map_err(io)?;
            f.take(64).read_to_end(&mut head).map_err(io)?;
        }
        let store_magic = icedem::output::frame_store::MAGIC;
        let dat_magic = icedem::output::animation::MAGIC_STEM.as_bytes();
        if head.starts_with(store_magic) {
            if own_name(path) {
                // The folder's own store is played with the rest of its folder.
                let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
                Self::open_folder(dir.unwrap_or(Path::new(".")))
            } else {
                Self::open_store_alone(path)
            }
        } else if head.starts_with(dat_magic) {
            Self::open_dat(path)
        } else {
            Err(SourceError::NotResults {
                path: path.to_path_buf(),
                why: format!(
                    "expected a results folder of `icedem run`, an {} file or a {} file; this file is none of them",
                    folder::DAT,
                    folder::FRAME_STORE
                ),
            })
        }
    }

    fn open_folder(dir: &Path) -> Result<Results, SourceError> {
        // `exists`, not `is_file`: a FIFO named frames.bin is refused by the store's reader
        // as what it is, not taken for a missing store.
        let has_store = dir.join(folder::FRAME_STORE).exists()
            || icedem::output::atomic::partial_path(&dir.join(folder::FRAME_STORE)).exists();
        if !has_store {
            return Err(SourceError::NotResults {
                path: dir.to_path_buf(),
                why: format!(
                    "no {} here: not a results folder of `icedem run` (or one written before \
                     the frame store existed; open its {} instead)",
                    folder::FRAME_STORE,
                    folder::DAT
                ),
            });
        }
        let store = FrameStore::open_in(dir)?;
        let mut warnings: Vec<String> = store.warnings().to_vec();
        let (vertices, triangles) = match find_file(dir, folder::DAT) {
            Some(dat) => {
                let a = read_animation_structure(&dat)?;
                (a.vertices, a.triangles)
            }
            None => {
                warnings.push(format!(
                    "{}: no {} to take the structure's mesh from; the structure is not drawn",
                    dir.display(),
                    folder::DAT
                ));
                (Vec::new(), Vec::new())
            }
        };
        let figures = match result_figures(dir) {
            Ok((f, w)) => {
                warnings.extend(w);
                f.into_iter().map(|(f, _)| f).collect()
            }
            Err(e) => {
                warnings.push(format!("no time histories: {e}"));
                Vec::new()
            }
        };
        let breaks = match find_file(dir, folder::BREAKS) {
            Some(p) => read_breaks(&p).unwrap_or_else(|e| {
                warnings.push(format!("bond breaks not shown: {e}"));
                Vec::new()
            }),
            None => Vec::new(),
        };
        let panels = match find_file(dir, folder::PANELS) {
            Some(p) => read_csv(&p)
                .map_err(|e| warnings.push(format!("panel pressures not shown: {e}")))
                .ok(),
            None => None,
        };
        let wave = match find_file(dir, folder::RESOLVED) {
            Some(p) => match icedem::scenario::load(&p) {
                Ok(s) => icedem::assemble::wave(&s),
                Err(e) => {
                    warnings.push(format!("the water is drawn still: {e}"));
                    None
                }
            },
            None => None,
        };
        let mut r = Results {
            path: dir.to_path_buf(),
            frames: Frames::Store(store, None),
            vertices,
            triangles,
            figures,
            breaks,
            panels,
            wave,
            warnings,
            index_stamp: None,
        };
        r.index_stamp = r.index_stamp_now();
        Ok(r)
    }

    /// A frame store file of another name than a folder's: its frames only (no structure,
    /// no time histories, no check against a folder's run).
    fn open_store_alone(path: &Path) -> Result<Results, SourceError> {
        let store = FrameStore::open(path)?;
        let mut warnings: Vec<String> = store.warnings().to_vec();
        warnings.push(format!(
            "{}: a frame store on its own (not a results folder's {}): the structure and the time histories are not shown",
            path.display(),
            folder::FRAME_STORE
        ));
        Ok(Results {
            path: path.to_path_buf(),
            frames: Frames::Store(store, None),
            vertices: Vec::new(),
            triangles: Vec::new(),
            figures: Vec::new(),
            breaks: Vec::new(),
            panels: None,
            wave: None,
            warnings,
            index_stamp: None,
        })
    }

    fn open_dat(path: &Path) -> Result<Results, SourceError> {
        let a = read_animation(path)?;
        let initial = a.frames.first().map_or_else(HashMap::new, |f| {
            f.ids
                .iter()
                .zip(&f.diameters)
                .map(|(&id, &d)| (id, d as f32))
                .collect()
        });
        Ok(Results {
            path: path.to_path_buf(),
            vertices: a.vertices.clone(),
            triangles: a.triangles.clone(),
            frames: Frames::Dat(a, initial),
            figures: Vec::new(),
            breaks: Vec::new(),
            panels: None,
            wave: None,
            warnings: Vec::new(),
            index_stamp: None,
        })
    }

    /// The built model of a scenario as one frame at t = 0 (its particles at their start, the
    /// structure mesh at rest, the scenario's wave): the editor's preview. `path` is the
    /// scenario file, for messages.
    pub fn of_model(model: &Model, wave: Option<(WaveKinematics, f64)>, path: &Path) -> Results {
        let p = &model.particles;
        let d3 = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        let positions: Vec<DVec3> = p.iter().map(|q| q.position).collect();
        let origin = FrameRef {
            time: 0.0,
            step: 0,
            structure_displacement: DVec3::ZERO,
            positions: &positions,
            velocities: &[],
            angular_velocities: &[],
            diameters: &[],
            bodies: &[],
            broken_bonds: &[],
        }
        .origin();
        let frame = Frame {
            time: 0.0,
            step: 0,
            structure_displacement: DVec3::ZERO,
            origin,
            positions: positions.iter().map(|&x| d3(x - origin)).collect(),
            velocities: p.iter().map(|q| d3(q.velocity)).collect(),
            angular_velocities: vec![[0.0; 3]; p.len()],
            diameters: p.iter().map(|q| (2.0 * q.radius) as f32).collect(),
            bodies: p.iter().map(|q| q.body).collect(),
            broken_bonds: vec![0; p.len()],
        };
        Results {
            path: path.to_path_buf(),
            vertices: model.mesh.vertices.clone(),
            triangles: model.mesh.triangles.clone(),
            frames: Frames::Model(frame),
            figures: Vec::new(),
            breaks: Vec::new(),
            panels: None,
            wave,
            warnings: Vec::new(),
            index_stamp: None,
        }
    }

    /// The folder or file opened.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether this is a results folder (with time histories) rather than a DAT file.
    pub fn is_folder(&self) -> bool {
        matches!(self.frames, Frames::Store(..))
    }

    /// Frames available now.
    pub fn frame_count(&self) -> usize {
        match &self.frames {
            Frames::Store(s, _) => s.frame_count(),
            Frames::Dat(a, _) => a.frames.len(),
            Frames::Model(_) => 1,
        }
    }

    /// Particles per frame (of the first frame for a DAT file).
    pub fn particle_count(&self) -> u64 {
        match &self.frames {
            Frames::Store(s, _) => s.particle_count(),
            Frames::Dat(a, _) => a.frames.first().map_or(0, |f| f.ids.len() as u64),
            Frames::Model(f) => f.len() as u64,
        }
    }

    /// Time of frame `k` [s].
    pub fn time(&self, k: usize) -> Option<f64> {
        match &self.frames {
            Frames::Store(s, _) => s.time(k),
            Frames::Dat(a, _) => a.frames.get(k).map(|f| f.time),
            Frames::Model(f) => (k == 0).then_some(f.time),
        }
    }

    /// The last frame at or before `time` (the first frame for earlier times).
    pub fn frame_at(&self, time: f64) -> Option<usize> {
        match &self.frames {
            Frames::Store(s, _) => s.frame_at(time),
            Frames::Dat(a, _) => {
                if a.frames.is_empty() {
                    return None;
                }
                let k = a.frames.partition_point(|f| f.time <= time);
                Some(k.saturating_sub(1))
            }
            Frames::Model(_) => Some(0),
        }
    }

    /// Reads frame `k` into `frame`.
    pub fn read_frame(&mut self, k: usize, frame: &mut Frame) -> Result<(), SourceError> {
        let count = self.frame_count();
        if k >= count {
            return Err(SourceError::NoFrame { frame: k, count });
        }
        match &mut self.frames {
            Frames::Store(s, d0) => {
                s.read_frame_into(k, frame)?;
                // Frame 0's diameters are the start of the run's (module docs); taken once,
                // from the frame just read when it is frame 0 (the player and the pictures
                // read it first), so opening costs no extra read.
                if d0.is_none() {
                    *d0 = Some(if k == 0 {
                        Ok(frame.diameters.clone())
                    } else {
                        s.read_frame(0)
                            .map(|f| f.diameters)
                            .map_err(|e| e.to_string())
                    });
                }
            }
            Frames::Dat(a, _) => dat_frame(&a.frames[k], frame),
            Frames::Model(f) => frame.clone_from(f),
        }
        Ok(())
    }

    /// The diameters at the start of the run [m] of the particles of frame `k`, in the order
    /// of its particles as [`Results::read_frame`] gives them: what the crushed fraction
    /// compares with (module docs: how each source knows them). A frame store knows them
    /// once a frame has been read; where they are not known, why (frame 0 cannot be read, no
    /// frame `k`). A particle of a DAT frame whose id the first frame lacks has NaN.
    pub fn initial_diameters(&self, k: usize) -> Result<Cow<'_, [f32]>, String> {
        let count = self.frame_count();
        if k >= count {
            return Err(format!(
                "frame {k} does not exist: there are {count} frames"
            ));
        }
        match &self.frames {
            Frames::Store(_, None) => {
                Err("no frame has been read yet to take the start of the run from".into())
            }
            Frames::Store(_, Some(Ok(d0))) => Ok(Cow::Borrowed(d0)),
            Frames::Store(_, Some(Err(e))) => Err(format!(
                "the diameters at the start of the run are frame 0's, which cannot be read: {e}"
            )),
            Frames::Dat(a, d0) => Ok(Cow::Owned(
                a.frames[k]
                    .ids
                    .iter()
                    .map(|id| d0.get(id).copied().unwrap_or(f32::NAN))
                    .collect(),
            )),
            Frames::Model(f) => Ok(Cow::Borrowed(&f.diameters)),
        }
    }

    /// Breaks up to `time` [s].
    pub fn breaks_until(&self, time: f64) -> &[Break] {
        let n = self.breaks.partition_point(|b| b.time <= time);
        &self.breaks[..n]
    }

    fn index_stamp_now(&self) -> Option<(u64, SystemTime)> {
        let Frames::Store(s, _) = &self.frames else {
            return None;
        };
        let m = std::fs::metadata(s.index_path()).ok()?;
        Some((m.len(), m.modified().ok()?))
    }

    /// For a folder still being written: reopens the frame store and the time histories when
    /// the index has changed (grown, or renamed at the end of the run). Returns whether
    /// anything new was read. A store that fails to reopen keeps the frames already open.
    pub fn refresh(&mut self) -> bool {
        let Frames::Store(..) = &self.frames else {
            return false;
        };
        let done = self.path.join(folder::FRAME_INDEX).is_file();
        let stamp = self.index_stamp_now();
        let renamed = done
            && matches!(&self.frames, Frames::Store(s, _) if !s.index_path().ends_with(folder::FRAME_INDEX));
        if stamp == self.index_stamp && !renamed {
            return false;
        }
        let Ok(store) = FrameStore::open_in(&self.path) else {
            return false;
        };
        let grew = store.frame_count() != self.frame_count() || renamed;
        // Frame 0 does not change as the store grows: its diameters are kept.
        let initial = match &mut self.frames {
            Frames::Store(_, Some(Ok(d0))) => Some(Ok(std::mem::take(d0))),
            _ => None,
        };
        self.frames = Frames::Store(store, initial);
        self.index_stamp = self.index_stamp_now();
        if let Ok((f, _)) = result_figures(&self.path) {
            self.figures = f.into_iter().map(|(f, _)| f).collect();
        }
        if let Some(p) = find_file(&self.path, folder::BREAKS) {
            if let Ok(b) = read_breaks(&p) {
                self.breaks = b;
            }
        }
        grew
    }
}

/// `dir/name`, else its `.partial` file of an unfinished run. Whatever the path is (a FIFO
/// too): the reader refuses what is not a regular file, saying what it is.
fn find_file(dir: &Path, name: &str) -> Option<PathBuf> {
    let done = dir.join(name);
    if done.exists() {
        return Some(done);
    }
    let partial = icedem::output::atomic::partial_path(&done);
    partial.exists().then_some(partial)
}

/// Whether `path` is named as a results folder's frame store (`frames.bin` or its `.partial`).
fn own_name(path: &Path) -> bool {
    let store = Path::new(folder::FRAME_STORE);
    path.file_name() == store.file_name()
        || path.file_name() == icedem::output::atomic::partial_path(store).file_name()
}

/// Reads `bond_breaks.csv` (`time_s,x_m,y_m,z_m,mode,particle_a,particle_b`, the mode by
/// name: tension, shear, compression, crushing), sorted by time. The last line of an unfinished run's
/// `.partial` file may be cut short; it is left out.
fn read_breaks(path: &Path) -> Result<Vec<Break>, SourceError> {
    use std::io::BufRead;
    let bad = |line: usize, why: String| {
        SourceError::Output(OutputError::Parse {
            path: path.to_path_buf(),
            line,
            message: why,
        })
    };
    let file = icedem::files::open_regular(path).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = match lines.next() {
        Some(h) => h.map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        })?,
        None => return Ok(Vec::new()),
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let want = ["time_s", "x_m", "y_m", "z_m", "mode"];
    let mut at = [0usize; 5];
    for (slot, name) in at.iter_mut().zip(want) {
        *slot = cols
            .iter()
            .position(|c| *c == name)
            .ok_or_else(|| bad(1, format!("header: no `{name}` column")))?;
    }
    let mut out = Vec::new();
    let mut rows: Vec<String> = Vec::new();
    for l in lines {
        rows.push(l.map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        })?);
    }
    let last = rows.len();
    for (i, row) in rows.iter().enumerate() {
        let f: Vec<&str> = row.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            if i + 1 == last {
                break; // an unfinished last line
            }
            return Err(bad(
                i + 2,
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        let num = |k: usize| {
            f[at[k]].parse::<f64>().map_err(|_| {
                bad(
                    i + 2,
                    format!("{}: `{}` is not a number", want[k], f[at[k]]),
                )
            })
        };
        // The engine's names (one source); the code is 1 + the mode's counter index.
        let modes = icedem::physics::bond::FailureMode::ALL;
        let mode = match modes.iter().position(|m| m.name() == f[at[4]]) {
            Some(k) => k as u8 + 1,
            None => {
                let names: Vec<&str> = modes.iter().map(|m| m.name()).collect();
                return Err(bad(
                    i + 2,
                    format!("mode: `{}` is not one of {}", f[at[4]], names.join(", ")),
                ));
            }
        };
        out.push(Break {
            time: num(0)?,
            position: DVec3::new(num(1)?, num(2)?, num(3)?),
            mode,
        });
    }
    out.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(out)
}

/// A DAT frame in the frame store's layout: positions against the centre of their box, the
/// DAT's custom column (broken bonds of the particle in files of this program) as damage.
fn dat_frame(a: &icedem::output::AnimationFrame, f: &mut Frame) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in a.positions.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let origin = if lo.x <= hi.x {
        (lo + hi) * 0.5
    } else {
        DVec3::ZERO
    };
    let v3 = |v: &DVec3| [v.x as f32, v.y as f32, v.z as f32];
    f.time = a.time;
    f.step = 0;
    f.structure_displacement = DVec3::ZERO;
    f.origin = origin;
    f.positions = a.positions.iter().map(|p| v3(&(*p - origin))).collect();
    f.velocities = a.velocities.iter().map(v3).collect();
    f.angular_velocities = a.angular_velocities.iter().map(v3).collect();
    f.diameters = a.diameters.iter().map(|&d| d as f32).collect();
    f.bodies = vec![0; a.positions.len()];
    f.broken_bonds = a
        .custom
        .iter()
        .map(|&c| {
            if c.is_finite() {
                c.clamp(0.0, u32::MAX as f64) as u32
            } else {
                0
            }
        })
        .collect();
}

#[cfg(test)]
mod tests {
    // Rule: every failure mode the engine writes to bond_breaks.csv is read, by its name, and
    // an unknown one is an error naming its line and the known names.
    use super::*;

    #[test]
    fn breaks_of_every_mode_are_read_and_an_unknown_mode_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bond_breaks.csv");
        let mut text = String::from("time_s,x_m,y_m,z_m,mode,particle_a,particle_b\n");
        for (k, m) in icedem::physics::bond::FailureMode::ALL.iter().enumerate() {
            text.push_str(&format!(
                "{},0,0,0,{},0,1\n",
                0.1 * (k + 1) as f64,
                m.name()
            ));
        }
        std::fs::write(&path, &text).unwrap();
        let modes: Vec<u8> = read_breaks(&path).unwrap().iter().map(|b| b.mode).collect();
        assert_eq!(modes, [1, 2, 3, 4]);
        assert!(usize::from(modes[3]) < crate::scene::BREAK_COLORS.len());

        text.push_str("0.9,0,0,0,melting,0,1\n0.95,0,0,0,tension,0,1\n");
        std::fs::write(&path, &text).unwrap();
        let e = read_breaks(&path).unwrap_err().to_string();
        assert!(
            e.contains(":6:") && e.contains("`melting`") && e.contains("crushing"),
            "{e}"
        );
    }
}
