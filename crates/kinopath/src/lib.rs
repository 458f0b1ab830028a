#![doc = include_str!("../README.md")]
//!
//! # Layers
//!
//! Each crate of the pipeline, re-exported as a module, bottom first:
//! [`vehicle_model`], [`grid`], [`voronoi_field`], [`collision`],
//! [`hybrid_astar`], [`smoother`], [`velocity_profile`] and [`tracker`].
//! [`load`] reads scenarios and maps into a [`World`], [`pipeline`] plans,
//! smooths, profiles and drives it, and [`render`] and [`report`] show the
//! result.

// Tests compare floats exactly where exactness is the property (round trips, determinism).
#![cfg_attr(test, allow(clippy::float_cmp))]

pub use kinopath_collision as collision;
pub use kinopath_grid as grid;
pub use kinopath_hybrid_astar as hybrid_astar;
pub use kinopath_smoother as smoother;
pub use kinopath_tracker as tracker;
pub use kinopath_vehicle_model as vehicle_model;
pub use kinopath_velocity_profile as velocity_profile;
pub use kinopath_voronoi_field as voronoi_field;

pub mod building;
pub mod error;
pub mod formats;
pub mod frame;
pub mod generate;
pub mod geometry;
pub mod load;
pub mod npy;
pub mod pipeline;
pub mod preset;
pub mod queries;
pub mod render;
pub mod report;
mod resolve;
pub mod scenario;
pub mod soak;

pub use frame::LocalFrame;
pub use load::{LoadError, LoadOptions, Loaded, Scene, load_scene, load_world};
pub use preset::PlannerPreset;
pub use scenario::{
    Bounds, FieldSettings, Map, MapSource, Obstacle, PlannerSettings, Scenario, ScenarioError, VehicleChoice, World,
};
