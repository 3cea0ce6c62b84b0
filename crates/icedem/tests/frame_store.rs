//! Rule pinned: a run's `frames.bin` holds, at every frame, what the run's other frame
//! outputs hold (positions, velocities, angular velocities, diameters and broken bonds of
//! `ANIMATION_3D.DAT`, the structure's displacement of `structure.csv`, the bodies of the
//! model) within f32 rounding; a run stopped and resumed writes the same bytes as one that was
//! not, and a frame cut short by an interruption is read around with a warning. The store is
//! tied to its run: its run id is `summary.json`'s and the hash of `scenario.resolved.toml`
//! (and of the checkpoint's scenario), and another run's store in the folder is refused; a
//! store of format 1 (before the run id) still opens, with a warning.

use icedem::output::frame_store::{format_run_id, run_id, FrameStore, FILE_NAME, INDEX_FILE_NAME};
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

    // The checkpoint holds the resolved scenario: its id is the store's.
    let c = icedem::run::checkpoint::read(&d.join(icedem::run::checkpoint::FILE_NAME)).unwrap();
    let id = FrameStore::open_in(d).unwrap().run_id();
    assert_eq!(id, Some(run_id(&c.scenario)));
    let summary = resume(d, None, &opts(), |_| {}).unwrap();
    assert_eq!(summary.status, RunStatus::Finished);
    assert_eq!(
        Some(summary.run_id.as_str()),
        id.map(format_run_id).as_deref()
    );
    assert!(!partial.exists());
    assert!(
        store_bytes(d) == store_bytes(whole.path()),
        "the resumed run's frames.bin and frames.idx are the uninterrupted run's"
    );
}

#[test]
fn the_store_the_summary_and_the_resolved_scenario_carry_one_run_id() {
    let s = towed();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let summary = run(&s, d, &opts(), |_| {}).unwrap();
    let resolved = std::fs::read_to_string(d.join("scenario.resolved.toml")).unwrap();
    let id = run_id(&resolved);
    assert_eq!(summary.run_id, format_run_id(id));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["run_id"].as_str(), Some(format_run_id(id).as_str()));
    let store = FrameStore::open_in(d).unwrap();
    assert_eq!((store.format(), store.run_id()), (2, Some(id)));
    // Deterministic: the same scenario run again gives the same id (and the same store).
    let again = tempfile::tempdir().unwrap();
    run(&s, again.path(), &opts(), |_| {}).unwrap();
    assert_eq!(store_bytes(again.path()), store_bytes(d));
}

/// Rewrites the format-2 store of `dir` as format 1 wrote it: the header without the run
/// id (8 bytes shorter, the column list at byte 32), checksums and index offsets to match.
fn to_format_1(dir: &Path) {
    let (data, index) = (dir.join(FILE_NAME), dir.join(INDEX_FILE_NAME));
    let bytes = std::fs::read(&data).unwrap();
    let h = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut head = bytes[..32].to_vec();
    head.extend_from_slice(&bytes[40..h - 4]);
    head[8..12].copy_from_slice(&1u32.to_le_bytes());
    head[12..16].copy_from_slice(&((h - 8) as u32).to_le_bytes());
    let crc = crc32fast::hash(&head);
    head.extend_from_slice(&crc.to_le_bytes());
    head.extend_from_slice(&bytes[h..]);
    std::fs::write(&data, head).unwrap();
    let ibytes = std::fs::read(&index).unwrap();
    let mut i = ibytes[..8].to_vec();
    i.extend_from_slice(&1u32.to_le_bytes());
    i.extend_from_slice(&crc.to_le_bytes());
    for e in ibytes[16..].chunks_exact(16) {
        let offset = u64::from_le_bytes(e[..8].try_into().unwrap()) - 8;
        i.extend_from_slice(&offset.to_le_bytes());
        i.extend_from_slice(&e[8..]);
    }
    std::fs::write(&index, i).unwrap();
}

/// A finished run of the towed cone into `dir` with the sheet `width` m wide.
fn run_of_width(dir: &Path, width: f64) {
    let mut s = towed();
    if let Some(level) = s.ice.level.as_mut() {
        level.width = width;
    }
    run(&s, dir, &opts(), |_| {}).unwrap();
}

