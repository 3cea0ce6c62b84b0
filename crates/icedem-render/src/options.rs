//! How a picture looks, as a user asks for it: the options of `icedem render` and `icedem
//! video` (their flags) and of Python's `Results.render` (its keywords), their defaults and
//! the checks of their values, kept here once so that both faces draw the same picture from
//! the same words and refuse a bad value with the same message.

use crate::camera::View;
use crate::colour::{ColorBy, ColorMap, Range};
use crate::headless::Picture;

/// The look of a picture before it is a [`Picture`]; [`PictureOptions::default`] holds the
/// defaults of `icedem render` (speed, turbo, iso, perspective, zoom 1, 1280×720 pixels,
/// the renderer's colours, water shown, no breaks, lit, a colour bar).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PictureOptions {
    /// What colours the particles.
    pub color_by: ColorBy,
    /// The colour map.
    pub map: ColorMap,
    /// A fixed colour-bar range in the unit of `color_by`, or the picture's own.
    pub range: Option<Range>,
    /// The named view of the camera.
    pub camera: View,
    /// Orthographic projection instead of perspective.
    pub ortho: bool,
    /// Zoom factor (> 0): 2 shows half the width and height of the fitted view [-].
    pub zoom: f32,
    /// Width and height [pixels], each in 16..=8192.
    pub size: (u32, u32),
    /// Background colour, sRGB; `None`: the renderer's.
    pub background: Option<[u8; 3]>,
    /// Structure colour and opacity, sRGB; `None`: the renderer's.
    pub structure_color: Option<[u8; 4]>,
    /// Water colour and opacity, sRGB; `None`: the renderer's.
    pub water_color: Option<[u8; 4]>,
    /// Hide the water plane.
    pub no_water: bool,
    /// Show the bond breaks so far as points.
    pub breaks: bool,
    /// No lighting: every particle shows exactly its colour-bar colour.
    pub flat: bool,
    /// Leave out the colour bar.
    pub no_color_bar: bool,
}

impl Default for PictureOptions {
    fn default() -> Self {
        let p = Picture::default();
        PictureOptions {
            color_by: p.look.color_by,
            map: p.look.map,
            range: p.look.range,
            camera: p.view,
            ortho: p.orthographic,
            zoom: p.zoom,
            size: (p.width, p.height),
            background: None,
            structure_color: None,
            water_color: None,
            no_water: false,
            breaks: p.look.breaks,
            flat: !p.look.style.lighting,
            no_color_bar: !p.color_bar,
        }
    }
}

impl PictureOptions {
    /// The picture these options ask for.
    pub fn picture(&self) -> Picture {
        let mut p = Picture {
            width: self.size.0,
            height: self.size.1,
            view: self.camera,
            orthographic: self.ortho,
            zoom: self.zoom,
            color_bar: !self.no_color_bar,
            ..Picture::default()
        };
        p.look.color_by = self.color_by;
        p.look.map = self.map;
        p.look.range = self.range;
        p.look.breaks = self.breaks;
        p.look.style.lighting = !self.flat;
        if let Some(b) = self.background {
            p.look.style.background = b;
        }
        if let Some(s) = self.structure_color {
            p.look.style.structure = s;
        }
        if let Some(w) = self.water_color {
            p.look.style.water = w;
        }
        if self.no_water {
            p.look.style.water[3] = 0;
        }
        p
    }
}

/// A colour-bar range MIN,MAX (`0,2.5`).
pub fn parse_range(s: &str) -> Result<Range, String> {
    let (a, b) = s.split_once(',').ok_or("expected MIN,MAX, e.g. 0,2.5")?;
    let num = |t: &str| {
        t.trim()
            .parse::<f32>()
            .map_err(|_| format!("`{t}` is not a number"))
    };
    let (min, max) = (num(a)?, num(b)?);
    check_range(min, max).map_err(|_| format!("MIN must be below MAX, both finite, got {s}"))
}

