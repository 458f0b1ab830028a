//! Candidate words in radii: up to five signed arc lengths, their
//! timeflip, reflection and reversal, and their cleaning into segments.

use super::path::{Gear, Path, Segment, Steer};
use kinopath_vehicle_model::Real;

/// Segments shorter than this many radii are rounding residue: they are dropped, so they
/// neither add spurious cusps nor count as the shortest segment.
const DROP_BELOW: Real = 1e-12;

/// A candidate path in radii: up to five segments, each a steer and a signed length
/// (positive forward, negative backward).
#[derive(Clone, Copy, Debug)]
pub(super) struct Word {
    steers: [Steer; 5],
    lengths: [Real; 5],
    count: usize,
}

impl Word {
    /// A word from its segments in driving order.
    pub(super) fn new<const N: usize>(parts: [(Steer, Real); N]) -> Self {
        let mut word = Word { steers: [Steer::Straight; 5], lengths: [0.0; 5], count: N };
        for (i, (steer, length)) in parts.into_iter().enumerate() {
            word.steers[i] = steer;
            word.lengths[i] = length;
        }
        word
    }

    /// The segments in use, as (steer, signed length) pairs.
    pub(super) fn parts(&self) -> impl Iterator<Item = (Steer, Real)> + '_ {
        self.steers.iter().copied().zip(self.lengths.iter().copied()).take(self.count)
    }

    /// The total length in radii, as the word search compares it.
    pub(super) fn total(&self) -> Real {
        self.parts().map(|(_, length)| length.abs()).sum()
    }

    /// Whether every length is finite, so the word can be driven.
    pub(super) fn is_finite(&self) -> bool {
        self.parts().all(|(_, length)| length.is_finite())
    }

    /// The same manoeuvre with every gear swapped: solves the goal (−x, y, −φ).
    pub(super) fn timeflipped(mut self) -> Self {
        for length in &mut self.lengths {
            *length = -*length;
        }
        self
    }

    /// The mirror image with left and right swapped: solves the goal (x, −y, −φ).
    pub(super) fn reflected(mut self) -> Self {
        for steer in &mut self.steers {
            *steer = steer.mirrored();
        }
        self
    }

    /// The segments in reverse order: solves the goal seen from the goal's own frame,
    /// (x cos φ + y sin φ, x sin φ − y cos φ, φ).
    pub(super) fn reversed(mut self) -> Self {
        self.steers[..self.count].reverse();
        self.lengths[..self.count].reverse();
        self
    }

    /// The segments that survive cleaning: rounding residue dropped, and neighbours of
    /// the same steer and gear (left touching after a drop) merged.
    pub(super) fn segments(&self, radius_m: Real) -> impl Iterator<Item = Segment> + '_ {
        let mut kept = self.parts().filter(|(_, length)| length.abs() >= DROP_BELOW).map(move |(steer, length)| {
            let gear = if length > 0.0 { Gear::Forward } else { Gear::Backward };
            Segment { steer, gear, length_m: length.abs() * radius_m }
        });
        let mut pending = kept.next();
        std::iter::from_fn(move || {
            let mut current = pending.take()?;
            for next in kept.by_ref() {
                if next.steer == current.steer && next.gear == current.gear {
                    current.length_m += next.length_m;
                } else {
                    pending = Some(next);
                    break;
                }
            }
            Some(current)
        })
    }

    /// The path in metres.
    pub(super) fn to_path(self, radius_m: Real) -> Path {
        Path { segments: self.segments(radius_m).collect() }
    }

    /// The path's length in metres, summed in the same order as [`Path::length_m`].
    pub(super) fn length_m(self, radius_m: Real) -> Real {
        self.segments(radius_m).map(|s| s.length_m).sum()
    }
}
