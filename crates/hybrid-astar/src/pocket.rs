//! Getting out of a goal pocket: a goal so tightly enclosed (a parallel slot
//! a few tenths of a metre longer than the car) that no motion of the main
//! search can reach it under the grid's conservative check.
//!
//! [`goal_is_pocketed`] tells such a goal: no full-lock or straight arc of
//! [`PocketConfig::probe_m`] from it, in either gear, is free on the grid.
//! [`escape`] then searches outwards from the goal over short strokes,
//! checked against an exact clearance (the caller's: the obstacles as given,
//! not the grid), until the car stands where the grid has room again. Every
//! stroke is reversible, so the strokes driven back from that exit, last
//! first and each in the other gear, lead exactly into the goal; the main
//! search plans to the exit, and the two paths join there.
//!
//! The search is best-first over a fine lattice (`cell_m`, `heading_step_rad`,
//! and the gear of the stroke into the state): cost is the length driven plus
//! `gear_change_penalty_m` per change of gear, guided by how far the pose's
//! exact clearance is below `exit_clearance_m`. Each stroke is swept
//! adaptively: at a pose of exact clearance `c`, the next `c − margin` of
//! body motion is certainly free, so no point of the body ever comes nearer
//! than `margin_m` to an obstacle along the way.

use crate::search::KeyHasher;
use kinopath_collision::CollisionChecker;
use kinopath_vehicle_model::PathPose;
use kinopath_vehicle_model::{Footprint, PlacedPose, Pose2, Real, VehicleParams, arc_pose};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::BuildHasherDefault;

/// Settings of the pocket check and of the escape search. Lengths in metres.
/// What each setting trades is in `docs/tuning.md`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
#[non_exhaustive]
pub struct PocketConfig {
    /// Whether a pocketed goal is escaped at all; default `true`.
    pub enabled: bool,
    /// Length of the probing arcs from the goal, m (> 0): a goal none of whose
    /// probes is free on the grid is in a pocket. Default 0.5.
    pub probe_m: Real,
    /// Least exact clearance of the body along every stroke, m (> 0); default 0.02.
    pub margin_m: Real,
    /// Longest single stroke, m (> 0); default 1.2.
    pub max_stroke_m: Real,
    /// Shortest stroke worth taking, m (> 0, at most `max_stroke_m`); default 0.04.
    pub min_stroke_m: Real,
    /// Position step of the lattice that tells states apart, m (> 0); default 0.02.
    pub cell_m: Real,
    /// Heading step of that lattice, rad (> 0); default 1°.
    pub heading_step_rad: Real,
    /// Cost of each change of gear, m of driving (≥ 0); default 1.
    pub gear_change_penalty_m: Real,
    /// Weight of the guidance: cost per metre of clearance still missing (≥ 0);
    /// default 20.
    pub guidance_weight: Real,
    /// Exact clearance at which the car counts as out, when the grid also lets it
    /// go (its probes are not all blocked), m (> 0); default 0.3.
    pub exit_clearance_m: Real,
    /// Most states expanded before giving up (1 … 100 000); default 20 000.
    pub max_expansions: usize,
}

impl Default for PocketConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            probe_m: 0.5,
            margin_m: 0.02,
            max_stroke_m: 1.2,
            min_stroke_m: 0.04,
            cell_m: 0.02,
            heading_step_rad: 1.0_f64.to_radians(),
            gear_change_penalty_m: 1.0,
            guidance_weight: 20.0,
            exit_clearance_m: 0.3,
            max_expansions: 20_000,
        }
    }
}

