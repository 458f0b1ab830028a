//! The exact Euclidean distance and feature transform of Felzenszwalb and
//! Huttenlocher ("Distance Transforms of Sampled Functions", 2012), in linear
//! time, in two separable passes.
//!
//! Pass 1 runs down every column and finds, for each cell, the nearest site in
//! its column. It works on vertical strips of 64 columns (one bit-word wide), so
//! memory is read a row segment at a time and strips run in parallel.
//! Pass 2 runs along every row and takes the lower envelope of the parabolas
//! `(x − q)² + f(q)`, where `f(q)` is the squared column distance from pass 1.
//! Envelope breakpoints are compared as exact fractions in integer arithmetic,
//! so the result is exact and does not depend on how rows are split over threads.

use rayon::prelude::*;

/// Marks the absence of a site (no nearest row, no feature).
pub(crate) const NONE: u32 = u32::MAX;

/// Columns per pass-1 strip: one 64-bit word of a bit row.
const STRIP: usize = 64;

/// Sites as bit rows, in the layout of `OccupancyGrid` rows.
#[derive(Clone, Copy)]
pub(crate) struct Sites<'a> {
    pub width: usize,
    pub height: usize,
    pub words_per_row: usize,
    pub bits: &'a [u64],
}

impl Sites<'_> {
    fn word(&self, strip: usize, y: usize) -> u64 {
        self.bits[y * self.words_per_row + strip]
    }
}

/// The transform's output, row-major.
pub(crate) struct Transform {
    /// Distance from each cell centre to the nearest site centre, in cells times
    /// the scale given (`f32::INFINITY` when there is no site).
    pub distance: Vec<f32>,
    /// Row-major index of the nearest site, or [`NONE`].
    pub feature: Vec<u32>,
}

/// Pass 1 for one strip: the nearest site row in each column, `NONE` if the
/// column has none. Stored row-major within the strip (`y * strip_width + dx`).
fn column_pass(sites: Sites<'_>, strip: usize) -> Vec<u32> {
    let x0 = strip * STRIP;
    let w = STRIP.min(sites.width - x0);
    let h = sites.height;
    let mut nearest = vec![NONE; w * h];
    // Upward sweep: the last site at or below each cell.
    let mut last = [NONE; STRIP];
    for y in 0..h {
        let word = sites.word(strip, y);
        let row = &mut nearest[y * w..][..w];
        for (dx, slot) in row.iter_mut().enumerate() {
            if word >> dx & 1 == 1 {
                last[dx] = y as u32;
            }
            *slot = last[dx];
        }
    }
    // Downward sweep: a site above that is strictly nearer wins; ties keep the lower one.
    let mut next = [NONE; STRIP];
    for y in (0..h).rev() {
        let word = sites.word(strip, y);
        let row = &mut nearest[y * w..][..w];
        for (dx, slot) in row.iter_mut().enumerate() {
            if word >> dx & 1 == 1 {
                next[dx] = y as u32;
            }
            let above = next[dx];
            if above != NONE && (*slot == NONE || above as usize - y < y - *slot as usize) {
                *slot = above;
            }
        }
    }
    nearest
}

/// Scratch space for one row's lower envelope.
#[derive(Default)]
struct Envelope {
    /// Apex columns of the parabolas on the envelope.
    apex: Vec<usize>,
    /// `f(q) + q²` of each, exact.
    offset: Vec<i64>,
    /// Breakpoint between parabola i and i + 1, as numerator / denominator (> 0).
    breaks: Vec<(i64, i64)>,
}

impl Envelope {
    /// Adds the parabola with apex `q` and height `fq` (columns added in increasing order).
    fn push(&mut self, q: usize, fq: i64) {
        let hq = fq + (q * q) as i64;
        while let Some(&p) = self.apex.last() {
            let n = self.apex.len();
            // Where parabola q overtakes parabola p: s = (h_q − h_p) / (2(q − p)).
            let s = (hq - self.offset[n - 1], 2 * (q - p) as i64);
            if n >= 2 {
                let (zn, zd) = self.breaks[n - 2];
                // s ≤ z, as exact fractions with positive denominators.
                if i128::from(s.0) * i128::from(zd) <= i128::from(zn) * i128::from(s.1) {
                    self.apex.pop();
                    self.offset.pop();
                    self.breaks.pop();
                    continue;
                }
            }
            self.breaks.push(s);
            break;
        }
        self.apex.push(q);
        self.offset.push(hq);
    }

