//! Project automation, run as `cargo xtask <command>`.
//!
//! - `cargo xtask layers`: checks that every kinopath crate depends only on
//!   crates below it in the pipeline, and that inside each crate no module
//!   imports one that imports it back (the layering invariants of
//!   `docs/ARCHITECTURE.md`; see [`modules`]).
//! - `cargo xtask sweep [FIRST LAST]`: plans `random-100:SEED` for every seed
//!   from FIRST to LAST (default 0 to 99) and prints one line per seed and a
//!   summary: how many were solved, the expansions, and why any failed.
//! - `cargo xtask bench [--repeats N] [--seeds A-B] [--sides A,B,…]`: the
//!   paper's Tables 1 and 2 on this machine beside the paper's figures, the
//!   field's time against grid size on 1 and 2 threads, and re-planning on a
//!   warm field; writes `target/bench/bench.json` (see [`bench`](mod@bench)).

//! - `cargo xtask tpcap [--repeats N]`: plans the 20 TPCAP parking cases and
//!   judges them as the competition does (see [`tpcap`]); writes
//!   `target/bench/tpcap.json`.

//! - `cargo xtask realmaps [--pairs N] [--seed S] [--maps DIR,…]`: plans
//!   certainly solvable pairs on real SLAM maps and Nav2's benchmark maps
//!   for three vehicles (see [`realmaps`]); writes `target/bench/realmaps.json`
//!   and, run over every map and vehicle with `--write-docs`, the table in
//!   `docs/benchmarks.md`.

//! - `cargo xtask drive [--no-variants] [--controller C]`: how exactly the simulated drive
//!   ends on the goal, on TPCAP's cases and their turned and mirrored
//!   variants, `parking` and the depot's other 23 bays, and `random-100`
//!   (see [`drive`]).

//! - `cargo xtask python [--python PATH]`: the Python bindings' overhead
//!   planning `parking`, against the pipeline run natively (see [`python`]);
//!   needs the bindings installed in that Python.

//! - `--write-docs` after `bench`, `tpcap`, `realmaps`, `drive` or `python` also
//!   writes its tables into their section of `docs/benchmarks.md`, with the
//!   command, revision, machine and threads at its head (default settings
//!   only); a test holds the committed tables to each command's format.

//! - `cargo xtask soak [--cases N]`: plans N random soak worlds (default
//!   2000) and counts found / no path / errors, listing any violation.

mod bench;
mod drive;
mod modules;
mod python;
mod realmaps;
mod report;
mod tpcap;

use anyhow::{Context, Result, bail};
use std::process::Command;

/// What `cargo xtask --help` (or any command given `--help`) prints.
const USAGE: &str = "usage:
  cargo xtask layers
  cargo xtask sweep [FIRST LAST]
  cargo xtask bench [--repeats N] [--seeds A-B] [--sides A,B,…] [--write-docs]
  cargo xtask tpcap [--repeats N] [--write-docs]
  cargo xtask drive [--no-variants] [--controller pid|rear-wheel-feedback] [--write-docs]
  cargo xtask realmaps [--pairs N] [--seed S] [--maps DIR_OR_YAML,…] [--buildings A-B] [--only NAME] [--vehicle PRESET] [--write-docs]
  (--write-docs: also write the tables into docs/benchmarks.md; default settings only)
  cargo xtask python [--python PATH] [--write-docs]
  cargo xtask soak [--cases N]";

/// The pipeline from the bottom up. A crate may depend only on crates earlier
/// in this list.
const LAYERS: [&str; 10] = [
    "kinopath-vehicle-model",
    "kinopath-grid",
    "kinopath-voronoi-field",
    "kinopath-collision",
    "kinopath-hybrid-astar",
    "kinopath-smoother",
    "kinopath-velocity-profile",
    "kinopath-tracker",
    "kinopath",
    "kinopath-cli",
];

