//! What the benchmark commands share: quantiles of measurements, and writing
//! a measured table into its section of `docs/benchmarks.md`.

use anyhow::{Context, Result, bail};
use serde_json::json;
use std::path::Path;

/// Where the measured tables go.
pub(crate) const DOCS: &str = "docs/benchmarks.md";

/// A section of [`DOCS`] and the format its command writes: the heading
/// and the header line of each of its tables. The committed file is held
/// to them by a test, so a table whose layout changed is regenerated
/// rather than left to disagree with its command.
pub(crate) struct Section {
    /// The `cargo xtask` command, and the section's marker in the file.
    pub name: &'static str,
    /// The section's Markdown heading.
    pub title: &'static str,
    /// Each table's header line (or its start), in order.
    pub headers: &'static [&'static str],
}

impl Section {
    /// How the section was made, for its first line: the command, the
    /// revision, the compiler, the CPU and the threads.
    pub(crate) fn head(&self, threads: usize) -> String {
        let m = machine();
        let field = |k: &str| m[k].as_str().unwrap_or("?").to_owned();
        format!(
            "`cargo xtask {} --write-docs` at {} ({}, {}), a rayon pool of {threads} threads",
            self.name,
            field("git"),
            field("rustc"),
            field("cpu")
        )
    }

    /// Writes `text` as this section of [`DOCS`], when `write_docs`; a run
    /// with other than the default settings does not stand for the table.
    pub(crate) fn write(&self, write_docs: bool, default_settings: bool, text: &str) -> Result<()> {
        if !write_docs {
            return Ok(());
        }
        if !default_settings {
            bail!("--write-docs: the `{}` tables stand for the default settings; drop the other options", self.name);
        }
        write_section(Path::new(DOCS), self.name, text)?;
        println!("wrote the `{}` section of {DOCS}", self.name);
        Ok(())
    }
}

/// The revision, the compiler and the CPU a measurement was made with.
pub(crate) fn machine() -> serde_json::Value {
    let run = |cmd: &str, args: &[&str]| {
        std::process::Command::new(cmd)
            .args(args)
            .output()
            .ok()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
            .unwrap_or_default()
    };
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_default();
    // Dirty by changes other than the tables being written.
    let changed = run("git", &["status", "--porcelain", "--untracked-files=no", "--", ".", &format!(":!{DOCS}")]);
    let git = run("git", &["describe", "--always"]) + if changed.is_empty() { "" } else { "-dirty" };
    json!({ "git": git, "rustc": run("rustc", &["--version"]), "cpu": cpu })
}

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
