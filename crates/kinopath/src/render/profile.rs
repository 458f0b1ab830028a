//! The profile chart: speed, front-wheel angle and cross-track error of the
//! simulated drives against time.

use super::{FORWARD, REVERSE, escape};
use crate::pipeline::{Driven, Found, Outcome};
use crate::scenario::World;
use kinopath_tracker::DrivenState;
use kinopath_vehicle_model::Real;
use std::fmt::Write as _;

/// A tick spacing giving about `count` ticks over `range`: 1, 2 or 5 × 10ⁿ.
fn tick_step(range: Real, count: Real) -> Real {
    let raw = (range / count).max(1e-12);
    let unit = 10_f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * unit).find(|&s| s >= raw).unwrap_or(10.0 * unit)
}

/// One line of a chart: points `(t, value)`, colour and an SVG dash pattern.
struct Series<'a> {
    points: Vec<(Real, Real)>,
    colour: &'a str,
    dash: &'a str,
    label: &'a str,
}

/// A chart panel at `top` with its axes, ticks, grid lines and series.
fn chart_panel(out: &mut String, top: Real, t_max: Real, title: &str, series: &[Series<'_>]) {
    const LEFT: Real = 80.0;
    const WIDTH: Real = 800.0;
    const HEIGHT: Real = 170.0;
    let (mut lo, mut hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-6);
    let step = tick_step(hi - lo + 2.0 * pad, 4.0);
    let (lo, hi) = (((lo - pad) / step).floor() * step, ((hi + pad) / step).ceil() * step);
    let x = |t: Real| LEFT + WIDTH * t / t_max.max(1e-9);
    let y = |v: Real| top + HEIGHT * (hi - v) / (hi - lo).max(1e-12);
    let _ = writeln!(
        out,
        r#"<text x="{LEFT}" y="{:.1}" font-size="14" font-weight="bold">{}</text>"#,
        top - 8.0,
        escape(title)
    );
    let _ = writeln!(
        out,
        r##"<rect x="{LEFT}" y="{top:.1}" width="{WIDTH}" height="{HEIGHT}" fill="white" stroke="#555"/>"##
    );
    let mut v = lo;
    while v <= hi + 1e-9 * step {
        let yy = y(v);
        let _ = writeln!(
            out,
            r##"<line x1="{LEFT}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
            LEFT + WIDTH,
            LEFT - 6.0,
            yy + 4.0,
            format_tick(v, step)
        );
        v += step;
    }
    let t_step = tick_step(t_max, 10.0);
    let mut t = 0.0;
    while t <= t_max + 1e-9 {
        let xx = x(t);
        let _ = writeln!(
            out,
            r##"<line x1="{xx:.1}" y1="{top:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#eee"/><text x="{xx:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
            top + HEIGHT,
            top + HEIGHT + 14.0,
            format_tick(t, t_step)
        );
        t += t_step;
    }
    if lo < 0.0 && hi > 0.0 {
        let y0 = y(0.0);
        let _ =
            writeln!(out, r##"<line x1="{LEFT}" y1="{y0:.1}" x2="{:.1}" y2="{y0:.1}" stroke="#888"/>"##, LEFT + WIDTH);
    }
    for (k, s) in series.iter().enumerate() {
        let pts = s.points.iter().fold(String::new(), |mut acc, &(t, v)| {
            let _ = write!(acc, "{:.1},{:.1} ", x(t), y(v));
            acc
        });
        let _ = writeln!(
            out,
            r#"<polyline points="{pts}" fill="none" stroke="{}" stroke-width="1.6" stroke-dasharray="{}"/>"#,
            s.colour, s.dash
        );
        // Legends in the title's row, from the right.
        let lx = LEFT + WIDTH - 190.0 * (series.len() - k) as Real;
        let ly = top - 8.0;
        let _ = writeln!(
            out,
            r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2" stroke-dasharray="{}"/><text x="{:.1}" y="{ly:.1}" font-size="11">{}</text>"#,
            ly - 4.0,
            lx + 24.0,
            ly - 4.0,
            s.colour,
            s.dash,
            lx + 30.0,
            escape(s.label)
        );
    }
}

/// A tick label with as many decimals as the step needs.
fn format_tick(v: Real, step: Real) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// `profile.svg`: speed, front-wheel angle and cross-track error against time
/// for the drive along the smoothed path, with the raw polyline's drive
/// dashed for comparison; `None` without a drive (no path found).
#[must_use]
pub fn render_profile(world: &World, outcome: &Outcome) -> Option<String> {
    let Found { driven, polyline_driven: polyline, .. } = outcome.found()?;
    // A drive of no time (start on the goal) still gets a one-second axis.
    let t_max = polyline.drive.metrics.travel_time_s.max(driven.drive.metrics.travel_time_s).max(1.0);
    let states = |d: &Driven, f: &dyn Fn(&DrivenState) -> Real| -> Vec<(Real, Real)> {
        d.drive.states.iter().map(|s| (s.t_s, f(s))).collect()
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="900" height="760" viewBox="0 0 900 760" font-family="sans-serif"><rect width="900" height="760" fill="white"/>"#
    );
    let m = &driven.drive.metrics;
    let _ = writeln!(
        out,
        r#"<text x="10" y="22" font-size="16"><tspan font-weight="bold">{}</tspan> — simulated drive along the smoothed path, vehicle {}</text><text x="10" y="42" font-size="13">{:.1} s, {:.2} m/s on average, max cross-track error {:.0} mm, goal within {:.0} mm, {} direction corrections; the raw polyline's drive dashed</text>"#,
        escape(&world.scenario.name),
        escape(world.vehicle.name()),
        m.travel_time_s,
        m.average_speed_mps,
        m.max_cross_track_m * 1e3,
        m.goal_position_error_m * 1e3,
        m.direction_corrections
    );
    let speed = [
        Series {
            points: driven.trajectory.points.iter().map(|p| (p.t_s, p.v_mps)).collect(),
            colour: "#9a9996",
            dash: "4 3",
            label: "planned (no stops to steer)",
        },
        Series {
            points: states(driven, &|s| s.speed_mps.abs()),
            colour: FORWARD,
            dash: "none",
            label: "driven, smoothed",
        },
        Series {
            points: states(polyline, &|s| s.speed_mps.abs()),
            colour: REVERSE,
            dash: "6 3",
            label: "driven, raw polyline",
        },
    ];
    let steer = [
        Series {
            points: states(driven, &|s| s.steer_rad.to_degrees()),
            colour: FORWARD,
            dash: "none",
            label: "smoothed path",
        },
        Series {
            points: states(polyline, &|s| s.steer_rad.to_degrees()),
            colour: REVERSE,
            dash: "6 3",
            label: "raw polyline",
        },
    ];
    let error = [
        Series {
            points: states(driven, &|s| s.cross_track_m * 1e3),
            colour: FORWARD,
            dash: "none",
            label: "smoothed path",
        },
        Series {
            points: states(polyline, &|s| s.cross_track_m * 1e3),
            colour: REVERSE,
            dash: "6 3",
            label: "raw polyline",
        },
    ];
    chart_panel(&mut out, 80.0, t_max, "speed, m/s", &speed);
    chart_panel(&mut out, 300.0, t_max, "front-wheel angle, degrees (positive: left)", &steer);
    chart_panel(&mut out, 530.0, t_max, "cross-track error, mm (positive: left of travel)", &error);
    let _ = writeln!(out, r#"<text x="480" y="750" font-size="12" text-anchor="middle">time, s</text></svg>"#);
    Some(out)
}
