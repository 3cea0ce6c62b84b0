//! One declaration per key: the [`section!`] macro, which turns one list of a table's keys into
//! the raw serde struct (what the file says), the resolved struct (what the program uses) and
//! the two conversions between them.
//!
//! A key is declared once, in [`super::raw`]: its doc comment (the quantity and its unit in
//! brackets, which the JSON Schema, `docs/scenario-reference.md` and the editor's forms show),
//! its name, its type, and, for a number, its default and range as a `#[schemars(...)]`
//! attribute (`extend("default" = 1025), range(min = 990, max = 1100)`). From that one
//! declaration:
//!
//! - parsing: the raw field `Option<…>` (serde, left out when absent: `skip_serializing_none`);
//! - the schema, the reference and the editor: `schemars` reads the doc and the attribute
//!   ([`super::schema`], [`super::reference`]);
//! - validation: the generated `from_keys` reads each key through [`Key::read`], which for a
//!   number takes the default and the range from the schema ([`Checks::number`], validation's
//!   `Checker::number`), so its messages are those of every declared number;
//! - the resolved struct: a plain field of the key's type;
//! - the resolved file (`scenario.resolved.toml`): the generated `to_keys` writes every key
//!   back, its default filled in.
//!
//! A key whose rule depends on other keys (a thickness of at least one particle diameter, a
//! default derived from another key) is declared `code`: its raw and resolved fields come from
//! the declaration, but validation's code checks it and sets it (`from_keys` leaves it at
//! `Default::default()`, and the code fills it in with struct update syntax,
//! `Water { wave, ..Water::from_keys(c, raw) }`). `to_keys` writes it back as the resolved
//! value gives it ([`Written`]: a number as itself, a default filled in as `Some`, a table
//! declared here through its own `to_keys`). A key whose written form is not its resolved
//! value alone (the wave's `length`, written only when the user gave it rather than the
//! period) is `code(to_raw)`, and a key read by validation's code into other fields is
//! `code name: RawType` with no resolved type: the section's `finish_keys(&self, &mut Raw)`,
//! written by hand in [`super::resolve`], writes those. A `derived` field is the resolved
//! struct's alone (not a key): a value validation derives.
//!
//! ```text
//! section! {
//!     /// Sea water and gravity.                     // the raw struct's attributes
//!     #[derive(Default)]
//!     raw RawWater;
//!     /// Water and gravity (SPEC §2.3).             // the resolved struct's attributes
//!     model Water at "water" {
//!         /// Seawater density ρw [kg/m³].           // a plain key: default and range
//!         #[schemars(extend("default" = 1025), range(min = 990, max = 1100))]
//!         density: f64,
//!         /// Direction of propagation [deg].        // degrees in the file, radians resolved
//!         #[schemars(extend("default" = 0), range(min = -180, max = 180))]
//!         degrees direction_deg => direction,
//!         /// A regular wave. Default: none.         // checked by validation's code,
//!         code wave: Option<RawWave> => Option<Wave>, // written back by `Wave::to_keys`
//!         /// Whether the period was given [-].       // the resolved struct's only
//!         derived period_given: bool,
//!     }
//! }
//! ```

use glam::DVec3;

/// What a section's generated `from_keys` asks of validation (its `Checker`).
pub trait Checks {
    /// The number key `path` with the default and range it declares: the value (finite), or
    /// the default where the file leaves it out; an error where it breaks the range.
    fn number(&mut self, path: &str, v: Option<f64>) -> f64;
    /// The vector key `path`, each component finite.
    fn vector(&mut self, path: &str, v: [f64; 3]) -> DVec3;
    /// Notes that `path` took its default, written `text`.
    fn took_default(&mut self, path: &str, text: String);
}

/// A type a plain key can take: its form in the file (`Raw`), how validation reads it and how
/// the resolved file writes it back.
pub trait Key: Sized {
    /// The value as the file holds it.
    type Raw: Clone;
    /// The resolved value of the key `path`, `raw` as the file gives it (`None`: absent).
    fn read(c: &mut impl Checks, path: &str, raw: Option<Self::Raw>) -> Self;
    /// The value as the resolved file writes it.
    fn write(&self) -> Self::Raw;
}

/// A number [unit of the key]: default and range from its `#[schemars]` attribute.
impl Key for f64 {
    type Raw = f64;
    fn read(c: &mut impl Checks, path: &str, raw: Option<f64>) -> f64 {
        c.number(path, raw)
    }
    fn write(&self) -> f64 {
        *self
    }
}

