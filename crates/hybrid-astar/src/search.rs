//! The Hybrid A* search over (x, y, θ, direction), after Dolgov et al. 2008
//! and the paper's equation (2).
//!
//! Nodes hold continuous poses; the closed set is over cells of
//! [`SearchConfig::cell_size_m`] × heading bins × direction, and a cell is
//! reopened when it is reached more cheaply. Successors are arcs at a set of
//! steering angles, forwards and in reverse, long enough to leave the cell.
//! The heuristic is the larger of the obstacle-aware 2-D distance and the
//! obstacle-free Reeds–Shepp (or Dubins) length; in the search from the goal,
//! by default, the Reeds–Shepp path's cost with each metre charged at its
//! gear's rate, as the search charges it.
//! Every few expansions (every one near the goal) the Reeds–Shepp (or Dubins)
//! candidates to the exact goal are tried, cheapest first under the same cost,
//! and the first collision-free one ends the search.

use crate::collision::{CollisionChecker, MotionStart};
use crate::obstacle_heuristic::{CellsSource, CostGrid, HeuristicCache, ObstacleHeuristic, ObstacleHeuristicParams};
use crate::shot_pacing::ShotPacing;
use crate::{dubins, reeds_shepp};
use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{
    PlacedPose, Point2, Pose2, Real, VehicleParams, arc_pose, curvature_from_steer, normalize_angle,
    steer_from_curvature,
};
use kinopath_voronoi_field::VoronoiField;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::time::{Duration, Instant};

/// Which ways the vehicle may drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Motion {
    /// Forwards and in reverse: Reeds–Shepp curves.
    ForwardAndReverse,
    /// Forwards only: Dubins curves.
    ForwardOnly,
}

/// Which end the search starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SearchFrom {
    /// From the start pose forwards in time to the goal.
    Start,
    /// From the goal pose back to the start: the search drives the path
    /// backwards in time, so each of its motions is driven the other way (its
    /// forward motions pay the reverse penalty), and the path it finds is
    /// turned round. Where the goal is tightly enclosed and the start is in the
    /// open, the search from the goal finds its way out at once and its
    /// analytic expansions reach the start easily.
    Goal,
    /// Both searches at once (on two threads where the pool has them); the one
    /// that needs fewer expansions gives the path, the one from the start on a
    /// tie. The other stops as soon as it can no longer win, so on two threads
    /// the wall time is about that of the quicker one (the two share the
    /// machine while both run), and the result does not depend on how the
    /// threads are scheduled. On one thread the search from the start runs
    /// first, to its end, and the other after it, up to the first's count:
    /// up to twice the work of `Start` alone, for the same result as on two.
    #[default]
    Both,
}

/// Settings of the search. Lengths in metres, angles in radians; penalties
/// are dimensionless multipliers of length unless a unit is given.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct SearchConfig {
    /// Side of a closed-set cell, m; `None` means a third of the vehicle's
    /// width, whatever the map's resolution.
    pub cell_size_m: Option<Real>,
    /// Heading bins of the closed set (72: 5° each).
    pub heading_bins: usize,
    /// Steering angles either side of straight: 2 gives five arcs (full and half
    /// steer each way, and straight).
    pub steering_steps: usize,
    /// The fraction of the steering range the search leaves unused (0 to
    /// 0.5): its sharpest arcs and its analytic shots turn at
    /// `(1 − steer_headroom) × max_steer_rad`, so that a vehicle driving the
    /// path still has steering to take back an error on its sharpest turns
    /// (at full lock it has none). 0.03 by default.
    pub steer_headroom: Real,
    /// Arc length of one expansion, m; `None` means just over a cell diagonal,
    /// so every successor leaves its parent's cell.
    pub step_m: Option<Real>,
    /// Which ways the vehicle may drive.
    pub motion: Motion,
    /// Which end the search starts from. A vehicle that only drives forwards
    /// is searched from the start only: `Goal` is refused with
    /// [`Motion::ForwardOnly`], and `Both` runs the search from the start alone.
    pub search_from: SearchFrom,
    /// ν: extra cost per metre driven in reverse (1 doubles it).
    pub reverse_penalty: Real,
    /// ρ: extra cost per metre per unit of Voronoi field.
    pub voronoi_penalty: Real,
    /// σ: cost of each change of direction, m; `None` means 1.5 minimum
    /// turning radii (5.0 m for the TPCAP car, 1.4 m for a 0.5 m robot).
    pub switch_penalty_m: Option<Real>,
    /// Extra cost per metre per radian of steering.
    pub steer_penalty: Real,
    /// Cost per radian of change in steering between motions, m; `None`
    /// means 0.06 minimum turning radii (0.2 m for the TPCAP car).
    pub steer_change_penalty_m: Option<Real>,
    /// Cost of each reversal of the steering along the path (the wheels
    /// turned back the other way, as from turning left to straightening),
    /// m; `None` means half a minimum turning radius (1.7 m for the TPCAP
    /// car, 2.7 m for the bus, 0.5 m for a 0.5 m robot). A turn left, a
    /// straight and a turn left again turns the wheels back twice; the
    /// tracker counts each as a direction correction. Analytic shots are
    /// charged alike.
    pub steer_reversal_penalty_m: Option<Real>,
    /// How long the search from the start goes on after the first analytic
    /// shot that gets through, as a multiple of the expansions it took to find
    /// it: it keeps trying shots, and stops when no open node's estimate is
    /// below the cheapest path found or after this many times as many
    /// expansions again (≥ 0; 0 takes the first shot; infinite waits for the
    /// estimates). The first shot is the cheapest from its node, not the
    /// cheapest path: on open maps it is often a long stretch in reverse from
    /// far off, which a few more expansions replace (`random-100` seeds 1–20:
    /// 8 paths with reversing, 918 m of it, with 0; 2 paths, 130 m, with 1).
    pub shot_patience: Real,
    /// The same for the search from the goal (infinite by default: it waits
    /// for the estimates). Its shots aim at a start in the open and get
    /// through early and from poor places; waiting, the race of
    /// [`SearchFrom::Both`] gives paths as cheap as the search from the start
    /// alone (TPCAP and `parking`: 1 098 against 1 098 in all, in 65 % of the
    /// time), where with 1 they cost 7 % more.
    pub shot_patience_from_goal: Real,
    /// Whether the search from the goal's Reeds–Shepp heuristic charges each
    /// metre at its gear's rate, as its cost does (a metre driven in reverse
    /// at `1 + reverse_penalty`; [`reeds_shepp::cheapest_m`]), rather than
    /// counting length alone. The length prices a reverse metre as a forward
    /// one, so the search floods the motions that pay the penalty: over the
    /// 19 TPCAP cases it searches from end to end (case 7 is left by the
    /// pocket search first), the search from the goal expands 67 974 nodes
    /// instead of 133 047 (case 9 3 366 instead of 12 437, case 19 3 980
    /// instead of 7 876) for paths of the same cost in all (791.0); on
    /// `parking` 331 instead of 121.
    pub gear_rate_heuristic_from_goal: bool,
    /// The same for the search from the start; off by default. With it, the
    /// search reaches a bay it must reverse into with an estimate close to
    /// the truth but for the gear change, which the heuristic does not charge,
    /// and under the weight it expands the whole approach before paying it:
    /// on `parking` 9 206 nodes instead of 176. Over those TPCAP cases it
    /// exhausts case 20's cells at every refinement, and expands 52 831 nodes
    /// on the other 18 where it expanded 63 114.
    pub gear_rate_heuristic_from_start: bool,
    /// Analytic expansions are tried every this many expansions (times one
    /// more for every ten turning radii of distance to the goal), and at every
    /// expansion within two turning radii of it but as
    /// [`Self::shot_backoff`] slows them.
    pub analytic_interval: usize,
    /// Within two turning radii of the goal, after every this many shots in
    /// a row that failed with no path in hand and no expansion nearer the
    /// goal than before, the search waits one more expansion between shots
    /// there, up to [`Self::analytic_interval`] (the shots every
    /// `analytic_interval` expansions go on besides); an expansion nearer the
    /// goal than any before, or a path found, has it try at every one again
    /// (0: always at every one). In a room smaller than the vehicle's turning
    /// circles, where it must back and fill, every shot fails for
    /// thousands of expansions: over the 780 queries of `cargo xtask
    /// realmaps` at 64 the search tries 54 % fewer shots (1.92 M → 0.89 M)
    /// for 0.4 % more expansions, 750 of the paths unchanged and the others'
    /// lengths 0.02 % shorter on the mean (at worst 8.8 % longer, at best
    /// 24 % shorter); the 20 TPCAP cases and the paper's scenes are
    /// unchanged, and of `cargo xtask drive`'s 244 scenes three turned
    /// copies of TPCAP case 13 plan another path.
    pub shot_backoff: usize,
    /// Reeds–Shepp candidates with a segment shorter than this are rejected, m
    /// (0 keeps all).
    pub min_segment_m: Real,
    /// Largest number of expansions of one round of the search (each of
    /// `refinements` has its own) before it gives up. `None`, the default,
    /// scales with the map and the vehicle: twice the round's states over the
    /// map's free area (free area / cell² × heading bins × gears), so that a
    /// search that could close every state is never cut short, and at most
    /// [`Self::DEFAULT_MAX_EXPANSIONS`]. The clock (`time_budget_s`) is then a
    /// safety net well above it, so that the outcome does not depend on the
    /// machine or its load.
    pub max_expansions: Option<usize>,
    /// Wall-clock budget for the whole query, s: the 2-D heuristic's build and
    /// the search, refinements included. The search looks at the clock every
    /// 64 expansions, so it stops within a millisecond or so of the budget;
    /// the heuristic's build, linear in the grid, is not interrupted.
    pub time_budget_s: Real,
    /// Longest path accepted, in output poses (`path_spacing_m` apart): a
    /// longer path is refused with [`FailureKind::PathTooLong`] rather than
    /// handed to stages whose work grows with it, counted before any pose
    /// is made. At most [`Self::MAX_PATH_POSES`].
    pub max_path_poses: usize,
    /// Spacing of the output poses, m (≥ 0.1 mm).
    pub path_spacing_m: Real,
    /// Side of the cells of the 2-D obstacle heuristic, m (rounded to whole
    /// cells of the map); `None` means the coarsest that keeps every wall
    /// whole for the vehicle's width ([`crate::obstacle_heuristic`]: a
    /// little over a third of the width, 0.15 m for a 0.5 m robot, 0.6 m
    /// for a car).
    pub heuristic_cell_m: Option<Real>,
    /// Weight on the heuristic (≥ 1). Above 1 the search is weighted A*:
    /// it expands far fewer nodes and its path costs at most this factor times
    /// the cheapest at the search's discretisation.
    pub heuristic_weight: Real,
    /// When the search closes every reachable state without reaching the
    /// goal, it starts again this many times on cells and steps half as
    /// large each time (a start or goal in a tight pocket that the coarse
    /// motions cannot leave), within the same time budget and expansion
    /// limit. Where a full-lock step would then turn the heading by less
    /// than a heading bin, the bins are halved too: a turn would otherwise
    /// land in its straight neighbour's cell and lose to it, and the search
    /// could no longer turn at all (a car across an aisle a little longer
    /// than itself could not be turned round).
    pub refinements: usize,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            cell_size_m: None,
            heading_bins: 72,
            steering_steps: 2,
            steer_headroom: 0.03,
            step_m: None,
            motion: Motion::ForwardAndReverse,
            search_from: SearchFrom::Both,
            reverse_penalty: 1.0,
            voronoi_penalty: 2.0,
            switch_penalty_m: None,
            steer_penalty: 0.05,
            steer_change_penalty_m: None,
            steer_reversal_penalty_m: None,
            shot_patience: 1.0,
            shot_patience_from_goal: Real::INFINITY,
            gear_rate_heuristic_from_goal: true,
            gear_rate_heuristic_from_start: false,
            analytic_interval: 10,
            shot_backoff: 64,
            min_segment_m: 0.0,
            max_expansions: None,
            time_budget_s: Self::DEFAULT_TIME_BUDGET_S,
            max_path_poses: 100_000,
            path_spacing_m: 0.1,
            heuristic_cell_m: None,
            heuristic_weight: 1.5,
            refinements: 4,
        }
    }
}

