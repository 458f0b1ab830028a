//! A planning run drawn over its map: the expanded nodes, the raw and the
//! smoothed path, footprints along it, the cusps and the simulated drive.

use super::map::{Frame, Layers, svg_document};
use super::png::field_png;
use super::{FORWARD, REVERSE};
use crate::pipeline::Outcome;
use crate::scenario::World;
use kinopath_vehicle_model::{Footprint, Pose2};
use std::fmt::Write as _;

/// Colours of the plan picture besides the gears'.
const EXPLORED: &str = "#9a9996";
const BODY: &str = "#f6f5f4";
const DRIVEN: &str = "#26a269";

/// One polyline per run of the same direction, forward and reverse in their colours.
fn path_runs(out: &mut String, frame: &Frame, poses: &[(Pose2, bool)], style: &str) {
    let mut start = 0;
    while start + 1 < poses.len() {
        let reverse = poses[start + 1].1;
        let mut end = start + 1;
        while end + 1 < poses.len() && poses[end + 1].1 == reverse {
            end += 1;
        }
        let colour = if reverse { REVERSE } else { FORWARD };
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{colour}" {style} stroke-linejoin="round"/>"#,
            frame.points(poses[start..=end].iter().map(|p| p.0.position()))
        );
        start = end;
    }
}

/// A planning run as an SVG document: the Voronoi field as background, the
/// expanded nodes, the smoothed path (forward and reverse in their own
/// colours, cusps ringed) over the raw search path (dashed), and the
/// footprint every few metres.
#[must_use]
pub fn render_plan(world: &World, outcome: &Outcome) -> String {
    let footprint = Footprint::of(&world.vehicle);
    let overlay = |out: &mut String, frame: &Frame| {
        let stats = outcome.stats();
        // At most a few thousand dots, evenly thinned.
        let every = stats.explored.len().div_ceil(4000).max(1);
        let _ = write!(out, r#"<g fill="{EXPLORED}" fill-opacity="0.6">"#);
        for p in stats.explored.iter().step_by(every) {
            let (x, y) = frame.px(*p);
            let _ = write!(out, r#"<circle cx="{x:.1}" cy="{y:.1}" r="1.2"/>"#);
        }
        out.push_str("</g>\n");
        let Some(found) = outcome.found() else { return };
        // The smoothed path drives the footprints and the solid lines; the
        // raw path is dashed.
        let raw: Vec<(Pose2, bool)> = found.plan.poses.iter().map(|p| (p.pose, p.reverse)).collect();
        let main: Vec<(Pose2, bool)> = found.smoothed.poses.iter().map(|p| (p.pose, p.reverse)).collect();
        let main_cusps: &[usize] = &found.smoothed.cusps;
        // Footprints every 3 m of travel, and at each cusp.
        let mut travelled = 0.0;
        let mut next_body = 0.0;
        for (i, w) in main.windows(2).enumerate() {
            travelled += w[0].0.distance_to(&w[1].0);
            if travelled >= next_body || main_cusps.contains(&(i + 1)) {
                let _ = writeln!(
                    out,
                    r#"<polygon points="{}" fill="none" stroke="{BODY}" stroke-opacity="0.7" stroke-width="0.8"/>"#,
                    frame.points(footprint.corners_at(&w[1].0))
                );
                next_body = travelled + 3.0;
            }
        }
        path_runs(out, frame, &raw, r#"stroke-width="1.5" stroke-dasharray="6 4" stroke-opacity="0.9""#);
        path_runs(out, frame, &main, r#"stroke-width="2.5""#);
        // The simulated drive along the smoothed path, thin on top.
        let _ = writeln!(
            out,
            r#"<polyline points="{}" fill="none" stroke="{DRIVEN}" stroke-width="1.2"/>"#,
            frame.points(found.driven.drive.states.iter().map(|s| s.pose.position()))
        );
        for &c in main_cusps {
            let (x, y) = frame.px(main[c].0.position());
            let _ = writeln!(
                out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="5" fill="none" stroke="black" stroke-width="1.5"/>"#
            );
        }
    };
    let t = &outcome.timings;
    let subtitle = match &outcome.result {
        Ok(found) => format!(
            "found: {:.1} m, {} cusp(s) · field {:.1} ms, heuristic + search {:.1} ms, smoothing {:.1} ms \
             · driven in {:.1} s, max cross-track {:.0} mm",
            found.plan.length_m,
            found.plan.cusps.len(),
            t.field * 1e3,
            (t.heuristic + t.search) * 1e3,
            t.smoothing * 1e3,
            found.driven.drive.metrics.travel_time_s,
            found.driven.drive.metrics.max_cross_track_m * 1e3
        ),
        Err(f) => format!("{}", f.kind),
    };
    let layers = Layers {
        background_png: Some(field_png(&world.map.grid, &outcome.field)),
        overlay: Some(&overlay),
        legend: vec![
            (FORWARD, "smoothed path, forward".into()),
            (REVERSE, "smoothed path, reverse".into()),
            (FORWARD, "dashed: raw Hybrid A* path".into()),
            (DRIVEN, "simulated drive".into()),
            ("#000000", "ring: cusp (gear change)".into()),
            (EXPLORED, "expanded node".into()),
            (BODY, "footprint every 3 m".into()),
            ("#fde725", "Voronoi field near 1".into()),
            ("#440154", "field 0 (GVD: white)".into()),
        ],
        subtitle: Some(subtitle),
    };
    svg_document(&world.map, Some(world), &layers)
}
