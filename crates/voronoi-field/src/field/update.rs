//! Bringing a field up to date after some cells of its grid changed, without
//! building it again: only the rows whose values can change are computed,
//! each by the same code and from the same inputs as a build computes it, so
//! an update equals a rebuild bit for bit.
//!
//! - `d_O`: in a column with changed cells, the nearest site in the column
//!   changes only between the nearest unchanged sites below and above the
//!   changes; those rows are transformed again (their bands' column pass,
//!   then each row's envelope over the whole row).
//! - GVD: a cell's mark depends on its own and its 4-neighbours' distance
//!   and nearest obstacle, so the rows above are marked again with one row
//!   either side, unless the edit joined or split obstacles: then labels
//!   that were equal no longer are (or the reverse) anywhere along those
//!   obstacles, and every row is marked again.
//! - `d_V` and `ρ_V`: the rows where the GVD changed, found as for `d_O`,
//!   and the rows where `d_O` changed.

use super::{VoronoiField, mark_gvd, rho_of_rows};
use crate::FieldError;
use crate::edt::{Edges, NONE, Sites, transform_rows};
use crate::labels::{Labels, label};
use kinopath_grid::OccupancyGrid;
use std::time::{Duration, Instant};

/// What [`VoronoiField::update`] keeps between updates: the band edges of
/// both transforms' sites and the obstacle labels.
#[derive(Clone, Debug)]
pub(crate) struct Kept {
    obstacle_edges: Edges,
    gvd_edges: Edges,
    labels: Labels,
    /// The obstacle label of each occupied cell (others are stale).
    cell_labels: Vec<u32>,
}

/// What one [`VoronoiField::update`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Cells whose occupancy differed from the grid the field described.
    pub changed_cells: usize,
    /// Rows whose `d_O` and nearest obstacles were computed again.
    pub obstacle_rows: usize,
    /// Rows whose GVD marks were computed again.
    pub gvd_rows: usize,
    /// Rows whose `d_V` and `ρ_V` were computed again.
    pub field_rows: usize,
    /// The edit joined or split obstacles, so the whole GVD was marked again.
    pub obstacles_regrouped: bool,
    /// The grid's size or geometry differed, so the field was built afresh.
    pub rebuilt: bool,
    /// Time spent preparing the kept state (the first update after a build).
    pub prepare: Duration,
    /// The whole update.
    pub total: Duration,
}

/// Per column, the lowest and highest row where two bit grids of one layout
/// differ (`None` where they agree), and how many cells differ.
fn differences(old: &[u64], new: &[u64], w: usize, words_per_row: usize) -> (Vec<Option<(usize, usize)>>, usize) {
    let mut spans = vec![None; w];
    let mut count = 0;
    for (i, (&a, &b)) in old.iter().zip(new).enumerate() {
        let mut diff = a ^ b;
        let (y, word) = (i / words_per_row, i % words_per_row);
        while diff != 0 {
            let x = word * 64 + diff.trailing_zeros() as usize;
            diff &= diff - 1;
            count += 1;
            let span: &mut Option<(usize, usize)> = &mut spans[x];
            *span = Some(span.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))));
        }
    }
    (spans, count)
}

/// Marks in `rows` the rows where the nearest site in some changed column may
/// differ: in each column of `spans`, from above the nearest site of `sites`
/// below the changes to below the nearest site above them (the sites outside
/// the changes are the same before and after, and rows beyond them keep
/// their nearest). Brings those columns' band edges up to date.
fn mark_rows(sites: Sites<'_>, spans: &[Option<(usize, usize)>], edges: &mut Edges, rows: &mut [bool]) {
    let h = sites.height;
    for (x, span) in spans.iter().enumerate() {
        let Some((lo, hi)) = *span else { continue };
        edges.refresh_column(sites, x);
        let from = (0..lo).rev().find(|&y| sites.has(x, y)).map_or(0, |y| y + 1);
        let to = (hi + 1..h).find(|&y| sites.has(x, y)).unwrap_or(h);
        rows[from..to].fill(true);
    }
}

