//! The stages of an update, in order: `d_O` and the nearest obstacles, the
//! obstacle labels, the GVD, then `d_V` and `ρ_V`, each computed again only
//! where the edit can reach.

use super::region::{Changes, cell_count, differences, spans_near, with_reach};
use super::{Kept, UpdateStats};
use crate::edt::{Sites, transform_spans};
use crate::field::gvd::{mark_gvd, mark_gvd_spans};
use crate::field::{VoronoiField, rho_of_rows};
use crate::labels::{label, relabel_around};
use kinopath_grid::OccupancyGrid;

impl VoronoiField {
    /// `d_O` and the nearest obstacles, about the changed cells. Returns, per
    /// row, the first and last cell whose values changed.
    pub(super) fn update_obstacle_distance(
        &mut self,
        kept: &mut Kept,
        grid: &OccupancyGrid,
        changes: &Changes,
        stats: &mut UpdateStats,
    ) -> Vec<Option<(usize, usize)>> {
        let w = self.spec.width();
        let sites = Sites::of_grid(grid);
        for (x, &(lo, hi)) in changes.columns.iter().enumerate().filter_map(|(x, c)| c.as_ref().map(|c| (x, c))) {
            kept.obstacle_edges.refresh_rows(sites, x, lo, hi);
        }
        let (d_o, tiles) = (&self.obstacle_distance_m, &kept.obstacle_tiles);
        let spans = spans_near(&changes.boxes, d_o, tiles, None, w, self.inverse_resolution);
        stats.obstacle_cells = cell_count(&spans);
        let moved = transform_spans(
            sites,
            self.spec.resolution_m(),
            &kept.obstacle_edges,
            &spans,
            &mut self.obstacle_distance_m,
            Some(&mut self.nearest_obstacle),
            None,
        );
        kept.obstacle_tiles.refresh(&self.obstacle_distance_m, w, &spans);
        moved
    }

    /// The obstacle labels, about the changed cells where that settles them
    /// (returns the labels of obstacles joined into one), else afresh
    /// (`None`).
    pub(super) fn update_labels(
        &mut self,
        kept: &mut Kept,
        grid: &OccupancyGrid,
        changes: &Changes,
    ) -> Option<Vec<u32>> {
        let old = Sites::of_grid(&self.grid);
        let local =
            relabel_around(old, Sites::of_grid(grid), &changes.cells, &mut kept.cell_labels, &mut kept.next_label);
        if let Some((delta, joined)) = local {
            self.obstacle_count =
                self.obstacle_count.checked_add_signed(delta).expect("no more obstacles go than there were");
            Some(joined)
        } else {
            let labels = label(grid);
            labels.fill_cells(self.spec.width(), &mut kept.cell_labels);
            kept.next_label = labels.count as u32;
            self.obstacle_count = labels.count;
            None
        }
    }

    /// The GVD: about the cells whose `d_O` or nearest obstacle changed
    /// (`moved`), and on the old GVD cells nearest an obstacle that was
    /// joined to another (`joined`: a join only takes GVD cells away, where
    /// two obstacles became one), or everywhere when the obstacles were
    /// labelled afresh. Returns the GVD cells that changed.
    pub(super) fn update_gvd(
        &mut self,
        kept: &mut Kept,
        moved: &[Option<(usize, usize)>],
        joined: &[u32],
        stats: &mut UpdateStats,
    ) -> Changes {
        let (w, h) = (self.spec.width(), self.spec.height());
        let (d_o, features) = (&self.obstacle_distance_m, &self.nearest_obstacle);
        if stats.obstacles_regrouped {
            let old_gvd = self.gvd.clone();
            mark_gvd(d_o, features, &kept.cell_labels, w, None, &mut self.gvd);
            stats.gvd_cells = w * h;
            return Changes::of(differences(&old_gvd, &self.gvd, self.gvd_words_per_row), w);
        }
        let mut near: Vec<Option<(usize, usize)>> = vec![None; h];
        for (y, &(lo, hi)) in moved.iter().enumerate().filter_map(|(y, m)| m.as_ref().map(|m| (y, m))) {
            for slot in &mut near[y.saturating_sub(1)..(y + 2).min(h)] {
                let (lo, hi) = (lo.saturating_sub(1), (hi + 1).min(w - 1));
                *slot = Some(slot.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
            }
        }
        if !joined.is_empty() {
            let wpr = self.gvd_words_per_row;
            for (i, &word) in self.gvd.iter().enumerate().filter(|(_, w)| **w != 0) {
                let y = i / wpr;
                for x in kinopath_grid::set_bits(&[word]).map(|b| (i % wpr) * 64 + b) {
                    let nearest = features[y * w + x] as usize;
                    if joined.binary_search(&kept.cell_labels[nearest]).is_ok() {
                        let slot = &mut near[y];
                        *slot = Some(slot.map_or((x, x), |(a, b)| (a.min(x), b.max(x))));
                    }
                }
            }
        }
        stats.gvd_cells = near.iter().flatten().map(|(lo, hi)| hi - lo + 1).sum();
        let flipped = mark_gvd_spans(d_o, features, &kept.cell_labels, w, &near, &mut self.gvd);
        Changes::of(flipped.into_iter(), w)
    }

    /// `d_V` and `ρ_V`, about the GVD cells that changed and wherever `d_O` did.
    pub(super) fn update_voronoi_distance(
        &mut self,
        kept: &mut Kept,
        gvd_changes: &Changes,
        moved: &[Option<(usize, usize)>],
        stats: &mut UpdateStats,
    ) {
        let (w, h) = (self.spec.width(), self.spec.height());
        let gvd_sites = Sites { width: w, height: h, words_per_row: self.gvd_words_per_row, bits: &self.gvd };
        for (x, &(lo, hi)) in gvd_changes.columns.iter().enumerate().filter_map(|(x, c)| c.as_ref().map(|c| (x, c))) {
            kept.gvd_edges.refresh_rows(gvd_sites, x, lo, hi);
        }
        let mut spans = if gvd_changes.cells.is_empty() {
            vec![None; h]
        } else {
            let read = Some((&kept.obstacle_tiles, self.config.d_o_max_m));
            spans_near(&gvd_changes.boxes, &kept.gvd_distance, &kept.gvd_tiles, read, w, self.inverse_resolution)
        };
        for (y, (span, moved)) in spans.iter_mut().zip(moved).enumerate() {
            let row = &kept.gvd_distance[y * w..(y + 1) * w];
            *span = match (*span, *moved) {
                (span, None) => span,
                (None, Some((lo, hi))) => Some(with_reach(lo, hi, row, self.inverse_resolution)),
                (Some(s), Some((lo, hi))) => Some(with_reach(s.lo.min(lo), s.hi.max(hi), row, self.inverse_resolution)),
            };
        }
        stats.field_cells = cell_count(&spans);
        let rho_row = rho_of_rows(&self.obstacle_distance_m, w, &self.config);
        transform_spans(
            gvd_sites,
            self.spec.resolution_m(),
            &kept.gvd_edges,
            &spans,
            &mut kept.gvd_distance,
            None,
            Some((&mut self.field, &rho_row)),
        );
        kept.gvd_tiles.refresh(&kept.gvd_distance, w, &spans);
    }
}
