//! The smoother's settings and errors.

use kinopath_vehicle_model::Real;
use kinopath_vehicle_model::check::{self, Invalid};

/// Which minimiser the smoother runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Gradient descent with a backtracking line search, as in the paper.
    GradientDescent,
    /// Levenberg–Marquardt over banded normal equations (faer sparse
    /// Cholesky); the default.
    #[default]
    LevenbergMarquardt,
}

/// Settings of the smoother. Weights are per metre of path (see the crate
/// documentation for the objective they weigh). What each setting trades is
/// in `docs/tuning.md`.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
#[non_exhaustive]
pub struct SmootherConfig {
    /// The minimiser; default [`Method::LevenbergMarquardt`].
    pub method: Method,
    /// Iteration cap per segment and round; `None`, the default, means 5000 for
    /// gradient descent and 500 for Levenberg–Marquardt.
    pub max_iterations: Option<usize>,
    /// Stop when an accepted Levenberg–Marquardt step, or the last 50 gradient-descent
    /// iterations, improve the objective by less than this fraction of it (≥ 0);
    /// `None`, the default, means 1e-3 for Levenberg–Marquardt and 1e-4 for gradient descent.
    pub tolerance: Option<Real>,
    /// Spacing of the optimised vertices along the input, m (≥ 0.1 mm); default 1.
    pub vertex_spacing_m: Real,
    /// Spacing of the output poses, m (≥ 0.1 mm); default 0.1.
    pub output_spacing_m: Real,
    /// Shape-preserving curvature: the curvature is made monotone between the taut
    /// string's turning points within this of its heading, rad (≥ 0; 0 turns it off),
    /// where that passes the safety check (crate documentation, step 6). Default 0.02.
    pub heading_tube_rad: Real,
    /// A smoothed segment asking for more reversals of the steering (each a turn back
    /// by more than this, rad, ≥ 0) than the segment as given is given back as it was.
    /// Default `Some(0.01)`, the tracker's dead band; `None` turns the rule off.
    pub steering_dead_band_rad: Option<Real>,
    /// `w_ρ`: weight of the Voronoi field term, 1/m (≥ 0); default 1.
    pub voronoi_weight: Real,
    /// `w_o`: weight of the obstacle term, 1/m³ (≥ 0); default 2.
    pub obstacle_weight: Real,
    /// `w_κ`: weight of the curvature term, m (≥ 0); default 100.
    pub curvature_weight: Real,
    /// `w_s`: weight of the smoothness term, m (≥ 0); default 2.
    pub smoothness_weight: Real,
    /// `d_max`, m (≥ 0): obstacles nearer than this to any point of the body's axis
    /// push the path away; `None`, the default, means the body's farthest point from
    /// its axis (about 0.56 × the width) plus `clearance_floor_m`.
    pub obstacle_distance_m: Option<Real>,
    /// The curvature term acts above this fraction of `κ_max`, in (0, 1]; the
    /// spline meets a pinned vertex or an end no tighter than it either. Default 0.8.
    pub curvature_margin: Real,
    /// The safety check holds the body this far from obstacles, m (≥ 0), or, where
    /// the input came nearer, within 1 cm of the input's own clearance. Default 0.5.
    pub clearance_floor_m: Real,
    /// Wall-clock budget, s (≥ 0); `None`, the default, means none. When it runs
    /// out the minimisers stop where they are and the safety check still runs.
    pub time_budget_s: Option<Real>,
    /// Most output poses, and smoothing vertices (2 … [`Self::MAX_POSES`]); more is
    /// refused with [`SmoothError::TooManyPoses`]. Default 100 000.
    pub max_poses: usize,
}