/// The workspace's internal dependency edges, `(from, to)`, from `cargo metadata`.
fn internal_edges() -> Result<Vec<(String, String)>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .output()
        .context("running cargo metadata")?;
    if !output.status.success() {
        bail!("cargo metadata failed: {}", String::from_utf8_lossy(&output.stderr));
    }
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).context("parsing cargo metadata")?;
    let packages = metadata["packages"].as_array().context("cargo metadata has no packages")?;
    let names: Vec<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    let mut edges = Vec::new();
    for p in packages {
        let from = p["name"].as_str().unwrap_or_default();
        for d in p["dependencies"].as_array().into_iter().flatten() {
            let to = d["name"].as_str().unwrap_or_default();
            // Dev-dependencies may reach up (tests of a low crate may use the
            // facade's fixtures loader); normal and build edges may not.
            if names.contains(&to) && d["kind"].as_str() != Some("dev") {
                edges.push((from.to_owned(), to.to_owned()));
            }
        }
    }
    Ok(edges)
}

/// Every edge that breaks the layering, as a message.
fn layering_violations(edges: &[(String, String)]) -> Vec<String> {
    let rank = |name: &str| LAYERS.iter().position(|l| *l == name);
    let mut problems = Vec::new();
    for (from, to) in edges {
        if from == "xtask" {
            continue;
        }
        let problem = match (rank(from), rank(to)) {
            (Some(a), Some(b)) if b < a => continue,
            (Some(_), Some(_)) => format!("{from} depends on {to}, which is not below it in the pipeline"),
            (None, _) => format!("{from} is not in the layer list of xtask (add it where it belongs)"),
            (_, None) => format!("{from} depends on {to}, which is not a pipeline crate"),
        };
        problems.push(problem);
    }
    problems
}

fn layers() -> Result<()> {
    let mut problems = layering_violations(&internal_edges()?);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    problems.extend(modules::workspace_circles(&root)?.into_iter().map(|c| format!("module circle in {c}")));
    if problems.is_empty() {
        println!(
            "layering ok: every crate depends only on crates below it, and no module imports one that imports it back"
        );
        Ok(())
    } else {
        bail!("layering broken:\n  {}", problems.join("\n  "))
    }
}

fn sweep(first: u64, last: u64) -> Result<()> {
    let (mut found, mut expansions, mut times) = (0usize, Vec::new(), Vec::new());
    let mut failures = Vec::new();
    println!("seed  status            expanded  length_m  field_ms  heur_ms  search_ms");
    for seed in first..=last {
        let world = kinopath::load_world(&format!("random-100:{seed}"), &kinopath::LoadOptions::default())?;
        let outcome = kinopath::pipeline::run(&world)?;
        let report = kinopath::report::PlanJson::new(&world, &outcome);
        let t = outcome.timings;
        println!(
            "{seed:4}  {:16}  {:8}  {:8.1}  {:8.2}  {:7.2}  {:9.2}",
            report.status,
            report.search.expanded,
            report.search.length_m.unwrap_or(f64::NAN),
            t.field * 1e3,
            t.heuristic * 1e3,
            t.search * 1e3
        );
        if outcome.result.is_ok() {
            found += 1;
            expansions.push(report.search.expanded);
            times.push(t.search);
        } else {
            failures.push(format!("seed {seed}: {}", report.message));
        }
    }
    expansions.sort_unstable();
    times.sort_by(f64::total_cmp);
    let n = last - first + 1;
    println!("solved {found} of {n}");
    if let (Some(&med), Some(&max)) = (expansions.get(expansions.len() / 2), expansions.last()) {
        println!("expansions: median {med}, max {max}");
        println!(
            "search time: median {:.2} ms, max {:.2} ms",
            times[times.len() / 2] * 1e3,
            times[times.len() - 1] * 1e3
        );
    }
    for f in &failures {
        println!("failed: {f}");
    }
    Ok(())
}

/// The only option of `cargo xtask COMMAND [FLAG N]`: N, a whole number ≥ 1,
/// or `default` when there is none.
fn count_option(args: &[String], command: &str, flag: &str, default: u64) -> Result<u64> {
    match args.get(1..) {
        Some([given, n]) if given == flag => {
            n.parse().ok().filter(|&c| c > 0).with_context(|| format!("{flag} `{n}`: expected a whole number ≥ 1"))
        }
        Some([]) | None => Ok(default),
        Some(other) => bail!("cargo xtask {command}: unexpected arguments {other:?} (expected {flag} N)"),
    }
}

