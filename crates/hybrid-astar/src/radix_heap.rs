//! A monotone priority queue on non-negative `f32` keys (a radix heap, Ahuja,
//! Mehlhorn, Orlin and Tarjan 1990): what an A* with a consistent heuristic
//! needs, whose every new key is at least the last one taken out.
//!
//! A non-negative `f32`'s bits, read as a `u32`, order as the number does. An
//! item sits in the bucket of the highest bit in which its key differs from
//! the last key taken out, so bucket 0 holds that key exactly and every
//! other bucket keys above all the buckets before it. Taking out empties the
//! first non-empty bucket into the ones below it, about its least key: each
//! item moves down at most 32 times in all, and a push is one append. Where
//! `BinaryHeap` swaps its way through a tree of the whole frontier (a cache
//! miss per level once it outgrows the cache), this touches the ends of a few
//! vectors.

/// A monotone min-queue of `(key, value)` with keys ≥ 0.
#[derive(Clone, Debug)]
pub struct RadixHeap {
    buckets: [Vec<(u32, u32)>; 33],
    /// The key last taken out (or the floor set by [`Self::reset`]).
    last: u32,
    len: usize,
}

impl Default for RadixHeap {
    fn default() -> Self {
        Self { buckets: std::array::from_fn(|_| Vec::new()), last: 0, len: 0 }
    }
}

impl RadixHeap {
    /// An empty queue.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The items queued.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is queued.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn bucket(&self, bits: u32) -> usize {
        (32 - (bits ^ self.last).leading_zeros()) as usize
    }

    /// Queues `value` at `key`. A key below the last one taken out (as
    /// rounding can make an A*'s next estimate, by an ulp), or negative, is
    /// taken as that last key: the queue stays monotone. NaN is taken as
    /// +∞.
    pub fn push(&mut self, key: f32, value: u32) {
        let bits = if key.is_nan() { f32::INFINITY.to_bits() } else { key.max(0.0).to_bits() };
        let bits = bits.max(self.last);
        let b = self.bucket(bits);
        self.buckets[b].push((bits, value));
        self.len += 1;
    }

    /// Takes out an item of least key: `(key, value)`. Of equal keys the one
    /// queued last comes first.
    pub fn pop(&mut self) -> Option<(f32, u32)> {
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let items = std::mem::take(&mut self.buckets[i]);
            self.last = items.iter().map(|&(bits, _)| bits).min().expect("the bucket is not empty");
            for &(bits, value) in &items {
                let b = self.bucket(bits);
                self.buckets[b].push((bits, value));
            }
            // Give the emptied bucket its memory back for the next fill.
            let mut items = items;
            items.clear();
            if self.buckets[i].is_empty() {
                self.buckets[i] = items;
            }
        }
        let (bits, value) = self.buckets[0].pop()?;
        self.len -= 1;
        Some((f32::from_bits(bits), value))
    }

    /// Every item, in no order, leaving the queue empty with its floor at 0:
    /// for re-keying all of them ([`Self::push`] them back).
    pub fn drain(&mut self) -> Vec<(f32, u32)> {
        let mut all = Vec::with_capacity(self.len);
        for bucket in &mut self.buckets {
            all.extend(bucket.drain(..).map(|(bits, value)| (f32::from_bits(bits), value)));
        }
        self.len = 0;
        self.last = 0;
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Pushes interleaved with pops, every pushed key at least the last
        /// popped: the pops come out in the order a sort gives, with their
        /// values, and the queue's length is right throughout.
        #[test]
        fn pops_in_key_order(ops in prop::collection::vec((0.0f32..1e6, prop::bool::weighted(0.4)), 1..400)) {
            let mut heap = RadixHeap::new();
            let mut model: Vec<(f32, u32)> = Vec::new();
            let mut floor = 0.0f32;
            for (i, &(step, pop)) in ops.iter().enumerate() {
                if pop {
                    let least = model.iter().map(|m| m.0).min_by(f32::total_cmp);
                    let got = heap.pop();
                    prop_assert_eq!(got.map(|g| g.0), least);
                    if let Some(g) = got {
                        // Equal keys may come out in any order: any item of
                        // the least key will do, once.
                        let at = model.iter().position(|&m| m == g);
                        prop_assert!(at.is_some(), "{:?} was not queued", g);
                        model.swap_remove(at.unwrap_or_default());
                        floor = g.0;
                    }
                } else {
                    // Keys at or above the floor, some equal to it.
                    let key = if i % 7 == 0 { floor } else { floor + step };
                    heap.push(key, i as u32);
                    model.push((key, i as u32));
                }
                prop_assert_eq!(heap.len(), model.len());
            }
        }
    }

    #[test]
    fn keys_below_the_floor_are_lifted_and_nan_goes_last() {
        let mut heap = RadixHeap::new();
        heap.push(2.0, 1);
        heap.push(f32::NAN, 9);
        assert_eq!(heap.pop(), Some((2.0, 1)));
        heap.push(1.5, 2);
        heap.push(-3.0, 3);
        heap.push(7.0, 4);
        let order: Vec<(f32, u32)> = std::iter::from_fn(|| heap.pop()).collect();
        assert_eq!(&order[..2].iter().map(|o| o.0).collect::<Vec<_>>(), &[2.0, 2.0]);
        assert_eq!(order[2], (7.0, 4));
        assert_eq!(order[3], (f32::INFINITY, 9));
        assert!(heap.is_empty());
    }

    #[test]
    fn a_drained_queue_takes_any_key_again() {
        let mut heap = RadixHeap::new();
        heap.push(5.0, 1);
        heap.push(6.0, 2);
        assert_eq!(heap.pop(), Some((5.0, 1)));
        let mut rest = heap.drain();
        rest.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(rest, vec![(6.0, 2)]);
        heap.push(1.0, 3);
        assert_eq!(heap.pop(), Some((1.0, 3)));
        assert_eq!(heap.pop(), None);
    }
}
