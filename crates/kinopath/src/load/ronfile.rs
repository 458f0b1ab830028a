//! RON scenario files.

use super::LoadError;
use crate::scenario::Scenario;
use std::path::Path;

/// Parses a RON scenario; errors carry the line and column.
pub fn parse(path: &Path, text: &str) -> Result<Scenario, LoadError> {
    ron::from_str::<Scenario>(text).map_err(|e| LoadError::Ron {
        path: path.to_owned(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: e.code.to_string(),
    })
}
