// Rule pinned: no bytes make a mesh reader (binary or ASCII STL, OBJ, the plain format)
// panic: random and mutated files (up to a few KiB) end in a valid mesh — finite nodes,
// triangles that index them, a warning list — or an error naming the file. The case count
// is small by default; PROPTEST_CASES raises it for a campaign (run in release mode).

use super::mesh_io::{parse_obj, parse_plain, parse_stl, transform, Imported, MeshIoError};
use glam::DVec3;
use proptest::prelude::*;

/// Cases per property unless PROPTEST_CASES says otherwise.
const DEFAULT_CASES: u32 = 48;
/// Largest fuzz input [bytes]: big enough for every construct, small enough to stay fast.
const MAX_BYTES: usize = 4096;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    ProptestConfig {
        cases,
        // A failure is a panic: shrinking it to a small input is what makes it readable.
        max_shrink_iters: 2048,
        // The failing input is printed; a regressions file beside the sources is not kept.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const STL_ASCII: &str = "solid t\n\
facet normal 0 0 -1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n endloop\nendfacet\n\
facet normal 0 -1 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n endloop\nendfacet\n\
facet normal -1 0 0\n outer loop\n  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n endloop\nendfacet\n\
facet normal 0.577 0.577 0.577\n outer loop\n  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n endloop\nendfacet\n\
endsolid t\n";

const OBJ: &str = "# tetra\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\n\
o t\ng g\ns off\nf 1 3 2\nf 1/1 2/1 4/1\nf 1//1 4//1 3//1\nf -3 -2 -1\nl 1 2\n";

const PLAIN: &str = "# tetra\nNODES 4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n\
TRIANGLES 4\n1 1 3 2\n2 1 2 4\n3 1 4 3\n4 2 3 4 # last\n";

/// The tetrahedron of the text samples as binary STL (80-byte header, count, 50 bytes each).
fn stl_binary() -> Vec<u8> {
    let tris: [[[f32; 3]; 3]; 4] = [
        [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]],
        [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        [[0., 0., 0.], [0., 0., 1.], [0., 1., 0.]],
        [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
    ];
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// Tokens that stress number and index parsing when spliced into a file.
const TOKENS: [&str; 16] = [
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-0",
    "0",
    "4294967295",
    "4294967296",
    "-9223372036854775808",
    "99999999999999999999",
    "1.5",
    "-1",
    "facet",
    "endloop",
    "\n",
    "NODES 99999999",
];

/// One edit of a file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Overwrite the byte at (index mod len).
    Set(usize, u8),
    /// Remove up to `n` bytes from (index mod len).
    Delete(usize, usize),
    /// Insert a stress token at (index mod len).
    Token(usize, usize),
    /// Cut the file at (index mod len).
    Truncate(usize),
    /// Repeat a slice of up to `n` bytes from (index mod len) in place.
    Duplicate(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(i, t)| Mutation::Token(i, t)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 1usize..256).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
    ]
}

fn mutate(mut b: Vec<u8>, edits: &[Mutation]) -> Vec<u8> {
    for m in edits {
        let len = b.len().max(1);
        match *m {
            Mutation::Set(i, v) => {
                if let Some(x) = b.get_mut(i % len) {
                    *x = v;
                }
            }
            Mutation::Delete(i, n) => {
                let at = (i % len).min(b.len());
                let end = (at + n).min(b.len());
                b.drain(at..end);
            }
            Mutation::Token(i, t) => {
                let at = (i % len).min(b.len());
                let tok = TOKENS[t].as_bytes();
                b.splice(at..at, tok.iter().copied());
            }
            Mutation::Truncate(i) => b.truncate(i % len),
            Mutation::Duplicate(i, n) => {
                let at = (i % len).min(b.len());
                let end = (at + n).min(b.len());
                let slice: Vec<u8> = b[at..end].to_vec();
                b.splice(at..at, slice);
            }
        }
        b.truncate(MAX_BYTES);
    }
    b
}

/// What the readers gave over a campaign: meshes read, errors returned.
#[derive(Default)]
struct Tally {
    meshes: std::cell::Cell<usize>,
    errors: std::cell::Cell<usize>,
}

/// What one parse gave: a valid mesh, or an error naming the file.
fn check(
    result: Result<Imported, MeshIoError>,
    name: &str,
    tally: &Tally,
) -> Result<(), TestCaseError> {
    match result {
        Ok(imp) => {
            tally.meshes.set(tally.meshes.get() + 1);
            let m = &imp.mesh;
            prop_assert!(!m.triangles.is_empty());
            prop_assert!(m.vertices.iter().all(|v| v.is_finite()));
            let n = m.vertices.len() as u32;
            prop_assert!(m.triangles.iter().flatten().all(|&v| v < n));
            prop_assert!(m.normals.iter().all(|v| v.is_finite()));
            // Placement of whatever was read must not panic either.
            let _ = transform(m, 3.0, DVec3::new(0.1, 0.2, 0.3), DVec3::splat(1e3));
            let _ = m.volume();
            let _ = m.is_consistently_oriented();
        }
        Err(e) => {
            tally.errors.set(tally.errors.get() + 1);
            let text = e.to_string();
            prop_assert!(text.starts_with(name), "{text}");
        }
    }
    Ok(())
}

/// Runs every reader on `bytes`: STL (which sniffs ASCII or binary), OBJ and plain text.
fn all_readers(bytes: &[u8], tally: &Tally) -> Result<(), TestCaseError> {
    check(parse_stl(bytes, "f.stl"), "f.stl", tally)?;
    let text = String::from_utf8_lossy(bytes);
    check(parse_obj(&text, "f.obj"), "f.obj", tally)?;
    check(parse_plain(&text, "f.txt"), "f.txt", tally)?;
    Ok(())
}

/// Runs `cases` of `strategy` through every reader (after `prepare`) and reports the
/// outcomes on stderr (shown with `--nocapture`); a panic or a broken mesh fails the test
/// with the shrunk input.
fn campaign<S: Strategy>(name: &str, strategy: S, prepare: impl Fn(S::Value) -> Vec<u8>) {
    let config = config();
    let cases = config.cases;
    let mut runner = proptest::test_runner::TestRunner::new(config);
    let tally = Tally::default();
    let result = runner.run(&strategy, |v| all_readers(&prepare(v), &tally));
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    eprintln!(
        "mesh fuzz {name}: {cases} cases, {} reads: {} meshes, {} errors, no panic",
        3 * cases,
        tally.meshes.get(),
        tally.errors.get()
    );
}

/// Every sample parses before mutation: the mutations start from valid files.
#[test]
fn samples_are_valid_meshes() {
    for (bytes, name) in [
        (STL_ASCII.as_bytes().to_vec(), "stl"),
        (stl_binary(), "binary stl"),
    ] {
        let m = parse_stl(&bytes, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.mesh.triangles.len(), 4, "{name}");
    }
    let m = parse_obj(OBJ, "obj").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.mesh.triangles.len(), 4);
    let m = parse_plain(PLAIN, "plain").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.mesh.triangles.len(), 4);
}

