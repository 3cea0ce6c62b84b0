//! Mesh importers for the complex structure (SPEC §1.2): STL (ASCII and binary), Wavefront
//! OBJ and the plain-text node/triangle format of SPEC §5.3; placement of an imported mesh
//! (scale, rotation, translation); and an ASCII STL writer with full f64 precision.
//!
//! Format detection ([`read_mesh`]): by the file extension, case-insensitive — `.stl`, `.obj`,
//! `.txt` / `.mesh` / `.dat` (plain text). An `.stl` file is sniffed by content
//! ([`parse_stl`]): it is ASCII when it starts with `solid` and parses as ASCII facets; it is
//! binary otherwise, or when its length is exactly 84 + 50·n bytes for the triangle count n
//! of its header (binary files whose 80-byte header starts with `solid` exist).
//!
//! Every error names the file and the line (text formats, counted from 1) or the triangle
//! (binary STL, counted from 1). Problems that leave a usable mesh — an open surface,
//! inconsistent orientation, STL facet normals that disagree with the winding — are
//! returned as warnings, not errors. The winding is kept as given: triangles are taken as
//! counter-clockwise seen from outside, so `(v1 − v0) × (v2 − v0)` is the outward normal;
//! the one exception is a closed, consistently wound surface that is inside out (enclosed
//! volume < 0), which is turned outward by flipping every triangle, with a note.
//!
//! STL stores each facet's corners separately; corners with bit-identical coordinates
//! (−0 counting as +0) become one vertex, numbered in order of first appearance, so the edge
//! topology of [`TriMesh`] sees a connected surface.
//!
//! Files are streamed, never held whole: a binary STL facet by facet, a text format line by
//! line. A text line that is not text (a NUL byte, or longer than [`MAX_LINE_BYTES`]) stops
//! the reading with an error naming it, so a binary file or a file of zeros given as text is
//! refused at its first line whatever its size; quoted tokens are cut as the scenario's
//! errors cut values ([`crate::scenario::shorten`]). [`mesh_size`] counts a file's triangles
//! before it is read, for the memory estimate ([`crate::model::memory::mesh_bytes`]).

use crate::model::mesh::{unit_normal, MeshError, TriMesh};
use crate::scenario::shorten;
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::fmt;
use std::hash::Hash;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::Path;
use thiserror::Error;

/// Longest line a text mesh may have [bytes]: far beyond any real one (an OBJ polygon of
/// 100,000 corners), and what bounds the memory and time one line of a file that is not
/// text can take.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Buffer of the file readers [bytes].
const READ_BUFFER: usize = 1 << 16;

/// The file format a mesh was read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// ASCII STL (`solid` … `facet normal` … `endsolid`).
    StlAscii,
    /// Binary STL (80-byte header, u32 triangle count, 50 bytes per triangle).
    StlBinary,
    /// Wavefront OBJ (`v` and `f` statements).
    Obj,
    /// The plain-text node/triangle format of SPEC §5.3.
    PlainText,
}

impl fmt::Display for MeshFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            MeshFormat::StlAscii => "ASCII STL",
            MeshFormat::StlBinary => "binary STL",
            MeshFormat::Obj => "Wavefront OBJ",
            MeshFormat::PlainText => "plain-text mesh",
        })
    }
}

/// A mesh read from a file, with what was noticed on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The validated mesh [m] (file units times any scale applied by [`load_shape`]).
    pub mesh: TriMesh,
    /// The format it was read as.
    pub format: MeshFormat,
    /// Problems that do not stop the import (open surface, orientation, facet normals),
    /// each a full sentence naming the file.
    pub warnings: Vec<String>,
    /// What the import changed on purpose (an inside-out closed surface turned outward),
    /// each a full sentence naming the file.
    pub notes: Vec<String>,
}

/// Where in a file an error lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum At {
    /// The file as a whole.
    File,
    /// A line, counted from 1 (text formats).
    Line(usize),
    /// A triangle, counted from 1 (binary STL).
    Triangle(usize),
}

impl fmt::Display for At {
    /// `""`, `":57"` or `": triangle 3"`, to follow the file name.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            At::File => Ok(()),
            At::Line(n) => write!(f, ":{n}"),
            At::Triangle(n) => write!(f, ": triangle {n}"),
        }
    }
}

/// Why a mesh file could not be imported. Every variant names the file; those with an
/// [`At`] or a `line` name the place too.
#[derive(Debug, Error)]
pub enum MeshIoError {
    /// The file cannot be read.
    // The cause is part of the message and not also a `source()`, so a printed error chain
    // says it once.
    #[error("{file}: cannot read the mesh file: {cause}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        cause: std::io::Error,
    },
    /// The extension names no supported format.
    #[error("{file}: unknown mesh file extension {extension:?}: use .stl (ASCII or binary), .obj, or .txt / .mesh / .dat for the plain-text format (SPEC §5.3)")]
    UnknownExtension {
        /// The file.
        file: String,
        /// The extension as found (empty when there is none).
        extension: String,
    },
    /// Something other than what the format requires at this place.
    #[error("{file}{at}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// Where.
        at: At,
        /// What was expected and what was found.
        message: String,
    },
    /// The file ends before the mesh it declares is complete.
    #[error("{file}{at}: truncated: {message}")]
    Truncated {
        /// The file.
        file: String,
        /// Where the file ends (its last line, or the triangle it ends in).
        at: At,
        /// What is missing.
        message: String,
    },
    /// A field that must be a number is not one.
    #[error("{file}{at}: {what} {text:?} is not {expected}")]
    BadNumber {
        /// The file.
        file: String,
        /// Where.
        at: At,
        /// Which field (e.g. "vertex coordinate").
        what: &'static str,
        /// The text found, cut to a line's worth ([`crate::scenario::shorten`]).
        text: String,
        /// What it should be ("a number", "an integer", …).
        expected: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("{file}{at}: {what} {value} is not finite")]
    NonFinite {
        /// The file.
        file: String,
        /// Where.
        at: At,
        /// Which field.
        what: &'static str,
        /// The value read.
        value: f64,
    },
    /// A triangle (face) refers to a node (vertex) the file does not define.
    #[error("{file}:{line}: {message}")]
    MissingNode {
        /// The file.
        file: String,
        /// The line of the triangle, from 1.
        line: usize,
        /// The node id (plain text) or vertex index (OBJ) as written in the file.
        node: i64,
        /// The full sentence.
        message: String,
    },
    /// A triangle has zero area (repeated or collinear nodes).
    #[error("{file}{at}: {what} is degenerate (zero area: repeated or collinear nodes)")]
    Degenerate {
        /// The file.
        file: String,
        /// Where the triangle is defined.
        at: At,
        /// The triangle as the format calls it ("the facet", "triangle 7", …).
        what: String,
    },
    /// The file holds no triangles.
    #[error("{file}: the mesh has no triangles")]
    Empty {
        /// The file.
        file: String,
    },
    /// The mesh is otherwise invalid (too many features, or a bad placement in
    /// [`load_shape`]).
    #[error("{file}: {cause}")]
    Mesh {
        /// The file.
        file: String,
        /// The mesh error (part of the message, not a `source()`).
        cause: MeshError,
    },
}

/// Where a triangle came from, to map [`TriMesh::new`] errors back to the file.
#[derive(Debug, Clone, Copy)]
struct Origin {
    at: At,
    /// The triangle's id in the file (plain text), if it has one.
    id: Option<i64>,
}

/// The format a file's extension names, or the unknown-extension error.
fn format_of(path: &Path) -> Result<MeshFormat, MeshIoError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match extension.as_str() {
        // Binary or ASCII: told apart by content.
        "stl" => Ok(MeshFormat::StlBinary),
        "obj" => Ok(MeshFormat::Obj),
        "txt" | "mesh" | "dat" => Ok(MeshFormat::PlainText),
        _ => Err(MeshIoError::UnknownExtension {
            file: path.display().to_string(),
            extension: path
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }),
    }
}

/// The read error for `path`, its cause without the path that [`crate::files`] puts in
/// front (the message names the file once).
fn read_error(path: &Path, e: io::Error) -> MeshIoError {
    let file = path.display().to_string();
    let text = e.to_string();
    let cause = if let Some(rest) = text.strip_prefix(&format!("{file}: ")) {
        rest.to_string()
    } else if let Some(rest) = text.strip_prefix(&format!("{file} ")) {
        // "… is a FIFO (named pipe), not a regular file"
        format!("it {rest}")
    } else {
        text
    };
    MeshIoError::Read {
        file,
        cause: io::Error::new(e.kind(), cause),
    }
}

/// Opens a mesh file (a regular file only: a FIFO would block, `/dev/zero` never ends) and
/// returns it buffered, with its length [bytes].
fn open(path: &Path) -> Result<(BufReader<std::fs::File>, u64), MeshIoError> {
    let file = crate::files::open_regular(path).map_err(|e| read_error(path, e))?;
    let len = file.metadata().map_err(|e| read_error(path, e))?.len();
    Ok((BufReader::with_capacity(READ_BUFFER, file), len))
}

/// Reads a mesh file, choosing the format by the extension (see the module docs) and
/// checking the content against it. The file is streamed (see the module docs).
///
/// Errors: the file cannot be read or is not a regular file, an unknown extension, or any
/// parse or mesh error of the format (see [`parse_stl`], [`parse_obj`], [`parse_plain`]).
pub fn read_mesh(path: &Path) -> Result<Imported, MeshIoError> {
    let kind = format_of(path)?;
    let (mut r, len) = open(path)?;
    let file = path.display().to_string();
    match kind {
        MeshFormat::StlAscii | MeshFormat::StlBinary => parse_stl_from(&mut r, len, &file),
        MeshFormat::Obj => parse_obj_from(r, &file),
        MeshFormat::PlainText => parse_plain_from(r, &file),
    }
}

/// What a mesh file holds, counted before it is read ([`mesh_size`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshSize {
    /// The format, by the extension and (STL) the first bytes.
    pub format: MeshFormat,
    /// Triangles [-]: a binary STL's header count (at most what the file's length holds),
    /// else counted in the file (an OBJ polygon as the triangles of its fan).
    pub triangles: u64,
    /// Vertices [-]: counted in an OBJ or plain-text file; for an STL, whose facets list
    /// their own corners, three a triangle (an upper bound: shared corners become one).
    pub vertices: u64,
}

impl MeshSize {
    /// How the triangles were counted, for messages.
    pub fn how(&self) -> &'static str {
        match self.format {
            MeshFormat::StlBinary => "the count in its header",
            _ => "counted in the file",
        }
    }
}

/// Counts the triangles and vertices of a mesh file without holding it: a binary STL from
/// its header (checked against the file's length), a text format by one pass over its
/// statements, a line at a time. The count stops at the first line that is not text; the
/// reader then says what is wrong there.
///
/// Errors: an unknown extension, or a file that cannot be opened or is not a regular file.
pub fn mesh_size(path: &Path) -> Result<MeshSize, MeshIoError> {
    let kind = format_of(path)?;
    let (mut r, len) = open(path)?;
    let name = path.display().to_string();
    let size = match kind {
        MeshFormat::StlAscii | MeshFormat::StlBinary => stl_size(&mut r, len, &name),
        MeshFormat::Obj => {
            let (mut triangles, mut vertices) = (0u64, 0u64);
            let mut lines = Lines::new(r, &name, MeshFormat::Obj);
            while let Ok(true) = lines.advance() {
                let mut fields = lines.content().split_whitespace();
                match fields.next() {
                    Some("v") => vertices += 1,
                    Some("f") => triangles += (fields.count() as u64).saturating_sub(2),
                    _ => {}
                }
            }
            MeshSize {
                format: kind,
                triangles,
                vertices,
            }
        }
        MeshFormat::PlainText => {
            // Content lines after "NODES n" are nodes up to "TRIANGLES m", triangles after.
            let (mut triangles, mut vertices, mut header, mut in_triangles) = (0, 0, true, false);
            let mut lines = Lines::new(r, &name, MeshFormat::PlainText);
            while let Ok(true) = lines.advance_to_content() {
                let first = lines.content().split_whitespace().next().unwrap_or("");
                if header {
                    header = false;
                } else if !in_triangles && first.eq_ignore_ascii_case("TRIANGLES") {
                    in_triangles = true;
                } else if in_triangles {
                    triangles += 1;
                } else {
                    vertices += 1;
                }
            }
            MeshSize {
                format: kind,
                triangles,
                vertices,
            }
        }
    };
    Ok(size)
}

