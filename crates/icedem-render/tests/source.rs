//! Rule: the player opens a results folder, a folder still being written (and follows it),
//! or a DAT file on its own, and refuses anything else with an error naming the path.
mod common;

use common::*;
use glam::DVec3;
use icedem::output::frame_store::{Frame, FrameRef};
use icedem::output::{AnimationWriter, FrameStoreWriter, ParticleFrame};
use icedem_render::source::Results;

#[test]
fn a_folder_gives_frames_mesh_figures_and_breaks() {
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    let mut r = Results::open(dir.path()).unwrap();
    assert!(r.is_folder());
    assert_eq!(r.frame_count(), FRAMES);
    assert_eq!(r.particle_count(), SPEEDS.len() as u64);
    assert_eq!((r.vertices.len(), r.triangles.len()), (4, 2));
    let titles: Vec<_> = r.figures.iter().map(|f| f.title.as_str()).collect();
    assert_eq!(titles, ["Global ice force", "Broken bonds"]);
    assert_eq!(r.breaks.len(), 2);
    assert_eq!((r.breaks[0].mode, r.breaks[1].mode), (1, 2));
    assert_eq!(r.breaks_until(0.1).len(), 1);
    assert_eq!(r.frame_at(0.25), Some(2));
    let mut f = Frame::default();
    r.read_frame(3, &mut f).unwrap();
    assert!((f.time - 0.3).abs() < 1e-12);
    assert!((f.position(2) - particle(2)).length() < 1e-6);
    let e = r.read_frame(FRAMES, &mut f).unwrap_err().to_string();
    assert!(
        e.contains("frame 5 does not exist: there are 5 frames"),
        "{e}"
    );
}

fn frame(n: usize, t: f64, x: f64) -> (Vec<DVec3>, Vec<DVec3>, f64) {
    (
        (0..n).map(|k| DVec3::new(x + k as f64, 0.0, 0.0)).collect(),
        vec![DVec3::X; n],
        t,
    )
}

fn write(w: &mut FrameStoreWriter, n: usize, t: f64) {
    let (p, v, t) = frame(n, t, t);
    w.write_frame(&FrameRef {
        time: t,
        step: 0,
        structure_displacement: DVec3::ZERO,
        positions: &p,
        velocities: &v,
        angular_velocities: &v,
        diameters: &vec![0.2; n],
        bodies: &vec![0; n],
        broken_bonds: &vec![0; n],
    })
    .unwrap();
}

#[test]
fn a_folder_being_written_is_followed_until_its_files_are_final() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = FrameStoreWriter::create(&dir.path().join("frames.bin"), 3).unwrap();
    write(&mut w, 3, 0.0);
    write(&mut w, 3, 0.1);
    let mut r = Results::open(dir.path()).unwrap();
    assert_eq!(r.frame_count(), 2);
    assert!(
        r.warnings.iter().any(|w| w.contains("unfinished")),
        "{:?}",
        r.warnings
    );
    // No ANIMATION_3D.DAT: the structure is not drawn, and the user is told.
    assert!(r
        .warnings
        .iter()
        .any(|w| w.contains("structure is not drawn")));
    write(&mut w, 3, 0.2);
    // The index's length changed: the new frame is seen.
    assert!(r.refresh());
    assert_eq!(r.frame_count(), 3);
    assert!(!r.refresh(), "nothing new");
    w.finish().unwrap();
    assert!(r.refresh(), "renamed to frames.bin");
    assert_eq!(r.frame_count(), 3);
    let mut f = Frame::default();
    r.read_frame(2, &mut f).unwrap();
    assert!((f.position(0).x - 0.2).abs() < 1e-6);
}