impl Default for SmootherConfig {
    fn default() -> Self {
        Self {
            method: Method::LevenbergMarquardt,
            max_iterations: None,
            tolerance: None,
            vertex_spacing_m: 1.0,
            output_spacing_m: 0.1,
            heading_tube_rad: 0.02,
            steering_dead_band_rad: Some(0.01),
            voronoi_weight: 1.0,
            obstacle_weight: 2.0,
            curvature_weight: 100.0,
            smoothness_weight: 2.0,
            obstacle_distance_m: None,
            curvature_margin: 0.8,
            clearance_floor_m: 0.5,
            time_budget_s: None,
            max_poses: 100_000,
        }
    }
}

impl SmootherConfig {
    /// The most `max_poses` may be: ten million poses, a third of a gigabyte.
    pub const MAX_POSES: usize = 10_000_000;

    /// The iteration cap for the configured method.
    #[must_use]
    pub fn iteration_cap(&self) -> usize {
        self.max_iterations.unwrap_or(match self.method {
            Method::GradientDescent => 5000,
            Method::LevenbergMarquardt => 500,
        })
    }

    /// The stopping tolerance for the configured method.
    #[must_use]
    pub fn stopping_tolerance(&self) -> Real {
        self.tolerance.unwrap_or(match self.method {
            Method::GradientDescent => 1e-4,
            Method::LevenbergMarquardt => 1e-3,
        })
    }

    /// Checks every value; the error names the first bad field.
    pub fn validate(&self) -> Result<(), SmoothError> {
        for (field, value) in [("vertex_spacing_m", self.vertex_spacing_m), ("output_spacing_m", self.output_spacing_m)]
        {
            if !(value.is_finite() && value >= 1e-4) {
                return Err(Invalid::new(field, value, "must be finite and >= 0.0001 m").into());
            }
        }
        for (field, value) in [
            ("tolerance", self.stopping_tolerance()),
            ("clearance_floor_m", self.clearance_floor_m),
            ("heading_tube_rad", self.heading_tube_rad),
            ("voronoi_weight", self.voronoi_weight),
            ("obstacle_weight", self.obstacle_weight),
            ("curvature_weight", self.curvature_weight),
            ("smoothness_weight", self.smoothness_weight),
        ] {
            check::non_negative(field, value)?;
        }
        if let Some(d) = self.obstacle_distance_m {
            check::non_negative("obstacle_distance_m", d)?;
        }
        if let Some(band) = self.steering_dead_band_rad {
            check::non_negative("steering_dead_band_rad", band)?;
        }
        check::within("curvature_margin", self.curvature_margin, Real::MIN_POSITIVE, 1.0, "must be in (0, 1]")?;
        if let Some(t) = self.time_budget_s {
            check::non_negative("time_budget_s", t)?;
        }
        if !(2..=Self::MAX_POSES).contains(&self.max_poses) {
            return Err(Invalid::new("max_poses", self.max_poses, "must be in 2..=10000000").into());
        }
        Ok(())
    }
}

/// Why the smoother refused its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SmoothError {
    /// A configuration value out of range.
    #[error("smoother config {0}")]
    InvalidConfig(#[from] Invalid),
    /// A pose of the input path is not finite.
    #[error("path pose {index} is not finite: ({x}, {y}, {theta})")]
    NonFinitePose {
        /// Index into the path.
        index: usize,
        /// Its x, m.
        x: Real,
        /// Its y, m.
        y: Real,
        /// Its heading, rad.
        theta: Real,
    },
    /// The problem's Voronoi field was not built from its grid as the grid
    /// is now (`VoronoiField::is_of`): the smoothing would be pulled by
    /// obstacles that are not there, and pushed through ones that are.
    #[error("the Voronoi field was not built from this grid as it is now; rebuild it")]
    FieldOfAnotherGrid,
    /// The output would have more poses than `max_poses`.
    #[error("the smoothed path would have about {poses} poses, more than max_poses = {limit}")]
    TooManyPoses {
        /// Poses the output would have (its length over the spacing).
        poses: usize,
        /// The limit.
        limit: usize,
    },
}