/// [`mesh_size`] of an STL, ASCII or binary (told apart as [`parse_stl`] does).
fn stl_size<R: BufRead + Seek>(r: &mut R, len: u64, name: &str) -> MeshSize {
    let binary = |r: &mut R| {
        let count = match r.seek(SeekFrom::Start(0)) {
            Ok(_) => binary_header(r, len).map_or(0, |(_, n)| u64::from(n)),
            Err(_) => 0,
        };
        let triangles = count.min(len.saturating_sub(84) / 50);
        MeshSize {
            format: MeshFormat::StlBinary,
            triangles,
            vertices: 3 * triangles,
        }
    };
    let solid = starts_with_solid(r).unwrap_or(false);
    let exact =
        r.seek(SeekFrom::Start(0)).is_ok() && binary_header(r, len).is_some_and(|(exact, _)| exact);
    if !solid || exact || r.seek(SeekFrom::Start(0)).is_err() {
        return binary(r);
    }
    let mut tok = Tokens::new(&mut *r, name, MeshFormat::StlAscii);
    let mut facets = 0u64;
    loop {
        match tok.next() {
            Ok(Some((_, t))) => facets += u64::from(t.eq_ignore_ascii_case("facet")),
            Ok(None) => break,
            // Not text: read as binary, as the reader does.
            Err(_) => return binary(r),
        }
    }
    MeshSize {
        format: MeshFormat::StlAscii,
        triangles: facets,
        vertices: 3 * facets,
    }
}

/// Reads a mesh file and places it: scale, then rotation, then translation (see
/// [`transform`]), as `Shape::Mesh` in a scenario asks. The warnings of the import are kept.
///
/// Errors: those of [`read_mesh`], and a placement that [`transform`] rejects.
pub fn load_shape(
    path: &Path,
    scale: f64,
    rotation: DVec3,
    translation: DVec3,
) -> Result<Imported, MeshIoError> {
    let imported = read_mesh(path)?;
    place(imported, scale, rotation, translation).map_err(|cause| MeshIoError::Mesh {
        file: path.display().to_string(),
        cause,
    })
}

/// The scenario's structure mesh file read and placed as the model will have it
/// ([`load_shape`]), for what the reader says of it ([`Imported::messages`]); `None` where the
/// structure is not a mesh file (a composite's mesh parts are read by the build).
pub fn scenario_mesh(s: &crate::scenario::Scenario) -> Option<Result<Imported, MeshIoError>> {
    match &s.structure.shape {
        crate::scenario::Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => Some(load_shape(path, *scale, *rotation, *translation)),
        _ => None,
    }
}

/// What the mesh reader says of an imported mesh, one sentence each.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MeshMessage {
    /// A problem that does not stop the import (open surface, orientation, facet normals).
    Warning(String),
    /// What the import changed on purpose (an inside-out closed surface turned outward).
    Note(String),
}

/// `warning: …` or `note: …`, as `icedem check`, `icedem run` and the editor show it.
impl fmt::Display for MeshMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshMessage::Warning(w) => write!(f, "warning: {w}"),
            MeshMessage::Note(n) => write!(f, "note: {n}"),
        }
    }
}

impl Imported {
    /// The warnings, then the notes, of the import.
    pub fn messages(&self) -> Vec<MeshMessage> {
        let warnings = self.warnings.iter().cloned().map(MeshMessage::Warning);
        let notes = self.notes.iter().cloned().map(MeshMessage::Note);
        warnings.chain(notes).collect()
    }
}

/// [`transform`] of an imported mesh, in place (a mesh of millions of triangles is not held
/// twice); the warnings and notes are kept.
pub fn place(
    imported: Imported,
    scale: f64,
    rotation: DVec3,
    translation: DVec3,
) -> Result<Imported, MeshError> {
    let mesh = transform_owned(imported.mesh, scale, rotation, translation)?;
    Ok(Imported { mesh, ..imported })
}

/// Places a mesh: each vertex p becomes Rz(γ)·Ry(β)·Rx(α)·(s·p) + t, i.e. scaled by `scale`
/// [-], rotated about x by `rotation.x`, then about y by `rotation.y`, then about z by
/// `rotation.z` [rad] (right-handed, fixed axes), then moved by `translation` [m]. The
/// triangles and their winding are kept; volumes scale by s³.
///
/// Errors: a scale that is not finite and > 0 (a negative one would turn the surface inside
/// out), a non-finite rotation or translation, or a mesh the placement makes invalid
/// (coordinates overflowing to infinity, triangles shrunk to zero area).
pub fn transform(
    mesh: &TriMesh,
    scale: f64,
    rotation: DVec3,
    translation: DVec3,
) -> Result<TriMesh, MeshError> {
    transform_owned(mesh.clone(), scale, rotation, translation)
}

/// [`transform`] in place: a mesh of millions of triangles is not held twice.
pub fn transform_owned(
    mesh: TriMesh,
    scale: f64,
    rotation: DVec3,
    translation: DVec3,
) -> Result<TriMesh, MeshError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MeshError::InvalidGeometry(format!(
            "mesh scale {scale} must be finite and > 0 [-]"
        )));
    }
    if !rotation.is_finite() {
        return Err(MeshError::InvalidGeometry(format!(
            "mesh rotation {rotation} must be finite [rad]"
        )));
    }
    if !translation.is_finite() {
        return Err(MeshError::InvalidGeometry(format!(
            "mesh translation {translation} must be finite [m]"
        )));
    }
    let r = DMat3::from_rotation_z(rotation.z)
        * DMat3::from_rotation_y(rotation.y)
        * DMat3::from_rotation_x(rotation.x);
    mesh.placed(|p| r * (scale * p) + translation)
}

/// Writes a mesh as ASCII STL, one facet per triangle with its unit normal. Numbers are
/// written in the shortest form that reads back to the same f64 (`{:e}`), so
/// [`read_mesh`] on the file gives the same vertex bits. Whitespace in `solid_name` is
/// collapsed to single spaces (the name must stay on the `solid` line).
pub fn write_stl_ascii(path: &Path, mesh: &TriMesh, solid_name: &str) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    write_stl_ascii_to(&mut w, mesh, solid_name)?;
    w.flush()
}

/// [`write_stl_ascii`] into any writer.
fn write_stl_ascii_to<W: Write>(
    w: &mut W,
    mesh: &TriMesh,
    solid_name: &str,
) -> std::io::Result<()> {
    let name = solid_name.split_whitespace().collect::<Vec<_>>().join(" ");
    let head = if name.is_empty() {
        String::new()
    } else {
        format!(" {name}")
    };
    writeln!(w, "solid{head}")?;
    for (t, n) in mesh.normals.iter().enumerate() {
        writeln!(w, "  facet normal {:e} {:e} {:e}", n.x, n.y, n.z)?;
        writeln!(w, "    outer loop")?;
        for v in mesh.triangle_vertices(t) {
            writeln!(w, "      vertex {:e} {:e} {:e}", v.x, v.y, v.z)?;
        }
        writeln!(w, "    endloop")?;
        writeln!(w, "  endfacet")?;
    }
    writeln!(w, "endsolid{head}")
}

// ---------------------------------------------------------------------------------------------
// Text, a line at a time

/// The lines of a text mesh, read one at a time (a file is never held whole), each checked
/// to be text: a NUL byte, which no text file holds, or a line past [`MAX_LINE_BYTES`] ends
/// the reading with an error naming the line.
struct Lines<'n, R> {
    r: R,
    /// The current line without its line end, invalid UTF-8 replaced by U+FFFD (harmless in
    /// comments, a syntax error naming the line anywhere else).
    text: String,
    /// Number of the current line, from 1; 0 before the first. At the end of the file, the
    /// number of its last line.
    line: usize,
    /// The file, for messages.
    name: &'n str,
    /// The format the file is read as, for messages.
    format: MeshFormat,
}

impl<'n, R: BufRead> Lines<'n, R> {
    fn new(r: R, name: &'n str, format: MeshFormat) -> Self {
        Lines {
            r,
            text: String::new(),
            line: 0,
            name,
            format,
        }
    }

    /// The error for line `line`, which is not text.
    fn not_text(&self, line: usize, what: String) -> MeshIoError {
        MeshIoError::Syntax {
            file: self.name.to_string(),
            at: At::Line(line),
            message: format!(
                "{what}: this is not a text file, which a {} is (a binary file, or the wrong file?)",
                self.format
            ),
        }
    }