/// What the search is asked to solve.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The vehicle.
    pub vehicle: &'a VehicleParams,
    /// The occupancy grid.
    pub grid: &'a OccupancyGrid,
    /// The Voronoi field of that grid.
    pub field: &'a VoronoiField,
    /// Start pose of the rear-axle centre.
    pub start: Pose2,
    /// Goal pose of the rear-axle centre.
    pub goal: Pose2,
}

/// Counts and times of one search.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// Nodes taken off the open list and expanded.
    pub expanded: usize,
    /// Successors generated: cheaper than what their cell held, and collision-free.
    pub generated: usize,
    /// Analytic expansions attempted.
    pub analytic_attempts: usize,
    /// Whether the path came from the search from the goal
    /// ([`SearchFrom::Goal`]); every other count here is that search's.
    pub from_goal: bool,
    /// Expansions of the other search of [`SearchFrom::Both`] before it
    /// stopped (0 when one search ran).
    pub other_expanded: usize,
    /// Time to build the 2-D heuristic.
    pub heuristic_time: Duration,
    /// Cells of the obstacle heuristic settled for this search (the
    /// heuristic grows on demand, inside `search_time`).
    pub heuristic_cells: usize,
    /// Time of the search proper.
    pub search_time: Duration,
    /// Positions of the expanded nodes, in expansion order, for pictures.
    pub explored: Vec<Point2>,
}

/// One pose of a planned path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPose {
    /// The rear-axle pose.
    pub pose: Pose2,
    /// Whether the vehicle drives in reverse on the way to this pose.
    pub reverse: bool,
}

/// Indices of the poses of `poses` where the direction of travel changes:
/// `k` such that the motion into pose `k` and the motion out of it differ.
#[must_use]
pub fn cusps(poses: &[PathPose]) -> Vec<usize> {
    (1..poses.len().saturating_sub(1)).filter(|&k| poses[k].reverse != poses[k + 1].reverse).collect()
}

/// `poses` driven the other way: in the opposite order, each motion in the
/// other gear (the motion into pose `k` is the one that left pose `k`), the
/// first pose flagged with the gear of the first motion, as a path's is.
#[must_use]
pub fn driven_backwards(poses: &[PathPose]) -> Vec<PathPose> {
    let m = poses.len();
    let mut out: Vec<PathPose> =
        (0..m).map(|k| PathPose { pose: poses[m - 1 - k].pose, reverse: k > 0 && !poses[m - k].reverse }).collect();
    if out.len() > 1 {
        out[0].reverse = out[1].reverse;
    }
    out
}

/// A found path.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Poses from start to goal, at most [`SearchConfig::path_spacing_m`] apart.
    pub poses: Vec<PathPose>,
    /// Indices of the poses where the direction of travel changes.
    pub cusps: Vec<usize>,
    /// Cost under equation (2).
    pub cost: Real,
    /// Length driven, m.
    pub length_m: Real,
    /// Counts and times.
    pub stats: SearchStats,
}

/// Why no path came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FailureKind {
    /// A configuration value out of range.
    #[error("search config `{field}` = {value} is invalid: {requirement}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// The value, as text.
        value: String,
        /// What it must be.
        requirement: &'static str,
    },
    /// The start pose's footprint leaves the map.
    #[error("the start pose ({x}, {y}) puts the vehicle outside the map")]
    StartOutsideMap {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
    },
    /// The goal pose's footprint leaves the map.
    #[error("the goal pose ({x}, {y}) puts the vehicle outside the map")]
    GoalOutsideMap {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
    },
    /// The vehicle at the start overlaps an obstacle.
    #[error("the vehicle at the start pose ({x}, {y}) overlaps an obstacle")]
    StartInCollision {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
    },
    /// The vehicle at the goal overlaps an obstacle.
    #[error("the vehicle at the goal pose ({x}, {y}) overlaps an obstacle")]
    GoalInCollision {
        /// x, m.
        x: Real,
        /// y, m.
        y: Real,
    },
    /// Every reachable state was expanded without reaching the goal: no path exists
    /// at this discretisation.
    #[error("no path: the search exhausted every reachable state")]
    Exhausted,
    /// The expansion budget ran out.
    #[error("no path within the budget of {0} expansions")]
    ExpansionLimit(usize),
    /// The time budget ran out.
    #[error("no path within the time budget of {0} s")]
    TimeLimit(Real),
    /// A path was found but has more poses than `max_path_poses`.
    #[error("the path found has {poses} poses, more than max_path_poses = {limit}")]
    PathTooLong {
        /// Poses of the path found.
        poses: usize,
        /// The limit.
        limit: usize,
    },
    /// The problem's Voronoi field was not built from its grid as the grid
    /// is now ([`VoronoiField::is_of`]): of another map, or of this one
    /// before a cell changed. Searching on it would steer by obstacles that
    /// are not there.
    #[error("the Voronoi field was not built from this grid as it is now; rebuild it (VoronoiField::build or rebuild)")]
    FieldOfAnotherGrid,
}

/// A failed search: why, and what it did before giving up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{kind}")]
pub struct PlanFailure {
    /// Why.
    pub kind: FailureKind,
    /// What the search did.
    pub stats: SearchStats,
}

/// Total order on costs for the open list; NaN never enters (costs are sums of
/// finite positive terms and are checked at the boundary).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Open {
    f: Real,
    g: Real,
    node: u32,
    /// How much of the heuristic `f` includes: entries are first queued on
    /// the cheap 2-D heuristic alone.
    stage: Stage,
}

/// How much of the heuristic an open entry's `f` includes ([`Search::push`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    /// The 2-D heuristic alone.
    Planar,
    /// A lower bound on the analytic heuristic ([`Search::h_analytic_bound`]).
    Bound,
    /// The analytic (Reeds–Shepp or Dubins) heuristic too.
    Full,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f, ties to the larger g (deeper), then the older node.
        other.f.total_cmp(&self.f).then_with(|| self.g.total_cmp(&other.g)).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A search node: the motion that reached it from its parent, and the costs.
#[derive(Clone, Copy, Debug)]
struct Node {
    /// The pose, with its heading's sine and cosine.
    placed: PlacedPose,
    reverse: bool,
    steer: Real,
    /// The sign of the last change of `steer` along the path to this node
    /// (0 before any).
    turning: i8,
    g: Real,
    parent: u32,
    key: Key,
}

/// Changes of the wheel angle smaller than this are no change, rad.
const STEER_EPSILON_RAD: Real = 1e-9;

/// Closed-set cell: x, y, heading bin, direction.
type Key = (i32, i32, u16, bool);

/// A small, fast, deterministic hasher for closed-set keys (the `FxHash` mix).
#[derive(Default, Clone, Copy)]
pub(crate) struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_i32(&mut self, v: i32) {
        self.write_u64(u64::from(v as u32));
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
    fn write_isize(&mut self, v: isize) {
        self.write_u64(v as u64);
    }
    fn write_u16(&mut self, v: u16) {
        self.write_u64(u64::from(v));
    }
    fn write_u8(&mut self, v: u8) {
        self.write_u64(u64::from(v));
    }
}

type KeyMap = HashMap<Key, u32, std::hash::BuildHasherDefault<KeyHasher>>;

const NO_PARENT: u32 = u32::MAX;

/// Settings resolved against the vehicle and map.
#[derive(Clone)]
struct Resolved {
    /// The expansions a round may make ([`SearchConfig::max_expansions`]).
    max_expansions: usize,
    /// The map's free area, m², and 2 with reverse, else 1: what the
    /// default expansion limit scales with.
    free_area_m2: Real,
    gears: Real,
    cell_m: Real,
    step_m: Real,
    heading_bins: usize,
    kappas: Vec<Real>,
    steers: Vec<Real>,
    radius_m: Real,
    /// The wheel angle of a turn at `radius_m`, rad.
    shot_steer_rad: Real,
    switch_m: Real,
    steer_change_m: Real,
    steer_reversal_m: Real,
}

/// A configuration error; the value is written as Rust's `Debug` writes it,
/// so that 1e-300 reads `1e-300`, not three hundred digits.
pub(crate) fn invalid(field: &'static str, value: impl std::fmt::Debug, requirement: &'static str) -> FailureKind {
    FailureKind::InvalidConfig { field, value: format!("{value:?}"), requirement }
}

pub(crate) fn positive(field: &'static str, v: Real) -> Result<(), FailureKind> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(field, v, "must be finite and > 0")) }
}

/// A penalty or a length added to costs: finite, ≥ 0 and at most 10⁶, past
/// which the costs it adds swamp every distance (and at 10³⁰⁰ overflow to
/// infinity, which no node can be queued at).
fn non_negative(field: &'static str, v: Real) -> Result<(), FailureKind> {
    if (0.0..=1e6).contains(&v) { Ok(()) } else { Err(invalid(field, v, "must be finite and in [0, 1e6]")) }
}

