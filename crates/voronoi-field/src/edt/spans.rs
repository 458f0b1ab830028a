//! The transform of chosen cells only: spans of rows, each row's envelope
//! over a window of columns checked to be wide enough, for updating a
//! transform after its sites changed.

use super::{BAND, Buffers, Derive, Edges, Sites, Window, column_pass, row_pass, shares, with_buffers};
use rayon::prelude::*;

/// The cells of one row that [`transform_spans`] computes, columns
/// `lo..=hi`, and `reach`: how far, in cells, their nearest sites are
/// thought to be. The envelope is built over `lo − reach ..= hi + reach`,
/// and, should a cell's nearest site in it lie farther than that, built
/// again as far out as that site: `reach` is a guess, and any guess gives
/// the same result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Span {
    pub lo: usize,
    pub hi: usize,
    pub reach: usize,
}

/// [`transform_rows`](super::transform_rows) of only the cells `spans` names, row by row (`None`
/// for a row with none), into `distance`, `feature` and `derived`, each
/// `width × height`; the other cells keep their values. Each cell comes out
/// as the whole transform computes it: a cell's nearest site is the leftmost
/// of the lowest parabolas the envelope keeps, whichever other parabolas it
/// holds, and a parabola is kept or left out by its own column and the two
/// beside it, all of which a window read. A window is wide enough when it
/// holds every column within the cells' distance found in it, which is no
/// less than their true distance. Returns, per row, the first and last
/// column whose distance or feature changed.
pub(crate) fn transform_spans(
    sites: Sites<'_>,
    scale: f64,
    edges: &Edges,
    spans: &[Option<Span>],
    distance: &mut [f32],
    feature: Option<&mut [u32]>,
    derived: Option<Derive<'_>>,
) -> Vec<Option<(usize, usize)>> {
    let (w, h) = (sites.width, sites.height);
    let mut changed = vec![None; h];
    if w == 0 || h == 0 {
        return changed;
    }
    let chunk = BAND * w;
    let bands = h.div_ceil(BAND);
    let (derived, derive) = match derived {
        Some((out, derive)) => (Some(out), Some(derive)),
        None => (None, None),
    };
    let with_feature = feature.is_some();
    let work: Vec<_> = distance
        .chunks_mut(chunk)
        .zip(shares(feature, chunk, bands))
        .zip(shares(derived, chunk, bands))
        .enumerate()
        .filter(|(b, _)| spans[b * BAND..((b + 1) * BAND).min(h)].iter().any(Option::is_some))
        .collect();
    let found: Vec<Vec<(usize, usize, usize)>> = work
        .into_par_iter()
        .map(|(b, ((dist, mut feat), mut out))| {
            with_buffers(w, |buffers| {
                let Buffers { scratch: s, new_distance: new_dist, new_feature: new_feat, .. } = buffers;
                let y0 = b * BAND;
                let band = &spans[y0..(y0 + BAND).min(h)];
                let (mut a, mut z) = (usize::MAX, 0);
                for span in band.iter().flatten() {
                    a = a.min(span.lo.saturating_sub(span.reach));
                    z = z.max(span.hi.saturating_add(span.reach).min(w - 1));
                }
                let mut todo: Vec<usize> = (0..band.len()).filter(|&r| band[r].is_some()).collect();
                let mut changed = Vec::new();
                let mut widened = false;
                while !todo.is_empty() {
                    let first = a.saturating_sub(1);
                    column_pass(sites, b, edges, (first, (z + 1).min(w - 1)), s);
                    let (mut wide_a, mut wide_z) = (a, z);
                    let mut again = Vec::new();
                    for &r in &todo {
                        let Some(Span { lo, hi, .. }) = band[r] else { continue };
                        let n = hi - lo + 1;
                        new_dist.resize(n, 0.0);
                        new_feat.resize(if with_feature { n } else { 0 }, 0);
                        let win = Window { first, from: a, to: z, lo, hi };
                        let f = if with_feature { Some(&mut new_feat[..n]) } else { None };
                        let reach = row_pass(s, r, win, y0 + r, w, scale, &mut new_dist[..n], f);
                        let (left, right) = reach.unwrap_or((i64::MIN, i64::MAX));
                        let fits = (a == 0 || left >= a as i64) && (z == w - 1 || right <= z as i64);
                        if !fits {
                            // The cells' distances in this window bound their true ones.
                            debug_assert!(!widened, "a window as wide as its cells' distances is wide enough");
                            again.push(r);
                            wide_a = wide_a.min(left.clamp(0, w as i64 - 1) as usize);
                            wide_z = wide_z.max(right.clamp(0, w as i64 - 1) as usize);
                            continue;
                        }
                        let cells = r * w + lo..=r * w + hi;
                        let differs = |i: usize| {
                            dist[r * w + lo + i].to_bits() != new_dist[i].to_bits()
                                || feat.as_deref().is_some_and(|f| f[r * w + lo + i] != new_feat[i])
                        };
                        if let (Some(i), Some(j)) = ((0..n).find(|&i| differs(i)), (0..n).rev().find(|&i| differs(i))) {
                            changed.push((y0 + r, lo + i, lo + j));
                        }
                        dist[cells.clone()].copy_from_slice(&new_dist[..n]);
                        if let Some(f) = feat.as_deref_mut() {
                            f[cells.clone()].copy_from_slice(&new_feat[..n]);
                        }
                        if let (Some(out), Some(derive)) = (out.as_deref_mut(), derive) {
                            derive(y0 + r, lo, &new_dist[..n], &mut out[cells]);
                        }
                    }
                    (todo, a, z, widened) = (again, wide_a, wide_z, true);
                }
                changed
            })
        })
        .collect();
    for (y, lo, hi) in found.into_iter().flatten() {
        changed[y] = Some((lo, hi));
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::super::tests::{bits_from, grid};
    use super::super::{NONE, transform};
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Any spans, with any guess of their reach (0 included, so that
        /// windows are widened): the cells named come out as the whole
        /// transform computes them, the others keep their values, and the
        /// changes reported are those that happened.
        #[test]
        fn spans_equal_the_whole_transform(
            (w, h, cells) in grid(),
            rows in proptest::collection::vec(any::<bool>(), 150),
            (a, b, reach) in (0.0..1.0_f64, 0.0..1.0_f64, prop_oneof![Just(0_usize), 0..80_usize]),
        ) {
            let (wpr, bits) = bits_from(w, h, &cells);
            let sites = Sites { width: w, height: h, words_per_row: wpr, bits: &bits };
            let whole = transform(sites, 0.5, true);
            // One span on chosen rows, so that a band's window is the span's
            // own and a short reach leaves it too narrow.
            let (a, b) = ((a * w as f64) as usize, (b * w as f64) as usize);
            let span = Span { lo: a.min(b), hi: a.max(b), reach };
            let spans: Vec<Option<Span>> = (0..h).map(|y| rows[y % rows.len()].then_some(span)).collect();
            // Stale values in the cells to compute: distances of 7 and no feature.
            let (mut distance, mut feature) = (whole.distance.clone(), whole.feature.clone());
            for (y, span) in spans.iter().enumerate() {
                if let Some(s) = span {
                    distance[y * w + s.lo..=y * w + s.hi].fill(7.0);
                    feature[y * w + s.lo..=y * w + s.hi].fill(NONE);
                }
            }
            let before = (distance.clone(), feature.clone());
            let changed = transform_spans(sites, 0.5, &Edges::of(sites), &spans, &mut distance, Some(&mut feature), None);
            prop_assert!(distance.iter().zip(&whole.distance).all(|(a, b)| a.to_bits() == b.to_bits()));
            prop_assert_eq!(&feature, &whole.feature);
            for (y, &reported) in changed.iter().enumerate() {
                let differs = |x: usize| {
                    let i = y * w + x;
                    before.0[i].to_bits() != distance[i].to_bits() || before.1[i] != feature[i]
                };
                let first = (0..w).find(|&x| differs(x));
                let last = (0..w).rev().find(|&x| differs(x));
                prop_assert_eq!(reported, first.zip(last), "row {}", y);
            }
        }
    }
}
