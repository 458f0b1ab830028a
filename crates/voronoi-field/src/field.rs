//! The Voronoi field over a grid: building it in parallel, and the arrays it
//! holds; the queries at any world point are in `query`.

mod gvd;
mod query;
mod update;

use gvd::mark_gvd;

pub use query::Sample;
pub use update::UpdateStats;

use crate::edt::{MAX_SIDE, Sites, transform, transform_into};
use crate::labels::label;
use crate::{FieldConfig, FieldError};
use kinopath_grid::{GridSpec, OccupancyGrid};
use kinopath_vehicle_model::Real;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Wall time of each sub-stage of [`VoronoiField::build`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FieldTimings {
    /// Labelling obstacles (8-connected components); runs beside the
    /// obstacle distance, on whichever thread is free (on one thread, one
    /// after the other).
    pub labels: Duration,
    /// Distance and feature transform to the obstacles.
    pub obstacle_distance: Duration,
    /// Marking the generalized Voronoi diagram.
    pub gvd: Duration,
    /// Distance transform to the GVD, with `ρ_V` evaluated from each row of
    /// it as the transform finishes the row.
    pub voronoi_distance: Duration,
    /// The whole build, from the first sub-stage to the last: less than the
    /// sum of the sub-stages, since the labels overlap the obstacle distance.
    pub total: Duration,
}

/// The obstacle distance map, generalized Voronoi diagram and Voronoi field of
/// an occupancy grid, cell by cell, with interpolated queries.
#[derive(Clone, Debug)]
pub struct VoronoiField {
    spec: GridSpec,
    config: FieldConfig,
    obstacle_distance_m: Vec<f32>,
    nearest_obstacle: Vec<u32>,
    field: Vec<f32>,
    gvd_words_per_row: usize,
    gvd: Vec<u64>,
    /// `1 / resolution`, for the gradients of the queries.
    inverse_resolution: Real,
    obstacle_count: usize,
    timings: FieldTimings,
    /// The grid as the field describes it, for [`Self::update`] to find
    /// which cells changed.
    grid: OccupancyGrid,
    /// What [`Self::update`] keeps between updates, made by the first one.
    kept: Option<Box<update::Kept>>,
}

/// Grids longer than [`MAX_SIDE`] on a side are refused (their breakpoint
/// arithmetic would overflow).
pub(crate) fn check_size(grid: &OccupancyGrid) -> Result<(), FieldError> {
    let spec = grid.spec();
    if spec.width() > MAX_SIDE || spec.height() > MAX_SIDE {
        return Err(FieldError::GridTooLarge { width: spec.width(), height: spec.height(), max_side: MAX_SIDE });
    }
    Ok(())
}

/// `n` zeros, written on the current rayon pool. `vec![0; n]` asks the
/// allocator for zeroed memory: fresh pages from the system come zeroed as
/// they are first touched, but memory it hands out again (a field built
/// after another was dropped) is cleared by one thread's `memset`. Here
/// either is cleared, or first touched, on every thread at once.
fn zeroed<T: Copy + Default + Send + Sync>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    v.par_extend(rayon::iter::repeat_n(T::default(), n));
    v
}

/// `ρ_V` of the cells of row `y` from column `lo` on, from their `d_V` and
/// `d_O`, as [`crate::edt::transform_rows`] derives it from each finished row.
pub(crate) fn rho_of_rows<'a>(
    d_o: &'a [f32],
    w: usize,
    config: &'a FieldConfig,
) -> impl Fn(usize, usize, &[f32], &mut [f32]) + Sync + 'a {
    move |y: usize, lo: usize, d_v: &[f32], out: &mut [f32]| {
        for ((out, &d_o), &d_v) in out.iter_mut().zip(&d_o[y * w + lo..(y + 1) * w]).zip(d_v) {
            // Occupied cells, and only they, are at distance 0.
            *out = config.rho(d_o == 0.0, d_o, d_v);
        }
    }
}

impl VoronoiField {
    /// Builds the field on the current rayon pool (the global one unless called
    /// inside [`rayon::ThreadPool::install`]).
    pub fn build(grid: &OccupancyGrid, config: &FieldConfig) -> Result<Self, FieldError> {
        // Refused before anything is allocated.
        config.validate()?;
        check_size(grid)?;
        let n = grid.spec().cell_count();
        let mut field = Self {
            spec: *grid.spec(),
            config: *config,
            obstacle_distance_m: zeroed(n),
            nearest_obstacle: zeroed(n),
            field: zeroed(n),
            gvd_words_per_row: 0,
            gvd: Vec::new(),
            inverse_resolution: 1.0 / grid.spec().resolution_m(),
            obstacle_count: 0,
            timings: FieldTimings::default(),
            grid: grid.clone(),
            kept: None,
        };
        field.rebuild(grid, config)?;
        Ok(field)
    }

