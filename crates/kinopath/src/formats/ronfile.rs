//! RON scenario files.

use super::LoadError;
use crate::scenario::Scenario;
use std::path::Path;

/// Parses a RON scenario; errors carry the line and column. An optional
/// setting may be given bare (`d_o_max_m: 5.0`) or as `Some(5.0)`.
pub fn parse(path: &Path, text: &str) -> Result<Scenario, LoadError> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options.from_str::<Scenario>(text).map_err(|e| LoadError::Ron {
        path: path.to_owned(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })
}