    /// Moves to the next line; false at the end of the file.
    fn advance(&mut self) -> Result<bool, MeshIoError> {
        // The last line's buffer holds the next one: no allocation a line.
        let mut buf = std::mem::take(&mut self.text).into_bytes();
        buf.clear();
        let mut read_any = false;
        loop {
            let chunk = match self.r.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(cause) => {
                    return Err(MeshIoError::Read {
                        file: self.name.to_string(),
                        cause,
                    })
                }
            };
            if chunk.is_empty() {
                break;
            }
            read_any = true;
            let stop = chunk.iter().position(|&b| b == b'\n' || b == 0);
            let take = stop.unwrap_or(chunk.len());
            let nul = stop.is_some_and(|i| chunk[i] == 0);
            let newline = stop.is_some() && !nul;
            buf.extend_from_slice(&chunk[..take]);
            self.r.consume(take + usize::from(newline));
            if nul {
                return Err(self.not_text(self.line + 1, "a NUL byte".into()));
            }
            if buf.len() > MAX_LINE_BYTES {
                return Err(self.not_text(
                    self.line + 1,
                    format!("a line longer than {MAX_LINE_BYTES} bytes"),
                ));
            }
            if newline {
                break;
            }
        }
        if !read_any {
            return Ok(false);
        }
        self.line += 1;
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
        self.text = match String::from_utf8(buf) {
            Ok(s) => s,
            Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
        };
        Ok(true)
    }

    /// The current line.
    fn text(&self) -> &str {
        &self.text
    }

    /// The current line without its `#` comment, trimmed.
    fn content(&self) -> &str {
        let raw = self.text();
        raw.find('#').map_or(raw, |k| &raw[..k]).trim()
    }

    /// Moves to the next line with [`Self::content`]; false at the end of the file.
    fn advance_to_content(&mut self) -> Result<bool, MeshIoError> {
        while self.advance()? {
            if !self.content().is_empty() {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// The number of the file's last line (1 for an empty file), once it has been read to
    /// its end.
    fn last_line(&self) -> usize {
        self.line.max(1)
    }
}

/// Whitespace-separated tokens with their line numbers (from 1), a line at a time.
struct Tokens<'n, R> {
    lines: Lines<'n, R>,
    /// Byte offset of the rest of the current line.
    pos: usize,
}

impl<'n, R: BufRead> Tokens<'n, R> {
    fn new(r: R, name: &'n str, format: MeshFormat) -> Self {
        Tokens {
            lines: Lines::new(r, name, format),
            pos: 0,
        }
    }

    fn next(&mut self) -> Result<Option<(usize, &str)>, MeshIoError> {
        loop {
            let text = self.lines.text();
            if let Some(skip) = text[self.pos..].find(|c: char| !c.is_whitespace()) {
                let start = self.pos + skip;
                let len = text[start..]
                    .find(char::is_whitespace)
                    .unwrap_or(text.len() - start);
                self.pos = start + len;
                return Ok(Some((
                    self.lines.line,
                    &self.lines.text()[start..start + len],
                )));
            }
            if !self.lines.advance()? {
                return Ok(None);
            }
            self.pos = 0;
        }
    }

    /// Drops the remaining tokens of line `line` (a solid's name).
    fn skip_line(&mut self, line: usize) {
        if self.lines.line == line {
            self.pos = self.lines.text().len();
        }
    }

    /// Number of the last line (where a truncated file ends), once it has been read.
    fn last_line(&self) -> usize {
        self.lines.last_line()
    }
}

// ---------------------------------------------------------------------------------------------
// STL

/// Parses an STL file, ASCII or binary, told apart by content (see the module docs); `name`
/// is the file name used in messages.
///
/// Errors: a truncated file (binary shorter than 84 + 50·n bytes; ASCII missing `endloop`,
/// `endfacet` or `endsolid`), a misspelt keyword, a bad number, a NaN/inf coordinate, a
/// degenerate facet, or no facets. Facet normals that disagree with the winding are counted
/// in a warning; the winding wins.
pub fn parse_stl(bytes: &[u8], name: &str) -> Result<Imported, MeshIoError> {
    parse_stl_from(&mut io::Cursor::new(bytes), bytes.len() as u64, name)
}

/// [`parse_stl`] of a stream of `len` bytes.
fn parse_stl_from<R: BufRead + Seek>(
    r: &mut R,
    len: u64,
    name: &str,
) -> Result<Imported, MeshIoError> {
    let rewind = |r: &mut R| {
        r.seek(SeekFrom::Start(0))
            .map(|_| ())
            .map_err(|cause| MeshIoError::Read {
                file: name.to_string(),
                cause,
            })
    };
    let solid = starts_with_solid(r).map_err(|cause| MeshIoError::Read {
        file: name.to_string(),
        cause,
    })?;
    rewind(r)?;
    if !solid {
        return parse_stl_binary(r, len, name);
    }
    match parse_stl_ascii(&mut *r, name) {
        Ok(m) => Ok(m),
        Err(ascii_error) => {
            // A binary file whose header happens to start with "solid": trust an exact binary
            // length, or NUL bytes (never in a text file, nearly always in binary counts and
            // floats).
            rewind(r)?;
            let exact = binary_header(r, len).is_some_and(|(exact, _)| exact);
            rewind(r)?;
            if exact || contains_nul(r) {
                rewind(r)?;
                parse_stl_binary(r, len, name)
            } else {
                Err(ascii_error)
            }
        }
    }
}

/// Whether the stream starts (after ASCII whitespace) with the word `solid`; reads a few
/// bytes past the whitespace.
fn starts_with_solid<R: BufRead>(r: &mut R) -> io::Result<bool> {
    loop {
        let chunk = r.fill_buf()?;
        if chunk.is_empty() {
            return Ok(false);
        }
        match chunk.iter().position(|b| !b.is_ascii_whitespace()) {
            Some(i) => {
                r.consume(i);
                break;
            }
            None => {
                let n = chunk.len();
                r.consume(n);
            }
        }
    }
    let mut word = Vec::with_capacity(6);
    r.take(6).read_to_end(&mut word)?;
    Ok(word.len() >= 5
        && word[..5].eq_ignore_ascii_case(b"solid")
        && word.get(5).is_none_or(|b| b.is_ascii_whitespace()))
}

/// Whether the rest of the stream holds a NUL byte (read until one is found).
fn contains_nul<R: BufRead>(r: &mut R) -> bool {
    loop {
        let Ok(chunk) = r.fill_buf() else {
            return false;
        };
        if chunk.is_empty() {
            return false;
        }
        if chunk.contains(&0) {
            return true;
        }
        let n = chunk.len();
        r.consume(n);
    }
}

/// The triangle count of a binary STL header read from the stream's start, and whether the
/// stream's `len` is exactly 84 + 50·n bytes; `None` when the header is incomplete.
fn binary_header<R: Read>(r: &mut R, len: u64) -> Option<(bool, u32)> {
    let mut header = [0u8; 84];
    r.read_exact(&mut header).ok()?;
    let n = u32::from_le_bytes([header[80], header[81], header[82], header[83]]);
    Some((len == 84 + 50 * u64::from(n), n))
}

/// Parses a binary STL: 80-byte header, u32 count n, then n × (normal, 3 vertices as
/// 3 × f32 little-endian each, u16 attribute), streamed a facet at a time.
fn parse_stl_binary<R: Read>(r: &mut R, len: u64, name: &str) -> Result<Imported, MeshIoError> {
    let read = |cause| MeshIoError::Read {
        file: name.to_string(),
        cause,
    };
    let hint = if len >= 84 {
        ""
    } else {
        " (an ASCII STL must start with \"solid\")"
    };
    let mut header = [0u8; 84];
    if len < 84 {
        return Err(MeshIoError::Truncated {
            file: name.to_string(),
            at: At::File,
            message: format!(
                "a binary STL needs an 84-byte header, the file has {len} bytes{hint}"
            ),
        });
    }
    r.read_exact(&mut header).map_err(read)?;
    let n = u32::from_le_bytes([header[80], header[81], header[82], header[83]]);
    let needed = 84 + 50 * u64::from(n);
    if len < needed {
        let ends_in = (len - 84) / 50 + 1;
        return Err(MeshIoError::Truncated {
            file: name.to_string(),
            at: At::Triangle(ends_in as usize),
            message: format!(
                "the file ends in triangle {ends_in} of {n}: a binary STL of {n} triangles needs 84 + 50·{n} = {needed} bytes, the file has {len}"
            ),
        });
    }
    let mut warnings = Vec::new();
    if len > needed {
        warnings.push(format!(
            "{name}: {} bytes after the last of the {n} triangles are ignored",
            len - needed
        ));
    }
    // The coordinates are f32: their bits are the key (half the bytes of the f64 bits).
    let key = |c: DVec3| [c.x, c.y, c.z].map(|v| ((v + 0.0) as f32).to_bits());
    // The count is backed by the file's length, so it may size the triangle list.
    let mut stl = StlBuilder::new(key, n as usize);
    let mut facet = [0u8; 50];
    for t in 0..n as usize {
        r.read_exact(&mut facet).map_err(read)?;
        let mut f = [0f64; 12];
        for (k, b) in facet[..48].chunks_exact(4).enumerate() {
            f[k] = f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64;
        }
        let at = At::Triangle(t + 1);
        let normal = DVec3::new(f[0], f[1], f[2]);
        let mut corners = [DVec3::ZERO; 3];
        for (k, c) in corners.iter_mut().enumerate() {
            *c = DVec3::new(f[3 + 3 * k], f[4 + 3 * k], f[5 + 3 * k]);
            for value in c.to_array() {
                if !value.is_finite() {
                    return Err(MeshIoError::NonFinite {
                        file: name.to_string(),
                        at,
                        what: "vertex coordinate",
                        value,
                    });
                }
            }
        }
        stl.facet(normal, corners, at, name)?;
    }
    stl.finish(name, MeshFormat::StlBinary, warnings)
}

/// Collects STL facets, merging corners whose coordinates have the same `key` (their bits).
struct StlBuilder<K> {
    vertices: Vec<DVec3>,
    index: HashMap<K, u32>,
    triangles: Vec<[u32; 3]>,
    /// Facets whose stored normal points against the winding's normal.
    disagreeing: usize,
    key: fn(DVec3) -> K,
}

impl<K: Hash + Eq> StlBuilder<K> {
    /// A builder for about `triangles` facets.
    fn new(key: fn(DVec3) -> K, triangles: usize) -> Self {
        StlBuilder {
            // A closed surface has about half as many vertices as triangles.
            vertices: Vec::with_capacity(triangles / 2 + 3),
            index: HashMap::with_capacity(triangles / 2 + 3),
            triangles: Vec::with_capacity(triangles),
            disagreeing: 0,
            key,
        }
    }

    /// Adds a facet, refusing a degenerate one where it is defined (`at`): the test
    /// [`TriMesh::new`] makes, so no triangle needs to remember its place in the file.
    fn facet(
        &mut self,
        normal: DVec3,
        corners: [DVec3; 3],
        at: At,
        name: &str,
    ) -> Result<(), MeshIoError> {
        let Some(winding) = unit_normal(corners[0], corners[1], corners[2]) else {
            return Err(MeshIoError::Degenerate {
                file: name.to_string(),
                at,
                what: "the facet".to_string(),
            });
        };
        // A zero or non-finite stored normal means "not given".
        if normal.is_finite() && winding.dot(normal) < 0.0 {
            self.disagreeing += 1;
        }
        let mut tri = [0u32; 3];
        for (slot, c) in tri.iter_mut().zip(corners) {
            // Adding +0 turns −0 into +0, so the two zeros merge.
            let c = c + DVec3::ZERO;
            let next = self.vertices.len();
            *slot = match self.index.get(&(self.key)(c)) {
                Some(&i) => i,
                None => {
                    let i = index_u32(next, name)?;
                    self.index.insert((self.key)(c), i);
                    self.vertices.push(c);
                    i
                }
            };
        }
        self.triangles.push(tri);
        Ok(())
    }

    fn finish(
        self,
        name: &str,
        format: MeshFormat,
        mut warnings: Vec<String>,
    ) -> Result<Imported, MeshIoError> {
        let StlBuilder {
            vertices,
            index,
            triangles,
            disagreeing,
            ..
        } = self;
        // The corner index is done with: free it before the mesh is built.
        drop(index);
        if disagreeing > 0 {
            warnings.push(format!(
                "{name}: {disagreeing} of {} facet normals disagree with the vertex winding; the winding (counter-clockwise seen from outside) is used and the stored normals are ignored",
                triangles.len()
            ));
        }
        // Facets were checked as they came: none is degenerate, so none needs its place.
        finish(
            name,
            format,
            "the facet",
            vertices,
            triangles,
            &|_| None,
            warnings,
        )
    }
}

/// Parses an ASCII STL (one or more `solid` … `endsolid` blocks).
fn parse_stl_ascii<R: BufRead>(r: R, name: &str) -> Result<Imported, MeshIoError> {
    let mut tok = Tokens::new(r, name, MeshFormat::StlAscii);
    let file = || name.to_string();
    let truncated = |tok: &Tokens<R>, message: String| MeshIoError::Truncated {
        file: file(),
        at: At::Line(tok.last_line()),
        message,
    };
    let syntax = |line: usize, message: String| MeshIoError::Syntax {
        file: file(),
        at: At::Line(line),
        message,
    };
    let key = |c: DVec3| [c.x.to_bits(), c.y.to_bits(), c.z.to_bits()];
    let mut stl = StlBuilder::new(key, 0);
    let mut solid_line = match tok.next()? {
        Some((l, t)) if t.eq_ignore_ascii_case("solid") => l,
        Some((l, t)) => {
            return Err(syntax(
                l,
                format!("expected \"solid\", found {:?}", shorten(t)),
            ))
        }
        None => return Err(truncated(&tok, "the file is empty".into())),
    };
    tok.skip_line(solid_line);
    loop {
        let (l, t) = match tok.next()? {
            None => {
                return Err(truncated(
                    &tok,
                    format!("missing \"endsolid\" (the solid starts on line {solid_line})"),
                ))
            }
            Some((l, t)) => (l, t),
        };
        if t.eq_ignore_ascii_case("facet") {
            let (normal, corners) = ascii_facet(&mut tok, name, l)?;
            stl.facet(normal, corners, At::Line(l), name)?;
        } else if t.eq_ignore_ascii_case("endsolid") {
            tok.skip_line(l);
            match tok.next()? {
                None => break,
                Some((l, t)) if t.eq_ignore_ascii_case("solid") => {
                    solid_line = l;
                    tok.skip_line(l);
                }
                Some((l, t)) => {
                    return Err(syntax(
                        l,
                        format!(
                        "expected \"solid\" or the end of the file after \"endsolid\", found {:?}",
                        shorten(t)
                    ),
                    ))
                }
            }
        } else {
            return Err(syntax(
                l,
                format!("expected \"facet\" or \"endsolid\", found {:?}", shorten(t)),
            ));
        }
    }
    stl.finish(name, MeshFormat::StlAscii, Vec::new())
}

/// Parses one ASCII facet after its `facet` keyword on line `start`: `normal n n n`,
/// `outer loop`, three `vertex x y z`, `endloop`, `endfacet`.
fn ascii_facet<R: BufRead>(
    tok: &mut Tokens<R>,
    name: &str,
    start: usize,
) -> Result<(DVec3, [DVec3; 3]), MeshIoError> {
    let inside = || format!("the file ends inside the facet starting on line {start}");
    let keyword = |tok: &mut Tokens<R>, kw: &str| match tok.next()? {
        Some((_, t)) if t.eq_ignore_ascii_case(kw) => Ok(()),
        Some((l, t)) => Err(MeshIoError::Syntax {
            file: name.to_string(),
            at: At::Line(l),
            message: format!("expected {kw:?}, found {:?}", shorten(t)),
        }),
        None => Err(MeshIoError::Truncated {
            file: name.to_string(),
            at: At::Line(tok.last_line()),
            message: format!("missing {kw:?} ({})", inside()),
        }),
    };
    let number = |tok: &mut Tokens<R>, what: &'static str| match tok.next()? {
        Some((l, t)) => match t.parse::<f64>() {
            Ok(v) => Ok((l, v)),
            Err(_) => Err(MeshIoError::BadNumber {
                file: name.to_string(),
                at: At::Line(l),
                what,
                text: shorten(t),
                expected: "a number",
            }),
        },
        None => Err(MeshIoError::Truncated {
            file: name.to_string(),
            at: At::Line(tok.last_line()),
            message: format!("missing a {what} ({})", inside()),
        }),
    };
    keyword(tok, "normal")?;
    let mut n = [0.0; 3];
    for c in &mut n {
        *c = number(tok, "facet normal component")?.1;
    }
    keyword(tok, "outer")?;
    keyword(tok, "loop")?;
    let mut corners = [DVec3::ZERO; 3];
    for corner in &mut corners {
        keyword(tok, "vertex")?;
        let mut p = [0.0; 3];
        for c in &mut p {
            let (l, v) = number(tok, "vertex coordinate")?;
            if !v.is_finite() {
                return Err(MeshIoError::NonFinite {
                    file: name.to_string(),
                    at: At::Line(l),
                    what: "vertex coordinate",
                    value: v,
                });
            }
            *c = v;
        }
        *corner = DVec3::from_array(p);
    }
    keyword(tok, "endloop")?;
    keyword(tok, "endfacet")?;
    Ok((DVec3::from_array(n), corners))
}

