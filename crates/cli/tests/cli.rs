//! The `kinopath` binary end to end: what a user types and sees.

// Field values written to disk are compared exactly: 0 and 1 are exact.
#![allow(clippy::float_cmp)]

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

/// Runs `kinopath plan ARGS --out DIR`, which must exit 0, and reads its plan.json.
fn plan_into(dir: &Path, args: &[&str]) -> serde_json::Value {
    let out = dir.to_string_lossy();
    let output = kinopath(&[&["plan"], args, &["--out", &out]].concat());
    assert_eq!(output.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap()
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

    let output = kinopath(&["render", "parking", "--preset", "valet", "--out", &dir.join("p.svg").to_string_lossy()]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--preset `valet`") && stderr.contains("`parking`"), "{stderr}");
    assert!(!dir.join("p.svg").exists());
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

/// Reads a `.npy` file written by `kinopath field`: (descr, shape, data bytes).
fn read_npy(path: &Path) -> (String, (usize, usize), Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "{}", path.display());
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0);
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    let descr = header.split("'descr': '").nth(1).unwrap().split('\'').next().unwrap().to_owned();
    assert!(header.contains("'fortran_order': False"));
    let shape = header.split("'shape': (").nth(1).unwrap().split(')').next().unwrap();
    let dims: Vec<usize> =
        shape.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse().unwrap()).collect();
    (descr, (dims[0], dims[1]), bytes[10 + len..].to_vec())
}