impl PocketConfig {
    /// Checks every value; the error names the field (as `pocket.…`).
    pub fn validate(&self) -> Result<(), crate::FailureKind> {
        use crate::search::invalid;
        use kinopath_vehicle_model::check::{non_negative, positive};
        for (field, v) in [
            ("pocket.probe_m", self.probe_m),
            ("pocket.margin_m", self.margin_m),
            ("pocket.max_stroke_m", self.max_stroke_m),
            ("pocket.min_stroke_m", self.min_stroke_m),
            ("pocket.cell_m", self.cell_m),
            ("pocket.heading_step_rad", self.heading_step_rad),
            ("pocket.exit_clearance_m", self.exit_clearance_m),
        ] {
            positive(field, v)?;
        }
        for (field, v) in [
            ("pocket.gear_change_penalty_m", self.gear_change_penalty_m),
            ("pocket.guidance_weight", self.guidance_weight),
        ] {
            non_negative(field, v)?;
        }
        if self.min_stroke_m > self.max_stroke_m {
            return Err(invalid("pocket.min_stroke_m", self.min_stroke_m, "must be at most max_stroke_m"));
        }
        // Bounded by its expansions, not the clock: 10⁵ of them are a few
        // seconds (2 × 10⁴ take 0.7 s on a tight box).
        if !(1..=100_000).contains(&self.max_expansions) {
            return Err(invalid("pocket.max_expansions", self.max_expansions, "must be in 1..=100000"));
        }
        Ok(())
    }
}

/// One stroke: a constant-curvature arc in one gear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// Whether it is driven in reverse.
    pub reverse: bool,
    /// Curvature, 1/m (positive to the left when driving forward).
    pub kappa: Real,
    /// Length, m (> 0).
    pub length_m: Real,
}

/// A way out of a goal pocket, to be driven from `exit` into the goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Escape {
    /// Where the car stands out of the pocket.
    pub exit: Pose2,
    /// The strokes from `exit` into the goal, in driving order.
    pub strokes: Vec<Stroke>,
    /// The poses driven, from `exit` (first) to the goal (last), at most the
    /// spacing asked for apart; each flagged with the gear of the stroke into it
    /// (`exit`'s flag is that of the first stroke).
    pub poses: Vec<PathPose>,
    /// Length driven, m.
    pub length_m: Real,
    /// States expanded by the search.
    pub expanded: usize,
}

/// Whether none of the probing arcs from `goal` (full lock either way and
/// straight, forwards and in reverse, `probe_m` long) is free on the grid.
#[must_use]
pub fn goal_is_pocketed(checker: &CollisionChecker<'_>, vehicle: &VehicleParams, goal: &Pose2, probe_m: Real) -> bool {
    let k = vehicle.kappa_max();
    ![-k, 0.0, k].iter().any(|&kappa| [probe_m, -probe_m].iter().any(|&s| checker.arc_is_free(goal, kappa, s)))
}

/// How much cheaper a new way into a lattice state must be to replace the
/// one held, m: a smaller gain would re-expand nearly the same pose.
const REENTRY_GAIN_M: Real = 0.1;

/// A state of the escape search: its pose, the stroke into it and its parent.
struct Node {
    pose: Pose2,
    reverse: Option<bool>,
    cost: Real,
    parent: usize,
    stroke: Option<Stroke>,
    /// The exact clearance at `pose`, measured once.
    clearance_m: Real,
}

/// An open-list entry, lowest priority first.
#[derive(PartialEq)]
struct Open {
    priority: Real,
    node: usize,
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.priority.total_cmp(&self.priority).then(other.node.cmp(&self.node))
    }
}

/// Per metre of the rear axle's travel, how far any point of the body moves
/// on an arc of curvature `kappa`: a point at (x, y) in the vehicle's frame
/// moves |κ|·its distance from the turning centre (0, 1/κ), which is
/// hypot(κx, 1 − κy); the corners move fastest.
fn body_speed(footprint: &Footprint, kappa: Real) -> Real {
    footprint
        .corners_at(&Pose2::new(0.0, 0.0, 0.0))
        .iter()
        .map(|p| (kappa * p.x).hypot(1.0 - kappa * p.y))
        .fold(1.0, Real::max)
}