impl SearchConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), FailureKind> {
        // A closed-set cell or a step of a micrometre or of a kilometre is no
        // discretisation of a vehicle's motion.
        for (field, v) in [("cell_size_m", self.cell_size_m), ("step_m", self.step_m)] {
            if let Some(v) = v
                && !(0.001..=100.0).contains(&v)
            {
                return Err(invalid(field, v, "must be finite and in [0.001, 100] m"));
            }
        }
        if self.heading_bins == 0 || self.heading_bins > usize::from(u16::MAX) {
            return Err(invalid("heading_bins", self.heading_bins, "must be in 1..=65535"));
        }
        if !(self.steer_headroom.is_finite() && (0.0..0.5).contains(&self.steer_headroom)) {
            return Err(invalid("steer_headroom", self.steer_headroom, "must be in [0, 0.5)"));
        }
        if self.steering_steps == 0 || self.steering_steps > 16 {
            return Err(invalid("steering_steps", self.steering_steps, "must be in 1..=16"));
        }
        if self.search_from == SearchFrom::Goal && self.motion == Motion::ForwardOnly {
            return Err(invalid(
                "search_from",
                "Goal",
                "needs motion ForwardAndReverse: a forward-only vehicle is searched from the start",
            ));
        }
        non_negative("reverse_penalty", self.reverse_penalty)?;
        non_negative("voronoi_penalty", self.voronoi_penalty)?;
        if let Some(p) = self.switch_penalty_m {
            non_negative("switch_penalty_m", p)?;
        }
        non_negative("steer_penalty", self.steer_penalty)?;
        if let Some(p) = self.steer_change_penalty_m {
            non_negative("steer_change_penalty_m", p)?;
        }
        if let Some(p) = self.steer_reversal_penalty_m {
            non_negative("steer_reversal_penalty_m", p)?;
        }
        non_negative("min_segment_m", self.min_segment_m)?;
        for (field, patience) in
            [("shot_patience", self.shot_patience), ("shot_patience_from_goal", self.shot_patience_from_goal)]
        {
            if patience.is_nan() || patience < 0.0 {
                return Err(invalid(field, patience, "must be >= 0 (infinite allowed)"));
            }
        }
        if self.analytic_interval == 0 {
            return Err(invalid("analytic_interval", 0, "must be at least 1"));
        }
        // Every expansion keeps its node: 10⁷ of them are about a gigabyte.
        if let Some(n) = self.max_expansions
            && !(1..=10_000_000).contains(&n)
        {
            return Err(invalid("max_expansions", n, "must be in 1..=10000000"));
        }
        positive("time_budget_s", self.time_budget_s)?;
        if !(2..=Self::MAX_PATH_POSES).contains(&self.max_path_poses) {
            return Err(invalid(
                "max_path_poses",
                self.max_path_poses,
                "must be in 2..=10000000 (a start and a goal, at least)",
            ));
        }
        if !(self.path_spacing_m.is_finite() && self.path_spacing_m >= 1e-4) {
            return Err(invalid("path_spacing_m", self.path_spacing_m, "must be finite and >= 0.0001 m"));
        }
        if let Some(c) = self.heuristic_cell_m
            && !(0.001..=1000.0).contains(&c)
        {
            return Err(invalid("heuristic_cell_m", c, "must be finite and in [0.001, 1000] m"));
        }
        if !(self.heuristic_weight.is_finite() && self.heuristic_weight >= 1.0) {
            return Err(invalid("heuristic_weight", self.heuristic_weight, "must be finite and >= 1"));
        }
        Ok(())
    }

    /// The search's resolved settings for `vehicle` on a map of
    /// `free_area_m2` of free space.
    fn resolve(&self, vehicle: &VehicleParams, free_area_m2: Real) -> Resolved {
        let cell_m = self.cell_size_m.unwrap_or(vehicle.width_m() / 3.0);
        let step_m = self.step_m.unwrap_or(cell_m * std::f64::consts::SQRT_2 * 1.05);
        let n = self.steering_steps as i64;
        let max_steer = vehicle.max_steer_rad() * (1.0 - self.steer_headroom);
        let steers: Vec<Real> = (-n..=n).map(|i| max_steer * i as Real / n as Real).collect();
        let kappas = steers.iter().map(|&s| curvature_from_steer(vehicle.wheelbase_m(), s)).collect();
        let radius_m = vehicle.wheelbase_m() / max_steer.tan();
        let mut resolved = Resolved {
            max_expansions: 0,
            free_area_m2,
            gears: if self.motion == Motion::ForwardOnly { 1.0 } else { 2.0 },
            cell_m,
            step_m,
            heading_bins: self.heading_bins,
            kappas,
            steers,
            radius_m,
            shot_steer_rad: steer_from_curvature(vehicle.wheelbase_m(), 1.0 / radius_m).abs(),
            switch_m: self.switch_penalty_for(vehicle),
            steer_change_m: self
                .steer_change_penalty_m
                .unwrap_or(Self::STEER_CHANGE_PER_RADIUS * vehicle.min_turning_radius_m()),
            steer_reversal_m: self
                .steer_reversal_penalty_m
                .unwrap_or(Self::STEER_REVERSAL_PER_RADIUS * vehicle.min_turning_radius_m()),
        };
        resolved.max_expansions = self.expansion_limit(&resolved);
        resolved
    }

    /// The expansion limit of a round with `resolved`'s cells and bins.
    fn expansion_limit(&self, resolved: &Resolved) -> usize {
        self.max_expansions.unwrap_or_else(|| {
            let states = resolved.free_area_m2 / (resolved.cell_m * resolved.cell_m)
                * resolved.heading_bins as Real
                * resolved.gears;
            // `as` saturates; at least one expansion.
            ((2.0 * states) as usize).clamp(1, Self::DEFAULT_MAX_EXPANSIONS)
        })
    }

    /// The most `max_path_poses` may be: ten million poses, a third of a
    /// gigabyte, a path of a thousand kilometres at the default spacing.
    pub const MAX_PATH_POSES: usize = 10_000_000;

    /// The most expansions a round of the search makes when
    /// `max_expansions` is `None`: about 3 s at the 100 k expansions a
    /// second measured on building floors (`cargo xtask realmaps`), 19 s at
    /// the slowest, 16 k a second on the 4 M-cell maps; the hardest solvable
    /// query there needs 186 k.
    pub const DEFAULT_MAX_EXPANSIONS: usize = 300_000;

    /// The default `time_budget_s`, s: a safety net three times the time
    /// the slowest measured rate takes to reach the expansion limit.
    pub const DEFAULT_TIME_BUDGET_S: Real = 60.0;

    /// A full-lock step must turn the heading by at least this many bins.
    pub const MIN_BINS_PER_STEP: Real = 1.1;

    /// σ per minimum turning radius when `switch_penalty_m` is `None`.
    pub const SWITCH_PER_RADIUS: Real = 1.5;
    /// The steering-change cost per radian per minimum turning radius when
    /// `steer_change_penalty_m` is `None`.
    pub const STEER_CHANGE_PER_RADIUS: Real = 0.06;
    /// The cost of a reversal of the steering per minimum turning radius
    /// when `steer_reversal_penalty_m` is `None`.
    pub const STEER_REVERSAL_PER_RADIUS: Real = 0.5;

    /// σ for `vehicle`, m: the setting, or 1.5 turning radii.
    #[must_use]
    pub fn switch_penalty_for(&self, vehicle: &VehicleParams) -> Real {
        self.switch_penalty_m.unwrap_or(Self::SWITCH_PER_RADIUS * vehicle.min_turning_radius_m())
    }
}

impl Resolved {
    /// The next refinement: cells and steps half as large, and heading bins
    /// half as wide where a full-lock step would no longer turn through
    /// [`SearchConfig::MIN_BINS_PER_STEP`] of them.
    fn refine(&mut self) {
        self.cell_m *= 0.5;
        self.step_m *= 0.5;
        let max = usize::from(u16::MAX);
        while self.heading_bins < max
            && self.step_m / self.radius_m
                < SearchConfig::MIN_BINS_PER_STEP * std::f64::consts::TAU / self.heading_bins as Real
        {
            self.heading_bins = (2 * self.heading_bins).min(max);
        }
    }

    /// [`Self::refine`], with the expansion limit of the finer round.
    fn refine_for(&mut self, config: &SearchConfig) {
        self.refine();
        self.max_expansions = config.expansion_limit(self);
    }
}

/// One search: the borrowed problem, the settings, and the per-query state
/// (cleared by dropping it, in time proportional to what it touched).
struct Search<'a> {
    /// The problem as this search sees it: from the goal to the start when
    /// `backward`.
    problem: Problem<'a>,
    /// Whether this is the search from the goal, whose motions are driven the
    /// other way.
    backward: bool,
    /// The other search of [`SearchFrom::Both`], when it runs.
    race: Option<&'a Race>,
    config: &'a SearchConfig,
    resolved: Resolved,
    checker: CollisionChecker<'a>,
    heuristic: ObstacleHeuristic,
    nodes: Vec<Node>,
    best: KeyMap,
    open: BinaryHeap<Open>,
    /// The analytic paths of the last attempt (a buffer kept for the next).
    shots: Vec<Tried>,
    /// The order the shots are tried in (indices into `shots`), kept with them.
    shot_order: Vec<usize>,
    stats: SearchStats,
}

/// An analytic path tried from a node: its motions (reverse, curvature,
/// length; at most five), its length, its cost without the field, and the
/// path it came from.
#[derive(Clone, Copy, Debug)]
struct Tried {
    motions: [(bool, Real, Real); 5],
    count: usize,
    length_m: Real,
    bound: Real,
    source: ShotSource,
}

impl Tried {
    fn new(source: ShotSource, r: Real) -> Self {
        let mut tried = Self { motions: [(false, 0.0, 0.0); 5], count: 0, length_m: 0.0, bound: 0.0, source };
        let mut add = |back: bool, kappa: Real, length: Real| {
            tried.motions[tried.count] = (back, kappa, length);
            tried.count += 1;
        };
        match source {
            ShotSource::ReedsShepp(candidate) => {
                for s in candidate.segments() {
                    add(s.gear == reeds_shepp::Gear::Backward, rs_curvature(s.steer, r), s.length_m);
                }
                tried.length_m = candidate.length_m();
            }
            ShotSource::Dubins(path) => {
                for (&kappa, l) in dubins_curvatures(path.word, r).iter().zip(path.lengths_m) {
                    if l > 0.0 {
                        add(false, kappa, l);
                    }
                }
                tried.length_m = path.length_m();
            }
        }
        tried
    }

    fn legs(&self) -> &[(bool, Real, Real)] {
        &self.motions[..self.count]
    }
}

/// Where a tried analytic path came from.
#[derive(Clone, Copy, Debug)]
enum ShotSource {
    ReedsShepp(reeds_shepp::Candidate),
    Dubins(dubins::Path),
}

/// An analytic expansion's path to the goal.
enum Shot {
    ReedsShepp(reeds_shepp::Path),
    Dubins(dubins::Path),
}

/// The two searches of [`SearchFrom::Both`]: how many expansions each needed
/// to find its path, `usize::MAX` until it has one.
struct Race {
    found_after: [AtomicUsize; 2],
}

impl Race {
    /// The most expansions the search from `backward`'s end may make in all
    /// and still win: as many as the other needed (ties go to the search
    /// from the start), or one fewer for the search from the goal.
    fn limit(&self, backward: bool) -> usize {
        let other = self.found_after[usize::from(!backward)].load(AtomicOrdering::Relaxed);
        if backward { other.saturating_sub(1) } else { other }
    }

    fn finish(&self, backward: bool, expanded: usize) {
        self.found_after[usize::from(backward)].store(expanded, AtomicOrdering::Relaxed);
    }
}

/// Why one search stopped without a path.
enum Halt {
    /// It failed on its own.
    Failed(FailureKind),
    /// The other search of the race found its path in fewer expansions than
    /// this one could.
    Outrun,
}

/// Plans a path from `problem.start` to exactly `problem.goal`.
///
/// Each call builds the obstacle heuristic's cells over the whole map
/// again, a pass linear in the map's cells (about 146 M instructions on a
/// 2000 × 2000 map, as much as a typical query's search there): to plan several
/// queries on one map, keep a [`HeuristicCache`] and call [`plan_cached`].
// A failure carries its statistics by design; it is returned once per query.
#[allow(clippy::result_large_err)]
pub fn plan(problem: &Problem<'_>, config: &SearchConfig) -> Result<Plan, PlanFailure> {
    plan_cached(problem, config, &HeuristicCache::new())
}

/// [`plan`], with the obstacle heuristics kept in `cache` from query to
/// query: the heuristic's cells are built once, at the first query, and a
/// query to a goal planned to before, on the same map, grows that goal's
/// heuristic further instead of starting it again. A query of another grid
/// (or the same one changed), field configuration or vehicle builds new
/// cells, so the cache is never stale; it pays on one map and vehicle.
///
/// Refused with [`FailureKind::FieldOfAnotherGrid`] when `problem.field` was
/// not built from `problem.grid` as it is now.
#[allow(clippy::result_large_err)]
pub fn plan_cached(problem: &Problem<'_>, config: &SearchConfig, cache: &HeuristicCache) -> Result<Plan, PlanFailure> {
    let fail = |kind, stats| PlanFailure { kind, stats };
    config.validate().map_err(|k| fail(k, SearchStats::default()))?;
    if !problem.field.is_of(problem.grid) {
        return Err(fail(FailureKind::FieldOfAnotherGrid, SearchStats::default()));
    }
    let grid_fingerprint = problem.grid.fingerprint();
    let checker = CollisionChecker::new(problem.vehicle, problem.grid, problem.field);
    let (start, goal) = (problem.start, problem.goal);
    let off_map = |p: &Pose2| !checker.footprint_on_grid(p);
    if off_map(&start) {
        return Err(fail(FailureKind::StartOutsideMap { x: start.x(), y: start.y() }, SearchStats::default()));
    }
    if off_map(&goal) {
        return Err(fail(FailureKind::GoalOutsideMap { x: goal.x(), y: goal.y() }, SearchStats::default()));
    }
    if !checker.pose_is_free(&start) {
        return Err(fail(FailureKind::StartInCollision { x: start.x(), y: start.y() }, SearchStats::default()));
    }
    if !checker.pose_is_free(&goal) {
        return Err(fail(FailureKind::GoalInCollision { x: goal.x(), y: goal.y() }, SearchStats::default()));
    }
    let started = Instant::now();
    // The heuristic's cells serve both ends: built here, before the race,
    // their build has the query's threads to itself.
    let source = CellsSource { grid_fingerprint, field: *problem.field.config() };
    let heuristics = Heuristics { cells: heuristic_cells(problem, config, &checker, cache, &source), cache };
    let cells_time = started.elapsed();
    let one = |backward, race| search_one(problem, config, &checker, started, backward, race, &heuristics);
    let (outcome, other_expanded) = match (config.search_from, config.motion) {
        (SearchFrom::Start, _) | (SearchFrom::Both, Motion::ForwardOnly) => (one(false, None), 0),
        (SearchFrom::Goal, _) => (one(true, None), 0),
        (SearchFrom::Both, Motion::ForwardAndReverse) => {
            let race = Race { found_after: [AtomicUsize::new(usize::MAX), AtomicUsize::new(usize::MAX)] };
            let (forward, backward) = rayon::join(|| one(false, Some(&race)), || one(true, Some(&race)));
            race_winner(&race, forward, backward)
        }
    };
    match outcome {
        Ok(mut found) => {
            found.stats.other_expanded = other_expanded;
            found.stats.heuristic_time += cells_time;
            Ok(found)
        }
        Err((Halt::Failed(kind), mut stats)) => {
            stats.other_expanded = other_expanded;
            stats.heuristic_time += cells_time;
            Err(fail(kind, stats))
        }
        // Only a search that lost to a found path is outrun, and then the
        // found path is the outcome.
        Err((Halt::Outrun, stats)) => Err(fail(FailureKind::Exhausted, stats)),
    }
}