// ---------------------------------------------------------------------------------------------
// OBJ

/// Parses a Wavefront OBJ: `v x y z` vertices and `f` faces whose corners are `v`, `v/vt`,
/// `v//vn` or `v/vt/vn` (indices from 1; negative ones count back from the last vertex
/// defined so far). Polygons are fan-triangulated from their first corner. `vn`, `vt`,
/// `vp`, `o`, `g`, `s`, `usemtl`, `mtllib` and `#` comments are ignored; `l` and `p`
/// (no surface) are ignored with a warning; anything else is an error. `name` is the file
/// name used in messages.
///
/// Errors: a line that is not text (see the module docs), a bad number or index, a NaN/inf
/// coordinate, a face with fewer than 3 corners or referring to a vertex that does not
/// exist, a degenerate face, an unknown statement, or no faces.
pub fn parse_obj(text: &str, name: &str) -> Result<Imported, MeshIoError> {
    parse_obj_from(text.as_bytes(), name)
}

/// [`parse_obj`] of a stream, a line at a time.
fn parse_obj_from<R: BufRead>(r: R, name: &str) -> Result<Imported, MeshIoError> {
    let file = || name.to_string();
    let mut lines = Lines::new(r, name, MeshFormat::Obj);
    let mut vertices: Vec<DVec3> = Vec::new();
    // Absolute 0-based indices, checked against the final vertex count at the end (positive
    // indices may refer to vertices defined later), and the line of each triangle.
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut face_lines: Vec<usize> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    let mut ignored = 0usize;
    while lines.advance()? {
        let line = lines.line;
        let mut fields = lines.content().split_whitespace();
        let Some(keyword) = fields.next() else {
            continue;
        };
        match keyword {
            "v" => {
                vertices.push(obj_vertex(fields, name, line)?);
            }
            "f" => {
                corners.clear();
                for t in fields {
                    corners.push(obj_corner(t, vertices.len() as i64, name, line)?);
                }
                if corners.len() < 3 {
                    return Err(MeshIoError::Syntax {
                        file: file(),
                        at: At::Line(line),
                        message: format!(
                            "a face needs at least 3 vertices, found {}",
                            corners.len()
                        ),
                    });
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                    face_lines.push(line);
                }
            }
            "vn" | "vt" | "vp" | "o" | "g" | "s" | "usemtl" | "mtllib" => {}
            "l" | "p" => ignored += 1,
            other => {
                return Err(MeshIoError::Syntax {
                    file: file(),
                    at: At::Line(line),
                    message: format!("unknown statement {:?}: expected v, f, vn, vt, vp, o, g, s, usemtl, mtllib, l or p", shorten(other)),
                })
            }
        }
    }
    check_obj_corners(&triangles, &face_lines, vertices.len(), name)?;
    let mut warnings = Vec::new();
    if ignored > 0 {
        warnings.push(format!(
            "{name}: {ignored} line or point statements (l, p) carry no surface and were ignored"
        ));
    }
    let origin = |t: usize| {
        face_lines.get(t).map(|&l| Origin {
            at: At::Line(l),
            id: None,
        })
    };
    finish(
        name,
        MeshFormat::Obj,
        "the face",
        vertices,
        triangles,
        &origin,
        warnings,
    )
}

/// The vertex of an OBJ "v x y z" statement, `fields` after the keyword, on line `line`.
fn obj_vertex<'t>(
    fields: impl Iterator<Item = &'t str>,
    name: &str,
    line: usize,
) -> Result<DVec3, MeshIoError> {
    let file = || name.to_string();
    let mut p = [0.0; 3];
    let mut found = 0;
    for t in fields {
        if let Some(c) = p.get_mut(found) {
            *c = coordinate(t, name, line)?;
        }
        found += 1;
    }
    if found < 3 {
        return Err(MeshIoError::Syntax {
            file: file(),
            at: At::Line(line),
            message: format!("a vertex needs 3 coordinates \"v x y z\", found {found}"),
        });
    }
    Ok(DVec3::from_array(p))
}

/// The absolute 0-based vertex index of the face corner `t` (v, v/vt, v//vn or v/vt/vn) on
/// line `line`, after `defined` vertices (a negative index counts back from the last of
/// them).
fn obj_corner(t: &str, defined: i64, name: &str, line: usize) -> Result<u32, MeshIoError> {
    let file = || name.to_string();
    let index_text = t.split('/').next().unwrap_or(t);
    let index: i64 = index_text.parse().map_err(|_| MeshIoError::BadNumber {
        file: file(),
        at: At::Line(line),
        what: "face vertex index",
        text: shorten(t),
        expected: "an integer (v, v/vt, v//vn or v/vt/vn)",
    })?;
    let absolute = match index {
        0 => {
            return Err(MeshIoError::MissingNode {
                file: file(),
                line,
                node: 0,
                message: "face refers to vertex 0, but OBJ vertex indices count from 1".into(),
            })
        }
        i if i > 0 => i - 1,
        // Negative: −1 is the last vertex defined so far.
        i => {
            let a = defined.saturating_add(i);
            if a < 0 {
                return Err(MeshIoError::MissingNode {
                    file: file(),
                    line,
                    node: index,
                    message: format!("face refers to vertex {index}, but only {defined} vertices are defined before it"),
                });
            }
            a
        }
    };
    let Ok(a) = u32::try_from(absolute) else {
        return Err(MeshIoError::MissingNode {
            file: file(),
            line,
            node: index,
            message: format!(
                "face refers to vertex {index}, beyond the {} vertices a mesh may have",
                u32::MAX
            ),
        });
    };
    Ok(a)
}

/// Refuses a face corner (of the triangles read on `face_lines`) beyond the `vertices` the
/// file defines: positive indices may refer to vertices defined later, so this is checked
/// at the end.
fn check_obj_corners(
    triangles: &[[u32; 3]],
    face_lines: &[usize],
    vertices: usize,
    name: &str,
) -> Result<(), MeshIoError> {
    let file = || name.to_string();
    for (tri, &line) in triangles.iter().zip(face_lines) {
        if let Some(&a) = tri.iter().find(|&&a| a as usize >= vertices) {
            return Err(MeshIoError::MissingNode {
                file: file(),
                line,
                node: i64::from(a) + 1,
                message: format!(
                    "face refers to vertex {}, but the file defines only {} vertices",
                    u64::from(a) + 1,
                    vertices
                ),
            });
        }
    }
    Ok(())
}

/// A finite coordinate from a token on `line`.
fn coordinate(t: &str, name: &str, line: usize) -> Result<f64, MeshIoError> {
    let v: f64 = t.parse().map_err(|_| MeshIoError::BadNumber {
        file: name.to_string(),
        at: At::Line(line),
        what: "coordinate",
        text: shorten(t),
        expected: "a number",
    })?;
    if !v.is_finite() {
        return Err(MeshIoError::NonFinite {
            file: name.to_string(),
            at: At::Line(line),
            what: "coordinate",
            value: v,
        });
    }
    Ok(v)
}

/// A vertex index as u32, or the too-many-features error.
fn index_u32(i: usize, name: &str) -> Result<u32, MeshIoError> {
    u32::try_from(i).map_err(|_| MeshIoError::Mesh {
        file: name.to_string(),
        cause: MeshError::TooManyFeatures { count: i },
    })
}

// ---------------------------------------------------------------------------------------------
// Plain text (SPEC §5.3)

/// Parses the plain-text format of SPEC §5.3: `NODES n`, then n lines `id x y z`, then
/// `TRIANGLES m`, then m lines `id n1 n2 n3`, where n1 n2 n3 are node ids as given in the
/// NODES lines (any distinct integers, not necessarily 0..n). `#` starts a comment; blank
/// lines are skipped; the keywords are case-insensitive. `name` is the file name used in
/// messages.
///
/// Errors: a line that is not text (see the module docs), a missing or misspelt header,
/// fewer node or triangle lines than declared, a line with the wrong number of fields, a
/// bad number or id, a NaN/inf coordinate, a node or triangle id given twice, a triangle
/// referring to a node that is not listed (naming the id and the line), a degenerate
/// triangle, content after the last triangle, or no triangles.
pub fn parse_plain(text: &str, name: &str) -> Result<Imported, MeshIoError> {
    parse_plain_from(text.as_bytes(), name)
}

/// [`parse_plain`] of a stream, a line at a time.
fn parse_plain_from<R: BufRead>(r: R, name: &str) -> Result<Imported, MeshIoError> {
    let mut lines = Lines::new(r, name, MeshFormat::PlainText);
    let found = lines.advance_to_content()?;
    let (nodes_line, node_count) = plain_header(&lines, found, "NODES", "", 1)?;
    let (vertices, node_index) = plain_nodes(&mut lines, nodes_line, node_count)?;
    let found = lines.advance_to_content()?;
    let after_nodes = format!(" after the {node_count} nodes declared on line {nodes_line}");
    let last = lines.last_line();
    let (tri_line, tri_count) = plain_header(&lines, found, "TRIANGLES", &after_nodes, last)?;
    let (triangles, origins) = plain_triangles(&mut lines, tri_line, tri_count, &node_index)?;
    if lines.advance_to_content()? {
        return Err(plain_syntax(
            name,
            lines.line,
            format!(
                "unexpected {:?} after the {tri_count} triangles declared on line {tri_line}",
                shorten(lines.content())
            ),
        ));
    }
    drop(node_index);
    finish(
        name,
        MeshFormat::PlainText,
        "the triangle",
        vertices,
        triangles,
        &|t| origins.get(t).copied(),
        Vec::new(),
    )
}

/// A syntax error of the plain-text mesh `name` on line `line`.
fn plain_syntax(name: &str, line: usize, message: String) -> MeshIoError {
    MeshIoError::Syntax {
        file: name.to_string(),
        at: At::Line(line),
        message,
    }
}

/// The integer `t` (the `what`: a node or triangle id) on line `line` of the plain-text mesh
/// `name`.
fn plain_integer(name: &str, t: &str, line: usize, what: &'static str) -> Result<i64, MeshIoError> {
    t.parse::<i64>().map_err(|_| MeshIoError::BadNumber {
        file: name.to_string(),
        at: At::Line(line),
        what,
        text: shorten(t),
        expected: "an integer",
    })
}

/// A header line "KEYWORD count" on the current line (`found`), or the truncation at line
/// `last`; `after` says where it was expected. Returns its line and count.
fn plain_header<R: BufRead>(
    lines: &Lines<'_, R>,
    found: bool,
    keyword: &str,
    after: &str,
    last: usize,
) -> Result<(usize, usize), MeshIoError> {
    let name = lines.name;
    if !found {
        return Err(MeshIoError::Truncated {
            file: name.to_string(),
            at: At::Line(last),
            message: format!("missing \"{keyword} count\"{after}"),
        });
    }
    let (line, content) = (lines.line, lines.content());
    let fields: Vec<&str> = content.split_whitespace().take(3).collect();
    if fields.len() != 2 || !fields[0].eq_ignore_ascii_case(keyword) {
        return Err(plain_syntax(
            name,
            line,
            format!(
                "expected \"{keyword} count\"{after}, found {:?}",
                shorten(content)
            ),
        ));
    }
    let count = fields[1]
        .parse::<usize>()
        .map_err(|_| MeshIoError::BadNumber {
            file: name.to_string(),
            at: At::Line(line),
            what: "count",
            text: shorten(fields[1]),
            expected: "a non-negative integer",
        })?;
    Ok((line, count))
}

/// Each node id of a plain-text mesh with its vertex index and the line it is defined on.
type NodeIndex = HashMap<i64, (u32, usize)>;

/// The `node_count` node lines "id x y z" after the NODES header on line `nodes_line`: the
/// vertices, and each node id's vertex index and line.
fn plain_nodes<R: BufRead>(
    lines: &mut Lines<'_, R>,
    nodes_line: usize,
    node_count: usize,
) -> Result<(Vec<DVec3>, NodeIndex), MeshIoError> {
    let name = lines.name;
    let mut vertices: Vec<DVec3> = Vec::new();
    let mut node_index: NodeIndex = HashMap::new();
    while vertices.len() < node_count {
        if !lines.advance_to_content()? {
            return Err(MeshIoError::Truncated {
                file: name.to_string(),
                at: At::Line(lines.last_line()),
                message: format!(
                    "NODES on line {nodes_line} declares {node_count} nodes, but the file ends after {}",
                    vertices.len()
                ),
            });
        }
        let line = lines.line;
        let fields: Vec<&str> = lines.content().split_whitespace().take(5).collect();
        if fields
            .first()
            .is_some_and(|f| f.eq_ignore_ascii_case("TRIANGLES"))
        {
            return Err(MeshIoError::Truncated {
                file: name.to_string(),
                at: At::Line(line),
                message: format!(
                    "NODES on line {nodes_line} declares {node_count} nodes, but only {} node lines come before TRIANGLES",
                    vertices.len()
                ),
            });
        }
        if fields.len() != 4 {
            return Err(plain_syntax(
                name,
                line,
                format!(
                    "a node line needs 4 fields \"id x y z\", found {}",
                    lines.content().split_whitespace().count()
                ),
            ));
        }
        let id = plain_integer(name, fields[0], line, "node id")?;
        let mut p = [0.0; 3];
        for (c, t) in p.iter_mut().zip(&fields[1..]) {
            *c = coordinate(t, name, line)?;
        }
        let index = index_u32(vertices.len(), name)?;
        if let Some(&(_, first_line)) = node_index.get(&id) {
            return Err(plain_syntax(
                name,
                line,
                format!("node {id} is defined twice (first on line {first_line})"),
            ));
        }
        node_index.insert(id, (index, line));
        vertices.push(DVec3::from_array(p));
    }
    Ok((vertices, node_index))
}

