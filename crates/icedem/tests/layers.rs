//! The code's shape, checked (issue 24): the layers of `icedem` import only downwards, no two
//! files of a folder import each other in a loop, the GPU backend sees only the model below
//! the engines, and no function outside tests is longer than [`MAX_FN_LINES`].
//!
//! It reads every `.rs` file of the workspace's crates with `syn` (test code, `#[cfg(test)]`
//! items and `#[test]` functions, left out), resolves each `crate::…`, `super::…` and
//! `icedem::…` path to the module it names, and compares with [`LAYERS`]. `LAYERS_REPORT=1`
//! prints the import table, the folders' import graphs and the longest functions.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// The longest function allowed outside tests [lines, from `fn` to its closing brace].
const MAX_FN_LINES: usize = 120;

/// Each top-level module of `icedem` with the modules it may use: data flows
/// scenario → assemble → model → engines → run → outputs (DESIGN.md), `files` and `physics`
/// are beneath everything, `calibrate`, `validation` and `study` above `run`.
const LAYERS: &[(&str, &[&str])] = &[
    ("files", &[]),
    ("physics", &["files"]),
    ("standards", &["physics"]),
    ("model", &["physics", "files"]),
    ("scenario", &["physics", "standards", "model", "files"]),
    ("engine", &["model", "physics", "files"]),
    ("output", &["model", "physics", "files"]),
    ("assemble", &["scenario", "model", "physics", "files"]),
    (
        "run",
        &[
            "assemble", "scenario", "model", "engine", "output", "physics", "files",
        ],
    ),
    (
        "calibrate",
        &[
            "run", "assemble", "scenario", "model", "engine", "output", "physics", "files",
        ],
    ),
    (
        "validation",
        &[
            "calibrate",
            "run",
            "assemble",
            "scenario",
            "model",
            "engine",
            "output",
            "physics",
            "standards",
            "files",
        ],
    ),
    (
        "study",
        &[
            "validation",
            "calibrate",
            "run",
            "assemble",
            "scenario",
            "model",
            "engine",
            "output",
            "physics",
            "standards",
            "files",
        ],
    ),
];

/// The modules of `icedem` each other crate may use; `None`: all of them.
const CRATES: &[(&str, Option<&[&str]>)] = &[
    ("icedem", None),
    // The GPU engine is an engine: it sees what the CPU engine sees, not the CPU engine.
    ("icedem-gpu", Some(&["model", "physics", "files"])),
    ("icedem-render", None),
    ("icedem-viewer", None),
    ("icedem-cli", None),
    ("icedem-py", None),
];

/// One module's source file: its crate, its module path within the crate, its text.
struct Source {
    krate: String,
    module: Vec<String>,
    path: PathBuf,
    file: syn::File,
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

/// Every `.rs` file under `src/` of each crate, with its module path.
fn sources() -> Vec<Source> {
    let mut out = Vec::new();
    for (krate, _) in CRATES {
        let src = workspace().join(krate).join("src");
        let mut stack = vec![src.clone()];
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(&dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    let rel = p.strip_prefix(&src).unwrap();
                    let mut module: Vec<String> = rel
                        .with_extension("")
                        .iter()
                        .map(|s| s.to_string_lossy().into_owned())
                        .collect();
                    if matches!(
                        module.last().map(String::as_str),
                        Some("mod" | "lib" | "main")
                    ) {
                        module.pop();
                    }
                    if is_test_file(&module) {
                        continue;
                    }
                    let text = std::fs::read_to_string(&p).unwrap();
                    let file =
                        syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                    out.push(Source {
                        krate: krate.to_string(),
                        module,
                        path: p,
                        file,
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    out
}

/// Files that hold only tests by their name (`tests.rs`, `*_tests.rs`, `test_support.rs`).
fn is_test_file(module: &[String]) -> bool {
    module.last().is_some_and(|m| {
        m == "tests" || m.ends_with("_tests") || m == "test_support" || m.ends_with("_fuzz")
    })
}

fn is_test_attr(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        let p = a.path();
        if p.is_ident("test") {
            return true;
        }
        if p.is_ident("cfg") {
            let t = a
                .meta
                .require_list()
                .map(|l| l.tokens.to_string())
                .unwrap_or_default();
            return t == "test" || t.starts_with("all(test") || t.starts_with("any(test");
        }
        false
    })
}

/// What one file refers to and how long its functions are.
struct Scan<'a> {
    source: &'a Source,
    /// The module the visitor is in (the file's, plus inline `mod`s).
    here: Vec<String>,
    /// Absolute module paths referred to (`crate::a::b` → `["a", "b"]`), within the crate,
    /// and `icedem::…` paths from other crates, keyed by the line they are on.
    paths: Vec<(Vec<String>, usize)>,
    external: Vec<(Vec<String>, usize)>,
    fns: Vec<(String, usize, usize)>,
}

impl Scan<'_> {
    fn resolve(&mut self, segs: &[String], line: usize) {
        let Some(first) = segs.first() else { return };
        let abs = match first.as_str() {
            "crate" => segs[1..].to_vec(),
            "super" => {
                let mut base = self.here.clone();
                let mut rest = segs;
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop();
                    rest = &rest[1..];
                }
                base.extend(rest.iter().cloned());
                base
            }
            "icedem" if self.source.krate != "icedem" => {
                self.external.push((segs[1..].to_vec(), line));
                return;
            }
            _ => return,
        };
        self.paths.push((abs, line));
    }
}

