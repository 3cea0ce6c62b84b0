//! The seed program's `ANIMATION_3D.DAT` playback format (SPEC §5.2), version 1.
//!
//! ASCII, `\n` line ends, fields separated by one space, numbers in
//! [`format_f64`](super::format_f64) form (they read back to the written bits). The file is:
//!
//! ```text
//! # IceDEM ANIMATION_3D.DAT version 1
//! # columns: id x y z diameter u v w wx wy wz custom
//! # units: x y z diameter [m]; u v w [m/s]; wx wy wz [rad/s]; custom [as chosen]; triangle nodes are 0-based
//! STRUCTURE NODES=<n> TRIANGLES=<m>
//! <x> <y> <z>                          n lines: structure node coordinates [m]
//! <n1> <n2> <n3>                       m lines: triangle node indices, 0-based into the nodes above
//! ZONE T="<time s>" N=<particles>      one block per frame:
//! <id> <x> <y> <z> <diameter> <u> <v> <w> <wx> <wy> <wz> <custom>    N lines
//! ZONE T="…" N=…
//! …
//! ```
//!
//! - Line 1 is the magic line and line 2 the columns line, exactly as above; further lines
//!   starting with `#` may follow them (the units line is one); no comments after `STRUCTURE`.
//! - `id` is the stable particle id (u32); positions [m], velocities [m/s], angular
//!   velocities [rad/s]; `custom` is the per-particle quantity chosen for colouring.
//! - A file with no frames (the structure only) is valid.
//! - Every number but `custom` is finite; zone times increase from frame to frame; diameters
//!   are > 0 (a particle removed by crushing is left out of the frames after it). A run
//!   writes nothing else (its guard stops it at the first non-finite state), so anything
//!   else is a damaged or altered file.
//!
//! The writer streams to `<name>.partial` and renames on finish, so a complete
//! `ANIMATION_3D.DAT` never ends inside a frame. The reader accepts exactly what the writer
//! writes and refuses anything else with the file and line; anything but a regular file (a
//! FIFO, a device) is refused before it is opened.

use std::io::{self, Write};
use std::path::Path;

use glam::DVec3;

use super::atomic::{PartialFile, StreamMark};
use super::lines::{parse_f64, parse_finite, LineReader};
use super::number::push_f64;
use super::vtk::ParticleFrame;
use super::OutputError;

/// First line of every version-1 file.
pub const MAGIC: &str = "# IceDEM ANIMATION_3D.DAT version 1";
/// Second line: the particle row columns.
pub const COLUMNS: &str = "# columns: id x y z diameter u v w wx wy wz custom";
const UNITS: &str =
    "# units: x y z diameter [m]; u v w [m/s]; wx wy wz [rad/s]; custom [as chosen]; \
                     triangle nodes are 0-based";
/// The start every magic line shares, to tell "another version" from "not this format".
pub const MAGIC_STEM: &str = "# IceDEM ANIMATION_3D.DAT version ";
/// Cap on up-front allocation from counts read in a file, so a hostile count cannot abort
/// the program on allocation; vectors still grow to any real size.
const MAX_PREALLOC: usize = 1 << 20;

/// Streams an `ANIMATION_3D.DAT` file: the structure header on creation, then one block per
/// [`write_frame`](AnimationWriter::write_frame).
#[derive(Debug)]
pub struct AnimationWriter {
    file: PartialFile,
    line: String,
}

