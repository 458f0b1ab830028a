//! Resolving a scenario into a world: its map file read, when it names one,
//! its working frame chosen, its obstacles rasterised there.

use crate::formats::{movingai, rosmap};
use crate::frame::LocalFrame;
use crate::scenario::validate::invalid;
use crate::scenario::{Map, MapSource, Obstacle, PlannerSettings, Scenario, ScenarioError, VehicleChoice, World};
use kinopath_grid::{GridSpec, OccupancyGrid};
use kinopath_vehicle_model::{Point2, Pose2, Real};
use std::path::Path;

impl MapSource {
    /// Validates the map and `settings`, reads the map's file when it names
    /// one (relative paths from `base_dir`), chooses the working frame and
    /// rasterises the map in it, with `settings`' outline and margin.
    pub fn resolve(&self, name: &str, settings: &PlannerSettings, base_dir: &Path) -> Result<Map, ScenarioError> {
        settings.validate()?;
        self.validate(settings.max_grid_cells)?;
        self.build(name, settings, base_dir)
    }

    /// [`MapSource::resolve`] of a map and settings already validated.
    fn build(&self, name: &str, settings: &PlannerSettings, base_dir: &Path) -> Result<Map, ScenarioError> {
        let (frame, mut grid, obstacles) = match self {
            MapSource::Obstacles { bounds, resolution_m, obstacles } => {
                let frame = LocalFrame::for_extent([bounds.min_x, bounds.min_y], [bounds.max_x, bounds.max_y]);
                let obstacles: Vec<Obstacle> = obstacles.iter().map(|o| o.moved_to(&frame)).collect();
                let min = frame.xy_to_working([bounds.min_x, bounds.min_y]);
                let max = frame.xy_to_working([bounds.max_x, bounds.max_y]);
                let spec = GridSpec::covering(Point2::new(min[0], min[1]), Point2::new(max[0], max[1]), *resolution_m)?;
                let mut grid = OccupancyGrid::new_free(spec);
                for o in &obstacles {
                    o.rasterise(&mut grid, settings.outline)?;
                }
                (frame, grid, obstacles)
            }
            MapSource::RosMap { yaml } => {
                let path = if yaml.is_absolute() { yaml.clone() } else { base_dir.join(yaml) };
                let (frame, grid) = rosmap::load_grid(&path, settings.unknown_space).map_err(Box::new)?;
                (frame, grid, Vec::new())
            }
            MapSource::Grid { .. } => {
                return Err(invalid(
                    "map",
                    &"Grid",
                    "is a grid held in memory, which has no file to read; give its cells to World::from_grid",
                ));
            }
            MapSource::MovingAi { map, cell_m } => {
                let path = if map.is_absolute() { map.clone() } else { base_dir.join(map) };
                let parsed = movingai::load_map(&path).map_err(Box::new)?;
                let cells = parsed.width * parsed.height;
                if cells > settings.max_grid_cells {
                    return Err(invalid(
                        "map.map",
                        &path.display(),
                        &format!("has {cells} cells, more than planner.max_grid_cells = {}", settings.max_grid_cells),
                    ));
                }
                let size = [parsed.width as Real * cell_m, parsed.height as Real * cell_m];
                let frame = LocalFrame::for_extent([0.0, 0.0], size);
                let grid = parsed.to_grid_at(frame.point_to_working(Point2::new(0.0, 0.0)), *cell_m)?;
                (frame, grid, Vec::new())
            }
        };
        grid.dilate(settings.margin_m)?;
        Ok(Map { name: name.to_owned(), frame, obstacles, grid })
    }
}

impl World {
    /// A world over `grid`, an occupancy grid held in memory (a library
    /// caller's map, the Python bindings' array), in the input's frame with
    /// `start` and `goal`. Its scenario, named `name`, is validated as a
    /// file's would be: its map is [`MapSource::Grid`], the grid's geometry;
    /// the grid is moved to the working frame and grown by
    /// `planner.margin_m`, as a map read from a file is.
    pub fn from_grid(
        name: &str,
        grid: OccupancyGrid,
        vehicle: VehicleChoice,
        start: Pose2,
        goal: Pose2,
        planner: PlannerSettings,
    ) -> Result<World, ScenarioError> {
        let spec = *grid.spec();
        let origin = [spec.origin().x, spec.origin().y];
        let map =
            MapSource::Grid { origin, resolution_m: spec.resolution_m(), width: spec.width(), height: spec.height() };
        let scenario = Scenario { name: name.to_owned(), map, start, goal, vehicle, planner };
        let vehicle = scenario.validate()?;
        let frame = LocalFrame::for_extent(origin, [origin[0] + spec.width_m(), origin[1] + spec.height_m()]);
        let grid = working_grid(&frame, grid, scenario.planner.margin_m)?;
        let map = Map { name: name.to_owned(), frame, obstacles: Vec::new(), grid };
        let (start, goal) = (frame.to_working(start), frame.to_working(goal));
        Ok(World { scenario, vehicle, start, goal, map })
    }

    /// The lower-left corner of the map's grid in the input's frame: as
    /// given for a grid in memory, else moved back from the working frame.
    #[must_use]
    pub fn input_origin(&self) -> Point2 {
        match self.scenario.map {
            MapSource::Grid { origin, .. } => Point2::new(origin[0], origin[1]),
            _ => self.map.frame.point_to_input(self.map.grid.spec().origin()),
        }
    }

    /// `grid`, an edit of the grid given to [`World::from_grid`] (the same
    /// geometry, in the input's frame), as the world's map holds it: in the
    /// working frame, grown by the margin; for
    /// [`crate::pipeline::Planner::update_grid`].
    pub fn working_grid(&self, grid: OccupancyGrid) -> Result<OccupancyGrid, ScenarioError> {
        let map = self.map.grid.spec();
        let given = grid.spec();
        let origin = self.input_origin();
        if (given.width(), given.height(), given.resolution_m()) != (map.width(), map.height(), map.resolution_m())
            || given.origin() != origin
        {
            return Err(invalid(
                "grid",
                &format_args!(
                    "{} x {} cells of {} m from ({}, {})",
                    given.width(),
                    given.height(),
                    given.resolution_m(),
                    given.origin().x,
                    given.origin().y
                ),
                &format!(
                    "must have the map's geometry, {} x {} cells of {} m from ({}, {})",
                    map.width(),
                    map.height(),
                    map.resolution_m(),
                    origin.x,
                    origin.y
                ),
            ));
        }
        working_grid(&self.map.frame, grid, self.scenario.planner.margin_m)
    }
}

/// `grid`, in the input's frame, moved to `frame`'s working frame and grown
/// by `margin_m`.
fn working_grid(frame: &LocalFrame, grid: OccupancyGrid, margin_m: Real) -> Result<OccupancyGrid, ScenarioError> {
    let origin = frame.point_to_working(grid.spec().origin());
    let mut grid = grid.with_origin(origin)?;
    grid.dilate(margin_m)?;
    Ok(grid)
}

impl Scenario {
    /// Validates the scenario, reads its map when it names one (relative paths
    /// from `base_dir`), and rasterises it in the working frame, where the
    /// start and goal are moved too.
    pub fn resolve(&self, base_dir: &Path) -> Result<World, ScenarioError> {
        let vehicle = self.validate()?;
        let map = self.map.build(&self.name, &self.planner, base_dir)?;
        let (start, goal) = (map.frame.to_working(self.start), map.frame.to_working(self.goal));
        Ok(World { scenario: self.clone(), vehicle, start, goal, map })
    }
}