/// The `tri_count` triangle lines "id n1 n2 n3" after the TRIANGLES header on line
/// `tri_line`, their nodes looked up in `node_index`: the triangles and where each was read.
fn plain_triangles<R: BufRead>(
    lines: &mut Lines<'_, R>,
    tri_line: usize,
    tri_count: usize,
    node_index: &NodeIndex,
) -> Result<(Vec<[u32; 3]>, Vec<Origin>), MeshIoError> {
    let name = lines.name;
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut origins: Vec<Origin> = Vec::new();
    let mut tri_lines: HashMap<i64, usize> = HashMap::new();
    while triangles.len() < tri_count {
        if !lines.advance_to_content()? {
            return Err(MeshIoError::Truncated {
                file: name.to_string(),
                at: At::Line(lines.last_line()),
                message: format!(
                    "TRIANGLES on line {tri_line} declares {tri_count} triangles, but the file ends after {}",
                    triangles.len()
                ),
            });
        }
        let line = lines.line;
        let fields: Vec<&str> = lines.content().split_whitespace().take(5).collect();
        if fields.len() != 4 {
            return Err(plain_syntax(
                name,
                line,
                format!(
                    "a triangle line needs 4 fields \"id n1 n2 n3\", found {}",
                    lines.content().split_whitespace().count()
                ),
            ));
        }
        let id = plain_integer(name, fields[0], line, "triangle id")?;
        if let Some(&first_line) = tri_lines.get(&id) {
            return Err(plain_syntax(
                name,
                line,
                format!("triangle {id} is defined twice (first on line {first_line})"),
            ));
        }
        tri_lines.insert(id, line);
        let mut tri = [0u32; 3];
        for (slot, t) in tri.iter_mut().zip(&fields[1..]) {
            let node = plain_integer(name, t, line, "node id")?;
            *slot = match node_index.get(&node) {
                Some(&(i, _)) => i,
                None => {
                    return Err(MeshIoError::MissingNode {
                        file: name.to_string(),
                        line,
                        node,
                        message: format!(
                            "triangle {id} refers to node {node}, which is not in the NODES list"
                        ),
                    })
                }
            };
        }
        triangles.push(tri);
        origins.push(Origin {
            at: At::Line(line),
            id: Some(id),
        });
    }
    Ok((triangles, origins))
}

// ---------------------------------------------------------------------------------------------
// Common

/// Drops unused vertices, validates the mesh (mapping [`TriMesh::new`] errors back to the
/// file through `origin`, the place of triangle t) and adds the topology warnings.
fn finish(
    name: &str,
    format: MeshFormat,
    element: &str,
    mut vertices: Vec<DVec3>,
    mut triangles: Vec<[u32; 3]>,
    origin: &dyn Fn(usize) -> Option<Origin>,
    mut warnings: Vec<String>,
) -> Result<Imported, MeshIoError> {
    let file = || name.to_string();
    if triangles.is_empty() {
        return Err(MeshIoError::Empty { file: file() });
    }
    // Unused vertices would become isolated contact features; keep the others in order.
    let mut new_index = vec![u32::MAX; vertices.len()];
    for tri in &triangles {
        for &v in tri {
            if let Some(slot) = new_index.get_mut(v as usize) {
                *slot = 0;
            }
        }
    }
    let unused = new_index.iter().filter(|&&i| i == u32::MAX).count();
    if unused > 0 {
        let mut kept = Vec::with_capacity(vertices.len() - unused);
        for (i, v) in vertices.iter().enumerate() {
            if new_index[i] != u32::MAX {
                new_index[i] = kept.len() as u32;
                kept.push(*v);
            }
        }
        vertices = kept;
        for tri in &mut triangles {
            for v in tri.iter_mut() {
                *v = new_index.get(*v as usize).copied().unwrap_or(*v);
            }
        }
        warnings.push(format!(
            "{name}: {unused} nodes are used by no triangle and were dropped"
        ));
    }
    drop(new_index);
    let mesh = TriMesh::new(vertices, triangles).map_err(|e| match e {
        MeshError::Empty => MeshIoError::Empty { file: file() },
        MeshError::DegenerateTriangle { triangle } => match origin(triangle) {
            Some(o) => MeshIoError::Degenerate {
                file: file(),
                at: o.at,
                what: match o.id {
                    Some(id) => format!("triangle {id}"),
                    None => element.to_string(),
                },
            },
            None => MeshIoError::Mesh {
                file: file(),
                cause: e,
            },
        },
        cause => MeshIoError::Mesh {
            file: file(),
            cause,
        },
    })?;
    let (mesh, notes) = orient_outward(mesh, name);
    warnings.extend(topology_warnings(&mesh, name));
    Ok(Imported {
        mesh,
        format,
        warnings,
        notes,
    })
}

/// Turns a closed, consistently wound surface whose normals all point inward (signed volume
/// < 0) outward by flipping every triangle (in place, [`TriMesh::flipped`]): such a file is
/// only wound the other way round (a convention of its exporter), and kept inward its
/// contacts would pull the ice into the structure. Returns the mesh and a note saying so,
/// or the mesh unchanged.
fn orient_outward(mesh: TriMesh, name: &str) -> (TriMesh, Vec<String>) {
    let volume = mesh.volume();
    if !(mesh.is_consistently_oriented() && volume < 0.0) {
        return (mesh, Vec::new());
    }
    (
        mesh.flipped(),
        vec![format!(
            "{name}: the normals pointed inward over the whole closed surface (enclosed volume {volume:.6e} m³ < 0): every triangle was flipped so that they point out of the structure"
        )],
    )
}

/// Warnings about an open, non-manifold, inconsistently oriented or inside-out surface.
fn topology_warnings(mesh: &TriMesh, name: &str) -> Vec<String> {
    let mut uses = vec![0u32; mesh.edges.len()];
    // +1 for a lo→hi traversal, −1 for hi→lo: two consistently wound triangles cancel.
    let mut balance = vec![0i32; mesh.edges.len()];
    for (tri, te) in mesh.triangles.iter().zip(&mesh.triangle_edges) {
        for k in 0..3 {
            let e = te[k] as usize;
            uses[e] += 1;
            balance[e] += if tri[k] < tri[(k + 1) % 3] { 1 } else { -1 };
        }
    }
    let boundary = uses.iter().filter(|&&n| n == 1).count();
    let non_manifold = uses.iter().filter(|&&n| n > 2).count();
    let flipped = uses
        .iter()
        .zip(&balance)
        .filter(|&(&n, &b)| n == 2 && b != 0)
        .count();
    let mut w = Vec::new();
    if boundary > 0 {
        w.push(format!(
            "{name}: the mesh is open: {boundary} boundary edges (edges of only one triangle); a structure surface should be closed, or ice may reach its inside through the holes"
        ));
    }
    if non_manifold > 0 {
        w.push(format!(
            "{name}: {non_manifold} edges are shared by more than two triangles (non-manifold surface)"
        ));
    }
    if flipped > 0 {
        w.push(format!(
            "{name}: inconsistent orientation: {flipped} edges are traversed in the same direction by both of their triangles, so some triangles are wound the other way (all must be counter-clockwise seen from outside)"
        ));
    }
    if boundary == 0 && non_manifold == 0 && flipped == 0 {
        let volume = mesh.volume();
        if volume < 0.0 {
            w.push(format!(
                "{name}: the normals point inward (enclosed volume {volume:.6e} m³ < 0): flip the winding of every triangle (swap two of its nodes) so they point out of the structure"
            ));
        }
    }
    w
}

#[cfg(test)]
mod tests {
    // Rule: importers round-trip the writers, errors name file:line (or binary triangle), topology problems only warn, no bytes panic.
    use super::*;
    use crate::assemble::structure::revolve;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    const CUBE_V: [[f64; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    /// Counter-clockwise seen from outside, two per face (−z, +z, −y, +y, −x, +x).
    const CUBE_T: [[u32; 3]; 12] = [
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];

    fn cube() -> TriMesh {
        let v = CUBE_V.iter().map(|&p| DVec3::from_array(p)).collect();
        TriMesh::new(v, CUBE_T.to_vec()).expect("valid cube")
    }

    fn tetra() -> TriMesh {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        TriMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]).expect("valid")
    }

    fn cylinder() -> TriMesh {
        revolve(&[(0.6, 0.0), (0.6, 5.0)], 48, DVec3::ZERO).expect("valid cylinder")
    }

    fn ascii(mesh: &TriMesh) -> String {
        let mut out = Vec::new();
        write_stl_ascii_to(&mut out, mesh, "t").expect("write to memory");
        String::from_utf8(out).expect("ASCII")
    }

    /// Binary STL of a mesh, with the header text given (f32 coordinates).
    fn binary(mesh: &TriMesh, header: &[u8]) -> Vec<u8> {
        let mut b = vec![b' '; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
        for (t, n) in mesh.normals.iter().enumerate() {
            let mut fs = vec![n.x, n.y, n.z];
            for v in mesh.triangle_vertices(t) {
                fs.extend([v.x, v.y, v.z]);
            }
            for f in fs {
                b.extend_from_slice(&(f as f32).to_le_bytes());
            }
            b.extend_from_slice(&0u16.to_le_bytes());
        }
        b
    }

    fn plain(mesh: &TriMesh) -> String {
        let mut s = format!("# test mesh\nNODES {}\n", mesh.vertices.len());
        for (i, v) in mesh.vertices.iter().enumerate() {
            // Ids as a file may give them: neither 0..n nor sorted.
            s += &format!("{} {:e} {:e} {:e}\n", 1000 - 7 * i as i64, v.x, v.y, v.z);
        }
        s += &format!("TRIANGLES {}\n", mesh.triangles.len());
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let id = |v: u32| 1000 - 7 * v as i64;
            s += &format!("{} {} {} {}\n", t + 1, id(tri[0]), id(tri[1]), id(tri[2]));
        }
        s
    }

    /// The text with line `n` (from 1) replaced.
    fn with_line(text: &str, n: usize, new: &str) -> String {
        let mut lines: Vec<&str> = text.lines().collect();
        lines[n - 1] = new;
        lines.join("\n") + "\n"
    }

    /// The first `n` lines of a text.
    fn first_lines(text: &str, n: usize) -> String {
        text.lines().take(n).collect::<Vec<_>>().join("\n") + "\n"
    }

    /// Same triangles as coordinates, bit for bit, and the same normals.
    fn assert_same_geometry(a: &TriMesh, b: &TriMesh) {
        assert_eq!(a.vertices.len(), b.vertices.len());
        assert_eq!(a.triangles.len(), b.triangles.len());
        assert_eq!(a.edges.len(), b.edges.len());
        for t in 0..a.triangles.len() {
            let (p, q) = (a.triangle_vertices(t), b.triangle_vertices(t));
            for k in 0..3 {
                assert_eq!(
                    p[k].to_array().map(f64::to_bits),
                    q[k].to_array().map(f64::to_bits)
                );
            }
            assert_eq!(
                a.normals[t].to_array().map(f64::to_bits),
                b.normals[t].to_array().map(f64::to_bits)
            );
        }
    }

    fn err_text(r: Result<Imported, MeshIoError>) -> (MeshIoError, String) {
        let e = r.expect_err("must be rejected");
        let s = e.to_string();
        (e, s)
    }

    // ----- round trips -----

    #[test]
    fn ascii_stl_round_trip_is_bit_identical() {
        let built = cylinder();
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("cyl.stl");
        write_stl_ascii(&path, &built, "cylinder").expect("write");
        let read = read_mesh(&path).expect("read");
        assert_eq!(read.format, MeshFormat::StlAscii);
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
        assert_same_geometry(&built, &read.mesh);
        assert!(read.mesh.is_watertight() && read.mesh.is_consistently_oriented());
        assert_eq!(read.mesh.volume().to_bits(), built.volume().to_bits());
    }