impl AnimationWriter {
    /// Creates `<path>.partial` and writes the header with the structure's `vertices` [m] and
    /// `triangles` (0-based vertex indices; one out of range is refused with `InvalidInput`).
    pub fn create(path: &Path, vertices: &[DVec3], triangles: &[[u32; 3]]) -> io::Result<Self> {
        if let Some(t) = triangles
            .iter()
            .position(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "triangle {t} refers past the {} structure nodes",
                    vertices.len()
                ),
            ));
        }
        let mut file = PartialFile::create(path)?;
        let mut s = String::with_capacity(256 + 64 * vertices.len() + 24 * triangles.len());
        s.push_str(MAGIC);
        s.push('\n');
        s.push_str(COLUMNS);
        s.push('\n');
        s.push_str(UNITS);
        s.push('\n');
        s.push_str(&format!(
            "STRUCTURE NODES={} TRIANGLES={}\n",
            vertices.len(),
            triangles.len()
        ));
        for v in vertices {
            push_vec3(&mut s, *v);
            s.push('\n');
        }
        for [a, b, c] in triangles {
            s.push_str(&format!("{a} {b} {c}\n"));
        }
        file.write_all(s.as_bytes())?;
        Ok(Self {
            file,
            line: String::with_capacity(512),
        })
    }

    /// Reopens a file this writer streamed, to append frames after `mark` (a checkpoint's
    /// record of it): see [`PartialFile::reopen`].
    pub fn reopen(path: &Path, mark: StreamMark) -> io::Result<Self> {
        Ok(Self {
            file: PartialFile::reopen(path, mark)?,
            line: String::with_capacity(512),
        })
    }

    /// Syncs the file to the disk and returns where it stands (for a checkpoint).
    pub fn sync(&mut self) -> io::Result<StreamMark> {
        self.file.sync()
    }

    /// Appends one frame: the `ZONE` line, then one row per particle, `custom` last; the
    /// frame is flushed, so the file is complete up to its last frame.
    ///
    /// Columns of unequal length are refused with `InvalidInput` before anything is written.
    pub fn write_frame(&mut self, frame: &ParticleFrame) -> io::Result<()> {
        frame.check()?;
        self.line.clear();
        self.line.push_str("ZONE T=\"");
        push_f64(&mut self.line, frame.time);
        self.line.push_str(&format!("\" N={}\n", frame.len()));
        self.file.write_all(self.line.as_bytes())?;
        for i in 0..frame.len() {
            let s = &mut self.line;
            s.clear();
            s.push_str(&frame.ids[i].to_string());
            s.push(' ');
            push_vec3(s, frame.positions[i]);
            s.push(' ');
            push_f64(s, frame.diameters[i]);
            s.push(' ');
            push_vec3(s, frame.velocities[i]);
            s.push(' ');
            push_vec3(s, frame.angular_velocities[i]);
            s.push(' ');
            push_f64(s, frame.custom[i]);
            s.push('\n');
            self.file.write_all(s.as_bytes())?;
        }
        self.file.flush()
    }

    /// Flushes the file and renames it to its final name.
    pub fn finish(self) -> io::Result<()> {
        self.file.finish()
    }
}

fn push_vec3(s: &mut String, v: DVec3) {
    push_f64(s, v.x);
    s.push(' ');
    push_f64(s, v.y);
    s.push(' ');
    push_f64(s, v.z);
}

/// A whole `ANIMATION_3D.DAT` file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// Structure node coordinates [m].
    pub vertices: Vec<DVec3>,
    /// Structure triangles, 0-based indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
    /// The frames in file order.
    pub frames: Vec<AnimationFrame>,
}

/// One frame of an `ANIMATION_3D.DAT` file (all vectors one entry per particle, file order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnimationFrame {
    /// Simulation time of the frame [s].
    pub time: f64,
    /// Stable particle ids.
    pub ids: Vec<u32>,
    /// Particle centres [m].
    pub positions: Vec<DVec3>,
    /// Particle velocities [m/s].
    pub velocities: Vec<DVec3>,
    /// Particle angular velocities [rad/s].
    pub angular_velocities: Vec<DVec3>,
    /// Particle diameters [m].
    pub diameters: Vec<f64>,
    /// The per-particle colouring quantity [as chosen].
    pub custom: Vec<f64>,
}

/// Reads an `ANIMATION_3D.DAT` file written by [`AnimationWriter`].
///
/// Anything else is refused with the file and line: a missing or wrong magic or columns line,
/// a bad `STRUCTURE` or `ZONE` line, wrong field counts, bad numbers, a non-finite number
/// (but `custom`), a zone time that is not after the one before, a diameter ≤ 0, a triangle
/// index out of range, a file that ends before its declared nodes, triangles or particles (a
/// truncated last frame), or a last line without its line end.
pub fn read_animation(path: &Path) -> Result<Animation, OutputError> {
    read(path, true)
}

/// Reads only the structure block at the top of an `ANIMATION_3D.DAT` file (what a player
/// needs before it streams the frames from elsewhere): the returned [`Animation`] has no
/// frames. The header is checked as [`read_animation`] checks it.
pub fn read_animation_structure(path: &Path) -> Result<Animation, OutputError> {
    read(path, false)
}

