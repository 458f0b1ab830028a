//! `cargo xtask layers`, inside each crate: no module imports a sibling that
//! imports it back, directly or through others.
//!
//! A module's imports are the `crate::…` and `super::…` paths in its file,
//! comments and strings left out, cut to the longest prefix that names a
//! module file of the crate. An edge between a module and its own parent or
//! child is not a circle: a parent declares and re-exports its children, and
//! a child may use what its parent holds for all of them. Every other edge
//! joins the two ancestors that are siblings under their common parent, and
//! the graph of siblings under each parent must have no cycle.

use anyhow::{Context, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module's path from its crate's root: `[]` for `lib.rs`, `["search",
/// "config"]` for `search/config.rs`.
type ModPath = Vec<String>;

/// The module each `.rs` file under `src` is, with its text.
fn module_files(src: &Path) -> Result<Vec<(ModPath, String)>> {
    let mut out = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))? {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel: PathBuf = path.strip_prefix(src)?.with_extension("");
                let mut parts: ModPath = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
                if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main")
                    || parts.last().is_some_and(|p| p == "mod")
                {
                    parts.pop();
                }
                let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
                out.push((parts, text));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// `text` without comments and string literals, which may name paths that
/// are not imports.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_string = false;
        let mut escaped = false;
        let mut prev = ' ';
        for c in line.chars() {
            if in_string {
                if escaped {
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == '"' {
                    in_string = false;
                }
                continue;
            }
            if c == '/' && prev == '/' {
                out.pop();
                break;
            }
            if c == '"' {
                in_string = true;
                out.push(' ');
            } else {
                out.push(c);
            }
            prev = c;
        }
        out.push('\n');
    }
    out
}

/// The module paths `code` names from module `at`: each `crate::a::b` and
/// `super::a`, with the first names of a `{…}` group taken one by one.
fn named_paths(code: &str, at: &[String]) -> Vec<ModPath> {
    let ident = |s: &str| s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>();
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let text: String = bytes.iter().collect();
    for (start, anchor) in [("crate::", true), ("super::", false)] {
        let mut from = 0;
        while let Some(i) = text[from..].find(start).map(|i| i + from) {
            from = i + start.len();
            let before = text[..i].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let mut base: ModPath = if anchor { Vec::new() } else { at[..at.len().saturating_sub(1)].to_vec() };
            let mut rest = &text[from..];
            // `super::super::…` climbs further.
            while !anchor && rest.starts_with("super::") {
                base.pop();
                rest = &rest["super::".len()..];
            }
            let mut heads = Vec::new();
            if let Some(group) = rest.strip_prefix('{') {
                let mut depth = 0;
                let mut item = String::new();
                for c in group.chars() {
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => break,
                        '}' => depth -= 1,
                        ',' if depth == 0 => {
                            heads.push(std::mem::take(&mut item));
                            continue;
                        }
                        _ => {}
                    }
                    item.push(c);
                }
                heads.push(item);
            } else {
                heads.push(rest.to_owned());
            }
            for head in heads {
                let mut path = base.clone();
                let mut rest = head.trim_start();
                loop {
                    let name = ident(rest);
                    if name.is_empty() || name == "self" {
                        break;
                    }
                    rest = &rest[name.len()..];
                    path.push(name);
                    match rest.strip_prefix("::") {
                        Some(r) => rest = r,
                        None => break,
                    }
                }
                out.push(path);
            }
        }
    }
    out
}

/// Depth-first search from `node`: a grey (1) node met again closes a cycle,
/// which is added to `found` as the modules from that node round to it.
fn visit<'a>(
    node: &'a str,
    graph: &'a BTreeMap<String, BTreeSet<String>>,
    colour: &mut BTreeMap<&'a str, u8>,
    trail: &mut Vec<&'a str>,
    found: &mut Vec<Vec<String>>,
) {
    colour.insert(node, 1);
    trail.push(node);
    for next in graph.get(node).into_iter().flatten() {
        match colour.get(next.as_str()) {
            Some(1) => {
                let from = trail.iter().position(|n| *n == next).unwrap_or(0);
                let mut cycle: Vec<String> = trail[from..].iter().map(|s| (*s).to_owned()).collect();
                cycle.push(next.clone());
                found.push(cycle);
            }
            Some(_) => {}
            None => visit(next, graph, colour, trail, found),
        }
    }
    trail.pop();
    colour.insert(node, 2);
}

