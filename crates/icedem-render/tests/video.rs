//! Rule: a video is an MP4 from ffmpeg when it is installed, numbered PNGs otherwise, one
//! picture per stored frame in the time range, and a failed video leaves no file that looks
//! complete; a video's frames share one colour range unless each is to have its own.
mod common;

use common::*;
use glam::DVec3;
use icedem::output::frame_store::FrameRef;
use icedem::output::FrameStoreWriter;
use icedem_render::headless::{
    ffmpeg_available, png_folder, render_video, Painter, Picture, VideoOutput,
};
use icedem_render::render::view_projection;
use icedem_render::source::Results;

fn picture() -> Picture {
    Picture {
        width: 321, // odd: the video makes it even
        height: 240,
        ..Picture::default()
    }
}

#[test]
fn without_ffmpeg_the_frames_are_numbered_pngs() {
    if device().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    let out = dir.path().join("run.mp4");
    let mut calls = Vec::new();
    let r = render_video(
        Results::open(dir.path()).unwrap(),
        &picture(),
        &out,
        10.0,
        (0.1, 0.3),
        false,
        |d, t| calls.push((d, t)),
    )
    .unwrap();
    let folder = png_folder(&out);
    assert_eq!(r, VideoOutput::Pngs(folder.clone()));
    assert_eq!(calls, [(1, 3), (2, 3), (3, 3)], "frames at 0.1, 0.2, 0.3 s");
    let mut names: Vec<_> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    );
    let img = image::open(folder.join("frame_00000.png")).unwrap();
    assert_eq!((img.width(), img.height()), (320, 240));
    assert!(!out.exists());
    let e = render_video(
        Results::open(dir.path()).unwrap(),
        &picture(),
        &out,
        10.0,
        (5.0, 6.0),
        false,
        |_, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no frames between 5 s and 6 s"), "{e}");
}

#[test]
fn with_ffmpeg_the_video_is_an_mp4() {
    if device().is_none() {
        return;
    }
    if !ffmpeg_available() {
        eprintln!("skipped: ffmpeg is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    let out = dir.path().join("run.mp4");
    let r = render_video(
        Results::open(dir.path()).unwrap(),
        &picture(),
        &out,
        25.0,
        (f64::NEG_INFINITY, f64::INFINITY),
        true,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(r, VideoOutput::Mp4(out.clone()));
    let bytes = std::fs::read(&out).unwrap();
    // An MP4 starts with its `ftyp` box.
    assert_eq!(&bytes[4..8], b"ftyp");
    assert!(!dir.path().join("run.mp4.partial").exists());
}

/// The colour at particle `k` in each PNG frame of the video of `dir` drawn with `picture`.
fn colours_of(dir: &std::path::Path, picture: &Picture, k: usize) -> Vec<[u8; 3]> {
    let out = dir.join("run.mp4");
    let folder = png_folder(&out);
    let _ = std::fs::remove_dir_all(&folder);
    render_video(
        Results::open(dir).unwrap(),
        picture,
        &out,
        10.0,
        (f64::NEG_INFINITY, f64::INFINITY),
        false,
        |_, _| {},
    )
    .unwrap();
    // The particles hold still, so the video's camera (fitted to all its frames) is the one
    // a painter fits to its first.
    let mut p = Painter::new(Results::open(dir).unwrap(), picture).unwrap();
    p.draw(0, picture).unwrap();
    let (w, h) = (picture.width, picture.height);
    let sw = w - picture.bar_room();
    let clip = view_projection(&p.camera(picture), sw, h) * p.scene.local(particle(k)).extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let x = ((ndc.x + 1.0) * 0.5 * sw as f32) as u32;
    let y = ((1.0 - ndc.y) * 0.5 * h as f32) as u32;
    let mut names: Vec<_> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    names.sort();
    names
        .iter()
        .map(|f| image::open(f).unwrap().to_rgb8().get_pixel(x, y).0)
        .collect()
}

#[test]
fn a_speed_has_one_colour_in_every_frame_of_a_video() {
    if device().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    // Two frames: speeds 0, 1, 2, 3 m/s and then 0, 1, 2, 6 m/s. Particle 1 moves at 1 m/s
    // in both, a third of the first frame's spread and a sixth of the second's.
    let n = SPEEDS.len();
    let mut w = FrameStoreWriter::create(&dir.path().join("frames.bin"), n).unwrap();
    for (k, top) in [3.0, 6.0].into_iter().enumerate() {
        let speeds = [0.0, 1.0, 2.0, top];
        w.write_frame(&FrameRef {
            time: k as f64 * 0.1,
            step: k as u64,
            structure_displacement: DVec3::ZERO,
            positions: &(0..n).map(particle).collect::<Vec<_>>(),
            velocities: &speeds.map(|s| DVec3::new(s, 0.0, 0.0)),
            angular_velocities: &vec![DVec3::ZERO; n],
            diameters: &vec![DIAMETER; n],
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .unwrap();
    }
    w.finish().unwrap();
    let mut picture = Picture {
        width: 480,
        height: 320,
        view: icedem_render::camera::View::Top,
        orthographic: true,
        ..Picture::default()
    };
    picture.look.style.lighting = false;
    picture.look.style.water[3] = 0;
    let one = colours_of(dir.path(), &picture, 1);
    assert_eq!(one.len(), 2);
    assert_eq!(one[0], one[1], "1 m/s in frame 0 and frame 1");
    // On the run's range 0..6 m/s, 1 m/s is a sixth up the map.
    let map = picture.look.map.at(1.0 / 6.0);
    assert!(
        one[0].iter().zip(map).all(|(a, b)| a.abs_diff(b) <= 3),
        "{:?} against {map:?}",
        one[0]
    );
    // Asked for, each frame has its own range, and the colours differ.
    picture.range_per_frame = true;
    let own = colours_of(dir.path(), &picture, 1);
    assert_ne!(own[0], own[1]);
}