fn read(path: &Path, with_frames: bool) -> Result<Animation, OutputError> {
    let mut r = LineReader::open(path)?;
    let (n_nodes, n_tris) = read_header(&mut r)?;
    let vertices = read_structure_nodes(&mut r, n_nodes)?;
    let triangles = read_structure_triangles(&mut r, n_tris, n_nodes)?;
    let mut frames: Vec<AnimationFrame> = Vec::new();
    // The zone line of the frame before, and its time.
    let mut previous: Option<(usize, f64)> = None;
    while with_frames && r.advance()? {
        let (time, n) = parse_zone_line(r.text()).map_err(|m| r.error(m))?;
        if let Some((line, t)) = previous.filter(|&(_, t)| time <= t) {
            return Err(r.error(format!(
                "ZONE T: {time} s is not after the frame before it (T = {t} s at line {line}): zone times increase"
            )));
        }
        previous = Some((r.line(), time));
        frames.push(read_frame(&mut r, time, n)?);
    }
    Ok(Animation {
        vertices,
        triangles,
        frames,
    })
}

/// Reads the header (magic, columns, optional `#` comments) up to and including the
/// `STRUCTURE` line; returns its node and triangle counts.
fn read_header(r: &mut LineReader) -> Result<(usize, usize), OutputError> {
    if !r.advance()? {
        return Err(r.error_at_end(format!("empty file: expected `{MAGIC}`")));
    }
    if r.text() != MAGIC {
        return Err(match r.text().strip_prefix(MAGIC_STEM) {
            Some(v) => r.error(format!(
                "unsupported ANIMATION_3D.DAT version {v}: this program reads version 1"
            )),
            None => r.error(format!(
                "not an IceDEM ANIMATION_3D.DAT file: the first line must be `{MAGIC}`"
            )),
        });
    }
    if !r.advance()? || r.text() != COLUMNS {
        return Err(r.error(format!("the second line must be `{COLUMNS}`")));
    }
    loop {
        if !r.advance()? {
            return Err(
                r.error_at_end("file ends before the `STRUCTURE NODES=<n> TRIANGLES=<m>` line")
            );
        }
        if r.text().starts_with('#') {
            continue;
        }
        return parse_structure_line(r.text()).map_err(|m| r.error(m));
    }
}

/// Reads the `n_nodes` structure node lines `x y z` [m].
fn read_structure_nodes(r: &mut LineReader, n_nodes: usize) -> Result<Vec<DVec3>, OutputError> {
    let mut vertices = Vec::with_capacity(n_nodes.min(MAX_PREALLOC));
    for k in 0..n_nodes {
        if !r.advance()? {
            return Err(r.error_at_end(format!("file ends after {k} of {n_nodes} structure nodes")));
        }
        let f = fields::<3>(r.text(), "structure node `x y z`").map_err(|m| r.error(m))?;
        let v = parse_vec3(&f, ["x", "y", "z"], "[m]").map_err(|m| r.error(m))?;
        vertices.push(v);
    }
    Ok(vertices)
}

/// Reads the `n_tris` structure triangle lines `n1 n2 n3`, each a 0-based index below
/// `n_nodes`.
fn read_structure_triangles(
    r: &mut LineReader,
    n_tris: usize,
    n_nodes: usize,
) -> Result<Vec<[u32; 3]>, OutputError> {
    let mut triangles = Vec::with_capacity(n_tris.min(MAX_PREALLOC));
    for k in 0..n_tris {
        if !r.advance()? {
            return Err(r.error_at_end(format!(
                "file ends after {k} of {n_tris} structure triangles"
            )));
        }
        let f = fields::<3>(r.text(), "triangle `n1 n2 n3`").map_err(|m| r.error(m))?;
        let mut tri = [0u32; 3];
        for (j, (slot, field)) in tri.iter_mut().zip(f).enumerate() {
            let i: u32 = field
                .parse()
                .map_err(|_| r.error(format!("n{}: `{field}` is not a node index", j + 1)))?;
            if i as usize >= n_nodes {
                return Err(r.error(format!(
                    "n{}: node {i} is out of range (NODES={n_nodes}, 0-based)",
                    j + 1
                )));
            }
            *slot = i;
        }
        triangles.push(tri);
    }
    Ok(triangles)
}

