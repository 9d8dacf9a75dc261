//! The duplicate-key check of the JSON reader: serde_json's `Value` keeps
//! the last of repeated keys silently, so the text is walked once more and
//! the first repeated key is reported with its JSON path.

use std::collections::HashSet;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};

/// The path segments of the duplicate-key walker, owned.
pub(super) enum OwnedSeg {
    /// An object key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// Walks a JSON document and fails at the first object with a repeated key
/// (serde_json::Value would silently keep the last one). On failure `stack`
/// is left holding the path of the repeated key.
struct DupWalker<'s> {
    stack: &'s mut Vec<OwnedSeg>,
}

impl<'de> DeserializeSeed<'de> for DupWalker<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

/// Visitor methods that accept a scalar.
macro_rules! accept_scalars {
    ($($method:ident($ty:ty)),*) => {
        $(fn $method<E>(self, _: $ty) -> std::result::Result<(), E> {
            Ok(())
        })*
    };
}

impl<'de> Visitor<'de> for DupWalker<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }
    accept_scalars!(
        visit_bool(bool),
        visit_i64(i64),
        visit_u64(u64),
        visit_f64(f64),
        visit_str(&str)
    );
    fn visit_unit<E>(self) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<(), A::Error> {
        for i in 0.. {
            self.stack.push(OwnedSeg::Index(i));
            let more = seq.next_element_seed(DupWalker { stack: self.stack })?;
            self.stack.pop();
            if more.is_none() {
                break;
            }
        }
        Ok(())
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let repeated = !seen.insert(key.clone());
            self.stack.push(OwnedSeg::Key(key));
            if repeated {
                return Err(de::Error::custom("duplicate key"));
            }
            map.next_value_seed(DupWalker { stack: self.stack })?;
            self.stack.pop();
        }
        Ok(())
    }
}

/// The first repeated key of `text` (already known to be valid JSON): the
/// path of the repeated key and serde_json's error (its line and column);
/// the path is empty if the walk failed otherwise.
pub(super) fn first_duplicate(text: &str) -> Option<(Vec<OwnedSeg>, serde_json::Error)> {
    let mut stack = Vec::new();
    let mut de = serde_json::Deserializer::from_str(text);
    let e = (DupWalker { stack: &mut stack })
        .deserialize(&mut de)
        .err()?;
    Some((stack, e))
}