    /// The most cells a side of a grid may have for its field: 2²⁰.
    pub const MAX_SIDE: usize = crate::edt::MAX_SIDE;

    /// The most threads [`Self::build_with_threads`] takes: a pool of 10⁵
    /// threads takes longer to start than any field takes to build.
    pub const MAX_THREADS: usize = 1024;

    /// Builds the field on a pool of exactly `threads` threads (1 ..=
    /// [`Self::MAX_THREADS`]).
    pub fn build_with_threads(grid: &OccupancyGrid, config: &FieldConfig, threads: usize) -> Result<Self, FieldError> {
        if !(1..=Self::MAX_THREADS).contains(&threads) {
            return Err(FieldError::InvalidThreads(threads));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| FieldError::ThreadPool(e.to_string()))?;
        pool.install(|| Self::build(grid, config))
    }

    /// Rebuilds the field in place for a new grid (of any size) or config,
    /// reusing this field's memory: on the same size of grid no per-cell
    /// buffer is allocated, which saves the cost of mapping fresh pages
    /// (several milliseconds for a million cells; only buffers of a band of
    /// rows are allocated). The result equals [`VoronoiField::build`]'s.
    pub fn rebuild(&mut self, grid: &OccupancyGrid, config: &FieldConfig) -> Result<(), FieldError> {
        config.validate()?;
        check_size(grid)?;
        let spec = *grid.spec();
        let (w, h) = (spec.width(), spec.height());
        let n = w * h;
        let res = spec.resolution_m();
        let words_per_row = w.div_ceil(64);
        let mut timings = FieldTimings::default();
        // Every value of these buffers is overwritten below.
        for buf in [&mut self.obstacle_distance_m, &mut self.field] {
            buf.resize(n, 0.0);
        }
        self.nearest_obstacle.resize(n, 0);

        // The labels are needed only from the GVD on: they are found beside
        // the obstacle distance, on whichever thread is free.
        let start = Instant::now();
        let sites = Sites::of_grid(grid);
        // Each occupied cell's obstacle label is needed only until the GVD is
        // marked, and `ρ_V` is written only after: the labels borrow its buffer.
        let (d_o, features) = (&mut self.obstacle_distance_m, &mut self.nearest_obstacle);
        let cell_labels: &mut [u32] = bytemuck::cast_slice_mut(&mut self.field[..]);
        let (labels, ()) = rayon::join(
            || {
                let t = Instant::now();
                let labels = label(grid);
                labels.fill_cells(w, cell_labels);
                timings.labels = t.elapsed();
                labels
            },
            || {
                let t = Instant::now();
                transform_into(sites, res, Some(d_o), Some(features), None);
                timings.obstacle_distance = t.elapsed();
            },
        );

        // A free cell is on the GVD when a 4-neighbour's nearest obstacle is a
        // different obstacle than its own and the neighbour is no farther from
        // its obstacle than this cell is from its own. Of each such pair only
        // the cell nearer the bisector is marked (both on a tie), which keeps
        // the GVD one or two cells wide and every GVD cell within one cell of
        // equidistant. An occupied cell's nearest obstacle is itself.
        let t = Instant::now();
        self.gvd.clear();
        self.gvd.resize(words_per_row * h, 0);
        // With fewer than two obstacles no cell has two nearest obstacles.
        if labels.count >= 2 {
            let cell_labels: &[u32] = bytemuck::cast_slice(&self.field[..]);
            mark_gvd(&self.obstacle_distance_m, &self.nearest_obstacle, cell_labels, w, None, &mut self.gvd);
        }
        timings.gvd = t.elapsed();

        // ρ_V is computed from each row of d_V as the transform finishes it;
        // d_V itself is not kept (see `voronoi_distances`).
        let t = Instant::now();
        let rho_row = rho_of_rows(&self.obstacle_distance_m, w, config);
        transform_into(
            Sites { width: w, height: h, words_per_row, bits: &self.gvd },
            res,
            None,
            None,
            Some((&mut self.field, &rho_row)),
        );
        timings.voronoi_distance = t.elapsed();
        timings.total = start.elapsed();

        self.spec = spec;
        self.inverse_resolution = 1.0 / spec.resolution_m();
        self.config = *config;
        self.gvd_words_per_row = words_per_row;
        self.obstacle_count = labels.count;
        self.timings = timings;
        self.grid.clone_from(grid);
        self.kept = None;
        Ok(())
    }

