//! The frame store of a run as a [`Sink`]: `frames.bin` + `frames.idx`
//! ([format](crate::output::frame_store)), a frame at every animation frame, where the
//! ParaView frames and `ANIMATION_3D.DAT` are written too. Both files grow as `.partial`,
//! are flushed at every frame, are kept in checkpoints by length and CRC, and take their
//! final names when the run completes. The store's header carries the run id (the hash of
//! the resolved scenario, [`crate::output::frame_store::run_id`]); the sink puts the same id
//! into `summary.json`, so a reader can tell the folder's store from another run's.

use super::codec::{decode_part, encode_part};
use super::folder::FRAME_STORE;
use super::io_err;
use super::sink::{Row, Sink};
use super::summary::Summary;
use super::RunError;
use crate::model::backend::Backend;
use crate::output::frame_store::{format_run_id, FrameRef, FrameStoreMark, FrameStoreWriter};
use std::path::{Path, PathBuf};

/// `frames.bin` + `frames.idx`: the binary frames a player streams.
pub struct FrameStoreSink {
    path: PathBuf,
    run_id: u64,
    diameters: Vec<f64>,
    w: FrameStoreWriter,
}

impl FrameStoreSink {
    /// The sink writing `dir/frames.bin` and `dir/frames.idx` for the particles of `b`, of
    /// the run `run_id` ([`crate::output::frame_store::run_id`] of its resolved scenario);
    /// resumed (`saved`), it appends after the bytes its checkpoint saw and cuts the rest.
    pub fn sink(
        dir: &Path,
        b: &dyn Backend,
        saved: Option<&[u8]>,
        run_id: u64,
    ) -> Result<Box<dyn Sink>, RunError> {
        let path = dir.join(FRAME_STORE);
        let n = b.particle_count();
        let w = match saved {
            None => FrameStoreWriter::create_for_run(&path, n, run_id),
            Some(bytes) => {
                let mark: FrameStoreMark = decode_part("frame_store", bytes)?;
                FrameStoreWriter::reopen(&path, n, mark)
            }
        }
        .map_err(io_err(&path))?;
        Ok(Box::new(FrameStoreSink {
            path,
            run_id,
            diameters: b.radii().iter().map(|r| 2.0 * r).collect(),
            w,
        }))
    }
}

impl Sink for FrameStoreSink {
    fn name(&self) -> &'static str {
        "frame_store"
    }

    fn row(&mut self, _b: &dyn Backend, _r: &Row) -> Result<(), RunError> {
        Ok(())
    }

    fn frame(&mut self, b: &dyn Backend) -> Result<(), RunError> {
        // Crushing shrinks particles and removes some (diameter 0: the player draws nothing
        // there, SPEC §2.4b); the frames are of fixed size, so every particle keeps its slot.
        for (d, r) in self.diameters.iter_mut().zip(b.radii()) {
            *d = 2.0 * r;
        }
        let f = FrameRef {
            time: b.time(),
            step: b.step(),
            structure_displacement: b.structure_displacement(),
            positions: b.positions(),
            velocities: b.velocities(),
            angular_velocities: b.angular_velocities(),
            diameters: &self.diameters,
            bodies: b.bodies(),
            broken_bonds: b.broken_bonds(),
        };
        self.w.write_frame(&f).map_err(io_err(&self.path))
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        encode_part(&self.w.sync().map_err(io_err(&self.path))?)
    }

    fn report(&self, _b: &dyn Backend, summary: &mut Summary) {
        summary.run_id = format_run_id(self.run_id);
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        self.w.finish().map_err(io_err(&self.path))
    }
}

#[cfg(test)]
mod tests {
    // Rule: the frame store holds the backend's fields at every frame the driver writes
    // (f32 rounding aside), and a run stopped and resumed writes the same bytes.
    use super::*;
    use crate::engine::backend;
    use crate::output::frame_store::FrameStore;
    use crate::run::driver::{Control, Driver, Schedule};
    use glam::DVec3;

    /// What the backend held at each frame, in f64.
    #[derive(Default)]
    struct Seen {
        time: f64,
        step: u64,
        disp: DVec3,
        pos: Vec<DVec3>,
        vel: Vec<DVec3>,
        omega: Vec<DVec3>,
        radius: Vec<f64>,
        body: Vec<u32>,
        broken: Vec<u32>,
    }

