//! The orbit camera: it looks at a target from a distance, turned by yaw about +z (up) and
//! pitch above the x–y plane, in perspective or orthographic projection.

use glam::{Mat4, Vec3};

/// Named views: along the axes, from above, and the default oblique one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// From −x, +y and +z at once (yaw −60°, pitch 30°).
    #[default]
    Iso,
    /// Looking along +x (from −x).
    X,
    /// Looking along +y (from −y).
    Y,
    /// Looking down −z (from above).
    Top,
}

impl View {
    /// Every view, in menu order.
    pub const ALL: [View; 4] = [View::Iso, View::X, View::Y, View::Top];

    /// The name used on the command line and on buttons.
    pub fn name(self) -> &'static str {
        match self {
            View::Iso => "iso",
            View::X => "x",
            View::Y => "y",
            View::Top => "top",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|v| v.name()).collect();
                format!("unknown view `{s}`: choose one of {}", names.join(", "))
            })
    }

    /// (yaw, pitch) [rad].
    fn angles(self) -> (f32, f32) {
        use std::f32::consts::FRAC_PI_2;
        match self {
            View::Iso => (-60f32.to_radians(), 30f32.to_radians()),
            View::X => (0.0, 0.0),
            View::Y => (FRAC_PI_2, 0.0),
            // Just short of straight down, so "up" on the screen stays +y.
            View::Top => (FRAC_PI_2, FRAC_PI_2 - 1e-3),
        }
    }
}

/// An orbit camera, in the renderer's scene coordinates [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point looked at [m].
    pub target: Vec3,
    /// Distance from the target [m].
    pub distance: f32,
    /// Turn about +z; 0 looks along +x [rad].
    pub yaw: f32,
    /// Elevation above the x–y plane [rad], within ±89.9°.
    pub pitch: f32,
    /// Vertical field of view in perspective [rad].
    pub fov_y: f32,
    /// Orthographic instead of perspective.
    pub orthographic: bool,
}

impl Camera {
    /// A camera that shows the box `lo..hi` whole from `view`.
    pub fn framing(lo: Vec3, hi: Vec3, view: View) -> Camera {
        let (yaw, pitch) = view.angles();
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let fov_y = 35f32.to_radians();
        Camera {
            target: (lo + hi) * 0.5,
            // The bounding sphere fits the field of view, with 5 % to spare for the near
            // side's perspective.
            distance: 1.05 * radius / (fov_y * 0.5).sin(),
            yaw,
            pitch,
            fov_y,
            orthographic: false,
        }
    }

    /// Turns to a named view, keeping target and distance.
    pub fn set_view(&mut self, view: View) {
        (self.yaw, self.pitch) = view.angles();
    }

    /// The unit vector from the target to the eye.
    pub fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        // yaw 0 looks along +x, so the eye sits on −x.
        Vec3::new(-cy * cp, -sy * cp, sp)
    }

    /// The eye position [m].
    pub fn eye(&self) -> Vec3 {
        self.target + self.back() * self.distance
    }

    /// Rotates by a drag of (dx, dy) radians.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        let limit = 89.9f32.to_radians();
        self.yaw -= dx;
        self.pitch = (self.pitch + dy).clamp(-limit, limit);
    }

    /// Moves the target in the view plane by (dx, dy) fractions of the visible height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let view = self.view();
        let right = view.row(0).truncate();
        let up = view.row(1).truncate();
        let h = self.visible_height(1.0);
        self.target += (-right * dx + up * dy) * h;
    }

    /// Zooms by `factor` (< 1 comes closer).
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor).clamp(1e-3, 1e7);
    }

    /// The height of the visible region at the target's distance [m], for a viewport of
    /// `aspect` = width / height: the field of view spans the narrower side, so a tall
    /// viewport shows as much width as a square one.
    pub fn visible_height(&self, aspect: f32) -> f32 {
        2.0 * self.distance * (self.fov_y * 0.5).tan() / aspect.min(1.0)
    }

    /// World → view (right-handed, the camera looks down −z of view space).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Z)
    }

    /// View → clip for a viewport of `aspect` = width / height (depth 0..1, wgpu's).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 1e-3).max(1e-4);
        let far = self.distance * 100.0 + 1e3;
        let h = self.visible_height(aspect) * 0.5;
        if self.orthographic {
            let w = h * aspect;
            Mat4::orthographic_rh(-w, w, -h, h, near, far)
        } else {
            let fov_y = 2.0 * (h / self.distance).atan();
            Mat4::perspective_rh(fov_y, aspect, near, far)
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule: the camera looks at its target, framing shows the whole box, axis views look along their axis.
    use super::*;

    fn to_ndc(c: &Camera, p: Vec3, aspect: f32) -> Vec3 {
        let clip = c.projection(aspect) * c.view() * p.extend(1.0);
        clip.truncate() / clip.w
    }

    #[test]
    fn the_target_is_at_the_centre_and_the_box_inside_the_picture() {
        let (lo, hi) = (Vec3::new(-3.0, -2.0, -0.5), Vec3::new(5.0, 2.0, 1.5));
        for view in View::ALL {
            for ortho in [false, true] {
                let mut c = Camera::framing(lo, hi, view);
                c.orthographic = ortho;
                for aspect in [1.5, 0.6] {
                    let centre = to_ndc(&c, c.target, aspect);
                    assert!(
                        centre.x.abs() < 1e-4 && centre.y.abs() < 1e-4,
                        "{view:?} {centre}"
                    );
                    for k in 0..8 {
                        let p = Vec3::new(
                            if k & 1 == 0 { lo.x } else { hi.x },
                            if k & 2 == 0 { lo.y } else { hi.y },
                            if k & 4 == 0 { lo.z } else { hi.z },
                        );
                        let q = to_ndc(&c, p, aspect);
                        assert!(
                            q.x.abs() < 1.0 && q.y.abs() < 1.0,
                            "{view:?} ortho {ortho} aspect {aspect}: {p} at {q}"
                        );
                        assert!((0.0..1.0).contains(&q.z), "{view:?}: depth {}", q.z);
                    }
                }
            }
        }
    }

    #[test]
    fn axis_views_look_along_their_axis() {
        let mut c = Camera::framing(Vec3::ZERO, Vec3::ONE, View::X);
        assert!((c.back() - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-5);
        c.set_view(View::Y);
        assert!((c.back() - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-5);
        c.set_view(View::Top);
        assert!(c.back().z > 0.999);
        // Nearer points are at smaller depth: the eye side of the target first.
        let near = to_ndc(&c, c.target + c.back() * 0.1, 1.0).z;
        let far = to_ndc(&c, c.target - c.back() * 0.1, 1.0).z;
        assert!(near < far);
    }

    #[test]
    fn pitch_stays_short_of_the_poles() {
        let mut c = Camera::framing(Vec3::ZERO, Vec3::ONE, View::Iso);
        c.orbit(0.3, 10.0);
        assert!(c.pitch < 90f32.to_radians());
        c.orbit(0.0, -20.0);
        assert!(c.pitch > -90f32.to_radians());
        let d = c.distance;
        c.zoom(0.5);
        assert!((c.distance - d * 0.5).abs() < 1e-5);
    }
}
