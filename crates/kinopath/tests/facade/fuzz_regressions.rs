//! Every input under `fuzz/seeds/` and `fuzz/regressions/` replayed through
//! the fuzz targets' own checks (`fuzz/src/lib.rs`), so the seeds stay valid
//! and a crash once found by `cargo fuzz` stays fixed (docs/testing.md).

#[path = "../../../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod checks;

use std::path::Path;

/// A fuzz target's check of one input.
type Check = fn(&[u8]);

const TARGETS: [(&str, Check); 6] = [
    ("ron_scenario", checks::ron_scenario),
    ("tpcap_csv", checks::tpcap_csv),
    ("ros_map", checks::ros_map),
    ("movingai", checks::movingai),
    ("plan", checks::plan),
    ("settings", checks::settings),
];

#[test]
fn every_seed_and_regression_passes_its_target() {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut replayed = 0;
    for (target, check) in TARGETS {
        for kind in ["seeds", "regressions"] {
            let dir = fuzz.join(kind).join(target);
            let Ok(entries) = std::fs::read_dir(&dir) else { continue };
            let mut files: Vec<_> = entries
                .map(|e| e.unwrap().path())
                .filter(|p| p.is_file() && !p.file_name().unwrap().to_string_lossy().starts_with('.'))
                .collect();
            files.sort();
            for file in files {
                let data = std::fs::read(&file).unwrap();
                let outcome = std::panic::catch_unwind(|| check(&data));
                assert!(outcome.is_ok(), "{target}: {} fails its check", file.display());
                replayed += 1;
            }
        }
    }
    // The seeds alone are 15 files; a missing folder must not pass silently.
    assert!(replayed >= 15, "only {replayed} inputs replayed");
}