    struct Recorder(std::sync::Arc<std::sync::Mutex<Vec<Seen>>>);

    impl Sink for Recorder {
        fn name(&self) -> &'static str {
            "recorder"
        }
        fn row(&mut self, _b: &dyn Backend, _r: &Row) -> Result<(), RunError> {
            Ok(())
        }
        fn frame(&mut self, b: &dyn Backend) -> Result<(), RunError> {
            self.0.lock().unwrap().push(Seen {
                time: b.time(),
                step: b.step(),
                disp: b.structure_displacement(),
                pos: b.positions().to_vec(),
                vel: b.velocities().to_vec(),
                omega: b.angular_velocities().to_vec(),
                radius: b.radii().to_vec(),
                body: b.bodies().to_vec(),
                broken: b.broken_bonds().to_vec(),
            });
            Ok(())
        }
        fn save(&mut self) -> Result<Vec<u8>, RunError> {
            Ok(Vec::new())
        }
        fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
            Ok(())
        }
    }

    #[test]
    fn frames_hold_the_backend_fields_of_every_frame() {
        // A small sheet meeting a towed cone, so the structure moves and bonds break.
        let mut s = crate::scenario::presets::sheet_against_cone(0.8, 0.6, 0.2, 0.1, 1.5);
        s.structure.dynamics = crate::scenario::Dynamics::Towed {
            velocity: DVec3::new(-0.5, 0.0, 0.0),
        };
        if let Some(level) = s.ice.level.as_mut() {
            level.position = [-0.62 - 0.2 - 0.8, -0.3];
        }
        let model = crate::assemble::build(&s).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let sim = backend::cpu(&model, 1).unwrap();
        let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let sinks = vec![
            FrameStoreSink::sink(dir.path(), sim.as_ref(), None, 0x5eed).unwrap(),
            Box::new(Recorder(seen.clone())) as Box<dyn Sink>,
        ];
        let steps_per_frame = 40;
        let schedule = Schedule {
            steps: 200,
            steps_per_row: 20,
            steps_per_frame,
        };
        let mut driver = Driver::new(sim, schedule, sinks);
        driver.start().unwrap();
        driver.advance(&mut Control::none(), |_| {}).unwrap();
        driver.finish().unwrap();
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len(), 6, "frame 0 and every 40 steps");
        assert!(seen.last().unwrap().disp.x < -1e-4, "the structure moved");

        let mut store = FrameStore::open(&dir.path().join(FRAME_STORE)).unwrap();
        assert!(store.warnings().is_empty(), "{:?}", store.warnings());
        assert_eq!(store.run_id(), Some(0x5eed), "the id the sink was given");
        assert_eq!(store.frame_count(), seen.len());
        assert_eq!(store.particle_count(), model.particles.len() as u64);
        for (k, want) in seen.iter().enumerate() {
            assert_eq!(store.time(k), Some(want.time));
            let f = store.read_frame(k).unwrap();
            assert_eq!(f.step, want.step);
            assert_eq!(f.step, k as u64 * steps_per_frame);
            assert_eq!(f.time.to_bits(), want.time.to_bits());
            assert_eq!(f.structure_displacement, want.disp);
            // The sheet spans under 1 m: offsets under 1 m, f32 spacing ≤ 6e-8 m.
            for i in 0..f.len() {
                let p = f.position(i);
                assert!(
                    (p - want.pos[i]).abs().max_element() < 1e-7,
                    "{p} {}",
                    want.pos[i]
                );
                let near = |a: [f32; 3], b: DVec3| {
                    let a = DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
                    (a - b).abs().max_element() <= 6e-8 * b.abs().max_element()
                };
                assert!(near(f.velocities[i], want.vel[i]));
                assert!(near(f.angular_velocities[i], want.omega[i]));
                assert_eq!(f.diameters[i], (2.0 * want.radius[i]) as f32);
                assert_eq!(f.bodies[i], want.body[i]);
                assert_eq!(f.broken_bonds[i], want.broken[i]);
            }
        }
    }
}
