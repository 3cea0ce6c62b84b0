//! The structs the host and the kernels share, written once: [`gpu_struct!`] declares the
//! Rust struct (`#[repr(C)]`, with the derives it is given) and derives from the same field
//! list its WGSL declaration ([`WgslStruct::declaration`]), which [`crate::shader`] puts in
//! the WGSL library every kernel is built against. A field is written in
//! one place, so the two cannot drift apart; and a compile-time check holds each field's
//! Rust offset to the offset WGSL's layout rules give it (a `[f32; 3]` is a `vec3<f32>`,
//! aligned to 16 bytes in WGSL and to 4 in Rust: it must sit where both agree), and the
//! struct's size to WGSL's.
//!
//! Why not `encase`: it writes buffers through its own writer (a `ShaderType` is not `Pod`),
//! so every upload and read-back of these structs would change, and it declares nothing on
//! the WGSL side, which is the copy that drifted. Why not `wgsl_to_wgpu`: it generates the
//! Rust from the WGSL at build time, a build script for a dozen structs.
//!
//! The structs of the laws (`physics/*.rs`: bond, crushing, water) keep their declaration in
//! their `.wgsl` beside the law; those a stage struct nests implement [`WgslType`] by hand
//! here, so the nesting struct's layout is still checked.

/// A type a shared struct may hold: its WGSL spelling, alignment and size (storage-buffer
/// layout rules; a uniform adds its own, which naga checks when the kernel is built).
pub trait WgslType {
    /// The WGSL type [-].
    const WGSL: &'static str;
    /// Alignment in WGSL [bytes].
    const ALIGN: usize;
    /// Size in WGSL [bytes].
    const SIZE: usize;
}

/// A shared struct: its WGSL declaration from the Rust field list.
pub trait WgslStruct: WgslType {
    /// `struct Name { field: type, … }`, the fields in Rust's order with Rust's names.
    fn declaration() -> String;
}

/// `at` rounded up to a multiple of `align` [bytes].
pub const fn round_up(at: usize, align: usize) -> usize {
    at.div_ceil(align) * align
}

macro_rules! wgsl_scalars {
    ($($t:ty => $w:literal),*) => {$(
        impl WgslType for $t {
            const WGSL: &'static str = $w;
            const ALIGN: usize = 4;
            const SIZE: usize = 4;
        }
        impl WgslType for [$t; 2] {
            const WGSL: &'static str = concat!("vec2<", $w, ">");
            const ALIGN: usize = 8;
            const SIZE: usize = 8;
        }
        impl WgslType for [$t; 3] {
            const WGSL: &'static str = concat!("vec3<", $w, ">");
            const ALIGN: usize = 16;
            const SIZE: usize = 12;
        }
        impl WgslType for [$t; 4] {
            const WGSL: &'static str = concat!("vec4<", $w, ">");
            const ALIGN: usize = 16;
            const SIZE: usize = 16;
        }
    )*};
}
wgsl_scalars!(f32 => "f32", u32 => "u32", i32 => "i32");

/// Declares a struct shared with the kernels (module docs): the Rust struct, its
/// [`WgslType`] and [`WgslStruct`], and the compile-time layout check.
///
/// ```ignore
/// gpu_struct! {
///     /// Doc of the Rust struct.
///     #[derive(Clone, Copy, Pod, Zeroable)]
///     pub struct GpuThing as "Thing" {
///         /// Doc of the field.
///         pub force: [f32; 4],
///         pub count: u32,
///     }
/// }
/// ```
#[macro_export]
macro_rules! gpu_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident as $wgsl:literal {
            $( $(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[repr(C)]
        $vis struct $name {
            $( $(#[$fmeta])* $fvis $field: $ty ),*
        }

        impl $crate::layout::WgslType for $name {
            const WGSL: &'static str = $wgsl;
            const ALIGN: usize = {
                let mut align = 1;
                $(
                    if <$ty as $crate::layout::WgslType>::ALIGN > align {
                        align = <$ty as $crate::layout::WgslType>::ALIGN;
                    }
                )*
                align
            };
            const SIZE: usize = {
                let mut at = 0;
                $(
                    at = $crate::layout::round_up(at, <$ty as $crate::layout::WgslType>::ALIGN)
                        + <$ty as $crate::layout::WgslType>::SIZE;
                )*
                $crate::layout::round_up(at, <Self as $crate::layout::WgslType>::ALIGN)
            };
        }

        impl $crate::layout::WgslStruct for $name {
            fn declaration() -> String {
                let mut s = format!("struct {} {{\n", $wgsl);
                $(
                    s.push_str(&format!(
                        "    {}: {},\n",
                        stringify!($field),
                        <$ty as $crate::layout::WgslType>::WGSL
                    ));
                )*
                s.push_str("}\n");
                s
            }
        }

        // Each field where WGSL puts it, and the struct as long as WGSL's.
        const _: () = {
            let mut at = 0;
            $(
                at = $crate::layout::round_up(at, <$ty as $crate::layout::WgslType>::ALIGN);
                assert!(
                    at == ::core::mem::offset_of!($name, $field),
                    concat!(stringify!($name), ".", stringify!($field), " is not where WGSL puts it")
                );
                at += <$ty as $crate::layout::WgslType>::SIZE;
            )*
            let _ = at;
            assert!(
                <$name as $crate::layout::WgslType>::SIZE == ::core::mem::size_of::<$name>(),
                concat!(stringify!($name), " is not as long as its WGSL struct")
            );
        };
    };
}

impl WgslType for crate::physics::crushing::GpuCrushingParams {
    const WGSL: &'static str = "CrushingParams";
    const ALIGN: usize = 4;
    const SIZE: usize = std::mem::size_of::<Self>();
}

impl WgslType for crate::physics::bond::GpuBondConst {
    const WGSL: &'static str = "BondConst";
    const ALIGN: usize = 4;
    const SIZE: usize = std::mem::size_of::<Self>();
}

/// The declarations of every shared struct, nested ones first: the part
/// `layouts` of the library.
pub fn declarations() -> String {
    use crate::engine::layouts as e;
    use crate::stages::{neighbors, panels, structure as s};
    [
        e::ContactLawGpu::declaration(),
        e::BondsParams::declaration(),
        e::BondClassGpu::declaration(),
        e::BreakEntry::declaration(),
        e::IntegrateParams::declaration(),
        e::AnchorGpu::declaration(),
        e::MotionParams::declaration(),
        e::MotionState::declaration(),
        neighbors::NeighborParams::declaration(),
        panels::GpuPanelStageParams::declaration(),
        s::GpuTriangle::declaration(),
        s::GpuVertex::declaration(),
        s::GpuMeshHeader::declaration(),
        s::GpuPose::declaration(),
        s::GpuWallLaw::declaration(),
        s::GpuPanelParams::declaration(),
        s::GpuStructureParams::declaration(),
        s::GpuWallMeta::declaration(),
        s::GpuStructureLoad::declaration(),
        s::GpuStructurePart::declaration(),
        s::GpuPanelEntry::declaration(),
        s::GpuPanelPlace::declaration(),
    ]
    .concat()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_declaration_lists_the_rust_fields_in_order() {
        let d = crate::stages::structure::GpuStructureLoad::declaration();
        assert_eq!(
            d,
            "struct StructureLoad {\n    force: vec3<f32>,\n    contacts: u32,\n    \
             torque: vec3<f32>,\n    overflows: u32,\n}\n"
        );
    }
}
