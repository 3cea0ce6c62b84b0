//! The WGSL library every kernel is built against: the workgroup prelude, the position
//! scheme, the laws of `physics/*.wgsl` and the shared structs of [`crate::layout`], each a
//! `naga_oil` module (`icedem::common`, `icedem::position`, `icedem::contact`, …) in an order
//! where each part comes after what it uses ([`library`]); [`compose`] builds a kernel's own
//! source against them into one naga module, which the device takes as IR.
//!
//! The `#define_import_path` and `#import` directives are not written in the WGSL files: a
//! part's or a kernel's imports are exactly the library names its text uses ([`items`] of
//! the earlier parts found among its identifiers, [`directives`]), so a file names what it
//! uses by using it, and no list of imports can fall out of step with the code. naga_oil
//! mangles the imported names in the composed module; the kernels' entry points keep their
//! names.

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

/// The `#define_import_path` (for a library part) and the `#import` lines of `source`: from
/// each of the library's parts in `earlier`, the names it declares that `source` uses.
fn directives(own: Option<&str>, source: &str, earlier: &[(&'static str, String)]) -> String {
    let used: std::collections::HashSet<String> = identifiers(source).collect();
    let mut out = String::new();
    if let Some(name) = own {
        out.push_str(&format!("#define_import_path icedem::{name}\n"));
    }
    for (part, text) in earlier {
        let names: Vec<String> = items(text)
            .into_iter()
            .filter(|n| used.contains(n))
            .collect();
        if !names.is_empty() {
            out.push_str(&format!(
                "#import icedem::{part}::{{{}}}\n",
                names.join(", ")
            ));
        }
    }
    out
}

/// The identifiers a WGSL source uses outside its comments, less the names it declares for
/// itself: a field accessor (`an.ramp`, after `.`) and a name before a single `:` (a struct
/// member, a parameter, a typed `let`) only share a library name's spelling (water's
/// `fn ramp`), and importing it would make naga_oil rewrite them too.
fn identifiers(source: &str) -> impl Iterator<Item = String> + '_ {
    source.lines().flat_map(|line| {
        let code: Vec<char> = line.split("//").next().unwrap_or("").chars().collect();
        let is_word = |c: char| c.is_alphanumeric() || c == '_';
        let mut out = Vec::new();
        let mut i = 0;
        while i < code.len() {
            if !is_word(code[i]) {
                i += 1;
                continue;
            }
            let start = i;
            while i < code.len() && is_word(code[i]) {
                i += 1;
            }
            let before = code[..start].iter().rev().find(|c| !c.is_whitespace());
            let after: String = code[i..]
                .iter()
                .filter(|c| !c.is_whitespace())
                .take(2)
                .collect();
            let accessor = before == Some(&'.');
            let declared = after.starts_with(':') && !after.starts_with("::");
            if !accessor && !declared && !code[start].is_ascii_digit() {
                out.push(code[start..i].iter().collect());
            }
        }
        out
    })
}

/// The composer holding every library part as a composable module, built once.
fn composer() -> &'static std::sync::Mutex<naga_oil::compose::Composer> {
    use naga_oil::compose::{ComposableModuleDescriptor, Composer};
    static COMPOSER: std::sync::OnceLock<std::sync::Mutex<Composer>> = std::sync::OnceLock::new();
    COMPOSER.get_or_init(|| {
        // Validation happens once, on the composed kernel (naga's validator in the device).
        let mut c = Composer::non_validating();
        let parts = library();
        for (i, (name, source)) in parts.iter().enumerate() {
            let text = format!("{}{source}", directives(Some(name), source, &parts[..i]));
            let path = format!("{name}.wgsl");
            if let Err(e) = c.add_composable_module(ComposableModuleDescriptor {
                source: &text,
                file_path: &path,
                ..Default::default()
            }) {
                // The library is ours and fixed at build time: every part is composed by
                // the tests (`every_kernel_composes`), so this is a bug, never a user's input.
                panic!("WGSL library part {name}: {}", e.emit_to_string(&c));
            }
        }
        std::sync::Mutex::new(c)
    })
}

/// A kernel's `source` (its own WGSL only, named `label` in messages) built against the
/// library: the naga module the device compiles, or the composer's message.
pub fn compose(label: &str, source: &str) -> Result<wgpu::naga::Module, String> {
    use naga_oil::compose::{NagaModuleDescriptor, ShaderType};
    let text = format!("{}{source}", directives(None, source, &library()));
    let path = format!("{label}.wgsl");
    let mut c = composer().lock().unwrap_or_else(|e| e.into_inner());
    c.make_naga_module(NagaModuleDescriptor {
        source: &text,
        file_path: &path,
        shader_type: ShaderType::Wgsl,
        ..Default::default()
    })
    .map_err(|e| e.emit_to_string(&c))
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

    /// The composed module of `source`, validated as the device would.
    fn composed_and_valid(label: &str, source: &str) -> wgpu::naga::Module {
        let module = compose(label, source).unwrap_or_else(|e| panic!("{label}: {e}"));
        wgpu::naga::valid::Validator::new(
            wgpu::naga::valid::ValidationFlags::all(),
            wgpu::naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{label}: {e:?}"));
        module
    }

    #[test]
    fn the_library_composes() {
        let module = composed_and_valid(
            "probe",
            "@compute @workgroup_size(WORKGROUP)\nfn main() {\n    \
             var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));\n}\n",
        );
        assert_eq!(module.entry_points.len(), 1);
        assert_eq!(module.entry_points[0].name, "main");
    }

    #[test]
    fn every_kernel_composes_and_validates() {
        // Without a device: the same modules the device is given.
        for (label, source) in crate::engine::kernel_sources() {
            let module = composed_and_valid(label, source);
            assert!(
                !module.entry_points.is_empty(),
                "{label} has no entry point"
            );
        }
    }

    #[test]
    fn no_member_of_a_library_struct_ends_in_a_digit() {
        // Rule pinned: naga_oil hands a module to its importers as WGSL written by naga, whose
        // namer appends `_` to a name ending in a digit (`pad0` → `pad0_`); a struct reached
        // through two import paths then arrives as two types, `pad0` and `pad0_`, and a call
        // passing one where the other is declared fails validation.
        for (part, source) in library() {
            let mut in_struct = false;
            for line in source.lines() {
                let code = line.split("//").next().unwrap_or("").trim();
                if code.starts_with("struct ") {
                    in_struct = true;
                } else if code.starts_with('}') {
                    in_struct = false;
                } else if in_struct {
                    if let Some((member, _)) = code.split_once(':') {
                        assert!(
                            !member.trim().ends_with(|c: char| c.is_ascii_digit()),
                            "{part}: struct member {member} ends in a digit"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn imports_are_the_library_names_a_source_uses() {
        let parts = vec![
            ("a", "const A: u32 = 1u;\nfn f() {}\n".to_string()),
            ("b", "struct B {\n    x: u32,\n}\n".to_string()),
        ];
        // A name inside a comment, as a field accessor or declared before `:` is not a use.
        let d = directives(
            Some("k"),
            "fn g(s: S, A: u32) -> B { f(); return s.A; } // A\n",
            &parts,
        );
        assert_eq!(
            d,
            "#define_import_path icedem::k\n#import icedem::a::{f}\n#import icedem::b::{B}\n"
        );
        assert_eq!(directives(None, "fn g() {}\n", &parts), "");
    }
}
