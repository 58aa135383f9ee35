//! The pattern kinds of `[pattern] kind = "…"`, registered in one place.
//!
//! A kind is a reader (`spec/pattern/<kind>.rs`: its keys, their checks, the [`PatternSpec`]
//! variant it makes, its element count) and a builder (`build/pattern/<kind>.rs`: that variant →
//! the [`PatternMesh`] of `origami-patterns`). The `[pattern]` table accepts exactly the keys of
//! the kinds listed in [`KINDS`]; the crate docs say how to add one.

use crate::build::pattern as builder;
use crate::error::Result;
use crate::spec::cursor::Cx;
use crate::spec::pattern::{self as reader, PatternTable};
use crate::spec::PatternSpec;
use origami_patterns::PatternMesh;
use std::sync::LazyLock;

/// One pattern kind: how it is read and how it is built.
pub(crate) struct PatternKind {
    /// The `kind` value.
    pub name: &'static str,
    /// Its keys besides `kind`, in the order error messages list them.
    pub keys: &'static [&'static str],
    /// The key blamed when the mesh would exceed [`crate::MAX_ELEMENTS`].
    pub count_key: &'static str,
    /// The reader: the table (kind already checked, no foreign keys) → the validated pattern.
    pub read: fn(&Cx, &PatternTable) -> Result<PatternSpec>,
    /// Plate elements of a pattern of this kind (checked before anything is meshed).
    pub element_count: fn(&PatternSpec) -> u64,
    /// The builder: the validated pattern → its mesh and node sets.
    pub mesh: fn(&PatternSpec) -> Result<PatternMesh>,
}

/// Every pattern kind, in the order `pattern.kind` errors list them.
pub(crate) const KINDS: [PatternKind; 4] = [
    PatternKind {
        name: "plate",
        keys: reader::plate::KEYS,
        count_key: "elements",
        read: reader::plate::read,
        element_count: reader::plate::element_count,
        mesh: builder::plate::mesh,
    },
    PatternKind {
        name: "simple-fold",
        keys: reader::simple_fold::KEYS,
        count_key: "elements_per_facet",
        read: reader::simple_fold::read,
        element_count: reader::simple_fold::element_count,
        mesh: builder::simple_fold::mesh,
    },
    PatternKind {
        name: "miura-ori",
        keys: reader::miura_ori::KEYS,
        count_key: "cells",
        read: reader::miura_ori::read,
        element_count: reader::miura_ori::element_count,
        mesh: builder::miura_ori::mesh,
    },
    PatternKind {
        name: "fold",
        keys: reader::fold::KEYS,
        count_key: "element_size",
        read: reader::fold::read,
        element_count: reader::fold::element_count,
        mesh: builder::fold::mesh,
    },
];

/// Every key of `[pattern]`: `kind`, then each kind's keys in [`KINDS`] order, each once.
pub(crate) fn keys() -> &'static [&'static str] {
    static KEYS: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
        let mut keys = vec!["kind"];
        for key in KINDS.iter().flat_map(|k| k.keys) {
            if !keys.contains(key) {
                keys.push(key);
            }
        }
        keys
    });
    &KEYS
}

/// The kind of a validated pattern.
pub(crate) fn of(spec: &PatternSpec) -> Option<&'static PatternKind> {
    KINDS.iter().find(|k| k.name == spec.kind())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys in the order the one-struct `RawPattern` had them (error hints list them so).
    #[test]
    fn keys_keep_their_order() {
        let want = "kind size elements skew facet_length facet_width fold_angle dihedral_angle elements_per_facet \
                    cells a b gamma zigzag_fold_angle straight_fold_angle facet_inclination height invert file frame \
                    reference element_size unit rigid_fold";
        assert_eq!(keys().join(" "), want);
    }

    /// Names are unique, and a kind's keys do not repeat `kind` or one another.
    #[test]
    fn kinds_are_distinct() {
        for (i, k) in KINDS.iter().enumerate() {
            assert!(KINDS[..i].iter().all(|o| o.name != k.name), "{} twice", k.name);
            assert!(!k.keys.contains(&"kind") && k.keys.contains(&k.count_key), "{}", k.name);
            for (j, key) in k.keys.iter().enumerate() {
                assert!(!k.keys[..j].contains(key), "{}: `{key}` twice", k.name);
            }
        }
    }
}
