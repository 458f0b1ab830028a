//! Bringing a field up to date after some cells of its grid changed, without
//! building it again: only the cells whose values can change are computed,
//! each by the same code and from the same inputs as a build computes it, so
//! an update equals a rebuild bit for bit.
//!
//! - `d_O`: a cell's distance or nearest obstacle can change only if a
//!   changed cell is no farther from it than its old distance `D`. (A larger
//!   distance means every old nearest site went; a smaller one, that the new
//!   nearest came. An equal one with another nearest cell means a nearest
//!   site came or went, or the row pass kept or left out a parabola it did
//!   not before: a column beside a changed one, left out only where it ties
//!   both its neighbours at one point, so that the changed column is lowest
//!   there too, its nearer site, a changed cell, at distance `D`.) Those
//!   cells are found by tiles (a tile counts when its largest old distance
//!   reaches a box about the changed cells), and on each row the span from
//!   the first tile that counts to the last is transformed again, each
//!   row's envelope over a window of columns checked to hold the nearest
//!   sites of the span's cells, and widened where it did not.
//! - Obstacle labels: looked at only about the changed cells (see
//!   [`crate::labels::relabel_around`]); where an edit may split an
//!   obstacle, the grid is labelled afresh and the whole GVD marked again.
//! - GVD: a cell's mark depends on its own and its 4-neighbours' distance
//!   and nearest obstacle, so the cells next to those whose `d_O` or
//!   nearest obstacle changed are marked again, and, where obstacles were
//!   joined, the old GVD cells nearest them.
//! - `d_V` and `ρ_V`: as for `d_O`, about the GVD cells that changed, in
//!   the tiles that hold a cell whose `ρ_V` reads `d_V` (free, with
//!   `d_O ≤ d_O^max`), and wherever `d_O` changed.

mod region;
mod stages;

use super::VoronoiField;
use crate::FieldError;
use crate::edt::{Edges, NONE, Sites, transform_into};
use crate::labels::label;
use kinopath_grid::OccupancyGrid;
use region::{Changes, Tiles, differences};
use std::time::{Duration, Instant};

/// What [`VoronoiField::update`] keeps between updates.
#[derive(Clone, Debug)]
pub(crate) struct Kept {
    /// The band edges of the obstacle transform's sites and of the GVD's.
    obstacle_edges: Edges,
    gvd_edges: Edges,
    /// The obstacle label of each occupied cell (others are stale); labels
    /// need not be dense, only equal within one obstacle and different
    /// between two.
    cell_labels: Vec<u32>,
    /// A label no obstacle has.
    next_label: u32,
    /// `d_V`, m, which the build does not keep: exact on the cells whose
    /// `ρ_V` reads it (free cells with `d_O ≤ d_O^max`; elsewhere `ρ_V` is 0
    /// or 1 whatever `d_V` is, see [`crate::FieldConfig::rho`]), which are
    /// all an update keeps up to date; elsewhere it may be stale (a cell
    /// that comes to be read is one whose `d_O` changed, computed then).
    gvd_distance: Vec<f32>,
    /// The tile maxima of `d_O` and of `d_V`.
    obstacle_tiles: Tiles,
    gvd_tiles: Tiles,
}

/// What one [`VoronoiField::update`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Cells whose occupancy differed from the grid the field described.
    pub changed_cells: usize,
    /// Cells whose `d_O` and nearest obstacle were computed again.
    pub obstacle_cells: usize,
    /// Cells whose GVD mark was computed again.
    pub gvd_cells: usize,
    /// Cells whose `d_V` and `ρ_V` were computed again.
    pub field_cells: usize,
    /// The edit may have split an obstacle (or joined ones too large to
    /// relabel about the edit), so the obstacles were labelled afresh and
    /// the whole GVD marked again.
    pub obstacles_regrouped: bool,
    /// The grid's size or geometry differed, so the field was built afresh.
    pub rebuilt: bool,
    /// Time spent preparing the kept state (the first update after a build).
    pub prepare: Duration,
    /// The whole update.
    pub total: Duration,
}

