//! ParaView files: VTK XML PolyData (`.vtp`) per frame and a `.pvd` time collection.
//!
//! Written by hand (vtkio cannot write raw appended data or `.pvd` files). Layout of a `.vtp`:
//!
//! ```text
//! <?xml version="1.0"?>
//! <VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
//!   <PolyData>
//!     <FieldData> TimeValue </FieldData>
//!     <Piece NumberOfPoints=… NumberOfVerts=… NumberOfPolys=…>
//!       <PointData> id, velocity, … </PointData>   (particles only)
//!       <Points> Points </Points>
//!       <Verts> or <Polys> connectivity, offsets </…>
//!     </Piece>
//!   </PolyData>
//!   <AppendedData encoding="raw">
//!    _[u64 byte count][bytes][u64 byte count][bytes]…
//!   </AppendedData>
//! </VTKFile>
//! ```
//!
//! Every `DataArray` has `format="appended"` and an `offset` counted from the byte after `_`
//! to its block's UInt64 byte count. Numbers are little-endian; reals are Float64, so the
//! positions ParaView shows are the engine's bits. Cell `offsets` are VTK XML's end offsets
//! (3, 6, 9, … for triangles), connectivity and offsets are Int64.

use std::io::{self, Write};
use std::path::Path;

use glam::DVec3;

use super::atomic::write_atomic_with;
use super::number::format_f64;

/// One frame of particle state, borrowed from the engine's columns (all slices one entry per
/// particle, in the same order).
#[derive(Debug, Clone, Copy)]
pub struct ParticleFrame<'a> {
    /// Simulation time of the frame [s].
    pub time: f64,
    /// Stable particle ids.
    pub ids: &'a [u32],
    /// Particle centres [m].
    pub positions: &'a [DVec3],
    /// Particle velocities [m/s].
    pub velocities: &'a [DVec3],
    /// Particle angular velocities [rad/s].
    pub angular_velocities: &'a [DVec3],
    /// Particle diameters [m].
    pub diameters: &'a [f64],
    /// Number of broken bonds of each particle [-].
    pub broken_bonds: &'a [u32],
    /// A per-particle quantity chosen for colouring (e.g. broken-bond damage) [as chosen].
    pub custom: &'a [f64],
}

impl ParticleFrame<'_> {
    /// Number of particles in the frame.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the frame holds no particles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Checks that every column has one entry per particle (`InvalidInput` otherwise).
    pub fn check(&self) -> io::Result<()> {
        let n = self.ids.len();
        let lens = [
            ("positions", self.positions.len()),
            ("velocities", self.velocities.len()),
            ("angular_velocities", self.angular_velocities.len()),
            ("diameters", self.diameters.len()),
            ("broken_bonds", self.broken_bonds.len()),
            ("custom", self.custom.len()),
        ];
        match lens.iter().find(|(_, l)| *l != n) {
            Some((name, l)) => Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("particle frame: {name} has {l} entries, ids has {n}"),
            )),
            None => Ok(()),
        }
    }
}

