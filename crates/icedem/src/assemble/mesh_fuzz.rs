// Rule pinned: no bytes make a mesh reader (binary or ASCII STL, OBJ, the plain format)
// panic: random and mutated files (up to a few KiB) end in a valid mesh — finite nodes,
// triangles that index them, a warning list — or an error naming the file, of a bounded
// length. The classes that found issue 22 are here too: huge claimed counts allocate
// nothing, a text reader stops at the first line that is not text (binary data, NULs),
// huge single tokens are quoted cut short, and a FIFO or a device is refused unread. The
// case count is small by default; PROPTEST_CASES raises it for a campaign (run in release
// mode).

use super::mesh_io::{
    mesh_size, parse_obj, parse_plain, parse_stl, read_mesh, transform, At, Imported, MeshIoError,
    MAX_LINE_BYTES,
};
use glam::DVec3;
use proptest::prelude::*;

/// Longest error a reader may give [characters]: quoted tokens are cut to a line's worth,
/// whatever the file holds (a 100 MB file of NULs once gave a 200 MB message).
const MAX_ERROR_CHARS: usize = 1000;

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
            prop_assert!(
                text.chars().count() <= MAX_ERROR_CHARS,
                "{} characters: {}…",
                text.chars().count(),
                text.chars().take(200).collect::<String>()
            );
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

/// The line an error names, if it names one.
fn error_line(e: &MeshIoError) -> Option<usize> {
    match e {
        MeshIoError::Syntax { at, .. }
        | MeshIoError::Truncated { at, .. }
        | MeshIoError::BadNumber { at, .. }
        | MeshIoError::NonFinite { at, .. }
        | MeshIoError::Degenerate { at, .. } => match at {
            At::Line(l) => Some(*l),
            _ => None,
        },
        MeshIoError::MissingNode { line, .. } => Some(*line),
        _ => None,
    }
}

#[test]
fn huge_claimed_counts_allocate_nothing() {
    // Counts a reader must not trust before the data is there: every case is a few bytes
    // and must fail fast (a reader that reserved what it was told would abort here).
    let mut files: Vec<(Vec<u8>, &str)> = Vec::new();
    for count in [u32::MAX, u32::MAX / 50, 6_000_000, 1 << 24] {
        let mut b = stl_binary();
        b[80..84].copy_from_slice(&count.to_le_bytes());
        files.push((b, "f.stl"));
    }
    for text in [
        "NODES 18446744073709551615\n1 0 0 0\n",
        "NODES 3\n1 0 0 0\n2 1 0 0\n3 0 1 0\nTRIANGLES 99999999999999\n1 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967296\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9223372036854775807\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n",
    ] {
        files.push((text.as_bytes().to_vec(), "f.txt"));
    }
    let tally = Tally::default();
    for (bytes, _) in &files {
        let t0 = std::time::Instant::now();
        all_readers(bytes, &tally).unwrap_or_else(|e| panic!("{e}"));
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
    }
    assert_eq!(tally.meshes.get(), 0);
    // A sparse file whose length backs a claim of 2³² − 1 triangles (214 GB) is counted from
    // its header, not read.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("huge.stl");
    let f = std::fs::File::create(&path).expect("create");
    let mut head = [0u8; 84];
    head[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    std::io::Write::write_all(&mut &f, &head).expect("header");
    if f.set_len(84 + 50 * u64::from(u32::MAX)).is_ok() {
        let size = mesh_size(&path).expect("counted");
        assert_eq!(size.triangles, u64::from(u32::MAX));
    }
}

/// A random file that is not text: bytes with NULs among them.
fn binary_garbage() -> impl Strategy<Value = Vec<u8>> {
    (
        proptest::collection::vec(any::<u8>(), 1..MAX_BYTES),
        any::<prop::sample::Index>(),
    )
        .prop_map(|(mut b, at)| {
            let i = at.index(b.len());
            b[i] = 0;
            b
        })
}

#[test]
fn text_readers_stop_at_the_first_line_that_is_not_text() {
    let mut runner = proptest::test_runner::TestRunner::new(config());
    let result = runner.run(&binary_garbage(), |bytes| {
        let nul = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
        let nul_line = 1 + bytes[..nul].iter().filter(|&&b| b == b'\n').count();
        let text = String::from_utf8_lossy(&bytes);
        for (name, result) in [
            ("f.obj", parse_obj(&text, "f.obj")),
            ("f.txt", parse_plain(&text, "f.txt")),
        ] {
            let Err(e) = result else {
                return Err(TestCaseError::fail(format!(
                    "{name}: read a mesh with a NUL"
                )));
            };
            let line = error_line(&e);
            prop_assert!(
                line.is_some_and(|l| l <= nul_line),
                "{name}: the NUL is on line {nul_line}, the error: {e}"
            );
            prop_assert!(e.to_string().chars().count() <= MAX_ERROR_CHARS);
        }
        // The STL reader takes such a file as binary; it must not panic either.
        let _ = parse_stl(&bytes, "f.stl");
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// A long token of letters, digits, signs, points and non-ASCII characters.
fn huge_token() -> impl Strategy<Value = String> {
    (
        10_000usize..200_000,
        proptest::sample::select(vec!['x', '9', '-', '.', 'é', '€', '\u{1}', '"']),
    )
        .prop_map(|(n, c)| std::iter::repeat_n(c, n).collect())
}

#[test]
fn huge_single_tokens_are_quoted_cut_short() {
    let samples = [STL_ASCII, OBJ, PLAIN];
    let mut runner = proptest::test_runner::TestRunner::new(config());
    let tally = Tally::default();
    let strategy = (huge_token(), 0..samples.len(), any::<prop::sample::Index>());
    let result = runner.run(&strategy, |(token, which, at)| {
        // The token replaces one word of a valid file.
        let sample = samples[which];
        let words: Vec<(usize, &str)> = sample
            .split_whitespace()
            .map(|w| (w.as_ptr() as usize - sample.as_ptr() as usize, w))
            .collect();
        let (start, word) = words[at.index(words.len())];
        let file = format!(
            "{}{token}{}",
            &sample[..start],
            &sample[start + word.len()..]
        );
        all_readers(file.as_bytes(), &tally)
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    // A line past MAX_LINE_BYTES is refused as not text, quoting nothing.
    let long = "v ".to_string() + &"1".repeat(MAX_LINE_BYTES + 1);
    let e = parse_obj(&long, "f.obj").expect_err("too long");
    assert!(e.to_string().chars().count() <= MAX_ERROR_CHARS, "{e}");
}

#[cfg(unix)]
#[test]
fn non_regular_files_are_refused_unread() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let mut paths = Vec::new();
    for (name, target) in [
        ("zero.stl", "/dev/zero"),
        ("null.obj", "/dev/null"),
        ("u.txt", "/dev/urandom"),
    ] {
        let link = d.join(name);
        std::os::unix::fs::symlink(target, &link).expect("link");
        paths.push((link, "a character device"));
    }
    let fifo = d.join("pipe.obj");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        paths.push((fifo, "a FIFO (named pipe)"));
    }
    let folder = d.join("folder.stl");
    std::fs::create_dir(&folder).expect("folder");
    paths.push((folder, "a folder"));
    for (path, kind) in paths {
        // A FIFO opened for reading would block this test forever; /dev/zero never ends.
        let t0 = std::time::Instant::now();
        let read = read_mesh(&path).expect_err("refused").to_string();
        let counted = mesh_size(&path).expect_err("refused").to_string();
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
        for e in [read, counted] {
            assert!(
                e.ends_with(&format!("it is {kind}, not a regular file")),
                "{e}"
            );
        }
    }
}
