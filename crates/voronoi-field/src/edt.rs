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

mod spans;

pub(crate) use spans::{Span, transform_spans};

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

    /// The columns of the sites in row `y` among `from..=to`, in order.
    fn columns_in(&self, y: usize, from: usize, to: usize) -> impl Iterator<Item = usize> + '_ {
        let (first, last) = (from / 64, to / 64);
        let row = y * self.words_per_row;
        (first..=last).flat_map(move |i| {
            let mut word = self.bits[row + i];
            if i == first {
                word &= u64::MAX << (from % 64);
            }
            if i == last {
                word &= u64::MAX >> (63 - to % 64);
            }
            std::iter::from_fn(move || {
                (word != 0).then(|| {
                    let bit = word.trailing_zeros() as usize;
                    word &= word - 1;
                    64 * i + bit
                })
            })
        })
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

    /// Brings column `x`'s edges up to date with `sites` after its cells in
    /// rows `lo..=hi` (and no others) changed, as [`Edges::of`] would find
    /// them: from the band of `lo` up and from the band of `hi` down, each as
    /// far as an edge changes.
    pub(crate) fn refresh_rows(&mut self, sites: Sites<'_>, x: usize, lo: usize, hi: usize) {
        let (w, h) = (sites.width, sites.height);
        let bands = h.div_ceil(BAND);
        let rows_of = |b: usize| b * BAND..((b + 1) * BAND).min(h);
        let (first, last) = (lo / BAND, hi / BAND);
        // `below[b]` is the highest site under band `b`: unchanged up to the
        // band of `lo`, then carried up band by band.
        let mut nearest = self.below[first * w + x];
        for b in first..bands - 1 {
            if let Some(y) = rows_of(b).rev().find(|&y| sites.has(x, y)) {
                nearest = y as i32;
            }
            let slot = &mut self.below[(b + 1) * w + x];
            let same = *slot == nearest;
            *slot = nearest;
            if b >= last && same {
                break;
            }
        }
        // `above[b]` is the lowest site over band `b`, carried down.
        let mut nearest = self.above[last * w + x];
        for b in (1..=last).rev() {
            if let Some(y) = rows_of(b).find(|&y| sites.has(x, y)) {
                nearest = y as i32;
            }
            let slot = &mut self.above[(b - 1) * w + x];
            let same = *slot == nearest;
            *slot = nearest;
            if b <= first && same {
                break;
            }
        }
    }
}