    /// The grid geometry the field was built on.
    #[must_use]
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Whether this field was built from `grid` as it is now: the same spec
    /// and the same cells, compared with the copy the field keeps. A field of
    /// another grid, or of this one before a cell changed, describes other
    /// obstacles, and a planner given it would steer through walls.
    #[must_use]
    pub fn is_of(&self, grid: &OccupancyGrid) -> bool {
        self.grid == *grid
    }

    /// The grid the field describes: the one it was built from, or the last
    /// one given to [`Self::update`].
    #[must_use]
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The configuration it was built with.
    #[must_use]
    pub fn config(&self) -> &FieldConfig {
        &self.config
    }

    /// Wall time of each sub-stage of the build.
    #[must_use]
    pub fn timings(&self) -> &FieldTimings {
        &self.timings
    }

    /// Number of obstacles (8-connected components of occupied cells).
    #[must_use]
    pub fn obstacle_count(&self) -> usize {
        self.obstacle_count
    }

    /// Distance from each cell centre to the nearest occupied cell centre, m,
    /// row-major (`iy * width + ix`); 0 on occupied cells, `f32::INFINITY` on a
    /// grid without obstacles.
    #[must_use]
    pub fn obstacle_distances(&self) -> &[f32] {
        &self.obstacle_distance_m
    }

    /// Distance from each cell centre to the nearest GVD cell centre, m,
    /// row-major; `f32::INFINITY` when the grid has no GVD (fewer than two
    /// obstacles). The build computes it row by row for `ρ_V` but does not
    /// keep it (the planner reads only `d_O` and `ρ_V`, and a 4-byte buffer
    /// per cell costs the build its pages): this runs the same transform
    /// again on the kept GVD, on the current rayon pool, and returns the
    /// values the build used, bit for bit. It allocates 4 bytes a cell and
    /// runs a whole transform: call it once for the map, not per query.
    #[must_use]
    pub fn voronoi_distances(&self) -> Vec<f32> {
        let (w, h) = (self.spec.width(), self.spec.height());
        let sites = Sites { width: w, height: h, words_per_row: self.gvd_words_per_row, bits: &self.gvd };
        transform(sites, self.spec.resolution_m(), false).distance
    }

    /// `ρ_V` at each cell centre, in [0, 1], row-major.
    #[must_use]
    pub fn field_values(&self) -> &[f32] {
        &self.field
    }

    /// Bytes the field keeps per cell: `d_O` and `ρ_V` as `f32`, the
    /// nearest obstacle cell as `u32`, one GVD bit and one bit of the grid
    /// it describes (for [`Self::update`]; `d_V` is computed again on
    /// demand). The build's one per-cell scratch, each occupied cell's
    /// obstacle label, lives in the `ρ_V` buffer until `ρ_V` is written.
    /// The first [`Self::update`] adds 8.5 bytes a cell it keeps (`d_V`,
    /// the obstacle labels and the transforms' band edges).
    pub const BYTES_PER_CELL: f64 = 12.25;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edt::NONE;
    use kinopath_grid::{Cell, Outline};
    use kinopath_vehicle_model::{Point2, Vector2};
    use proptest::prelude::*;

    pub(super) fn grid_from(w: usize, h: usize, res: f64, cells: &[bool]) -> OccupancyGrid {
        OccupancyGrid::from_cells(GridSpec::new(Point2::new(-1.0, 2.0), res, w, h).unwrap(), cells).unwrap()
    }

    /// Random grids of a few random rectangles, so there are several obstacles.
    pub(super) fn scene() -> impl Strategy<Value = (usize, usize, Vec<bool>)> {
        (
            // Up to three words of GVD bits a row.
            2..150_usize,
            2..64_usize,
            proptest::collection::vec((0.0..1.0_f64, 0.0..1.0_f64, 0..12_usize, 0..12_usize), 0..8),
        )
            .prop_map(|(w, h, rects)| {
                let mut cells = vec![false; w * h];
                for (fx, fy, rw, rh) in rects {
                    let (x0, y0) = ((fx * w as f64) as usize, (fy * h as f64) as usize);
                    for y in y0..(y0 + rh).min(h) {
                        for x in x0..(x0 + rw).min(w) {
                            cells[y * w + x] = true;
                        }
                    }
                }
                (w, h, cells)
            })
    }

