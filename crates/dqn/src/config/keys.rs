//! How a configuration key is declared: once, in [`keys!`](super) (its doc, type, whether and
//! how it may be left out, whether a resume may change it), and what follows from that
//! declaration: the [`Config`](super::Config) struct, the [`KEYS`](super::KEYS) table that
//! parsing, validation, `--print-config` and `train --help` read, and the value a key left out
//! takes.

use atari_env::Frameskip;

/// Whether a key may be left out of a configuration, and what it means then.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presence {
    /// Every configuration sets it.
    Required,
    /// An `Option`: left out (or `none`) means unset, which its doc says how the run reads.
    Optional,
    /// A key added after the first configurations were written: left out (or `none`), it
    /// takes its default. `written` keys are always written out; the others only when they
    /// differ from their default, so that a configuration at the defaults writes as it did
    /// before they existed.
    Default { written: bool },
}

/// One configuration key, as [`keys!`](super) declares it.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    pub name: &'static str,
    /// Its doc comment, one line per source line.
    pub doc: &'static str,
    pub presence: Presence,
    /// A resume cannot change it: the saved state depends on it.
    pub fixed_on_resume: bool,
    /// It holds a float (an integer given for it is read as one).
    pub float: bool,
    /// The values an enumerated key takes.
    pub choices: Option<&'static [&'static str]>,
    /// What its value is, for `train --help`: "an integer", "a number", ...
    pub kind: &'static str,
}

impl Key {
    /// The first sentence of its doc, on one line.
    pub fn summary(&self) -> String {
        let text = self.doc.lines().map(str::trim).collect::<Vec<_>>().join(" ");
        match text.find(". ") {
            Some(end) => text[..=end].to_string(),
            None => text,
        }
    }

    /// Left out of a table, it takes a value (its default, or unset).
    pub fn may_be_left_out(&self) -> bool {
        self.presence != Presence::Required
    }
}

/// What the declaration needs to know of a key's type.
pub trait KeyValue: Sized {
    /// What a value is, for `train --help`.
    const KIND: &'static str;
    const FLOAT: bool = false;
    const CHOICES: Option<&'static [&'static str]> = None;
    /// The value of a required key before a table is read into it; never used, since a table
    /// without the key is refused first.
    fn placeholder() -> Self;
}

macro_rules! plain_values {
    ($($t:ty: $kind:literal, $float:literal, $placeholder:expr;)+) => {$(
        impl KeyValue for $t {
            const KIND: &'static str = $kind;
            const FLOAT: bool = $float;
            fn placeholder() -> Self {
                $placeholder
            }
        }
    )+};
}

plain_values! {
    String: "text", false, String::new();
    bool: "true or false", false, false;
    u32: "an integer", false, 0;
    u64: "an integer", false, 0;
    usize: "an integer", false, 0;
    f64: "a number", true, 0.0;
    Frameskip: "an integer, or \"low..high\"", false, Frameskip::Fixed(1);
}

impl<T: KeyValue> KeyValue for Option<T> {
    const KIND: &'static str = T::KIND;
    const FLOAT: bool = T::FLOAT;
    const CHOICES: Option<&'static [&'static str]> = T::CHOICES;
    fn placeholder() -> Self {
        None
    }
}

/// The value a key takes when a table leaves it out.
macro_rules! key_default {
    ($ty:ty; required) => {
        <$ty as $crate::config::keys::KeyValue>::placeholder()
    };
    ($ty:ty; optional) => {
        None
    };
    ($ty:ty; default($value:expr)) => {
        $value
    };
    ($ty:ty; written($value:expr)) => {
        $value
    };
}

macro_rules! key_presence {
    (required) => {
        $crate::config::keys::Presence::Required
    };
    (optional) => {
        $crate::config::keys::Presence::Optional
    };
    (default) => {
        $crate::config::keys::Presence::Default { written: false }
    };
    (written) => {
        $crate::config::keys::Presence::Default { written: true }
    };
}

/// Declares every key: `name: Type = presence[(default)][, fixed];` under its doc comment
/// (and any serde attribute of its own), where presence is `required`, `optional` (an
/// `Option`), `default(value)` (written out only when it differs) or `written(value)`, and
/// `fixed` marks a key a resume cannot change. From it: the struct, its serde (a key left out
/// takes [`key_default!`]'s value), and [`KEYS`](super::KEYS).
macro_rules! keys {
    ($(#[doc = $struct_doc:literal])* struct $config:ident; $(
        $(#[doc = $doc:literal])*
        $(#[serde($($serde:tt)*)])?
        $name:ident: $ty:ty = $presence:ident $(($default:expr))? $(, $fixed:ident)?;
    )*) => {
        $(#[doc = $struct_doc])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default = "Config::omitted")]
        pub struct $config {
            $(
                $(#[doc = $doc])*
                $(#[serde($($serde)*)])?
                pub $name: $ty,
            )*
        }

        impl $config {
            /// Every key at the value it takes when a table leaves it out.
            fn omitted() -> Self {
                $config { $($name: key_default!($ty; $presence $(($default))?),)* }
            }
        }

        /// Every key, in the order of [`Config`]'s fields.
        pub const KEYS: &[$crate::config::keys::Key] = &[$(
            $crate::config::keys::Key {
                name: stringify!($name),
                doc: concat!($($doc, "\n"),*),
                presence: key_presence!($presence),
                fixed_on_resume: key_fixed!($($fixed)?),
                float: <$ty as $crate::config::keys::KeyValue>::FLOAT,
                choices: <$ty as $crate::config::keys::KeyValue>::CHOICES,
                kind: <$ty as $crate::config::keys::KeyValue>::KIND,
            },
        )*];
    };
}

macro_rules! key_fixed {
    () => {
        false
    };
    (fixed) => {
        true
    };
}

pub(crate) use {key_default, key_fixed, key_presence, keys};

/// The keys as `train --help` lists them: each with what it holds, whether it may be left out
/// and whether a resume may change it, and the first sentence of its doc.
pub fn help(keys: &[Key]) -> String {
    let mut out = String::from(
        "Configuration keys (for --set KEY=VALUE and --config files; `none` unsets an optional \
         key or restores a default):\n",
    );
    for key in keys {
        let mut notes = vec![match key.choices {
            Some(choices) => choices.join(" | "),
            None => key.kind.to_string(),
        }];
        match key.presence {
            Presence::Required => {}
            Presence::Optional => notes.push("optional".into()),
            Presence::Default { .. } => notes.push("has a default".into()),
        }
        if key.fixed_on_resume {
            notes.push("fixed on resume".into());
        }
        out.push_str(&format!("  {} ({})\n      {}\n", key.name, notes.join("; "), key.summary()));
    }
    out
}
