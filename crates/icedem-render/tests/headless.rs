//! Rule: a headless picture shows the structure in its colour where it is, the fastest
//! particle in the top colour of the map, the structure through see-through water, and the
//! crushed fraction on its fixed 0..1 bar with removed particles left out; an adapter is
//! chosen for what drawing needs, and where none has it the error names what each lacks; a
//! uniform field is one colour with a bar whose labels differ, and the fitted camera shows
//! the whole model filling the picture.
mod common;

use common::*;
use glam::DVec3;
use icedem::output::frame_store::FrameRef;
use icedem::output::FrameStoreWriter;
use icedem_render::camera::View;
use icedem_render::colour::{ColorBy, ColorMap, Range};
use icedem_render::headless::{Painter, Picture};
use icedem_render::render::view_projection;
use icedem_render::source::Results;

const W: u32 = 480;
const H: u32 = 320;

/// The pixel (column, row) where the world point `p` lands in `picture`.
fn pixel(painter: &Painter, picture: &Picture, p: glam::DVec3) -> (usize, usize) {
    let cam = painter.camera(picture);
    // The scene takes the picture less the colour bar's strip at the right.
    let sw = W - picture.bar_room();
    let clip = view_projection(&cam, sw, H) * painter.scene.local(p).extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let x = ((ndc.x + 1.0) * 0.5 * sw as f32) as usize;
    let y = ((1.0 - ndc.y) * 0.5 * H as f32) as usize;
    (x, y)
}

fn at(rgb: &[u8], (x, y): (usize, usize)) -> [u8; 3] {
    let i = (y * W as usize + x) * 3;
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

fn near(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

fn painter(dir: &std::path::Path, picture: &Picture) -> Option<Painter> {
    device()?;
    write_folder(dir);
    Some(Painter::new(Results::open(dir).unwrap(), picture).unwrap())
}

fn top_view() -> Picture {
    let mut p = Picture {
        width: W,
        height: H,
        view: View::Top,
        orthographic: true,
        color_bar: false,
        ..Picture::default()
    };
    p.look.style.lighting = false;
    p.look.style.water[3] = 0;
    p.look.map = ColorMap::Turbo;
    p
}

#[test]
fn structure_and_fastest_particle_have_their_colours() {
    let dir = tempfile::tempdir().unwrap();
    let picture = top_view();
    let Some(mut p) = painter(dir.path(), &picture) else {
        return;
    };
    let (rgb, range) = p.draw(0, &picture).unwrap();
    assert_eq!((range.min, range.max), (0.0, 3.0));
    let s = picture.look.style.structure;
    let plate = at(&rgb, pixel(&p, &picture, PLATE_CENTRE));
    assert!(
        near(plate, [s[0], s[1], s[2]], 1),
        "structure pixel {plate:?}, its colour {s:?}"
    );
    let fastest = at(&rgb, pixel(&p, &picture, particle(3)));
    let top = ColorMap::Turbo.at(1.0);
    assert!(
        near(fastest, top, 2),
        "fastest particle {fastest:?}, top of the map {top:?}"
    );
    let slowest = at(&rgb, pixel(&p, &picture, particle(0)));
    assert!(
        near(slowest, ColorMap::Turbo.at(0.0), 2),
        "slowest {slowest:?}"
    );
    // Between the particles lies the background.
    let gap = at(&rgb, pixel(&p, &picture, (particle(1) + particle(2)) * 0.5));
    assert_eq!(gap, picture.look.style.background);
}

#[test]
fn see_through_water_shows_the_structure_under_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut picture = top_view();
    let Some(mut p) = painter(dir.path(), &picture) else {
        return;
    };
    let s = picture.look.style.structure;
    let s = [s[0], s[1], s[2]];
    picture.look.style.water = [20, 60, 200, 255];
    let (rgb, _) = p.draw(0, &picture).unwrap();
    let where_ = pixel(&p, &picture, PLATE_CENTRE);
    assert!(
        near(at(&rgb, where_), [20, 60, 200], 1),
        "opaque water hides the plate: {:?}",
        at(&rgb, where_)
    );
    picture.look.style.water[3] = 128;
    let (rgb, _) = p.draw(0, &picture).unwrap();
    let mixed = at(&rgb, where_);
    for c in 0..3 {
        let (lo, hi) = (s[c].min([20, 60, 200][c]), s[c].max([20, 60, 200][c]));
        assert!(
            mixed[c] > lo && mixed[c] < hi,
            "channel {c}: {mixed:?} not between {s:?} and the water"
        );
    }
    // The particles float above the water (z = 0.1 > 0): the water does not tint them.
    let fastest = at(&rgb, pixel(&p, &picture, particle(3)));
    assert!(near(fastest, ColorMap::Turbo.at(1.0), 2), "{fastest:?}");
}

#[test]
fn a_picture_has_its_colour_bar_and_saves_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let mut picture = top_view();
    picture.color_bar = true;
    let Some(mut p) = painter(dir.path(), &picture) else {
        return;
    };
    let (rgb, _) = p.draw(2, &picture).unwrap();
    // The bar is in the right quarter: it holds the map's top and bottom colours.
    let right = |c: [u8; 3]| {
        (0..H as usize)
            .any(|y| (3 * W as usize / 4..W as usize).any(|x| near(at(&rgb, (x, y)), c, 3)))
    };
    assert!(right(ColorMap::Turbo.at(1.0)) && right(ColorMap::Turbo.at(0.0)));
    for ext in ["png", "jpg", "bmp"] {
        let out = dir.path().join(format!("pic.{ext}"));
        icedem_render::headless::save_image(&rgb, (W, H), &out).unwrap();
        let img = image::open(&out).unwrap();
        assert_eq!((img.width(), img.height()), (W, H), "{ext}");
    }
    let bad = icedem_render::headless::save_image(&rgb, (W, H), &dir.path().join("pic.tiff"));
    assert!(bad.unwrap_err().to_string().contains(".png, .jpg"));
}

