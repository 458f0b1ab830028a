//! The search's settings, their checks, and what they resolve to for one vehicle and map.

use super::problem::FailureKind;
use kinopath_vehicle_model::check::{self, Invalid};
use kinopath_vehicle_model::{Real, VehicleParams, curvature_from_steer, steer_from_curvature};

/// Which ways the vehicle may drive.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Motion {
    /// Forwards and in reverse: Reeds–Shepp curves (the default).
    #[default]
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
    /// From the goal pose back to the start, each motion driven the other way
    /// (forward motions pay the reverse penalty); the path found is turned round.
    Goal,
    /// Both at once (on two threads where the pool has them): the one that needs
    /// fewer expansions gives the path, the one from the start on a tie. The default.
    #[default]
    Both,
}

/// Settings of the search. Lengths in metres, angles in radians; penalties
/// are dimensionless multipliers of length unless a unit is given. What each
/// setting trades, and how its default scales, is in `docs/tuning.md`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
#[non_exhaustive]
pub struct SearchConfig {
    /// Side of a closed-set cell, m (0.001 … 100); `None`, the default, means a
    /// third of the vehicle's width.
    pub cell_size_m: Option<Real>,
    /// Heading bins of the closed set (1 … 65 535); default 72, 5° each.
    pub heading_bins: usize,
    /// Steering angles either side of straight (1 … 16); default 2, five arcs
    /// (full and half steer each way, and straight).
    pub steering_steps: usize,
    /// Fraction of the steering range left unused, in [0, 0.5): the sharpest arcs
    /// and analytic shots turn at `(1 − steer_headroom) × max_steer_rad`. Default 0.03.
    pub steer_headroom: Real,
    /// Arc length of one expansion, m (0.001 … 100); `None`, the default, means
    /// just over a cell's diagonal.
    pub step_m: Option<Real>,
    /// Which ways the vehicle may drive; default [`Motion::ForwardAndReverse`].
    pub motion: Motion,
    /// Which end the search starts from; default [`SearchFrom::Both`]. With
    /// [`Motion::ForwardOnly`], `Goal` is refused and `Both` searches from the start.
    pub search_from: SearchFrom,
    /// ν: extra cost per metre driven in reverse (1 doubles it), in [0, 10⁶];
    /// default 1.
    pub reverse_penalty: Real,
    /// ρ: extra cost per metre per unit of Voronoi field, in [0, 10⁶]; default 2.
    pub voronoi_penalty: Real,
    /// σ: cost of each change of direction, m, in [0, 10⁶]; `None`, the default,
    /// means [`Self::SWITCH_PER_RADIUS`] (1.5) minimum turning radii.
    pub switch_penalty_m: Option<Real>,
    /// Extra cost per metre per radian of steering, in [0, 10⁶]; default 0.05.
    pub steer_penalty: Real,
    /// Cost per radian of change in steering between motions, m, in [0, 10⁶];
    /// `None`, the default, means 0.06 minimum turning radii.
    pub steer_change_penalty_m: Option<Real>,
    /// Cost of each reversal of the steering along the path (analytic shots too),
    /// m, in [0, 10⁶]; `None`, the default, means half a minimum turning radius.
    pub steer_reversal_penalty_m: Option<Real>,
    /// How long the search from the start keeps trying analytic shots after the
    /// first that gets through, in multiples of the expansions that took (≥ 0;
    /// 0 takes the first shot; infinite waits for the estimates). Default 1.
    pub shot_patience: Real,
    /// The same for the search from the goal; default infinite.
    pub shot_patience_from_goal: Real,
    /// Whether the search from the goal's Reeds–Shepp heuristic charges each metre
    /// at its gear's rate ([`crate::reeds_shepp::cheapest_m`]), not length alone.
    /// Default `true`.
    pub gear_rate_heuristic_from_goal: bool,
    /// The same for the search from the start; default `false`.
    pub gear_rate_heuristic_from_start: bool,
    /// Analytic shots are tried every this many expansions (one more time for every
    /// ten turning radii to the goal), and within two turning radii at every
    /// expansion but as [`Self::shot_backoff`] slows them (≥ 1). Default 10.
    pub analytic_interval: usize,
    /// Within two turning radii of the goal, after every this many failed shots in
    /// a row without progress, one more expansion is waited between shots there,
    /// up to [`Self::analytic_interval`] (0: a shot at every one). Default 64.
    pub shot_backoff: usize,
    /// Reeds–Shepp candidates with a segment shorter than this are rejected, m,
    /// in [0, 10⁶]; default 0, which keeps all.
    pub min_segment_m: Real,
    /// Most expansions of one round of the search (1 … 10⁷); `None`, the default,
    /// means twice the round's states over the map's free area, at most
    /// [`Self::DEFAULT_MAX_EXPANSIONS`].
    pub max_expansions: Option<usize>,
    /// Wall-clock budget of the 2-D heuristic's build and the search, refinements
    /// included, s (> 0); default [`Self::DEFAULT_TIME_BUDGET_S`], 60.
    pub time_budget_s: Real,
    /// Longest path accepted, in output poses (2 … [`Self::MAX_PATH_POSES`]); a
    /// longer one is [`FailureKind::PathTooLong`]. Default 100 000.
    pub max_path_poses: usize,
    /// Spacing of the output poses, m (≥ 0.1 mm); default 0.1.
    pub path_spacing_m: Real,
    /// Side of the 2-D obstacle heuristic's cells, m, rounded to whole map cells
    /// (0.001 … 1000); `None`, the default, means the coarsest that keeps every
    /// wall whole for the vehicle's width ([`crate::obstacle_heuristic`]).
    pub heuristic_cell_m: Option<Real>,
    /// Weight on the heuristic (finite, ≥ 1): above 1 the path costs at most this
    /// factor times the cheapest at the search's discretisation. Default 1.5.
    pub heuristic_weight: Real,
    /// Times the search starts again on cells and steps half as large (and heading
    /// bins halved where needed) when it closes every reachable state without
    /// reaching the goal. Default 4.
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

/// Settings resolved against the vehicle and map.
#[derive(Clone)]
pub(super) struct Resolved {
    /// The expansions a round may make ([`SearchConfig::max_expansions`]).
    pub(super) max_expansions: usize,
    /// The map's free area, m², and 2 with reverse, else 1: what the
    /// default expansion limit scales with.
    pub(super) free_area_m2: Real,
    pub(super) gears: Real,
    pub(super) cell_m: Real,
    pub(super) step_m: Real,
    pub(super) heading_bins: usize,
    pub(super) kappas: Vec<Real>,
    pub(super) steers: Vec<Real>,
    pub(super) radius_m: Real,
    /// The wheel angle of a turn at `radius_m`, rad.
    pub(super) shot_steer_rad: Real,
    pub(super) switch_m: Real,
    pub(super) steer_change_m: Real,
    pub(super) steer_reversal_m: Real,
}

impl From<Invalid> for FailureKind {
    fn from(e: Invalid) -> Self {
        FailureKind::InvalidConfig { field: e.field, value: e.value, requirement: e.requirement }
    }
}

/// A configuration error, the value written as [`Invalid::new`] writes it.
pub(crate) fn invalid(field: &'static str, value: impl std::fmt::Debug, requirement: &'static str) -> FailureKind {
    Invalid::new(field, value, requirement).into()
}

/// A penalty or a length added to costs: finite, ≥ 0 and at most 10⁶, past
/// which the costs it adds swamp every distance (and at 10³⁰⁰ overflow to
/// infinity, which no node can be queued at).
fn penalty(field: &'static str, v: Real) -> Result<Real, Invalid> {
    check::within(field, v, 0.0, 1e6, "must be finite and in [0, 1e6]")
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
        penalty("reverse_penalty", self.reverse_penalty)?;
        penalty("voronoi_penalty", self.voronoi_penalty)?;
        if let Some(p) = self.switch_penalty_m {
            penalty("switch_penalty_m", p)?;
        }
        penalty("steer_penalty", self.steer_penalty)?;
        if let Some(p) = self.steer_change_penalty_m {
            penalty("steer_change_penalty_m", p)?;
        }
        if let Some(p) = self.steer_reversal_penalty_m {
            penalty("steer_reversal_penalty_m", p)?;
        }
        penalty("min_segment_m", self.min_segment_m)?;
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
        check::positive("time_budget_s", self.time_budget_s)?;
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
    pub(super) fn resolve(&self, vehicle: &VehicleParams, free_area_m2: Real) -> Resolved {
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
    pub(super) fn expansion_limit(&self, resolved: &Resolved) -> usize {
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
    /// `max_expansions` is `None`: 300 000.
    pub const DEFAULT_MAX_EXPANSIONS: usize = 300_000;

    /// The default `time_budget_s` (and the planner's `query_budget_s`), s: 60.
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
    pub(super) fn refine(&mut self) {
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
    pub(super) fn refine_for(&mut self, config: &SearchConfig) {
        self.refine();
        self.max_expansions = config.expansion_limit(self);
    }
}
