//! The clearance gauge: lower bounds on the body's distance to obstacles
//! along a path, from the distance map, exact where they matter.

use crate::problem::PathMetrics;
use kinopath_vehicle_model::{DiscCover, Footprint, Point2, Pose2, Real};
use kinopath_voronoi_field::VoronoiField;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Length, largest curvature and least clearance of poses with curvatures
/// (the clearance measured unless `least` already gives it).
pub(crate) fn metrics(path: &[(Pose2, Real)], gauge: &ClearanceGauge<'_>, least: Option<Real>) -> PathMetrics {
    let length_m = path.windows(2).map(|w| w[0].0.distance_to(&w[1].0)).sum();
    let max_curvature = path.iter().fold(0.0, |m: Real, (_, k)| m.max(k.abs()));
    PathMetrics { length_m, max_curvature, min_clearance_m: least.unwrap_or_else(|| gauge.least(path)) }
}

/// Clearance of the footprint: the distance from its outline to the nearest
/// occupied cell centre, from the distance map sampled along the outline every
/// half cell, with a cheap lower bound from the disc cover to skip poses far
/// from everything.
///
/// Two facts make it cheap without changing its value. The interpolated
/// distance map changes by at most √2 per metre (bilinear between cell
/// centres whose distances differ by at most a cell), so along the outline a
/// point at distance `d` vouches for its neighbours within `(d − best)/√2`,
/// which are then not looked up. And no point of the body moves farther than
/// [`Footprint::displacement_bound_m`] between two poses, so the lower bound
/// of one pose, less that, bounds the next ones: along a path, only poses
/// where the carried bound runs out are looked at.
pub(crate) struct ClearanceGauge<'a> {
    pub(crate) field: &'a VoronoiField,
    pub(crate) footprint: Footprint,
    pub(crate) cover: DiscCover,
    /// Outline points in the vehicle frame, at most half a cell apart.
    pub(crate) outline: Vec<Point2>,
    /// Their spacing, m.
    pub(crate) step: Real,
}

/// The lower bound on the clearance carried along a path
/// ([`ClearanceGauge`]): taken afresh at a pose only where what is carried
/// no longer reaches what is asked, and less the most any body point can
/// have moved since.
#[derive(Clone, Copy)]
pub(crate) struct CarriedBound {
    pub(crate) room: Real,
    pub(crate) previous: Option<Pose2>,
}

impl CarriedBound {
    /// Nothing carried.
    const NONE: Self = Self { room: Real::NEG_INFINITY, previous: None };

    /// Carries the bound on to `pose`, a finite pose.
    pub(crate) fn move_to(&mut self, gauge: &ClearanceGauge<'_>, pose: Pose2) {
        if let Some(p) = self.previous {
            self.room -= gauge.footprint.displacement_bound_m(&p, &pose);
        }
        self.previous = Some(pose);
    }

    /// Whether the clearance at `pose`, the pose last moved to, may be below
    /// `need`: `None` where the bound carried there, or else the bound taken
    /// afresh, reaches it; else the pose's transform (one sine and cosine for
    /// the disc centres and the outline).
    pub(crate) fn may_be_below(
        &mut self,
        gauge: &ClearanceGauge<'_>,
        pose: &Pose2,
        need: Real,
    ) -> Option<impl Fn(Point2) -> Point2 + use<>> {
        if self.room >= need {
            return None;
        }
        let to_world = pose.point_transform();
        self.room = gauge.bound(to_world);
        (self.room < need).then_some(to_world)
    }
}

/// A pose's index with its lower bound, ordered by the bound.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounded(Real, usize);

impl PartialEq for Bounded {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Bounded {}

impl PartialOrd for Bounded {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Bounded {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// Paths of at least this many poses are measured in two halves at once.
pub(crate) const LEAST_SPLIT_POSES: usize = 1024;

/// The bilinear distance map's largest slope, with a little room for the
/// rounding of its `f32` values.
pub(crate) const MAP_SLOPE: Real = std::f64::consts::SQRT_2 * (1.0 + 1e-3);

impl<'a> ClearanceGauge<'a> {
    pub(crate) fn new(footprint: &Footprint, field: &'a VoronoiField) -> Self {
        let res = field.spec().resolution_m();
        let corners = footprint.corners_in_vehicle();
        let perimeter: Real = (0..4).map(|i| (corners[(i + 1) % 4] - corners[i]).norm()).sum();
        let count = (perimeter / (0.5 * res)).ceil().max(4.0) as usize;
        let step = perimeter / count as Real;
        let outline = (0..count)
            .map(|k| {
                let mut s = k as Real * step;
                let mut i = 0;
                while i < 3 && s > (corners[i + 1] - corners[i]).norm() {
                    s -= (corners[i + 1] - corners[i]).norm();
                    i += 1;
                }
                let (a, b) = (corners[i], corners[(i + 1) % 4]);
                a + (b - a) * (s / (b - a).norm())
            })
            .collect();
        // Twice as many discs as the default cover: smaller discs, a tighter bound.
        let discs = 2 * (footprint.length_m() / footprint.width_m()).ceil() as usize;
        Self { field, footprint: *footprint, cover: footprint.disc_cover(discs), outline, step }
    }

    /// A lower bound on the clearance at `pose`, from the disc cover
    /// ([`VoronoiField::cover_bound_m`]). It bounds the true distance of every
    /// body point to the nearest occupied cell centre and to the grid's edge
    /// (less the interpolation's error), which falls by at most
    /// [`Footprint::displacement_bound_m`] from one pose to the next: so the
    /// bound less the displacement since bounds the later poses too.
    pub(crate) fn lower_bound(&self, pose: &Pose2) -> Real {
        self.bound(pose.point_transform())
    }

