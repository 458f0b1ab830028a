//! The paper's two scenes, generated deterministically: `random-100` (100
//! random rectangles in a 200 m square) and `parking` (a bus depot with two
//! rows of bays). The random numbers come from `SplitMix64` and integer-to-float
//! conversion only, with values rounded to millimetres, so every platform
//! produces the same scenario, bit for bit.

use crate::error::LoadError;
use crate::preset::{PARKING_RESOLUTION_M, PlannerPreset};
use crate::scenario::{Bounds, MapSource, Obstacle, PlannerSettings, Scenario, VehicleChoice};
use kinopath_vehicle_model::{Pose2, Real, VehicleParams};
use std::f64::consts::{FRAC_PI_2, PI};

/// The built-in names, for messages.
pub const BUILTIN_NAMES: &str = "parking, parking:BAY, random-100, random-100:SEED";

/// The seed of the committed `fixtures/random-100.ron`.
pub const DEFAULT_SEED: u64 = 1;

/// The built-in scenario for a name, `None` when the name is not a built-in.
#[must_use]
pub fn builtin(name: &str) -> Option<Result<Scenario, LoadError>> {
    let refuse = |message: String| LoadError::Builtin { name: name.to_owned(), message };
    if let Some(bay) = name.strip_prefix("parking:") {
        // Written as the scenario will name it: no sign, no leading zeros.
        let scenario = bay.parse::<usize>().ok().filter(|n| n.to_string() == bay).and_then(parking_bay);
        let range = 2 * depot::BAYS_PER_ROW - 1;
        return Some(scenario.ok_or_else(|| refuse(format!("bay `{bay}` is not a whole number in 0..={range}"))));
    }
    match name {
        "parking" => Some(Ok(parking())),
        "random-100" => Some(Ok(random_100(DEFAULT_SEED))),
        _ => name.strip_prefix("random-100:").map(|seed| {
            seed.parse::<u64>()
                .map(random_100)
                .map_err(|_| refuse(format!("seed `{seed}` is not a whole number in 0..=18446744073709551615")))
        }),
    }
}

/// `SplitMix64` (Steele, Lea, Flood 2014): tiny, fast, and the same on every platform.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.unit()
    }
}

/// Rounds to `decimals` places; dividing by an exact power of ten gives the
/// double nearest the decimal, so the fixtures print short.
fn round_to(v: Real, decimals: i32) -> Real {
    let scale = 10f64.powi(decimals);
    (v * scale).round() / scale
}

/// `scenario` turned by `rotation_rad` about the centre of its bounds, after
/// mirroring it in the horizontal line through that centre when `mirror`
/// (y about the centre and headings negated): the same problem in another
/// pose of the world, to judge a planner or a tracker on more than the
/// layouts it was built on. Turning about the map's own centre keeps it
/// where it was, so a map far from the origin (TPCAP's cases lie some
/// 10⁹ m out) stays within the coordinate limit. A map of obstacles gets bounds that
/// hold the turned ones; a ROS map cannot be turned and is returned as it is.
#[must_use]
pub fn turned(scenario: &Scenario, rotation_rad: Real, mirror: bool) -> Scenario {
    let (s, c) = rotation_rad.sin_cos();
    let centre = match &scenario.map {
        MapSource::Obstacles { bounds, .. } => {
            [0.5 * (bounds.min_x + bounds.max_x), 0.5 * (bounds.min_y + bounds.max_y)]
        }
        _ => [0.0; 2],
    };
    let point = |p: [Real; 2]| {
        let (x, y) = (p[0] - centre[0], p[1] - centre[1]);
        let y = if mirror { -y } else { y };
        [centre[0] + c * x - s * y, centre[1] + s * x + c * y]
    };
    let heading = |theta: Real| (if mirror { -theta } else { theta }) + rotation_rad;
    let pose = |p: &Pose2| {
        let [x, y] = point([p.x(), p.y()]);
        Pose2::new(x, y, heading(p.theta()))
    };
    let mut out = scenario.clone();
    let MapSource::Obstacles { bounds, obstacles, .. } = &mut out.map else { return out };
    for o in obstacles.iter_mut() {
        *o = match o {
            Obstacle::Polygon { vertices } => {
                Obstacle::Polygon { vertices: vertices.iter().map(|&v| point(v)).collect() }
            }
            Obstacle::Rectangle { centre, length_m, width_m, heading_rad } => Obstacle::Rectangle {
                centre: point(*centre),
                length_m: *length_m,
                width_m: *width_m,
                heading_rad: heading(*heading_rad),
            },
            Obstacle::Segment { a, b } => Obstacle::Segment { a: point(*a), b: point(*b) },
            Obstacle::Circle { centre, radius_m } => Obstacle::Circle { centre: point(*centre), radius_m: *radius_m },
        };
    }
    let corners = [
        [bounds.min_x, bounds.min_y],
        [bounds.max_x, bounds.min_y],
        [bounds.max_x, bounds.max_y],
        [bounds.min_x, bounds.max_y],
    ]
    .map(point);
    let (xs, ys) = (corners.map(|p| p[0]), corners.map(|p| p[1]));
    *bounds = Bounds {
        min_x: xs.iter().copied().fold(Real::INFINITY, Real::min),
        min_y: ys.iter().copied().fold(Real::INFINITY, Real::min),
        max_x: xs.iter().copied().fold(Real::NEG_INFINITY, Real::max),
        max_y: ys.iter().copied().fold(Real::NEG_INFINITY, Real::max),
    };
    out.start = pose(&scenario.start);
    out.goal = pose(&scenario.goal);
    out.name = format!("{}{}@{:.0}°", scenario.name, if mirror { "~" } else { "" }, rotation_rad.to_degrees());
    out
}

