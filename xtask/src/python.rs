//! `cargo xtask python`: what the Python bindings cost over the Rust
//! pipeline, planning `parking`.
//!
//! In blocks taken in turn, this process plans `parking` natively
//! (`pipeline::run` and the `plan.json` report, what `kinopath.plan` does)
//! and the bindings' benchmark script plans it from Python
//! (`crates/python/benches/overhead.py`), which also reads the pipeline's
//! own total inside each Python call. The binding's overhead is the Python
//! wall time less that total, run by run.

use crate::report::{Section, quantile};
use anyhow::{Context, Result, bail};
use kinopath::report::PlanJson;
use kinopath::{LoadOptions, pipeline};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

/// Blocks of each kind, taken in turn.
const BLOCKS: usize = 6;
/// Runs in each block.
const RUNS: usize = 11;
/// Threads of the rayon pool, as the Python module's (the machine's 2 cores).
const THREADS: usize = 2;

/// The section of `docs/benchmarks.md` this command writes.
pub(crate) const SECTION: Section = Section {
    name: "python",
    title: "## Python bindings",
    headers: &["| planning `parking` | median ms | against native Rust |"],
};

/// Options of `cargo xtask python`.
#[derive(Debug, PartialEq)]
pub struct Settings {
    /// The Python with `kinopath` installed.
    pub python: String,
}

impl Settings {
    /// Parses `[--python PATH]`; the default is `$KINOPATH_PYTHON`, else `python3`.
    pub fn parse(args: &[String]) -> Result<Self> {
        let mut settings = Settings { python: std::env::var("KINOPATH_PYTHON").unwrap_or_else(|_| "python3".into()) };
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            match arg.as_str() {
                "--python" => settings.python.clone_from(it.next().context("--python needs a path")?),
                other => bail!("cargo xtask python: unknown option `{other}` (expected --python PATH)"),
            }
        }
        Ok(settings)
    }
}

/// One block of the Python script's runs: wall times and the pipeline's own totals, s.
fn python_block(python: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let output = Command::new(python)
        .args(["crates/python/benches/overhead.py", &RUNS.to_string(), "--json", "--samples"])
        .output()
        .with_context(|| format!("running {python}; install the bindings first (pip install ./crates/python)"))?;
    if !output.status.success() {
        bail!("{python} crates/python/benches/overhead.py failed:\n{}", String::from_utf8_lossy(&output.stderr));
    }
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).context("reading the script's JSON")?;
    let column = |key: &str| -> Result<Vec<f64>> {
        summary[key]
            .as_array()
            .with_context(|| format!("the script's JSON has no `{key}`"))?
            .iter()
            .map(|v| v.as_f64().context("a sample that is not a number"))
            .collect()
    };
    Ok((column("python_s")?, column("rust_s")?))
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    quantile(&values, 0.5)
}

/// Measures and prints the table (and writes it with `--write-docs`).
pub fn run(settings: &Settings, write_docs: bool) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(THREADS).build().context("building the rayon pool")?;
    let world = kinopath::load_world("parking", &LoadOptions::default())?;
    let native_once = || -> Result<f64> {
        let t = Instant::now();
        let outcome = pipeline::run(&world)?;
        let report = PlanJson::new(&world, &outcome);
        let elapsed = t.elapsed().as_secs_f64();
        if report.status != "found" {
            bail!("parking: {}", report.message);
        }
        Ok(elapsed)
    };
    pool.install(native_once)?;
    let (mut native, mut python, mut inner) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..BLOCKS {
        for _ in 0..RUNS {
            native.push(pool.install(native_once)?);
        }
        let (p, r) = python_block(&settings.python)?;
        python.extend(p);
        inner.extend(r);
    }
    let overhead: Vec<f64> = python.iter().zip(&inner).map(|(p, r)| p - r).collect();
    let (native_ms, python_ms, inner_ms, overhead_ms) =
        (median(native) * 1e3, median(python) * 1e3, median(inner) * 1e3, median(overhead) * 1e3);
    let mut out = String::new();
    let _ = writeln!(out, "{}", SECTION.headers[0]);
    let _ = writeln!(out, "|---|---:|---:|");
    let _ = writeln!(out, "| Rust: `pipeline::run` and the report, natively | {native_ms:.2} | 1.000 |");
    let _ = writeln!(
        out,
        "| Python: `kinopath.plan(scenario)`, wall time | {python_ms:.2} | {:.3} |",
        python_ms / native_ms
    );
    let _ =
        writeln!(out, "| the pipeline's own total inside that call | {inner_ms:.2} | {:.3} |", inner_ms / native_ms);
    let _ = writeln!(
        out,
        "| the binding's overhead (wall less total, per call) | {overhead_ms:.3} | {:.1} % of the total |",
        100.0 * overhead_ms / inner_ms
    );
    print!("{out}");
    let section = format!(
        "{}\n\n{}: `parking` planned {} times natively and {} times from Python, in {BLOCKS} blocks of each taken in turn.\n\n{out}",
        SECTION.title,
        SECTION.head(THREADS),
        BLOCKS * RUNS,
        BLOCKS * RUNS
    );
    SECTION.write(write_docs, true, &section)
}
