//! The WGSL library every kernel is built against: the workgroup prelude, the position
//! scheme, the laws of `physics/*.wgsl` and the shared structs of [`crate::layout`], in one
//! place ([`library`]) and in an order where each part comes after what it uses; [`compose`]
//! puts a kernel's own source after it. A kernel's source is only its own text, and no
//! caller picks or orders the library's files.
//!
//! Why text and not `naga_oil` modules (issue 24 asked for them): naga_oil 0.23 substitutes
//! bare names only for its own `#import module::{item}` directives (its
//! `additional_imports` bring a module in without the names), and with such directives
//! written from each module's items the composed module of the bond kernels failed naga's
//! validation (a `BondConst` built by the bond law did not match the `BondConst` of the
//! kernel's struct: the same struct imported through two paths). Until that is solved the
//! library is joined as text, which is what the WGSL spec's single-module model expects.

/// The library's parts in order (each after what it uses): name and source.
pub fn library() -> Vec<(&'static str, String)> {
    let plain = |s: &str| s.to_string();
    vec![
        ("common", plain(crate::kernel::COMMON_WGSL)),
        ("position", plain(crate::POSITION_WGSL)),
        ("contact", plain(crate::physics::contact::WGSL)),
        ("triangle", plain(crate::physics::triangle::WGSL)),
        ("crushing", plain(crate::physics::crushing::WGSL)),
        ("bond", plain(crate::physics::bond::WGSL)),
        ("wave", plain(crate::physics::wave::WGSL)),
        ("water", plain(crate::physics::water::WGSL)),
        ("integrate", plain(crate::physics::integrate::WGSL)),
        ("layouts", crate::layout::declarations()),
    ]
}

/// The names a WGSL source declares at its top level (structs, constants, functions,
/// aliases, overrides).
pub fn items(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in source.lines() {
        let line = line.split("//").next().unwrap_or("");
        let rest = ["struct ", "const ", "fn ", "alias ", "override "]
            .iter()
            .find_map(|k| line.strip_prefix(k));
        if let Some(rest) = rest {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// The library's text, joined once.
fn library_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        library()
            .into_iter()
            .map(|(name, source)| format!("// ---- {name}\n{source}\n"))
            .collect()
    })
}

/// A kernel's `source` (its own WGSL only) after the whole library: the WGSL the device
/// compiles.
pub fn compose(source: &str) -> String {
    format!("{}// ---- kernel\n{source}", library_text())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn items_are_the_top_level_declarations() {
        let src = "const A: u32 = 1u;\nstruct B {\n    c: u32,\n}\nfn d(x: f32) -> f32 {\n    \
                   let e = x; // fn f\n    return e;\n}\n// fn g\n";
        assert_eq!(items(src), ["A", "B", "d"]);
    }

    #[test]
    fn no_two_parts_of_the_library_declare_the_same_name() {
        let mut seen = HashSet::new();
        for (part, source) in library() {
            for item in items(&source) {
                assert!(
                    seen.insert(item.clone()),
                    "{item} of {part} is declared twice"
                );
            }
        }
    }

    #[test]
    fn the_library_parses() {
        let text = compose("@compute @workgroup_size(WORKGROUP)\nfn main() {\n    \
                            var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));\n}\n");
        let module = wgpu::naga::front::wgsl::parse_str(&text).expect("the library parses");
        assert_eq!(module.entry_points.len(), 1);
    }
}
