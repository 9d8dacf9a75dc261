//! Non-finite number literals in input files: `NaN`, `Infinity`,
//! `-Infinity` (not JSON, but what other programs write) and numbers
//! beyond the f64 range (`1e999`). serde_json stops at them with a syntax
//! error that names a line and a column but no field. [`placeholders`]
//! rewrites each into a string placeholder, so that the document parses
//! and the reader that expects a number there rejects it by its JSON
//! path: `shapes[0].radius: expected a positive finite number, got NaN`.

/// The start of a placeholder string; a NUL, which no input name contains.
const PREFIX: &str = "\u{0}radsense-literal:";

/// The literal a placeholder string stands for, if `s` is one.
pub(crate) fn literal(s: &str) -> Option<&str> {
    s.strip_prefix(PREFIX)
}

/// `text` with every non-finite number literal outside strings replaced
/// by a placeholder string; `None` when there is none (the text's own
/// syntax error stands).
pub(crate) fn placeholders(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut last = 0;
    let mut changed = false;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                // Skip the string, escapes included.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            b'-' | b'+' | b'0'..=b'9' | b'N' | b'I' => {
                let end = token_end(bytes, i);
                let tok = &text[i..end];
                if non_finite(tok) {
                    out.push_str(&text[last..i]);
                    out.push('"');
                    out.push_str("\\u0000radsense-literal:");
                    out.push_str(tok);
                    out.push('"');
                    last = end;
                    changed = true;
                }
                i = end.max(i + 1);
            }
            _ => i += 1,
        }
    }
    if !changed {
        return None;
    }
    out.push_str(&text[last..]);
    Some(out)
}

/// The end of the number-like token starting at `i`.
fn token_end(bytes: &[u8], i: usize) -> usize {
    let mut j = i;
    while j < bytes.len()
        && (bytes[j].is_ascii_alphanumeric() || matches!(bytes[j], b'-' | b'+' | b'.'))
    {
        j += 1;
    }
    j
}

/// Whether `tok` is a non-finite number literal.
fn non_finite(tok: &str) -> bool {
    let bare = tok.trim_start_matches(['-', '+']);
    if bare == "NaN" || bare == "Infinity" {
        return tok.len() - bare.len() <= 1;
    }
    tok.as_bytes()[0] != b'N'
        && tok.as_bytes()[0] != b'I'
        && tok.parse::<f64>().is_ok_and(|x| x.is_infinite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewrites_only_non_finite_literals_outside_strings() {
        let t = r#"{"a": NaN, "b": [1e999, -Infinity, 2.5], "c": "NaN 1e999", "d": -1e-999}"#;
        let p = placeholders(t).expect("rewritten");
        let v: serde_json::Value = serde_json::from_str(&p).expect("parses");
        assert_eq!(literal(v["a"].as_str().expect("a")), Some("NaN"));
        assert_eq!(literal(v["b"][0].as_str().expect("b0")), Some("1e999"));
        assert_eq!(literal(v["b"][1].as_str().expect("b1")), Some("-Infinity"));
        assert_eq!(v["b"][2].as_f64(), Some(2.5));
        assert_eq!(v["c"].as_str(), Some("NaN 1e999"));
        assert_eq!(v["d"].as_f64(), Some(-0.0));
        assert!(placeholders(r#"{"a": 1, "b": "x"}"#).is_none());
    }
}
