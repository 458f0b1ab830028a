//! Loading scenarios from files and built-in names: RON scenarios, TPCAP case
//! CSVs and ROS `map_server` maps (YAML + PGM).

pub use crate::error::LoadError;
pub use crate::formats::{movingai, ronfile, rosmap, tpcap};

use crate::formats::{SCENARIO_LIMIT, read_text};
use crate::generate;
use crate::preset::PlannerPreset;
use crate::scenario::{Map, MapSource, PlannerSettings, Scenario, ScenarioError, VehicleChoice, World};
use kinopath_vehicle_model::{Pose2, Real};
use std::path::{Path, PathBuf};

/// Overrides applied on top of whatever the source says (the CLI's `--start`,
/// `--goal`, `--vehicle` and `--preset`). A ROS map has no poses or vehicle of
/// its own, so it needs the first three.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct LoadOptions {
    /// Replaces the start pose.
    pub start: Option<Pose2>,
    /// Replaces the goal pose.
    pub goal: Option<Pose2>,
    /// Replaces the vehicle.
    pub vehicle: Option<VehicleChoice>,
    /// Replaces the planner settings, and a map of obstacles' grid
    /// resolution, with a preset's ([`PlannerPreset::apply`]).
    pub preset: Option<PlannerPreset>,
    /// The side of a Moving AI map's cells, m, when one is loaded from its
    /// `.map` or `.scen` file (the format has no scale); `None`:
    /// [`MOVINGAI_CELL_M`].
    pub movingai_cell_m: Option<Real>,
    /// Which query of a Moving AI `.scen` file to plan (0-based); `None`: 0.
    pub movingai_query: Option<usize>,
}

/// The side of a Moving AI map's cells when none is given, m.
pub const MOVINGAI_CELL_M: Real = 1.0;

/// A loaded scenario and the folder its relative paths start from.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario.
    pub scenario: Scenario,
    /// Where relative paths inside it are taken from.
    pub base_dir: PathBuf,
    /// The file it came from, or the built-in name.
    pub source: PathBuf,
}

impl LoadOptions {
    /// These options with the start pose replaced.
    #[must_use]
    pub fn with_start(mut self, start: Pose2) -> Self {
        self.start = Some(start);
        self
    }

    /// These options with the goal pose replaced.
    #[must_use]
    pub fn with_goal(mut self, goal: Pose2) -> Self {
        self.goal = Some(goal);
        self
    }

    /// These options with the vehicle replaced.
    #[must_use]
    pub fn with_vehicle(mut self, vehicle: VehicleChoice) -> Self {
        self.vehicle = Some(vehicle);
        self
    }

    /// These options with a preset's settings applied.
    #[must_use]
    pub fn with_preset(mut self, preset: PlannerPreset) -> Self {
        self.preset = Some(preset);
        self
    }

    /// These options with a Moving AI map's cell side, m.
    #[must_use]
    pub fn with_movingai_cell_m(mut self, cell_m: Real) -> Self {
        self.movingai_cell_m = Some(cell_m);
        self
    }

    /// These options with a Moving AI `.scen` query chosen (0-based).
    #[must_use]
    pub fn with_movingai_query(mut self, query: usize) -> Self {
        self.movingai_query = Some(query);
        self
    }

    /// The side of a Moving AI map's cells, m.
    #[must_use]
    pub fn movingai_cell(&self) -> Real {
        self.movingai_cell_m.unwrap_or(MOVINGAI_CELL_M)
    }
}

impl Loaded {
    /// Validates and rasterises the scenario.
    pub fn resolve(&self) -> Result<World, LoadError> {
        self.scenario
            .resolve(&self.base_dir)
            .map_err(|source| LoadError::Scenario { path: self.source.clone(), source })
    }
}

