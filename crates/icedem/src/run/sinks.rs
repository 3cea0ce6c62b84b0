//! The result files of a run as [`Sink`]s: `ice_force.csv`, `bonds.csv`, `bond_breaks.csv`,
//! `structure.csv`, `panels.csv` (+ panel plots), and the frames (`particles.pvd` +
//! `frames/*.vtp`, `ANIMATION_3D.DAT`). Each is created for a fresh run or reopened from its
//! checkpoint state, appending after the exact bytes the checkpoint saw.

use super::codec::{decode_part, encode_part};
use super::folder::{
    BONDS, BREAKS, CRUSHING, DAT, FRAMES, ICE_FORCE, ICE_FORCE_PARTS, PANELS, PVD, STRUCTURE_CSV,
};
use super::sink::{Row, Sink};
use super::summary::Summary;
use super::{io_err, RunError};
use crate::model::backend::{larger_magnitude, Backend};
use crate::model::panels::pressure_area_curve;
use crate::output::panel_plots::plot_panels;
use crate::output::{
    write_particles_vtp, AnimationWriter, PartialFile, ParticleFrame, PvdCollection, StreamMark,
    TimeSeriesWriter,
};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Header of `ice_force.csv`.
pub const ICE_FORCE_COLUMNS: [&str; 7] =
    ["time_s", "fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"];
/// Header of `structure.csv`.
pub const STRUCTURE_COLUMNS: [&str; 10] = [
    "time_s", "ux_m", "uy_m", "uz_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2", "az_m_s2",
];
/// Header of `bonds.csv`.
pub const BONDS_COLUMNS: [&str; 7] = [
    "time_s",
    "intact",
    "broken",
    "broken_tension",
    "broken_shear",
    "broken_compression",
    "broken_crushing",
];
/// Header of `crushing.csv`.
pub const CRUSHING_COLUMNS: [&str; 8] = [
    "time_s",
    "crushed_volume_m3",
    "removed_volume_m3",
    "removed_particles",
    "crushing_contacts",
    "crushing_fx_N",
    "crushing_fy_N",
    "crushing_fz_N",
];
/// Header of `bond_breaks.csv`.
pub const BREAKS_HEADER: &str = "time_s,x_m,y_m,z_m,mode,particle_a,particle_b";

/// A CSV time history opened fresh or after a checkpoint's mark.
fn series(
    path: &Path,
    columns: &[&str],
    mark: Option<StreamMark>,
) -> Result<TimeSeriesWriter, RunError> {
    match mark {
        None => TimeSeriesWriter::new(path, columns),
        Some(m) => TimeSeriesWriter::reopen(path, columns.len(), m),
    }
    .map_err(io_err(path))
}

/// `ice_force.csv`: the mean ice force and moment of every output interval.
pub struct Forces {
    path: PathBuf,
    w: TimeSeriesWriter,
}

impl Forces {
    /// The sink writing `dir/ice_force.csv`.
    pub fn sink(dir: &Path, saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(ICE_FORCE);
        let mark = saved.map(|b| decode_part("ice_force", b)).transpose()?;
        let w = series(&path, &ICE_FORCE_COLUMNS, mark)?;
        Ok(Box::new(Forces { path, w }))
    }
}

impl Sink for Forces {
    fn name(&self) -> &'static str {
        "ice_force"
    }

    fn row(&mut self, _b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let (f, m) = (r.force, r.moment);
        self.w
            .write_row(&[r.time, f.x, f.y, f.z, m.x, m.y, m.z])
            .map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.w.sync().map_err(io_err(&self.path))?)
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

/// The header of `ice_force_parts.csv` for parts named `names`: `time_s`, then
/// `<name>_fx_N,<name>_fy_N,<name>_fz_N` for each part in order.
pub fn part_columns(names: &[String]) -> Vec<String> {
    let mut columns = vec!["time_s".to_string()];
    for n in names {
        for c in ["fx_N", "fy_N", "fz_N"] {
            columns.push(format!("{n}_{c}"));
        }
    }
    columns
}

/// `ice_force_parts.csv`: the mean ice force on each part of the structure over every output
/// interval (the parts' forces add up to `ice_force.csv`'s).
pub struct PartForces {
    path: PathBuf,
    w: TimeSeriesWriter,
}