/// One search's outcome: its path, or why it stopped and what it had done.
type Outcome = Result<Plan, (Halt, SearchStats)>;

/// The outcome of [`SearchFrom::Both`] and the expansions of the other search:
/// the path of fewer expansions (the one from the start on a tie), else the
/// failure of the search from the start. The other's expansions are counted
/// up to where it could no longer win, so the count does not depend on how
/// far it got before it saw that.
fn race_winner(race: &Race, forward: Outcome, backward: Outcome) -> (Outcome, usize) {
    let expanded = |o: &Outcome| match o {
        Ok(p) => p.stats.expanded,
        Err((_, stats)) => stats.expanded,
    };
    let (f, b) = (expanded(&forward), expanded(&backward));
    let backward_wins = match (&forward, &backward) {
        (Ok(_), Ok(_)) => b < f,
        (Err(_), Ok(_)) | (Err((Halt::Outrun, _)), Err(_)) => true,
        (Ok(_) | Err(_), Err(_)) => false,
    };
    if backward_wins { (backward, f.min(race.limit(false))) } else { (forward, b.min(race.limit(true))) }
}

/// The search from one end, refinements included; a path found from the goal
/// is returned turned round, from the start.
// The failure carries its statistics, as `plan`'s does.
#[allow(clippy::result_large_err)]
fn search_one(
    problem: &Problem<'_>,
    config: &SearchConfig,
    checker: &CollisionChecker<'_>,
    started: Instant,
    backward: bool,
    race: Option<&Race>,
    heuristics: &Heuristics<'_>,
) -> Outcome {
    let seen = if backward { Problem { start: problem.goal, goal: problem.start, ..*problem } } else { *problem };
    let t = Instant::now();
    let heuristic = obstacle_heuristic(&seen, checker, heuristics);
    let mut stats = SearchStats { heuristic_time: t.elapsed(), from_goal: backward, ..SearchStats::default() };
    let settled_before = heuristic.settled();
    let t = Instant::now();
    let free_area_m2 = seen.grid.free_count() as Real * seen.grid.spec().resolution_m().powi(2);
    let mut resolved = config.resolve(seen.vehicle, free_area_m2);
    let mut heuristic = Some(heuristic);
    let mut round = 0;
    loop {
        let mut search = Search {
            problem: seen,
            backward,
            race,
            config,
            resolved: resolved.clone(),
            checker: checker.clone(),
            heuristic: heuristic.take().expect("the heuristic is handed back after every round"),
            nodes: Vec::new(),
            best: KeyMap::default(),
            open: BinaryHeap::new(),
            shots: Vec::new(),
            shot_order: Vec::new(),
            // The expansion limit is shared by the rounds.
            stats: SearchStats { expanded: stats.expanded, ..SearchStats::default() },
        };
        let outcome = search.run(started);
        stats.expanded = search.stats.expanded;
        stats.generated += search.stats.generated;
        stats.analytic_attempts += search.stats.analytic_attempts;
        stats.explored.append(&mut search.stats.explored);
        stats.search_time = t.elapsed();
        stats.heuristic_cells = search.heuristic.settled() - settled_before;
        match outcome {
            Ok((node, shot)) => {
                // Counted before a pose is made: a fine spacing on a long
                // path would otherwise allocate without bound.
                let poses = search.pose_count(node, &shot);
                if poses > config.max_path_poses {
                    heuristics.cache.put(search.heuristic);
                    let kind = FailureKind::PathTooLong { poses, limit: config.max_path_poses };
                    return Err((Halt::Failed(kind), stats));
                }
                let found = search.assemble(node, &shot, stats);
                heuristics.cache.put(search.heuristic);
                debug_assert_eq!(found.poses.len(), poses);
                // Only a path that is returned counts in the race.
                if let Some(race) = race {
                    race.finish(backward, found.stats.expanded);
                }
                return Ok(if backward { turned_round(found, problem) } else { found });
            }
            Err(Halt::Failed(FailureKind::Exhausted)) if round < config.refinements => {
                round += 1;
                resolved.refine_for(config);
                heuristic = Some(search.heuristic);
            }
            Err(halt) => {
                heuristics.cache.put(search.heuristic);
                return Err((halt, stats));
            }
        }
    }
}

/// A query's obstacle heuristics: the cache they are kept in, and the
/// cells of its map, which both ends search over.
struct Heuristics<'a> {
    cells: Arc<CostGrid>,
    cache: &'a HeuristicCache,
}

/// The obstacle heuristic of `seen`'s goal, heading for its start: the one
/// the cache keeps for that goal, or a new one over the cells.
fn obstacle_heuristic(
    seen: &Problem<'_>,
    checker: &CollisionChecker<'_>,
    heuristics: &Heuristics<'_>,
) -> ObstacleHeuristic {
    let footprint = checker.footprint();
    let (goal, start) = (footprint.centre_at(&seen.goal), footprint.centre_at(&seen.start));
    match heuristics.cache.take(&heuristics.cells, goal) {
        Some(mut kept) => {
            kept.head_for(start);
            kept
        }
        None => ObstacleHeuristic::new(Arc::clone(&heuristics.cells), goal, start),
    }
}

/// The obstacle heuristic's cells for `problem`'s map and vehicle: the ones
/// `cache` keeps, or new ones (then kept).
fn heuristic_cells(
    problem: &Problem<'_>,
    config: &SearchConfig,
    checker: &CollisionChecker<'_>,
    cache: &HeuristicCache,
    source: &CellsSource,
) -> Arc<CostGrid> {
    let footprint = checker.footprint();
    let resolution = problem.grid.spec().resolution_m();
    let factor = config.heuristic_cell_m.map_or_else(
        || ObstacleHeuristicParams::wall_keeping_factor(footprint.width_m(), resolution),
        |cell| (cell / resolution).round().max(1.0) as usize,
    );
    let params = ObstacleHeuristicParams {
        clearance_m: footprint.inscribed_radius_m(),
        factor,
        voronoi_penalty: config.voronoi_penalty,
    };
    cache.cells(&params, source, || {
        CostGrid::new(problem.grid, problem.field.obstacle_distances(), problem.field.field_values(), &params)
    })
}

/// A path found from the goal back to the start, as the path from the start:
/// the poses in the opposite order, each motion driven the other way (the
/// motion into pose `k` is the one that left pose `k` in the search's path).
/// The ends are the problem's own poses exactly.
fn turned_round(found: Plan, problem: &Problem<'_>) -> Plan {
    let mut poses = driven_backwards(&found.poses);
    if let Some(first) = poses.first_mut() {
        first.pose = problem.start;
    }
    if let Some(last) = poses.last_mut() {
        last.pose = problem.goal;
    }
    let cusps = cusps(&poses);
    Plan { poses, cusps, ..found }
}