#[test]
fn field_writes_numpy_arrays_a_picture_and_timings() {
    let dir = out_dir("field");
    let output = kinopath(&["field", &fixture("tpcap/Case1.csv"), "--out", &dir.to_string_lossy(), "--threads", "2"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stdout = String::from_utf8_lossy(&output.stdout);
    for stage in [
        "obstacle labels",
        "obstacle distance",
        "GVD",
        "Voronoi distance",
        "Voronoi field",
        "field total",
        "2 thread(s)",
    ] {
        assert!(stdout.contains(stage), "missing {stage}: {stdout}");
    }
    let (descr, (rows, cols), occ) = read_npy(&dir.join("occupancy.npy"));
    assert_eq!(descr, "|u1");
    assert_eq!(occ.len(), rows * cols);
    assert!(occ.iter().all(|&v| v <= 1) && occ.contains(&1) && occ.contains(&0));
    for name in ["obstacle_distance.npy", "voronoi_distance.npy", "voronoi_field.npy"] {
        let (descr, shape, data) = read_npy(&dir.join(name));
        assert_eq!((descr.as_str(), shape), ("<f4", (rows, cols)), "{name}");
        let values: Vec<f32> = data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        assert_eq!(values.len(), rows * cols);
        if name == "voronoi_field.npy" {
            assert!(values.iter().all(|v| (0.0..=1.0).contains(v)));
            // Occupied cells are 1, in the same C order as the occupancy.
            assert!(occ.iter().zip(&values).all(|(&o, &v)| o == 0 || v == 1.0));
        }
        if name == "obstacle_distance.npy" {
            assert!(occ.iter().zip(&values).all(|(&o, &v)| (o == 1) == (v == 0.0)));
        }
    }
    let png = std::fs::read(dir.join("field.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn plan_writes_json_and_svg_and_exits_by_outcome() {
    let dir = out_dir("plan");
    let output = kinopath(&["plan", "parking", "--out", &dir.to_string_lossy()]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let json = std::fs::read_to_string(dir.join("plan.json")).unwrap();
    for key in [
        "\"scenario\"",
        "\"vehicle\"",
        "\"status\": \"found\"",
        "\"timings_s\"",
        "\"field\"",
        "\"heuristic\"",
        "\"search\"",
        "\"total\"",
        "\"path\"",
        "\"reverse\": true",
        "\"expanded\"",
    ] {
        assert!(json.contains(key), "plan.json lacks {key}");
    }
    // The smoothed path: from the raw path's first pose to its last, with a
    // curvature at every pose, and its time reported.
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    let (raw, smoothed) = (doc["path"].as_array().unwrap(), doc["smoothed"].as_array().unwrap());
    assert!(!smoothed.is_empty());
    for (a, b) in [(&raw[0], &smoothed[0]), (raw.last().unwrap(), smoothed.last().unwrap())] {
        for key in ["x", "y", "theta", "reverse"] {
            assert_eq!(a[key], b[key], "smoothed end differs in {key}");
        }
    }
    assert!(smoothed.iter().all(|p| p["kappa"].is_f64()));
    assert!(doc["timings_s"]["smoothing"].as_f64().unwrap() > 0.0);
    let stats = &doc["smoothing"];
    assert!(stats["objective_after"].as_f64().unwrap() <= stats["objective_before"].as_f64().unwrap());
    let svg = std::fs::read_to_string(dir.join("plan.svg")).unwrap();
    assert!(
        svg.contains("smoothed path, reverse")
            && svg.contains("raw Hybrid A* path")
            && svg.contains("stroke-dasharray")
            && svg.contains("simulated drive")
    );
    // The profile and both drives: time increasing, speeds at rest at the
    // ends, the drive ending near the goal; every stage timed.
    let trajectory = doc["trajectory"].as_array().unwrap();
    assert_eq!(trajectory.len(), smoothed.len());
    assert!(trajectory.windows(2).all(|w| w[1]["t"].as_f64().unwrap() >= w[0]["t"].as_f64().unwrap()));
    assert_eq!(trajectory[0]["v"].as_f64(), Some(0.0));
    assert_eq!(trajectory.last().unwrap()["v"].as_f64(), Some(0.0));
    for key in ["t", "s", "x", "y", "theta", "kappa", "v", "reverse"] {
        assert!(!trajectory[1][key].is_null(), "trajectory lacks {key}");
    }
    for drive in ["tracking", "polyline_tracking"] {
        let metrics = &doc[drive]["metrics"];
        assert_eq!(metrics["reached_goal"].as_bool(), Some(true), "{drive}");
        assert!(metrics["goal_position_error_m"].as_f64().unwrap() < 0.05, "{drive}");
        assert!(doc[drive]["driven"].as_array().unwrap().len() > 10, "{drive}");
    }
    for stage in ["field", "heuristic", "search", "smoothing", "profile", "tracking", "total"] {
        assert!(doc["timings_s"][stage].as_f64().unwrap() > 0.0, "timings_s.{stage}");
    }
    let profile = std::fs::read_to_string(dir.join("profile.svg")).unwrap();
    assert!(profile.starts_with("<svg") && profile.contains("speed, m/s") && profile.contains("cross-track error, mm"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("time: tracking") && stdout.contains("max cross-track"), "{stdout}");

    // A goal inside a parked bus: a typed outcome, exit code 1, files still written.
    let blocked = out_dir("plan-blocked");
    let output = kinopath(&["plan", "parking", "--goal", "11.8,4.5,1.5708", "--out", &blocked.to_string_lossy()]);
    assert_eq!(output.status.code(), Some(1), "{}", String::from_utf8_lossy(&output.stderr));
    let json = std::fs::read_to_string(blocked.join("plan.json")).unwrap();
    assert!(json.contains("\"status\": \"goal_in_collision\"") && json.contains("\"path\": []"), "{json}");
    assert!(json.contains("\"tracking\": null") && !blocked.join("profile.svg").exists(), "{json}");

    // Bad input: exit code 2.
    let output = kinopath(&["plan", "no-such-scene", "--out", &blocked.to_string_lossy()]);
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn reeds_shepp_prints_words_and_reads_pairs_from_stdin() {
    let output = kinopath(&["reeds-shepp", "--radius", "1", "0", "0", "0", "4", "0", "0"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("word    S+") && text.contains("length  4.000000000 m"), "{text}");

    let mut child = Command::new(env!("CARGO_BIN_EXE_kinopath"))
        .args(["reeds-shepp", "--radius", "2"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write as _;
        let stdin = child.stdin.as_mut().unwrap();
        writeln!(stdin, "0 0 0 4 0 0").unwrap();
        writeln!(stdin, "0 0 0 -3 0 0").unwrap();
    }
    let output = child.wait_with_output().unwrap();
    let lines: Vec<f64> = String::from_utf8_lossy(&output.stdout).lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(lines.len(), 2);
    assert!((lines[0] - 4.0).abs() < 1e-9 && (lines[1] - 3.0).abs() < 1e-9, "{lines:?}");

    let output = kinopath(&["reeds-shepp", "--radius", "-1", "0", "0", "0", "1", "1", "1"]);
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn without_arguments_it_plans_parking_into_out() {
    let dir = out_dir("default-run");
    let output = Command::new(env!("CARGO_BIN_EXE_kinopath")).current_dir(&dir).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let json = std::fs::read_to_string(dir.join("out/plan.json")).unwrap();
    assert!(json.contains("\"scenario\": \"parking\"") && json.contains("\"status\": \"found\""));
    assert!(dir.join("out/plan.svg").exists() && dir.join("out/profile.svg").exists());
}

/// The numbers of a TPCAP case file, read here on their own: V1..V3 start, V4..V6 goal.
fn tpcap_values(file: &str) -> Vec<f64> {
    std::fs::read_to_string(fixture(file)).unwrap().trim().split(',').map(|t| t.trim().parse().unwrap()).collect()
}

/// The difference of two headings, wrapped to [0, π].
fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

#[test]
fn plan_json_is_in_the_input_files_coordinates() {
    // Case 13 lies near (4.5e9, -3.5e8) m, case 1 near the origin.
    for case in ["tpcap/Case13.csv", "tpcap/Case1.csv"] {
        let v = tpcap_values(case);
        let dir = out_dir(&format!("frame-{}", case.replace('/', "-")));
        let doc = plan_into(&dir, &[&fixture(case)]);
        let xyt = |p: &serde_json::Value| ["x", "y", "theta"].map(|k| p[k].as_f64().unwrap());
        let ends = |key: &str| {
            let poses = doc[key].as_array().unwrap();
            (xyt(&poses[0]), xyt(poses.last().unwrap()))
        };
        for key in ["path", "smoothed", "trajectory"] {
            let (first, last) = ends(key);
            for (pose, given, what) in [(first, &v[0..3], "start"), (last, &v[3..6], "goal")] {
                assert!(
                    (pose[0] - given[0]).abs() <= 1e-9 && (pose[1] - given[1]).abs() <= 1e-9,
                    "{case}: {key}'s {what} ({}, {}) is not the file's ({}, {})",
                    pose[0],
                    pose[1],
                    given[0],
                    given[1]
                );
                assert!(angle_between(pose[2], given[2]) <= 1e-12, "{case}: {key}'s {what} heading");
            }
        }
        // The simulated drive is in the same coordinates: it ends on the goal.
        let driven = doc["tracking"]["driven"].as_array().unwrap();
        let end = xyt(driven.last().unwrap());
        assert!((end[0] - v[3]).hypot(end[1] - v[4]) < 0.5, "{case}: the drive ends at {end:?}");
    }
}

#[test]
fn render_and_field_take_a_bare_ros_map() {
    let dir = out_dir("bare-map");
    let yaml = fixture("ros/warehouse.yaml");
    let svg = dir.join("warehouse.svg");
    let output = kinopath(&["render", &yaml, "--out", &svg.to_string_lossy()]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("data:image/png;base64,") && text.contains(" m</text>"));
    // A map alone has no footprints to draw.
    assert!(!text.contains("start footprint") && !text.contains("arrow-start)"), "{text}");

    let field = dir.join("field");
    let output = kinopath(&["field", &yaml, "--out", &field.to_string_lossy()]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let (_, (rows, cols), _) = read_npy(&field.join("voronoi_field.npy"));
    let grid: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(field.join("grid.json")).unwrap()).unwrap();
    assert_eq!((grid["height"].as_u64(), grid["width"].as_u64()), (Some(rows as u64), Some(cols as u64)));
    // The origin is the map's own, as its YAML gives it.
    let yaml_text = std::fs::read_to_string(&yaml).unwrap();
    let origin_line = yaml_text.lines().find(|l| l.starts_with("origin:")).unwrap();
    let origin: Vec<f64> = origin_line
        .trim_start_matches("origin:")
        .trim()
        .trim_matches(['[', ']'])
        .split(',')
        .map(|t| t.trim().parse().unwrap())
        .collect();
    assert_eq!(grid["origin_m"][0].as_f64(), Some(origin[0]));
    assert_eq!(grid["origin_m"][1].as_f64(), Some(origin[1]));

    // Given some of the poses, a map needs them all; planning needs them all.
    let output = kinopath(&["render", &yaml, "--start", "2.5,7,1.57", "--out", &svg.to_string_lossy()]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("no goal of its own; give one with --goal"));
    let output = kinopath(&["plan", &yaml, "--out", &dir.to_string_lossy()]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("no start of its own; give one with --start") && stderr.lines().count() == 1, "{stderr}");
}

/// The `kinopath` commands a user is shown: the README's and `docs/*.md`'s
/// shell blocks (`cargo run --release … -- ARGS`) and the examples that end
/// `kinopath --help`, each as its argument list.
fn documented_commands() -> Vec<(String, Vec<String>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut commands = Vec::new();
    let mut pages = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    for page in pages {
        let text = std::fs::read_to_string(&page).unwrap();
        let mut in_shell = false;
        for line in text.lines() {
            if line.starts_with("```") {
                in_shell = !in_shell && line.trim_start_matches('`').trim() == "sh";
                continue;
            }
            let line = line.split(" #").next().unwrap().trim();
            if !in_shell || !line.starts_with("cargo run --release") {
                continue;
            }
            let args = line.split_once(" -- ").map_or("", |(_, args)| args);
            let where_ = format!("{}: {line}", page.file_name().unwrap().to_string_lossy());
            commands.push((where_, args.split_whitespace().map(str::to_owned).collect()));
        }
    }
    let help = String::from_utf8(kinopath(&["--help"]).stdout).unwrap();
    let examples = help.split("Examples:").nth(1).expect("--help ends with examples");
    for line in examples.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let args = line.strip_prefix("kinopath").expect("an example starts with `kinopath`");
        commands.push((format!("--help: {line}"), args.split_whitespace().map(str::to_owned).collect()));
    }
    commands
}

#[test]
fn every_documented_command_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let commands = documented_commands();
    assert!(commands.iter().filter(|(w, _)| w.starts_with("README")).count() >= 4, "{commands:?}");
    assert!(commands.iter().filter(|(w, _)| w.starts_with("--help")).count() >= 4, "{commands:?}");
    for (i, (where_, args)) in commands.iter().enumerate() {
        // Each runs in a folder of its own, the repository's files named as
        // from its root.
        let dir = out_dir(&format!("documented-{i}"));
        let args: Vec<String> = args
            .iter()
            .map(|a| if a.starts_with("fixtures/") { root.join(a).to_string_lossy().into_owned() } else { a.clone() })
            .collect();
        let output = Command::new(env!("CARGO_BIN_EXE_kinopath")).args(&args).current_dir(&dir).output().unwrap();
        assert!(output.status.success(), "{where_}: {}", String::from_utf8_lossy(&output.stderr));
    }
}

#[test]
fn outputs_replace_a_symlink_and_a_failed_run_leaves_the_folder_as_it_was() {
    let dir = out_dir("atomic");
    // A symlink at plan.json is replaced by the file, its target untouched.
    let target = dir.join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    let plan_json = dir.join("plan.json");
    let _ = std::fs::remove_file(&plan_json);
    std::os::unix::fs::symlink(&target, &plan_json).unwrap();
    let ok = kinopath(&["plan", &fixture("tpcap/Case7.csv"), "--out", dir.to_str().unwrap()]);
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    let meta = std::fs::symlink_metadata(&plan_json).unwrap();
    assert!(meta.is_file() && !meta.file_type().is_symlink());
    let first = std::fs::read(&plan_json).unwrap();
    // When plan.svg cannot be written (a folder stands in its place), no
    // file of the run is replaced and no staged file is left behind.
    let svg = dir.join("plan.svg");
    std::fs::remove_file(&svg).unwrap();
    std::fs::create_dir(&svg).unwrap();
    let failed = kinopath(&["plan", &fixture("tpcap/Case1.csv"), "--out", dir.to_str().unwrap()]);
    assert_eq!(failed.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&failed.stderr).contains("plan.svg"), "{failed:?}");
    assert!(std::fs::read(&plan_json).unwrap() == first, "plan.json was replaced by a failed run");
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "staged files left: {left:?}");
}

#[test]
fn moving_ai_maps_are_drawn_fielded_and_planned_on() {
    let dir = out_dir("movingai");
    let map = fixture("movingai/Berlin_0_256.map");
    let svg = dir.join("berlin.svg");
    let drawn = kinopath(&["render", &map, "--cell-m", "0.5", "--out", svg.to_str().unwrap()]);
    assert!(drawn.status.success(), "{drawn:?}");
    assert!(String::from_utf8_lossy(&drawn.stdout).contains("256 x 256 cells at 0.5 m"), "{drawn:?}");
    let field = kinopath(&["field", &map, "--out", dir.join("field").to_str().unwrap()]);
    assert!(field.status.success(), "{field:?}");
    // At the default metre a cell, a street of the map is driven by the car.
    let json =
        plan_into(&dir.join("plan"), &[&map, "--start", "150,240,0", "--goal", "240,240,0", "--vehicle", "tpcap"]);
    assert_eq!(json["status"], "found");
    let last = json["path"].as_array().unwrap().last().unwrap().clone();
    assert!((last["x"].as_f64().unwrap() - 240.0).abs() < 1e-9 && (last["y"].as_f64().unwrap() - 240.0).abs() < 1e-9);
    // A query of the benchmark's `.scen`: from cell (x, y) counted from the
    // top-left to its centre in metres, north up. The drive may be shorter
    // than the benchmark's 8-connected optimum (any angle is allowed), by at
    // most the octile metric's 8.24 %.
    let scen = fixture("movingai/Berlin_0_256.map.scen");
    let query = kinopath::load::movingai::load_scen(std::path::Path::new(&scen)).unwrap()[500].clone();
    let json = plan_into(&dir.join("query"), &[&scen, "--query", "500", "--vehicle", "delivery_robot"]);
    let path = json["path"].as_array().unwrap();
    let at = |p: &serde_json::Value| (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
    let centre = |(x, y): (usize, usize)| (x as f64 + 0.5, 255.0 - y as f64 + 0.5);
    assert_eq!(at(&path[0]), centre(query.start));
    assert_eq!(at(path.last().unwrap()), centre(query.goal));
    let length = json["search"]["length_m"].as_f64().unwrap();
    assert!(length * (4.0 - 2.0 * 2f64.sqrt()).sqrt() >= query.optimal - 1e-9, "{length} m for {query:?}");
}