/// The content of one appended block.
enum Block<'a> {
    /// A single Float64 (the frame time).
    Scalar(f64),
    U32(&'a [u32]),
    F64(&'a [f64]),
    Vec3(&'a [DVec3]),
    /// `start, start + step, …` (`count` values) as Int64: vertex connectivity and offsets.
    Iota {
        start: i64,
        step: i64,
        count: usize,
    },
    /// Triangle node indices flattened, as Int64.
    Triangles(&'a [[u32; 3]]),
}

impl Block<'_> {
    fn byte_len(&self) -> u64 {
        let bytes = match self {
            Block::Scalar(_) => 8,
            Block::U32(v) => 4 * v.len(),
            Block::F64(v) => 8 * v.len(),
            Block::Vec3(v) => 24 * v.len(),
            Block::Iota { count, .. } => 8 * count,
            Block::Triangles(t) => 24 * t.len(),
        };
        bytes as u64
    }

    fn write(&self, w: &mut dyn Write) -> io::Result<()> {
        w.write_all(&self.byte_len().to_le_bytes())?;
        match self {
            Block::Scalar(x) => w.write_all(&x.to_le_bytes()),
            Block::U32(v) => write_le(w, v.iter().map(|x| x.to_le_bytes())),
            Block::F64(v) => write_le(w, v.iter().map(|x| x.to_le_bytes())),
            Block::Vec3(v) => {
                write_le(w, v.iter().flat_map(|p| p.to_array()).map(f64::to_le_bytes))
            }
            Block::Iota { start, step, count } => write_le(
                w,
                (0..*count as i64).map(|i| (start + i * step).to_le_bytes()),
            ),
            Block::Triangles(t) => {
                write_le(w, t.iter().flatten().map(|&i| i64::from(i).to_le_bytes()))
            }
        }
    }
}

/// Writes fixed-size little-endian items through a local chunk, so a 10⁶-particle frame
/// costs a few hundred writer calls rather than millions of dynamically dispatched ones.
fn write_le<const K: usize>(
    w: &mut dyn Write,
    items: impl Iterator<Item = [u8; K]>,
) -> io::Result<()> {
    const CHUNK: usize = 1 << 16;
    let mut buf = Vec::with_capacity(CHUNK);
    for item in items {
        buf.extend_from_slice(&item);
        if buf.len() + K > CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

/// Collects the XML header and the appended blocks it points to, keeping offsets in step.
struct VtpBuilder<'a> {
    xml: String,
    blocks: Vec<Block<'a>>,
    next_offset: u64,
}

impl<'a> VtpBuilder<'a> {
    /// Starts the file: VTKFile, PolyData, the time as field data, and the Piece element.
    fn new(time: f64, points: usize, verts: usize, polys: usize) -> Self {
        let mut b = Self {
            xml: String::with_capacity(2048),
            blocks: Vec::new(),
            next_offset: 0,
        };
        b.xml.push_str(concat!(
            "<?xml version=\"1.0\"?>\n",
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
            "  <PolyData>\n",
            "    <FieldData>\n",
        ));
        // TimeValue is the name ParaView reads a single file's time from.
        b.array("Float64", "TimeValue", 1, Some(1), Block::Scalar(time));
        b.xml.push_str("    </FieldData>\n");
        b.xml.push_str(&format!(
            "    <Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"0\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">\n"
        ));
        b
    }

    /// Declares one appended DataArray and queues its block.
    fn array(
        &mut self,
        ty: &str,
        name: &str,
        components: usize,
        tuples: Option<usize>,
        block: Block<'a>,
    ) {
        let tuples = tuples
            .map(|n| format!(" NumberOfTuples=\"{n}\""))
            .unwrap_or_default();
        self.xml.push_str(&format!(
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{components}\"{tuples} \
             format=\"appended\" offset=\"{}\"/>\n",
            self.next_offset
        ));
        self.next_offset += 8 + block.byte_len();
        self.blocks.push(block);
    }

    fn open(&mut self, element: &str) {
        self.xml.push_str(&format!("      <{element}>\n"));
    }

    fn close(&mut self, element: &str) {
        self.xml.push_str(&format!("      </{element}>\n"));
    }

    /// Closes the XML, then writes header and appended data to `path` atomically.
    fn write(mut self, path: &Path) -> io::Result<()> {
        self.xml.push_str(concat!(
            "    </Piece>\n",
            "  </PolyData>\n",
            "  <AppendedData encoding=\"raw\">\n",
            "   _",
        ));
        write_atomic_with(path, |w| {
            w.write_all(self.xml.as_bytes())?;
            for block in &self.blocks {
                block.write(w)?;
            }
            w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
        })
    }
}

/// Writes one particle frame as a `.vtp` file (atomically): the particle centres as points,
/// one vertex cell per point, and the point data arrays `id` (UInt32), `velocity` [m/s],
/// `angular_velocity` [rad/s], `diameter` [m], `broken_bonds` (UInt32) and `custom`.
///
/// Columns of unequal length are refused with `InvalidInput`.
pub fn write_particles_vtp(path: &Path, frame: &ParticleFrame) -> io::Result<()> {
    frame.check()?;
    let n = frame.len();
    let mut b = VtpBuilder::new(frame.time, n, n, 0);
    // Active attributes, so ParaView colours and glyphs sensibly without extra clicks.
    b.xml
        .push_str("      <PointData Scalars=\"diameter\" Vectors=\"velocity\">\n");
    b.array("UInt32", "id", 1, None, Block::U32(frame.ids));
    b.array(
        "Float64",
        "velocity",
        3,
        None,
        Block::Vec3(frame.velocities),
    );
    b.array(
        "Float64",
        "angular_velocity",
        3,
        None,
        Block::Vec3(frame.angular_velocities),
    );
    b.array("Float64", "diameter", 1, None, Block::F64(frame.diameters));
    b.array(
        "UInt32",
        "broken_bonds",
        1,
        None,
        Block::U32(frame.broken_bonds),
    );
    b.array("Float64", "custom", 1, None, Block::F64(frame.custom));
    b.close("PointData");
    b.open("Points");
    b.array("Float64", "Points", 3, None, Block::Vec3(frame.positions));
    b.close("Points");
    b.open("Verts");
    b.array(
        "Int64",
        "connectivity",
        1,
        None,
        Block::Iota {
            start: 0,
            step: 1,
            count: n,
        },
    );
    b.array(
        "Int64",
        "offsets",
        1,
        None,
        Block::Iota {
            start: 1,
            step: 1,
            count: n,
        },
    );
    b.close("Verts");
    b.write(path)
}

/// Writes a structure mesh as a `.vtp` file (atomically): `vertices` [m] as points and each
/// triangle (0-based vertex indices) as a polygon.
///
/// A triangle index outside `vertices` is refused with `InvalidInput`.
pub fn write_mesh_vtp(path: &Path, vertices: &[DVec3], triangles: &[[u32; 3]]) -> io::Result<()> {
    if let Some((t, tri)) = triangles
        .iter()
        .enumerate()
        .find(|(_, tri)| tri.iter().any(|&i| i as usize >= vertices.len()))
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "triangle {t} {tri:?} refers past the {} vertices",
                vertices.len()
            ),
        ));
    }
    let mut b = VtpBuilder::new(0.0, vertices.len(), 0, triangles.len());
    b.open("Points");
    b.array("Float64", "Points", 3, None, Block::Vec3(vertices));
    b.close("Points");
    b.open("Polys");
    b.array(
        "Int64",
        "connectivity",
        1,
        None,
        Block::Triangles(triangles),
    );
    b.array(
        "Int64",
        "offsets",
        1,
        None,
        Block::Iota {
            start: 3,
            step: 3,
            count: triangles.len(),
        },
    );
    b.close("Polys");
    b.write(path)
}

