//! Marking the generalized Voronoi diagram: a free cell is on it when a
//! 4-neighbour's nearest obstacle is another obstacle and the neighbour is
//! no farther from it, for the whole grid or for chosen runs of rows.

use crate::edt::NONE;
use rayon::prelude::*;

/// Rows of the GVD marked per parallel task.
const GVD_BAND: usize = 32;

/// The label of each cell's nearest obstacle, from the cells' features and the
/// occupied cells' labels: one load per cell and no branch (a feature that
/// changes every few cells would mispredict one), the grid having obstacles,
/// so that every feature is a cell.
fn nearest_labels(features: &[u32], cell_labels: &[u32], out: &mut [u32]) {
    for (out, &f) in out.iter_mut().zip(features) {
        *out = cell_labels.get(f as usize).copied().unwrap_or(NONE);
    }
}

/// Eight 0/1 bytes to eight bits at once: multiplied by this, byte i's bit
/// lands at bit 56 + i, and every other partial product below 56 (at distinct
/// bits, so without carries) or past 63.
const GATHER: u64 = 0x0102_0408_1020_4080;

/// Whether each cell of a run of a row is on the GVD (1) or not (0), into
/// `flags` (as long as the run), given each cell's nearest-obstacle label
/// and distance on the run and on the rows below and above. The run's end
/// cells are taken for the row's: a caller marking cells inside a row reads
/// one more on either side.
#[allow(clippy::needless_bitwise_bool, reason = "eager `&` keeps the loop free of branches, so it vectorises")]
fn gvd_flags(here: (&[u32], &[f32]), below: (&[u32], &[f32]), above: (&[u32], &[f32]), flags: &mut [u8]) {
    let (labels, d) = here;
    let w = labels.len();
    // Non-short-circuit `&` and `|` over slices of one length: no branches and
    // no bounds checks, so the loop vectorises.
    let on = |mine: u32, d_mine: f32, neighbours: [(u32, f32); 4]| {
        let differs = |(l, d): (u32, f32)| (l != mine) & (l != NONE) & (d <= d_mine);
        // Occupied cells, and only they, are at distance 0.
        u8::from(
            (differs(neighbours[0]) | differs(neighbours[1]) | differs(neighbours[2]) | differs(neighbours[3]))
                & (d_mine > 0.0),
        )
    };
    // At the row's ends a cell stands in for its missing neighbour: it never differs from itself.
    let at = |x: usize| (labels[x], d[x]);
    let end = |x: usize, left: usize, right: usize| {
        on(labels[x], d[x], [at(left), at(right), (below.0[x], below.1[x]), (above.0[x], above.1[x])])
    };
    flags[0] = end(0, 0, 1.min(w - 1));
    if w >= 2 {
        flags[w - 1] = end(w - 1, w - 2, w - 1);
    }
    if w >= 3 {
        let n = w - 2;
        let (lm, ll, lr, lb, la) = (&labels[1..=n], &labels[..n], &labels[2..], &below.0[1..=n], &above.0[1..=n]);
        let (dm, dl, dr, db, da) = (&d[1..=n], &d[..n], &d[2..], &below.1[1..=n], &above.1[1..=n]);
        for (i, flag) in flags[1..=n].iter_mut().enumerate() {
            *flag = on(lm[i], dm[i], [(ll[i], dl[i]), (lr[i], dr[i]), (lb[i], db[i]), (la[i], da[i])]);
        }
    }
}

/// Packs 0/1 flags into bits, 64 to a word.
fn pack_flags(flags: &[u8], out: &mut [u64]) {
    debug_assert_eq!(flags.len(), 64 * out.len(), "a flag for every bit of the words");
    for (word, chunk) in out.iter_mut().zip(flags.chunks_exact(64)) {
        *word =
            chunk.as_chunks::<8>().0.iter().enumerate().fold(0u64, |bits, (j, &eight)| {
                bits | (u64::from_le_bytes(eight).wrapping_mul(GATHER) >> 56) << (8 * j)
            });
    }
}

