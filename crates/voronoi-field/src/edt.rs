//! The exact Euclidean distance and feature transform of Felzenszwalb and
//! Huttenlocher ("Distance Transforms of Sampled Functions", 2012), in linear
//! time, in two separable passes, over horizontal bands of rows in parallel.
//!
//! Pass 1 finds, for each cell, the nearest site in its column. A cheap
//! pre-pass over the site bits records, at each band's edges, the nearest site
//! below and above in every column; each band then sweeps its own rows up and
//! down, touching only its own cache-sized buffer.
//! Pass 2 runs along every row and takes the lower envelope of the parabolas
//! `(x − q)² + f(q)`, where `f(q)` is the squared column distance from pass 1.
//! Envelope breakpoints are compared as exact fractions in integer arithmetic,
//! so the result is exact and does not depend on how bands are spread over
//! threads.

use rayon::prelude::*;

/// Marks the absence of a site (no feature).
pub(crate) const NONE: u32 = u32::MAX;

/// Rows per band: a band's column buffer (rows × width × 4 bytes) stays in cache.
const BAND: usize = 32;

/// Column rows standing for "no site below" and "no site above": far enough
/// that no real distance comes near, small enough that differences fit `i32`.
const NO_SITE_BELOW: i32 = -(1 << 30);
const NO_SITE_ABOVE: i32 = 1 << 30;

/// The largest side [`transform`] handles, so that rows fit the sentinels above
/// and breakpoint products stay in `i64`.
pub(crate) const MAX_SIDE: usize = 1 << 20;

/// Sites as bit rows, in the layout of `OccupancyGrid` rows.
#[derive(Clone, Copy)]
pub(crate) struct Sites<'a> {
    pub width: usize,
    pub height: usize,
    pub words_per_row: usize,
    pub bits: &'a [u64],
}

impl<'a> Sites<'a> {
    /// The cells of `grid` that are occupied.
    pub(crate) fn of_grid(grid: &'a kinopath_grid::OccupancyGrid) -> Self {
        let spec = grid.spec();
        Sites { width: spec.width(), height: spec.height(), words_per_row: grid.words_per_row(), bits: grid.words() }
    }

    /// Whether cell `(x, y)` is a site.
    pub(crate) fn has(&self, x: usize, y: usize) -> bool {
        self.bits[y * self.words_per_row + x / 64] >> (x % 64) & 1 == 1
    }

    /// The columns of the sites in row `y`, in order.
    fn columns(&self, y: usize) -> impl Iterator<Item = usize> + '_ {
        kinopath_grid::set_bits(&self.bits[y * self.words_per_row..][..self.words_per_row])
    }
}

/// The transform's output, row-major.
pub(crate) struct Transform {
    /// Distance from each cell centre to the nearest site centre, in cells times
    /// the scale given (`f32::INFINITY` when there is no site).
    pub distance: Vec<f32>,
    /// Row-major index of the nearest site, or [`NONE`]; empty when the
    /// feature transform was not asked for.
    pub feature: Vec<u32>,
}

/// For every band, the nearest site row strictly below the band and at or
/// above its top edge, per column: `below` and `above`, each `bands × width`.
#[derive(Clone, Debug)]
pub(crate) struct Edges {
    below: Vec<i32>,
    above: Vec<i32>,
}

impl Edges {
    /// The edges of every band. Each band first records its own highest and
    /// lowest site per column, in parallel; a running maximum (minimum) over
    /// the bands, a few values per band and column, then turns those into the
    /// nearest below (above).
    pub(crate) fn of(sites: Sites<'_>) -> Self {
        let (w, h) = (sites.width, sites.height);
        let bands = h.div_ceil(BAND);
        let mut below = vec![NO_SITE_BELOW; bands * w];
        let mut above = vec![NO_SITE_ABOVE; bands * w];
        if w == 0 {
            return Self { below, above };
        }
        below.par_chunks_mut(w).zip(above.par_chunks_mut(w)).enumerate().for_each(|(b, (highest, lowest))| {
            for y in b * BAND..((b + 1) * BAND).min(h) {
                for x in sites.columns(y) {
                    highest[x] = y as i32;
                    lowest[x] = lowest[x].min(y as i32);
                }
            }
        });
        let mut nearest = vec![NO_SITE_BELOW; w];
        for band in below.chunks_mut(w) {
            for (own, nearest) in band.iter_mut().zip(&mut nearest) {
                (*own, *nearest) = (*nearest, (*nearest).max(*own));
            }
        }
        nearest.fill(NO_SITE_ABOVE);
        for band in above.chunks_mut(w).rev() {
            for (own, nearest) in band.iter_mut().zip(&mut nearest) {
                (*own, *nearest) = (*nearest, (*nearest).min(*own));
            }
        }
        Self { below, above }
    }