    proptest! {
        #[test]
        fn gvd_cells_sit_between_two_obstacles((w, h, cells) in scene()) {
            let grid = grid_from(w, h, 0.5, &cells);
            let f = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
            let labels = label(&grid);
            for y in 0..h {
                for x in 0..w {
                    let cell = Cell { ix: x, iy: y };
                    if !f.is_gvd(cell) {
                        continue;
                    }
                    prop_assert!(!cells[y * w + x], "an occupied cell is on the GVD");
                    // Brute-force distance (in cells) to each obstacle.
                    let mut per_obstacle = vec![f64::INFINITY; labels.count];
                    for i in 0..w * h {
                        let l = labels.at(i % w, i / w);
                        if l != NONE {
                            let d = (((i % w) as f64 - x as f64).powi(2) + ((i / w) as f64 - y as f64).powi(2)).sqrt();
                            per_obstacle[l as usize] = per_obstacle[l as usize].min(d);
                        }
                    }
                    per_obstacle.sort_by(f64::total_cmp);
                    prop_assert!(per_obstacle.len() >= 2, "a GVD cell needs two obstacles");
                    prop_assert!(per_obstacle[1] - per_obstacle[0] <= 1.0 + 1e-6,
                        "GVD cell ({x}, {y}): nearest obstacles at {} and {} cells", per_obstacle[0], per_obstacle[1]);
                }
            }
        }

        #[test]
        fn gvd_is_exactly_the_cells_the_rule_marks((w, h, cells) in scene()) {
            // The rule, cell by cell: free, and a 4-neighbour no farther from
            // its nearest obstacle is nearest to a different one.
            let grid = grid_from(w, h, 0.5, &cells);
            let f = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
            let labels = label(&grid);
            let nearest = |x: usize, y: usize| {
                let o = f.nearest_obstacle_cell(Cell { ix: x, iy: y }).unwrap();
                labels.at(o.ix, o.iy)
            };
            for y in 0..h {
                for x in 0..w {
                    let d = f.obstacle_distance_at(Cell { ix: x, iy: y });
                    let marked = labels.count >= 2 && d > 0.0 && [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|&(dx, dy)| {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h
                            && nearest(nx as usize, ny as usize) != nearest(x, y)
                            && f.obstacle_distance_at(Cell { ix: nx as usize, iy: ny as usize }) <= d
                    });
                    prop_assert_eq!(f.is_gvd(Cell { ix: x, iy: y }), marked, "cell ({}, {})", x, y);
                }
            }
        }

        #[test]
        fn field_is_bounded_and_has_its_fixed_points((w, h, cells) in scene(), alpha in 0.1..5.0_f64, dmax in 0.5..10.0_f64) {
            let grid = grid_from(w, h, 0.25, &cells);
            let config = FieldConfig { alpha_m: alpha, d_o_max_m: dmax };
            let f = VoronoiField::build(&grid, &config).unwrap();
            let d_vs = f.voronoi_distances();
            for (i, &rho) in f.field_values().iter().enumerate() {
                let cell = f.spec().cell_at_index(i).unwrap();
                prop_assert!((0.0..=1.0).contains(&rho), "rho = {rho}");
                // Each cell's value is Dolgov's formula of that cell's own distances.
                let (d_o, d_v) = (f.obstacle_distances()[i], d_vs[i]);
                prop_assert_eq!(rho.to_bits(), config.rho(cells[i], d_o, d_v).to_bits());
                if cells[i] {
                    prop_assert_eq!(rho, 1.0);
                    prop_assert_eq!(f.obstacle_distances()[i], 0.0);
                } else {
                    prop_assert!(rho < 1.0);
                }
                if f.is_gvd(cell) {
                    prop_assert_eq!(rho, 0.0);
                    prop_assert_eq!(d_vs[i], 0.0);
                }
                if f64::from(f.obstacle_distances()[i]) > dmax {
                    prop_assert_eq!(rho, 0.0);
                }
                if let Some(o) = f.nearest_obstacle_cell(cell) {
                    prop_assert!(cells[f.spec().index_of(o).unwrap()]);
                }
            }
        }
    }