impl PartForces {
    /// The sink writing `dir/ice_force_parts.csv` for the parts `names`.
    pub fn sink(
        dir: &Path,
        names: &[String],
        saved: Option<&[u8]>,
    ) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(ICE_FORCE_PARTS);
        let mark = saved
            .map(|b| decode_part("ice_force_parts", b))
            .transpose()?;
        let columns = part_columns(names);
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        let w = series(&path, &columns, mark)?;
        Ok(Box::new(PartForces { path, w }))
    }
}

impl Sink for PartForces {
    fn name(&self) -> &'static str {
        "ice_force_parts"
    }

    fn row(&mut self, _b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let mut values = Vec::with_capacity(1 + 3 * r.part_forces.len());
        values.push(r.time);
        for f in r.part_forces {
            values.extend([f.x, f.y, f.z]);
        }
        self.w.write_row(&values).map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.w.sync().map_err(io_err(&self.path))?)
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

/// `bonds.csv`: intact and broken bonds by mode at every row.
pub struct Bonds {
    path: PathBuf,
    w: TimeSeriesWriter,
}

impl Bonds {
    /// The sink writing `dir/bonds.csv`.
    pub fn sink(dir: &Path, saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(BONDS);
        let mark = saved.map(|b| decode_part("bonds", b)).transpose()?;
        let w = series(&path, &BONDS_COLUMNS, mark)?;
        Ok(Box::new(Bonds { path, w }))
    }
}

impl Sink for Bonds {
    fn name(&self) -> &'static str {
        "bonds"
    }

    fn row(&mut self, b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let [t, sh, c, cr] = b.broken_by_mode();
        self.w
            .write_row(&[
                r.time,
                b.intact_bonds() as f64,
                (t + sh + c + cr) as f64,
                t as f64,
                sh as f64,
                c as f64,
                cr as f64,
            ])
            .map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.w.sync().map_err(io_err(&self.path))?)
    }

    fn report(&self, b: &dyn Backend, s: &mut Summary) {
        let [t, sh, c, cr] = b.broken_by_mode();
        s.broken_bonds = t + sh + c + cr;
        s.broken_tension = t;
        s.broken_shear = sh;
        s.broken_compression = c;
        s.broken_crushing = cr;
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

/// `crushing.csv`: what the crushing contact at the structure did (SPEC §2.4b): the volume
/// the wall crushed away, the volume removed particles took with them and their number so
/// far, and over each interval the mean number of
/// contacts held at the limit and the mean ice force they carried.
pub struct Crushing {
    path: PathBuf,
    w: TimeSeriesWriter,
}

impl Crushing {
    /// The sink writing `dir/crushing.csv`.
    pub fn sink(dir: &Path, saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(CRUSHING);
        let mark = saved.map(|b| decode_part("crushing", b)).transpose()?;
        let w = series(&path, &CRUSHING_COLUMNS, mark)?;
        Ok(Box::new(Crushing { path, w }))
    }
}

impl Sink for Crushing {
    fn name(&self) -> &'static str {
        "crushing"
    }

    fn row(&mut self, b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let c = b.crushing();
        self.w
            .write_row(&[
                r.time,
                c.volume,
                c.removed_volume,
                c.removed as f64,
                r.crushing_contacts,
                r.crushing_force.x,
                r.crushing_force.y,
                r.crushing_force.z,
            ])
            .map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.w.sync().map_err(io_err(&self.path))?)
    }

    fn report(&self, b: &dyn Backend, s: &mut Summary) {
        let c = b.crushing();
        s.crushed_volume_m3 = Some(c.volume);
        s.removed_particles = Some(c.removed);
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

/// `bond_breaks.csv`: one line per bond failure, written at the row that follows it.
pub struct Breaks {
    path: PathBuf,
    file: PartialFile,
}

impl Breaks {
    /// The sink writing `dir/bond_breaks.csv`.
    pub fn sink(dir: &Path, saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(BREAKS);
        let file = match saved {
            Some(b) => PartialFile::reopen(&path, decode_part("bond_breaks", b)?),
            None => PartialFile::create(&path).and_then(|mut f| {
                writeln!(f, "{BREAKS_HEADER}")?;
                f.flush()?;
                Ok(f)
            }),
        }
        .map_err(io_err(&path))?;
        Ok(Box::new(Breaks { path, file }))
    }
}

impl Sink for Breaks {
    fn name(&self) -> &'static str {
        "bond_breaks"
    }

    fn row(&mut self, _b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let f = &mut self.file;
        for b in r.breaks {
            writeln!(
                f,
                "{},{},{},{},{},{},{}",
                b.time,
                b.position.x,
                b.position.y,
                b.position.z,
                b.mode.name(),
                b.particles[0],
                b.particles[1]
            )
            .map_err(io_err(&self.path))?;
        }
        f.flush().map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.file.sync().map_err(io_err(&self.path))?)
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.file.finish().map_err(io_err(&self.path))
    }
}