    /// Brings column `x`'s edges up to date with `sites`, as [`Edges::of`]
    /// would find them, in one walk up the column and one down.
    pub(crate) fn refresh_column(&mut self, sites: Sites<'_>, x: usize) {
        let (w, h) = (sites.width, sites.height);
        let mut nearest = NO_SITE_BELOW;
        for (b, start) in (0..h).step_by(BAND).enumerate() {
            self.below[b * w + x] = nearest;
            if let Some(y) = (start..(start + BAND).min(h)).rev().find(|&y| sites.has(x, y)) {
                nearest = y as i32;
            }
        }
        nearest = NO_SITE_ABOVE;
        for (b, start) in (0..h).step_by(BAND).enumerate().rev() {
            self.above[b * w + x] = nearest;
            if let Some(y) = (start..(start + BAND).min(h)).find(|&y| sites.has(x, y)) {
                nearest = y as i32;
            }
        }
    }
}

/// Scratch space for one band, reused across the bands a thread handles.
struct Scratch {
    /// Pass 1: the nearest site row of each cell of the band, row-major.
    nearest_row: Vec<i32>,
    /// The running nearest row during a sweep.
    sweep: Vec<i32>,
    /// Pass 2: the squared column distance of each column of the row, with
    /// a column of "no site" at either end.
    squared: Vec<i64>,
    /// The parabolas on a row's envelope, left to right.
    envelope: Vec<Parabola>,
}

/// A parabola `(x − q)² + f(q)` on a row's lower envelope, with its right
/// breakpoint (where the next parabola takes over). One record per parabola
/// keeps the envelope loop to one array.
#[derive(Clone, Copy, Default)]
struct Parabola {
    /// The apex column `q`.
    apex: i64,
    /// `f(q) + q²`, exact.
    offset: i64,
    /// The breakpoint with the next parabola: numerator and denominator (> 0).
    break_num: i64,
    break_den: i64,
}

impl Scratch {
    fn new(w: usize) -> Self {
        Self {
            nearest_row: vec![0; BAND * w],
            sweep: vec![0; w],
            squared: vec![0; w + 2],
            envelope: vec![Parabola::default(); w],
        }
    }
}

/// Pass 1 for band `b`: sweep up from the sites below it, then down from the
/// sites above it, keeping the nearer (the lower on a tie).
fn column_pass(sites: Sites<'_>, b: usize, edges: &Edges, s: &mut Scratch) -> usize {
    let w = sites.width;
    let y0 = b * BAND;
    let rows = BAND.min(sites.height - y0);
    s.sweep.copy_from_slice(&edges.below[b * w..(b + 1) * w]);
    for r in 0..rows {
        for x in sites.columns(y0 + r) {
            s.sweep[x] = (y0 + r) as i32;
        }
        s.nearest_row[r * w..(r + 1) * w].copy_from_slice(&s.sweep);
    }
    s.sweep.copy_from_slice(&edges.above[b * w..(b + 1) * w]);
    for r in (0..rows).rev() {
        let y = (y0 + r) as i32;
        for x in sites.columns(y0 + r) {
            s.sweep[x] = y;
        }
        keep_nearer(&mut s.nearest_row[r * w..(r + 1) * w], &s.sweep, y);
    }
    rows
}

/// Row `y` of pass 1: where the site above (`up`) is strictly nearer than the
/// site below already in `nearest`, it replaces it. `up − y < y − below` is
/// tested as `up + below < 2y` (the sentinels keep the sum in range), a
/// select over the whole row, so the loop vectorises; a function of its own,
/// so the compiler knows the rows do not overlap.
#[inline(never)]
fn keep_nearer(nearest: &mut [i32], up: &[i32], y: i32) {
    let twice_y = 2 * y;
    for (slot, &up) in nearest.iter_mut().zip(up) {
        let below = *slot;
        *slot = if up + below < twice_y { up } else { below };
    }
}

/// The squared distance from row `y` to each column's nearest site row: at
/// least 2⁵⁹ for the sentinel rows, below 2⁴⁰ for real ones. A function of
/// its own, so that the loop vectorises.
#[inline(never)]
fn squared_distances(rows: &[i32], y: i32, out: &mut [i64]) {
    for (out, &row) in out.iter_mut().zip(rows) {
        let dy = i64::from(row - y);
        *out = dy * dy;
    }
}