    #[test]
    fn binary_stl_round_trip_within_f32() {
        let built = cylinder();
        let read = parse_stl(&binary(&built, b"binary cylinder"), "cyl.stl").expect("read");
        assert_eq!(read.format, MeshFormat::StlBinary);
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
        let m = &read.mesh;
        assert_eq!(m.vertices.len(), built.vertices.len());
        assert_eq!(m.triangles.len(), built.triangles.len());
        assert!(m.is_watertight() && m.is_consistently_oriented());
        for t in 0..m.triangles.len() {
            let (p, q) = (built.triangle_vertices(t), m.triangle_vertices(t));
            for k in 0..3 {
                assert!((p[k] - q[k]).abs().max_element() <= 5.0 * f32::EPSILON as f64);
            }
            assert!((built.normals[t] - m.normals[t]).length() < 1e-5);
        }
        assert!((m.volume() / built.volume() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn binary_stl_whose_header_starts_with_solid_is_binary() {
        let read = parse_stl(&binary(&cube(), b"solid exported by CAD"), "c.stl").expect("read");
        assert_eq!(read.format, MeshFormat::StlBinary);
        assert_same_geometry(&cube(), &read.mesh);
    }

    #[test]
    fn binary_trailing_bytes_are_a_warning() {
        let mut b = binary(&cube(), b"");
        b.extend_from_slice(&[0; 7]);
        let read = parse_stl(&b, "c.stl").expect("read");
        assert_eq!(
            read.warnings,
            ["c.stl: 7 bytes after the last of the 12 triangles are ignored"]
        );
    }

    #[test]
    fn obj_round_trip_cube_with_every_index_form() {
        let text = "\
# a unit cube, faces as quads
mtllib cube.mtl
o cube
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
v 0 0 1
v 1 0 1
v 0 1 1
v 1 1 1
vn 0 0 -1
vt 0 0
g side
s off
usemtl ice
f 1 3 4 2
f 5/1 6/1 8/1 7/1
f 1//1 2//1 6//1 5//1
f 3/1/1 7/1/1 8/1/1 4/1/1
f -8 -4 -2 -6   # relative indices
f 2 4 8 6
";
        let read = parse_obj(text, "cube.obj").expect("read");
        assert_eq!(read.format, MeshFormat::Obj);
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
        assert_eq!(read.mesh, cube());
    }

    #[test]
    fn plain_round_trip_cube_with_arbitrary_ids() {
        let text = plain(&cube());
        let read = parse_plain(&text, "cube.txt").expect("read");
        assert_eq!(read.format, MeshFormat::PlainText);
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
        assert_eq!(read.mesh, cube());
        // Comments, blank lines and lower-case keywords are accepted too.
        let text = text
            .replace("NODES", "\n  nodes")
            .replace("TRIANGLES 12", "triangles 12 # m")
            + "# end\n";
        assert_eq!(parse_plain(&text, "cube.txt").expect("read").mesh, cube());
    }

    #[test]
    fn read_mesh_picks_the_format_by_extension_and_content() {
        let dir = tempfile::tempdir().expect("tempdir");
        let cases: [(&str, Vec<u8>, MeshFormat); 6] = [
            ("a.stl", ascii(&cube()).into_bytes(), MeshFormat::StlAscii),
            ("b.STL", binary(&cube(), b"x"), MeshFormat::StlBinary),
            (
                "c.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
                MeshFormat::Obj,
            ),
            ("d.txt", plain(&cube()).into_bytes(), MeshFormat::PlainText),
            ("e.mesh", plain(&cube()).into_bytes(), MeshFormat::PlainText),
            ("f.dat", plain(&cube()).into_bytes(), MeshFormat::PlainText),
        ];
        for (name, bytes, format) in cases {
            let path = dir.path().join(name);
            std::fs::write(&path, bytes).expect("write");
            assert_eq!(read_mesh(&path).expect(name).format, format, "{name}");
        }
        // Content is checked against the extension: plain text named .obj is rejected.
        let path = dir.path().join("g.obj");
        std::fs::write(&path, plain(&cube())).expect("write");
        let (_, s) = err_text(read_mesh(&path));
        assert!(s.ends_with("g.obj:2: unknown statement \"NODES\": expected v, f, vn, vt, vp, o, g, s, usemtl, mtllib, l or p"), "{s}");
    }

    #[test]
    fn unreadable_file_and_unknown_extension() {
        let dir = tempfile::tempdir().expect("tempdir");
        let missing = dir.path().join("missing.stl");
        let (e, s) = err_text(read_mesh(&missing));
        assert!(matches!(e, MeshIoError::Read { .. }));
        assert!(s.contains("missing.stl: cannot read the mesh file"), "{s}");
        let (e, s) = err_text(read_mesh(&dir.path().join("tower.step")));
        assert!(
            matches!(e, MeshIoError::UnknownExtension { ref extension, .. } if extension == "step")
        );
        assert!(
            s.contains("tower.step: unknown mesh file extension \"step\""),
            "{s}"
        );
        assert!(matches!(
            read_mesh(&dir.path().join("noext")),
            Err(MeshIoError::UnknownExtension { .. })
        ));
    }

    /// A sparse file of `len` zero bytes (no disk is used) named `name` in `dir`.
    fn zeros(dir: &Path, name: &str, len: u64) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::File::create(&path)
            .and_then(|f| f.set_len(len))
            .expect("sparse file");
        path
    }

    #[test]
    fn a_text_mesh_of_zeros_stops_at_its_first_line_at_once() {
        // Issue 22, item 6: `truncate -s 100M x.obj` once gave a 209,715,344-byte error
        // line after 5.7 s.
        let dir = tempfile::tempdir().expect("tempdir");
        for (name, format) in [("x.obj", "Wavefront OBJ"), ("x.txt", "plain-text mesh")] {
            let path = zeros(dir.path(), name, 100 << 20);
            let t0 = std::time::Instant::now();
            let (e, s) = err_text(read_mesh(&path));
            assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
            assert!(
                matches!(
                    e,
                    MeshIoError::Syntax {
                        at: At::Line(1),
                        ..
                    }
                ),
                "{s}"
            );
            assert_eq!(
                s,
                format!("{}:1: a NUL byte: this is not a text file, which a {format} is (a binary file, or the wrong file?)", path.display())
            );
            // The count for the memory estimate stops there too, at once.
            let size = mesh_size(&path).expect("counted");
            assert_eq!((size.triangles, size.vertices), (0, 0));
        }
        // Zeros named .stl are a binary STL of no triangles; after "solid", still binary.
        let path = zeros(dir.path(), "x.stl", 100 << 20);
        let (e, _) = err_text(read_mesh(&path));
        assert!(matches!(e, MeshIoError::Empty { .. }), "{e}");
        let mut f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.write_all(b"solid x\n").unwrap();
        let t0 = std::time::Instant::now();
        let (e, _) = err_text(read_mesh(&path));
        assert!(matches!(e, MeshIoError::Empty { .. }), "{e}");
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
    }

    #[test]
    fn an_endless_line_and_a_huge_token_are_cut_short() {
        let dir = tempfile::tempdir().expect("tempdir");
        // A line past MAX_LINE_BYTES: refused once that much is read.
        let path = dir.path().join("long.obj");
        std::fs::write(&path, vec![b'v'; 3 * MAX_LINE_BYTES]).unwrap();
        let (_, s) = err_text(read_mesh(&path));
        assert_eq!(
            s,
            format!("{}:1: a line longer than {MAX_LINE_BYTES} bytes: this is not a text file, which a Wavefront OBJ is (a binary file, or the wrong file?)", path.display())
        );
        // A token within a line is quoted as the scenario's errors quote a value: 59
        // characters and "…".
        let token = "x".repeat(100_000);
        let cut = format!("{}…", "x".repeat(59));
        let (_, s) = err_text(parse_obj(&format!("v 0 0 0\n{token} 1 2\n"), "m.obj"));
        assert_eq!(s, format!("m.obj:2: unknown statement \"{cut}\": expected v, f, vn, vt, vp, o, g, s, usemtl, mtllib, l or p"));
        let (_, s) = err_text(parse_obj(&format!("v 0 {token} 0\n"), "m.obj"));
        assert_eq!(s, format!("m.obj:1: coordinate \"{cut}\" is not a number"));
        let (_, s) = err_text(parse_stl(format!("solid x\n{token}\n").as_bytes(), "m.stl"));
        assert_eq!(
            s,
            format!("m.stl:2: expected \"facet\" or \"endsolid\", found \"{cut}\"")
        );
        let (_, s) = err_text(parse_plain(&format!("NODES {token}\n"), "m.txt"));
        assert_eq!(
            s,
            format!("m.txt:1: count \"{cut}\" is not a non-negative integer")
        );
    }

    #[test]
    fn the_size_of_a_mesh_is_counted_without_reading_it() {
        let dir = tempfile::tempdir().expect("tempdir");
        // A binary STL claiming 6 M triangles, 300 MB long (sparse): its header says.
        let path = zeros(dir.path(), "big.stl", 84 + 50 * 6_000_000);
        let mut f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.write_all(&[0u8; 80]).unwrap();
        f.write_all(&6_000_000u32.to_le_bytes()).unwrap();
        let t0 = std::time::Instant::now();
        let size = mesh_size(&path).expect("counted");
        assert!(t0.elapsed().as_secs_f64() < 0.5, "{:?}", t0.elapsed());
        assert_eq!(
            size,
            MeshSize {
                format: MeshFormat::StlBinary,
                triangles: 6_000_000,
                vertices: 18_000_000
            }
        );
        assert_eq!(size.how(), "the count in its header");
        // A count past the file's length is cut to the triangles the file can hold.
        f.set_len(84 + 50 * 1000).unwrap();
        assert_eq!(mesh_size(&path).expect("counted").triangles, 1000);
        // Text formats are counted statement by statement.
        let cases: [(&str, Vec<u8>, (u64, u64)); 4] = [
            (
                "c.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\nf 1 2 3\n".to_vec(),
                (3, 4),
            ),
            ("c.txt", plain(&cube()).into_bytes(), (12, 8)),
            ("c.stl", ascii(&cube()).into_bytes(), (12, 36)),
            ("b.stl", binary(&cube(), b"solid but binary"), (12, 36)),
        ];
        for (name, bytes, counts) in cases {
            let path = dir.path().join(name);
            std::fs::write(&path, bytes).unwrap();
            let size = mesh_size(&path).expect(name);
            assert_eq!((size.triangles, size.vertices), counts, "{name}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_or_a_link_to_a_device_is_named_for_what_it_is() {
        // Issue 22, item 7: once reported as "is a folder" by the validator, and read
        // (blocking, or without end) by the importer.
        let dir = tempfile::tempdir().expect("tempdir");
        let link = dir.path().join("zero.obj");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let (e, s) = err_text(read_mesh(&link));
        assert!(matches!(e, MeshIoError::Read { .. }));
        assert_eq!(
            s,
            format!(
                "{}: cannot read the mesh file: it is a character device, not a regular file",
                link.display()
            )
        );
        assert!(mesh_size(&link).is_err());
        let fifo = dir.path().join("pipe.stl");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let (_, s) = err_text(read_mesh(&fifo));
            assert_eq!(
                s,
                format!(
                    "{}: cannot read the mesh file: it is a FIFO (named pipe), not a regular file",
                    fifo.display()
                )
            );
            assert!(mesh_size(&fifo).is_err());
        }
        let (_, s) = err_text(read_mesh(dir.path()));
        assert!(s.contains("unknown mesh file extension"), "{s}");
        let folder = dir.path().join("d.stl");
        std::fs::create_dir(&folder).unwrap();
        let (_, s) = err_text(read_mesh(&folder));
        assert!(s.ends_with("it is a folder, not a regular file"), "{s}");
    }

    // ----- the example file -----

    #[test]
    fn example_cylinder_file_matches_its_generator() {
        let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/cylinder_r0.6_h5.stl");
        let dir = tempfile::tempdir().expect("tempdir");
        let fresh = dir.path().join("cylinder_r0.6_h5.stl");
        write_stl_ascii(&fresh, &cylinder(), "cylinder_r0.6_h5").expect("write");
        let fresh = std::fs::read(&fresh).expect("read back");
        if std::env::var_os("ICEDEM_BLESS").is_some() {
            std::fs::write(&committed, &fresh).expect("bless the example");
        }
        let old = std::fs::read(&committed).expect("the committed example exists");
        assert!(old == fresh, "{} drifted from revolve + write_stl_ascii: rerun with ICEDEM_BLESS=1 and commit saying why", committed.display());
        let read = read_mesh(&committed).expect("the example reads");
        assert_eq!(read.format, MeshFormat::StlAscii);
        assert!(read.warnings.is_empty());
        assert_eq!(read.mesh.triangles.len(), 4 * 48);
        let (lo, hi) = read.mesh.bounds();
        assert_eq!((lo.z, hi.z), (0.0, 5.0));
        assert!((hi.x - 0.6).abs() < 1e-15 && (lo.x + 0.6).abs() < 1e-15);
    }

    // ----- transform -----

    #[test]
    fn transform_rotates_x_then_y_then_z_after_scaling() {
        let m = tetra(); // vertices 0, X, Y, Z
        let t = DVec3::new(10.0, 20.0, 30.0);
        // Rx(90°) keeps X and turns Y into Z; Ry(90°) then turns X into −Z and Z into X.
        // (Rotating about y first would send Y to Z instead of X.)
        let out = transform(&m, 2.0, DVec3::new(FRAC_PI_2, FRAC_PI_2, 0.0), t).expect("valid");
        let expect = [
            t,
            t + DVec3::new(0.0, 0.0, -2.0),
            t + DVec3::new(2.0, 0.0, 0.0),
            t + DVec3::new(0.0, -2.0, 0.0),
        ];
        for (v, e) in out.vertices.iter().zip(expect) {
            assert!((*v - e).length() < 1e-14, "{v} != {e}");
        }
        // Rz(90°) turns X into Y.
        let out = transform(&m, 1.0, DVec3::new(0.0, 0.0, FRAC_PI_2), DVec3::ZERO).expect("valid");
        assert!((out.vertices[1] - DVec3::Y).length() < 1e-15);
        // Winding kept: volume stays positive.
        assert!(out.volume() > 0.0);
        // The identity placement changes no bit.
        assert_eq!(
            transform(&m, 1.0, DVec3::ZERO, DVec3::ZERO).expect("valid"),
            m
        );
    }

    #[test]
    fn transform_scales_volume_by_s_cubed() {
        let c = cylinder();
        let v0 = c.volume();
        let out = transform(
            &c,
            2.5,
            DVec3::new(0.3, -1.1, 2.0),
            DVec3::new(5.0, -3.0, 1.0),
        )
        .expect("valid");
        assert!((out.volume() / (2.5f64.powi(3) * v0) - 1.0).abs() < 1e-12);
        assert_eq!(out.triangles, c.triangles);
    }

    #[test]
    fn transform_rejects_bad_placement() {
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    transform(&cube(), s, DVec3::ZERO, DVec3::ZERO),
                    Err(MeshError::InvalidGeometry(_))
                ),
                "scale {s}"
            );
        }
        assert!(transform(&cube(), 1.0, DVec3::new(f64::NAN, 0.0, 0.0), DVec3::ZERO).is_err());
        assert!(transform(&cube(), 1.0, DVec3::ZERO, DVec3::splat(f64::INFINITY)).is_err());
        // Overflow to infinity is caught by the mesh validation.
        assert!(matches!(
            transform(&cube(), 1.7e308, DVec3::ZERO, DVec3::splat(1e308)),
            Err(MeshError::NonFiniteVertex { .. })
        ));
    }