/// `structure.csv` of a moving structure, and its peak displacement and acceleration (of
/// largest magnitude, with their sign).
pub struct Structure {
    path: PathBuf,
    w: TimeSeriesWriter,
    state: StructureSums,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct StructureSums {
    mark: StreamMark,
    /// Displacement of largest magnitude per direction, with its sign [m].
    peak_u: DVec3,
    /// Acceleration of largest magnitude per direction, with its sign [m/s²].
    peak_a: DVec3,
}

impl Structure {
    /// The sink writing `dir/structure.csv`.
    pub fn sink(dir: &Path, saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(STRUCTURE_CSV);
        let saved: Option<StructureSums> =
            saved.map(|b| decode_part("structure", b)).transpose()?;
        let w = series(&path, &STRUCTURE_COLUMNS, saved.as_ref().map(|s| s.mark))?;
        let state = saved.unwrap_or(StructureSums {
            mark: StreamMark { len: 0, crc: 0 },
            peak_u: DVec3::ZERO,
            peak_a: DVec3::ZERO,
        });
        Ok(Box::new(Structure { path, w, state }))
    }
}

impl Sink for Structure {
    fn name(&self) -> &'static str {
        "structure"
    }

    fn row(&mut self, b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let (u, v, a) = (
            b.structure_displacement(),
            b.structure_velocity(),
            b.structure_acceleration(),
        );
        let signed = |peak: DVec3, v: DVec3| {
            DVec3::new(
                larger_magnitude(peak.x, v.x),
                larger_magnitude(peak.y, v.y),
                larger_magnitude(peak.z, v.z),
            )
        };
        self.state.peak_u = signed(self.state.peak_u, u);
        self.state.peak_a = signed(self.state.peak_a, a);
        self.w
            .write_row(&[r.time, u.x, u.y, u.z, v.x, v.y, v.z, a.x, a.y, a.z])
            .map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        self.state.mark = self.w.sync().map_err(io_err(&self.path))?;
        encode_part(&self.state)
    }