/// `a/b ≤ c/d` for positive denominators, exactly: products fit `i64` for
/// sides up to [`MAX_SIDE`].
#[inline]
fn frac_le(a: i64, b: i64, c: i64, d: i64) -> bool {
    a * d <= c * b
}

/// Pass 2 for one row: the lower envelope of `(x − q)² + f(q)` over the columns
/// that have a site, then one branch-free loop per envelope segment. Writes the
/// scaled distance and, when asked, the feature of every cell of the row.
fn row_pass(s: &mut Scratch, r: usize, y: usize, scale: f64, dist_row: &mut [f32], feat_row: Option<&mut [u32]>) {
    let w = dist_row.len();
    let rows = &s.nearest_row[r * w..(r + 1) * w];
    // Squared column distance of each column, "infinite" (at least `far`, a
    // value no real one reaches, with room to add to it) where the column
    // has no site and beyond either end.
    let far = 1i64 << 50;
    let squared = &mut s.squared[..w + 2];
    squared_distances(rows, y as i32, &mut squared[1..=w]);
    (squared[0], squared[w + 1]) = (far, far);
    let mut n = 0;
    let mut inside = false;
    for q in 0..w {
        let (fl, fq, f_right) = (squared[q], squared[q + 1], squared[q + 2]);
        if fq >= far {
            continue;
        }
        // Parabola q beats both neighbours at x = q + t only if
        // (a − 1)/2 < t < (1 − b)/2, with a = f(q) − f(q−1), b = f(q) − f(q+1);
        // no t fits when a + b ≥ 2, and q is left out. This loses no distance:
        // at any x, the rightmost of the lowest parabolas q is kept, for were it
        // left out, q + 1 being higher at x would make q − 1 tie with q there,
        // so 2t + 1 = a, and q + 1 higher means b < 1 − 2t = 2 − a: a + b < 2.
        // A missing neighbour counts as infinitely high, so the ends are kept.
        // (Inside an obstacle, below, the column's own cell is written after.)
        if (fq - fl) + (fq - f_right) >= 2 {
            continue;
        }
        // A site with sites either side in the row (inside an obstacle) is
        // the lowest only on its own column, where its distance is 0: its
        // neighbours are lower everywhere else. It is left out, and its cell
        // written below.
        if fq == 0 && fl == 0 && f_right == 0 {
            inside = true;
            continue;
        }
        let q = q as i64;
        let hq = fq + q * q;
        let env = &mut s.envelope;
        while n > 0 {
            let top = env[n - 1];
            let (sn, sd) = (hq - top.offset, 2 * (q - top.apex));
            if n >= 2 && frac_le(sn, sd, env[n - 2].break_num, env[n - 2].break_den) {
                n -= 1;
                continue;
            }
            env[n - 1].break_num = sn;
            env[n - 1].break_den = sd;
            break;
        }
        env[n] = Parabola { apex: q, offset: hq, break_num: 0, break_den: 1 };
        n += 1;
    }
    if n == 0 {
        dist_row.fill(f32::INFINITY);
        if let Some(f) = feat_row {
            f.fill(NONE);
        }
        return;
    }
    // Parabola k is lowest on (z[k−1], z[k]]: on integer columns from
    // floor(z[k−1]) + 1 to floor(z[k]), ties going to the left one.
    let mut feat_row = feat_row;
    let mut x_start = 0i64;
    for k in 0..n {
        let p = s.envelope[k];
        let x_end = if k + 1 < n { p.break_num.div_euclid(p.break_den).min(w as i64 - 1) } else { w as i64 - 1 };
        if x_end < x_start {
            continue;
        }
        let q = p.apex;
        // Exact in f64: every value here is an integer below 2⁵³.
        let f = (p.offset - q * q) as f64;
        let (lo, hi) = (x_start as usize, x_end as usize);
        let first_dx = (x_start - q) as i32;
        for (i, out) in dist_row[lo..=hi].iter_mut().enumerate() {
            let dx = f64::from(first_dx + i as i32);
            *out = ((dx * dx + f).sqrt() * scale) as f32;
        }
        if let Some(fr) = feat_row.as_deref_mut() {
            fr[lo..=hi].fill(rows[q as usize] as u32 * w as u32 + q as u32);
        }
        x_start = x_end + 1;
    }
    // The sites left out: distance 0, and each its own feature.
    if inside {
        let y = y as i32;
        for (out, &row) in dist_row.iter_mut().zip(rows) {
            *out = if row == y { 0.0 } else { *out };
        }
        if let Some(fr) = feat_row {
            let own = y as u32 * w as u32;
            for (x, (out, &row)) in fr.iter_mut().zip(rows).enumerate() {
                *out = if row == y { own + x as u32 } else { *out };
            }
        }
    }
}

