//! The error type for bad scene and sensor input.

use std::fmt;

/// A problem with an input file: which file, which field, and what is wrong.
///
/// Displayed as `<file>: <field>: <message>`, or `<file>: <message>` when
/// the problem is not tied to one field (a missing file, malformed JSON), e.g.
///
/// ```text
/// scenes/x.json: shapes[2].radius: expected a positive finite number, got -1
/// scenes/x.json: line 3, column 7: malformed JSON: expected `,` or `}`
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The file the problem is in, as the caller named it.
    pub file: String,
    /// The JSON path of the offending field, e.g. `shapes[2].radius` or
    /// `materials.white.reflectance`; empty when the problem concerns the
    /// whole file (unreadable file, malformed JSON).
    pub field: String,
    /// What is wrong and, where possible, what was expected instead.
    pub message: String,
}

impl InputError {
    /// Creates an error for `file`, at JSON path `field` (may be empty).
    pub fn new(
        file: impl Into<String>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        InputError {
            file: file.into(),
            field: field.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.field, self.message)
        }
    }
}

impl std::error::Error for InputError {}