    fn report(&self, _b: &dyn Backend, s: &mut Summary) {
        s.peak_displacement_m = self.state.peak_u.to_array();
        s.peak_acceleration_m_s2 = self.state.peak_a.to_array();
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

/// `panels.csv` (pressure of every panel at every row), the pressure–area curve and the
/// panel plots.
pub struct Panels {
    dir: PathBuf,
    path: PathBuf,
    names: Vec<String>,
    w: TimeSeriesWriter,
    state: PanelSums,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct PanelSums {
    mark: StreamMark,
    /// Largest pressure of each panel [Pa].
    peak: Vec<f64>,
    /// Mean panel forces of every row [N], for the pressure–area curve.
    rows: Vec<Vec<DVec3>>,
}

impl Panels {
    /// The sink writing `dir/panels.csv`, or `None` when the structure has no panels.
    pub fn sink(
        dir: &Path,
        b: &dyn Backend,
        saved: Option<&[u8]>,
    ) -> Result<Option<Box<dyn Sink>>, RunError> {
        let Some(layout) = b.panels() else {
            return Ok(None);
        };
        let names = layout.column_names();
        let mut cols: Vec<&str> = vec!["time_s"];
        cols.extend(names.iter().map(|c| c.as_str()));
        let path = dir.join(PANELS);
        let saved: Option<PanelSums> = saved.map(|b| decode_part("panels", b)).transpose()?;
        let w = series(&path, &cols, saved.as_ref().map(|s| s.mark))?;
        let state = saved.unwrap_or(PanelSums {
            mark: StreamMark { len: 0, crc: 0 },
            peak: vec![f64::NEG_INFINITY; names.len()],
            rows: Vec::new(),
        });
        Ok(Some(Box::new(Panels {
            dir: dir.to_path_buf(),
            path,
            names,
            w,
            state,
        })))
    }
}

impl Sink for Panels {
    fn name(&self) -> &'static str {
        "panels"
    }

    fn row(&mut self, b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let Some(layout) = b.panels() else {
            return Ok(());
        };
        let pressures = layout.pressures(r.panel_forces);
        for (peak, p) in self.state.peak.iter_mut().zip(&pressures) {
            *peak = peak.max(*p);
        }
        let mut values = vec![r.time];
        values.extend(pressures);
        self.state.rows.push(r.panel_forces.to_vec());
        self.w.write_row(&values).map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        self.state.mark = self.w.sync().map_err(io_err(&self.path))?;
        encode_part(&self.state)
    }

    fn report(&self, b: &dyn Backend, s: &mut Summary) {
        if let Some(layout) = b.panels() {
            s.peak_panel_pressure_Pa = Some(
                self.state
                    .peak
                    .iter()
                    .cloned()
                    .fold(f64::NEG_INFINITY, f64::max),
            );
            s.pressure_area = pressure_area_curve(layout, &self.state.rows);
        }
    }

    fn finish(self: Box<Self>, b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))?;
        if let Some(layout) = b.panels() {
            let curve = pressure_area_curve(layout, &self.state.rows);
            plot_panels(
                &self.dir,
                &self.names,
                layout.rows(),
                layout.columns(),
                layout.legs(),
                &self.state.peak,
                &curve,
            )
            .map_err(|e| RunError::Plot(e.to_string()))?;
        }
        Ok(())
    }
}

/// The particles of a frame left after crushing removed some (SPEC §2.4b).
struct KeptParticles {
    ids: Vec<u32>,
    positions: Vec<DVec3>,
    velocities: Vec<DVec3>,
    angular_velocities: Vec<DVec3>,
    diameters: Vec<f64>,
    broken_bonds: Vec<u32>,
    custom: Vec<f64>,
}

impl KeptParticles {
    /// The particles of `b` whose diameter is not 0, or `None` when none was removed.
    fn of(b: &dyn Backend, ids: &[u32], diameters: &[f64], custom: &[f64]) -> Option<Self> {
        if !diameters.contains(&0.0) {
            return None;
        }
        let keep: Vec<usize> = (0..diameters.len())
            .filter(|&i| diameters[i] > 0.0)
            .collect();
        let pick = |v: &[DVec3]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
        Some(KeptParticles {
            ids: keep.iter().map(|&i| ids[i]).collect(),
            positions: pick(b.positions()),
            velocities: pick(b.velocities()),
            angular_velocities: pick(b.angular_velocities()),
            diameters: keep.iter().map(|&i| diameters[i]).collect(),
            broken_bonds: keep.iter().map(|&i| b.broken_bonds()[i]).collect(),
            custom: keep.iter().map(|&i| custom[i]).collect(),
        })
    }

    fn frame(&self, time: f64) -> ParticleFrame<'_> {
        ParticleFrame {
            time,
            ids: &self.ids,
            positions: &self.positions,
            velocities: &self.velocities,
            angular_velocities: &self.angular_velocities,
            diameters: &self.diameters,
            broken_bonds: &self.broken_bonds,
            custom: &self.custom,
        }
    }
}

