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

/// The values a numeric key may take: a lower bound (reached or not), an upper one, or both.
/// A float key must also be finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lowest value, and whether it is allowed itself.
    pub low: Option<(f64, bool)>,
    /// The highest value, and whether it is allowed itself.
    pub high: Option<(f64, bool)>,
}

impl Range {
    /// `low` or more.
    pub const fn at_least(low: f64) -> Range {
        Range { low: Some((low, true)), high: None }
    }

    /// More than 0.
    pub const fn positive() -> Range {
        Range { low: Some((0.0, false)), high: None }
    }

    /// A probability, or a fraction of one: 0 to 1, both allowed.
    pub const fn unit() -> Range {
        Range::at_least(0.0).at_most(1.0)
    }

    /// The same, with `high` the highest value.
    pub const fn at_most(self, high: f64) -> Range {
        Range { high: Some((high, true)), ..self }
    }

    /// The same, with every value below `high`.
    pub const fn below(self, high: f64) -> Range {
        Range { high: Some((high, false)), ..self }
    }

    /// Why `value` is out of the range, as the end of a sentence beginning with the key's name
    /// ("must be at least 1, got 0"); `None` when it is in.
    pub fn refuse(&self, value: f64, float: bool) -> Option<String> {
        if float && !value.is_finite() {
            return Some(format!("must be a finite number, got {value}"));
        }
        let too_low = self.low.is_some_and(|(l, incl)| !(value > l || (incl && value == l)));
        let too_high = self.high.is_some_and(|(h, incl)| !(value < h || (incl && value == h)));
        (too_low || too_high).then(|| {
            if *self == Range::unit() {
                return format!("must be in [0, 1], got {value}");
            }
            let rule = match (too_low, self.low, self.high) {
                (true, Some((l, true)), _) if l == 0.0 && float => "must be 0 or more".into(),
                (true, Some((l, true)), _) => format!("must be at least {l}"),
                (true, Some((0.0, false)), _) => "must be positive".into(),
                (true, Some((l, false)), _) => format!("must be more than {l}"),
                (_, _, Some((h, true))) => format!("must be at most {h}"),
                (_, _, Some((h, false))) => format!("must be below {h}"),
                _ => unreachable!("a bound was crossed"),
            };
            format!("{rule}, got {value}")
        })
    }
}

impl std::fmt::Display for Range {
    /// As `train --help` shows it: "at least 1", "1 to 65536", "positive", "below 1", ...
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if *self == Range::unit() {
            return f.write_str("0 to 1");
        }
        match (self.low, self.high) {
            (Some((l, true)), Some((h, true))) => write!(f, "{l} to {h}"),
            (Some((0.0, false)), None) => f.write_str("positive"),
            (Some((0.0, false)), Some((h, false))) => write!(f, "positive, below {h}"),
            (Some((l, true)), None) => write!(f, "at least {l}"),
            (low, high) => {
                let low =
                    low.map(|(l, incl)| format!("{} {l}", if incl { "from" } else { "above" }));
                let high =
                    high.map(|(h, incl)| format!("{} {h}", if incl { "to" } else { "below" }));
                f.write_str(&[low, high].into_iter().flatten().collect::<Vec<_>>().join(" "))
            }
        }
    }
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
    /// The values it may take, for a numeric key with bounds of its own (its combinations
    /// with other keys are checked apart).
    pub range: Option<Range>,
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

/// Declares every key: `name: Type = presence[(default)][ in (range)][, fixed];` under its doc
/// comment (and any serde attribute of its own), where presence is `required`, `optional` (an
/// `Option`), `default(value)` (written out only when it differs) or `written(value)`, the
/// range is a [`Range`] of the values a numeric key may take, and `fixed` marks a key a
/// resume cannot change. From it: the struct, its serde (a key left out
/// takes [`key_default!`]'s value), and [`KEYS`](super::KEYS).
macro_rules! keys {
    ($(#[doc = $struct_doc:literal])* struct $config:ident; $(
        $(#[doc = $doc:literal])*
        $(#[serde($($serde:tt)*)])?
        $name:ident: $ty:ty = $presence:ident $(($default:expr))? $(in ($range:expr))?
            $(, $fixed:ident)?;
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
                range: key_range!($($range)?),
            },
        )*];
    };
}

macro_rules! key_range {
    () => {
        None
    };
    ($range:expr) => {
        Some($range)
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

pub(crate) use {key_default, key_fixed, key_presence, key_range, keys};

/// The keys as `train --help` lists them: each with what it holds, whether it may be left out
/// and whether a resume may change it, and the first sentence of its doc.
pub fn help(keys: &[Key]) -> String {
    let mut out = String::from(
        "Configuration keys (for --set KEY=VALUE and --config files; `none` unsets an optional \
         key or restores a default):\n",
    );
    for key in keys {
        let mut notes = vec![match (key.choices, key.range) {
            (Some(choices), _) => choices.join(" | "),
            (None, Some(range)) => format!("{}, {range}", key.kind),
            (None, None) => key.kind.to_string(),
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