    fn clear(&mut self) {
        self.apex.clear();
        self.offset.clear();
        self.breaks.clear();
    }
}

/// The exact distance and feature transform of `sites`, on the current rayon
/// pool. Distances are multiplied by `scale` (the cell size, for metres) in
/// double precision and rounded to `f32` once.
pub(crate) fn transform(sites: Sites<'_>, scale: f64) -> Transform {
    let (w, h) = (sites.width, sites.height);
    let mut distance = vec![f32::INFINITY; w * h];
    let mut feature = vec![NONE; w * h];
    if w == 0 || h == 0 {
        return Transform { distance, feature };
    }
    let strips: Vec<Vec<u32>> = (0..w.div_ceil(STRIP)).into_par_iter().map(|s| column_pass(sites, s)).collect();
    distance.par_chunks_mut(w).zip(feature.par_chunks_mut(w)).enumerate().for_each_init(
        Envelope::default,
        |env, (y, (dist_row, feat_row))| {
            env.clear();
            // The nearest site row in column q, from its strip.
            let nearest_row = |q: usize| {
                let sw = STRIP.min(w - (q / STRIP) * STRIP);
                strips[q / STRIP][y * sw + q % STRIP]
            };
            for q in 0..w {
                let r = nearest_row(q);
                if r != NONE {
                    let dy = r as i64 - y as i64;
                    env.push(q, dy * dy);
                }
            }
            if env.apex.is_empty() {
                return;
            }
            let mut k = 0;
            for x in 0..w {
                // Move right past breakpoints strictly left of x (z < x ⇔ zn < x·zd).
                while k < env.breaks.len() && {
                    let (zn, zd) = env.breaks[k];
                    i128::from(zn) < i128::from(x as i64) * i128::from(zd)
                } {
                    k += 1;
                }
                let q = env.apex[k];
                let dx = x as i64 - q as i64;
                let d2 = dx * dx + (env.offset[k] - (q * q) as i64);
                dist_row[x] = ((d2 as f64).sqrt() * scale) as f32;
                feat_row[x] = nearest_row(q) * w as u32 + q as u32;
            }
        },
    );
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

    fn grid() -> impl Strategy<Value = (usize, usize, Vec<bool>)> {
        (1..70_usize, 1..40_usize, 0.0..1.0_f64, any::<u64>()).prop_map(|(w, h, density, seed)| {
            // Density from all-free through sparse to all-occupied.
            let density = if density < 0.1 { 0.0 } else if density > 0.95 { 1.0 } else { density * density };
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
            let t = transform(Sites { width: w, height: h, words_per_row: wpr, bits: &bits }, 1.0);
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
        let cells: Vec<bool> = (0..w * h).map(|i| (i * 7919) % 101 == 0 || (i % w > 100 && i % w < 110 && i / w > 50)).collect();
        let (wpr, bits) = bits_from(w, h, &cells);
        let sites = Sites { width: w, height: h, words_per_row: wpr, bits: &bits };
        let run = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| transform(sites, 0.2));
        let (a, b) = (run(1), run(2));
        assert_eq!(a.feature, b.feature);
        assert!(a.distance.iter().zip(&b.distance).all(|(x, y)| x.to_bits() == y.to_bits()));
    }

    #[test]
    fn degenerate_shapes() {
        for (w, h) in [(0, 0), (0, 5), (5, 0)] {
            let t = transform(Sites { width: w, height: h, words_per_row: w.div_ceil(64), bits: &[] }, 1.0);
            assert!(t.feature.is_empty());
        }
        let (wpr, bits) = bits_from(1, 7, &[false, false, true, false, false, false, false]);
        let t = transform(Sites { width: 1, height: 7, words_per_row: wpr, bits: &bits }, 1.0);
        assert_eq!(t.distance, vec![2.0, 1.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }
}