/// The frames: `frames/particles_NNNNNN.vtp` with `particles.pvd`, and `ANIMATION_3D.DAT`.
pub struct Frames {
    /// Where each frame file is noted before it is written (`--overwrite` removes only these).
    manifest: crate::output::manifest::Manifest,
    dir: PathBuf,
    diameters: Vec<f64>,
    ids: Vec<u32>,
    pvd: PvdCollection,
    animation: AnimationWriter,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct FramesState {
    mark: StreamMark,
    pvd: Vec<(f64, String)>,
}

/// The name of frame `k` in the results folder.
pub fn frame_name(k: usize) -> String {
    format!("{FRAMES}/particles_{k:06}.vtp")
}

impl Frames {
    /// The sink writing the frames of `sim` into `dir`. Resumed, it removes frame files
    /// written after the checkpoint (they are written again) and rewrites the `.pvd`.
    pub fn sink(
        dir: &Path,
        b: &dyn Backend,
        saved: Option<&[u8]>,
    ) -> Result<Box<dyn Sink>, RunError> {
        let frames = dir.join(FRAMES);
        std::fs::create_dir_all(&frames).map_err(io_err(&frames))?;
        let dat = dir.join(DAT);
        let (animation, pvd) = match saved {
            None => {
                let mesh = b.mesh();
                let a = AnimationWriter::create(&dat, &mesh.vertices, &mesh.triangles)
                    .map_err(io_err(&dat))?;
                (a, PvdCollection::new())
            }
            Some(bytes) => {
                let st: FramesState = decode_part("frames", bytes)?;
                let a = AnimationWriter::reopen(&dat, st.mark).map_err(io_err(&dat))?;
                let mut pvd = PvdCollection::new();
                for (t, name) in &st.pvd {
                    pvd.push(*t, name);
                }
                let mut k = st.pvd.len();
                loop {
                    let stale = dir.join(frame_name(k));
                    match std::fs::remove_file(&stale) {
                        Ok(()) => k += 1,
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => break,
                        Err(e) => return Err(io_err(&stale)(e)),
                    }
                }
                let path = dir.join(PVD);
                pvd.write(&path).map_err(io_err(&path))?;
                (a, pvd)
            }
        };
        let manifest = crate::output::manifest::Manifest::open(dir)
            .map_err(io_err(&dir.join(super::folder::MANIFEST)))?;
        Ok(Box::new(Frames {
            manifest,
            dir: dir.to_path_buf(),
            diameters: b.radii().iter().map(|r| 2.0 * r).collect(),
            ids: (0..b.particle_count() as u32).collect(),
            pvd,
            animation,
        }))
    }
}

impl Sink for Frames {
    fn name(&self) -> &'static str {
        "frames"
    }

    fn row(&mut self, _b: &dyn Backend, _r: &Row) -> Result<(), RunError> {
        Ok(())
    }

    fn frame(&mut self, b: &dyn Backend) -> Result<(), RunError> {
        // The per-particle "custom" colouring quantity: broken bonds of the particle.
        let custom: Vec<f64> = b.broken_bonds().iter().map(|&k| k as f64).collect();
        // Crushing at the structure shrinks particles and removes some (radius 0, SPEC
        // §2.4b): the frame holds the current diameters and leaves removed particles out, each
        // kept one keeping its id.
        let radii = b.radii();
        for (d, r) in self.diameters.iter_mut().zip(radii) {
            *d = 2.0 * r;
        }
        let kept = KeptParticles::of(b, &self.ids, &self.diameters, &custom);
        let full = ParticleFrame {
            time: b.time(),
            ids: &self.ids,
            positions: b.positions(),
            velocities: b.velocities(),
            angular_velocities: b.angular_velocities(),
            diameters: &self.diameters,
            broken_bonds: b.broken_bonds(),
            custom: &custom,
        };
        let f = match &kept {
            Some(k) => k.frame(b.time()),
            None => full,
        };
        let name = frame_name(self.pvd.entries().len());
        let path = self.dir.join(&name);
        self.manifest.note(&name).map_err(io_err(&path))?;
        write_particles_vtp(&path, &f).map_err(io_err(&path))?;
        self.pvd.push(b.time(), &name);
        let pvd = self.dir.join(PVD);
        self.pvd.write(&pvd).map_err(io_err(&pvd))?;
        let dat = self.dir.join(DAT);
        self.animation.write_frame(&f).map_err(io_err(&dat))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        let dat = self.dir.join(DAT);
        let mark = self.animation.sync().map_err(io_err(&dat))?;
        encode_part(&FramesState {
            mark,
            pvd: self.pvd.entries().to_vec(),
        })
    }

    fn report(&self, _b: &dyn Backend, s: &mut Summary) {
        s.frames = self.pvd.entries().len();
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        let dat = self.dir.join(DAT);
        self.animation.finish().map_err(io_err(&dat))
    }
}
