//! The `[pattern]` table: its keys are those of the registered pattern kinds
//! ([`crate::pattern_kinds`]); `kind` picks one, whose reader (a file of this folder) reads the
//! rest. A key no kind knows is refused while the TOML is read (as `deny_unknown_fields` would),
//! a key of another kind by [`read`], both naming the key and its line.

pub(crate) mod fold;
pub(crate) mod fold_rigid;
pub(crate) mod miura_ori;
pub(crate) mod plate;
pub(crate) mod simple_fold;

use super::cursor::{Cx, V};
use super::types::PatternSpec;
use super::MAX_ELEMENTS;
use crate::error::Result;
use crate::pattern_kinds::{self, PatternKind};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use toml::{Spanned, Value};

/// The `[pattern]` table as written: a value (or none) for every key of [`pattern_kinds::keys`].
#[derive(Debug)]
pub(crate) struct RawPattern {
    values: Vec<V>,
}

/// One key of `[pattern]`, as its index in [`pattern_kinds::keys`].
struct Key(usize);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("field identifier")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Key, E> {
                let keys = pattern_kinds::keys();
                keys.iter().position(|k| *k == v).map(Key).ok_or_else(|| E::unknown_field(v, keys))
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

impl<'de> Deserialize<'de> for RawPattern {
    /// As `#[derive(Deserialize)] #[serde(deny_unknown_fields)]` on a struct with one optional
    /// field per key would (same errors, same spans), the keys coming from the registry.
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct TableVisitor;
        impl<'de> Visitor<'de> for TableVisitor {
            type Value = RawPattern;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("struct RawPattern")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<RawPattern, A::Error> {
                let keys = pattern_kinds::keys();
                let mut values: Vec<V> = vec![None; keys.len()];
                while let Some(Key(i)) = map.next_key()? {
                    if values[i].is_some() {
                        return Err(de::Error::duplicate_field(keys[i]));
                    }
                    values[i] = Some(map.next_value()?);
                }
                Ok(RawPattern { values })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<RawPattern, A::Error> {
                let n = pattern_kinds::keys().len();
                let mut values = Vec::with_capacity(n);
                for i in 0..n {
                    match seq.next_element::<V>()? {
                        Some(v) => values.push(v),
                        None => {
                            let expected = format!("struct RawPattern with {n} elements");
                            return Err(de::Error::invalid_length(i, &expected.as_str()));
                        }
                    }
                }
                Ok(RawPattern { values })
            }
        }
        d.deserialize_struct("RawPattern", pattern_kinds::keys(), TableVisitor)
    }
}

/// The `[pattern]` table handed to a kind's reader: its line, the kind, the values by key.
pub(crate) struct PatternTable<'a> {
    /// Line of the table.
    pub line: usize,
    /// The kind being read.
    pub kind: &'static str,
    raw: &'a RawPattern,
}

/// What [`PatternTable::get`] gives for a key of no kind (a reader bug, caught by the tests).
static NOT_A_KEY: V = None;

impl<'a> PatternTable<'a> {
    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> &'a V {
        let index = pattern_kinds::keys().iter().position(|k| *k == key);
        debug_assert!(index.is_some(), "`{key}` is no key of a registered pattern kind");
        index.map_or(&NOT_A_KEY, |i| &self.raw.values[i])
    }

    /// The value of `key`, which this kind needs.
    pub fn need(&self, cx: &Cx, key: &str) -> Result<&'a Spanned<Value>> {
        let what = format!("a `{}` pattern needs it", self.kind);
        cx.req(&format!("pattern.{key}"), self.get(key), self.line, &what)
    }
}

/// Read `[pattern]`: the kind, no key of another kind, the kind's reader, the mesh size.
pub(crate) fn read(cx: &Cx, raw: &Spanned<RawPattern>) -> Result<PatternSpec> {
    let line = cx.line(raw);
    let names: Vec<&str> = pattern_kinds::KINDS.iter().map(|k| k.name).collect();
    let kind_v = cx.req("pattern.kind", &raw.get_ref().values[0], line, &names.join(" | "))?;
    let name = cx.choice("pattern.kind", kind_v, &names)?;
    let kind: &PatternKind = pattern_kinds::KINDS.iter().find(|k| k.name == name).expect("a listed kind");
    let present: Vec<(&str, &V)> = pattern_kinds::keys().iter().copied().zip(raw.get_ref().values.iter()).collect();
    let allowed: Vec<&str> = std::iter::once("kind").chain(kind.keys.iter().copied()).collect();
    cx.only("pattern", kind.name, &present, &allowed)?;
    let table = PatternTable { line, kind: kind.name, raw: raw.get_ref() };
    let spec = (kind.read)(cx, &table)?;
    let n = spec.element_count();
    if n > MAX_ELEMENTS {
        let at = table.get(kind.count_key).as_ref().map_or(line, |s| cx.line(s));
        return Err(cx.invalid(
            &format!("pattern.{}", kind.count_key),
            at,
            format!("the mesh would have {n} plate elements; at most {MAX_ELEMENTS} are allowed"),
        ));
    }
    Ok(spec)
}
