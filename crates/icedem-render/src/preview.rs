//! The views of `icedem preview` drawn by the renderer (issue 24): a
//! [`ViewDrawer`] for [`icedem::output::preview`], whose software path stays for machines
//! without any GPU adapter (its module doc says why). Each view is drawn through an
//! orthographic camera fitted to the view's pixels exactly — from above for the top view,
//! from −y for the side view — so the frame's ticks, drawn by the preview, read true:
//! particles as lit spheres in their body's colour ([`body_color`], the legend's), the
//! structure as a shaded, translucent surface (ice inside it, an overlap, shows through),
//! no water plane (the preview draws the still water line under the ice).

use std::f32::consts::FRAC_PI_2;

use glam::{DVec3, Vec3};
use icedem::output::preview::{body_color, Drawable, ViewArea, ViewDrawer, ViewKind, KEY};
use icedem_gpu::device::ErrorSink;

use crate::camera::{Camera, View};
use crate::colour::pack;
use crate::headless::{device, RenderError};
use crate::render::{Renderer, Sphere, Style, Target};

/// The structure's colour and opacity in the views, sRGB (the preview's grey, see-through).
const STRUCTURE: [u8; 4] = [120, 120, 130, 165];

/// The renderer set up to draw preview views.
pub struct PreviewDrawer {
    renderer: Renderer,
    errors: ErrorSink,
    adapter: String,
}

impl PreviewDrawer {
    /// A drawer on the best adapter that can draw ([`device`]); [`RenderError::NoAdapter`]
    /// where none can.
    pub fn new() -> Result<PreviewDrawer, RenderError> {
        let (device, queue, adapter) = device()?;
        let errors = ErrorSink::install(&device);
        let renderer = Renderer::new(&device, &queue);
        if let Some(e) = errors.take() {
            return Err(RenderError::Draw(format!("{adapter}: {e}")));
        }
        Ok(PreviewDrawer {
            renderer,
            errors,
            adapter,
        })
    }

    /// The adapter drawing, in words.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Hands the particles and the structure of `what` to the renderer, in coordinates
    /// about `origin` [m].
    fn upload(&mut self, what: &Drawable, origin: DVec3) {
        let local = |p: DVec3| (p - origin).as_vec3();
        let spheres: Vec<Sphere> = what
            .dots
            .iter()
            .map(|d| {
                let c = body_color(d.body);
                Sphere {
                    centre: local(d.p).to_array(),
                    radius: d.r as f32,
                    color: pack([c.0, c.1, c.2], 255),
                }
            })
            .collect();
        self.renderer.set_particles(&spheres);
        self.renderer.set_markers(&[]);
        let vertices: Vec<Vec3> = what.triangles.iter().flatten().map(|&v| local(v)).collect();
        let triangles: Vec<[u32; 3]> = (0..what.triangles.len() as u32)
            .map(|k| [3 * k, 3 * k + 1, 3 * k + 2])
            .collect();
        self.renderer.set_structure(&vertices, &triangles);
    }

    /// The view drawn over `background`, RGBA rows top to bottom.
    fn shot(
        &self,
        target: &Target,
        camera: &Camera,
        background: [u8; 3],
    ) -> Result<Vec<u8>, String> {
        let style = Style {
            background,
            structure: STRUCTURE,
            water: [0, 0, 0, 0],
            lighting: true,
        };
        self.renderer.render(target, camera, &style, Vec3::ZERO, 0);
        let read = target.read(self.renderer.device(), self.renderer.queue());
        if let Some(e) = self.errors.take() {
            return Err(format!("{}: {e}", self.adapter));
        }
        read
    }
}

/// The orthographic camera that shows `area` exactly, in coordinates about `origin` [m].
fn camera(area: &ViewArea, origin: DVec3) -> Camera {
    let (w, h) = (
        f64::from(area.width) / area.scale,
        f64::from(area.height) / area.scale,
    );
    let (a, b) = (area.left + 0.5 * w, area.bottom + 0.5 * h);
    let mid = 0.5 * (area.lo + area.hi);
    let (target, view) = match area.kind {
        ViewKind::Top => (DVec3::new(a, b, mid.z), View::Top),
        ViewKind::Side => (DVec3::new(a, mid.y, b), View::Y),
    };
    // With a 90° field of view the visible height is 2 × distance / min(aspect, 1)
    // (`Camera::visible_height`), and an orthographic view's scale is its distance.
    let aspect = area.width.max(1) as f32 / area.height.max(1) as f32;
    let mut c = Camera {
        target: (target - origin).as_vec3(),
        distance: (0.5 * h) as f32 * aspect.min(1.0),
        yaw: 0.0,
        pitch: 0.0,
        fov_y: FRAC_PI_2,
        orthographic: true,
    };
    c.set_view(view);
    c
}

impl ViewDrawer for PreviewDrawer {
    fn describe(&self) -> String {
        format!("particles as lit spheres, drawn on {}", self.adapter)
    }

    fn draw(&mut self, what: &Drawable, area: &ViewArea) -> Result<Vec<u8>, String> {
        let max = self.renderer.device().limits().max_texture_dimension_2d;
        if area.width == 0 || area.height == 0 || area.width > max || area.height > max {
            return Err(format!(
                "a {}x{} view does not fit the GPU's textures ({max} pixels a side)",
                area.width, area.height
            ));
        }
        let origin = 0.5 * (area.lo + area.hi);
        self.upload(what, origin);
        let target = Target::offscreen(self.renderer.device(), area.width, area.height);
        let cam = camera(area, origin);
        // Drawn twice, over white and over the key: a pixel that shows each background is
        // empty; elsewhere the picture over white (the see-through structure over the page).
        let white = [255, 255, 255];
        let on_white = self.shot(&target, &cam, white)?;
        let on_key = self.shot(&target, &cam, KEY)?;
        Ok(on_white
            .chunks_exact(4)
            .zip(on_key.chunks_exact(4))
            .flat_map(|(w, k)| {
                if w[..3] == white && k[..3] == KEY {
                    KEY
                } else {
                    [w[0], w[1], w[2]]
                }
            })
            .collect())
    }
}
