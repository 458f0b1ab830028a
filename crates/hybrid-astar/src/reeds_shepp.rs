//! Exact Reeds–Shepp curves: the shortest paths of a car that drives both forwards and
//! backwards with a bounded turning radius.
//!
//! The search covers the complete word set of Reeds & Shepp (1990) as corrected by
//! Souères & Laumond (1996): the CSC, CCC, CCCC, CCSC and CCSCC families with their
//! timeflip, reflection and backwards variants, 48 words in all. The formulas are the
//! paper's 8.1–8.11, the same ones OMPL's `ReedsSheppStateSpace` uses, and the tests
//! compare every length against OMPL.
//!
//! All formulas work in normalised coordinates: the goal is expressed in the start's
//! frame and divided by the radius, so each word is solved for a unit circle and the
//! lengths are scaled back to metres at the end.
//!
//! Conventions: `Left` and `Right` name the side of the turning circle, and the gear
//! says which way the car moves along it. Driving `Left` in `Backward` gear follows the
//! left circle in reverse, so the heading decreases; this is
//! `arc_pose(pose, 1.0 / radius_m, -length_m)`.

mod families;
mod path;
mod solve;
#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests;
mod word;

pub use path::{Gear, Path, Segment, Steer};
pub(crate) use path::{piece_count, valid_radius};
pub use solve::{Candidate, all_paths, cheapest_m, distance_m, for_each_candidate, shortest_path};

/// [`Path::sample`] cuts one segment into at most this many pieces, which bounds the memory
/// a very small step can ask for.
pub(crate) const MAX_PIECES_PER_SEGMENT: usize = 1 << 18;
