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

/// The share of the picture's half-width and half-height left around a fitted box's
/// projection [-], so the model fills the frame but no sphere touches its edge.
pub const FIT_MARGIN: f32 = 0.05;

impl Camera {
    /// A camera that shows the box `lo..hi` [m] from `view`, fitted to a viewport of
    /// `aspect` = width / height ([`Camera::fit`]).
    pub fn framing(lo: Vec3, hi: Vec3, view: View, aspect: f32) -> Camera {
        let (yaw, pitch) = view.angles();
        let mut c = Camera {
            target: (lo + hi) * 0.5,
            distance: 1.0,
            yaw,
            pitch,
            fov_y: 35f32.to_radians(),
            orthographic: false,
        };
        c.fit(lo, hi, aspect);
        c
    }

    /// Keeps the direction, projection and field of view, and aims at the centre of the box
    /// `lo..hi` [m] from the distance at which its projection just fits a viewport of
    /// `aspect` = width / height with [`FIT_MARGIN`] to spare: the nearest distance where
    /// every corner is inside, so the box's widest side fills the picture.
    pub fn fit(&mut self, lo: Vec3, hi: Vec3, aspect: f32) {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        self.target = (lo + hi) * 0.5;
        let back = self.back();
        let right = Vec3::Z.cross(back).normalize_or(Vec3::X);
        let up = back.cross(right);
        // Half the visible height and width per metre of distance (see `visible_height`).
        let ty = (self.fov_y * 0.5).tan() / aspect.min(1.0);
        let tx = ty * aspect;
        let room = 1.0 + FIT_MARGIN;
        let (mut fit, mut nearest) = (0.0f32, f32::NEG_INFINITY);
        for k in 0..8 {
            let p = Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            ) - self.target;
            let (x, y, toward) = (p.dot(right).abs(), p.dot(up).abs(), p.dot(back));
            nearest = nearest.max(toward);
            // In perspective a corner `toward` metres nearer the eye than the target is seen
            // from distance − toward, so it needs that much more; in orthographic the scale
            // is the distance alone.
            let ahead = if self.orthographic { 0.0 } else { toward };
            fit = fit.max(ahead + room * x / tx).max(ahead + room * y / ty);
        }
        // In perspective the eye stays outside the box, in front of the near plane
        // (distance / 1000); an orthographic view sees behind its eye too (`projection`), so
        // its distance, which is its scale, needs no such room.
        let outside = if self.orthographic {
            0.0
        } else {
            1.01 * nearest
        };
        self.distance = fit.max(outside).max(1e-3);
    }

    /// Narrows the field of view by `factor` (> 1 shows 1/factor of the width and height,
    /// at every depth alike, where moving nearer would enlarge the near side more and cut
    /// it off).
    pub fn magnify(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.fov_y = 2.0 * ((self.fov_y * 0.5).tan() / factor).atan();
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
            // Depth runs from as far behind the eye as before it: the distance sets an
            // orthographic view's scale, and a box fitted close (a tall one from above)
            // may reach behind the eye.
            let w = h * aspect;
            Mat4::orthographic_rh(-w, w, -h, h, -far, far)
        } else {
            let fov_y = 2.0 * (h / self.distance).atan();
            Mat4::perspective_rh(fov_y, aspect, near, far)
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule: the camera looks at its target, a fit shows the whole box filling the picture,
    // axis views look along their axis, magnifying scales the picture.
    use super::*;

    fn to_ndc(c: &Camera, p: Vec3, aspect: f32) -> Vec3 {
        let clip = c.projection(aspect) * c.view() * p.extend(1.0);
        clip.truncate() / clip.w
    }

    fn corners(lo: Vec3, hi: Vec3) -> impl Iterator<Item = Vec3> {
        (0..8).map(move |k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
    }

    #[test]
    fn a_fitted_box_is_inside_the_picture_and_fills_most_of_it() {
        // A flat sheet and a tall one, as the ice and a cone make them.
        for (lo, hi) in [
            (Vec3::new(-3.0, -2.0, -0.5), Vec3::new(5.0, 2.0, 1.5)),
            (Vec3::new(-0.5, -0.5, -4.0), Vec3::new(0.5, 0.5, 4.0)),
        ] {
            for view in View::ALL {
                for ortho in [false, true] {
                    for aspect in [1.5, 0.6, 16.0 / 9.0] {
                        let mut c = Camera::framing(lo, hi, view, aspect);
                        c.orthographic = ortho;
                        c.fit(lo, hi, aspect);
                        let centre = to_ndc(&c, c.target, aspect);
                        assert!(centre.x.abs() < 1e-4 && centre.y.abs() < 1e-4);
                        let mut reach = 0.0f32;
                        for p in corners(lo, hi) {
                            let q = to_ndc(&c, p, aspect);
                            let what =
                                format!("{view:?} ortho {ortho} aspect {aspect}: {p} at {q}");
                            assert!(q.x.abs() < 1.0 && q.y.abs() < 1.0, "{what}");
                            assert!((0.0..1.0).contains(&q.z), "{what}: depth {}", q.z);
                            reach = reach.max(q.x.abs()).max(q.y.abs());
                        }
                        // The widest corner sits at the margin: the box fills the picture
                        // across its longer side, not half of it as a bounding sphere did.
                        assert!(
                            reach > 0.9 / (1.0 + FIT_MARGIN),
                            "{view:?} ortho {ortho} aspect {aspect}: reach {reach}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_named_view_after_zooming_shows_the_whole_box_again() {
        let (lo, hi) = (Vec3::new(-3.0, -2.0, -0.2), Vec3::new(3.0, 2.0, 0.2));
        let mut c = Camera::framing(lo, hi, View::Iso, 1.5);
        c.zoom(0.2);
        c.pan(0.3, 0.1);
        c.set_view(View::Top);
        c.fit(lo, hi, 1.5);
        for p in corners(lo, hi) {
            let q = to_ndc(&c, p, 1.5);
            assert!(q.x.abs() < 1.0 && q.y.abs() < 1.0, "{p} at {q}");
        }
    }

    #[test]
    fn magnifying_narrows_the_view_at_every_depth() {
        let (lo, hi) = (Vec3::new(-3.0, -2.0, -0.5), Vec3::new(5.0, 2.0, 1.5));
        let c = Camera::framing(lo, hi, View::Y, 1.5);
        let mut m = c;
        m.magnify(2.0);
        for p in corners(lo, hi) {
            let (a, b) = (to_ndc(&c, p, 1.5), to_ndc(&m, p, 1.5));
            assert!((b.x - 2.0 * a.x).abs() < 1e-4 && (b.y - 2.0 * a.y).abs() < 1e-4);
        }
    }

    #[test]
    fn axis_views_look_along_their_axis() {
        let mut c = Camera::framing(Vec3::ZERO, Vec3::ONE, View::X, 1.0);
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
        let mut c = Camera::framing(Vec3::ZERO, Vec3::ONE, View::Iso, 1.0);
        c.orbit(0.3, 10.0);
        assert!(c.pitch < 90f32.to_radians());
        c.orbit(0.0, -20.0);
        assert!(c.pitch > -90f32.to_radians());
        let d = c.distance;
        c.zoom(0.5);
        assert!((c.distance - d * 0.5).abs() < 1e-5);
    }
}