    /// [`Self::lower_bound`] with the pose's transform given.
    pub(crate) fn bound(&self, to_world: impl Fn(Point2) -> Point2) -> Real {
        self.field.cover_bound_m(self.cover.centres_in_vehicle.iter().map(|&c| to_world(c)), self.cover.radius_m)
    }

    /// For each pose in turn with its cap, the clearance if below the cap,
    /// else some value of at least the cap; with `first` set, only whether it
    /// is below (some value under the cap, not the least). A lower bound is
    /// carried from pose to pose less their displacement, and a pose is
    /// looked at only where it runs out; a cap of 0 or less is not looked at.
    pub(crate) fn below_along(&self, poses: impl IntoIterator<Item = (Pose2, Real)>, first: bool) -> Vec<Real> {
        let mut carried = CarriedBound::NONE;
        poses
            .into_iter()
            .map(|(pose, cap)| {
                if !pose.is_finite() {
                    carried = CarriedBound::NONE;
                    return if cap <= 0.0 { cap } else { Real::NEG_INFINITY };
                }
                carried.move_to(self, pose);
                if cap <= 0.0 {
                    return cap;
                }
                match carried.may_be_below(self, &pose, cap) {
                    Some(to_world) => self.outline_min(to_world, cap, first),
                    None => cap,
                }
            })
            .collect()
    }

    /// The least clearance over `poses` if below `cap`, else `cap`: as
    /// [`Self::below_along`], but each pose only needs to beat the least
    /// found so far, so the carried bound and the outline's points vouch
    /// for more. A cap of 0 or less is not looked at.
    pub(crate) fn least_below(&self, poses: &[Pose2], cap: Real) -> Real {
        if cap <= 0.0 {
            return cap;
        }
        let mut best = cap;
        let mut carried = CarriedBound::NONE;
        for &pose in poses {
            if !pose.is_finite() {
                return Real::NEG_INFINITY;
            }
            carried.move_to(self, pose);
            if let Some(to_world) = carried.may_be_below(self, &pose, best) {
                best = self.outline_min(to_world, best, false);
            }
        }
        best
    }

    /// The least outline distance under `cap` (or `cap`), the bound already
    /// found below it; giving up at the first point under `cap` when `first`.
    /// A point at distance `d` vouches for the points within `(d − best)/√2`
    /// of it along the outline, either way, so only the others are looked up
    /// — when the whole outline is on the grid, as the map's slope bound
    /// needs. Each stretch not yet vouched for is looked up at its middle and
    /// what that leaves of it either side is taken in turn, so each look-up
    /// vouches for both its sides (a scan in order would use only the side
    /// ahead): about half the look-ups where the outline runs close to an
    /// obstacle, as along a bay's sides.
    pub(crate) fn outline_min(&self, to_world: impl Fn(Point2) -> Point2, cap: Real, first: bool) -> Real {
        let spec = self.field.spec();
        // On the grid as the map reads it: the corners' cells exist.
        let on_grid = self.footprint.corners_in_vehicle().iter().all(|&c| spec.cell_of(to_world(c)).is_some());
        let res = spec.resolution_m();
        // Outline indices vouched for per metre of distance above the best.
        let per_metre = if on_grid && res > 0.0 { 1.0 / (MAP_SLOPE * self.step) } else { 0.0 };
        let n = self.outline.len();
        let mut best = cap;
        // Stretches `lo..hi` still to vouch for; the left part of a split is
        // taken first, so the stack holds at most one stretch per halving.
        let mut open: Vec<(usize, usize)> = Vec::with_capacity(2 * (usize::BITS - n.leading_zeros()) as usize + 2);
        if n > 0 {
            open.push((0, n));
        }
        while let Some((lo, hi)) = open.pop() {
            let k = lo + (hi - lo) / 2;
            let d = self.field.obstacle_distance_at_point(to_world(self.outline[k])).value;
            if d < best {
                best = d;
                if first {
                    break;
                }
            }
            // `d − best` is never negative here. An infinite distance (a map
            // without obstacles) vouches for every point on the grid, and off
            // it for none.
            let reach = if d.is_finite() {
                ((d - best) * per_metre).min(n as Real) as usize
            } else if per_metre > 0.0 {
                n
            } else {
                0
            };
            if k + 1 + reach < hi {
                open.push((k + 1 + reach, hi));
            }
            if lo + reach < k {
                open.push((lo, k - reach));
            }
        }
        best
    }

    /// The least clearance over `path`: poses in order of their lower
    /// bounds, until no bound can beat the best found; a long path in two
    /// halves, side by side on the pool's threads (the least of the two is
    /// the same number whichever finds it).
    pub(crate) fn least(&self, path: &[(Pose2, Real)]) -> Real {
        if path.len() >= LEAST_SPLIT_POSES {
            let (a, b) = path.split_at(path.len() / 2);
            let (a, b) = rayon::join(|| self.least_of(a), || self.least_of(b));
            return a.min(b);
        }
        self.least_of(path)
    }

    /// [`Self::least`] on one thread.
    pub(crate) fn least_of(&self, path: &[(Pose2, Real)]) -> Real {
        // A heap, built in linear time: only the poses whose bounds come
        // under the best are taken from it, mostly a few.
        let mut bounds: BinaryHeap<Reverse<Bounded>> =
            path.iter().enumerate().map(|(i, (pose, _))| Reverse(Bounded(self.lower_bound(pose), i))).collect();
        let mut best = Real::INFINITY;
        while let Some(Reverse(Bounded(bound, i))) = bounds.pop() {
            if bound >= best {
                break;
            }
            // Its bound is already below the best: straight to the outline.
            let pose = &path[i].0;
            best = best.min(self.outline_min(pose.point_transform(), best, false));
        }
        best
    }
}