impl Search<'_> {
    fn key(&self, pose: &Pose2, reverse: bool) -> Key {
        let origin = self.problem.grid.spec().origin();
        let cx = ((pose.x() - origin.x) / self.resolved.cell_m).floor() as i32;
        let cy = ((pose.y() - origin.y) / self.resolved.cell_m).floor() as i32;
        let bins = self.resolved.heading_bins;
        let turn = (pose.theta() + std::f64::consts::PI) / std::f64::consts::TAU;
        let bin = ((turn * bins as Real).floor() as usize).min(bins - 1) as u16;
        (cx, cy, bin, reverse)
    }

    /// `ρ_V` where the vehicle is: at the middle of its body.
    fn field_at(&self, pose: &PlacedPose) -> Real {
        let centre = pose.to_world(Point2::new(self.checker.footprint().centre_offset_m(), 0.0));
        self.problem.field.voronoi_field(centre).value
    }

    /// The analytic heuristic: the obstacle-free Reeds–Shepp (or Dubins)
    /// length to the goal; or, where this search's
    /// `gear_rate_heuristic_from_*` says so, the cheapest Reeds–Shepp word
    /// with each metre charged at its gear's rate as the search charges it (a
    /// metre in reverse costs `1 + reverse_penalty`;
    /// [`reeds_shepp::cheapest_m`]). Gear changes are not charged: a longer
    /// path can often do without them.
    fn h_analytic(&self, pose: &Pose2) -> Real {
        let rates = if self.backward {
            self.config.gear_rate_heuristic_from_goal
        } else {
            self.config.gear_rate_heuristic_from_start
        };
        let analytic = match self.config.motion {
            Motion::ForwardAndReverse if !rates => {
                reeds_shepp::distance_m(pose, &self.problem.goal, self.resolved.radius_m)
            }
            Motion::ForwardAndReverse => reeds_shepp::cheapest_m(
                pose,
                &self.problem.goal,
                self.resolved.radius_m,
                1.0 + self.reverse_charge(false),
                1.0 + self.reverse_charge(true),
            ),
            Motion::ForwardOnly => dubins::distance_m(pose, &self.problem.goal, self.resolved.radius_m),
        };
        analytic.unwrap_or(0.0)
    }

    /// A lower bound on [`Self::h_analytic`], cheap: every Reeds–Shepp (or
    /// Dubins) path is at least as long as the straight line to the goal
    /// and turns the heading, at radius `r`, by at least the wrapped
    /// difference of the headings, and no metre costs less than 1. It is
    /// shortened by a millionth and by a billionth of the radius (the
    /// words drop pieces below 1e-12 radii and round by about 1e-16 radii,
    /// which a goal micrometres away would feel) so that rounding never lifts
    /// it above the heuristic it bounds: the order of expansions stays the
    /// full one.
    fn h_analytic_bound(&self, pose: &Pose2) -> Real {
        let goal = &self.problem.goal;
        let r = self.resolved.radius_m;
        let straight = pose.distance_to(goal);
        let turn = r * normalize_angle(goal.theta() - pose.theta()).abs();
        let bound = straight.max(turn) * (1.0 - 1e-6) - 1e-9 * r;
        if bound.is_finite() { bound.max(0.0) } else { 0.0 }
    }

    /// Queues a node on the cheap 2-D heuristic; the analytic one is added
    /// when the node reaches the front of the queue (lazy evaluation: most
    /// queued nodes are never expanded, so most analytic lengths are never
    /// needed). The order of expansions is that of the full heuristic.
    fn push(&mut self, node: Node) {
        let centre = node.placed.to_world(Point2::new(self.checker.footprint().centre_offset_m(), 0.0));
        let f = node.g + self.config.heuristic_weight * self.heuristic.cost_m(centre);
        if !f.is_finite() {
            return;
        }
        let index = self.nodes.len() as u32;
        self.best.insert(node.key, index);
        self.nodes.push(node);
        self.open.push(Open { f, g: node.g, node: index, stage: Stage::Planar });
    }

    fn run(&mut self, started: Instant) -> Result<(u32, Shot), Halt> {
        let start = self.problem.start;
        // Both directions at the start: the first motion may go either way
        // without a switch penalty.
        let directions: &[bool] = match self.config.motion {
            Motion::ForwardAndReverse => &[false, true],
            Motion::ForwardOnly => &[false],
        };
        for &reverse in directions {
            let key = self.key(&start, reverse);
            self.push(Node {
                placed: PlacedPose::new(start),
                reverse,
                steer: 0.0,
                turning: 0,
                g: 0.0,
                parent: NO_PARENT,
                key,
            });
        }
        // A budget beyond what a Duration holds (about 5.8e11 years) is no budget.
        let budget = Duration::try_from_secs_f64(self.config.time_budget_s).unwrap_or(Duration::MAX);
        let deadline = started.checked_add(budget);
        let near_goal = 2.0 * self.resolved.radius_m;
        // After the first shot that gets through, the search goes on for a
        // cheaper path (see `SearchConfig::shot_patience`): the cheapest so
        // far, as (cost, node, shot), and when to stop looking.
        let patience = if self.backward { self.config.shot_patience_from_goal } else { self.config.shot_patience };
        let mut found: Option<(Real, u32, Shot)> = None;
        let mut give_up_at = usize::MAX;
        let mut pacing = ShotPacing::new(near_goal, self.config.shot_backoff, self.config.analytic_interval);
        while let Some(Open { f, g, node, stage }) = self.open.pop() {
            if let Some((cost, _, _)) = &found
                && (f >= *cost || self.stats.expanded >= give_up_at)
            {
                break;
            }
            let current = self.nodes[node as usize];
            // Skip entries superseded by a cheaper arrival in the same cell.
            if g > current.g || self.best.get(&current.key) != Some(&node) {
                continue;
            }
            // The analytic heuristic costs dozens of arctangents: a node
            // whose cheap bound on it already puts it behind the front goes
            // back on that bound, and most such are never taken out again.
            if stage == Stage::Planar {
                let with_bound = current.g + self.config.heuristic_weight * self.h_analytic_bound(&current.placed.pose);
                if with_bound > f {
                    self.open.push(Open { f: with_bound, g, node, stage: Stage::Bound });
                    continue;
                }
            }
            if stage != Stage::Full {
                let with_analytic = current.g + self.config.heuristic_weight * self.h_analytic(&current.placed.pose);
                if with_analytic > f {
                    self.open.push(Open { f: with_analytic, g, node, stage: Stage::Full });
                    continue;
                }
            }
            // Out of budget with a path in hand, the path is the answer.
            if self.stats.expanded >= self.resolved.max_expansions {
                if found.is_some() {
                    break;
                }
                return Err(Halt::Failed(FailureKind::ExpansionLimit(self.resolved.max_expansions)));
            }
            if self.stats.expanded.is_multiple_of(64) && started.elapsed() > budget {
                if found.is_some() {
                    break;
                }
                return Err(Halt::Failed(FailureKind::TimeLimit(self.config.time_budget_s)));
            }
            if let Some(race) = self.race
                && self.stats.expanded >= race.limit(self.backward)
            {
                return Err(Halt::Outrun);
            }
            self.stats.expanded += 1;
            self.stats.explored.push(current.placed.pose.position());
            // Shots from far away rarely get through; try them less often the
            // farther the node is (every `analytic_interval` expansions per
            // ten turning circles of distance), and near the goal as
            // `ShotPacing` says: at every expansion, but where they keep failing.
            let distance = current.placed.pose.distance_to(&self.problem.goal);
            let circles = (distance / (10.0 * self.resolved.radius_m)) as usize;
            let interval = self.config.analytic_interval.saturating_mul(circles.saturating_add(1)).max(1);
            let ceiling = found.as_ref().map_or(Real::INFINITY, |(cost, _, _)| cost - current.g);
            let near = pacing.near_shot(self.stats.expanded, distance, found.is_some());
            let shot = (near || self.stats.expanded % interval == 1)
                .then(|| self.analytic(&current, ceiling, deadline))
                .flatten();
            if near && found.is_none() && shot.is_none() {
                pacing.failed(self.stats.expanded);
            }
            if let Some((cost, shot)) = shot {
                if found.is_none() {
                    let more = patience * self.stats.expanded as Real;
                    // A float beyond usize saturates in the cast; the sum too.
                    give_up_at = self.stats.expanded.saturating_add(more.ceil() as usize);
                }
                found = Some((current.g + cost, node, shot));
            }
            self.expand(node, &current);
        }
        match found {
            Some((_, node, shot)) => Ok((node, shot)),
            None => Err(Halt::Failed(FailureKind::Exhausted)),
        }
    }

    fn expand(&mut self, index: u32, current: &Node) {
        let c = self.config;
        let directions: &[bool] = match c.motion {
            Motion::ForwardAndReverse => &[false, true],
            Motion::ForwardOnly => &[false],
        };
        // The successors all start here: what their checks find here is kept.
        let from = MotionStart::placed(current.placed);
        for &reverse in directions {
            for k in 0..self.resolved.kappas.len() {
                let (kappa, steer) = (self.resolved.kappas[k], self.resolved.steers[k]);
                let step = self.resolved.step_m;
                let distance = if reverse { -step } else { step };
                let placed = current.placed.along_arc(kappa, distance);
                let pose = placed.pose;
                let switch = current.parent != NO_PARENT && reverse != current.reverse;
                let rev = self.reverse_charge(reverse);
                let switch_m = if switch { self.resolved.switch_m } else { 0.0 };
                let (turning, reversal_m) = self.steer_reversal(current.turning, steer - current.steer);
                let steering_m = self.resolved.steer_change_m * (steer - current.steer).abs() + reversal_m;
                // A successor no cheaper than what its cell holds is dropped
                // whether or not it collides: test that first, as the motion's
                // collision check costs a hundred times more. The cost without
                // the field's term is tested before the field is sampled (the
                // term is never negative, and rounding keeps the order).
                let key = self.key(&pose, reverse);
                let held = self.best.get(&key).map(|&other| self.nodes[other as usize].g);
                let g_without_field =
                    current.g + step * (1.0 + rev + c.steer_penalty * steer.abs()) + switch_m + steering_m;
                if held.is_some_and(|held| held <= g_without_field) {
                    continue;
                }
                // The field is charged where the driven motion ends: here, for
                // a motion of the search from the goal.
                let driven_to = if self.backward { &current.placed } else { &placed };
                let g = current.g
                    + step * (1.0 + rev + c.voronoi_penalty * self.field_at(driven_to) + c.steer_penalty * steer.abs())
                    + switch_m
                    + steering_m;
                if held.is_some_and(|held| held <= g) {
                    continue;
                }
                if !self.checker.arc_is_free_from(&from, kappa, distance) {
                    continue;
                }
                self.stats.generated += 1;
                self.push(Node { placed, reverse, steer, turning, g, parent: index, key });
            }
        }
    }

    /// The sign of the steering's last change after a change of `change`
    /// from a path whose last change had sign `turning`, and the cost of the
    /// change: the reversal penalty when it turns the wheels back.
    fn steer_reversal(&self, turning: i8, change: Real) -> (i8, Real) {
        // A shot's turns and the motions at full lock differ by rounding.
        let sign = if change > STEER_EPSILON_RAD {
            1
        } else if change < -STEER_EPSILON_RAD {
            -1
        } else {
            return (turning, 0.0);
        };
        (sign, if turning == -sign { self.resolved.steer_reversal_m } else { 0.0 })
    }

    /// The reverse penalty per metre of a motion this search makes in gear
    /// `reverse`: searched from the goal, every motion is driven the other way.
    fn reverse_charge(&self, reverse: bool) -> Real {
        if reverse == self.backward { 0.0 } else { self.config.reverse_penalty }
    }

    /// Cost of an analytic path from `from` under the search's cost; without
    /// the Voronoi term (a lower bound) unless `with_field`.
    fn shot_cost(&self, from: &Node, segments: &[(bool, Real, Real)], with_field: bool) -> Real {
        let c = self.config;
        let mut cost = 0.0;
        let mut reverse = from.reverse;
        let mut pose = from.placed.pose;
        let first = from.parent == NO_PARENT;
        let (mut turning, mut last_steer) = (from.turning, from.steer);
        for (i, &(back, kappa, length)) in segments.iter().enumerate() {
            if back != reverse && !(first && i == 0) {
                cost += self.resolved.switch_m;
            }
            reverse = back;
            // Voronoi cost sampled every metre along the segment: the field
            // varies over metres, and shots are long.
            let pieces = length.ceil().max(1.0) as usize;
            let signed = if back { -length } else { length };
            let mut field_sum = 0.0;
            if with_field {
                // At the end of each piece as it is driven: from the goal,
                // the pieces are driven towards their start.
                let ends = if self.backward { 0..pieces } else { 1..pieces + 1 };
                let placed = PlacedPose::new(pose);
                for j in ends {
                    field_sum += self.field_at(&placed.along_arc(kappa, signed * j as Real / pieces as Real));
                }
            }
            // A shot's turns are all at the search's radius, whose wheel angle is kept.
            let steer = if kappa.abs().to_bits() == (1.0 / self.resolved.radius_m).to_bits() {
                self.resolved.shot_steer_rad
            } else {
                steer_from_curvature(self.problem.vehicle.wheelbase_m(), kappa).abs()
            };
            let signed_steer = if kappa == 0.0 { 0.0 } else { steer.copysign(kappa) };
            let (now_turning, reversal_m) = self.steer_reversal(turning, signed_steer - last_steer);
            cost += reversal_m;
            (turning, last_steer) = (now_turning, signed_steer);
            cost += length * (1.0 + self.reverse_charge(back) + c.steer_penalty * steer)
                + c.voronoi_penalty * field_sum * length / pieces as Real;
            if with_field {
                pose = arc_pose(pose, kappa, signed);
            }
        }
        cost
    }

    /// Tries the analytic paths from `node` to the goal and gives the
    /// collision-free one of least cost (the first in the order of their
    /// costs without the field, then of their lengths, on an exact tie), with
    /// its cost; only those costing less than `ceiling` are tried, and none
    /// once `deadline` has passed (a shot's sweep is the longest piece of
    /// work between two looks at the clock).
    fn analytic(&mut self, node: &Node, ceiling: Real, deadline: Option<Instant>) -> Option<(Real, Shot)> {
        self.stats.analytic_attempts += 1;
        let r = self.resolved.radius_m;
        let goal = self.problem.goal;
        let min_seg = self.config.min_segment_m;
        // The candidates are weighed in a buffer kept from attempt to
        // attempt: near the goal they come at most `analytic_interval`
        // expansions apart.
        let mut candidates = std::mem::take(&mut self.shots);
        candidates.clear();
        match self.config.motion {
            Motion::ForwardAndReverse => {
                reeds_shepp::for_each_candidate(&node.placed.pose, &goal, r, |candidate| {
                    if candidate.segments().iter().all(|s| s.length_m >= min_seg) {
                        candidates.push(Tried::new(ShotSource::ReedsShepp(*candidate), r));
                    }
                });
            }
            Motion::ForwardOnly => {
                for path in dubins::all_paths(&node.placed.pose, &goal, r) {
                    if path.lengths_m.iter().all(|&l| l >= min_seg || l == 0.0) {
                        candidates.push(Tried::new(ShotSource::Dubins(path), r));
                    }
                }
            }
        }
        // The cost without the Voronoi term is a lower bound on the full cost:
        // candidates are taken in its order until it reaches the full cost of
        // the cheapest free one so far (or the ceiling). Most attempts find
        // none free, so until one is found a candidate is checked first and
        // costed (sampling the field along it) only when free; after, it is
        // costed first and checked only when it would be cheaper. Either way
        // the outcome is the free candidate of least full cost.
        for c in &mut candidates {
            c.bound = self.shot_cost(node, c.legs(), false);
        }
        // Their indices are sorted, not the candidates (a few hundred bytes each).
        let mut order = std::mem::take(&mut self.shot_order);
        order.clear();
        order.extend(0..candidates.len());
        order.sort_by(|&a, &b| {
            let (a, b) = (&candidates[a], &candidates[b]);
            a.bound.total_cmp(&b.bound).then(a.length_m.total_cmp(&b.length_m))
        });
        let checker = &self.checker;
        // The cheap certain-hit pass over the whole path first (most shots
        // fail, most within their first motion), then the sweep. The first
        // motions all start at the node: each curvature and direction is
        // stepped once for all the candidates that begin with it.
        let mut fan = checker.fan_out(node.placed);
        let mut is_free = |segments: &[(bool, Real, Real)]| {
            let Some(&(back, kappa, length)) = segments.first() else { return true };
            !fan.certainly_hits(kappa, if back { -length } else { length })
                && !legs(node.placed.pose, segments)
                    .skip(1)
                    .any(|(pose, kappa, signed)| checker.arc_certainly_hits(&pose, kappa, signed))
                && legs(node.placed.pose, segments)
                    .all(|(pose, kappa, signed)| checker.arc_sweep_is_free(&pose, kappa, signed))
        };
        let mut best: Option<(Real, usize)> = None;
        for &i in &order {
            let tried = &candidates[i];
            let beat = best.map_or(ceiling, |(cost, _)| cost);
            if tried.bound >= beat || deadline.is_some_and(|d| Instant::now() > d) {
                break;
            }
            if best.is_some() {
                let cost = self.shot_cost(node, tried.legs(), true);
                if cost < beat && is_free(tried.legs()) {
                    best = Some((cost, i));
                }
            } else if is_free(tried.legs()) {
                let cost = self.shot_cost(node, tried.legs(), true);
                if cost < beat {
                    best = Some((cost, i));
                }
            }
        }
        let found = best.map(|(cost, i)| {
            let shot = match candidates[i].source {
                ShotSource::ReedsShepp(candidate) => Shot::ReedsShepp(candidate.to_path()),
                ShotSource::Dubins(path) => Shot::Dubins(path),
            };
            (cost, shot)
        });
        self.shots = candidates;
        self.shot_order = order;
        found
    }
    /// How many poses [`Self::assemble`] makes of the path ending at node
    /// `last` and `shot`, counted without making them (saturating).
    fn pose_count(&self, last: u32, shot: &Shot) -> usize {
        let mut arcs = 0_usize;
        let mut i = last;
        while self.nodes[i as usize].parent != NO_PARENT {
            arcs += 1;
            i = self.nodes[i as usize].parent;
        }
        let (r, spacing) = (self.resolved.radius_m, self.config.path_spacing_m);
        let pieces = (self.resolved.step_m / spacing).ceil().max(1.0);
        let pieces = if pieces < usize::MAX as Real { pieces as usize } else { usize::MAX };
        let shot_poses = match shot {
            Shot::ReedsShepp(p) => p.sample_count(r, spacing),
            Shot::Dubins(p) => p.sample_count(r, spacing),
        };
        // The shot's first pose is the chain's last.
        arcs.saturating_mul(pieces).saturating_add(shot_poses)
    }

    /// The path from the start through `last` and the analytic shot, sampled.
    fn assemble(&self, last: u32, shot: &Shot, stats: SearchStats) -> Plan {
        let c = self.config;
        let r = self.resolved.radius_m;
        let mut chain = Vec::new();
        let mut i = last;
        while i != NO_PARENT {
            chain.push(i);
            i = self.nodes[i as usize].parent;
        }
        chain.reverse();
        let start_node = self.nodes[chain[0] as usize];
        let mut poses = vec![PathPose { pose: self.problem.start, reverse: start_node.reverse }];
        let mut length = 0.0;
        // Each node was reached by one arc from its parent: redraw it finely.
        for pair in chain.windows(2) {
            let (from, to) = (self.nodes[pair[0] as usize], self.nodes[pair[1] as usize]);
            let kappa = curvature_from_steer(self.problem.vehicle.wheelbase_m(), to.steer);
            let step = self.resolved.step_m;
            let signed = if to.reverse { -step } else { step };
            let pieces = (step / c.path_spacing_m).ceil().max(1.0) as usize;
            for j in 1..=pieces {
                poses.push(PathPose {
                    pose: arc_pose(from.placed.pose, kappa, signed * j as Real / pieces as Real),
                    reverse: to.reverse,
                });
            }
            length += step;
        }
        let tail = self.nodes[last as usize].placed.pose;
        let (shot_poses, shot_len): (Vec<PathPose>, Real) = match shot {
            Shot::ReedsShepp(p) => (
                p.sample(&tail, r, c.path_spacing_m)
                    .into_iter()
                    .skip(1)
                    .map(|(pose, gear)| PathPose { pose, reverse: gear == reeds_shepp::Gear::Backward })
                    .collect(),
                p.length_m(),
            ),
            Shot::Dubins(p) => (
                p.sample(&tail, r, c.path_spacing_m)
                    .into_iter()
                    .skip(1)
                    .map(|pose| PathPose { pose, reverse: false })
                    .collect(),
                p.length_m(),
            ),
        };
        poses.extend(shot_poses);
        // The shot ends on the goal up to rounding; the path ends on it exactly.
        if let Some(last) = poses.last_mut() {
            last.pose = self.problem.goal;
        }
        length += shot_len;
        // The first pose drives the way the path first moves.
        if poses.len() > 1 {
            poses[0].reverse = poses[1].reverse;
        }
        let cusps = cusps(&poses);
        let cost =
            self.nodes[last as usize].g + self.shot_cost(&self.nodes[last as usize], &shot_segments(shot, r), true);
        Plan { poses, cusps, cost, length_m: length, stats }
    }
}