/// Every cycle among sibling modules of one crate, as messages naming the
/// modules in order.
pub(crate) fn circles(files: &[(ModPath, String)]) -> Vec<String> {
    let modules: BTreeSet<&ModPath> = files.iter().map(|(m, _)| m).collect();
    // Edges between siblings, keyed by their parent.
    let mut edges: BTreeMap<ModPath, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (at, text) in files {
        for mut target in named_paths(&code_of(text), at) {
            while !target.is_empty() && !modules.contains(&target) {
                target.pop();
            }
            let common = at.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common == at.len() || common == target.len() {
                continue;
            }
            edges
                .entry(at[..common].to_vec())
                .or_default()
                .entry(at[common].clone())
                .or_default()
                .insert(target[common].clone());
        }
    }
    let mut found = Vec::new();
    for (parent, graph) in &edges {
        let mut colour: BTreeMap<&str, u8> = BTreeMap::new();
        let mut trail: Vec<&str> = Vec::new();
        let mut cycles = Vec::new();
        for node in graph.keys() {
            if !colour.contains_key(node.as_str()) {
                visit(node, graph, &mut colour, &mut trail, &mut cycles);
            }
        }
        let scope = if parent.is_empty() { "the crate root".to_owned() } else { parent.join("::") };
        for cycle in cycles {
            found.push(format!("under {scope}: {}", cycle.join(" → ")));
        }
    }
    found
}

/// The module circles of every crate under `crates/` and of `xtask`.
pub(crate) fn workspace_circles(root: &Path) -> Result<Vec<String>> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))?
        .filter_map(|e| e.ok().map(|e| e.path().join("src")))
        .filter(|p| p.is_dir())
        .collect();
    dirs.push(root.join("xtask/src"));
    dirs.sort();
    let mut out = Vec::new();
    for src in dirs {
        let name =
            src.parent().and_then(Path::file_name).map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        out.extend(circles(&module_files(&src)?).into_iter().map(|c| format!("{name}: {c}")));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(path: &[&str], text: &str) -> (ModPath, String) {
        (path.iter().map(|s| (*s).to_owned()).collect(), text.to_owned())
    }

    #[test]
    fn a_circle_through_three_siblings_is_found_and_a_line_is_not() {
        let files = vec![
            file(&[], "mod a; mod b; mod c; pub use a::A;"),
            file(&["a"], "use crate::b::B;"),
            file(&["b"], "use crate::{c::C, d::D};"),
            file(&["c"], "// use crate::a::A; in a comment\nfn f() { let _ = \"crate::a\"; super::a::A::new(); }"),
        ];
        let found = circles(&files);
        assert_eq!(found, vec!["under the crate root: a → b → c → a".to_owned()], "{found:?}");
        let line = vec![file(&["a"], "use crate::b::B;"), file(&["b"], "use crate::c::C;"), file(&["c"], "")];
        assert!(circles(&line).is_empty());
    }

    #[test]
    fn parents_and_children_may_name_each_other() {
        let files = vec![
            file(&[], "mod s;"),
            file(&["s"], "mod x; mod y; pub use x::X; struct Shared;"),
            file(&["s", "x"], "use super::Shared; use super::y::Y;"),
            file(&["s", "y"], "use super::Shared;"),
        ];
        assert!(circles(&files).is_empty());
        let nested =
            vec![file(&["s"], ""), file(&["s", "x"], "use super::y::Y;"), file(&["s", "y"], "use crate::s::x::X;")];
        assert_eq!(circles(&nested), vec!["under s: x → y → x".to_owned()]);
    }

    #[test]
    fn no_crate_has_a_module_circle() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let found = workspace_circles(&root).unwrap();
        assert!(found.is_empty(), "module circles:\n{}", found.join("\n"));
    }
}
