#![doc = include_str!("../README.md")]
//!
//! # Overview
//!
//! After Dolgov et al. 2008, eq. 2, and Sinodkin et al. 2021, eq. 4.
//! A Hybrid A* path is a chain of short arcs with curvature jumps wherever the
//! search changed its steering. [`smooth`] moves the path's vertices to lower
//! a four-term objective — the Voronoi field, an obstacle term within
//! `d_max` of the body, a curvature term above the vehicle's `κ_max` and a smoothness
//! term — with the start, the goal and every cusp fixed, position and heading
//! (see [`objective`](crate#the-objective)). Then it checks the result with the
//! search's own exact footprint test and gives the input back wherever the
//! smoothed path would collide or turn tighter than the vehicle can.
//!
//! # The method
//!
//! 1. The path is split at its cusps into segments of one direction of
//!    travel; each is smoothed on its own, between its fixed end poses.
//! 2. Vertices are chosen from the input poses about
//!    [`SmootherConfig::vertex_spacing_m`] apart.
//! 3. The objective is minimised over the free vertices by
//!    [`Method::GradientDescent`] (the paper's method, with a backtracking line
//!    search) or [`Method::LevenbergMarquardt`] (Gauss–Newton on the squared
//!    terms, whose normal equations are banded and factorised by faer's sparse
//!    Cholesky; the Voronoi term enters as the square of `√(ρ_V + ε)`). Every
//!    accepted step
//!    lowers the objective.
//! 4. A C² cubic spline through the vertices, clamped to the fixed headings
//!    (its end pieces quintic, so it meets a fixed pose no tighter than
//!    `curvature_margin × κ_max` where the cubic would have overshot), is
//!    resampled at [`SmootherConfig::output_spacing_m`] with heading and
//!    signed curvature.
//! 5. Safety: the motion between every two output poses is checked with
//!    [`CollisionChecker::arc_is_free`](kinopath_collision::CollisionChecker::arc_is_free) — the check the search uses — and its
//!    curvature against `κ_max` (or the input's own curvature there, if that
//!    was already higher). The vertices about each failing stretch are
//!    pinned back to their input poses (the input's own poses are used
//!    between two pinned neighbours, and the spline is clamped to the input's
//!    heading at each pinned vertex), the rest is optimised again around
//!    them, and the segment is checked again; a segment that still fails
//!    after a few rounds, or whose objective came out higher, is returned as
//!    it was given.
//! 6. Shape: a spline through optimised vertices rings between them and next
//!    to fixed headings, and every ring is a reversal of the steering wheel.
//!    The curve's curvature is made monotone between the turning points its
//!    shape needs — those of the taut string within
//!    [`SmootherConfig::heading_tube_rad`] of its heading — by pooling
//!    adjacent violators on each stretch between them, which keeps the
//!    heading at the ends of every pooled run, and the positions are rebuilt
//!    from it arc by arc and closed on the last pose. The result is checked
//!    as in step 5, and what is given is always a curve that passed it. In
//!    the first round, unless the spline already turns too tightly, the
//!    shaped curve is checked before the spline itself, and where it passes
//!    it is taken (one check serves, and the rounds of
//!    step 5 are not needed even if the spline would have failed); later,
//!    once a spline passes, stretches about each failure of its shaped
//!    version keep the spline's curvature (their positions still follow the
//!    headings before them, by millimetres), a few rounds, then narrower
//!    tubes, and where none passes the spline is given. Out of time, nothing
//!    is shaped. Over parking, `random-100` and the 20 TPCAP cases the
//!    shaped paths asked for 144 steering reversals, the search's own 150,
//!    against 210 unshaped; but some segments still asked for more than the
//!    search's. A segment whose result asks for more reversals of the
//!    steering than the segment as given (see
//!    [`SmootherConfig::steering_dead_band_rad`]) is now returned as given:
//!    smoothing never adds work for the steering wheel, which the tracker
//!    would pay for in direction corrections.
//!
//! # The objective
//!
//! For a segment with vertices `Pᵢ` at spacing `h`:
//!
//! ```text
//! J = w_ρ·h·Σ ρ_V(Pᵢ) + w_o·h·Σ Σₖ (d_max − d_O(Pᵢ + aₖĥᵢ))₊² + w_κ·h·Σ (κᵢ − κ_t)₊² + w_s·h·Σ |Pᵢ₊₁ − 2Pᵢ + Pᵢ₋₁|²/h⁴
//! ```
//!
//! the paper's equation (4) with each sum scaled by the spacing, so that the
//! terms approximate integrals along the path (`∫ρ ds`, `∫(d_max − d_O)₊² ds`,
//! `∫(κ − κ_t)₊² ds`, `∫|r''|² ds`) and the weights keep their meaning at any
//! spacing. `κ_t` is [`SmootherConfig::curvature_margin`] × `κ_max`, a little
//! under the vehicle's limit, so the penalty (which only pushes back once
//! crossed) leaves the spline inside the limit. The obstacle term is taken at
//! points `Pᵢ + aₖĥᵢ` along the body's axis, bumper to bumper and at most half
//! the width apart (`ĥᵢ` the heading along the chord `Pᵢ₊₁ − Pᵢ₋₁`), not at
//! the rear axle alone as in the paper, so the whole body keeps its distance. At the fixed ends the turn against the fixed
//! heading counts twice: a circle leaves its tangent at half the angle it turns.

// Tests compare floats exactly where exactness is the property.
#![cfg_attr(test, allow(clippy::float_cmp))]
// Loops over the two coordinates of a point index several arrays at once.
#![allow(clippy::needless_range_loop)]

mod banded;
mod config;
mod curve;
mod driver;
mod fit;
mod gauge;
mod objective;
mod problem;
mod safety;
mod segment;
mod shape;
mod solve;
#[cfg(test)]
mod tests;

pub use config::{Method, SmoothError, SmootherConfig};
pub use driver::smooth;
pub use problem::{PathMetrics, Problem, SmoothStats, Smoothed, SmoothedPose};
pub use safety::CURVATURE_ROUNDING;

// Types this crate's API takes, re-exported so that one dependency is enough.
#[doc(no_inline)]
pub use kinopath_grid::{Cell, GridError, GridSpec, OccupancyGrid, Outline};
#[doc(no_inline)]
pub use kinopath_vehicle_model::check::Invalid;
#[doc(no_inline)]
pub use kinopath_vehicle_model::{PathPose, Point2, Pose2, Real, VehicleError, VehicleParams, VehicleSpec};
#[doc(no_inline)]
pub use kinopath_voronoi_field::{FieldConfig, FieldError, VoronoiField};