/// Reads the `n` particle rows of the frame whose `ZONE` line (time `time` [s]) the reader
/// is on.
fn read_frame(r: &mut LineReader, time: f64, n: usize) -> Result<AnimationFrame, OutputError> {
    let zone_line = r.line();
    let cap = n.min(MAX_PREALLOC);
    let mut frame = AnimationFrame {
        time,
        ids: Vec::with_capacity(cap),
        positions: Vec::with_capacity(cap),
        velocities: Vec::with_capacity(cap),
        angular_velocities: Vec::with_capacity(cap),
        diameters: Vec::with_capacity(cap),
        custom: Vec::with_capacity(cap),
    };
    for k in 0..n {
        if !r.advance()? {
            return Err(r.error_at_end(format!(
                "file ends after {k} of the N={n} particles of the frame at line {zone_line}: truncated frame"
            )));
        }
        push_particle_row(r, &mut frame)?;
    }
    Ok(frame)
}

/// Parses the particle row `id x y z diameter u v w wx wy wz custom` the reader is on and
/// appends it to `frame`.
fn push_particle_row(r: &LineReader, frame: &mut AnimationFrame) -> Result<(), OutputError> {
    let f = fields::<12>(
        r.text(),
        "particle row `id x y z diameter u v w wx wy wz custom`",
    )
    .map_err(|m| r.error(m))?;
    let id: u32 = f[0]
        .parse()
        .map_err(|_| r.error(format!("id: `{}` is not a particle id", f[0])))?;
    let num =
        |i: usize, name: &str, unit: &str| parse_finite(f[i], name, unit).map_err(|m| r.error(m));
    let m = |i: usize, name: &str| num(i, name, "[m]");
    let ms = |i: usize, name: &str| num(i, name, "[m/s]");
    let rads = |i: usize, name: &str| num(i, name, "[rad/s]");
    let diameter = m(4, "diameter")?;
    if diameter <= 0.0 {
        return Err(r.error(format!(
            "diameter: `{}` [m] is not > 0 (a frame lists only the particles it holds)",
            f[4]
        )));
    }
    frame.ids.push(id);
    frame
        .positions
        .push(DVec3::new(m(1, "x")?, m(2, "y")?, m(3, "z")?));
    frame.diameters.push(diameter);
    frame
        .velocities
        .push(DVec3::new(ms(5, "u")?, ms(6, "v")?, ms(7, "w")?));
    frame
        .angular_velocities
        .push(DVec3::new(rads(8, "wx")?, rads(9, "wy")?, rads(10, "wz")?));
    // The colouring quantity is the user's choice: any number, NaN included.
    frame
        .custom
        .push(parse_f64(f[11], "custom").map_err(|m| r.error(m))?);
    Ok(())
}

/// Splits a line into exactly `N` whitespace-separated fields.
fn fields<'a, const N: usize>(line: &'a str, what: &str) -> Result<[&'a str; N], String> {
    let mut out = [""; N];
    let mut it = line.split_ascii_whitespace();
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = it
            .next()
            .ok_or_else(|| format!("{what}: {i} fields, expected {N}"))?;
    }
    if it.next().is_some() {
        return Err(format!("{what}: more than {N} fields"));
    }
    Ok(out)
}

fn parse_vec3(f: &[&str; 3], names: [&str; 3], unit: &str) -> Result<DVec3, String> {
    Ok(DVec3::new(
        parse_finite(f[0], names[0], unit)?,
        parse_finite(f[1], names[1], unit)?,
        parse_finite(f[2], names[2], unit)?,
    ))
}

/// Parses `STRUCTURE NODES=<n> TRIANGLES=<m>`.
fn parse_structure_line(line: &str) -> Result<(usize, usize), String> {
    let expected = "expected `STRUCTURE NODES=<n> TRIANGLES=<m>`";
    let f = fields::<3>(line, "structure line").map_err(|_| expected.to_string())?;
    if f[0] != "STRUCTURE" {
        return Err(expected.into());
    }
    let count = |field: &str, key: &str| -> Result<usize, String> {
        let v = field
            .strip_prefix(key)
            .ok_or_else(|| expected.to_string())?;
        v.parse()
            .map_err(|_| format!("{key}: `{v}` is not a count"))
    };
    Ok((count(f[1], "NODES=")?, count(f[2], "TRIANGLES=")?))
}