/// A count [-]: default and range from its `#[schemars]` attribute, as a number's.
impl Key for u32 {
    type Raw = u32;
    fn read(c: &mut impl Checks, path: &str, raw: Option<u32>) -> u32 {
        // A missing key with no default reads NaN (reported): `as` gives 0, never used.
        c.number(path, raw.map(f64::from)) as u32
    }
    fn write(&self) -> u32 {
        *self
    }
}

/// A vector `[x, y, z]`: default `[0, 0, 0]` (the docs say so), each component finite.
impl Key for DVec3 {
    type Raw = [f64; 3];
    fn read(c: &mut impl Checks, path: &str, raw: Option<[f64; 3]>) -> DVec3 {
        c.vector(path, raw.unwrap_or([0.0; 3]))
    }
    fn write(&self) -> [f64; 3] {
        self.to_array()
    }
}

/// How a `code` key's resolved value is written back into the resolved file: the value the
/// raw field holds. Only the pairs the scenario uses are implemented, so a key whose written
/// form is not its value alone fails to compile unless it is declared `code(to_raw)`.
pub trait Written<R> {
    /// The raw value that reads back to `self`.
    fn written(&self) -> R;
}

/// A value written as itself.
macro_rules! written_as_itself {
    ($($t:ty),*) => {$(
        impl Written<$t> for $t {
            fn written(&self) -> $t {
                self.clone()
            }
        }
    )*};
}
written_as_itself!(f64, [f64; 2], Option<f64>);

/// A value whose key was optional, written with its default filled in.
macro_rules! written_as_some {
    ($($t:ty),*) => {$(
        impl Written<Option<$t>> for $t {
            fn written(&self) -> Option<$t> {
                Some(self.clone())
            }
        }
    )*};
}
written_as_some!(f64, u64);

impl Written<Option<[f64; 3]>> for DVec3 {
    fn written(&self) -> Option<[f64; 3]> {
        Some(self.to_array())
    }
}

/// Degrees whose conversion back to radians gives `rad` exactly, preferring a short decimal
/// (how the resolved file writes an angle the program holds in radians).
pub fn degrees_exact(rad: f64) -> f64 {
    let d = rad.to_degrees();
    for digits in [6, 9, 12, 15] {
        if let Ok(short) = format!("{d:.digits$}").parse::<f64>() {
            if short.to_radians() == rad {
                return short;
            }
        }
    }
    // Nudge by a few ulps until the round trip is exact.
    let mut lo = d;
    let mut hi = d;
    for _ in 0..8 {
        if lo.to_radians() == rad {
            return lo;
        }
        if hi.to_radians() == rad {
            return hi;
        }
        lo = f64::from_bits(lo.to_bits().wrapping_sub(1));
        hi = f64::from_bits(hi.to_bits().wrapping_add(1));
    }
    d
}