    #[test]
    fn load_shape_reads_and_places() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("open.txt");
        let text = plain(&cube());
        // Drop the last triangle: the warning must survive the placement.
        let text = text.replace("TRIANGLES 12", "TRIANGLES 11");
        let text = first_lines(&text, text.lines().count() - 1);
        std::fs::write(&path, text).expect("write");
        let got = load_shape(&path, 3.0, DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0)).expect("load");
        assert_eq!(
            got.mesh.bounds(),
            (DVec3::new(1.0, 2.0, 3.0), DVec3::new(4.0, 5.0, 6.0))
        );
        assert_eq!(got.warnings.len(), 1);
        let (e, s) = err_text(load_shape(&path, -1.0, DVec3::ZERO, DVec3::ZERO));
        assert!(matches!(e, MeshIoError::Mesh { .. }));
        assert!(
            s.contains(
                "open.txt: invalid structure geometry: mesh scale -1 must be finite and > 0"
            ),
            "{s}"
        );
    }

    // ----- ASCII STL errors (tetra: facet k has "facet normal" on line 2 + 7k, its vertices
    // on lines 4..6 + 7k, endloop 7 + 7k, endfacet 8 + 7k; endsolid on line 30) -----

    #[test]
    fn ascii_stl_misspelt_keyword_names_the_line() {
        let text = with_line(&ascii(&tetra()), 5, "      vertx 1 0 0");
        let (e, s) = err_text(parse_stl(text.as_bytes(), "tower.stl"));
        assert!(matches!(
            e,
            MeshIoError::Syntax {
                at: At::Line(5),
                ..
            }
        ));
        assert_eq!(s, "tower.stl:5: expected \"vertex\", found \"vertx\"");
        let text = with_line(&ascii(&tetra()), 9, "  fact normal 0 0 0");
        let (_, s) = err_text(parse_stl(text.as_bytes(), "tower.stl"));
        assert_eq!(
            s,
            "tower.stl:9: expected \"facet\" or \"endsolid\", found \"fact\""
        );
    }

    #[test]
    fn ascii_stl_truncations_name_what_is_missing() {
        let text = ascii(&tetra());
        let (e, s) = err_text(parse_stl(first_lines(&text, 6).as_bytes(), "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::Truncated {
                at: At::Line(6),
                ..
            }
        ));
        assert_eq!(s, "t.stl:6: truncated: missing \"endloop\" (the file ends inside the facet starting on line 2)");
        let (_, s) = err_text(parse_stl(first_lines(&text, 14).as_bytes(), "t.stl"));
        assert_eq!(s, "t.stl:14: truncated: missing \"endfacet\" (the file ends inside the facet starting on line 9)");
        let (_, s) = err_text(parse_stl(first_lines(&text, 29).as_bytes(), "t.stl"));
        assert_eq!(
            s,
            "t.stl:29: truncated: missing \"endsolid\" (the solid starts on line 1)"
        );
        let (_, s) = err_text(parse_stl(first_lines(&text, 3).as_bytes(), "t.stl"));
        assert_eq!(s, "t.stl:3: truncated: missing \"vertex\" (the file ends inside the facet starting on line 2)");
    }

    #[test]
    fn ascii_stl_bad_and_non_finite_numbers_name_the_line() {
        let text = with_line(&ascii(&tetra()), 12, "      vertex 1.0.0 0 0");
        let (e, s) = err_text(parse_stl(text.as_bytes(), "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::BadNumber {
                at: At::Line(12),
                ..
            }
        ));
        assert_eq!(s, "t.stl:12: vertex coordinate \"1.0.0\" is not a number");
        let text = with_line(&ascii(&tetra()), 13, "      vertex 0 NaN 0");
        let (e, s) = err_text(parse_stl(text.as_bytes(), "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::NonFinite {
                at: At::Line(13),
                ..
            }
        ));
        assert_eq!(s, "t.stl:13: vertex coordinate NaN is not finite");
        let text = with_line(&ascii(&tetra()), 20, "      vertex 0 0 -inf");
        let (_, s) = err_text(parse_stl(text.as_bytes(), "t.stl"));
        assert_eq!(s, "t.stl:20: vertex coordinate -inf is not finite");
        let text = with_line(&ascii(&tetra()), 2, "  facet normal 0 x 0");
        let (_, s) = err_text(parse_stl(text.as_bytes(), "t.stl"));
        assert_eq!(s, "t.stl:2: facet normal component \"x\" is not a number");
    }

    #[test]
    fn ascii_stl_degenerate_facet_names_its_line() {
        // Third facet's last corner moved onto its first.
        let text = ascii(&tetra());
        let first = text.lines().nth(18).expect("line 19").to_string();
        let text = with_line(&text, 20, &first);
        let (e, s) = err_text(parse_stl(text.as_bytes(), "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::Degenerate {
                at: At::Line(16),
                ..
            }
        ));
        assert_eq!(
            s,
            "t.stl:16: the facet is degenerate (zero area: repeated or collinear nodes)"
        );
    }

    #[test]
    fn empty_meshes_are_errors() {
        let (e, s) = err_text(parse_stl(b"solid nothing\nendsolid nothing\n", "e.stl"));
        assert!(matches!(e, MeshIoError::Empty { .. }));
        assert_eq!(s, "e.stl: the mesh has no triangles");
        let mut b = vec![0u8; 84];
        b[..5].copy_from_slice(b"hello");
        assert!(matches!(
            parse_stl(&b, "e.stl"),
            Err(MeshIoError::Empty { .. })
        ));
        assert!(matches!(
            parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "e.obj"),
            Err(MeshIoError::Empty { .. })
        ));
        let (_, s) = err_text(parse_plain("NODES 1\n1 0 0 0\nTRIANGLES 0\n", "e.txt"));
        assert_eq!(s, "e.txt: the mesh has no triangles");
    }

    #[test]
    fn ascii_stl_with_several_solids_and_upper_case() {
        let text = ascii(&tetra()).to_uppercase() + &ascii(&tetra());
        let shifted = transform(&tetra(), 1.0, DVec3::ZERO, DVec3::X * 5.0).expect("valid");
        let text = text + &ascii(&shifted);
        let read = parse_stl(text.as_bytes(), "s.stl").expect("read");
        // The repeated solid merges with the first (same coordinates): 8 vertices, 12 facets.
        assert_eq!(read.mesh.vertices.len(), 8);
        assert_eq!(read.mesh.triangles.len(), 12);
    }

    // ----- binary STL errors name the triangle -----

    #[test]
    fn binary_stl_truncated_names_the_triangle() {
        let b = binary(&tetra(), b"t");
        let (e, s) = err_text(parse_stl(&b[..84 + 50 * 2 + 10], "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::Truncated {
                at: At::Triangle(3),
                ..
            }
        ));
        assert_eq!(s, "t.stl: triangle 3: truncated: the file ends in triangle 3 of 4: a binary STL of 4 triangles needs 84 + 50·4 = 284 bytes, the file has 194");
        let (e, s) = err_text(parse_stl(&b[..50], "t.stl"));
        assert!(matches!(e, MeshIoError::Truncated { at: At::File, .. }));
        assert_eq!(s, "t.stl: truncated: a binary STL needs an 84-byte header, the file has 50 bytes (an ASCII STL must start with \"solid\")");
        // A count far beyond the file is caught before anything is allocated.
        let mut huge = b.clone();
        huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let (_, s) = err_text(parse_stl(&huge, "t.stl"));
        assert!(
            s.starts_with(
                "t.stl: triangle 5: truncated: the file ends in triangle 5 of 4294967295"
            ),
            "{s}"
        );
    }

    #[test]
    fn binary_stl_non_finite_and_degenerate_name_the_triangle() {
        let mut b = binary(&tetra(), b"t");
        // Triangle 2 (from 1), second corner's y: 84 + 50 + 12 (normal) + 12 + 4.
        b[84 + 50 + 28..84 + 50 + 32].copy_from_slice(&f32::NAN.to_le_bytes());
        let (e, s) = err_text(parse_stl(&b, "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::NonFinite {
                at: At::Triangle(2),
                ..
            }
        ));
        assert_eq!(s, "t.stl: triangle 2: vertex coordinate NaN is not finite");
        let mut b = binary(&tetra(), b"t");
        // Triangle 3: third corner := first corner.
        let base = 84 + 100 + 12;
        let first: Vec<u8> = b[base..base + 12].to_vec();
        b[base + 24..base + 36].copy_from_slice(&first);
        let (e, s) = err_text(parse_stl(&b, "t.stl"));
        assert!(matches!(
            e,
            MeshIoError::Degenerate {
                at: At::Triangle(3),
                ..
            }
        ));
        assert_eq!(
            s,
            "t.stl: triangle 3: the facet is degenerate (zero area: repeated or collinear nodes)"
        );
    }

    // ----- OBJ errors -----

    const TRI_OBJ: &str =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    #[test]
    fn obj_errors_name_the_line() {
        let bad = with_line(TRI_OBJ, 3, "v 0 1,0 0");
        let (e, s) = err_text(parse_obj(&bad, "m.obj"));
        assert!(matches!(
            e,
            MeshIoError::BadNumber {
                at: At::Line(3),
                ..
            }
        ));
        assert_eq!(s, "m.obj:3: coordinate \"1,0\" is not a number");
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 2, "v inf 0 0"), "m.obj"));
        assert_eq!(s, "m.obj:2: coordinate inf is not finite");
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 4, "v 0 0"), "m.obj"));
        assert_eq!(
            s,
            "m.obj:4: a vertex needs 3 coordinates \"v x y z\", found 2"
        );
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 6, "f 1 2"), "m.obj"));
        assert_eq!(s, "m.obj:6: a face needs at least 3 vertices, found 2");
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 6, "f 1 2 x/1"), "m.obj"));
        assert_eq!(
            s,
            "m.obj:6: face vertex index \"x/1\" is not an integer (v, v/vt, v//vn or v/vt/vn)"
        );
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 7, "fo 1 2 3"), "m.obj"));
        assert!(s.starts_with("m.obj:7: unknown statement \"fo\""), "{s}");
    }

    #[test]
    fn obj_missing_vertex_names_the_index_and_line() {
        let (e, s) = err_text(parse_obj(&with_line(TRI_OBJ, 7, "f 1 9 3"), "m.obj"));
        assert!(matches!(
            e,
            MeshIoError::MissingNode {
                line: 7,
                node: 9,
                ..
            }
        ));
        assert_eq!(
            s,
            "m.obj:7: face refers to vertex 9, but the file defines only 4 vertices"
        );
        let (e, s) = err_text(parse_obj(&with_line(TRI_OBJ, 8, "f 2 -5 4"), "m.obj"));
        assert!(matches!(
            e,
            MeshIoError::MissingNode {
                line: 8,
                node: -5,
                ..
            }
        ));
        assert_eq!(
            s,
            "m.obj:8: face refers to vertex -5, but only 4 vertices are defined before it"
        );
        let (_, s) = err_text(parse_obj(&with_line(TRI_OBJ, 5, "f 0 1 2"), "m.obj"));
        assert_eq!(
            s,
            "m.obj:5: face refers to vertex 0, but OBJ vertex indices count from 1"
        );
    }

    #[test]
    fn obj_degenerate_face_names_its_line() {
        let (e, s) = err_text(parse_obj(&with_line(TRI_OBJ, 6, "f 1 2 2"), "m.obj"));
        assert!(matches!(
            e,
            MeshIoError::Degenerate {
                at: At::Line(6),
                ..
            }
        ));
        assert_eq!(
            s,
            "m.obj:6: the face is degenerate (zero area: repeated or collinear nodes)"
        );
    }

    #[test]
    fn obj_lines_and_points_are_ignored_with_a_warning() {
        let read = parse_obj(&(TRI_OBJ.to_string() + "l 1 2\np 3\n"), "m.obj").expect("read");
        assert_eq!(read.mesh, tetra());
        assert_eq!(
            read.warnings,
            ["m.obj: 2 line or point statements (l, p) carry no surface and were ignored"]
        );
    }

    // ----- plain-text errors (cube: NODES on line 2, nodes on 3..10, TRIANGLES on 11,
    // triangles on 12..23) -----

    #[test]
    fn plain_truncated_counts_name_the_line() {
        let text = plain(&cube()).replace("NODES 8", "NODES 9");
        let (e, s) = err_text(parse_plain(&text, "c.txt"));
        assert!(matches!(
            e,
            MeshIoError::Truncated {
                at: At::Line(11),
                ..
            }
        ));
        assert_eq!(s, "c.txt:11: truncated: NODES on line 2 declares 9 nodes, but only 8 node lines come before TRIANGLES");
        let text = plain(&cube()).replace("TRIANGLES 12", "TRIANGLES 13");
        let (_, s) = err_text(parse_plain(&text, "c.txt"));
        assert_eq!(s, "c.txt:23: truncated: TRIANGLES on line 11 declares 13 triangles, but the file ends after 12");
        let (_, s) = err_text(parse_plain(&first_lines(&plain(&cube()), 6), "c.txt"));
        assert_eq!(
            s,
            "c.txt:6: truncated: NODES on line 2 declares 8 nodes, but the file ends after 4"
        );
        let (_, s) = err_text(parse_plain(&first_lines(&plain(&cube()), 10), "c.txt"));
        assert_eq!(
            s,
            "c.txt:10: truncated: missing \"TRIANGLES count\" after the 8 nodes declared on line 2"
        );
    }

    #[test]
    fn plain_structure_errors_name_the_line() {
        let (_, s) = err_text(parse_plain("# nothing\nsolid x\n", "c.txt"));
        assert_eq!(s, "c.txt:2: expected \"NODES count\", found \"solid x\"");
        let text = plain(&cube()).replace("NODES 8", "NODES 7");
        let (_, s) = err_text(parse_plain(&text, "c.txt"));
        assert_eq!(s, "c.txt:10: expected \"TRIANGLES count\" after the 7 nodes declared on line 2, found \"951 1e0 1e0 1e0\"");
        let (_, s) = err_text(parse_plain(&(plain(&cube()) + "13 1 2 3\n"), "c.txt"));
        assert_eq!(
            s,
            "c.txt:24: unexpected \"13 1 2 3\" after the 12 triangles declared on line 11"
        );
        let (_, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 4, "993 1 0"),
            "c.txt",
        ));
        assert_eq!(
            s,
            "c.txt:4: a node line needs 4 fields \"id x y z\", found 3"
        );
        let (_, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 5, "1000 0 1 0"),
            "c.txt",
        ));
        assert_eq!(s, "c.txt:5: node 1000 is defined twice (first on line 3)");
        let (_, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 13, "1 1000 986 979"),
            "c.txt",
        ));
        assert_eq!(
            s,
            "c.txt:13: triangle 1 is defined twice (first on line 12)"
        );
        let (_, s) = err_text(parse_plain(
            &plain(&cube()).replace("NODES 8", "NODES -8"),
            "c.txt",
        ));
        assert_eq!(s, "c.txt:2: count \"-8\" is not a non-negative integer");
    }

    #[test]
    fn plain_bad_numbers_name_the_line() {
        let (e, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 5, "986 0 x1 0"),
            "c.txt",
        ));
        assert!(matches!(
            e,
            MeshIoError::BadNumber {
                at: At::Line(5),
                ..
            }
        ));
        assert_eq!(s, "c.txt:5: coordinate \"x1\" is not a number");
        let (e, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 6, "979 1 1 inf"),
            "c.txt",
        ));
        assert!(matches!(
            e,
            MeshIoError::NonFinite {
                at: At::Line(6),
                ..
            }
        ));
        assert_eq!(s, "c.txt:6: coordinate inf is not finite");
        let (_, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 7, "9.5 0 0 1"),
            "c.txt",
        ));
        assert_eq!(s, "c.txt:7: node id \"9.5\" is not an integer");
    }

    #[test]
    fn plain_missing_node_names_the_id_and_line() {
        let (e, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 14, "3 972 55 951"),
            "c.txt",
        ));
        assert!(matches!(
            e,
            MeshIoError::MissingNode {
                line: 14,
                node: 55,
                ..
            }
        ));
        assert_eq!(
            s,
            "c.txt:14: triangle 3 refers to node 55, which is not in the NODES list"
        );
    }

    #[test]
    fn plain_degenerate_triangle_names_its_line_and_id() {
        let (e, s) = err_text(parse_plain(
            &with_line(&plain(&cube()), 15, "4 972 951 972"),
            "c.txt",
        ));
        assert!(matches!(
            e,
            MeshIoError::Degenerate {
                at: At::Line(15),
                ..
            }
        ));
        assert_eq!(
            s,
            "c.txt:15: triangle 4 is degenerate (zero area: repeated or collinear nodes)"
        );
    }

    // ----- warnings -----

    #[test]
    fn open_mesh_warns_with_the_boundary_edge_count() {
        let mut t = CUBE_T.to_vec();
        t.pop();
        let open = TriMesh::new(cube().vertices, t).expect("valid");
        let read = parse_stl(ascii(&open).as_bytes(), "open.stl").expect("read");
        assert_eq!(read.warnings.len(), 1, "{:?}", read.warnings);
        assert!(
            read.warnings[0].starts_with("open.stl: the mesh is open: 3 boundary edges"),
            "{}",
            read.warnings[0]
        );
    }

    #[test]
    fn inconsistent_and_inward_orientation_warn() {
        let mut t = CUBE_T.to_vec();
        t[4] = [t[4][0], t[4][2], t[4][1]];
        let text = plain(&TriMesh::new(cube().vertices, t).expect("valid"));
        let read = parse_plain(&text, "c.txt").expect("read");
        assert_eq!(read.warnings.len(), 1, "{:?}", read.warnings);
        assert!(
            read.warnings[0].starts_with("c.txt: inconsistent orientation: 3 edges"),
            "{}",
            read.warnings[0]
        );

        let t: Vec<[u32; 3]> = CUBE_T.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let text = plain(&TriMesh::new(cube().vertices, t).expect("valid"));
        let read = parse_plain(&text, "c.txt").expect("read");
        // Consistently inside-out and closed: turned outward, with a note, not a warning.
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
        assert_eq!(read.notes, ["c.txt: the normals pointed inward over the whole closed surface (enclosed volume -1.000000e0 m³ < 0): every triangle was flipped so that they point out of the structure"]);
        assert!((read.mesh.volume() - 1.0).abs() < 1e-12);
        assert!(read.mesh.is_consistently_oriented());
    }

    #[test]
    fn stl_normals_against_the_winding_are_counted_not_fatal() {
        let text = ascii(&tetra());
        let text = with_line(&text, 2, "facet normal 0 0 1"); // true normal is −z
        let text = with_line(&text, 9, "facet normal 0 1e0 0"); // true normal is −y
        let text = with_line(&text, 16, "facet normal 0 0 0"); // "not given": no complaint
        let read = parse_stl(text.as_bytes(), "n.stl").expect("read");
        assert_eq!(
            read.mesh,
            parse_stl(ascii(&tetra()).as_bytes(), "n.stl")
                .expect("read")
                .mesh
        );
        assert_eq!(read.warnings, ["n.stl: 2 of 4 facet normals disagree with the vertex winding; the winding (counter-clockwise seen from outside) is used and the stored normals are ignored"]);
    }

    #[test]
    fn unused_nodes_are_dropped_with_a_warning() {
        let text = TRI_OBJ.replace("v 0 0 1\n", "v 0 0 1\nv 9 9 9\n");
        let read = parse_obj(&text, "u.obj").expect("read");
        assert_eq!(read.mesh, tetra());
        assert_eq!(
            read.warnings,
            ["u.obj: 1 nodes are used by no triangle and were dropped"]
        );
    }

    #[test]
    fn stl_merges_signed_zeros() {
        let text = ascii(&tetra());
        let text = with_line(&text, 4, "vertex -0e0 0e0 -0e0");
        let read = parse_stl(text.as_bytes(), "z.stl").expect("read");
        assert_eq!(read.mesh.vertices.len(), 4);
        assert!(read.warnings.is_empty(), "{:?}", read.warnings);
    }

    // ----- fuzz: nothing a file holds makes an importer panic -----

    fn all_parsers(bytes: &[u8]) {
        let _ = parse_stl(bytes, "f.stl");
        let text = String::from_utf8_lossy(bytes);
        let _ = parse_obj(&text, "f.obj");
        let _ = parse_plain(&text, "f.txt");
    }

    fn valid_files() -> Vec<Vec<u8>> {
        vec![
            ascii(&tetra()).into_bytes(),
            binary(&tetra(), b"solid header"),
            TRI_OBJ.as_bytes().to_vec(),
            plain(&cube()).into_bytes(),
        ]
    }

    const VOCAB: [&str; 24] = [
        "solid",
        "facet",
        "normal",
        "outer",
        "loop",
        "vertex",
        "endloop",
        "endfacet",
        "endsolid",
        "NODES",
        "TRIANGLES",
        "v",
        "f",
        "1",
        "2",
        "0",
        "-1",
        "3/1/2",
        "1//1",
        "nan",
        "1e999",
        "\n",
        "#",
        "-9223372036854775808",
    ];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            all_parsers(&bytes);
        }

        #[test]
        fn random_keyword_soup_never_panics(words in proptest::collection::vec(0..VOCAB.len(), 0..200)) {
            let text: Vec<&str> = words.iter().map(|&i| VOCAB[i]).collect();
            all_parsers(text.join(" ").as_bytes());
            all_parsers(("solid x\n".to_string() + &text.join(" ")).as_bytes());
            all_parsers(("NODES 3\n".to_string() + &text.join(" ")).as_bytes());
        }

        #[test]
        fn truncated_and_mutated_files_never_panic(which in 0..4usize, cut in any::<prop::sample::Index>(), pos in any::<prop::sample::Index>(), byte in any::<u8>()) {
            let file = &valid_files()[which];
            all_parsers(&file[..cut.index(file.len() + 1)]);
            let mut m = file.clone();
            m[pos.index(file.len())] = byte;
            all_parsers(&m);
        }

        #[test]
        fn binary_counts_never_panic(count in any::<u32>(), len in 84usize..400, fill in any::<u8>()) {
            let mut b = vec![fill; len];
            b[80..84].copy_from_slice(&count.to_le_bytes());
            let _ = parse_stl(&b, "f.stl");
        }
    }
}