impl VoronoiField {
    /// Brings the field up to date with `grid`, the grid it was built from
    /// with some cells changed (an obstacle that appeared or went, a costmap
    /// update), on the current rayon pool. The cells that changed are found by
    /// comparing with the grid the field describes; only the rows whose
    /// values can change are computed again, so the cost grows with the
    /// edit's reach, not the map. The result equals [`Self::build`]'s on
    /// `grid`, bit for bit. A grid of another size or geometry is built
    /// afresh.
    ///
    /// The first update after a build also prepares what later ones reuse
    /// (the band edges of both transforms and the obstacle labels: 4.5
    /// bytes a cell), about a tenth of a build.
    pub fn update(&mut self, grid: &OccupancyGrid) -> Result<UpdateStats, FieldError> {
        let start = Instant::now();
        if self.spec != *grid.spec() {
            let config = self.config;
            self.rebuild(grid, &config)?;
            return Ok(UpdateStats { rebuilt: true, total: start.elapsed(), ..UpdateStats::default() });
        }
        let (w, h) = (self.spec.width(), self.spec.height());
        let words_per_row = grid.words_per_row();
        let (spans, changed_cells) = differences(self.grid.words(), grid.words(), w, words_per_row);
        let mut stats = UpdateStats { changed_cells, ..UpdateStats::default() };
        if changed_cells == 0 {
            stats.total = start.elapsed();
            return Ok(stats);
        }
        let t = Instant::now();
        let mut kept = match self.kept.take() {
            Some(kept) => kept,
            None => Box::new(self.prepare()),
        };
        stats.prepare = t.elapsed();
        let res = self.spec.resolution_m();
        let sites = Sites::of_grid(grid);

        // d_O and the nearest obstacles.
        let mut obstacle_rows = vec![false; h];
        mark_rows(sites, &spans, &mut kept.obstacle_edges, &mut obstacle_rows);
        transform_rows(
            sites,
            res,
            &kept.obstacle_edges,
            Some(&obstacle_rows),
            Some(&mut self.obstacle_distance_m),
            Some(&mut self.nearest_obstacle),
            None,
        );

        // The GVD.
        let labels = label(grid);
        stats.obstacles_regrouped = !kept.labels.same_partition(&labels);
        labels.fill_cells(w, &mut kept.cell_labels);
        let gvd_rows: Vec<bool> = if stats.obstacles_regrouped {
            vec![true; h]
        } else {
            (0..h).map(|y| obstacle_rows[y.saturating_sub(1)..(y + 2).min(h)].iter().any(|&r| r)).collect()
        };
        // Every word of a row marked is written anew.
        let old_gvd = self.gvd.clone();
        mark_gvd(
            &self.obstacle_distance_m,
            &self.nearest_obstacle,
            &kept.cell_labels,
            w,
            Some(&gvd_rows),
            &mut self.gvd,
        );

        // d_V and ρ_V.
        let (gvd_spans, _) = differences(&old_gvd, &self.gvd, w, self.gvd_words_per_row);
        let gvd_sites = Sites { width: w, height: h, words_per_row: self.gvd_words_per_row, bits: &self.gvd };
        let mut field_rows = obstacle_rows.clone();
        mark_rows(gvd_sites, &gvd_spans, &mut kept.gvd_edges, &mut field_rows);
        let rho_row = rho_of_rows(&self.obstacle_distance_m, w, &self.config);
        transform_rows(
            gvd_sites,
            res,
            &kept.gvd_edges,
            Some(&field_rows),
            None,
            None,
            Some((&mut self.field, &rho_row)),
        );

        let count = |rows: &[bool]| rows.iter().filter(|&&r| r).count();
        (stats.obstacle_rows, stats.gvd_rows, stats.field_rows) =
            (count(&obstacle_rows), count(&gvd_rows), count(&field_rows));
        self.obstacle_count = labels.count;
        kept.labels = labels;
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
        Kept {
            obstacle_edges: Edges::of(Sites::of_grid(&self.grid)),
            gvd_edges: Edges::of(gvd_sites),
            labels,
            cell_labels,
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
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]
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
                prop_assert!(stats.obstacle_rows <= h && stats.field_rows <= h);
            }
        }
    }

    #[test]
    fn an_unchanged_grid_changes_nothing_and_another_size_rebuilds() {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.5, 90, 70).unwrap());
        apply(&mut grid, &(0.2, 0.2, 5, 5, true));
        apply(&mut grid, &(0.2, 0.8, 5, 5, true));
        apply(&mut grid, &(0.7, 0.6, 5, 5, true));
        let config = FieldConfig::default();
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        assert_eq!(field.update(&grid).unwrap().changed_cells, 0);
        // One cell between two obstacles of its column: only the rows between them.
        apply(&mut grid, &(0.2, 0.5, 1, 1, true));
        let stats = field.update(&grid).unwrap();
        assert_eq!(stats.changed_cells, 1);
        assert!(!stats.obstacles_regrouped && !stats.rebuilt);
        assert!(stats.obstacle_rows < 70, "{stats:?}");
        let other = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.5, 30, 20).unwrap());
        assert!(field.update(&other).unwrap().rebuilt);
        assert_eq!(contents(&field), contents(&VoronoiField::build(&other, &config).unwrap()));
    }

    #[test]
    fn joining_two_obstacles_regroups_them() {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.5, 60, 40).unwrap());
        apply(&mut grid, &(0.1, 0.4, 10, 3, true));
        apply(&mut grid, &(0.5, 0.4, 10, 3, true));
        let config = FieldConfig::default();
        let mut field = VoronoiField::build(&grid, &config).unwrap();
        assert_eq!(field.obstacle_count(), 2);
        // A bridge between them.
        apply(&mut grid, &(0.25, 0.4, 16, 1, true));
        let stats = field.update(&grid).unwrap();
        assert!(stats.obstacles_regrouped, "{stats:?}");
        assert_eq!(field.obstacle_count(), 1);
        assert_eq!(contents(&field), contents(&VoronoiField::build(&grid, &config).unwrap()));
    }
}