#[test]
fn another_runs_store_is_refused_and_a_format_1_store_opens_with_a_warning() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run_of_width(a.path(), 1.5);
    run_of_width(b.path(), 1.8);
    let (na, nb) = (
        FrameStore::open_in(a.path()).unwrap().particle_count(),
        FrameStore::open_in(b.path()).unwrap().particle_count(),
    );
    assert!(nb > na, "{nb} > {na}");
    let id = |d: &Path| FrameStore::open_in(d).unwrap().run_id().unwrap();
    let (ida, idb) = (id(a.path()), id(b.path()));
    let original = store_bytes(a.path());
    let copy = |from: &Path, to: &Path| {
        for f in [FILE_NAME, INDEX_FILE_NAME] {
            std::fs::copy(from.join(f), to.join(f)).unwrap();
        }
    };
    // b's store in a's folder: by summary.json's id, else by the resolved scenario's hash.
    copy(b.path(), a.path());
    let e = FrameStore::open_in(a.path()).unwrap_err().to_string();
    let dir = a.path().display();
    assert_eq!(
        e,
        format!(
            "{dir}/frames.bin: belongs to another run (run id {}, the folder's run is {} by its summary.json)",
            format_run_id(idb),
            format_run_id(ida)
        )
    );
    std::fs::remove_file(a.path().join("summary.json")).unwrap();
    let e = FrameStore::open_in(a.path()).unwrap_err().to_string();
    assert!(
        e.ends_with(&format!(
            "the folder's run is {} by the hash of its scenario.resolved.toml)",
            format_run_id(ida)
        )),
        "{e}"
    );
    std::fs::remove_file(a.path().join("scenario.resolved.toml")).unwrap();
    FrameStore::open_in(a.path()).expect("nothing left to tell the runs apart");

    // Format 1 has no id: it opens with a warning, reads the same frames, and only its
    // particle count is checked.
    let c = tempfile::tempdir().unwrap();
    run_of_width(c.path(), 1.5);
    assert_eq!(store_bytes(c.path()), original, "deterministic");
    let frames: Vec<_> = {
        let mut s = FrameStore::open_in(c.path()).unwrap();
        (0..s.frame_count())
            .map(|k| s.read_frame(k).unwrap())
            .collect()
    };
    to_format_1(c.path());
    let mut old = FrameStore::open_in(c.path()).unwrap();
    assert_eq!((old.format(), old.run_id()), (1, None));
    assert!(
        old.warnings()[0].contains("frame store format 1 (before the run id)"),
        "{:?}",
        old.warnings()
    );
    assert_eq!(old.frame_count(), frames.len());
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(
            &old.read_frame(k).unwrap(),
            f,
            "frame {k} reads as in format 2"
        );
    }
    drop(old);
    let d = b;
    to_format_1(d.path());
    copy(d.path(), c.path());
    let e = FrameStore::open_in(c.path()).unwrap_err().to_string();
    assert!(
        e.ends_with(&format!(
            "frames.bin: belongs to another run ({nb} particles, the folder's run has {na} by its summary.json)"
        )),
        "{e}"
    );
}

#[test]
fn a_summary_json_that_is_not_one_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(&towed(), d, &opts(), |_| {}).unwrap();
    let summary = d.join("summary.json");
    std::fs::write(&summary, "{\"run_id\": 7}").unwrap();
    let e = FrameStore::open_in(d).unwrap_err().to_string();
    assert!(
        e.contains("summary.json: run_id 7 is not a run id (16 hex digits)"),
        "{e}"
    );
    std::fs::write(&summary, "not json").unwrap();
    let e = FrameStore::open_in(d).unwrap_err().to_string();
    assert!(e.contains("summary.json: not JSON"), "{e}");
    // A summary of before the run id: the other checks only.
    std::fs::write(&summary, "{\"particles\": 1}").unwrap();
    let e = FrameStore::open_in(d).unwrap_err().to_string();
    assert!(
        e.contains("the folder's run has 1 by its summary.json"),
        "{e}"
    );
}