/// Each motion of an analytic path from `start`: the pose it starts from, its
/// curvature and its signed length.
fn legs(start: Pose2, segments: &[(bool, Real, Real)]) -> impl Iterator<Item = (Pose2, Real, Real)> + '_ {
    segments.iter().scan(start, |pose, &(back, kappa, length)| {
        let signed = if back { -length } else { length };
        let from = *pose;
        *pose = arc_pose(from, kappa, signed);
        Some((from, kappa, signed))
    })
}

fn dubins_curvatures(word: dubins::Word, r: Real) -> [Real; 3] {
    let (l, s, rt) = (1.0 / r, 0.0, -1.0 / r);
    match word {
        dubins::Word::Lsl => [l, s, l],
        dubins::Word::Rsr => [rt, s, rt],
        dubins::Word::Lsr => [l, s, rt],
        dubins::Word::Rsl => [rt, s, l],
        dubins::Word::Rlr => [rt, l, rt],
        dubins::Word::Lrl => [l, rt, l],
    }
}

/// The signed curvature of a Reeds–Shepp steer at radius `r`.
fn rs_curvature(steer: reeds_shepp::Steer, r: Real) -> Real {
    match steer {
        reeds_shepp::Steer::Left => 1.0 / r,
        reeds_shepp::Steer::Straight => 0.0,
        reeds_shepp::Steer::Right => -1.0 / r,
    }
}