/// How far the stroke of curvature `kappa` (driven forwards for `sign` 1,
/// in reverse for −1) can go from `from`, whose clearance is `c`, at most
/// `max_m`, with every point of the body at least `margin` from the
/// obstacles by `clearance`, the body moving at most `rate` (see
/// [`body_speed`]): the length, the pose there and its clearance; `None`
/// when it cannot move.
fn sweep(
    from: &PlacedPose,
    mut c: Real,
    (kappa, rate): (Real, Real),
    sign: Real,
    max_m: Real,
    margin: Real,
    clearance: &impl Fn(&PlacedPose) -> Real,
) -> Option<(Real, Pose2, Real)> {
    let (mut s, mut reached) = (0.0, None);
    while s < max_m {
        let step = ((c - margin) / rate).min(max_m - s);
        // Within a millimetre of the margin: as far as this stroke goes.
        if step < 1e-3 {
            break;
        }
        s += step;
        let pose = from.along_arc(kappa, sign * s);
        c = clearance(&pose);
        reached = Some((s, pose.pose, c));
    }
    reached
}

/// Searches from `goal` for a way out of its pocket, every stroke checked by
/// `clearance` (the exact distance from the body at a pose to everything it
/// must not touch, m; 0 on overlap); the car is out where that clearance
/// reaches `exit_clearance_m` and the grid (by `checker`) lets it go. The
/// output poses are at most `path_spacing_m` apart. `None` when the search
/// gives up, and at once for a goal nearer than `margin_m` to an obstacle.
#[must_use]
pub fn escape(
    checker: &CollisionChecker<'_>,
    vehicle: &VehicleParams,
    goal: &Pose2,
    config: &PocketConfig,
    path_spacing_m: Real,
    clearance: impl Fn(&PlacedPose) -> Real + Sync,
) -> Option<Escape> {
    if !(path_spacing_m.is_finite() && path_spacing_m > 0.0) {
        return None;
    }
    let footprint = Footprint::of(vehicle);
    let k = vehicle.kappa_max();
    let arcs = [-k, 0.0, k].map(|kappa| (kappa, body_speed(&footprint, kappa)));
    let key = |p: &Pose2, reverse: Option<bool>| {
        let heading = kinopath_vehicle_model::normalize_angle(p.theta());
        (
            (p.x() / config.cell_m).round() as i64,
            (p.y() / config.cell_m).round() as i64,
            (heading / config.heading_step_rad).round() as i64,
            reverse,
        )
    };
    let missing = |c: Real| (config.exit_clearance_m - c).max(0.0);
    let mut nodes = vec![Node {
        pose: *goal,
        reverse: None,
        cost: 0.0,
        parent: usize::MAX,
        stroke: None,
        clearance_m: clearance(&PlacedPose::new(*goal)),
    }];
    let mut seen: HashMap<_, _, BuildHasherDefault<KeyHasher>> = HashMap::default();
    seen.insert(key(goal, None), 0.0);
    let mut open = BinaryHeap::from([Open { priority: 0.0, node: 0 }]);
    let mut expanded = 0;
    while let Some(Open { node, .. }) = open.pop() {
        if expanded >= config.max_expansions {
            return None;
        }
        let (pose, reverse, cost, here) =
            (nodes[node].pose, nodes[node].reverse, nodes[node].cost, nodes[node].clearance_m);
        // Superseded by a cheaper entry into the same lattice state.
        if seen.get(&key(&pose, reverse)).is_some_and(|&held| held < cost) {
            continue;
        }
        expanded += 1;
        if node != 0 && here >= config.exit_clearance_m && !goal_is_pocketed(checker, vehicle, &pose, config.probe_m) {
            return Some(unwind(&nodes, node, goal, expanded, path_spacing_m));
        }
        // The six sweeps, forwards on one thread and in reverse on another
        // (most of the search's time); what is made of them, in order.
        let placed = PlacedPose::new(pose);
        let sweeps = |sign: Real| {
            arcs.map(|arc| sweep(&placed, here, arc, sign, config.max_stroke_m, config.margin_m, &clearance))
        };
        let (ahead, behind) = rayon::join(|| sweeps(1.0), || sweeps(-1.0));
        for (back, sign, swept) in [(false, 1.0, ahead), (true, -1.0, behind)] {
            for ((kappa, _), swept) in arcs.into_iter().zip(swept) {
                let Some((full, end_of_sweep, c_end)) = swept else { continue };
                // The whole stroke, and three, two and one quarter of it: every
                // part of a free sweep is free.
                for (quarters, fraction) in [(4, 1.0), (3, 0.75), (2, 0.5), (1, 0.25)] {
                    let s = full * fraction;
                    if s < config.min_stroke_m {
                        continue;
                    }
                    let end = if quarters == 4 { end_of_sweep } else { placed.along_arc(kappa, sign * s).pose };
                    let change = if reverse.is_some_and(|r| r != back) { config.gear_change_penalty_m } else { 0.0 };
                    let cost = cost + s + change;
                    // A lattice state is entered again only more cheaply:
                    // that is known before the clearance there is measured.
                    let kk = key(&end, Some(back));
                    if seen.get(&kk).is_some_and(|&held| held <= cost + REENTRY_GAIN_M) {
                        continue;
                    }
                    let c = if quarters == 4 { c_end } else { clearance(&PlacedPose::new(end)) };
                    let id = nodes.len();
                    seen.insert(kk, cost);
                    nodes.push(Node {
                        pose: end,
                        reverse: Some(back),
                        cost,
                        parent: node,
                        stroke: Some(Stroke { reverse: back, kappa, length_m: s }),
                        clearance_m: c,
                    });
                    open.push(Open { priority: cost + config.guidance_weight * missing(c), node: id });
                }
            }
        }
    }
    None
}

