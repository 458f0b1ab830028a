//! kinopath: global motion planning for car-like vehicles among obstacles, after
//! Sinodkin et al. 2021 and Dolgov et al. 2008.
//!
//! This facade re-exports each layer of the pipeline as a module and adds what
//! composes them: scenarios, their loaders and generators, and pictures.
//!
//! ```
//! # fn main() -> Result<(), kinopath::LoadError> {
//! let world = kinopath::load::load_world("parking", &kinopath::LoadOptions::default())?;
//! assert_eq!(world.map.grid.spec().width(), 1200);
//! assert!(world.map.grid.occupied_count() > 0);
//! let svg = kinopath::render::render_world(&world);
//! assert!(svg.starts_with("<svg"));
//! # Ok(())
//! # }
//! ```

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