/// A per-cell value computed from each finished row of distances, into its
/// own buffer: `derive(y, distances_of_row_y, out_row)`. Done while the row is
/// still in cache, it saves a pass over the whole grid.
pub(crate) type Derive<'a> = (&'a mut [f32], &'a (dyn Fn(usize, &[f32], &mut [f32]) + Sync));

/// Each band's share of an optional buffer, `None` where not asked for.
fn shares<T>(buffer: Option<&mut [T]>, chunk: usize, bands: usize) -> Vec<Option<&mut [T]>> {
    match buffer {
        Some(b) => b.chunks_mut(chunk).map(Some).collect(),
        None => (0..bands).map(|_| None).collect(),
    }
}

/// The exact distance transform of `sites` into `distance` (and the feature
/// transform into `feature`, and `derived`'s values, when given), on the
/// current rayon pool. Every buffer holds `width × height` values; every value
/// is overwritten, so they can be reused from an earlier transform. Without
/// `distance`, each band's distances go to a band-sized buffer of its thread,
/// for `derived` to read. Distances are multiplied by `scale` (the cell size,
/// for metres) in double precision and rounded to `f32` once. Both sides must
/// be at most [`MAX_SIDE`]; callers check.
pub(crate) fn transform_into(
    sites: Sites<'_>,
    scale: f64,
    distance: Option<&mut [f32]>,
    feature: Option<&mut [u32]>,
    derived: Option<Derive<'_>>,
) {
    transform_rows(sites, scale, &Edges::of(sites), None, distance, feature, derived);
}

/// [`transform_into`] of only the rows `rows` marks (all when `None`), with
/// the band edges of `sites` given: the rows not marked keep their values.
/// Each row is computed from the sites alone, so a row comes out the same
/// whichever other rows are computed with it.
pub(crate) fn transform_rows(
    sites: Sites<'_>,
    scale: f64,
    edges: &Edges,
    rows: Option<&[bool]>,
    distance: Option<&mut [f32]>,
    feature: Option<&mut [u32]>,
    derived: Option<Derive<'_>>,
) {
    let (w, h) = (sites.width, sites.height);
    if w == 0 || h == 0 {
        return;
    }
    let chunk = BAND * w;
    let bands = h.div_ceil(BAND);
    let (derived, derive) = match derived {
        Some((out, derive)) => (Some(out), Some(derive)),
        None => (None, None),
    };
    let wanted = |y: usize| rows.is_none_or(|r| r[y]);
    let work: Vec<_> = shares(distance, chunk, bands)
        .into_iter()
        .zip(shares(feature, chunk, bands))
        .zip(shares(derived, chunk, bands))
        .enumerate()
        .filter(|(b, _)| (b * BAND..((b + 1) * BAND).min(h)).any(wanted))
        .collect();
    work.into_par_iter().for_each_init(
        || (Scratch::new(w), Vec::new()),
        |(s, own_distance), (b, ((dist, mut feat), mut out))| {
            let band_rows = column_pass(sites, b, edges, s);
            let dist = if let Some(d) = dist {
                d
            } else {
                own_distance.resize(band_rows * w, 0.0);
                &mut own_distance[..band_rows * w]
            };
            for r in (0..band_rows).filter(|&r| wanted(b * BAND + r)) {
                let cells = r * w..(r + 1) * w;
                let f = feat.as_deref_mut().map(|f| &mut f[cells.clone()]);
                row_pass(s, r, b * BAND + r, scale, &mut dist[cells.clone()], f);
                if let (Some(out), Some(derive)) = (out.as_deref_mut(), derive) {
                    derive(b * BAND + r, &dist[cells.clone()], &mut out[cells]);
                }
            }
        },
    );
}