impl VoronoiField {
    /// Brings the field up to date with `grid`, the grid it was built from
    /// with some cells changed (an obstacle that appeared or went, a costmap
    /// update), on the current rayon pool. The cells that changed are found by
    /// comparing with the grid the field describes; only the cells whose
    /// values can change are computed again, so the cost grows with the
    /// edit's reach, not the map. The result equals [`Self::build`]'s on
    /// `grid`, bit for bit. A grid of another size or geometry is built
    /// afresh.
    ///
    /// The first update after a build also prepares what later ones reuse
    /// (`d_V`, which the build does not keep, the band edges of both
    /// transforms and the obstacle labels: 8.5 bytes a cell), about half a
    /// build.
    pub fn update(&mut self, grid: &OccupancyGrid) -> Result<UpdateStats, FieldError> {
        let start = Instant::now();
        if self.spec != *grid.spec() {
            let config = self.config;
            self.rebuild(grid, &config)?;
            return Ok(UpdateStats { rebuilt: true, total: start.elapsed(), ..UpdateStats::default() });
        }
        let w = self.spec.width();
        let changes = Changes::of(differences(self.grid.words(), grid.words(), grid.words_per_row()), w);
        let mut stats = UpdateStats { changed_cells: changes.cells.len(), ..UpdateStats::default() };
        if changes.cells.is_empty() {
            stats.total = start.elapsed();
            return Ok(stats);
        }
        let t = Instant::now();
        let mut kept = match self.kept.take() {
            Some(kept) => kept,
            None => Box::new(self.prepare()),
        };
        stats.prepare = t.elapsed();
        let moved = self.update_obstacle_distance(&mut kept, grid, &changes, &mut stats);
        let joined = self.update_labels(&mut kept, grid, &changes);
        stats.obstacles_regrouped = joined.is_none();
        let gvd_changes = self.update_gvd(&mut kept, &moved, joined.as_deref().unwrap_or_default(), &mut stats);
        self.update_voronoi_distance(&mut kept, &gvd_changes, &moved, &mut stats);
        self.kept = Some(kept);
        self.grid.clone_from(grid);
        stats.total = start.elapsed();
        Ok(stats)
    }