    pub(super) fn two_walls(threads: usize) -> VoronoiField {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.1, 300, 101).unwrap());
        grid.fill_polygon(
            &[Point2::new(0.0, 0.0), Point2::new(30.0, 0.0), Point2::new(30.0, 0.5), Point2::new(0.0, 0.5)],
            Outline::Conservative,
        )
        .unwrap();
        grid.fill_polygon(
            &[Point2::new(0.0, 9.6), Point2::new(30.0, 9.6), Point2::new(30.0, 10.1), Point2::new(0.0, 10.1)],
            Outline::Conservative,
        )
        .unwrap();
        // A concave notch in the lower wall: an L-shaped bump.
        grid.fill_polygon(
            &[
                Point2::new(10.0, 0.5),
                Point2::new(14.0, 0.5),
                Point2::new(14.0, 1.5),
                Point2::new(11.0, 1.5),
                Point2::new(11.0, 3.0),
                Point2::new(10.0, 3.0),
            ],
            Outline::Conservative,
        )
        .unwrap();
        VoronoiField::build_with_threads(&grid, &FieldConfig::default(), threads).unwrap()
    }

    #[test]
    fn corridor_gvd_is_thin_centred_and_has_no_spurs() {
        let f = two_walls(2);
        assert_eq!(f.obstacle_count(), 2);
        let spec = *f.spec();
        for ix in 0..spec.width() {
            let rows: Vec<usize> = (0..spec.height()).filter(|&iy| f.is_gvd(Cell { ix, iy })).collect();
            assert!(!rows.is_empty() && rows.len() <= 2, "column {ix}: GVD rows {rows:?}");
            // Every column has its GVD cells together, halfway between the walls
            // (shifted up where the bump pushes it).
            assert!(rows.windows(2).all(|p| p[1] == p[0] + 1), "column {ix}: {rows:?}");
            let y = spec.cell_centre(Cell { ix, iy: rows[0] }).y;
            assert!(y > 4.5 && y < 6.6, "column {ix}: GVD at y = {y}");
        }
    }

    #[test]
    fn one_and_two_threads_agree_bit_for_bit() {
        let (a, b) = (two_walls(1), two_walls(2));
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a.obstacle_distances()), bits(b.obstacle_distances()));
        assert_eq!(bits(&a.voronoi_distances()), bits(&b.voronoi_distances()));
        assert_eq!(bits(a.field_values()), bits(b.field_values()));
        assert_eq!(a.gvd, b.gvd);
        assert_eq!(a.nearest_obstacle, b.nearest_obstacle);
    }

    #[test]
    fn rebuild_in_place_equals_a_fresh_build() {
        let fresh = two_walls(2);
        // Start from a field of another size and config, then rebuild.
        let mut reused =
            VoronoiField::build(&grid_from(5, 3, 1.0, &[true; 15]), &FieldConfig { alpha_m: 0.5, d_o_max_m: 1.0 })
                .unwrap();
        let mut grid = OccupancyGrid::new_free(*fresh.spec());
        for i in 0..fresh.spec().cell_count() {
            if fresh.obstacle_distances()[i] == 0.0 {
                grid.set(fresh.spec().cell_at_index(i).unwrap(), true);
            }
        }
        reused.rebuild(&grid, &FieldConfig::default()).unwrap();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(reused.field_values()), bits(fresh.field_values()));
        assert_eq!(bits(&reused.voronoi_distances()), bits(&fresh.voronoi_distances()));
        assert_eq!(reused.gvd, fresh.gvd);
        assert_eq!(reused.spec(), fresh.spec());
        assert_eq!(reused.obstacle_count(), 2);
    }

    #[test]
    fn degenerate_grids_are_defined() {
        let config = FieldConfig::default();
        // Empty.
        let empty = VoronoiField::build(&grid_from(0, 0, 1.0, &[]), &config).unwrap();
        assert_eq!(empty.field_values().len(), 0);
        assert_eq!(empty.field_at_point(Point2::new(0.0, 0.0)).value, 1.0);
        // No obstacles: infinite distances, zero field.
        let free = VoronoiField::build(&grid_from(7, 5, 1.0, &[false; 35]), &config).unwrap();
        assert!(free.obstacle_distances().iter().all(|d| d.is_infinite()));
        assert!(free.field_values().iter().all(|&r| r == 0.0));
        assert_eq!(free.gvd_count(), 0);
        let s = free.obstacle_distance_at_point(Point2::new(1.0, 4.0));
        assert!(s.value.is_infinite() && s.gradient == Vector2::zeros());
        // Fully occupied.
        let full = VoronoiField::build(&grid_from(4, 3, 1.0, &[true; 12]), &config).unwrap();
        assert!(full.field_values().iter().all(|&r| r == 1.0));
        assert_eq!(full.obstacle_count(), 1);
        // 1 x N with one obstacle: no GVD, d_V infinite, field from d_O alone.
        let mut cells = vec![false; 9];
        cells[0] = true;
        let line = VoronoiField::build(&grid_from(1, 9, 1.0, &cells), &config).unwrap();
        assert_eq!(line.gvd_count(), 0);
        assert!(line.field_values()[1] > 0.0 && line.field_values()[8] == 0.0);
        // 1 x N with two obstacles: the GVD is the middle.
        cells[8] = true;
        let two = VoronoiField::build(&grid_from(1, 9, 1.0, &cells), &config).unwrap();
        assert!(two.is_gvd(Cell { ix: 0, iy: 4 }));
        assert!(two.field_values().iter().all(|r| r.is_finite()));
    }

    #[test]
    fn bad_config_is_named() {
        let g = grid_from(2, 2, 1.0, &[false; 4]);
        let e = VoronoiField::build(&g, &FieldConfig { alpha_m: 0.0, d_o_max_m: 5.0 }).unwrap_err();
        assert!(e.to_string().contains("alpha_m"));
        let e = VoronoiField::build(&g, &FieldConfig { alpha_m: 1.0, d_o_max_m: f64::NAN }).unwrap_err();
        assert!(e.to_string().contains("d_o_max_m"));
        assert_eq!(
            VoronoiField::build_with_threads(&g, &FieldConfig::default(), 0).unwrap_err(),
            FieldError::InvalidThreads(0)
        );
        assert_eq!(
            VoronoiField::build_with_threads(&g, &FieldConfig::default(), 100_000).unwrap_err(),
            FieldError::InvalidThreads(100_000)
        );
    }
}

