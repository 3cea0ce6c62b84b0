//! Rule: a video is an MP4 from ffmpeg when it is installed, numbered PNGs otherwise, one
//! picture per stored frame in the time range, and a failed video leaves no file that looks
//! complete.
mod common;

use common::*;
use icedem_viewer::headless::{ffmpeg_available, png_folder, render_video, Picture, VideoOutput};
use icedem_viewer::source::Results;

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
