//! Where an edit can reach: the changed cells gathered into boxes, the
//! tiles of the least and largest distance, and per row the span of
//! cells to compute again.

use crate::edt::Span;
use crate::labels::find;
use crate::rect::Rect;
use rayon::prelude::*;

/// The most boxes the changed cells are gathered in; more are merged into one.
const MAX_BOXES: usize = 16;

/// Side of the tiles by which changed cells are gathered into boxes.
const TILE: usize = 32;

/// The cells where two bit grids of one layout differ.
pub(super) struct Changes {
    /// Per column, the lowest and highest changed row.
    pub(super) columns: Vec<Option<(usize, usize)>>,
    /// Every changed cell, `(x, y)`.
    pub(super) cells: Vec<(usize, usize)>,
    /// Boxes holding every changed cell: those of the groups of touching
    /// tiles with changes, or one box about all.
    pub(super) boxes: Vec<Rect>,
}

impl Changes {
    /// From the words that differ: `(row, word in the row, bits that differ)`.
    pub(super) fn of(words: impl Iterator<Item = (usize, usize, u64)>, w: usize) -> Self {
        let mut columns = vec![None; w];
        let mut cells = Vec::new();
        for (y, word, mut diff) in words {
            while diff != 0 {
                let x = word * 64 + diff.trailing_zeros() as usize;
                diff &= diff - 1;
                cells.push((x, y));
                let span: &mut Option<(usize, usize)> = &mut columns[x];
                *span = Some(span.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))));
            }
        }
        let boxes = Self::boxes(&cells);
        Changes { columns, cells, boxes }
    }

    /// Boxes about the changed cells of each 8-connected group of tiles.
    fn boxes(cells: &[(usize, usize)]) -> Vec<Rect> {
        let mut tiles: Vec<((usize, usize), Rect)> =
            cells.iter().map(|&(x, y)| ((y / TILE, x / TILE), Rect::cell(x, y))).collect();
        tiles.sort_unstable_by_key(|t| t.0);
        tiles.dedup_by(|b, a| {
            let same = a.0 == b.0;
            if same {
                a.1 = a.1.union(b.1);
            }
            same
        });
        // Groups by a union–find over tiles that touch, found in the sorted list.
        let mut parent: Vec<u32> = (0..tiles.len() as u32).collect();
        for (i, &((ty, tx), _)) in tiles.iter().enumerate() {
            for (ny, nx) in [(ty, tx + 1), (ty + 1, tx.wrapping_sub(1)), (ty + 1, tx), (ty + 1, tx + 1)] {
                if let Ok(j) = tiles.binary_search_by_key(&(ny, nx), |t| t.0) {
                    let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let mut boxes: Vec<Option<Rect>> = vec![None; tiles.len()];
        for (i, &(_, tile)) in tiles.iter().enumerate() {
            let r = find(&mut parent, i as u32) as usize;
            boxes[r] = Some(boxes[r].map_or(tile, |b| b.union(tile)));
        }
        let boxes: Vec<Rect> = boxes.into_iter().flatten().collect();
        if boxes.len() > MAX_BOXES {
            vec![boxes.iter().copied().reduce(Rect::union).expect("more than one box")]
        } else {
            boxes
        }
    }
}

/// The words where two bit grids of one layout differ: `(row, word, bits)`.
pub(super) fn differences<'a>(
    old: &'a [u64],
    new: &'a [u64],
    words_per_row: usize,
) -> impl Iterator<Item = (usize, usize, u64)> + 'a {
    old.iter()
        .zip(new)
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(move |(i, (a, b))| (i / words_per_row, i % words_per_row, a ^ b))
}

/// A distance of the field (m, `f32`) in cells, rounded up past any error of
/// its rounding to `f32` (a few parts in 10⁷).
fn cells_at_least(distance_m: f32, inverse_resolution: f64) -> f64 {
    f64::from(distance_m) * inverse_resolution * (1.0 + 1e-5) + 1e-3
}

/// The span `lo..=hi` of a row with its reach: the larger old distance of
/// its end cells, in whole cells, and one more (the whole row where one is
/// infinite). Were only sites added, that is as far as the nearest sites of
/// its cells lie: a cell's distance is 1-Lipschitz, so `x − D(x)` and
/// `x + D(x)` grow with `x`, and the end cells reach farthest.
pub(super) fn with_reach(lo: usize, hi: usize, row: &[f32], inverse_resolution: f64) -> Span {
    let far = row[lo].max(row[hi]);
    let reach = cells_at_least(far, inverse_resolution).ceil();
    let reach = if reach < row.len() as f64 { reach as usize + 1 } else { row.len() };
    Span { lo, hi, reach }
}