#[cfg(test)]
mod distance_map_tests {
    use crate::{DistanceMap, FieldConfig, VoronoiField};
    use kinopath_grid::{Cell, GridSpec, OccupancyGrid};
    use kinopath_vehicle_model::Point2;

    #[test]
    fn standalone_transform_matches_the_field() {
        let mut grid = OccupancyGrid::new_free(GridSpec::new(Point2::new(0.0, 0.0), 0.3, 130, 70).unwrap());
        for (x, y) in [(3, 4), (100, 60), (64, 1), (65, 69)] {
            grid.set(Cell { ix: x, iy: y }, true);
        }
        let map = DistanceMap::build(&grid).unwrap();
        let field = VoronoiField::build(&grid, &FieldConfig::default()).unwrap();
        assert_eq!(map.spec(), field.spec());
        assert_eq!(map.obstacle_distances(), field.obstacle_distances());
        for iy in 0..=70 {
            for ix in 0..=130 {
                let cell = Cell { ix, iy };
                assert_eq!(map.obstacle_distance_at(cell).to_bits(), field.obstacle_distance_at(cell).to_bits());
                assert_eq!(map.nearest_obstacle_cell(cell), field.nearest_obstacle_cell(cell));
            }
        }
        assert_eq!(map.nearest_obstacle_cell(Cell { ix: 4, iy: 4 }), Some(Cell { ix: 3, iy: 4 }));
        assert!((map.obstacle_distance_at(Cell { ix: 5, iy: 4 }) - 0.6).abs() < 1e-6);
        // Off the grid: no nearest obstacle, and at distance 0 (off counts as occupied).
        assert_eq!(map.nearest_obstacle_cell(Cell { ix: 130, iy: 0 }), None);
        assert_eq!(map.nearest_obstacle_cell(Cell { ix: 0, iy: 70 }), None);
        assert_eq!(map.obstacle_distance_at(Cell { ix: 0, iy: 70 }), 0.0);
        let free = DistanceMap::build(&OccupancyGrid::new_free(*grid.spec())).unwrap();
        assert!(free.obstacle_distance_at(Cell { ix: 1, iy: 1 }).is_infinite());
        assert_eq!(free.nearest_obstacle_cell(Cell { ix: 1, iy: 1 }), None);
    }
}