/// Scratch space for one band, reused across the bands a thread handles.
struct Scratch {
    /// Pass 1: the nearest site row of each cell of the band, row-major over
    /// the columns the pass covers.
    nearest_row: Vec<i32>,
    /// The running nearest row during a sweep.
    sweep: Vec<i32>,
    /// Pass 2: the squared column distance of each column of the row's
    /// envelope, with the column either side.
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

/// A thread's scratch and buffers for transforming bands of a grid `width` wide.
struct Buffers {
    width: usize,
    scratch: Scratch,
    /// A band's distances when the caller keeps none.
    own_distance: Vec<f32>,
    /// A row's new distances and features, before they are compared and copied.
    new_distance: Vec<f32>,
    new_feature: Vec<u32>,
}

/// The widest grid whose buffers a thread keeps between transforms (about
/// 2 MB of them): wider ones are made afresh each time rather than held.
const KEPT_WIDTH: usize = 8192;

thread_local! {
    /// Each thread's buffers, kept from one transform to the next: fresh ones
    /// cost the page faults of their first touch, which small updates, each
    /// a few bands, would pay over and over.
    static BUFFERS: std::cell::RefCell<Option<Buffers>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with this thread's buffers for a grid `w` wide. `f` must not
/// run rayon work: a task stolen meanwhile on this thread would find the
/// buffers borrowed.
fn with_buffers<R>(w: usize, f: impl FnOnce(&mut Buffers) -> R) -> R {
    let fresh = || Buffers {
        width: w,
        scratch: Scratch::new(w),
        own_distance: Vec::new(),
        new_distance: Vec::new(),
        new_feature: Vec::new(),
    };
    if w > KEPT_WIDTH {
        return f(&mut fresh());
    }
    BUFFERS.with_borrow_mut(|kept| match kept {
        Some(b) if b.width == w => f(b),
        _ => f(kept.insert(fresh())),
    })
}

/// Pass 1 for band `b` over columns `first..=last`: sweep up from the sites
/// below the band, then down from the sites above it, keeping the nearer
/// (the lower on a tie). Returns the band's rows.
fn column_pass(sites: Sites<'_>, b: usize, edges: &Edges, (first, last): (usize, usize), s: &mut Scratch) -> usize {
    let w = sites.width;
    let cols = last - first + 1;
    let y0 = b * BAND;
    let rows = BAND.min(sites.height - y0);
    let sweep = &mut s.sweep[..cols];
    // A whole row's sites need no masking.
    let whole = first == 0 && last + 1 == w;
    let mark = |sweep: &mut [i32], r: usize, value: i32| {
        if whole {
            sites.columns(y0 + r).for_each(|x| sweep[x] = value);
        } else {
            sites.columns_in(y0 + r, first, last).for_each(|x| sweep[x - first] = value);
        }
    };
    sweep.copy_from_slice(&edges.below[b * w + first..=b * w + last]);
    for r in 0..rows {
        mark(sweep, r, (y0 + r) as i32);
        s.nearest_row[r * cols..(r + 1) * cols].copy_from_slice(sweep);
    }
    sweep.copy_from_slice(&edges.above[b * w + first..=b * w + last]);
    for r in (0..rows).rev() {
        let y = (y0 + r) as i32;
        mark(sweep, r, y);
        keep_nearer(&mut s.nearest_row[r * cols..(r + 1) * cols], sweep, y);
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

/// The columns one row pass reads and writes, `first ≤ from ≤ lo ≤ hi ≤
/// to`: the lower envelope is built over the parabolas of columns
/// `from..=to`, reading pass 1's rows from column `first` on (which holds
/// `from − 1` and `to + 1` where they are on the grid, for pruning), and
/// cells `lo..=hi` are written.
#[derive(Clone, Copy, Debug)]
struct Window {
    first: usize,
    from: usize,
    to: usize,
    lo: usize,
    hi: usize,
}

/// Pass 2 for one row: the lower envelope of `(x − q)² + f(q)` over the
/// columns of the window that have a site, then one branch-free loop per
/// envelope segment. Writes the scaled distance and, when asked, the feature
/// of cells `lo..=hi` of the row into `dist` and `feat` (which start at
/// `lo`). Returns the columns within which the nearest sites of those cells
/// lie, as found in the window: `lo − D(lo) ..= hi + D(hi)` in whole cells
/// (the distance to the nearest site is 1-Lipschitz, so no cell between
/// reaches farther); `None` when the window keeps no parabola and some
/// cell written is not a site.
#[allow(clippy::too_many_arguments, reason = "the one inner loop of the transform, called with a row's buffers")]
fn row_pass(
    s: &mut Scratch,
    r: usize,
    win: Window,
    y: usize,
    w: usize,
    scale: f64,
    dist: &mut [f32],
    feat: Option<&mut [u32]>,
) -> Option<(i64, i64)> {
    let Window { first, from: a, to: b, lo, hi } = win;
    let last = (b + 1).min(w - 1);
    let cols = last - first + 1;
    let rows = &s.nearest_row[r * cols..(r + 1) * cols];
    let row_of = |x: usize| rows[x - first];
    // Squared column distance of each column, "infinite" (at least `far`, a
    // value no real one reaches, with room to add to it) where the column
    // has no site and beyond either end of the grid.
    let far = 1i64 << 50;
    let n_cols = b - a + 1;
    let squared = &mut s.squared[..n_cols + 2];
    squared_distances(&rows[a - first..=b - first], y as i32, &mut squared[1..=n_cols]);
    let square = |x: usize| {
        let dy = i64::from(row_of(x) - y as i32);
        dy * dy
    };
    squared[0] = if a > 0 { square(a - 1) } else { far };
    squared[n_cols + 1] = if b + 1 < w { square(b + 1) } else { far };
    let mut n = 0;
    let mut inside = false;
    for i in 0..n_cols {
        let (fl, fq, f_right) = (squared[i], squared[i + 1], squared[i + 2]);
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
        let q = (a + i) as i64;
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
    let own_rows = &rows[lo - first..=hi - first];
    if n == 0 {
        dist.fill(f32::INFINITY);
        let mut feat = feat;
        if let Some(f) = feat.as_deref_mut() {
            f.fill(NONE);
        }
        // Every cell a site inside an obstacle: each is its own nearest,
        // whatever lies beyond the window.
        write_sites(own_rows, y, w, lo, dist, feat);
        return own_rows.iter().all(|&row| row == y as i32).then_some((lo as i64, hi as i64));
    }
    // Parabola k is lowest on (z[k−1], z[k]]: on integer columns from
    // floor(z[k−1]) + 1 to floor(z[k]), ties going to the left one.
    let mut feat = feat;
    let (lo_i, hi_i) = (lo as i64, hi as i64);
    let (mut reach_lo, mut reach_hi) = (0, 0);
    let mut x_start = lo_i;
    for k in 0..n {
        let p = s.envelope[k];
        let x_end = if k + 1 < n { p.break_num.div_euclid(p.break_den).min(hi_i) } else { hi_i };
        if x_end < x_start {
            continue;
        }
        let q = p.apex;
        let f_int = p.offset - q * q;
        if x_start == lo_i {
            reach_lo = ((lo_i - q).pow(2) + f_int).isqrt();
        }
        if x_end == hi_i {
            reach_hi = ((hi_i - q).pow(2) + f_int).isqrt();
        }
        // Exact in f64: every value here is an integer below 2⁵³.
        let f = f_int as f64;
        let (from, to) = ((x_start - lo_i) as usize, (x_end - lo_i) as usize);
        let first_dx = (x_start - q) as i32;
        for (i, out) in dist[from..=to].iter_mut().enumerate() {
            let dx = f64::from(first_dx + i as i32);
            *out = ((dx * dx + f).sqrt() * scale) as f32;
        }
        if let Some(fr) = feat.as_deref_mut() {
            fr[from..=to].fill(row_of(q as usize) as u32 * w as u32 + q as u32);
        }
        x_start = x_end + 1;
        if x_start > hi_i {
            break;
        }
    }
    // The sites left out: distance 0, and each its own feature.
    if inside {
        write_sites(own_rows, y, w, lo, dist, feat);
    }
    Some((lo_i - reach_lo, hi_i + reach_hi))
}

/// Writes distance 0, and itself as feature, on each cell of row `y` from
/// column `lo` on that is a site (its nearest site row in `own_rows` is `y`).
fn write_sites(own_rows: &[i32], y: usize, w: usize, lo: usize, dist: &mut [f32], feat: Option<&mut [u32]>) {
    let y = y as i32;
    for (out, &row) in dist.iter_mut().zip(own_rows) {
        *out = if row == y { 0.0 } else { *out };
    }
    if let Some(fr) = feat {
        let own = y as u32 * w as u32 + lo as u32;
        for (x, (out, &row)) in fr.iter_mut().zip(own_rows).enumerate() {
            *out = if row == y { own + x as u32 } else { *out };
        }
    }
}

/// A per-cell value computed from each finished run of distances, into its
/// own buffer: `derive(y, lo, distances, out)` for the cells of row `y` from
/// column `lo` on. Done while the distances are still in cache, it saves a
/// pass over the whole grid.
pub(crate) type Derive<'a> = (&'a mut [f32], &'a (dyn Fn(usize, usize, &[f32], &mut [f32]) + Sync));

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
    let whole = Window { first: 0, from: 0, to: w - 1, lo: 0, hi: w - 1 };
    work.into_par_iter().for_each(|(b, ((dist, mut feat), mut out))| {
        with_buffers(w, |buffers| {
            let Buffers { scratch: s, own_distance, .. } = buffers;
            let band_rows = column_pass(sites, b, edges, (0, w - 1), s);
            let dist = if let Some(d) = dist {
                d
            } else {
                own_distance.resize(band_rows * w, 0.0);
                &mut own_distance[..band_rows * w]
            };
            for r in (0..band_rows).filter(|&r| wanted(b * BAND + r)) {
                let cells = r * w..(r + 1) * w;
                let f = feat.as_deref_mut().map(|f| &mut f[cells.clone()]);
                row_pass(s, r, whole, b * BAND + r, w, scale, &mut dist[cells.clone()], f);
                if let (Some(out), Some(derive)) = (out.as_deref_mut(), derive) {
                    derive(b * BAND + r, 0, &dist[cells.clone()], &mut out[cells]);
                }
            }
        });
    });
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

    pub(super) fn bits_from(width: usize, height: usize, cells: &[bool]) -> (usize, Vec<u64>) {
        let wpr = width.div_ceil(64);
        let mut bits = vec![0u64; wpr * height];
        for (i, _) in cells.iter().enumerate().filter(|(_, c)| **c) {
            let (x, y) = (i % width, i / width);
            bits[y * wpr + x / 64] |= 1 << (x % 64);
        }
        (wpr, bits)
    }

    /// Wide grids and tall ones (several bands of rows), from all-free to all-occupied.
    pub(super) fn grid() -> impl Strategy<Value = (usize, usize, Vec<bool>)> {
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