/// Declares a table of the scenario file once: see the [module docs](self). It takes the raw
/// struct's attributes and name, the resolved struct's attributes, name and dotted path, and
/// the keys in the file's order (the order of the schema, the reference and the resolved
/// file), each one of:
///
/// - `name: Type,` a plain key (`Type: Key`; a number's default and range in `#[schemars]`);
/// - `key => name: Type,` a plain key whose resolved field has another name;
/// - `degrees key_deg => name,` a number key in degrees, resolved in radians (as `name`);
/// - `code name: RawType => Type,` a key validation's code checks and sets, written back as
///   its value ([`Written`]);
/// - `code(to_raw) name: RawType => Type,` the same, written back by `finish_keys`;
/// - `code name: RawType,` a key validation's code reads into other fields, written back by
///   `finish_keys`;
/// - `derived name: Type,` a resolved field that is no key.
///
/// A section with keys written by `finish_keys` needs that method on its resolved struct
/// (`fn finish_keys(&self, raw: &mut Raw)`, in [`super::resolve`]).
macro_rules! section {
    (
        $(#[$rattr:meta])*
        raw $raw:ident;
        $(#[$mattr:meta])*
        model $model:ident at $path:literal { $($fields:tt)* }
    ) => {
        // `c`, `raw` and `m` name the checker, the raw table and the resolved struct in the
        // code each key adds (passed on, so that every expansion means the same variables).
        // The accumulators: raw fields, resolved fields, reading, writing, and the keys
        // `finish_keys` writes.
        $crate::scenario::section::section!(@fields [c raw m]
            { $(#[$rattr])* } $raw { $(#[$mattr])* } $model $path {} {} {} {} {} $($fields)*);
    };

    // Every key taken: the two structs and the two conversions.
    (@fields [$c:ident $r:ident $m:ident] { $($rhead:tt)* } $raw:ident { $($mhead:tt)* } $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }) => {
        #[::serde_with::skip_serializing_none]
        #[derive(Debug, Clone, ::serde::Deserialize, ::serde::Serialize, ::schemars::JsonSchema)]
        #[serde(deny_unknown_fields)]
        $($rhead)*
        pub struct $raw { $($rf)* }

        $($mhead)*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $model { $($mf)* }

        impl $model {
            /// The keys of `raw` (the table at the path of this section) read and checked as
            /// they declare; the `code` keys and `derived` fields at `Default::default()`, for
            /// validation's code to set.
            #[allow(clippy::default_trait_access)]
            pub(crate) fn from_keys(
                $c: &mut impl $crate::scenario::section::Checks,
                $r: &$raw,
            ) -> Self {
                let _ = (&$c, &$r);
                Self { $($rd)* }
            }

            /// The table as the resolved file writes it: every key, its default filled in.
            // By reference for every section alike, `Copy` ones (`Wave`) too.
            #[allow(clippy::default_trait_access, clippy::wrong_self_convention)]
            pub(crate) fn to_keys(&self) -> $raw {
                let $m = self;
                let _ = &$m;
                $crate::scenario::section::section!(@finish $m $raw { $($wr)* } { $($cu)* })
            }
        }

        impl $crate::scenario::section::Written<$raw> for $model {
            fn written(&self) -> $raw {
                self.to_keys()
            }
        }

        impl $crate::scenario::section::Written<Option<$raw>> for Option<$model> {
            fn written(&self) -> Option<$raw> {
                self.as_ref().map($model::to_keys)
            }
        }
    };

    // The written table: complete, or completed by `finish_keys`.
    (@finish $m:ident $raw:ident { $($wr:tt)* } {}) => {
        $raw { $($wr)* }
    };
    (@finish $m:ident $raw:ident { $($wr:tt)* } { $($cu:ident)+ }) => {{
        let mut raw = $raw { $($wr)* };
        $m.finish_keys(&mut raw);
        raw
    }};

    // `derived name: Type,`
    (@fields $v:tt $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* derived $name:ident : $mty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields $v $rh $raw $mh $model $path
            { $($rf)* }
            { $($mf)* $(#[doc = $doc])* pub $name: $mty, }
            { $($rd)* $name: ::core::default::Default::default(), }
            { $($wr)* }
            { $($cu)* }
            $($rest)*);
    };

    // `code(to_raw) name: RawType => Type,`
    (@fields $v:tt $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        code(to_raw) $name:ident : $rty:ty => $mty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields $v $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])* pub $name: $rty, }
            { $($mf)* $(#[doc = $doc])* pub $name: $mty, }
            { $($rd)* $name: ::core::default::Default::default(), }
            { $($wr)* $name: ::core::default::Default::default(), }
            { $($cu)* $name }
            $($rest)*);
    };

    // `code name: RawType => Type,`
    (@fields [$c:ident $r:ident $m:ident] $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        code $name:ident : $rty:ty => $mty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields [$c $r $m] $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])* pub $name: $rty, }
            { $($mf)* $(#[doc = $doc])* pub $name: $mty, }
            { $($rd)* $name: ::core::default::Default::default(), }
            { $($wr)* $name: <$mty as $crate::scenario::section::Written<$rty>>::written(&$m.$name), }
            { $($cu)* }
            $($rest)*);
    };

    // `code name: RawType,`
    (@fields $v:tt $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        code $name:ident : $rty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields $v $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])* pub $name: $rty, }
            { $($mf)* }
            { $($rd)* }
            { $($wr)* $name: ::core::default::Default::default(), }
            { $($cu)* $name }
            $($rest)*);
    };

    // `degrees name_deg => name,`
    (@fields [$c:ident $r:ident $m:ident] $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        degrees $key:ident => $name:ident, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields [$c $r $m] $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])* pub $key: Option<f64>, }
            { $($mf)* $(#[doc = $doc])* #[doc = ""] #[doc = "In radians (the file gives degrees)."]
              pub $name: f64, }
            { $($rd)* $name: $crate::scenario::section::Checks::number(
                $c, concat!($path, ".", stringify!($key)), $r.$key).to_radians(), }
            { $($wr)* $key: Some($crate::scenario::section::degrees_exact($m.$name)), }
            { $($cu)* }
            $($rest)*);
    };

    // `key => name: Type,`
    (@fields [$c:ident $r:ident $m:ident] $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        $key:ident => $name:ident : $ty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields [$c $r $m] $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])*
              pub $key: Option<<$ty as $crate::scenario::section::Key>::Raw>, }
            { $($mf)* $(#[doc = $doc])* pub $name: $ty, }
            { $($rd)* $name: <$ty as $crate::scenario::section::Key>::read(
                $c, concat!($path, ".", stringify!($key)), $r.$key.clone()), }
            { $($wr)* $key: Some($crate::scenario::section::Key::write(&$m.$name)), }
            { $($cu)* }
            $($rest)*);
    };

    // `name: Type,`
    (@fields [$c:ident $r:ident $m:ident] $rh:tt $raw:ident $mh:tt $model:ident $path:literal
        { $($rf:tt)* } { $($mf:tt)* } { $($rd:tt)* } { $($wr:tt)* } { $($cu:ident)* }
        $(#[doc = $doc:literal])* $(#[schemars $sch:tt])*
        $name:ident : $ty:ty, $($rest:tt)*) => {
        $crate::scenario::section::section!(@fields [$c $r $m] $rh $raw $mh $model $path
            { $($rf)* $(#[doc = $doc])* $(#[schemars $sch])*
              pub $name: Option<<$ty as $crate::scenario::section::Key>::Raw>, }
            { $($mf)* $(#[doc = $doc])* pub $name: $ty, }
            { $($rd)* $name: <$ty as $crate::scenario::section::Key>::read(
                $c, concat!($path, ".", stringify!($name)), $r.$name.clone()), }
            { $($wr)* $name: Some($crate::scenario::section::Key::write(&$m.$name)), }
            { $($cu)* }
            $($rest)*);
    };
}
pub(crate) use section;

/// Declares the structure's tables once: the `[structure]` table of each kind (`RawStructure`)
/// and the `[[structure.parts]]` table of each (`RawPart`), both internally tagged by `kind`.
/// A kind's keys (its shape) are written once for both; the keys every structure has
/// (`friction`, `legs` of a single shape, `motion`: the dynamics and panels) once for every
/// kind; a part's `name` and a built part's turn (`turn`: `rotation_deg`) once for every
/// part. Each kind gives its structure doc, `turned` (a built shape, turned about its
/// position as a part) or `placed` (a mesh, placed by its own keys), its part doc, and the doc
/// of its `position` as a structure's reference point and as a part's. The order of the keys
/// in each table (that of the resolved file): a structure's `position`, its kind's keys,
/// `friction`, `legs`, `motion`; a part's `name`, `position`, its turn, its kind's keys.
///
/// It also gives `RawPart::as_structure` (the part's shape as the structure of its kind, so
/// the shape is checked by the structure's rules) and `RawStructure::into_part` (the shape of
/// a single structure as a part, how a part's shape is written back).
///
/// (Serde's `flatten`, which would share these keys as nested structs, does not go with
/// `deny_unknown_fields`; the tables are written out whole instead, by this macro.)
macro_rules! structure_tables {
    (
        $(#[$sattr:meta])* structure $s:ident;
        $(#[$pattr:meta])* part $p:ident;
        friction { $(#[$frm:meta])* $fr:ident : $frt:ty, }
        legs { $(#[$lgm:meta])* $lg:ident : $lgt:ty, }
        motion { $( $(#[$mom:meta])* $mo:ident : $mot:ty, )* }
        name { $(#[$nmm:meta])* $nm:ident : $nmt:ty, }
        turn { $(#[$tnm:meta])* $tn:ident : $tnt:ty, }
        $($kinds:tt)*
    ) => {
        $crate::scenario::section::structure_tables!(@kinds
            [$s $p
             { $(#[$frm])* $fr: $frt, } { $(#[$lgm])* $lg: $lgt, }
             { $( $(#[$mom])* $mo: $mot, )* }
             { $(#[$nmm])* $nm: $nmt, } { $(#[$tnm])* $tn: $tnt, }
             [$fr $lg $($mo)*] $nm $tn]
            { $(#[$sattr])* } { $(#[$pattr])* } {} {} {} {} $($kinds)*);
    };

    // A built kind (`turned`: its part turns about its position).
    (@kinds [$s:ident $p:ident { $($fr:tt)* } { $($lg:tt)* } { $($mo:tt)* } { $($nm:tt)* }
             { $($tn:tt)* } [$($only:ident)*] $name:ident $turn:ident]
        $sh:tt $ph:tt { $($sv:tt)* } { $($pv:tt)* } { $($asv:tt)* } { $($ipv:tt)* }
        $(#[$kdoc:meta])* kind $k:ident turned $(#[$pdoc:meta])* part_doc {
            $(#[$spos:meta])* structure_position $(#[$ppos:meta])* part_position
            $( $(#[$km:meta])* $key:ident : $kty:ty, )*
        }
        $($rest:tt)*) => {
        $crate::scenario::section::structure_tables!(@kinds
            [$s $p { $($fr)* } { $($lg)* } { $($mo)* } { $($nm)* } { $($tn)* } [$($only)*] $name $turn]
            $sh $ph
            { $($sv)* $(#[$kdoc])* $k {
                $(#[$spos])* position: [f64; 3], $( $(#[$km])* $key: $kty, )* $($fr)* $($lg)* $($mo)*
            }, }
            { $($pv)* $(#[$pdoc])* $k {
                $($nm)* $(#[$ppos])* position: [f64; 3], $($tn)* $( $(#[$km])* $key: $kty, )*
            }, }
            { $($asv)* $p::$k { position, $($key,)* .. } => $s::$k {
                position, $($key,)* $($only: None,)*
            }, }
            { $($ipv)* $s::$k { position, $($key,)* .. } => $p::$k {
                $name, position, $turn, $($key,)*
            }, }
            $($rest)*);
    };

    // A mesh (`placed`: its part is placed by its own keys).
    (@kinds [$s:ident $p:ident { $($fr:tt)* } { $($lg:tt)* } { $($mo:tt)* } { $($nm:tt)* }
             { $($tn:tt)* } [$($only:ident)*] $name:ident $turn:ident]
        $sh:tt $ph:tt { $($sv:tt)* } { $($pv:tt)* } { $($asv:tt)* } { $($ipv:tt)* }
        $(#[$kdoc:meta])* kind $k:ident placed $(#[$pdoc:meta])* part_doc {
            $(#[$spos:meta])* structure_position $(#[$ppos:meta])* part_position
            $( $(#[$km:meta])* $key:ident : $kty:ty, )*
        }
        $($rest:tt)*) => {
        $crate::scenario::section::structure_tables!(@kinds
            [$s $p { $($fr)* } { $($lg)* } { $($mo)* } { $($nm)* } { $($tn)* } [$($only)*] $name $turn]
            $sh $ph
            { $($sv)* $(#[$kdoc])* $k {
                $(#[$spos])* position: [f64; 3], $( $(#[$km])* $key: $kty, )* $($fr)* $($lg)* $($mo)*
            }, }
            { $($pv)* $(#[$pdoc])* $k {
                $($nm)* $(#[$ppos])* position: [f64; 3], $( $(#[$km])* $key: $kty, )*
            }, }
            { $($asv)* $p::$k { position, $($key,)* .. } => $s::$k {
                position, $($key,)* $($only: None,)*
            }, }
            { $($ipv)* $s::$k { position, $($key,)* .. } => $p::$k {
                $name, position, $($key,)*
            }, }
            $($rest)*);
    };

    // The composite, last: the two enums and the two conversions.
    (@kinds [$s:ident $p:ident { $($fr:tt)* } { $($lg:tt)* } { $($mo:tt)* } { $($nm:tt)* }
             { $($tn:tt)* } [$($only:ident)*] $name:ident $turn:ident]
        { $($sh:tt)* } { $($ph:tt)* } { $($sv:tt)* } { $($pv:tt)* } { $($asv:tt)* } { $($ipv:tt)* }
        composite { $(#[$cdoc:meta])* $ck:ident { $($ckeys:tt)* } }) => {
        #[::serde_with::skip_serializing_none]
        #[derive(Debug, Clone, ::serde::Deserialize, ::serde::Serialize, ::schemars::JsonSchema)]
        #[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
        $($sh)*
        pub enum $s {
            $($sv)*
            $(#[$cdoc])* $ck { $($ckeys)* $($fr)* $($mo)* },
        }

        #[::serde_with::skip_serializing_none]
        #[derive(Debug, Clone, ::serde::Deserialize, ::serde::Serialize, ::schemars::JsonSchema)]
        #[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
        $($ph)*
        pub enum $p { $($pv)* }

        impl $p {
            /// The part's shape as the single structure of its kind (its other keys absent),
            /// so that the shape is checked by the same rules.
            pub(crate) fn as_structure(&self) -> $s {
                match self.clone() {
                    $($asv)*
                }
            }
        }

        impl $s {
            /// A single structure's shape as the part `name`, turned by `turn` (a built
            /// shape's `rotation_deg`; a mesh keeps its own); `None` for a composite.
            pub(crate) fn into_part(self, $name: String, $turn: Option<[f64; 3]>) -> Option<$p> {
                let _ = &$turn;
                Some(match self {
                    $($ipv)*
                    $s::$ck { .. } => return None,
                })
            }
        }
    };

}
pub(crate) use structure_tables;