#[test]
fn a_dat_file_plays_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ANIMATION_3D.DAT");
    let verts = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut w = AnimationWriter::create(&path, &verts, &[[0, 1, 2]]).unwrap();
    for k in 0..3 {
        let (p, v, t) = frame(2, k as f64 * 0.5, 10.0 * k as f64);
        w.write_frame(&ParticleFrame {
            time: t,
            ids: &[0, 1],
            positions: &p,
            velocities: &v,
            angular_velocities: &v,
            diameters: &[0.3, 0.4],
            broken_bonds: &[0, 2],
            custom: &[0.0, 2.0],
        })
        .unwrap();
    }
    w.finish().unwrap();
    let mut r = Results::open(&path).unwrap();
    assert!(!r.is_folder());
    assert_eq!((r.frame_count(), r.particle_count()), (3, 2));
    assert_eq!(r.triangles, [[0, 1, 2]]);
    assert_eq!(r.frame_at(0.7), Some(1));
    let mut f = Frame::default();
    r.read_frame(2, &mut f).unwrap();
    assert!((f.position(1) - DVec3::new(21.0, 0.0, 0.0)).length() < 1e-5);
    assert_eq!(f.broken_bonds, [0, 2]);
    assert_eq!(f.diameters, [0.3, 0.4]);
}