    /// The state [`Self::update`] keeps, for the grid the field describes.
    fn prepare(&self) -> Kept {
        let (w, h) = (self.spec.width(), self.spec.height());
        let gvd_sites = Sites { width: w, height: h, words_per_row: self.gvd_words_per_row, bits: &self.gvd };
        let labels = label(&self.grid);
        let mut cell_labels = vec![NONE; w * h];
        labels.fill_cells(w, &mut cell_labels);
        let mut gvd_distance = vec![0f32; w * h];
        transform_into(gvd_sites, self.spec.resolution_m(), Some(&mut gvd_distance), None, None);
        Kept {
            obstacle_tiles: Tiles::of(&self.obstacle_distance_m, w),
            gvd_tiles: Tiles::of(&gvd_distance, w),
            obstacle_edges: Edges::of(Sites::of_grid(&self.grid)),
            gvd_edges: Edges::of(gvd_sites),
            cell_labels,
            next_label: labels.count as u32,
            gvd_distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FieldConfig;
    use kinopath_grid::{Cell, GridSpec};
    use kinopath_vehicle_model::Point2;
    use proptest::prelude::*;

    /// `d_O`, nearest obstacles, `ρ_V`, `d_V` (as bits), GVD, obstacle count.
    type Contents = (Vec<u32>, Vec<u32>, Vec<u32>, Vec<u32>, Vec<u64>, usize);

    /// Everything a field holds, for comparing bit for bit.
    fn contents(f: &VoronoiField) -> Contents {
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        (
            bits(f.obstacle_distances()),
            f.nearest_obstacle.clone(),
            bits(f.field_values()),
            bits(&f.voronoi_distances()),
            f.gvd.clone(),
            f.obstacle_count(),
        )
    }

    /// A free grid of `w × h` cells of `resolution_m`, at the origin.
    fn free_grid(resolution_m: f64, w: usize, h: usize) -> OccupancyGrid {
        OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), resolution_m, w, h).unwrap())
    }

    /// `field` holds what a fresh build on `grid` would.
    #[track_caller]
    fn assert_is_fresh(field: &VoronoiField, grid: &OccupancyGrid, config: &FieldConfig) {
        assert_eq!(contents(field), contents(&VoronoiField::build(grid, config).unwrap()));
    }

    /// A rectangle set to occupied or free: `(x, y, width, height, occupied)`
    /// with the corner as a fraction of the grid.
    type Edit = (f64, f64, usize, usize, bool);

    fn apply(grid: &mut OccupancyGrid, &(fx, fy, rw, rh, occupied): &Edit) {
        let (w, h) = (grid.spec().width(), grid.spec().height());
        let (x0, y0) = ((fx * w as f64) as usize, (fy * h as f64) as usize);
        for iy in y0..(y0 + rh).min(h) {
            for ix in x0..(x0 + rw).min(w) {
                grid.set(Cell { ix, iy }, occupied);
            }
        }
    }

    fn edit() -> impl Strategy<Value = Edit> {
        (0.0..1.0_f64, 0.0..1.0_f64, 1..10_usize, 1..10_usize, any::<bool>())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]
        /// Random scenes of rectangles (several bands of rows tall), then
        /// edits one after another: each update equals a fresh build.
        #[test]
        fn an_update_equals_a_rebuild(
            w in 1..140_usize,
            h in 1..110_usize,
            scene in proptest::collection::vec(edit(), 0..10),
            edits in proptest::collection::vec(proptest::collection::vec(edit(), 1..4), 1..4),
        ) {
            let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(-3.0, 1.0), 0.25, w, h).unwrap());
            for e in scene.iter().filter(|e| e.4) {
                apply(&mut grid, e);
            }
            let config = FieldConfig { alpha_m: 1.0, d_o_max_m: 4.0 };
            let mut field = VoronoiField::build(&grid, &config).unwrap();
            for batch in &edits {
                for e in batch {
                    apply(&mut grid, e);
                }
                let stats = field.update(&grid).unwrap();
                let fresh = VoronoiField::build(&grid, &config).unwrap();
                prop_assert!(contents(&field) == contents(&fresh), "after {:?} ({:?})", batch, stats);
                prop_assert!(field.is_of(&grid));
                prop_assert!(stats.obstacle_cells <= w * h && stats.field_cells <= w * h);
                // What later updates start from is the fresh build's too.
                if let Some(kept) = &field.kept {
                    let d_o = fresh.obstacle_distances();
                    let read = |i: usize| d_o[i] > 0.0 && f64::from(d_o[i]) <= config.d_o_max_m;
                    let fresh_d_v = contents(&fresh).3;
                    prop_assert!((0..w * h).filter(|&i| read(i)).all(|i| kept.gvd_distance[i].to_bits() == fresh_d_v[i]));
                }
            }
        }
    }

    #[test]
    fn an_unchanged_grid_changes_nothing_and_another_size_rebuilds() {
        let mut grid = free_grid(0.5, 90, 70);
        apply(&mut grid, &(0.2, 0.2, 5, 5, true));
        apply(&mut grid, &(0.7, 0.6, 5, 5, true));
        let config = FieldConfig::default();
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        assert_eq!(field.update(&grid).unwrap().changed_cells, 0);
        let other = free_grid(0.5, 30, 20);
        assert!(field.update(&other).unwrap().rebuilt);
        assert_eq!(contents(&field), contents(&VoronoiField::build(&other, &config).unwrap()));
    }

    /// A lattice of small obstacles 30 cells apart, and one cell added beside
    /// one of them: only the tiles about it are computed again.
    #[test]
    fn a_small_edit_computes_only_what_is_near_it() {
        let (w, h) = (480, 320);
        let mut grid = free_grid(0.1, w, h);
        for (x, y) in (0..16_usize).flat_map(|i| (0..10_usize).map(move |j| (i * 30 + 10, j * 30 + 10))) {
            apply(&mut grid, &(x as f64 / w as f64, y as f64 / h as f64, 4, 4, true));
        }
        let config = FieldConfig { alpha_m: 0.5, d_o_max_m: 1.0 };
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        grid.set(Cell { ix: 254, iy: 160 }, true);
        let stats = field.update(&grid).unwrap();
        assert_eq!(stats.changed_cells, 1);
        assert!(!stats.obstacles_regrouped && !stats.rebuilt);
        assert!(stats.obstacle_cells < w * h / 20 && stats.field_cells < w * h / 10, "{stats:?}");
        assert_is_fresh(&field, &grid, &config);
    }

    /// Long runs of scattered edits (more boxes than are kept apart, single
    /// cells added and taken away far from each other), on a grid wider than
    /// the buffers a thread keeps and on one with `d_O^max` under a cell:
    /// every update equals a fresh build, and scattered edits that neither
    /// join nor split obstacles are done without labelling the grid afresh.
    #[test]
    fn scattered_edits_on_wide_and_fine_grids() {
        let mut state = 7u64;
        let mut next = |n: usize| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) as usize % n
        };
        for (w, h, config) in [
            (8300, 34, FieldConfig { alpha_m: 1.0, d_o_max_m: 3.0 }),
            (300, 260, FieldConfig { alpha_m: 0.1, d_o_max_m: 0.2 }),
        ] {
            let mut grid = free_grid(0.25, w, h);
            for _ in 0..40 {
                let (x, y, rw, rh) = (next(w), next(h), 1 + next(12), 1 + next(12));
                apply(&mut grid, &(x as f64 / w as f64, y as f64 / h as f64, rw, rh, true));
            }
            let mut field = VoronoiField::build(&grid, &config).unwrap();
            let mut local = 0;
            for _ in 0..12 {
                // Twenty single cells flipped at random: some added, some taken away.
                for _ in 0..20 {
                    let cell = Cell { ix: next(w), iy: next(h) };
                    grid.set(cell, !grid.is_occupied(cell));
                }
                let stats = field.update(&grid).unwrap();
                local += usize::from(!stats.obstacles_regrouped);
                assert_eq!(contents(&field), contents(&VoronoiField::build(&grid, &config).unwrap()), "{stats:?}");
            }
            assert!(local >= 10, "scattered edits labelled locally in {local} of 12 updates");
        }
    }

    #[test]
    fn cutting_an_obstacle_in_two_regroups_it() {
        let mut grid = free_grid(0.5, 60, 40);
        apply(&mut grid, &(0.1, 0.4, 40, 2, true));
        apply(&mut grid, &(0.5, 0.8, 5, 5, true));
        let config = FieldConfig::default();
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        assert_eq!(field.obstacle_count(), 2);
        // A notch that leaves the bar whole, then a cut through it.
        grid.set(Cell { ix: 20, iy: 16 }, false);
        let stats = field.update(&grid).unwrap();
        assert!(!stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 2);
        grid.set(Cell { ix: 20, iy: 17 }, false);
        let stats = field.update(&grid).unwrap();
        assert!(stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 3);
        assert_is_fresh(&field, &grid, &config);
        // Taking the whole second obstacle away.
        apply(&mut grid, &(0.5, 0.8, 5, 5, false));
        field.update(&grid).unwrap();
        assert_eq!(field.obstacle_count(), 2);
        assert_is_fresh(&field, &grid, &config);
    }

    /// A bridge joins two of three obstacles, then a block joins all three:
    /// each join is done about the edit (the GVD between the joined ones
    /// goes), and taking the bridge away again splits them afresh.
    #[test]
    fn joining_obstacles_is_done_about_the_edit() {
        let mut grid = free_grid(0.5, 60, 40);
        apply(&mut grid, &(0.1, 0.4, 10, 3, true));
        apply(&mut grid, &(0.5, 0.4, 10, 3, true));
        apply(&mut grid, &(0.3, 0.8, 4, 4, true));
        let config = FieldConfig::default();
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        assert_eq!(field.obstacle_count(), 3);
        let gvd_before = field.gvd_count();
        apply(&mut grid, &(0.25, 0.4, 16, 1, true));
        let stats = field.update(&grid).unwrap();
        assert!(!stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 2);
        assert!(field.gvd_count() < gvd_before);
        assert_is_fresh(&field, &grid, &config);
        // A block touching the bar and the third obstacle.
        apply(&mut grid, &(0.3, 0.425, 2, 15, true));
        let stats = field.update(&grid).unwrap();
        assert!(!stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 1);
        assert_is_fresh(&field, &grid, &config);
        // The bridge taken away: the left bar is cut off again.
        apply(&mut grid, &(0.25, 0.4, 3, 1, false));
        let stats = field.update(&grid).unwrap();
        assert!(stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 2);
        assert_is_fresh(&field, &grid, &config);
    }
}
