//! Resolving a scenario into a world: its map file read, when it names one,
//! its working frame chosen, its obstacles rasterised there.

use crate::formats::{movingai, rosmap};
use crate::frame::LocalFrame;
use crate::scenario::validate::invalid;
use crate::scenario::{Map, MapSource, Obstacle, PlannerSettings, Scenario, ScenarioError, World};
use kinopath_grid::{GridSpec, OccupancyGrid};
use kinopath_vehicle_model::{Point2, Real};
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
