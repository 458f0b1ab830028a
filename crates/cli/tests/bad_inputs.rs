//! The bad-input corpus (`tests/bad-inputs/cases.txt`): every input is
//! refused, or planned to a clear failure, with the documented exit code and
//! a message naming the field and the value, within 15 s and 4 GB, without
//! a panic.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a case may run.
const TIME_LIMIT: Duration = Duration::from_secs(15);
/// Address space a case may map, KiB (`ulimit -v`).
const MEMORY_LIMIT_KIB: u64 = 4 << 20;

/// A fresh copy of the corpus, with the project's fixtures filled in and the
/// FIFO `fifo.pgm` made.
fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").canonicalize().expect("the project's fixtures")
}

fn corpus_copy() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fixtures = fixtures();
    let copy = std::env::temp_dir().join(format!("kinopath-bad-inputs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&copy);
    std::fs::create_dir_all(&copy).expect("a scratch folder");
    for entry in std::fs::read_dir(here.join("tests/bad-inputs")).expect("the corpus") {
        let path = entry.expect("a corpus file").path();
        let bytes = std::fs::read(&path).expect("a corpus file");
        let bytes = match String::from_utf8(bytes) {
            Ok(text) => text.replace("{fixtures}", &fixtures.display().to_string()).into_bytes(),
            Err(e) => e.into_bytes(),
        };
        std::fs::write(copy.join(path.file_name().expect("a name")), bytes).expect("a copy");
    }
    let made = Command::new("mkfifo").arg(copy.join("fifo.pgm")).status().expect("mkfifo runs");
    assert!(made.success(), "mkfifo failed");
    copy
}

/// Runs the CLI with `args` in `dir` under the limits; its exit code (None
/// when killed at the time limit) and its stdout and stderr together.
fn run(dir: &Path, args: &[String]) -> (Option<i32>, String, Duration) {
    let started = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_kinopath"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the CLI starts");
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut text = Vec::new();
            let _ = pipe.read_to_end(&mut text);
            String::from_utf8_lossy(&text).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().expect("stdout")));
    let err = drain(Box::new(child.stderr.take().expect("stderr")));
    let code = loop {
        if let Some(status) = child.try_wait().expect("the CLI runs") {
            break status.code();
        }
        if started.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let text = format!("{}{}", out.join().expect("stdout read"), err.join().expect("stderr read"));
    (code, text, started.elapsed())
}

#[test]
fn every_bad_input_is_refused_cleanly_and_quickly() {
    let dir = corpus_copy();
    let cases = std::fs::read_to_string(dir.join("cases.txt")).expect("the case list");
    let mut failures = Vec::new();
    let mut count = 0;
    for (n, line) in cases.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#')) {
        let fields: Vec<&str> = line.split('|').map(str::trim).collect();
        let [command, code, texts] = fields[..] else { panic!("cases.txt:{}: expected three fields", n + 1) };
        let out = dir.join(format!("out-{}", n + 1));
        let args: Vec<String> = command
            .split_whitespace()
            .map(|a| {
                a.replace("{out}", &out.display().to_string()).replace("{fixtures}", &fixtures().display().to_string())
            })
            .collect();
        let expected: i32 = code.parse().expect("an exit code");
        let (got, text, took) = run(&dir, &args);
        count += 1;
        let mut wrong = Vec::new();
        if got != Some(expected) {
            wrong.push(format!("exit {got:?}, expected {expected}"));
        }
        for want in texts.split(';').map(str::trim).filter(|t| !t.is_empty()) {
            match want.strip_prefix('!') {
                Some(unwanted) if text.contains(unwanted) => wrong.push(format!("says `{unwanted}`")),
                None if !text.contains(want) => wrong.push(format!("does not say `{want}`")),
                _ => {}
            }
        }
        if text.contains("panicked") {
            wrong.push("panicked".into());
        }
        if !wrong.is_empty() {
            failures.push(format!("cases.txt:{} `{command}` ({took:.2?}): {}\n{text}", n + 1, wrong.join(", ")));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(count >= 30, "only {count} cases");
    assert!(failures.is_empty(), "{} of {count} cases failed:\n{}", failures.len(), failures.join("\n"));
}