/// [`transform_into`] into fresh buffers.
pub(crate) fn transform(sites: Sites<'_>, scale: f64, with_feature: bool) -> Transform {
    let n = sites.width * sites.height;
    let mut distance = vec![0f32; n];
    let mut feature = if with_feature { vec![0u32; n] } else { Vec::new() };
    transform_into(sites, scale, Some(&mut distance), with_feature.then_some(feature.as_mut_slice()), None);
    Transform { distance, feature }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn bits_from(width: usize, height: usize, cells: &[bool]) -> (usize, Vec<u64>) {
        let wpr = width.div_ceil(64);
        let mut bits = vec![0u64; wpr * height];
        for (i, _) in cells.iter().enumerate().filter(|(_, c)| **c) {
            let (x, y) = (i % width, i / width);
            bits[y * wpr + x / 64] |= 1 << (x % 64);
        }
        (wpr, bits)
    }

    /// Wide grids and tall ones (several bands of rows), from all-free to all-occupied.
    fn grid() -> impl Strategy<Value = (usize, usize, Vec<bool>)> {
        let shape = prop_oneof![(1..70_usize, 1..40_usize), (1..12_usize, 40..150_usize)];
        (shape, 0.0..1.0_f64, any::<u64>()).prop_map(|((w, h), density, seed)| {
            // Density from all-free through sparse to all-occupied.
            let density = if density < 0.1 {
                0.0
            } else if density > 0.95 {
                1.0
            } else {
                density * density
            };
            let mut state = seed;
            let cells = (0..w * h)
                .map(|_| {
                    state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                    ((state >> 11) as f64 / (1u64 << 53) as f64) < density
                })
                .collect();
            (w, h, cells)
        })
    }

    proptest! {
        #[test]
        fn transform_equals_brute_force((w, h, cells) in grid()) {
            let (wpr, bits) = bits_from(w, h, &cells);
            let t = transform(Sites { width: w, height: h, words_per_row: wpr, bits: &bits }, 1.0, true);
            let sites: Vec<(i64, i64)> = cells.iter().enumerate().filter(|(_, c)| **c).map(|(i, _)| ((i % w) as i64, (i / w) as i64)).collect();
            for y in 0..h as i64 {
                for x in 0..w as i64 {
                    let i = (y as usize) * w + x as usize;
                    let best = sites.iter().map(|&(sx, sy)| (sx - x).pow(2) + (sy - y).pow(2)).min();
                    match best {
                        None => {
                            prop_assert_eq!(t.distance[i], f32::INFINITY);
                            prop_assert_eq!(t.feature[i], NONE);
                        }
                        Some(d2) => {
                            prop_assert_eq!(t.distance[i], (d2 as f64).sqrt() as f32, "cell ({}, {})", x, y);
                            let f = t.feature[i] as usize;
                            prop_assert!(cells[f], "feature of ({}, {}) is not a site", x, y);
                            let (fx, fy) = ((f % w) as i64, (f / w) as i64);
                            prop_assert_eq!((fx - x).pow(2) + (fy - y).pow(2), d2);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn same_result_on_one_and_two_threads() {
        let (w, h) = (300, 200);
        let cells: Vec<bool> =
            (0..w * h).map(|i| (i * 7919) % 101 == 0 || (i % w > 100 && i % w < 110 && i / w > 50)).collect();
        let (wpr, bits) = bits_from(w, h, &cells);
        let sites = Sites { width: w, height: h, words_per_row: wpr, bits: &bits };
        let run =
            |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| transform(sites, 0.2, true));
        let (a, b) = (run(1), run(2));
        assert_eq!(a.feature, b.feature);
        assert!(a.distance.iter().zip(&b.distance).all(|(x, y)| x.to_bits() == y.to_bits()));
    }

    /// The longest side allowed, one site at either end: the sentinel rows
    /// and squared distances stay in range (the test profile checks overflow).
    #[test]
    fn the_longest_side_is_exact() {
        let h = MAX_SIDE;
        for site in [0, h - 1] {
            let bits: Vec<u64> = (0..h).map(|y| u64::from(y == site)).collect();
            let t = transform(Sites { width: 1, height: h, words_per_row: 1, bits: &bits }, 1.0, true);
            let far_end = if site == 0 { h - 1 } else { 0 };
            assert_eq!(t.distance[far_end], (h - 1) as f32);
            assert_eq!(t.feature[far_end], site as u32);
            assert_eq!(t.distance[site], 0.0);
        }
    }

    #[test]
    fn degenerate_shapes() {
        for (w, h) in [(0, 0), (0, 5), (5, 0)] {
            let t = transform(Sites { width: w, height: h, words_per_row: w.div_ceil(64), bits: &[] }, 1.0, true);
            assert!(t.feature.is_empty());
        }
        let (wpr, bits) = bits_from(1, 7, &[false, false, true, false, false, false, false]);
        let t = transform(Sites { width: 1, height: 7, words_per_row: wpr, bits: &bits }, 1.0, true);
        assert_eq!(t.distance, vec![2.0, 1.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }
}
