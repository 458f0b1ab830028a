//! Hybrid A* with a vehicle of your own: a compact van described by a
//! `VehicleSpec` (not a preset) and validated by `VehicleParams::new`, planned
//! with `kinopath_hybrid_astar::plan` on a grid built in code: a walled yard
//! split by a wall with one gap, and a row of parked cars beyond it with an
//! empty bay that the van backs into.
//!
//! ```text
//! cargo run --release -p kinopath-hybrid-astar --example custom_vehicle [-- GAP_M]
//! ```
//!
//! `GAP_M` is the width of the gap in the dividing wall (default 5 m); a gap
//! too narrow for the van leaves no path, and the example exits with an error
//! (at once when the gap is shut to the van's middle, else when the search's
//! budget of 50 000 expansions a round runs out).

// Everything comes from the one crate: the grid, field and vehicle types are re-exported.
use kinopath_hybrid_astar::{
    End, FieldConfig, GridSpec, OccupancyGrid, Outline, Point2, Pose2, Problem, SearchConfig, VehicleParams,
    VehicleSpec, VoronoiField, plan,
};
use std::error::Error;
use std::f64::consts::FRAC_PI_2;
use std::process::ExitCode;
use std::time::Instant;

/// The yard, m.
const YARD_W: f64 = 40.0;
const YARD_H: f64 = 24.0;
/// The dividing wall's x, and the centre of its gap's y, m.
const WALL_X: f64 = 18.0;
const GAP_Y: f64 = 16.0;
/// The widest gap: one that reaches the yard's north wall.
const MAX_GAP: f64 = 2.0 * (YARD_H - GAP_Y);
/// The parking row beyond the wall: bays this wide, m, from this x.
const BAY_W: f64 = 2.8;
const ROW_X: f64 = 22.0;
/// Bays in the row, and the empty one the van parks in.
const BAYS: usize = 6;
const FREE_BAY: usize = 3;

/// A rectangle `[x0, x1] × [y0, y1]` as polygon vertices.
fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> [Point2; 4] {
    [Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)]
}

/// The yard at 0.1 m: outer walls, the dividing wall with a gap `gap_m` wide,
/// and parked cars in every bay but [`FREE_BAY`].
fn yard(gap_m: f64) -> Result<OccupancyGrid, Box<dyn Error>> {
    let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 400, 240)?);
    let t = 0.3; // wall thickness
    let outer = [
        rect(0.0, 0.0, YARD_W, t),
        rect(0.0, YARD_H - t, YARD_W, YARD_H),
        rect(0.0, 0.0, t, YARD_H),
        rect(YARD_W - t, 0.0, YARD_W, YARD_H),
    ];
    for wall in outer {
        grid.fill_polygon(&wall, Outline::Conservative)?;
    }
    // The dividing wall, below and above its gap.
    let (gap_lo, gap_hi) = (GAP_Y - gap_m / 2.0, GAP_Y + gap_m / 2.0);
    grid.fill_polygon(&rect(WALL_X, 0.0, WALL_X + t, gap_lo), Outline::Conservative)?;
    if gap_hi < YARD_H {
        grid.fill_polygon(&rect(WALL_X, gap_hi, WALL_X + t, YARD_H), Outline::Conservative)?;
    }
    // Parked cars, 1.9 m x 4.6 m, centred in their bays along the bottom wall.
    for bay in (0..BAYS).filter(|&b| b != FREE_BAY) {
        let x = ROW_X + bay as f64 * BAY_W + (BAY_W - 1.9) / 2.0;
        grid.fill_polygon(&rect(x, t + 0.4, x + 1.9, t + 0.4 + 4.6), Outline::Conservative)?;
    }
    Ok(grid)
}

/// The gap width from the command line, or the default.
fn gap_arg() -> Result<f64, Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let gap = match args.next() {
        None => 5.0,
        Some(text) => text
            .parse::<f64>()
            .ok()
            .filter(|g| (0.0..=MAX_GAP).contains(g))
            .ok_or(format!("GAP_M `{text}` is not a number of metres in [0, {MAX_GAP}]"))?,
    };
    if args.next().is_some() {
        return Err("usage: custom_vehicle [GAP_M]".into());
    }
    Ok(gap)
}

fn run() -> Result<(), Box<dyn Error>> {
    let gap_m = gap_arg()?;

    // A compact van: every field is checked against its plausible range.
    let van = VehicleParams::new(VehicleSpec {
        wheelbase_m: 3.0,
        front_overhang_m: 0.9,
        rear_overhang_m: 1.0,
        width_m: 1.9,
        max_steer_rad: 0.6,
        max_steer_rate_radps: 0.5,
        max_forward_speed_mps: 3.0,
        max_reverse_speed_mps: 1.5,
        max_accel_mps2: 1.0,
        max_decel_mps2: 1.5,
        max_lat_accel_mps2: 1.0,
    })?;
    println!(
        "vehicle    {} x {} m, wheelbase {} m, turning radius {:.2} m",
        van.length_m(),
        van.width_m(),
        van.wheelbase_m(),
        van.min_turning_radius_m()
    );

    let grid = yard(gap_m)?;
    let t = Instant::now();
    // The field's range scales with the vehicle, as kinopath's pipeline does.
    let field = VoronoiField::build(&grid, &FieldConfig::for_width(van.width_m()))?;
    let field_ms = t.elapsed().as_secs_f64() * 1e3;
    println!("map        {YARD_W} x {YARD_H} m yard, gap of {gap_m} m, field built in {field_ms:.1} ms");

    // From the left half, through the gap, backing into the free bay: the
    // rear axle 1 m from the bay's back, the van facing out.
    let bay_centre = ROW_X + (FREE_BAY as f64 + 0.5) * BAY_W;
    let problem = Problem {
        vehicle: &van,
        grid: &grid,
        field: &field,
        start: Pose2::new(5.0, 6.0, 0.0),
        goal: Pose2::new(bay_centre, 0.3 + 0.3 + van.rear_overhang_m(), FRAC_PI_2),
    };
    // The default settings, with a smaller expansion budget (a round) than the default
    // 300 000, so that a hopeless gap fails in a second or two.
    let mut config = SearchConfig::default();
    config.max_expansions = Some(50_000);
    let path = plan(&problem, &config).map_err(|failure| {
        format!("no path through a gap of {gap_m} m: {failure} (after {} expansions)", failure.stats.expanded)
    })?;

    let show = |p: &Pose2| format!("({:.2}, {:.2}, {:.1}°)", p.x(), p.y(), p.theta().to_degrees());
    let (Some(first), Some(last)) = (path.poses.first(), path.poses.last()) else {
        return Err("the plan has no poses".into());
    };
    let s = &path.stats;
    println!("length     {:.2} m over {} poses", path.length_m, path.poses.len());
    println!("cusps      {} (gear changes)", path.cusps.len());
    println!(
        "expansions {} (searched from the {}; the other search made {})",
        s.expanded,
        if s.from == End::Goal { "goal" } else { "start" },
        s.other_expanded
    );
    println!("time       {:.1} ms search", s.search_time.as_secs_f64() * 1e3);
    println!("first pose {} {}", show(&first.pose), if first.reverse { "reverse" } else { "forward" });
    println!("last pose  {} {}", show(&last.pose), if last.reverse { "reverse" } else { "forward" });
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