fn flatten(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let mut v = prefix.clone();
            if n.ident != "self" {
                v.push(n.ident.to_string());
            }
            out.push(v);
        }
        syn::UseTree::Rename(r) => {
            let mut v = prefix.clone();
            v.push(r.ident.to_string());
            out.push(v);
        }
        syn::UseTree::Glob(_) => out.push(prefix.clone()),
        syn::UseTree::Group(g) => {
            for t in &g.items {
                flatten(t, prefix, out);
            }
        }
    }
}

impl<'ast> Visit<'ast> for Scan<'_> {
    fn visit_item(&mut self, i: &'ast syn::Item) {
        let attrs = match i {
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Impl(m) => &m.attrs,
            syn::Item::Use(m) => &m.attrs,
            syn::Item::Const(m) => &m.attrs,
            syn::Item::Static(m) => &m.attrs,
            syn::Item::Struct(m) => &m.attrs,
            syn::Item::Enum(m) => &m.attrs,
            syn::Item::Trait(m) => &m.attrs,
            syn::Item::Macro(m) => &m.attrs,
            _ => return syn::visit::visit_item(self, i),
        };
        if !is_test_attr(attrs) {
            syn::visit::visit_item(self, i);
        }
    }
    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        self.here.push(m.ident.to_string());
        syn::visit::visit_item_mod(self, m);
        self.here.pop();
    }
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        let mut all = Vec::new();
        flatten(&u.tree, &mut Vec::new(), &mut all);
        let line = u.use_token.span.start().line;
        for p in all {
            self.resolve(&p, line);
        }
    }
    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        let line = p
            .segments
            .first()
            .map(|s| s.ident.span().start().line)
            .unwrap_or(0);
        self.resolve(&segs, line);
        syn::visit::visit_path(self, p);
    }
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        self.function(&f.sig, &f.block);
        syn::visit::visit_item_fn(self, f);
    }
    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        if !is_test_attr(&f.attrs) {
            self.function(&f.sig, &f.block);
            syn::visit::visit_impl_item_fn(self, f);
        }
    }
    fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
        if let Some(b) = &f.default {
            self.function(&f.sig, b);
        }
        syn::visit::visit_trait_item_fn(self, f);
    }
}

impl Scan<'_> {
    fn function(&mut self, sig: &syn::Signature, block: &syn::Block) {
        let start = sig.fn_token.span.start().line;
        let end = block.brace_token.span.close().end().line;
        self.fns
            .push((sig.ident.to_string(), start, end + 1 - start));
    }
}

struct Scanned<'a> {
    source: &'a Source,
    paths: Vec<(Vec<String>, usize)>,
    external: Vec<(Vec<String>, usize)>,
    fns: Vec<(String, usize, usize)>,
}

fn scan_all(sources: &[Source]) -> Vec<Scanned<'_>> {
    sources
        .iter()
        .map(|s| {
            let mut v = Scan {
                source: s,
                here: s.module.clone(),
                paths: vec![],
                external: vec![],
                fns: vec![],
            };
            v.visit_file(&s.file);
            Scanned {
                source: s,
                paths: v.paths,
                external: v.external,
                fns: v.fns,
            }
        })
        .collect()
}

fn rel(p: &Path) -> String {
    p.strip_prefix(workspace())
        .unwrap_or(p)
        .display()
        .to_string()
}

fn report() -> bool {
    std::env::var_os("LAYERS_REPORT").is_some()
}