fn shot_segments(shot: &Shot, r: Real) -> Vec<(bool, Real, Real)> {
    match shot {
        Shot::ReedsShepp(p) => p
            .segments
            .iter()
            .map(|s| (s.gear == reeds_shepp::Gear::Backward, rs_curvature(s.steer, r), s.length_m))
            .collect(),
        Shot::Dubins(p) => dubins_curvatures(p.word, r)
            .iter()
            .zip(p.lengths_m)
            .filter(|(_, l)| *l > 0.0)
            .map(|(&k, l)| (false, k, l))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinopath_grid::{GridSpec, Outline};
    use kinopath_voronoi_field::FieldConfig;

    /// A 40 m × 30 m yard with a wall in the middle that leaves a gap at the top.
    fn yard(closed: bool) -> OccupancyGrid {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 400, 300).unwrap());
        let top = if closed { 30.0 } else { 22.0 };
        grid.fill_polygon(
            &[Point2::new(19.0, 0.0), Point2::new(21.0, 0.0), Point2::new(21.0, top), Point2::new(19.0, top)],
            Outline::Conservative,
        )
        .unwrap();
        grid
    }

    #[allow(clippy::result_large_err)] // as `plan` itself
    fn solve(grid: &OccupancyGrid, start: Pose2, goal: Pose2, config: &SearchConfig) -> Result<Plan, PlanFailure> {
        let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        plan(&Problem { vehicle: &car, grid, field: &field, start, goal }, config)
    }

    #[test]
    fn a_car_across_an_aisle_a_metre_longer_than_itself_turns_round() {
        // An aisle along y, 5.7 m wide between walls (5.6 m as rasterised),
        // and the 4.69 m car across it, to be turned to drive along it: only
        // steps of an eighth of the first (12 cm) fit the turns, and every
        // refinement's full-lock step must still change the heading bin, or
        // the search closes its few states and gives up (it did, after 74
        // expansions).
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 80, 250).unwrap());
        for x in [(0.0, 0.3), (6.0, 8.0)] {
            let wall = [Point2::new(x.0, 0.0), Point2::new(x.1, 0.0), Point2::new(x.1, 25.0), Point2::new(x.0, 25.0)];
            grid.fill_polygon(&wall, Outline::Conservative).unwrap();
        }
        let start = Pose2::new(4.47, 8.0, std::f64::consts::PI);
        let goal = Pose2::new(3.15, 16.0, std::f64::consts::FRAC_PI_2);
        let p = solve(&grid, start, goal, &SearchConfig::default()).unwrap();
        assert!(!p.cusps.is_empty());
        assert_drivable(&grid, &p, start, goal);
    }

    #[test]
    fn in_a_room_where_the_car_must_back_and_fill_failing_shots_back_off() {
        // A closed room 9 m × 7 m and the 4.69 m car to be turned round in
        // it: every shot fails until the car has worked its way round.
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 100, 80).unwrap());
        for wall in [(0.0, 0.0, 10.0, 0.5), (0.0, 7.5, 10.0, 8.0), (0.0, 0.0, 0.5, 8.0), (9.5, 0.0, 10.0, 8.0)] {
            let (x0, y0, x1, y1) = wall;
            let corners = [Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)];
            grid.fill_polygon(&corners, Outline::Conservative).unwrap();
        }
        let start = Pose2::new(3.5, 4.0, 0.0);
        let goal = Pose2::new(6.5, 4.0, std::f64::consts::PI);
        let every = SearchConfig { shot_backoff: 0, search_from: SearchFrom::Start, ..SearchConfig::default() };
        let paced = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
        let (every, paced) = (solve(&grid, start, goal, &every).unwrap(), solve(&grid, start, goal, &paced).unwrap());
        for p in [&every, &paced] {
            assert!(p.cusps.len() >= 2, "{} cusps", p.cusps.len());
            assert_drivable(&grid, p, start, goal);
        }
        // The whole room is within two turning radii of the goal: without
        // the backoff every expansion shoots (1 735 of 1 735), with it a
        // third fewer do (1 171 of 1 760).
        let (e, p) = (&every.stats, &paced.stats);
        assert_eq!(e.analytic_attempts, e.expanded);
        assert!(4 * p.analytic_attempts < 3 * p.expanded, "{} shots in {} expansions", p.analytic_attempts, p.expanded);
    }

    #[test]
    fn finds_a_detour_that_ends_exactly_at_the_goal() {
        let grid = yard(false);
        let goal = Pose2::new(33.0, 5.0, -1.0);
        let p = solve(&grid, Pose2::new(6.0, 5.0, 0.3), goal, &SearchConfig::default()).unwrap();
        let end = p.poses.last().unwrap().pose;
        assert!(end.distance_to(&goal) < 1e-9 && end.heading_error_to(&goal) < 1e-9);
        // Around the wall: the path climbs above its top.
        assert!(p.poses.iter().any(|q| q.pose.y() > 22.0));
        assert!(p.poses.windows(2).all(|w| w[0].pose.distance_to(&w[1].pose) <= 0.1 + 1e-9));
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        let check = CollisionChecker::new(&car, &grid, &field);
        assert!(p.poses.iter().all(|q| check.pose_is_free(&q.pose)));
        assert!(p.length_m > (goal.position() - Point2::new(6.0, 5.0)).norm());
        assert!(p.cost >= p.length_m);
    }

    /// The analytic heuristic at `at` of a search of `config` to `goal`
    /// (from the goal when `backward`) for the TPCAP car, with its cheap
    /// lower bound.
    fn analytic_heuristics(at: Pose2, goal: Pose2, backward: bool, config: &SearchConfig) -> (Real, Real) {
        let grid = yard(false);
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        let checker = CollisionChecker::new(&car, &grid, &field);
        let params = ObstacleHeuristicParams { clearance_m: 0.0, factor: 10, voronoi_penalty: 0.0 };
        let cells = std::sync::Arc::new(CostGrid::new(&grid, field.obstacle_distances(), &[], &params));
        let heuristic = ObstacleHeuristic::new(cells, goal.position(), at.position());
        let search = Search {
            problem: Problem { vehicle: &car, grid: &grid, field: &field, start: at, goal },
            backward,
            race: None,
            config,
            resolved: config.resolve(&car, 1e4),
            checker,
            heuristic,
            nodes: Vec::new(),
            best: KeyMap::default(),
            open: BinaryHeap::new(),
            shots: Vec::new(),
            shot_order: Vec::new(),
            stats: SearchStats::default(),
        };
        (search.h_analytic(&at), search.h_analytic_bound(&at))
    }

    proptest::proptest! {
        /// The cheap bound never exceeds the analytic heuristic it stands
        /// for, whichever search and heuristic (so the order of expansions
        /// is the full heuristic's), and is the heuristic itself, but for
        /// its millionth, straight ahead or on the spot.
        #[test]
        fn the_cheap_bound_is_below_the_analytic_heuristic(
            at in (-30.0..30.0_f64, -30.0..30.0_f64, -3.2..3.2_f64),
            goal in (-30.0..30.0_f64, -30.0..30.0_f64, -3.2..3.2_f64),
            backward in proptest::bool::ANY,
            which in 0..3_u8,
        ) {
            let config = match which {
                0 => SearchConfig::default(),
                1 => SearchConfig { gear_rate_heuristic_from_start: true, ..SearchConfig::default() },
                _ => SearchConfig { motion: Motion::ForwardOnly, ..SearchConfig::default() },
            };
            let backward = backward && config.motion == Motion::ForwardAndReverse;
            let (at, goal) = (Pose2::new(at.0, at.1, at.2), Pose2::new(goal.0, goal.1, goal.2));
            let (h, bound) = analytic_heuristics(at, goal, backward, &config);
            proptest::prop_assert!(bound >= 0.0 && bound < h || h == 0.0 && bound == 0.0, "{} against {}", bound, h);
            let ahead = Pose2::new(at.x() + 7.0 * at.theta().cos(), at.y() + 7.0 * at.theta().sin(), at.theta());
            let (h, bound) = analytic_heuristics(at, ahead, false, &SearchConfig::default());
            proptest::prop_assert!(bound < h && bound > h * (1.0 - 2e-6), "{} against {}", bound, h);
            let turned = Pose2::new(at.x(), at.y(), at.theta() + 1.0);
            let (h, bound) = analytic_heuristics(at, turned, false, &SearchConfig::default());
            proptest::prop_assert!(bound < h, "{} against {}", bound, h);
            // A goal micrometres away, where the words' own rounding shows.
            for near in [1e-6, 2e-7, 1e-11] {
                let close = Pose2::new(at.x() + near * goal.x().signum(), at.y() + near * 0.5, at.theta());
                let (h, bound) = analytic_heuristics(at, close, backward, &config);
                proptest::prop_assert!((0.0..=h).contains(&bound), "{} against {} at {} m", bound, h, near);
            }
        }
    }

    #[test]
    fn the_analytic_heuristic_charges_reversing_as_the_search_does() {
        let from = Pose2::new(12.0, 10.0, 0.0);
        let behind = Pose2::new(4.0, 10.0, 0.0);
        let h = |at: Pose2, goal: Pose2, backward: bool, config: &SearchConfig| {
            analytic_heuristics(at, goal, backward, config).0
        };
        let both = SearchConfig { gear_rate_heuristic_from_start: true, ..SearchConfig::default() };
        // 8 m straight back: dear for the search from the start, which
        // reverses; the search from the goal's reverse motions are driven
        // forwards, at the plain rate.
        let back = h(from, behind, false, &both);
        assert!(back > 8.0 + 1e-6 && back <= (1.0 + both.reverse_penalty) * 8.0 + 1e-9, "{back}");
        assert!((h(from, behind, true, &both) - 8.0).abs() < 1e-9);
        // 8 m straight ahead: the search from the goal's forward motions are
        // driven in reverse, and charged; by default only that search charges.
        let defaults = SearchConfig::default();
        assert!(h(behind, from, true, &defaults) > 8.0 + 1e-6);
        assert!((h(behind, from, false, &defaults) - 8.0).abs() < 1e-9);
        assert!((h(from, behind, false, &defaults) - 8.0).abs() < 1e-9);
        // Off, the length alone, whichever search.
        let off = SearchConfig { gear_rate_heuristic_from_goal: false, ..SearchConfig::default() };
        assert!((h(behind, from, true, &off) - 8.0).abs() < 1e-9);
    }

    #[test]
    fn forward_only_never_reverses() {
        let grid = yard(false);
        let config = SearchConfig { motion: Motion::ForwardOnly, ..SearchConfig::default() };
        let p = solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 8.0, 3.0), &config).unwrap();
        assert!(p.poses.iter().all(|q| !q.reverse) && p.cusps.is_empty());
        let end = p.poses.last().unwrap().pose;
        assert!(end.distance_to(&Pose2::new(33.0, 8.0, 3.0)) < 1e-9);
    }

    /// Every motion of `p` goes the way its gear says, and it runs exactly
    /// from `start` to `goal` on free poses.
    fn assert_drivable(grid: &OccupancyGrid, p: &Plan, start: Pose2, goal: Pose2) {
        assert_eq!(p.poses.first().unwrap().pose, start);
        assert_eq!(p.poses.last().unwrap().pose, goal);
        assert_eq!(p.cusps, cusps(&p.poses));
        let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        let checker = CollisionChecker::new(&car, grid, &field);
        for pair in p.poses.windows(2) {
            let (a, b) = (pair[0].pose, pair[1].pose);
            assert!(checker.pose_is_free(&b));
            let along = (b.x() - a.x()) * a.theta().cos() + (b.y() - a.y()) * a.theta().sin();
            assert!(if pair[1].reverse { along < 0.0 } else { along > 0.0 }, "{pair:?} drives against its gear");
        }
    }

    /// Length of `p` driven in reverse, m.
    fn reversed_m(p: &Plan) -> Real {
        p.poses.windows(2).filter(|w| w[1].reverse).map(|w| w[0].pose.distance_to(&w[1].pose)).sum()
    }

    #[test]
    fn the_search_from_the_goal_is_turned_round() {
        let grid = yard(false);
        let from_goal = SearchConfig { search_from: SearchFrom::Goal, ..SearchConfig::default() };
        // Into a bay backwards, and around the wall.
        for (start, goal) in [
            (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
            (Pose2::new(6.0, 5.0, 0.0), Pose2::new(10.0, 12.0, -1.5)),
            (Pose2::new(33.0, 20.0, 3.0), Pose2::new(6.0, 5.0, 1.5)),
        ] {
            let p = solve(&grid, start, goal, &from_goal).unwrap();
            assert!(p.stats.from_goal);
            assert_drivable(&grid, &p, start, goal);
        }
    }

    #[test]
    fn the_search_from_the_goal_charges_reversing_to_the_motions_driven_in_reverse() {
        let grid = yard(false);
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
        // Reversing dear: the vehicle drives forwards round the wall. Were the
        // penalty charged to the search's own reverse motions, the path from
        // the goal would be driven backwards.
        let config = SearchConfig { search_from: SearchFrom::Goal, reverse_penalty: 20.0, ..SearchConfig::default() };
        let p = solve(&grid, start, goal, &config).unwrap();
        assert_drivable(&grid, &p, start, goal);
        assert!(reversed_m(&p) < 0.05 * p.length_m, "{} of {} m reversed", reversed_m(&p), p.length_m);
    }

    #[test]
    fn a_patient_search_costs_no_more_and_stops_in_time() {
        // (On a real map it passes over a first shot that reverses a long
        // way: the facade's `patience_spares_random_100_its_reversing`.)
        let grid = yard(false);
        for (start, goal) in [
            (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
            (Pose2::new(6.0, 5.0, 0.3), Pose2::new(10.0, 12.0, -1.5)),
        ] {
            let with = |shot_patience| SearchConfig {
                search_from: SearchFrom::Start,
                shot_patience,
                ..SearchConfig::default()
            };
            let hasty = solve(&grid, start, goal, &with(0.0)).unwrap();
            for patience in [0.5, 1.0, Real::INFINITY] {
                let patient = solve(&grid, start, goal, &with(patience)).unwrap();
                assert_drivable(&grid, &patient, start, goal);
                assert!(patient.cost <= hasty.cost, "{patience}: {} against {}", patient.cost, hasty.cost);
                let limit = (1.0 + patience) * hasty.stats.expanded as Real;
                assert!(patient.stats.expanded as Real <= limit.ceil() + 1.0, "{patience}: {}", patient.stats.expanded);
            }
        }
        for bad in [-0.5, Real::NAN] {
            let error =
                SearchConfig { shot_patience: bad, ..SearchConfig::default() }.validate().unwrap_err().to_string();
            assert!(error.contains("shot_patience"), "{error}");
            let config = SearchConfig { shot_patience_from_goal: bad, ..SearchConfig::default() };
            assert!(config.validate().unwrap_err().to_string().contains("shot_patience_from_goal"));
        }
    }

    #[test]
    fn the_race_takes_the_search_of_fewer_expansions_on_any_number_of_threads() {
        let grid = yard(false);
        let config = |search_from| SearchConfig { search_from, ..SearchConfig::default() };
        for (start, goal) in [
            (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0)),
            (Pose2::new(6.0, 5.0, 0.0), Pose2::new(10.0, 12.0, -1.5)),
            (Pose2::new(33.0, 20.0, 3.0), Pose2::new(6.0, 5.0, 1.5)),
        ] {
            let one = |search_from| solve(&grid, start, goal, &config(search_from)).unwrap();
            let (forward, backward) = (one(SearchFrom::Start), one(SearchFrom::Goal));
            let on = |threads| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| one(SearchFrom::Both))
            };
            let raced = on(2);
            let mut expected = if backward.stats.expanded < forward.stats.expanded { backward } else { forward };
            assert_eq!(raced.stats.from_goal, expected.stats.from_goal);
            assert_eq!(
                (&raced.poses, raced.cost, raced.stats.expanded),
                (&expected.poses, expected.cost, expected.stats.expanded)
            );
            expected = on(1);
            assert_eq!(
                (&raced.poses, raced.stats.expanded, raced.stats.other_expanded),
                (&expected.poses, expected.stats.expanded, expected.stats.other_expanded)
            );
        }
    }

    #[test]
    fn queries_planned_at_once_on_one_cache_plan_as_one_at_a_time() {
        // The cells are built in a parallel loop, outside the cache's lock:
        // a thread waiting in it may take up another query on the cache.
        use rayon::prelude::*;
        let grid = yard(false);
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        let car = VehicleParams::tpcap();
        let pairs: Vec<(Pose2, Pose2)> = (0..8)
            .map(|k| (Pose2::new(6.0, 4.0 + Real::from(k), 0.0), Pose2::new(33.0, 5.0 + 0.5 * Real::from(k), 0.3)))
            .collect();
        let plan_all = |cache: &HeuristicCache, parallel: bool| {
            let one = |&(start, goal): &(Pose2, Pose2)| {
                let problem = Problem { vehicle: &car, grid: &grid, field: &field, start, goal };
                plan_cached(&problem, &SearchConfig::default(), cache).unwrap()
            };
            if parallel { pairs.par_iter().map(one).collect::<Vec<_>>() } else { pairs.iter().map(one).collect() }
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let at_once = pool.install(|| plan_all(&HeuristicCache::new(), true));
        let in_turn = plan_all(&HeuristicCache::new(), false);
        for (a, b) in at_once.iter().zip(&in_turn) {
            assert_eq!((&a.poses, a.cost, a.stats.expanded), (&b.poses, b.cost, b.stats.expanded));
        }
    }

    #[test]
    fn a_forward_only_vehicle_is_searched_from_the_start() {
        let grid = yard(false);
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 8.0, 3.0));
        let only = |search_from| SearchConfig { motion: Motion::ForwardOnly, search_from, ..SearchConfig::default() };
        let error = only(SearchFrom::Goal).validate().unwrap_err().to_string();
        assert!(error.contains("search_from") && error.contains("Goal"), "{error}");
        let p = solve(&grid, start, goal, &only(SearchFrom::Both)).unwrap();
        assert!(!p.stats.from_goal && p.stats.other_expanded == 0);
        assert_eq!(p.poses, solve(&grid, start, goal, &only(SearchFrom::Start)).unwrap().poses);
    }

    #[test]
    fn bad_poses_are_typed_outcomes() {
        let grid = yard(false);
        let kind = |start, goal| solve(&grid, start, goal, &SearchConfig::default()).unwrap_err().kind;
        let free = Pose2::new(6.0, 5.0, 0.0);
        assert!(matches!(kind(Pose2::new(18.0, 5.0, 0.0), free), FailureKind::StartInCollision { .. }));
        assert!(matches!(kind(free, Pose2::new(20.0, 5.0, 1.0)), FailureKind::GoalInCollision { .. }));
        assert!(matches!(kind(Pose2::new(0.5, 5.0, 0.0), free), FailureKind::StartOutsideMap { .. }));
        assert!(matches!(kind(free, Pose2::new(45.0, 5.0, 0.0)), FailureKind::GoalOutsideMap { .. }));
        assert!(matches!(kind(Pose2::new(f64::NAN, 5.0, 0.0), free), FailureKind::StartOutsideMap { .. }));
    }

    #[test]
    fn a_walled_off_goal_is_reported_at_once() {
        // The 2-D heuristic is infinite where the goal cannot be reached, so
        // no successor is even queued: the search ends after the start.
        let grid = yard(true);
        let failure =
            solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0), &SearchConfig::default()).unwrap_err();
        assert_eq!(failure.kind, FailureKind::Exhausted);
        assert!(failure.stats.expanded <= 2, "{}", failure.stats.expanded);
    }

    #[test]
    fn budgets_stop_the_search_with_its_statistics() {
        let grid = yard(false);
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
        let tight = SearchConfig { max_expansions: Some(5), ..SearchConfig::default() };
        let failure = solve(&grid, start, goal, &tight).unwrap_err();
        assert_eq!(failure.kind, FailureKind::ExpansionLimit(5));
        assert_eq!(failure.stats.expanded, 5);
        assert!(failure.stats.generated > 0 && failure.stats.explored.len() == 5);
        // The clock starts before the heuristic: a budget the heuristic alone
        // spends stops the search before its first expansion.
        let instant = SearchConfig { time_budget_s: 1e-9, ..SearchConfig::default() };
        let failure = solve(&grid, start, goal, &instant).unwrap_err();
        assert_eq!(failure.kind, FailureKind::TimeLimit(1e-9));
        assert_eq!(failure.stats.expanded, 0);
        // A budget too long for a `Duration` is no budget, not a panic.
        let endless = SearchConfig { time_budget_s: 1e300, ..SearchConfig::default() };
        assert!(solve(&grid, start, goal, &endless).is_ok());
    }

    #[test]
    fn a_path_longer_than_the_pose_limit_is_refused() {
        let grid = yard(false);
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
        let from_start = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
        let found = solve(&grid, start, goal, &from_start).unwrap();
        let limit = found.poses.len() - 1;
        let short = SearchConfig { max_path_poses: limit, ..from_start.clone() };
        let failure = solve(&grid, start, goal, &short).unwrap_err();
        assert_eq!(failure.kind, FailureKind::PathTooLong { poses: found.poses.len(), limit });
        assert_eq!(failure.stats.expanded, found.stats.expanded);
        let exact = SearchConfig { max_path_poses: found.poses.len(), ..from_start };
        assert_eq!(solve(&grid, start, goal, &exact).unwrap().poses, found.poses);
        // In the race, a path refused as too long does not win: the other
        // search's path is returned where it fits, else the refusal of the
        // search from the start.
        let both = SearchConfig { max_path_poses: limit, ..SearchConfig::default() };
        let from_goal = SearchConfig { search_from: SearchFrom::Goal, ..both.clone() };
        match (solve(&grid, start, goal, &both), solve(&grid, start, goal, &from_goal)) {
            (Ok(raced), Ok(alone)) => {
                assert!(raced.stats.from_goal && raced.poses.len() <= limit);
                assert_eq!((raced.poses, raced.stats.expanded), (alone.poses, alone.stats.expanded));
            }
            (Err(raced), Err(alone)) => {
                assert!(matches!(alone.kind, FailureKind::PathTooLong { .. }));
                assert_eq!(raced.kind, FailureKind::PathTooLong { poses: found.poses.len(), limit });
            }
            (raced, alone) => panic!("the race gave {raced:?}, the search from the goal {alone:?}"),
        }
        for poses in [1, SearchConfig::MAX_PATH_POSES + 1, usize::MAX] {
            let config = SearchConfig { max_path_poses: poses, ..SearchConfig::default() };
            assert!(config.validate().unwrap_err().to_string().contains("max_path_poses"));
        }
        // The finest spacing on a path too long for it is refused by the
        // count, before a pose is made.
        let fine = SearchConfig { path_spacing_m: 1e-4, max_path_poses: 100_000, ..from_start };
        match solve(&grid, start, goal, &fine).unwrap_err().kind {
            FailureKind::PathTooLong { poses, .. } => assert!(poses > 100_000, "{poses}"),
            other => panic!("expected PathTooLong, got {other:?}"),
        }
    }

    #[test]
    fn bad_config_names_the_field() {
        let grid = yard(false);
        let config = SearchConfig { heading_bins: 0, ..SearchConfig::default() };
        let err = solve(&grid, Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0), &config).unwrap_err();
        assert!(err.to_string().contains("heading_bins"), "{err}");
        let config = SearchConfig { reverse_penalty: f64::NAN, ..SearchConfig::default() };
        assert!(config.validate().unwrap_err().to_string().contains("reverse_penalty"));
        let config = SearchConfig { heuristic_weight: 0.5, ..SearchConfig::default() };
        assert!(config.validate().is_err());
        let config = SearchConfig { steer_reversal_penalty_m: Some(-1.0), ..SearchConfig::default() };
        assert!(config.validate().unwrap_err().to_string().contains("steer_reversal_penalty_m"));
    }

    /// The reversals of the wheels a path asks for, of the arcs between its
    /// poses, from straight wheels.
    fn steering_reversals(plan: &Plan, car: &VehicleParams) -> usize {
        let kappas = plan.poses.windows(2).map(|w| {
            let sign = if w[1].reverse { -1.0 } else { 1.0 };
            sign * kinopath_vehicle_model::arc_curvature(&w[0].pose, &w[1].pose)
        });
        kinopath_vehicle_model::SteeringReversals::of_curvatures_from_straight(kappas, car.wheelbase_m(), 0.01)
    }

    #[test]
    fn turning_the_wheels_back_is_charged() {
        // Round the end of a wall to the far side of the yard: without the
        // charge the search wanders between its steering angles; with it
        // (the default) the path asks the wheels to turn back less often
        // (4 times against 8).
        let grid = yard(false);
        let car = VehicleParams::tpcap();
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
        let free = SearchConfig { steer_reversal_penalty_m: Some(0.0), ..SearchConfig::default() };
        let wandering = solve(&grid, start, goal, &free).unwrap();
        let charged = solve(&grid, start, goal, &SearchConfig::default()).unwrap();
        let (w, c) = (steering_reversals(&wandering, &car), steering_reversals(&charged, &car));
        assert!(c < w, "{c} reversals charged, {w} without");
    }

    #[test]
    fn the_default_expansion_limit_scales_with_the_free_area_and_the_cells() {
        let car = VehicleParams::tpcap();
        let config = SearchConfig::default();
        // A 20 m × 20 m yard at cells of a third of the car's width, 72 bins,
        // two gears: 2 × 400 / 0.647² × 144 ≈ 275 k expansions.
        let mut small = config.resolve(&car, 400.0);
        let states = 400.0 / small.cell_m.powi(2) * 72.0 * 2.0;
        assert_eq!(small.max_expansions, (2.0 * states) as usize);
        assert!(small.max_expansions < SearchConfig::DEFAULT_MAX_EXPANSIONS);
        // A refinement's cells are half as large: four times the states, capped.
        small.refine_for(&config);
        assert_eq!(small.max_expansions, SearchConfig::DEFAULT_MAX_EXPANSIONS);
        let forward = SearchConfig { motion: Motion::ForwardOnly, ..config.clone() }.resolve(&car, 100.0);
        assert_eq!(forward.max_expansions, (2.0 * 100.0 / forward.cell_m.powi(2) * 72.0) as usize);
        assert_eq!(config.resolve(&car, 1e9).max_expansions, SearchConfig::DEFAULT_MAX_EXPANSIONS);
        assert_eq!(config.resolve(&car, 0.0).max_expansions, 1);
        // A limit given is kept, on every round.
        let given = SearchConfig { max_expansions: Some(1234), ..config };
        let mut resolved = given.resolve(&car, 1e9);
        resolved.refine_for(&given);
        assert_eq!(resolved.max_expansions, 1234);
    }

    #[test]
    #[allow(clippy::result_large_err)] // as `plan` itself
    fn a_cache_handed_another_grid_builds_its_cells_anew() {
        // The open yard, then the same yard with its gap closed, on one
        // cache: the second query must not route by the first's cells.
        let car = VehicleParams::tpcap();
        let (start, goal) = (Pose2::new(6.0, 5.0, 0.0), Pose2::new(33.0, 5.0, 0.0));
        let config = SearchConfig { search_from: SearchFrom::Start, ..SearchConfig::default() };
        let cache = HeuristicCache::new();
        let run = |grid: &OccupancyGrid, cache: &HeuristicCache| {
            let field = VoronoiField::build(grid, &FieldConfig::default()).unwrap();
            plan_cached(&Problem { vehicle: &car, grid, field: &field, start, goal }, &config, cache)
        };
        let (open, closed) = (yard(false), yard(true));
        let outcome = |r: Result<Plan, PlanFailure>| r.map(|p| p.poses).map_err(|f| (f.kind, f.stats.expanded));
        // The closed yard's cells shut the way; the open yard must not be
        // judged by them, nor the closed yard by the open one's.
        assert!(run(&closed, &cache).is_err(), "the closed yard has no way through");
        let shared = outcome(run(&open, &cache));
        assert!(shared.is_ok(), "{shared:?}");
        assert_eq!(shared, outcome(run(&open, &HeuristicCache::new())));
        assert_eq!(outcome(run(&closed, &cache)), outcome(run(&closed, &HeuristicCache::new())));
    }

    #[test]
    fn a_field_of_another_grid_is_refused() {
        // The wall of the yard, with the field of an empty yard of the same
        // size: the search would pass through the wall.
        let walled = yard(true);
        let empty = OccupancyGrid::new_free(*walled.spec());
        let car = VehicleParams::tpcap();
        let (start, goal) = (Pose2::new(6.0, 15.0, 0.0), Pose2::new(33.0, 15.0, 0.0));
        let config = SearchConfig::default();
        let stale = VoronoiField::build(&empty, &FieldConfig::default()).unwrap();
        let refused = plan(&Problem { vehicle: &car, grid: &walled, field: &stale, start, goal }, &config).unwrap_err();
        assert_eq!(refused.kind, FailureKind::FieldOfAnotherGrid);
        // Nor a field of the grid before one cell changed.
        let mut edited = empty.clone();
        edited.fill_span(20, 20, 20);
        let refused = plan(&Problem { vehicle: &car, grid: &edited, field: &stale, start, goal }, &config).unwrap_err();
        assert_eq!(refused.kind, FailureKind::FieldOfAnotherGrid);
        // The field of the walled grid itself is taken: the wall is closed.
        let own = VoronoiField::build(&walled, &FieldConfig::default()).unwrap();
        let closed = plan(&Problem { vehicle: &car, grid: &walled, field: &own, start, goal }, &config);
        assert!(!matches!(closed, Err(PlanFailure { kind: FailureKind::FieldOfAnotherGrid, .. })));
    }
}