/// Parses `ZONE T="<time>" N=<particles>`.
fn parse_zone_line(line: &str) -> Result<(f64, usize), String> {
    let expected = || {
        format!(
            "expected a frame header `ZONE T=\"<time s>\" N=<particles>`, found `{}`",
            clip(line)
        )
    };
    let rest = line.strip_prefix("ZONE T=\"").ok_or_else(expected)?;
    let (time, rest) = rest.split_once('"').ok_or_else(expected)?;
    let time = parse_finite(time, "ZONE T", "[s]")?;
    let n = rest.strip_prefix(" N=").ok_or_else(expected)?;
    let n = n
        .parse()
        .map_err(|_| format!("ZONE N: `{n}` is not a particle count"))?;
    Ok((time, n))
}

/// The start of a line, for error messages that quote it.
fn clip(line: &str) -> String {
    match line.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &line[..i]),
        None => line.to_string(),
    }
}

#[cfg(test)]
mod tests {
    // Rule: ANIMATION_3D.DAT reads back exactly what was written and refuses anything else with file:line.
    use super::*;
    use std::fs;

    struct Owned {
        time: f64,
        ids: Vec<u32>,
        pos: Vec<DVec3>,
        vel: Vec<DVec3>,
        omega: Vec<DVec3>,
        diam: Vec<f64>,
        broken: Vec<u32>,
        custom: Vec<f64>,
    }

    impl Owned {
        fn sample(time: f64, n: u32) -> Self {
            let f = |i: u32, k: f64| f64::from(i) * k + time;
            Owned {
                time,
                ids: (0..n).map(|i| 100 + i).collect(),
                pos: (0..n)
                    .map(|i| DVec3::new(f(i, 0.1), -f(i, 1.0 / 3.0), 1e-9 * f(i, 1.0)))
                    .collect(),
                vel: (0..n).map(|i| DVec3::new(f(i, 2.0), 0.0, -0.0)).collect(),
                omega: (0..n).map(|i| DVec3::new(1e20, f(i, -7.0), 0.5)).collect(),
                diam: (0..n).map(|i| 0.2 + f64::from(i) * 1e-3).collect(),
                broken: vec![0; n as usize],
                custom: (0..n).map(|i| f64::from(i) / 7.0).collect(),
            }
        }