/// A ParaView time series (`.pvd`): a list of (time, file) pairs.
///
/// Rewrite it after every frame ([`write`](PvdCollection::write) is atomic), so an interrupted
/// run's `.pvd` lists only frames whose files are complete.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PvdCollection {
    entries: Vec<(f64, String)>,
}

impl PvdCollection {
    /// An empty collection.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the frame file `file_name` (relative to the `.pvd`'s folder) at `time` [s].
    pub fn push(&mut self, time: f64, file_name: &str) {
        self.entries.push((time, file_name.to_string()));
    }

    /// The (time [s], file name) pairs, in the order pushed.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Writes the collection to `path` atomically.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let mut xml = String::with_capacity(128 + 96 * self.entries.len());
        xml.push_str(concat!(
            "<?xml version=\"1.0\"?>\n",
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n",
            "  <Collection>\n",
        ));
        for (time, file) in &self.entries {
            xml.push_str(&format!(
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                format_f64(*time),
                xml_escape(file)
            ));
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        super::atomic::write_atomic(path, xml.as_bytes())
    }
}

/// Escapes the characters that may not appear raw in an XML attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    // Rule: a .vtp's XML offsets match its appended blocks, and the data decode to the input bits.
    use super::*;
    use std::collections::BTreeMap;
    use std::fs;

    /// One DataArray as declared in the XML header.
    #[derive(Debug)]
    struct Declared {
        ty: String,
        components: usize,
        offset: usize,
    }

    fn attr(tag: &str, name: &str) -> String {
        let key = format!(" {name}=\"");
        let start = tag
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {tag}"))
            + key.len();
        let len = tag[start..].find('"').unwrap();
        tag[start..start + len].to_string()
    }

    /// A minimal reader: checks the appended layout and returns each array's raw bytes by name.
    fn read_vtp(bytes: &[u8]) -> (String, BTreeMap<String, (Declared, Vec<u8>)>) {
        let marker = b"<AppendedData encoding=\"raw\">\n   _";
        let pos = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .expect("appended marker");
        let header = std::str::from_utf8(&bytes[..pos]).unwrap().to_string();
        assert!(
            header.contains("header_type=\"UInt64\"")
                && header.contains("byte_order=\"LittleEndian\"")
        );
        let data = &bytes[pos + marker.len()..];
        let mut declared: Vec<(String, Declared)> = header
            .split("<DataArray")
            .skip(1)
            .map(|t| {
                let tag = &t[..t.find("/>").unwrap()];
                assert_eq!(attr(tag, "format"), "appended");
                let d = Declared {
                    ty: attr(tag, "type"),
                    components: attr(tag, "NumberOfComponents").parse().unwrap(),
                    offset: attr(tag, "offset").parse().unwrap(),
                };
                (attr(tag, "Name"), d)
            })
            .collect();
        declared.sort_by_key(|(_, d)| d.offset);
        let mut expect_offset = 0;
        let mut out = BTreeMap::new();
        for (name, d) in declared {
            assert_eq!(
                d.offset, expect_offset,
                "array {name} does not start where the previous ended"
            );
            let size =
                u64::from_le_bytes(data[d.offset..d.offset + 8].try_into().unwrap()) as usize;
            let body = data[d.offset + 8..d.offset + 8 + size].to_vec();
            expect_offset = d.offset + 8 + size;
            out.insert(name, (d, body));
        }
        assert_eq!(&data[expect_offset..], b"\n  </AppendedData>\n</VTKFile>\n");
        (header, out)
    }

    fn f64s(b: &[u8]) -> Vec<f64> {
        b.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }
    fn i64s(b: &[u8]) -> Vec<i64> {
        b.chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }
    fn u32s(b: &[u8]) -> Vec<u32> {
        b.chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    #[test]
    fn particles_round_trip_bit_for_bit() {
        let positions = [
            DVec3::new(0.1, -2.0 / 3.0, 1e-300),
            DVec3::new(5.0, 6.5, -0.0),
            DVec3::splat(1.0 / 7.0),
        ];
        let velocities = [DVec3::X, DVec3::new(0.0, -1.25, 3.0), DVec3::ZERO];
        let omegas = [DVec3::Z * 2.0, DVec3::ZERO, DVec3::new(1e5, -1e-5, 0.3)];
        let frame = ParticleFrame {
            time: 0.125,
            ids: &[7, 3, 42],
            positions: &positions,
            velocities: &velocities,
            angular_velocities: &omegas,
            diameters: &[0.2, 0.25, 0.3],
            broken_bonds: &[0, 2, 5],
            custom: &[0.0, 0.5, 1.0],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("particles_000001.vtp");
        write_particles_vtp(&path, &frame).unwrap();
        assert!(!dir.path().join("particles_000001.vtp.tmp").exists());
        let (header, arrays) = read_vtp(&fs::read(&path).unwrap());
        assert!(
            header.contains("NumberOfPoints=\"3\" NumberOfVerts=\"3\""),
            "{header}"
        );

        let (d, pts) = &arrays["Points"];
        assert_eq!((d.ty.as_str(), d.components), ("Float64", 3));
        let got: Vec<u64> = f64s(pts).iter().map(|x| x.to_bits()).collect();
        let want: Vec<u64> = positions
            .iter()
            .flat_map(|p| p.to_array())
            .map(f64::to_bits)
            .collect();
        assert_eq!(got, want);

        let vel = f64s(&arrays["velocity"].1);
        assert_eq!(
            vel,
            velocities
                .iter()
                .flat_map(|p| p.to_array())
                .collect::<Vec<_>>()
        );
        let om = f64s(&arrays["angular_velocity"].1);
        assert_eq!(
            om,
            omegas.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()
        );
        assert_eq!(arrays["id"].0.ty, "UInt32");
        assert_eq!(u32s(&arrays["id"].1), [7, 3, 42]);
        assert_eq!(u32s(&arrays["broken_bonds"].1), [0, 2, 5]);
        assert_eq!(f64s(&arrays["diameter"].1), [0.2, 0.25, 0.3]);
        assert_eq!(f64s(&arrays["custom"].1), [0.0, 0.5, 1.0]);
        assert_eq!(f64s(&arrays["TimeValue"].1), [0.125]);
        assert_eq!(i64s(&arrays["connectivity"].1), [0, 1, 2]);
        assert_eq!(i64s(&arrays["offsets"].1), [1, 2, 3]);
    }

    #[test]
    fn large_frame_crosses_write_chunks_intact() {
        // 5000 particles: each Float64 vector block is 120 kB, more than one 64 KiB chunk.
        let n = 5000;
        let positions: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new(i as f64, (i as f64).sqrt(), -1.0 / (1.0 + i as f64)))
            .collect();
        let zeros = vec![DVec3::ZERO; n];
        let ids: Vec<u32> = (0..n as u32).rev().collect();
        let scalars: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let counts = vec![1u32; n];
        let frame = ParticleFrame {
            time: 2.0,
            ids: &ids,
            positions: &positions,
            velocities: &zeros,
            angular_velocities: &positions,
            diameters: &scalars,
            broken_bonds: &counts,
            custom: &scalars,
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.vtp");
        write_particles_vtp(&path, &frame).unwrap();
        let (_, arrays) = read_vtp(&fs::read(&path).unwrap());
        let want: Vec<u64> = positions
            .iter()
            .flat_map(|p| p.to_array())
            .map(f64::to_bits)
            .collect();
        let got: Vec<u64> = f64s(&arrays["Points"].1)
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(got, want);
        assert_eq!(u32s(&arrays["id"].1), ids);
        assert_eq!(i64s(&arrays["offsets"].1).last(), Some(&(n as i64)));
    }

    #[test]
    fn empty_frame_is_valid() {
        let frame = ParticleFrame {
            time: 0.0,
            ids: &[],
            positions: &[],
            velocities: &[],
            angular_velocities: &[],
            diameters: &[],
            broken_bonds: &[],
            custom: &[],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.vtp");
        write_particles_vtp(&path, &frame).unwrap();
        let (_, arrays) = read_vtp(&fs::read(&path).unwrap());
        assert!(arrays["Points"].1.is_empty());
    }

    #[test]
    fn unequal_columns_are_refused() {
        let frame = ParticleFrame {
            time: 0.0,
            ids: &[1, 2],
            positions: &[DVec3::ZERO, DVec3::ONE],
            velocities: &[DVec3::ZERO, DVec3::ONE],
            angular_velocities: &[DVec3::ZERO, DVec3::ONE],
            diameters: &[1.0, 1.0],
            broken_bonds: &[0, 0],
            custom: &[0.0],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtp");
        let err = write_particles_vtp(&path, &frame).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(err.to_string().contains("custom"));
        assert!(!path.exists());
    }

    #[test]
    fn mesh_round_trip() {
        let vertices = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.1)];
        let triangles = [[0, 1, 2], [1, 3, 2]];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("structure.vtp");
        write_mesh_vtp(&path, &vertices, &triangles).unwrap();
        let (header, arrays) = read_vtp(&fs::read(&path).unwrap());
        assert!(
            header.contains("NumberOfPoints=\"4\" NumberOfVerts=\"0\""),
            "{header}"
        );
        assert!(
            header.contains("NumberOfPolys=\"2\"") && header.contains("<Polys>"),
            "{header}"
        );
        assert_eq!(
            f64s(&arrays["Points"].1),
            vertices
                .iter()
                .flat_map(|p| p.to_array())
                .collect::<Vec<_>>()
        );
        assert_eq!(i64s(&arrays["connectivity"].1), [0, 1, 2, 1, 3, 2]);
        assert_eq!(i64s(&arrays["offsets"].1), [3, 6]);

        let err = write_mesh_vtp(&path, &vertices, &[[0, 1, 4]]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    }

    #[test]
    fn pvd_lists_frames_in_order_with_escaped_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("particles.pvd");
        let mut pvd = PvdCollection::new();
        pvd.push(0.0, "particles_000000.vtp");
        pvd.write(&path).unwrap();
        pvd.push(1.5e-7, "a&b\"c.vtp");
        pvd.write(&path).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""));
        let sets: Vec<&str> = text.lines().filter(|l| l.contains("<DataSet")).collect();
        assert_eq!(sets.len(), 2);
        assert!(
            sets[0].contains("timestep=\"0\"") && sets[0].contains("file=\"particles_000000.vtp\"")
        );
        assert!(
            sets[1].contains("timestep=\"1.5e-7\"")
                && sets[1].contains("file=\"a&amp;b&quot;c.vtp\"")
        );
        assert!(text.ends_with("  </Collection>\n</VTKFile>\n"));
        assert_eq!(pvd.entries().len(), 2);
    }
}