/// The top-level modules of `icedem` import only the layers [`LAYERS`] allows them.
#[test]
fn layers_import_only_downwards() {
    let sources = sources();
    let allowed: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    let mut table: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut bad = Vec::new();
    for s in scan_all(&sources) {
        if s.source.krate == "icedem" {
            let Some(top) = s.source.module.first() else {
                continue;
            };
            for (p, line) in &s.paths {
                let Some(to) = p.first() else { continue };
                if to == top || !allowed.contains_key(to.as_str()) {
                    continue;
                }
                table.entry(top.clone()).or_default().insert(to.clone());
                match allowed.get(top.as_str()) {
                    Some(ok) if ok.contains(&to.as_str()) => {}
                    _ => bad.push(format!(
                        "{}:{line}: {top} uses {}",
                        rel(&s.source.path),
                        p.join("::")
                    )),
                }
            }
        } else {
            let ok = CRATES
                .iter()
                .find(|(k, _)| *k == s.source.krate)
                .and_then(|(_, m)| *m);
            for (p, line) in &s.external {
                let Some(to) = p.first() else { continue };
                table
                    .entry(format!("[{}]", s.source.krate))
                    .or_default()
                    .insert(to.clone());
                if ok.is_some_and(|ok| !ok.contains(&to.as_str())) {
                    bad.push(format!(
                        "{}:{line}: {} uses icedem::{}",
                        rel(&s.source.path),
                        s.source.krate,
                        p.join("::")
                    ));
                }
            }
        }
    }
    if report() {
        for (from, to) in &table {
            eprintln!(
                "{from} -> {}",
                to.iter().cloned().collect::<Vec<_>>().join(" ")
            );
        }
    }
    bad.dedup();
    assert!(
        bad.is_empty(),
        "{} imports reach up:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// No two files (or sub-folders) of a folder import each other, directly or round a loop.
#[test]
fn no_import_loop_within_a_folder() {
    let sources = sources();
    // Folder (crate, module path) → its child → the children it uses.
    type Graph = BTreeMap<String, BTreeSet<String>>;
    let mut folders: BTreeMap<(String, Vec<String>), Graph> = BTreeMap::new();
    for s in scan_all(&sources) {
        let m = &s.source.module;
        // Every folder above this file: the file belongs to its child on the way down.
        for depth in 0..m.len() {
            let folder = m[..depth].to_vec();
            let child = &m[depth];
            let g = folders
                .entry((s.source.krate.clone(), folder.clone()))
                .or_default();
            g.entry(child.clone()).or_default();
            for (p, _) in &s.paths {
                if p.len() > depth && p[..depth] == folder[..] && &p[depth] != child {
                    let to = &p[depth];
                    // Only siblings that are modules (files or folders) of this folder.
                    if sources.iter().any(|o| {
                        o.krate == s.source.krate
                            && o.module.len() > depth
                            && o.module[..depth] == folder[..]
                            && &o.module[depth] == to
                    }) {
                        g.get_mut(child).unwrap().insert(to.clone());
                    }
                }
            }
        }
    }
    let mut loops = Vec::new();
    for ((krate, folder), g) in &folders {
        for scc in strongly_connected(g) {
            if scc.len() > 1 {
                loops.push(format!("{krate}/{}: {}", folder.join("/"), scc.join(" ⇄ ")));
            }
        }
    }
    if report() {
        for l in &loops {
            eprintln!("loop {l}");
        }
    }
    assert!(
        loops.is_empty(),
        "{} import loops:\n{}",
        loops.len(),
        loops.join("\n")
    );
}

/// Tarjan's strongly connected components of a small graph.
fn strongly_connected(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !g.contains_key(w) {
                continue;
            }
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut scc = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                scc.push(w.to_string());
                if w == v {
                    break;
                }
            }
            scc.sort();
            t.out.push(scc);
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: vec![],
        on: BTreeSet::new(),
        out: vec![],
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// No function outside tests is longer than [`MAX_FN_LINES`].
#[test]
fn no_long_functions() {
    let sources = sources();
    let mut all: Vec<(usize, String)> = scan_all(&sources)
        .iter()
        .flat_map(|s| {
            s.fns.iter().map(move |(name, line, len)| {
                (
                    *len,
                    format!("{}:{line} {name} ({len} lines)", rel(&s.source.path)),
                )
            })
        })
        .collect();
    all.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    if report() {
        for (_, f) in all.iter().take(40) {
            eprintln!("{f}");
        }
    }
    let long: Vec<&String> = all
        .iter()
        .filter(|(n, _)| *n > MAX_FN_LINES)
        .map(|(_, f)| f)
        .collect();
    assert!(
        long.is_empty(),
        "{} functions longer than {MAX_FN_LINES} lines:\n{}",
        long.len(),
        long.iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}
