//! The node store and open queue of one end of the search: nodes, their closed-set keys and the queue order.

use kinopath_vehicle_model::{PlacedPose, Real};
use std::cmp::Ordering;
use std::collections::HashMap;

/// Total order on costs for the open list; NaN never enters (costs are sums of
/// finite positive terms and are checked at the boundary).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Open {
    pub(super) f: Real,
    pub(super) g: Real,
    pub(super) node: u32,
    /// How much of the heuristic `f` includes: entries are first queued on
    /// the cheap 2-D heuristic alone.
    pub(super) stage: Stage,
}

/// How much of the heuristic an open entry's `f` includes ([`Search::push`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stage {
    /// The 2-D heuristic alone.
    Planar,
    /// A lower bound on the analytic heuristic ([`Search::h_analytic_bound`]).
    Bound,
    /// The analytic (Reeds–Shepp or Dubins) heuristic too.
    Full,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f, ties to the larger g (deeper), then the older node.
        other.f.total_cmp(&self.f).then_with(|| self.g.total_cmp(&other.g)).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A search node: the motion that reached it from its parent, and the costs.
#[derive(Clone, Copy, Debug)]
pub(super) struct Node {
    /// The pose, with its heading's sine and cosine.
    pub(super) placed: PlacedPose,
    pub(super) reverse: bool,
    pub(super) steer: Real,
    /// The sign of the last change of `steer` along the path to this node
    /// (0 before any).
    pub(super) turning: i8,
    pub(super) g: Real,
    pub(super) parent: u32,
    pub(super) key: Key,
}

/// Changes of the wheel angle smaller than this are no change, rad.
pub(super) const STEER_EPSILON_RAD: Real = 1e-9;

/// Closed-set cell: x, y, heading bin, direction.
pub(super) type Key = (i32, i32, u16, bool);

/// A small, fast, deterministic hasher for closed-set keys (the `FxHash` mix).
#[derive(Default, Clone, Copy)]
pub(crate) struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_i32(&mut self, v: i32) {
        self.write_u64(u64::from(v as u32));
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
    fn write_isize(&mut self, v: isize) {
        self.write_u64(v as u64);
    }
    fn write_u16(&mut self, v: u16) {
        self.write_u64(u64::from(v));
    }
    fn write_u8(&mut self, v: u8) {
        self.write_u64(u64::from(v));
    }
}

pub(super) type KeyMap = HashMap<Key, u32, std::hash::BuildHasherDefault<KeyHasher>>;

pub(super) const NO_PARENT: u32 = u32::MAX;