/// The paper's random scene: a 200 m × 200 m world at 0.2 m, 100 rectangles
/// with sides uniform in [2, 12] m, headings uniform, centres uniform and
/// rejected within 15 m of the start or goal position; start (10, 10, 0), goal
/// (190, 190, π/2), the GAZ-A65R32 bus.
#[must_use]
pub fn random_100(seed: u64) -> Scenario {
    const SIZE_M: Real = 200.0;
    const KEEP_CLEAR_M: Real = 15.0;
    let start = Pose2::new(10.0, 10.0, 0.0);
    let goal = Pose2::new(190.0, 190.0, FRAC_PI_2);
    let mut rng = SplitMix64::new(seed);
    let mut obstacles = Vec::with_capacity(100);
    while obstacles.len() < 100 {
        let centre = [round_to(rng.uniform(0.0, SIZE_M), 3), round_to(rng.uniform(0.0, SIZE_M), 3)];
        let length_m = round_to(rng.uniform(2.0, 12.0), 3);
        let width_m = round_to(rng.uniform(2.0, 12.0), 3);
        let heading_rad = round_to(rng.uniform(0.0, PI), 4);
        let clear = [start, goal].iter().all(|p| (centre[0] - p.x()).hypot(centre[1] - p.y()) >= KEEP_CLEAR_M);
        if clear {
            obstacles.push(Obstacle::Rectangle { centre, length_m, width_m, heading_rad });
        }
    }
    Scenario {
        name: if seed == DEFAULT_SEED { "random-100".into() } else { format!("random-100:{seed}") },
        map: MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: SIZE_M, max_y: SIZE_M },
            resolution_m: 0.2,
            obstacles,
        },
        start,
        goal,
        vehicle: VehicleChoice::Preset("gaz_a65r32".into()),
        planner: PlannerSettings::default(),
    }
}