/// The least and largest of a per-cell distance over each tile of
/// `TILE × TILE` cells, so that the cells within their distance of a box are
/// found by tiles, without reading the cells.
#[derive(Clone, Debug)]
pub(super) struct Tiles {
    across: usize,
    least: Vec<f32>,
    most: Vec<f32>,
}

impl Tiles {
    pub(super) fn of(values: &[f32], w: usize) -> Self {
        let across = w.div_ceil(TILE);
        let (least, most): (Vec<f32>, Vec<f32>) = values
            .par_chunks(TILE * w)
            .flat_map_iter(|band| {
                let mut range = vec![(f32::INFINITY, 0f32); across];
                for row in band.chunks(w) {
                    for (r, tile) in range.iter_mut().zip(row.chunks(TILE)) {
                        *r = tile.iter().fold(*r, |(lo, hi), &v| (lo.min(v), hi.max(v)));
                    }
                }
                range
            })
            .unzip();
        Tiles { across, least, most }
    }

    /// The rectangle of tile `t` in a grid `w × h`.
    fn rect(&self, t: usize, w: usize, h: usize) -> Rect {
        let (tx, ty) = (t % self.across, t / self.across);
        Rect { x0: tx * TILE, y0: ty * TILE, x1: ((tx + 1) * TILE).min(w) - 1, y1: ((ty + 1) * TILE).min(h) - 1 }
    }

    /// Brings the tiles that `spans` touch up to date with `values`.
    pub(super) fn refresh(&mut self, values: &[f32], w: usize, spans: &[Option<Span>]) {
        let h = spans.len();
        let across = self.across;
        let mut touched: Vec<usize> = spans
            .iter()
            .enumerate()
            .filter_map(|(y, s)| s.map(|s| (y / TILE * across + s.lo / TILE)..=(y / TILE * across + s.hi / TILE)))
            .flatten()
            .collect();
        touched.sort_unstable();
        touched.dedup();
        for t in touched {
            let r = self.rect(t, w, h);
            (self.least[t], self.most[t]) = (r.y0..=r.y1)
                .flat_map(|y| &values[y * w + r.x0..=y * w + r.x1])
                .fold((f32::INFINITY, 0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        }
    }
}

/// Per row, the cells that may be no farther from some box than from their
/// old nearest site: every cell whose nearest site can change when sites in
/// the boxes change lies among them. They are found by tiles: a tile is
/// passed over when it is farther from every box than the largest old
/// distance in it (`old`, m, its tiles `tiles`), or, when `read` is given
/// (`d_O`'s tiles and `d_O^max`), when none of its cells is one whose `d_V`
/// the field reads (free, `d_O ≤ d_O^max`). A row's span runs from its
/// first tile kept to its last.
pub(super) fn spans_near(
    boxes: &[Rect],
    old: &[f32],
    tiles: &Tiles,
    read: Option<(&Tiles, f64)>,
    w: usize,
    inverse_resolution: f64,
) -> Vec<Option<Span>> {
    let h = old.len() / w;
    let across = tiles.across;
    let kept: Vec<bool> = (0..tiles.most.len())
        .map(|t| {
            let gap = boxes.iter().fold(f64::INFINITY, |m, b| m.min(b.gap(tiles.rect(t, w, h))));
            let reads = read.is_none_or(|(d_o, d_o_max_m)| d_o.most[t] > 0.0 && f64::from(d_o.least[t]) <= d_o_max_m);
            reads && gap <= cells_at_least(tiles.most[t], inverse_resolution)
        })
        .collect();
    let tile_rows: Vec<Option<(usize, usize)>> = kept
        .chunks(across)
        .map(|row| {
            let first = row.iter().position(|&k| k)?;
            let last = row.iter().rposition(|&k| k)?;
            Some((first * TILE, ((last + 1) * TILE).min(w) - 1))
        })
        .collect();
    old.chunks(w)
        .enumerate()
        .map(|(y, row)| tile_rows[y / TILE].map(|(lo, hi)| with_reach(lo, hi, row, inverse_resolution)))
        .collect()
}

/// The cells of some spans.
pub(super) fn cell_count(spans: &[Option<Span>]) -> usize {
    spans.iter().flatten().map(|s| s.hi - s.lo + 1).sum()
}
