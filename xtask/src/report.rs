//! What the benchmark commands share: quantiles of measurements, and writing
//! a measured table into its section of `docs/benchmarks.md`.

use anyhow::{Context, Result};
use std::path::Path;

/// The `q` quantile (nearest rank) of values already sorted; NaN when there are none.
pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1]
}

/// Writes `text` as the section `name` of the Markdown file at `path`: between
/// `<!-- name -->` and `<!-- /name -->`, added at the end when it is not there.
pub(crate) fn write_section(path: &Path, name: &str, text: &str) -> Result<()> {
    let (open, close) = (format!("<!-- {name} -->"), format!("<!-- /{name} -->"));
    let old = std::fs::read_to_string(path).unwrap_or_else(|_| {
        "# Benchmarks\n\nMeasured tables, each written by the `cargo xtask` command that measures it; do not edit them by hand.\n".to_owned()
    });
    let section = format!("{open}\n{text}{close}\n");
    let new = match (old.find(&open), old.find(&close)) {
        (Some(a), Some(b)) if b > a => {
            format!("{}{section}{}", &old[..a], old[b + close.len()..].trim_start_matches('\n'))
        }
        _ => format!("{}\n\n{section}", old.trim_end()),
    };
    std::fs::write(path, new).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_is_replaced_in_place_and_added_when_missing() {
        let path = std::env::temp_dir().join(format!("kinopath-xtask-{}-bench.md", std::process::id()));
        std::fs::write(&path, "# B\n\n<!-- a -->\nold\n<!-- /a -->\ntail\n").unwrap();
        write_section(&path, "a", "new\n").unwrap();
        write_section(&path, "b", "other\n").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "# B\n\n<!-- a -->\nnew\n<!-- /a -->\ntail\n\n<!-- b -->\nother\n<!-- /b -->\n");
    }
}
