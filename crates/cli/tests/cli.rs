//! The `kinopath` binary end to end: what a user types and sees.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn kinopath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kinopath")).args(args).output().expect("the kinopath binary runs")
}

fn out_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinopath-cli-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(rel).to_string_lossy().into_owned()
}

#[test]
fn render_writes_an_svg_for_every_kind_of_source() {
    let dir = out_dir("render");
    let cases: [(&str, Vec<String>); 4] = [
        ("parking", vec!["parking".into()]),
        ("random", vec!["random-100:9".into()]),
        ("tpcap", vec![fixture("tpcap/Case7.csv")]),
        (
            "ros",
            vec![
                fixture("ros/warehouse.yaml"),
                "--start".into(),
                "2.5,7,1.57".into(),
                "--goal=21.5,7,-1.57".into(),
                "--vehicle".into(),
                "tpcap".into(),
            ],
        ),
    ];
    for (name, mut args) in cases {
        let svg = dir.join(format!("{name}.svg"));
        args.insert(0, "render".into());
        args.extend(["--out".into(), svg.to_string_lossy().into_owned()]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = kinopath(&refs);
        assert!(output.status.success(), "{name}: {}", String::from_utf8_lossy(&output.stderr));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{name}");
        assert!(
            text.contains("data:image/png;base64,")
                && text.contains("start")
                && text.contains("goal")
                && text.contains(" m</text>"),
            "{name}"
        );
        assert!(String::from_utf8_lossy(&output.stdout).contains("cells at"), "{name}");
    }
}

#[test]
fn errors_name_the_file_and_the_value_and_exit_non_zero() {
    let dir = out_dir("errors");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "1,2,3,4,5,6,1,3,0,0,1,0\n").unwrap();
    let output = kinopath(&["render", &bad.to_string_lossy(), "--out", &dir.join("x.svg").to_string_lossy()]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("bad.csv:1:") && stderr.contains("vertex counts call for 14 values"), "{stderr}");
    assert!(!dir.join("x.svg").exists());

    let output = kinopath(&["render", "parking", "--start", "1,2", "--out", &dir.join("y.svg").to_string_lossy()]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--start `1,2`"));

    let output = kinopath(&["render", "parking", "--vehicle", "tank", "--out", &dir.join("z.svg").to_string_lossy()]);
    assert!(String::from_utf8_lossy(&output.stderr).contains("tank"));
}

#[test]
fn help_says_what_each_command_does() {
    let output = kinopath(&["--help"]);
    assert!(output.status.success());
    assert!(String::from_utf8_lossy(&output.stdout).contains("render"));
    let output = kinopath(&["render", "--help"]);
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("SVG") && text.contains("random-100:SEED") && text.contains("--start"), "{text}");
}