        fn frame(&self) -> ParticleFrame<'_> {
            ParticleFrame {
                time: self.time,
                ids: &self.ids,
                positions: &self.pos,
                velocities: &self.vel,
                angular_velocities: &self.omega,
                diameters: &self.diam,
                broken_bonds: &self.broken,
                custom: &self.custom,
            }
        }
    }

    const VERTICES: [DVec3; 4] = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(0.5, 0.5, 2.0)];
    const TRIANGLES: [[u32; 3]; 3] = [[0, 1, 3], [1, 2, 3], [2, 0, 3]];

    fn write_sample(path: &Path) -> Vec<Owned> {
        let frames = vec![
            Owned::sample(0.0, 3),
            Owned::sample(0.05, 2),
            Owned::sample(0.1, 0),
        ];
        let mut w = AnimationWriter::create(path, &VERTICES, &TRIANGLES).unwrap();
        for f in &frames {
            w.write_frame(&f.frame()).unwrap();
        }
        assert!(!path.exists());
        w.finish().unwrap();
        frames
    }

    fn bits(v: &[DVec3]) -> Vec<u64> {
        v.iter()
            .flat_map(|p| p.to_array())
            .map(f64::to_bits)
            .collect()
    }

    #[test]
    fn round_trip_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        let frames = write_sample(&path);
        let a = read_animation(&path).unwrap();
        assert_eq!(a.vertices, VERTICES);
        assert_eq!(a.triangles, TRIANGLES);
        assert_eq!(a.frames.len(), frames.len());
        for (got, want) in a.frames.iter().zip(&frames) {
            assert_eq!(got.time.to_bits(), want.time.to_bits());
            assert_eq!(got.ids, want.ids);
            assert_eq!(bits(&got.positions), bits(&want.pos));
            assert_eq!(bits(&got.velocities), bits(&want.vel));
            assert_eq!(bits(&got.angular_velocities), bits(&want.omega));
            assert_eq!(got.diameters, want.diam);
            assert_eq!(got.custom, want.custom);
        }
        let text = fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], MAGIC);
        assert_eq!(lines[1], COLUMNS);
        assert_eq!(lines[3], "STRUCTURE NODES=4 TRIANGLES=3");
        assert_eq!(lines[4 + 4 + 3], "ZONE T=\"0\" N=3");
        assert_eq!(lines[4 + 4 + 3 + 1], "100 0 -0 0 0.2 0 0 -0 1e20 0 0.5 0");
    }

    #[test]
    fn structure_only_file_is_valid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.dat");
        AnimationWriter::create(&path, &[], &[])
            .unwrap()
            .finish()
            .unwrap();
        let a = read_animation(&path).unwrap();
        assert!(a.vertices.is_empty() && a.triangles.is_empty() && a.frames.is_empty());
    }

    #[test]
    fn writer_refuses_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.dat");
        let err = AnimationWriter::create(&path, &VERTICES, &[[0, 1, 4]]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        let mut w = AnimationWriter::create(&path, &VERTICES, &TRIANGLES).unwrap();
        let mut f = Owned::sample(0.0, 2);
        f.custom.pop();
        assert_eq!(
            w.write_frame(&f.frame()).unwrap_err().kind(),
            io::ErrorKind::InvalidInput
        );
    }

    /// Writes the sample, lets `edit` change its lines, and expects a parse error at `line`.
    fn expect_rejected(edit: impl FnOnce(&mut Vec<String>), line: usize, needle: &str) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        write_sample(&path);
        let mut lines: Vec<String> = fs::read_to_string(&path)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        edit(&mut lines);
        let mut text = lines.join("\n");
        text.push('\n');
        fs::write(&path, text).unwrap();
        match read_animation(&path) {
            Err(e @ OutputError::Parse { line: l, .. }) => {
                let msg = e.to_string();
                assert_eq!(l, line, "{msg}");
                assert!(msg.contains("ANIMATION_3D.DAT"), "{msg}");
                assert!(msg.contains(needle), "{msg}");
            }
            other => panic!("expected a parse error containing `{needle}`, got {other:?}"),
        }
    }

    // Line numbers of the sample: 1 magic, 2 columns, 3 units, 4 STRUCTURE, 5-8 nodes,
    // 9-11 triangles, 12 ZONE (3 particles) 13-15, 16 ZONE (2) 17-18, 19 ZONE (0).

    #[test]
    fn rejects_missing_or_wrong_magic() {
        expect_rejected(
            |l| {
                l.remove(0);
            },
            1,
            "not an IceDEM ANIMATION_3D.DAT file",
        );
        expect_rejected(
            |l| l[0] = "# IceDEM ANIMATION_3D.DAT version 2".into(),
            1,
            "unsupported",
        );
        expect_rejected(|l| l[1] = "# columns: id x y z".into(), 2, "second line");
    }

    #[test]
    fn rejects_bad_structure_header() {
        expect_rejected(
            |l| l[3] = "STRUCTURE NODES=4".into(),
            4,
            "STRUCTURE NODES=<n> TRIANGLES=<m>",
        );
        expect_rejected(
            |l| l[3] = "STRUCTURE NODES=four TRIANGLES=3".into(),
            4,
            "not a count",
        );
    }

    #[test]
    fn rejects_wrong_counts() {
        // One node too many declared: the first triangle line is read as a node (3 fields, fine),
        // so the last triangle slot swallows the ZONE line.
        expect_rejected(
            |l| l[3] = "STRUCTURE NODES=5 TRIANGLES=3".into(),
            12,
            "n1: `ZONE` is not a node index",
        );
        // A node line with a missing coordinate.
        expect_rejected(|l| l[5] = "1 0".into(), 6, "2 fields, expected 3");
        // A frame with more particle rows than its N.
        expect_rejected(
            |l| l[15] = "ZONE T=\"0.05\" N=1".into(),
            18,
            "expected a frame header",
        );
        // A particle row with an extra field.
        expect_rejected(|l| l[12].push_str(" 7"), 13, "more than 12 fields");
    }

    #[test]
    fn rejects_truncated_last_frame() {
        expect_rejected(
            |l| {
                l.truncate(17);
            },
            18,
            "truncated frame",
        );
        expect_rejected(
            |l| l[18] = "ZONE T=\"0.1\" N=1000000000000".into(),
            20,
            "file ends after 0 of the N=1000000000000",
        );
    }

    #[test]
    fn rejects_cut_off_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        write_sample(&path);
        let text = fs::read_to_string(&path).unwrap();
        fs::write(&path, &text[..text.len() - 5]).unwrap();
        let err = read_animation(&path).unwrap_err();
        assert!(err.to_string().contains("truncated"), "{err}");
    }

    #[test]
    fn rejects_bad_numbers() {
        expect_rejected(|l| l[4] = "0 zero 0".into(), 5, "y: `zero` is not a number");
        expect_rejected(
            |l| l[12] = l[12].replacen("0.2", "0.2.1", 1),
            13,
            "diameter",
        );
        expect_rejected(
            |l| l[12] = l[12].replacen("100", "-100", 1),
            13,
            "id: `-100`",
        );
        expect_rejected(
            |l| l[11] = "ZONE T=\"soon\" N=3".into(),
            12,
            "ZONE T: `soon` is not a number",
        );
        expect_rejected(
            |l| l[11] = "ZONE T=\"0\" N=-3".into(),
            12,
            "not a particle count",
        );
    }

    #[test]
    fn rejects_impossible_values() {
        // Line numbers of the sample above; row 13 is `100 0 -0 0 0.2 0 0 -0 1e20 0 0.5 0`.
        for t in ["nan", "NaN", "inf", "-inf", "1e309"] {
            expect_rejected(
                |l| l[11] = format!("ZONE T=\"{t}\" N=3"),
                12,
                &format!("ZONE T: `{t}` [s] is not a finite number"),
            );
        }
        expect_rejected(
            |l| l[15] = "ZONE T=\"-1\" N=2".into(),
            16,
            "ZONE T: -1 s is not after the frame before it (T = 0 s at line 12)",
        );
        expect_rejected(
            |l| l[18] = "ZONE T=\"0.05\" N=0".into(),
            19,
            "ZONE T: 0.05 s is not after the frame before it (T = 0.05 s at line 16)",
        );
        let row = |field: usize, value: &str| {
            let value = value.to_string();
            move |l: &mut Vec<String>| {
                let mut f: Vec<String> = l[12].split(' ').map(String::from).collect();
                f[field] = value;
                l[12] = f.join(" ");
            }
        };
        expect_rejected(row(1, "NaN"), 13, "x: `NaN` [m] is not a finite number");
        expect_rejected(row(3, "inf"), 13, "z: `inf` [m] is not a finite number");
        expect_rejected(row(4, "-5"), 13, "diameter: `-5` [m] is not > 0");
        expect_rejected(row(4, "0"), 13, "diameter: `0` [m] is not > 0");
        expect_rejected(
            row(4, "nan"),
            13,
            "diameter: `nan` [m] is not a finite number",
        );
        expect_rejected(row(6, "-inf"), 13, "v: `-inf` [m/s] is not a finite number");
        expect_rejected(
            row(9, "NaN"),
            13,
            "wy: `NaN` [rad/s] is not a finite number",
        );
        expect_rejected(
            |l| l[4] = "0 nan 0".into(),
            5,
            "y: `nan` [m] is not a finite number",
        );
        // The colouring quantity may be anything.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        write_sample(&path);
        let text = fs::read_to_string(&path)
            .unwrap()
            .replacen(" 0.5 0\n", " 0.5 NaN\n", 1);
        fs::write(&path, text).unwrap();
        assert!(read_animation(&path).unwrap().frames[0].custom[0].is_nan());
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_animation_structure(&path).unwrap_err().to_string();
            assert_eq!(
                e,
                format!(
                    "{} is a FIFO (named pipe), not a regular file",
                    path.display()
                )
            );
        }
    }

    #[test]
    fn rejects_triangle_index_out_of_range() {
        expect_rejected(|l| l[9] = "1 2 4".into(), 10, "n3: node 4 is out of range");
        expect_rejected(|l| l[9] = "1 x 3".into(), 10, "n2: `x` is not a node index");
    }

    #[test]
    fn rejects_comments_after_structure() {
        expect_rejected(
            |l| l.insert(11, "# frames follow".into()),
            12,
            "expected a frame header",
        );
    }

    #[test]
    fn extra_header_comments_are_accepted() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ANIMATION_3D.DAT");
        write_sample(&path);
        let text = fs::read_to_string(&path).unwrap();
        let (head, tail) = text.split_at(text.find("STRUCTURE").unwrap());
        fs::write(&path, format!("{head}# scenario: level_ice.toml\n{tail}")).unwrap();
        assert_eq!(read_animation(&path).unwrap().frames.len(), 3);
    }
}