#[test]
fn a_binary_header_claiming_four_billion_triangles_is_truncated_not_allocated() {
    let mut b = stl_binary();
    b[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = parse_stl(&b, "big.stl").expect_err("truncated");
    assert!(e.to_string().contains("truncated"), "{e}");
}

#[test]
fn random_bytes_never_panic() {
    campaign(
        "random bytes",
        proptest::collection::vec(any::<u8>(), 0..MAX_BYTES),
        |b| b,
    );
}

#[test]
fn mutated_ascii_stl_never_panics() {
    campaign(
        "mutated ASCII STL",
        proptest::collection::vec(mutation(), 1..5),
        |e| mutate(STL_ASCII.as_bytes().to_vec(), &e),
    );
}

#[test]
fn mutated_binary_stl_never_panics() {
    campaign(
        "mutated binary STL",
        proptest::collection::vec(mutation(), 1..5),
        |e| mutate(stl_binary(), &e),
    );
}

#[test]
fn mutated_obj_never_panics() {
    campaign(
        "mutated OBJ",
        proptest::collection::vec(mutation(), 1..5),
        |e| mutate(OBJ.as_bytes().to_vec(), &e),
    );
}

#[test]
fn mutated_plain_never_panics() {
    campaign(
        "mutated plain text",
        proptest::collection::vec(mutation(), 1..5),
        |e| mutate(PLAIN.as_bytes().to_vec(), &e),
    );
}