#[test]
fn other_paths_are_refused_with_their_name() {
    let dir = tempfile::tempdir().unwrap();
    let e = Results::open(&dir.path().join("nothing"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("nothing") && e.contains("no such file or folder"),
        "{e}"
    );
    let e = Results::open(dir.path()).err().unwrap().to_string();
    assert!(e.contains("no frames.bin here"), "{e}");
    let bad = dir.path().join("notes.txt");
    std::fs::write(&bad, "hello\n").unwrap();
    let e = Results::open(&bad).err().unwrap().to_string();
    assert!(
        e.contains("notes.txt: expected a results folder of `icedem run`, an ANIMATION_3D.DAT file or a frames.bin file"),
        "{e}"
    );
    // A damaged frame store is an error, not a panic.
    std::fs::write(dir.path().join("frames.bin"), b"ICEDEMFRgarbage").unwrap();
    let e = Results::open(dir.path()).err().unwrap().to_string();
    assert!(e.contains("frames.bin"), "{e}");
}

/// A frame store of three particles: frame 0 at diameter `D0`, then the second particle with
/// half its volume crushed away and the third removed (diameter 0, as a run stores it).
const D0: f64 = 0.4;
fn write_crushed_store(dir: &std::path::Path) {
    let n = 3;
    let mut w = FrameStoreWriter::create(&dir.join("frames.bin"), n).unwrap();
    let crushed = [D0, D0 * 0.5_f64.cbrt(), 0.0];
    for (k, d) in [[D0; 3], crushed, crushed].iter().enumerate() {
        let (p, v, t) = frame(n, k as f64 * 0.1, 0.0);
        w.write_frame(&FrameRef {
            time: t,
            step: k as u64,
            structure_displacement: DVec3::ZERO,
            positions: &p,
            velocities: &v,
            angular_velocities: &v,
            diameters: d,
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_frame_store_gives_the_start_of_the_run_from_its_frame_0() {
    use icedem_render::colour::ColorBy;
    let dir = tempfile::tempdir().unwrap();
    write_crushed_store(dir.path());
    let mut r = Results::open(dir.path()).unwrap();
    // Taken at the first frame read, which need not be frame 0.
    assert!(r.initial_diameters(2).is_err());
    let mut f = Frame::default();
    r.read_frame(2, &mut f).unwrap();
    let d0 = r.initial_diameters(2).unwrap();
    assert_eq!(*d0, [D0 as f32; 3]);
    let v = ColorBy::CrushedFraction.values(&f, Some(&d0)).unwrap();
    assert_eq!(v[0], 0.0);
    assert!((v[1] - 0.5).abs() < 1e-6, "{v:?}");
    assert!(v[2].is_nan(), "removed: {v:?}");
    let e = r.initial_diameters(3).unwrap_err();
    assert!(e.contains("frame 3 does not exist"), "{e}");

    // A frame 0 that cannot be read leaves the fraction unknown, and says why.
    let path = dir.path().join("frames.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    let header = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    bytes[header + 80] ^= 0xff; // inside frame 0's positions: its CRC fails
    std::fs::write(&path, &bytes).unwrap();
    let mut r = Results::open(dir.path()).unwrap();
    r.read_frame(1, &mut f).unwrap();
    let e = r.initial_diameters(1).unwrap_err();
    assert!(e.contains("frame 0") && e.contains("cannot be read"), "{e}");
}

#[test]
fn a_dat_file_gives_the_start_of_the_run_by_particle_id() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ANIMATION_3D.DAT");
    let verts = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut w = AnimationWriter::create(&path, &verts, &[[0, 1, 2]]).unwrap();
    // Frame 0 holds ids 0, 1, 2; frame 1 has lost id 1 (removed particles are left out of a
    // DAT), lists the others in another order, and holds an id frame 0 lacks.
    let frames: [(&[u32], &[f64]); 2] = [
        (&[0, 1, 2], &[0.3, 0.4, 0.5]),
        (&[2, 0, 7], &[0.5 * 0.5_f64.cbrt(), 0.3, 0.2]),
    ];
    for (k, (ids, d)) in frames.iter().enumerate() {
        let (p, v, t) = frame(ids.len(), k as f64, 0.0);
        w.write_frame(&ParticleFrame {
            time: t,
            ids,
            positions: &p,
            velocities: &v,
            angular_velocities: &v,
            diameters: d,
            broken_bonds: &vec![0; ids.len()],
            custom: &vec![0.0; ids.len()],
        })
        .unwrap();
    }
    w.finish().unwrap();
    let mut r = Results::open(&path).unwrap();
    let mut f = Frame::default();
    r.read_frame(1, &mut f).unwrap();
    let d0 = r.initial_diameters(1).unwrap();
    assert_eq!(d0[..2], [0.5, 0.3]);
    assert!(d0[2].is_nan(), "id 7 is not in the first frame: {d0:?}");
    let v = icedem_render::colour::ColorBy::CrushedFraction
        .values(&f, Some(&d0))
        .unwrap();
    assert!(
        (v[0] - 0.5).abs() < 1e-5 && v[1] == 0.0 && v[2].is_nan(),
        "{v:?}"
    );
}

// Issue 22, items 7 and 8: what is not a regular file is refused before it is opened,
// impossible values are errors naming where they are, and a folder plays only its own run's
// frame store.

/// A frame store of `n` particles and `frames` frames (0.1 s apart) of run `id` in `dir`,
/// with `edit` applied to the columns of each frame (numbered) before it is written.
fn write_store(
    dir: &std::path::Path,
    n: usize,
    frames: usize,
    id: u64,
    edit: impl Fn(usize, &mut Vec<DVec3>, &mut Vec<f64>),
) {
    let mut w = FrameStoreWriter::create_for_run(&dir.join("frames.bin"), n, id).unwrap();
    for k in 0..frames {
        let (mut p, v, t) = frame(n, k as f64 * 0.1, 0.0);
        let mut d = vec![0.2; n];
        edit(k, &mut p, &mut d);
        w.write_frame(&FrameRef {
            time: t,
            step: k as u64,
            structure_displacement: DVec3::ZERO,
            positions: &p,
            velocities: &v,
            angular_velocities: &v,
            diameters: &d,
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_folder_plays_only_the_frame_store_of_its_own_run() {
    use icedem::output::frame_store::{format_run_id, run_id};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = "title = \"mine\"\n";
    let id = run_id(scenario);
    std::fs::write(d.join("scenario.resolved.toml"), scenario).unwrap();
    std::fs::write(
        d.join("summary.json"),
        format!(
            "{{\"run_id\": \"{}\", \"particles\": 3}}",
            format_run_id(id)
        ),
    )
    .unwrap();
    write_store(d, 3, 2, id, |_, _, _| {});
    let r = Results::open(d).unwrap();
    assert_eq!(r.frame_count(), 2);
    // Another run's store: another id, or another particle count.
    write_store(d, 4, 2, run_id("title = \"theirs\"\n"), |_, _, _| {});
    let e = Results::open(d).err().unwrap().to_string();
    assert!(
        e.contains("frames.bin: belongs to another run (run id ")
            && e.contains(&format!(
                "the folder's run is {} by its summary.json",
                format_run_id(id)
            )),
        "{e}"
    );
    write_store(d, 4, 2, id, |_, _, _| {});
    let e = Results::open(d).err().unwrap().to_string();
    assert!(
        e.contains(
            "belongs to another run (4 particles, the folder's run has 3 by its summary.json)"
        ),
        "{e}"
    );
    // Named as a file, the folder's store is played with its folder (and checked the same).
    let e = Results::open(&d.join("frames.bin"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("belongs to another run (4 particles"), "{e}");
    // A store of another name plays on its own, unchecked, and says so.
    std::fs::rename(d.join("frames.bin"), d.join("copy.bin")).unwrap();
    std::fs::rename(d.join("frames.idx"), d.join("copy.idx")).unwrap();
    let r = Results::open(&d.join("copy.bin")).unwrap();
    assert_eq!(r.particle_count(), 4);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("a frame store on its own")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn impossible_frame_values_are_errors_naming_frame_and_particle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_store(d, 3, 3, 0, |k, p, _| {
        if k == 2 {
            p[1].x = f64::NAN;
        }
    });
    let mut r = Results::open(d).unwrap();
    let mut f = Frame::default();
    r.read_frame(1, &mut f).unwrap();
    let e = r.read_frame(2, &mut f).unwrap_err().to_string();
    assert!(
        e.contains("frames.bin: frame 2 (byte offset")
            && e.contains("particle 1: position NaN 0 0 [m, from the origin] is not finite"),
        "{e}"
    );
    write_store(d, 3, 3, 0, |k, _, dia| {
        if k == 0 {
            dia[2] = -5.0;
        }
    });
    let mut r = Results::open(d).unwrap();
    let e = r.read_frame(0, &mut f).unwrap_err().to_string();
    assert!(
        e.contains("frame 0 (byte offset") && e.contains("particle 2: diameter -5 [m] is negative"),
        "{e}"
    );

    // ANIMATION_3D.DAT: a NaN zone time, with file and line.
    let path = d.join("ANIMATION_3D.DAT");
    let mut w = AnimationWriter::create(&path, &[], &[]).unwrap();
    let (p, v, _) = frame(1, 0.0, 0.0);
    w.write_frame(&ParticleFrame {
        time: f64::NAN,
        ids: &[0],
        positions: &p,
        velocities: &v,
        angular_velocities: &v,
        diameters: &[0.2],
        broken_bonds: &[0],
        custom: &[0.0],
    })
    .unwrap();
    w.finish().unwrap();
    let e = Results::open(&path).err().unwrap().to_string();
    assert!(
        e.contains("ANIMATION_3D.DAT:5: ZONE T: `NaN` [s] is not a finite number"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_before_it_is_opened() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_folder(d);
    let fifo = |p: &std::path::Path| {
        let _ = std::fs::remove_file(p);
        std::process::Command::new("mkfifo")
            .arg(p)
            .status()
            .is_ok_and(|s| s.success())
    };
    // Each would block the reader forever if it were opened.
    for name in ["frames.idx", "ANIMATION_3D.DAT", "frames.bin"] {
        write_folder(d);
        let p = d.join(name);
        if !fifo(&p) {
            return;
        }
        let e = Results::open(d).err().unwrap().to_string();
        assert!(
            e.contains(&format!(
                "{} is a FIFO (named pipe), not a regular file",
                p.display()
            )),
            "{name}: {e}"
        );
        let e = Results::open(&p).err().unwrap().to_string();
        assert_eq!(
            e,
            format!("{} is a FIFO (named pipe), not a regular file", p.display())
        );
    }
    // A time history or the breaks as a FIFO: not shown, and the user is told why.
    write_folder(d);
    if !fifo(&d.join("bond_breaks.csv")) {
        return;
    }
    let r = Results::open(d).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("bond_breaks.csv is a FIFO (named pipe), not a regular file")),
        "{:?}",
        r.warnings
    );
    if !fifo(&d.join("bonds.csv")) {
        return;
    }
    let r = Results::open(d).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("bonds.csv is a FIFO (named pipe), not a regular file")),
        "{:?}",
        r.warnings
    );
}
