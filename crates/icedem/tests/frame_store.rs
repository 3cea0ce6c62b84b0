//! Rule pinned: a run's `frames.bin` holds, at every frame, what the run's other frame
//! outputs hold (positions, velocities, angular velocities, diameters and broken bonds of
//! `ANIMATION_3D.DAT`, the structure's displacement of `structure.csv`, the bodies of the
//! model) within f32 rounding; a run stopped and resumed writes the same bytes as one that was
//! not, and a frame cut short by an interruption is read around with a warning.

use icedem::output::frame_store::{FrameStore, FILE_NAME, INDEX_FILE_NAME};
use icedem::output::{read_animation, read_csv};
use icedem::run::{resume, run, RunOptions, RunStatus};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The towed-cone template cut to a 1.5 m × 1.5 m sheet a few cm from the cone, 0.06 s, a
/// frame and a row every 0.01 s (a moving structure, in contact within the first steps).
fn towed() -> icedem::scenario::Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("templates/towed-cone.toml");
    let text = std::fs::read_to_string(p)
        .unwrap()
        .replace("length = 6.0", "length = 1.5")
        .replace("width = 4.0", "width = 1.5")
        .replace("position = [-7.45, -2.0]", "position = [-2.40, -0.75]")
        .replace("output_interval = 0.005", "output_interval = 0.01")
        .replace("frame_interval = 0.1", "frame_interval = 0.01")
        .replace("duration = 3.0", "duration = 0.06")
        // The elastic contact breaks bonds within these 0.06 s (the crushing one softens
        // the first impact and breaks none yet): the damage column is exercised.
        .replace("[element]", "[element]\ncrushing = false");
    icedem::scenario::parse(&text, "towed-cone.toml").unwrap()
}

fn opts() -> RunOptions {
    RunOptions {
        threads: 2,
        ..RunOptions::default()
    }
}

#[test]
fn the_frames_of_a_run_read_back_as_its_other_outputs_hold_them() {
    let s = towed();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let summary = run(&s, d, &opts(), |_| {}).unwrap();
    assert_eq!(summary.status, RunStatus::Finished);
    for f in [FILE_NAME, INDEX_FILE_NAME] {
        assert!(d.join(f).is_file(), "{f}");
        assert!(!d.join(format!("{f}.partial")).exists(), "{f}.partial");
    }
    let (_, model) = icedem::run::prepare(&s, &opts()).unwrap();
    let dat = read_animation(&d.join("ANIMATION_3D.DAT")).unwrap();
    let structure = read_csv(&d.join("structure.csv")).unwrap();
    let (t_rows, ux) = (
        structure.column("time_s").unwrap(),
        structure.column("ux_m").unwrap(),
    );
    let mut store = FrameStore::open_in(d).unwrap();
    assert!(store.warnings().is_empty(), "{:?}", store.warnings());
    assert_eq!(store.frame_count(), dat.frames.len());
    assert_eq!(store.frame_count(), summary.frames);
    assert_eq!(store.frame_count(), 7, "t = 0, 0.01, …, 0.06");
    let n = model.particles.len();
    assert_eq!(store.particle_count(), n as u64);
    let bytes = std::fs::metadata(d.join(FILE_NAME)).unwrap().len();
    assert_eq!(
        bytes,
        store.header_bytes() + 7 * (72 + 48 * n as u64),
        "48 bytes per particle per frame"
    );
    let mut broken = 0;
    for (k, want) in dat.frames.iter().enumerate() {
        let f = store.read_frame(k).unwrap();
        assert_eq!(f.time.to_bits(), want.time.to_bits(), "frame {k}");
        assert_eq!(store.time(k), Some(want.time));
        assert_eq!(f.step, (want.time / model.dt).round() as u64);
        // The displacement of the row at the frame's time (frame 0: the start, no row).
        let disp = match t_rows.iter().position(|t| t.to_bits() == f.time.to_bits()) {
            Some(r) => ux[r],
            None => {
                assert_eq!(k, 0);
                0.0
            }
        };
        assert_eq!(f.structure_displacement.x, disp, "frame {k}");
        assert_eq!(f.len(), n);
        for i in 0..n {
            let p = f.position(i);
            assert!(
                (p - want.positions[i]).abs().max_element() < 2e-7,
                "frame {k} particle {i}: {p} against {}",
                want.positions[i]
            );
            let near = |a: [f32; 3], b: glam::DVec3| {
                let a = glam::DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64);
                (a - b).abs().max_element() <= 6e-8 * b.abs().max_element()
            };
            assert!(near(f.velocities[i], want.velocities[i]), "frame {k} {i}");
            assert!(near(f.angular_velocities[i], want.angular_velocities[i]));
            assert_eq!(f.diameters[i], want.diameters[i] as f32);
            assert_eq!(f.broken_bonds[i] as f64, want.custom[i]);
            assert_eq!(f.bodies[i], model.particles[i].body);
        }
        broken = f.broken_bonds.iter().map(|&b| b as u64).sum::<u64>();
    }
    assert!(ux.last().unwrap().abs() > 0.01, "the cone was towed");
    assert!(broken > 0, "bonds broke: the damage column is exercised");
}

/// `frames.bin` and `frames.idx` (finished) of a run folder.
fn store_bytes(d: &Path) -> Vec<Vec<u8>> {
    [FILE_NAME, INDEX_FILE_NAME]
        .iter()
        .map(|f| std::fs::read(d.join(f)).unwrap())
        .collect()
}

#[test]
fn a_stopped_run_resumes_to_the_same_frames_and_a_cut_frame_is_read_around() {
    let s = towed();
    let whole = tempfile::tempdir().unwrap();
    run(&s, whole.path(), &opts(), |_| {}).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Stop at once: the run stops after its first block of steps, with a checkpoint.
    let stop = Arc::new(AtomicBool::new(true));
    let o = RunOptions {
        stop: Some(stop),
        ..opts()
    };
    let summary = run(&s, d, &o, |_| {}).unwrap();
    assert_eq!(summary.status, RunStatus::Stopped);
    let partial = d.join(format!("{FILE_NAME}.partial"));
    let store = FrameStore::open_in(d).unwrap();
    let frames = store.frame_count();
    assert!(frames >= 1, "frame 0 at least");
    assert!(
        store.warnings()[0].contains("unfinished"),
        "{:?}",
        store.warnings()
    );
    drop(store);

    // As a kill in the middle of the next frame leaves it: half a frame, not indexed.
    let mut bytes = std::fs::read(&partial).unwrap();
    let half = bytes[bytes.len() / 2..].to_vec();
    bytes.extend_from_slice(&half);
    std::fs::write(&partial, &bytes).unwrap();
    let mut store = FrameStore::open(&partial).unwrap();
    assert_eq!(store.frame_count(), frames);
    assert!(
        store
            .warnings()
            .iter()
            .any(|w| w.contains(&format!("ends inside frame {frames}"))),
        "{:?}",
        store.warnings()
    );
    store.read_frame(frames - 1).unwrap();
    drop(store);

    let summary = resume(d, None, &opts(), |_| {}).unwrap();
    assert_eq!(summary.status, RunStatus::Finished);
    assert!(!partial.exists());
    assert!(
        store_bytes(d) == store_bytes(whole.path()),
        "the resumed run's frames.bin and frames.idx are the uninterrupted run's"
    );
}