/// Marks the GVD cells of the rows `rows` marks (all when `None`) into
/// `gvd`, from each cell's distance and feature and each occupied cell's
/// obstacle label, a band of rows per parallel task. Rows not marked keep
/// their bits.
pub(crate) fn mark_gvd(
    d_o: &[f32],
    features: &[u32],
    cell_labels: &[u32],
    w: usize,
    rows: Option<&[bool]>,
    gvd: &mut [u64],
) {
    if w == 0 {
        return;
    }
    let h = d_o.len() / w;
    let words_per_row = w.div_ceil(64);
    let wanted = |y: usize| rows.is_none_or(|r| r[y]);
    let label_row = |y: usize, out: &mut [u32]| nearest_labels(&features[y * w..(y + 1) * w], cell_labels, out);
    let d_row = |y: usize| &d_o[y * w..(y + 1) * w];
    gvd.par_chunks_mut(words_per_row * GVD_BAND)
        .enumerate()
        .filter(|(b, _)| (b * GVD_BAND..((b + 1) * GVD_BAND).min(h)).any(wanted))
        .for_each_init(
            || (vec![0; w], vec![0; w], vec![0; w], vec![0; 64 * words_per_row]),
            |(below, here, above, flags), (b, out)| {
                // A rolling window of three rows of nearest-obstacle labels.
                let y0 = b * GVD_BAND;
                if y0 > 0 {
                    label_row(y0 - 1, below);
                }
                label_row(y0, here);
                for (r, out_row) in out.chunks_mut(words_per_row).enumerate() {
                    let y = y0 + r;
                    if y + 1 < h {
                        label_row(y + 1, above);
                    }
                    if wanted(y) {
                        // A missing row is stood in for by the row itself, which never differs.
                        let row_below = if y > 0 { (&below[..], d_row(y - 1)) } else { (&here[..], d_row(y)) };
                        let row_above = if y + 1 < h { (&above[..], d_row(y + 1)) } else { (&here[..], d_row(y)) };
                        gvd_flags((here, d_row(y)), row_below, row_above, &mut flags[..w]);
                        pack_flags(flags, out_row);
                    }
                    std::mem::swap(below, here);
                    std::mem::swap(here, above);
                }
            },
        );
}

/// Marks again the GVD words of each row `y` that hold columns
/// `spans[y]` (none where `None`), as [`mark_gvd`] would mark them. Returns
/// each rewritten word that changed: its row, its index in the row, and the
/// bits that flipped.
pub(crate) fn mark_gvd_spans(
    d_o: &[f32],
    features: &[u32],
    cell_labels: &[u32],
    w: usize,
    spans: &[Option<(usize, usize)>],
    gvd: &mut [u64],
) -> Vec<(usize, usize, u64)> {
    let h = spans.len();
    let words_per_row = w.div_ceil(64);
    let flipped: Vec<Vec<(usize, usize, u64)>> = gvd
        .par_chunks_mut(words_per_row)
        .zip(spans.par_iter())
        .enumerate()
        .filter_map(|(y, (row, span))| span.map(|span| (y, row, span)))
        .map_init(
            || ([Vec::new(), Vec::new(), Vec::new()], Vec::new(), Vec::new(), Vec::new()),
            |(labels, flags, aligned, words), (y, row, (lo, hi))| {
                let (first_word, last_word) = (lo / 64, hi / 64);
                let (c0, c1) = (first_word * 64, (64 * last_word + 63).min(w - 1));
                // One more column either side, so that the run's own ends are
                // read with their true neighbours; a missing row is stood in
                // for by the row itself, which never differs.
                let (s0, s1) = (c0.saturating_sub(1), (c1 + 1).min(w - 1));
                let rows = [y.saturating_sub(1), y, (y + 1).min(h - 1)];
                for (out, &r) in labels.iter_mut().zip(&rows) {
                    out.resize(s1 - s0 + 1, 0);
                    nearest_labels(&features[r * w + s0..=r * w + s1], cell_labels, out);
                }
                let d = |r: usize| &d_o[r * w + s0..=r * w + s1];
                flags.clear();
                flags.resize(s1 - s0 + 1, 0);
                gvd_flags((&labels[1], d(rows[1])), (&labels[0], d(rows[0])), (&labels[2], d(rows[2])), flags);
                // Aligned to the first word, zero past the row's end.
                aligned.clear();
                aligned.extend_from_slice(&flags[c0 - s0..=c1 - s0]);
                aligned.resize(64 * (last_word - first_word + 1), 0);
                words.resize(last_word - first_word + 1, 0);
                pack_flags(aligned, words);
                let mut flipped = Vec::new();
                for (i, (old, &new)) in row[first_word..=last_word].iter_mut().zip(words.iter()).enumerate() {
                    if *old != new {
                        flipped.push((y, first_word + i, *old ^ new));
                        *old = new;
                    }
                }
                flipped
            },
        )
        .collect();
    flipped.into_iter().flatten().collect()
}