/// Plans `cases` soak worlds and reports the counts; fails on any violation or error.
fn soak(cases: u64) -> Result<()> {
    use kinopath::soak::{SoakOutcome, check_timed};
    let started = std::time::Instant::now();
    let (mut found, mut errors, mut violations) = (0usize, Vec::new(), Vec::new());
    let mut no_path: std::collections::BTreeMap<&'static str, usize> = std::collections::BTreeMap::new();
    // The budgeted part of each query (heuristic, search, smoothing) over its budget.
    let mut budget_use: Vec<(f64, u64)> = Vec::new();
    for seed in 0..cases {
        let scenario = kinopath::generate::soak(seed);
        // The query budget bounds heuristic, search and smoothing together.
        let budget = scenario.planner.query_budget_s;
        let (outcome, spent) = check_timed(&scenario);
        budget_use.extend(spent.map(|s| (s / budget, seed)));
        match outcome {
            SoakOutcome::Found => found += 1,
            SoakOutcome::NoPath(why) => *no_path.entry(why).or_default() += 1,
            SoakOutcome::Invalid(e) | SoakOutcome::Error(e) => errors.push(format!("soak:{seed}: {e}")),
            SoakOutcome::Violation(v) => violations.push(v),
        }
    }
    println!(
        "{cases} cases in {:.0} s: {found} found, {} without a path, {} errors, {} violations",
        started.elapsed().as_secs_f64(),
        no_path.values().sum::<usize>(),
        errors.len(),
        violations.len()
    );
    for (why, n) in &no_path {
        println!("  {why}: {n}");
    }
    budget_use.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(&(worst, seed)) = budget_use.last() {
        let ratios: Vec<f64> = budget_use.iter().map(|(r, _)| *r).collect();
        let over = ratios.iter().filter(|&&r| r > 1.0).count();
        let over_a_tenth = ratios.iter().filter(|&&r| r > 1.1).count();
        println!(
            "  query budget: median {:.1} % used, p99 {:.1} %, {over} queries over it, {over_a_tenth} by more than 10 %, worst {:.1} % (soak:{seed})",
            100.0 * report::quantile(&ratios, 0.5),
            100.0 * report::quantile(&ratios, 0.99),
            100.0 * worst
        );
    }
    for line in errors.iter().chain(&violations) {
        println!("  {line}");
    }
    if errors.is_empty() && violations.is_empty() { Ok(()) } else { bail!("the soak found problems") }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return Ok(());
    }
    // The measured tables go into docs/benchmarks.md only when asked.
    let write_docs = args.iter().any(|a| a == "--write-docs");
    let args: Vec<String> = args.into_iter().filter(|a| a != "--write-docs").collect();
    match args.first().map(String::as_str) {
        Some("layers") => layers(),
        Some("sweep") => {
            let num = |i: usize, default: u64| -> Result<u64> {
                args.get(i)
                    .map_or(Ok(default), |a| a.parse().with_context(|| format!("seed `{a}` is not a whole number")))
            };
            sweep(num(1, 0)?, num(2, 99)?)
        }
        Some("bench") => bench::run(&bench::Settings::parse(&args[1..])?, write_docs),
        Some("soak") => soak(count_option(&args, "soak", "--cases", 2000)?),
        Some("drive") => drive::run(&drive::Settings::parse(&args[1..])?, write_docs),
        Some("python") => python::run(&python::Settings::parse(&args[1..])?, write_docs),
        Some("realmaps") => realmaps::run(&realmaps::Settings::parse(&args[1..])?, write_docs),
        Some("tpcap") => {
            let repeats = count_option(&args, "tpcap", "--repeats", tpcap::DEFAULT_REPEATS)?;
            tpcap::run(repeats, write_docs)
        }
        _ => bail!("{USAGE}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text between a section's markers in the committed file.
    fn committed(name: &str) -> String {
        let text =
            std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(report::DOCS))
                .unwrap();
        let (open, close) = (format!("<!-- {name} -->"), format!("<!-- /{name} -->"));
        let a = text.find(&open).unwrap_or_else(|| panic!("{} has no `{name}` section", report::DOCS));
        let b = text.find(&close).unwrap_or_else(|| panic!("{}'s `{name}` section is not closed", report::DOCS));
        text[a + open.len()..b].to_owned()
    }

    #[test]
    fn the_committed_tables_are_in_their_commands_format() {
        for section in [&realmaps::SECTION, &drive::SECTION, &tpcap::SECTION, &bench::SECTION, &python::SECTION] {
            let text = committed(section.name);
            let regenerate = format!("regenerate it with `cargo xtask {} --write-docs`", section.name);
            assert!(text.trim_start().starts_with(section.title), "`{}`: heading changed; {regenerate}", section.name);
            let head = format!("`cargo xtask {} --write-docs` at ", section.name);
            assert!(
                text.contains(&head) && text.contains("threads"),
                "`{}`: the command, machine and threads are missing from its head; {regenerate}",
                section.name
            );
            let mut from = 0;
            for header in section.headers {
                let at = text[from..].find(header).unwrap_or_else(|| {
                    panic!("`{}`: the table header `{header}` is not in the committed file; {regenerate}", section.name)
                });
                from += at + header.len();
            }
        }
    }

    #[test]
    fn workspace_respects_the_layering() {
        let edges = internal_edges().unwrap();
        assert!(
            edges.iter().any(|(f, t)| f == "kinopath" && t == "kinopath-grid"),
            "expected the facade to use the grid: {edges:?}"
        );
        let problems = layering_violations(&edges);
        assert!(problems.is_empty(), "{problems:#?}");
    }

    /// The README's library example is the facade's front-page example,
    /// which its doc tests compile and run.
    #[test]
    fn the_readme_example_is_the_facades_doc_test() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let read = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
        let rust_block = |text: &str| {
            let a = text.find("```rust\n").expect("a ```rust block");
            let b = a + text[a..].find("\n```\n").expect("its end");
            text[a..b].to_owned()
        };
        assert_eq!(
            rust_block(&read("README.md")),
            rust_block(&read("crates/kinopath/README.md")),
            "README.md's library example must be crates/kinopath/README.md's, word for word"
        );
    }

    /// Every figure in the README's results table is in docs/benchmarks.md:
    /// a table regenerated there is copied into the README too.
    #[test]
    fn the_readme_figures_are_the_measured_ones() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
        let measured = std::fs::read_to_string(root.join(report::DOCS)).unwrap();
        let results = &readme[readme.find("## Results").expect("a Results section")..];
        let results = &results[..results[3..].find("\n## ").map_or(results.len(), |i| i + 3)];
        let rows: Vec<&str> =
            results.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| benchmark")).collect();
        assert!(rows.len() >= 4, "the README's results table has {} rows", rows.len());
        for row in rows {
            let figure = row.split('|').nth(2).unwrap_or_default();
            let numbers = figure
                .split(|c: char| !(c.is_ascii_digit() || c == '.'))
                .filter(|t| t.chars().any(|c| c.is_ascii_digit()));
            for n in numbers.map(|t| t.trim_matches('.')) {
                assert!(measured.contains(n), "README figure {n} ({row}) is not in {}; copy the new one", report::DOCS);
            }
        }
    }

    /// Each package ships the licence (crates.io packages hold only what is in
    /// their folder): a copy of the workspace's, byte for byte.
    #[test]
    fn every_package_ships_the_workspace_licence() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let licence = std::fs::read(root.join("LICENSE")).unwrap();
        for entry in std::fs::read_dir(root.join("crates")).unwrap() {
            let dir = entry.unwrap().path();
            let copy = std::fs::read(dir.join("LICENSE"))
                .unwrap_or_else(|_| panic!("{} has no LICENSE; copy the workspace's", dir.display()));
            assert!(copy == licence, "{}/LICENSE differs from the workspace's LICENSE", dir.display());
        }
    }

    #[test]
    fn an_upward_edge_is_caught() {
        let edges = vec![
            ("kinopath-grid".to_owned(), "kinopath".to_owned()),
            ("kinopath-grid".to_owned(), "kinopath-vehicle-model".to_owned()),
        ];
        let problems = layering_violations(&edges);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].contains("kinopath-grid depends on kinopath"));
        let unknown = vec![("kinopath-new".to_owned(), "kinopath-grid".to_owned())];
        assert_eq!(layering_violations(&unknown).len(), 1);
    }
}
