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

mod analytic;
mod assemble;
mod config;
mod expand;
mod problem;
mod race;
mod store;
#[cfg(test)]
mod tests;

pub(crate) use config::invalid;
pub use config::{Motion, SearchConfig, SearchFrom};
pub use problem::{End, FailureKind, Plan, PlanFailure, Problem, SearchStats};
pub use race::{plan, plan_cached};
pub(crate) use store::KeyHasher;

use crate::obstacle_heuristic::ObstacleHeuristic;
use analytic::Tried;
use config::Resolved;
use kinopath_collision::CollisionChecker;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use store::{KeyMap, Node, Open};

/// One search: the borrowed problem, the settings, and the per-query state
/// (cleared by dropping it, in time proportional to what it touched).
struct Search<'a> {
    /// The problem as this search sees it: from the goal to the start when
    /// searched from the goal.
    problem: Problem<'a>,
    /// The end it searches from; from the goal, its motions are driven the
    /// other way.
    from: End,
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

/// The two searches of [`SearchFrom::Both`]: how many expansions each needed
/// to find its path, `usize::MAX` until it has one.
struct Race {
    found_after: [AtomicUsize; 2],
}

impl Race {
    /// The most expansions the search from `from` may make in all
    /// and still win: as many as the other needed (ties go to the search
    /// from the start), or one fewer for the search from the goal.
    fn limit(&self, from: End) -> usize {
        let other = self.found_after[usize::from(from == End::Start)].load(AtomicOrdering::Relaxed);
        if from == End::Goal { other.saturating_sub(1) } else { other }
    }

    fn finish(&self, from: End, expanded: usize) {
        self.found_after[usize::from(from == End::Goal)].store(expanded, AtomicOrdering::Relaxed);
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