/// A colour-bar range from `min` to `max`: both finite, `min` < `max`.
pub fn check_range(min: f32, max: f32) -> Result<Range, String> {
    if !(min.is_finite() && max.is_finite() && min < max) {
        return Err(format!(
            "MIN must be below MAX, both finite, got {min},{max}"
        ));
    }
    Ok(Range { min, max })
}

/// A picture size WIDTHxHEIGHT (`1920x1080`) [pixels].
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or("expected WIDTHxHEIGHT, e.g. 1920x1080")?;
    let px = |t: &str| match t.trim().parse::<u32>() {
        Ok(v) => check_pixels(v).map_err(|_| pixels_error(t)),
        _ => Err(pixels_error(t)),
    };
    Ok((px(w)?, px(h)?))
}

/// A picture's width or height [pixels], in 16..=8192.
pub fn check_pixels(v: u32) -> Result<u32, String> {
    if (16..=8192).contains(&v) {
        Ok(v)
    } else {
        Err(pixels_error(&v.to_string()))
    }
}

fn pixels_error(t: &str) -> String {
    format!("`{t}` must be a whole number of pixels in 16..=8192")
}

fn hex(s: &str, n: usize) -> Option<Vec<u8>> {
    let s = s.strip_prefix('#').unwrap_or(s);
    if s.len() != 2 * n || !s.is_ascii() {
        return None;
    }
    (0..n)
        .map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).ok())
        .collect()
}

/// A colour `#rrggbb`, sRGB.
pub fn parse_rgb(s: &str) -> Result<[u8; 3], String> {
    let v = hex(s, 3).ok_or_else(|| format!("`{s}` is not a colour #rrggbb"))?;
    Ok([v[0], v[1], v[2]])
}

/// A colour and opacity `#rrggbbaa`, or `#rrggbb` (opaque), sRGB.
pub fn parse_rgba(s: &str) -> Result<[u8; 4], String> {
    if let Some(v) = hex(s, 4) {
        return Ok([v[0], v[1], v[2], v[3]]);
    }
    let [r, g, b] =
        parse_rgb(s).map_err(|_| format!("`{s}` is not a colour #rrggbbaa or #rrggbb"))?;
    Ok([r, g, b, 255])
}

/// A zoom factor: finite and > 0 [-].
pub fn parse_zoom(s: &str) -> Result<f32, String> {
    s.parse::<f32>()
        .ok()
        .and_then(|v| check_zoom(v).ok())
        .ok_or_else(|| format!("must be > 0, got {s}"))
}

/// A zoom factor: finite and > 0 [-].
pub fn check_zoom(v: f32) -> Result<f32, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be > 0, got {v}"))
    }
}

#[cfg(test)]
mod tests {
    // Rule: the option readers accept what `icedem render --help` describes and refuse the
    // rest with a message naming the value; the defaults are the picture's.
    use super::*;

    #[test]
    fn readers_accept_the_documented_forms_and_refuse_the_rest() {
        assert_eq!(parse_size("1920x1080"), Ok((1920, 1080)));
        assert!(parse_size("8x100").unwrap_err().contains("`8`"));
        assert!(check_pixels(9000).unwrap_err().contains("16..=8192"));
        assert_eq!(parse_range("0,2.5"), Ok(Range { min: 0.0, max: 2.5 }));
        assert!(parse_range("2,1").is_err());
        assert!(check_range(f32::NAN, 1.0).is_err());
        assert_eq!(parse_rgb("#ff0080"), Ok([255, 0, 128]));
        assert_eq!(parse_rgba("#ff0080"), Ok([255, 0, 128, 255]));
        assert_eq!(parse_rgba("#ff008040"), Ok([255, 0, 128, 64]));
        assert!(parse_rgb("#zz0000").unwrap_err().contains("#zz0000"));
        assert_eq!(parse_zoom("2"), Ok(2.0));
        assert!(parse_zoom("0").is_err() && parse_zoom("inf").is_err());
        assert_eq!(PictureOptions::default().picture(), Picture::default());
    }
}