/// A random world for soak tests, the same for a seed on every platform: a
/// square of 24–40 m at 0.1 m with 3–12 obstacles (convex and concave
/// polygons, rectangles, circles, and pairs of boxes leaving a narrow gap),
/// and a start and goal of random position and heading, either vehicle. In
/// three seeds of four the poses are drawn clear of the obstacles; in the
/// fourth they may be in collision. Any may be unreachable: the planner must
/// say so.
#[must_use]
pub fn soak(seed: u64) -> Scenario {
    let mut rng = SplitMix64::new(seed ^ 0x5EED_50A4);
    let size = round_to(rng.uniform(24.0, 40.0), 1);
    let mut obstacles = Vec::new();
    let count = 3 + (rng.next_u64() % 10) as usize;
    for _ in 0..count {
        let (cx, cy) = (round_to(rng.uniform(0.0, size), 3), round_to(rng.uniform(0.0, size), 3));
        match rng.next_u64() % 4 {
            0 => obstacles.push(Obstacle::Circle { centre: [cx, cy], radius_m: round_to(rng.uniform(0.3, 3.0), 3) }),
            1 => obstacles.push(Obstacle::Rectangle {
                centre: [cx, cy],
                length_m: round_to(rng.uniform(0.5, 10.0), 3),
                width_m: round_to(rng.uniform(0.5, 6.0), 3),
                heading_rad: round_to(rng.uniform(0.0, PI), 4),
            }),
            2 => {
                // A star-like polygon: concave for most draws.
                let n = 3 + (rng.next_u64() % 6) as usize;
                let vertices = (0..n)
                    .map(|k| {
                        let angle = std::f64::consts::TAU * k as Real / n as Real;
                        let r = rng.uniform(0.5, 4.0);
                        [round_to(cx + r * angle.cos(), 3), round_to(cy + r * angle.sin(), 3)]
                    })
                    .collect();
                obstacles.push(Obstacle::Polygon { vertices });
            }
            _ => {
                // Two boxes either side of a gap between 1.5 and 4 m wide.
                let gap = rng.uniform(1.5, 4.0);
                let heading = round_to(rng.uniform(0.0, PI), 4);
                let (c, s) = (heading.cos(), heading.sin());
                for side in [-1.0, 1.0] {
                    let offset = side * (0.5 * gap + 1.0);
                    obstacles.push(Obstacle::Rectangle {
                        centre: [round_to(cx - s * offset, 3), round_to(cy + c * offset, 3)],
                        length_m: 4.0,
                        width_m: 2.0,
                        heading_rad: heading,
                    });
                }
            }
        }
    }
    let vehicle = if seed.is_multiple_of(2) { "tpcap" } else { "gaz_a65r32" };
    let footprint = kinopath_vehicle_model::Footprint::of(&VehicleParams::preset(vehicle).expect("a known preset"));
    // Three cases in four draw poses clear of the obstacles (a few tries);
    // the fourth keeps its first draw, in collision or not.
    let clear_only = seed % 4 != 3;
    let mut pose = || {
        let mut p = Pose2::new(0.0, 0.0, 0.0);
        for _ in 0..20 {
            p = Pose2::new(
                round_to(rng.uniform(4.0, size - 4.0), 3),
                round_to(rng.uniform(4.0, size - 4.0), 3),
                round_to(rng.uniform(-PI, PI), 4),
            );
            if !clear_only || crate::geometry::footprint_clearance_m(&obstacles, &footprint, &p) > 0.2 {
                break;
            }
        }
        p
    };
    let (start, goal) = (pose(), pose());
    // Bounded work per case: a soak runs hundreds.
    let mut planner = PlannerSettings { query_budget_s: 0.3, ..PlannerSettings::default() };
    planner.search.max_expansions = Some(20_000);
    Scenario {
        name: format!("soak:{seed}"),
        map: MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: size, max_y: size },
            resolution_m: 0.1,
            obstacles,
        },
        start,
        goal,
        vehicle: VehicleChoice::Preset(vehicle.into()),
        planner,
    }
}

/// Geometry of the parking scene, m.
mod depot {
    pub const LENGTH: f64 = 60.0;
    pub const WIDTH: f64 = 40.0;
    pub const WALL: f64 = 0.3;
    /// The entrance: a gap in the left wall around the aisle's centre line.
    pub const ENTRANCE: (f64, f64) = (14.0, 26.0);
    pub const BAY_WIDTH: f64 = 3.6;
    pub const BAY_DEPTH: f64 = 9.0;
    pub const BAYS_PER_ROW: usize = 12;
    pub const FIRST_BAY_X: f64 = 10.0;
    /// Bus-sized boxes in the occupied bays: a little larger than the bus.
    pub const PARKED_LENGTH: f64 = 7.3;
    pub const PARKED_WIDTH: f64 = 2.2;
    /// Gap between the back wall and a parked bus's rear.
    pub const BACK_GAP: f64 = 0.5;
    /// The empty bay: bottom row, sixth from the entrance.
    pub const GOAL_BAY: usize = 5;
    pub const PILLAR: f64 = 0.6;
}