/// Loads a scenario from a `.ron`, `.csv` (TPCAP) or `.yaml`/`.yml` (ROS map)
/// file, or a built-in name (`parking`, `parking:BAY`, `random-100`,
/// `random-100:SEED`), and
/// applies the overrides. An existing file wins over a built-in of the same name.
pub fn load(source: &str, options: &LoadOptions) -> Result<Loaded, LoadError> {
    let path = PathBuf::from(source);
    let base_dir = path.parent().map(Path::to_owned).unwrap_or_default();
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let mut scenario = match extension.as_deref() {
        Some("ron") => ronfile::parse(&path, &read_text(&path, SCENARIO_LIMIT)?)?,
        Some("csv") => tpcap::parse(&path, &read_text(&path, SCENARIO_LIMIT)?)?,
        Some(ext @ ("yaml" | "yml" | "map" | "scen")) => {
            // A map file has no vehicle of its own, and but for a `.scen`'s
            // query no poses: they must be given.
            let missing = |which| LoadError::MissingField { path: path.clone(), which };
            let mut scenario = if ext == "scen" {
                let vehicle = options.vehicle.clone().ok_or_else(|| missing("vehicle"))?;
                let index = options.movingai_query.unwrap_or(0);
                let mut scenario = movingai::scenario_for_query(&path, index, options.movingai_cell(), vehicle)?;
                scenario.start = options.start.unwrap_or(scenario.start);
                scenario.goal = options.goal.unwrap_or(scenario.goal);
                scenario
            } else {
                let start = options.start.ok_or_else(|| missing("start"))?;
                let goal = options.goal.ok_or_else(|| missing("goal"))?;
                let vehicle = options.vehicle.clone().ok_or_else(|| missing("vehicle"))?;
                if ext == "map" {
                    movingai::scenario_for_map(&path, options.movingai_cell(), start, goal, vehicle)?
                } else {
                    rosmap::scenario_for_map(&path, start, goal, vehicle)?
                }
            };
            if let Some(preset) = options.preset {
                preset.apply(&mut scenario);
            }
            // Paths inside are then relative to the working directory, like the path given.
            return Ok(Loaded { scenario, base_dir: PathBuf::new(), source: path });
        }
        _ if !path.exists() => match generate::builtin(source) {
            Some(result) => result?,
            None => return Err(LoadError::UnknownFormat { path }),
        },
        _ => return Err(LoadError::UnknownFormat { path }),
    };
    if let Some(start) = options.start {
        scenario.start = start;
    }
    if let Some(goal) = options.goal {
        scenario.goal = goal;
    }
    if let Some(vehicle) = &options.vehicle {
        scenario.vehicle = vehicle.clone();
    }
    if let Some(preset) = options.preset {
        preset.apply(&mut scenario);
    }
    Ok(Loaded { scenario, base_dir, source: path })
}

/// Loads, validates and rasterises in one step.
pub fn load_world(source: &str, options: &LoadOptions) -> Result<World, LoadError> {
    load(source, options)?.resolve()
}

/// What the Voronoi field and a picture take: a whole scenario, or a map
/// alone.
#[derive(Clone, Debug)]
// One scene is made per command and moved about little; boxing would only add
// a level to every use.
#[allow(clippy::large_enum_variant)]
pub enum Scene {
    /// A scenario, with its poses and vehicle.
    World(World),
    /// A map without poses or a vehicle (a ROS map given none), with the
    /// settings it was rasterised with and its field is built with.
    Map {
        /// The map.
        map: Map,
        /// The planner settings: the defaults, or the preset's.
        settings: PlannerSettings,
    },
}

impl Scene {
    /// The map, whichever the scene.
    #[must_use]
    pub fn map(&self) -> &Map {
        match self {
            Scene::World(world) => &world.map,
            Scene::Map { map, .. } => map,
        }
    }

    /// The planner settings, whichever the scene.
    #[must_use]
    pub fn settings(&self) -> &PlannerSettings {
        match self {
            Scene::World(world) => &world.scenario.planner,
            Scene::Map { settings, .. } => settings,
        }
    }

    /// The Voronoi field's parameters: scaled with the vehicle when there is one.
    #[must_use]
    pub fn field_config(&self) -> kinopath_voronoi_field::FieldConfig {
        match self {
            Scene::World(world) => world.field_config(),
            Scene::Map { settings, .. } => settings.field.resolve(None),
        }
    }
}

/// Loads `source` as [`load_world`] does, except that an image map (a ROS
/// map's `.yaml`, a Moving AI `.map`) given none of a start, a goal and a
/// vehicle is a map alone: the field and a picture need none of them. Given
/// some of them, it needs all three, as for planning.
pub fn load_scene(source: &str, options: &LoadOptions) -> Result<Scene, LoadError> {
    let path = Path::new(source);
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let map_source = match extension.as_deref() {
        Some("yaml" | "yml") => MapSource::RosMap { yaml: path.to_owned() },
        Some("map") => MapSource::MovingAi { map: path.to_owned(), cell_m: options.movingai_cell() },
        // A `.scen` without a vehicle: the map of its query, alone.
        Some("scen") if options.vehicle.is_none() => {
            let (map, _, _) =
                movingai::query_poses(path, options.movingai_query.unwrap_or(0), options.movingai_cell())?;
            MapSource::MovingAi { map, cell_m: options.movingai_cell() }
        }
        _ => return load_world(source, options).map(Scene::World),
    };
    if options.start.is_some() || options.goal.is_some() || options.vehicle.is_some() {
        return load_world(source, options).map(Scene::World);
    }
    let settings = options.preset.map_or_else(PlannerSettings::default, PlannerPreset::settings);
    let name = rosmap::map_name(path);
    let map = map_source.resolve(&name, &settings, Path::new("")).map_err(|e| match e {
        // The map's own file at fault: its error names the file and line.
        ScenarioError::Map(inner) => *inner,
        source => LoadError::Scenario { path: path.to_owned(), source },
    })?;
    Ok(Scene::Map { map, settings })
}