#[test]
fn crushed_fraction_has_its_fixed_bar_and_removed_particles_are_not_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let mut picture = top_view();
    picture.look.color_by = ColorBy::CrushedFraction;
    let Some(_) = painter(dir.path(), &picture) else {
        return;
    };
    // The fixture's frames again, frame 1 with particle 1 half crushed away, particle 2
    // removed (diameter 0, as a run stores it), particle 3 three quarters crushed away.
    let n = SPEEDS.len();
    let now = [
        DIAMETER,
        DIAMETER * 0.5_f64.cbrt(),
        0.0,
        DIAMETER * 0.25_f64.cbrt(),
    ];
    let mut w = FrameStoreWriter::create(&dir.path().join("frames.bin"), n).unwrap();
    for (k, d) in [[DIAMETER; 4], now].iter().enumerate() {
        let positions: Vec<DVec3> = (0..n).map(particle).collect();
        w.write_frame(&FrameRef {
            time: k as f64 * 0.1,
            step: k as u64,
            structure_displacement: DVec3::ZERO,
            positions: &positions,
            velocities: &vec![DVec3::ZERO; n],
            angular_velocities: &vec![DVec3::ZERO; n],
            diameters: d,
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .unwrap();
    }
    w.finish().unwrap();
    let mut p = Painter::new(Results::open(dir.path()).unwrap(), &picture).unwrap();
    let (rgb, range) = p.draw(1, &picture).unwrap();
    assert_eq!(range, Range { min: 0.0, max: 1.0 });
    let colour = |k: usize| at(&rgb, pixel(&p, &picture, particle(k)));
    let map = |t: f32| ColorMap::Turbo.at(t);
    assert!(near(colour(0), map(0.0), 2), "untouched {:?}", colour(0));
    assert!(near(colour(1), map(0.5), 4), "half {:?}", colour(1));
    assert!(
        near(colour(3), map(0.75), 4),
        "three quarters {:?}",
        colour(3)
    );
    assert_eq!(colour(2), picture.look.style.background, "removed");
    // A fixed range still wins over the natural one.
    picture.look.range = Some(Range {
        min: 0.5,
        max: 0.75,
    });
    let (rgb, _) = p.draw(1, &picture).unwrap();
    assert!(near(
        at(&rgb, pixel(&p, &picture, particle(1))),
        map(0.0),
        2
    ));
    // A frame's own range leaves the removed particle (diameter 0) out.
    picture.look.range = None;
    picture.look.color_by = ColorBy::Diameter;
    let (_, range) = p.draw(1, &picture).unwrap();
    assert_eq!(
        range,
        Range {
            min: (DIAMETER * 0.25_f64.cbrt()) as f32,
            max: DIAMETER as f32
        }
    );
}

#[test]
fn drawing_needs_nothing_a_webgl2_adapter_lacks_and_a_lack_is_named() {
    if device().is_none() {
        return;
    }
    // The adapter chosen for drawing has what drawing needs.
    let needs = icedem_render::headless::needs();
    let adapter = icedem_gpu::device::choose_adapter(&needs, wgpu::Backends::all()).unwrap();
    assert!(needs.missing(&adapter).is_empty());
    // Needs that no adapter meets: the error names each adapter and what it lacks.
    let mut impossible = needs.clone();
    impossible.limits.max_bind_groups = u32::MAX;
    let why = icedem_gpu::device::choose_adapter(&impossible, wgpu::Backends::all()).unwrap_err();
    let name = adapter.get_info().name;
    assert!(
        why.contains(&format!("{name} (")) && why.contains("lacks for drawing: "),
        "{why}"
    );
    assert!(
        why.contains(&format!(
            "max_bind_groups {} (needs {})",
            adapter.limits().max_bind_groups,
            u32::MAX
        )),
        "{why}"
    );
    let e = icedem_render::headless::RenderError::NoAdapter(why).to_string();
    assert!(
        e.starts_with("no usable GPU adapter for drawing (") && e.contains("mesa-vulkan-drivers"),
        "{e}"
    );
}

/// Writes a one-frame store of `n` particles in a 10 × n/10 grid 0.7 m apart at z = 0.1,
/// moving along x at `speed(i)` m/s.
fn write_grid(dir: &std::path::Path, n: usize, speed: impl Fn(usize) -> f64) {
    let positions: Vec<DVec3> = (0..n)
        .map(|i| {
            DVec3::new(
                -3.0 + 0.7 * (i % 10) as f64,
                -1.0 + 0.7 * (i / 10) as f64,
                0.1,
            )
        })
        .collect();
    let velocities: Vec<DVec3> = (0..n).map(|i| DVec3::new(speed(i), 0.0, 0.0)).collect();
    let mut w = FrameStoreWriter::create(&dir.join("frames.bin"), n).unwrap();
    w.write_frame(&FrameRef {
        time: 0.0,
        step: 0,
        structure_displacement: DVec3::ZERO,
        positions: &positions,
        velocities: &velocities,
        angular_velocities: &vec![DVec3::ZERO; n],
        diameters: &vec![DIAMETER; n],
        bodies: &vec![0; n],
        broken_bonds: &vec![0; n],
    })
    .unwrap();
    w.finish().unwrap();
}

#[test]
fn a_sheet_at_one_uniform_speed_is_one_colour_and_its_bar_labels_differ() {
    let dir = tempfile::tempdir().unwrap();
    let picture = top_view();
    let Some(_) = painter(dir.path(), &picture) else {
        return;
    };
    // 1 m/s but for f32 round-off, as the level-cone sheet's first frames hold it.
    let n = 40;
    write_grid(dir.path(), n, |i| 1.0 + (i % 3) as f64 * 2e-7);
    let mut p = Painter::new(Results::open(dir.path()).unwrap(), &picture).unwrap();
    let (rgb, range) = p.draw(0, &picture).unwrap();
    let centres: Vec<DVec3> = (0..n)
        .map(|i| {
            DVec3::new(
                -3.0 + 0.7 * (i % 10) as f64,
                -1.0 + 0.7 * (i / 10) as f64,
                0.1,
            )
        })
        .collect();
    let colours: Vec<[u8; 3]> = centres
        .iter()
        .map(|&c| at(&rgb, pixel(&p, &picture, c)))
        .collect();
    let mid = ColorMap::Turbo.at(0.5);
    for (i, c) in colours.iter().enumerate() {
        assert!(
            near(*c, mid, 2),
            "particle {i}: {c:?}, mid-map {mid:?}, {range:?}"
        );
    }
    assert!(colours.iter().all(|c| *c == colours[0]), "{colours:?}");
    let t = range.ticks();
    assert!(t[0] != t[1] && t[1] != t[2], "{t:?}");
}

#[test]
fn the_fitted_camera_shows_the_whole_model_filling_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let picture = top_view();
    let Some(mut p) = painter(dir.path(), &picture) else {
        return;
    };
    let (rgb, _) = p.draw(0, &picture).unwrap();
    let bg = picture.look.style.background;
    let cols: Vec<usize> = (0..W as usize)
        .filter(|&x| (0..H as usize).any(|y| at(&rgb, (x, y)) != bg))
        .collect();
    let (first, last) = (cols[0], *cols.last().unwrap());
    // The row of particles (x −3.3 .. 0.3) and the plate (1.5 .. 2.5): the model's box is
    // 5.8 m wide and the picture wider than tall, so its width sets the fit.
    let fill = (last + 1 - first) as f32 / W as f32;
    assert!(
        fill > 0.88 && first > 0 && last < W as usize - 1,
        "model spans columns {first}..={last} of {W}: {fill}"
    );
    // Magnified 2×, the view's middle half: the plate's centre, 2.4 m from the box's
    // centre at x −0.4, moves twice as far from the picture's centre.
    let mut zoomed = picture;
    zoomed.zoom = 2.0;
    let (cx, _) = pixel(&p, &picture, PLATE_CENTRE);
    let (zx, _) = pixel(&p, &zoomed, PLATE_CENTRE);
    let half = W as f32 / 2.0;
    let (a, b) = (cx as f32 - half, zx as f32 - half);
    assert!((b - 2.0 * a).abs() < 3.0, "{cx} → {zx}");
}