/// The paper's parking scene: a 60 m × 40 m depot at 0.05 m with perimeter
/// walls and an entrance on the left, two rows of twelve bus bays (3.6 m wide,
/// 9 m deep) facing a 21.4 m central aisle, a bus-sized box in every bay but
/// one, and pillars at the ends of both rows. The bus starts in the entrance
/// heading along the aisle; the goal is the empty bay with the nose pointing
/// out, so it must be entered in reverse. The empty bay is the bottom row's
/// sixth from the entrance ([`parking_bay`]`(5)`).
#[must_use]
pub fn parking() -> Scenario {
    let mut scenario = parking_bay(depot::GOAL_BAY).expect("the default bay is a bay");
    scenario.name = "parking".into();
    scenario
}

/// The depot of [`parking`] with bay `bay` the empty one and the goal: bays
/// 0–11 are the bottom row from the entrance on, 12–23 the top row; `None`
/// for any other number. The built-in name is `parking:BAY`.
#[must_use]
pub fn parking_bay(bay: usize) -> Option<Scenario> {
    use depot::{
        BACK_GAP, BAY_DEPTH, BAY_WIDTH, BAYS_PER_ROW, ENTRANCE, FIRST_BAY_X, LENGTH, PARKED_LENGTH, PARKED_WIDTH,
        PILLAR, WALL, WIDTH,
    };
    let rect = |x0: Real, y0: Real, x1: Real, y1: Real| Obstacle::Polygon {
        vertices: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
    };
    let mut obstacles = vec![
        rect(0.0, 0.0, LENGTH, WALL),
        rect(0.0, WIDTH - WALL, LENGTH, WIDTH),
        rect(LENGTH - WALL, 0.0, LENGTH, WIDTH),
        rect(0.0, 0.0, WALL, ENTRANCE.0),
        rect(0.0, ENTRANCE.1, WALL, WIDTH),
    ];
    // Bottom row backs onto y = WALL and faces +y; the top row mirrors it.
    let rows = [(WALL, 1.0), (WIDTH - WALL, -1.0)];
    if bay >= rows.len() * BAYS_PER_ROW {
        return None;
    }
    let (goal_row, goal_bay) = (bay / BAYS_PER_ROW, bay % BAYS_PER_ROW);
    for (row, &(back_y, facing)) in rows.iter().enumerate() {
        for parked in 0..BAYS_PER_ROW {
            if (row, parked) == (goal_row, goal_bay) {
                continue;
            }
            let x = FIRST_BAY_X + (parked as Real + 0.5) * BAY_WIDTH;
            let y = back_y + facing * (BACK_GAP + 0.5 * PARKED_LENGTH);
            obstacles.push(Obstacle::Rectangle {
                centre: [x, y],
                length_m: PARKED_LENGTH,
                width_m: PARKED_WIDTH,
                heading_rad: FRAC_PI_2,
            });
        }
        // Pillars just outside both ends of the row, at the bay mouths.
        let mouth_y = back_y + facing * (BAY_DEPTH - 0.5 * PILLAR);
        for x in [FIRST_BAY_X - PILLAR, FIRST_BAY_X + BAYS_PER_ROW as Real * BAY_WIDTH + PILLAR] {
            obstacles.push(Obstacle::Rectangle {
                centre: [x, mouth_y],
                length_m: PILLAR,
                width_m: PILLAR,
                heading_rad: 0.0,
            });
        }
    }
    let goal_x = FIRST_BAY_X + (goal_bay as Real + 0.5) * BAY_WIDTH;
    // The bus's rear bumper sits BACK_GAP from the wall: the rear axle is a
    // rear overhang further in; the nose points out of the bay.
    let rear_overhang = VehicleParams::gaz_a65r32().rear_overhang_m();
    let (back_y, facing) = rows[goal_row];
    let goal = Pose2::new(goal_x, back_y + facing * BACK_GAP + facing * rear_overhang, facing * FRAC_PI_2);
    let start = Pose2::new(5.0, 0.5 * (ENTRANCE.0 + ENTRANCE.1), 0.0);
    // The grid's resolution and the planner's settings are the preset's.
    let mut scenario = Scenario {
        name: format!("parking:{bay}"),
        map: MapSource::Obstacles {
            bounds: Bounds { min_x: 0.0, min_y: 0.0, max_x: LENGTH, max_y: WIDTH },
            resolution_m: PARKING_RESOLUTION_M,
            obstacles,
        },
        start,
        goal,
        vehicle: VehicleChoice::Preset("gaz_a65r32".into()),
        planner: PlannerSettings::default(),
    };
    PlannerPreset::Parking.apply(&mut scenario);
    Some(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn splitmix_matches_reference_values() {
        // First outputs for seed 0 from the reference implementation.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn random_scene_obeys_its_rules() {
        for seed in [0, 1, 2, 77] {
            let s = random_100(seed);
            let MapSource::Obstacles { obstacles, .. } = &s.map else { panic!("obstacles") };
            assert_eq!(obstacles.len(), 100);
            for o in obstacles {
                let Obstacle::Rectangle { centre, length_m, width_m, heading_rad } = o else { panic!("rectangles") };
                assert!((2.0..=12.0).contains(length_m) && (2.0..=12.0).contains(width_m));
                assert!((0.0..=PI).contains(heading_rad));
                assert!((centre[0] - 10.0).hypot(centre[1] - 10.0) >= 15.0);
                assert!((centre[0] - 190.0).hypot(centre[1] - 190.0) >= 15.0);
            }
        }
        assert_ne!(random_100(1), random_100(2));
        assert_eq!(random_100(5), random_100(5));
    }

    #[test]
    fn builtin_names() {
        assert_eq!(builtin("random-100:7").unwrap().unwrap().name, "random-100:7");
        assert!(builtin("random-100:x").unwrap().is_err());
        assert!(builtin("nothing").is_none());
        assert_eq!(builtin("parking").unwrap().unwrap().name, "parking");
    }

    /// A map far from the origin (TPCAP's lie some 10⁹ m out) is turned
    /// about its own centre: it stays where it was and within the limit.
    #[test]
    fn a_far_map_is_turned_about_its_centre() {
        let (dx, dy) = (7e9, -8e9);
        let shift = |p: [Real; 2]| [p[0] + dx, p[1] + dy];
        let mut far = parking();
        let MapSource::Obstacles { bounds, obstacles, .. } = &mut far.map else { panic!("obstacles") };
        for o in obstacles.iter_mut() {
            match o {
                Obstacle::Polygon { vertices } => vertices.iter_mut().for_each(|v| *v = shift(*v)),
                Obstacle::Rectangle { centre, .. } => *centre = shift(*centre),
                _ => panic!("parking has polygons and rectangles"),
            }
        }
        let b = *bounds;
        *bounds = Bounds { min_x: b.min_x + dx, max_x: b.max_x + dx, min_y: b.min_y + dy, max_y: b.max_y + dy };
        let centre = [0.5 * (bounds.min_x + bounds.max_x), 0.5 * (bounds.min_y + bounds.max_y)];
        for pose in [&mut far.start, &mut far.goal] {
            *pose = Pose2::new(pose.x() + dx, pose.y() + dy, pose.theta());
        }
        for (angle, mirror) in [(FRAC_PI_4, false), (PI, true), (3.0 * FRAC_PI_4, false)] {
            let t = turned(&far, angle, mirror);
            t.resolve(std::path::Path::new("")).unwrap_or_else(|e| panic!("{}: {e}", t.name));
            let MapSource::Obstacles { bounds, .. } = &t.map else { panic!("obstacles") };
            let turned_centre = [0.5 * (bounds.min_x + bounds.max_x), 0.5 * (bounds.min_y + bounds.max_y)];
            assert!((turned_centre[0] - centre[0]).abs() < 1e-3, "{turned_centre:?} against {centre:?}");
            assert!((turned_centre[1] - centre[1]).abs() < 1e-3, "{turned_centre:?} against {centre:?}");
        }
    }
}
