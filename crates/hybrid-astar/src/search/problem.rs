//! What a search is asked (a problem) and what it answers: a plan, or a failure with its statistics.

use kinopath_grid::OccupancyGrid;
use kinopath_vehicle_model::{PathPose, Point2, Pose2, Real, VehicleParams};
use kinopath_voronoi_field::VoronoiField;
use std::time::Duration;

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

/// An end of the problem: the start or the goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum End {
    /// The start pose.
    #[default]
    Start,
    /// The goal pose.
    Goal,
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
    /// The end the search that gave these counts started from (the goal's
    /// for [`SearchFrom::Goal`](super::SearchFrom::Goal)); every other count here is that search's.
    pub from: End,
    /// Expansions of the other search of [`SearchFrom::Both`](super::SearchFrom::Both) before it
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

/// A found path.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Poses from start to goal, at most [`SearchConfig::path_spacing_m`](super::SearchConfig::path_spacing_m) apart.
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
///
/// The statistics are boxed, so that the error stays small (the kind and a
/// pointer) and `clippy::result_large_err` has nothing to say about code
/// that returns a `Result<_, PlanFailure>`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{kind}")]
pub struct PlanFailure {
    /// Why.
    pub kind: FailureKind,
    /// What the search did.
    pub stats: Box<SearchStats>,
}

impl PlanFailure {
    /// A failure of `kind` after a search that did what `stats` counts.
    #[must_use]
    pub fn new(kind: FailureKind, stats: SearchStats) -> Self {
        Self { kind, stats: Box::new(stats) }
    }
}

/// A failure before any search ran (empty statistics), such as
/// [`SearchConfig::validate`](super::SearchConfig::validate)'s refusal.
impl From<FailureKind> for PlanFailure {
    fn from(kind: FailureKind) -> Self {
        Self::new(kind, SearchStats::default())
    }
}