/// The strokes from the start of the search (the goal) to `node`, turned
/// into a drive from `node` back into the goal.
fn unwind(nodes: &[Node], node: usize, goal: &Pose2, expanded: usize, spacing_m: Real) -> Escape {
    let mut outward = Vec::new();
    let mut at = node;
    while let Some(stroke) = nodes[at].stroke {
        outward.push((nodes[at].pose, stroke));
        at = nodes[at].parent;
    }
    // `outward` runs from the exit inwards: each entry's stroke led out to its
    // pose; driven back, it starts there in the other gear.
    let exit = nodes[node].pose;
    let strokes: Vec<Stroke> = outward.iter().map(|&(_, s)| Stroke { reverse: !s.reverse, ..s }).collect();
    let mut poses = vec![PathPose { pose: exit, reverse: strokes.first().is_some_and(|s| s.reverse) }];
    for (&(from, _), stroke) in outward.iter().zip(&strokes) {
        let signed = if stroke.reverse { -stroke.length_m } else { stroke.length_m };
        let n = (stroke.length_m / spacing_m).ceil().max(1.0) as usize;
        for i in 1..=n {
            let pose = arc_pose(from, stroke.kappa, signed * i as Real / n as Real);
            poses.push(PathPose { pose, reverse: stroke.reverse });
        }
    }
    // Driven back, the arcs end on the goal up to rounding: end on it exactly.
    if let Some(last) = poses.last_mut() {
        last.pose = *goal;
    }
    let length_m = strokes.iter().map(|s| s.length_m).sum();
    Escape { exit, strokes, poses, length_m, expanded }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_grid::{GridSpec, OccupancyGrid, Outline};
    use kinopath_vehicle_model::parry::query;
    use kinopath_vehicle_model::parry::shape::Cuboid;
    use kinopath_vehicle_model::{Isometry2, Point2, Vector2};
    use kinopath_voronoi_field::{FieldConfig, VoronoiField};

    /// A box obstacle: centre, half extents and heading.
    type Box2 = (Point2, Vector2, Real);

    /// A parallel slot: a car-sized box behind and one ahead, leaving `room_m`
    /// beyond the car's length, and a kerb `kerb_m` to one side (`side` −1:
    /// right, 1: left), the whole scene turned by `turn` about the goal.
    fn slot(car: &VehicleParams, room_m: Real, kerb_m: Real, side: Real, turn: Real) -> (Pose2, Vec<Box2>) {
        let fp = Footprint::of(car);
        let half = 0.5 * fp.width_m();
        let gap = 0.5 * room_m;
        let boxes = [
            (Point2::new(-fp.rear_m() - gap - 2.5, 0.0), Vector2::new(2.5, half)),
            (Point2::new(fp.front_m() + gap + 2.5, 0.0), Vector2::new(2.5, half)),
            (Point2::new(0.0, side * (half + kerb_m + 0.5)), Vector2::new(15.0, 0.5)),
        ];
        scene(turn, &boxes)
    }

    /// A bay: walls `gap_m` either side of the car and `back_m` behind it,
    /// open ahead; the scene turned by `turn` about the goal.
    fn bay(car: &VehicleParams, gap_m: Real, back_m: Real, turn: Real) -> (Pose2, Vec<Box2>) {
        let fp = Footprint::of(car);
        let half = 0.5 * fp.width_m();
        let (mid, len) = (0.5 * (fp.front_m() - fp.rear_m()), 0.5 * fp.length_m());
        let boxes = [
            (Point2::new(mid, half + gap_m + 0.5), Vector2::new(len, 0.5)),
            (Point2::new(mid, -half - gap_m - 0.5), Vector2::new(len, 0.5)),
            (Point2::new(-fp.rear_m() - back_m - 0.5, 0.0), Vector2::new(0.5, half + gap_m + 1.0)),
        ];
        scene(turn, &boxes)
    }

    /// The goal at (20, 20) heading `turn`, with `boxes` (given about a goal at
    /// the origin heading along x) turned and moved with it.
    fn scene(turn: Real, boxes: &[(Point2, Vector2)]) -> (Pose2, Vec<Box2>) {
        let goal = Pose2::new(20.0, 20.0, turn);
        let place = goal.world_from_vehicle();
        (goal, boxes.iter().map(|&(c, h)| (place * c, h, turn)).collect())
    }

    #[test]
    fn tight_parallel_slots_are_left_by_strokes_that_stay_clear() {
        let car = VehicleParams::tpcap();
        // Room beyond the car's length and to the kerb, m; the kerb's side; the scene's heading.
        for (room, kerb, side, turn) in [
            (0.6, 0.2, -1.0, 0.0),
            (0.9, 0.3, -1.0, 0.0),
            (0.5, 0.15, -1.0, 0.0),
            (0.6, 0.2, 1.0, 1.06),
            (0.6, 0.2, -1.0, -2.5),
        ] {
            let (goal, boxes) = slot(&car, room, kerb, side, turn);
            leave(&car, goal, &boxes, &format!("slot {room} / {kerb} / {side} / {turn}"));
        }
    }

    #[test]
    fn a_bay_too_tight_for_the_grid_is_left_in_one_gear() {
        let car = VehicleParams::tpcap();
        for turn in [0.0, 2.0] {
            let (goal, boxes) = bay(&car, 0.04, 0.3, turn);
            let out = leave(&car, goal, &boxes, &format!("bay at {turn}"));
            // Straight in, in one gear: no shuffling where none is needed.
            assert!(out.strokes.iter().all(|s| s.reverse == out.strokes[0].reverse), "{:?}", out.strokes);
        }
    }

    /// Leaves the pocket about `goal` among `boxes` and checks the way out.
    fn leave(car: &VehicleParams, goal: Pose2, boxes: &[Box2], name: &str) -> Escape {
        let fp = Footprint::of(car);
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.05, 800, 800).unwrap());
        for &(c, h, turn) in boxes {
            let place = Pose2::new(c.x, c.y, turn).world_from_vehicle();
            let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(sx, sy)| place * Point2::new(sx * h.x, sy * h.y));
            grid.fill_polygon(&corners, Outline::Conservative).unwrap();
        }
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let checker = CollisionChecker::new(car, &grid, &field);
        let exact = |p: &PlacedPose| {
            let (body, at) = (fp.cuboid(), fp.world_from_body(&p.pose));
            boxes
                .iter()
                .map(|&(c, h, turn)| {
                    let iso = Isometry2::new(c.coords, turn);
                    query::distance(&at, &body, &iso, &Cuboid::new(h)).unwrap()
                })
                .fold(Real::INFINITY, Real::min)
        };
        let config = PocketConfig::default();
        assert!(goal_is_pocketed(&checker, car, &goal, config.probe_m), "{name}: not a pocket");
        let out = escape(&checker, car, &goal, &config, 0.1, exact).unwrap_or_else(|| panic!("no way out of {name}"));
        // Out: clear by the exact measure and free to move on the grid.
        assert!(exact(&PlacedPose::new(out.exit)) >= config.exit_clearance_m);
        assert!(!goal_is_pocketed(&checker, car, &out.exit, config.probe_m));
        // Into the goal exactly, every pose and every stroke clear, poses close.
        assert_eq!(out.poses.first().unwrap().pose, out.exit);
        assert_eq!(out.poses.last().unwrap().pose, goal);
        for p in &out.poses {
            assert!(
                exact(&PlacedPose::new(p.pose)) >= config.margin_m - 1e-9,
                "{name}: {:?} at {}",
                p.pose,
                exact(&PlacedPose::new(p.pose))
            );
        }
        for w in out.poses.windows(2) {
            assert!(w[0].pose.distance_to(&w[1].pose) <= 0.1 + 1e-9);
        }
        // Each stroke, driven from the end of the last, reaches the poses given.
        let mut at = out.exit;
        for s in &out.strokes {
            assert!(s.length_m >= config.min_stroke_m && s.length_m <= config.max_stroke_m);
            at = arc_pose(at, s.kappa, if s.reverse { -s.length_m } else { s.length_m });
            assert!(out.poses.iter().any(|p| p.pose.distance_to(&at) < 1e-9 && p.reverse == s.reverse));
        }
        assert!(at.distance_to(&goal) < 1e-9);
        let length: Real = out.strokes.iter().map(|s| s.length_m).sum();
        assert!((length - out.length_m).abs() < 1e-9);
        out
    }

    #[test]
    fn no_way_out_is_made_up() {
        let car = VehicleParams::tpcap();
        let fp = Footprint::of(&car);
        // A goal nearer the kerb than the margin cannot move at all; with too
        // few expansions to get out, the search gives up.
        for (kerb, expansions) in [(0.01, 20_000), (0.2, 20)] {
            let (goal, boxes) = slot(&car, 0.6, kerb, -1.0, 0.0);
            let grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.05, 800, 800).unwrap());
            let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
            let checker = CollisionChecker::new(&car, &grid, &field);
            let exact = |p: &PlacedPose| {
                let (body, at) = (fp.cuboid(), fp.world_from_body(&p.pose));
                boxes
                    .iter()
                    .map(|&(c, h, turn)| {
                        query::distance(&at, &body, &Isometry2::new(c.coords, turn), &Cuboid::new(h)).unwrap()
                    })
                    .fold(Real::INFINITY, Real::min)
            };
            let config = PocketConfig { max_expansions: expansions, ..PocketConfig::default() };
            assert!(escape(&checker, &car, &goal, &config, 0.1, exact).is_none(), "kerb {kerb}");
        }
    }

    #[test]
    fn an_open_goal_is_not_in_a_pocket() {
        let car = VehicleParams::tpcap();
        let grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.05, 400, 400).unwrap());
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let checker = CollisionChecker::new(&car, &grid, &field);
        assert!(!goal_is_pocketed(&checker, &car, &Pose2::new(10.0, 10.0, 0.3), 0.5));
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = PocketConfig { margin_m: 0.0, ..PocketConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("pocket.margin_m"));
        let bad = PocketConfig { min_stroke_m: 2.0, ..PocketConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("pocket.min_stroke_m"));
        assert!(PocketConfig::default().validate().is_ok());
    }
}
