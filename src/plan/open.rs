//! The search's open list: an exact min-priority queue of `(f, g, index)`
//! built for A*'s keys, which stay close together.
//!
//! With weight 1 and a consistent heuristic (Euclidean and octile both are
//! on this move model), a successor's `f` exceeds its parent's by at most
//! twice the step cost, so every open key lies within `2√2` cells of the
//! least one. The queue splits `f` into buckets of [`BUCKET_WIDTH`] on a
//! ring of [`RING`] buckets: a push into a later bucket is a vector push,
//! and only the current bucket is a binary heap, a small one. Keys past the
//! ring wait in a heap of their own and move in as the ring advances; keys
//! below the current bucket (weighted searches, whose `f` can fall) join
//! the current heap. So the order is exact for any keys: the least key
//! comes out first, ties to the larger `g`, then the lower index.
//!
//! The queue does not store `g` for the search: the node's `g` is read from
//! the workspace when it is popped, since the first entry of a node to come
//! out is its best one.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Width of one bucket, in cells of `f`.
pub(crate) const BUCKET_WIDTH: f64 = 1.0 / 64.0;
/// Buckets on the ring: 4 cells of `f`, more than the `2√2` A* needs.
pub(crate) const RING: u64 = 256;
/// Words of the occupied-slot bitmap.
const WORDS: usize = RING as usize / 64;

/// An entry packed into one integer, smallest first: the exact `f` (a
/// non-negative `f64`, whose bits order as the numbers do), then the larger
/// `g` (as `f32`: a tie-break needs no exactness), then the lower index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Entry(u128);

impl Entry {
    #[inline]
    fn new(f: f64, g: f64, index: u32) -> Self {
        debug_assert!(f >= 0.0 && g >= 0.0, "keys are non-negative: {f}, {g}");
        let tie = u32::MAX - (g as f32).to_bits();
        Self(u128::from(f.to_bits()) << 64 | u128::from(tie) << 32 | u128::from(index))
    }

    #[inline]
    fn f(self) -> f64 {
        f64::from_bits((self.0 >> 64) as u64)
    }

    #[inline]
    fn index(self) -> u32 {
        self.0 as u32
    }

    #[inline]
    fn bucket(self) -> u64 {
        bucket_of(self.f())
    }
}

#[inline]
fn bucket_of(f: f64) -> u64 {
    // Through i64, a single instruction (u64 needs a range fix-up); keys
    // are non-negative and far below 2⁵⁷, and a cast saturates anyway.
    (f * (1.0 / BUCKET_WIDTH)) as i64 as u64
}

#[derive(Debug)]
pub(crate) struct OpenList {
    /// Absolute number of the current bucket.
    current_bucket: u64,
    /// The current bucket (and any key below it), as a heap.
    current: BinaryHeap<Reverse<Entry>>,
    /// Buckets `current_bucket + 1 ..` up to `RING − 1` ahead, unordered,
    /// at `bucket % RING` (wrapped as the heap's items, so that a bucket
    /// becomes the current heap without a copy).
    ring: Vec<Vec<Reverse<Entry>>>,
    /// Entries on the ring, outside the current bucket.
    on_ring: usize,
    /// Bit `s` set: ring slot `s` holds entries.
    occupied: [u64; WORDS],
    /// Keys beyond the ring.
    far: BinaryHeap<Reverse<Entry>>,
    /// Cleared and not pushed to since: the next push sets the current bucket.
    fresh: bool,
}

impl Default for OpenList {
    fn default() -> Self {
        Self {
            current_bucket: 0,
            current: BinaryHeap::new(),
            ring: (0..RING).map(|_| Vec::new()).collect(),
            on_ring: 0,
            occupied: [0; WORDS],
            far: BinaryHeap::new(),
            fresh: true,
        }
    }
}

impl OpenList {
    pub(crate) fn clear(&mut self) {
        self.current.clear();
        self.ring.iter_mut().for_each(Vec::clear);
        self.on_ring = 0;
        self.occupied = [0; WORDS];
        self.far.clear();
        self.fresh = true;
    }

    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.current.len() + self.on_ring + self.far.len()
    }

    #[inline]
    pub(crate) fn push(&mut self, f: f64, g: f64, index: u32) {
        let entry = Entry::new(f, g, index);
        let b = entry.bucket();
        if self.fresh {
            self.fresh = false;
            self.current_bucket = b;
        }
        self.place(entry, b);
    }

    #[inline]
    fn place(&mut self, entry: Entry, b: u64) {
        if b <= self.current_bucket {
            self.current.push(Reverse(entry));
        } else if b - self.current_bucket < RING {
            let slot = (b % RING) as usize;
            self.ring[slot].push(Reverse(entry));
            self.occupied[slot / 64] |= 1 << (slot % 64);
            self.on_ring += 1;
        } else {
            self.far.push(Reverse(entry));
        }
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<u32> {
        if self.current.is_empty() && !self.advance() {
            return None;
        }
        self.current.pop().map(|Reverse(e)| e.index())
    }

    /// Moves to the next non-empty bucket; `false` when the list is empty.
    #[cold]
    fn advance(&mut self) -> bool {
        // Ring entries all come before far ones (a far key was at least a
        // whole ring ahead when it was pushed).
        self.current_bucket = if self.on_ring > 0 {
            let from = (self.current_bucket % RING) as usize;
            let slot = self.next_occupied(from);
            let ahead = (slot + RING as usize - from) % RING as usize;
            self.current_bucket + ahead as u64
        } else {
            match self.far.peek() {
                Some(&Reverse(least)) => least.bucket(),
                None => return false,
            }
        };
        // Far keys that the ring now reaches move onto it.
        while let Some(&Reverse(e)) = self.far.peek() {
            let b = e.bucket();
            if b - self.current_bucket >= RING {
                break;
            }
            self.far.pop();
            self.place(e, b);
        }
        let slot = (self.current_bucket % RING) as usize;
        if !self.ring[slot].is_empty() {
            self.occupied[slot / 64] &= !(1 << (slot % 64));
            let bucket = std::mem::take(&mut self.ring[slot]);
            self.on_ring -= bucket.len();
            if self.current.is_empty() {
                // The bucket becomes the heap (heapified in place) and the
                // old heap's allocation goes back to the slot.
                let spare = std::mem::replace(&mut self.current, BinaryHeap::from(bucket));
                self.ring[slot] = spare.into_vec();
            } else {
                let mut bucket = bucket;
                self.current.extend(bucket.drain(..));
                self.ring[slot] = bucket;
            }
        }
        debug_assert!(!self.current.is_empty());
        true
    }

    /// The first occupied slot after `from`, going round the ring; some
    /// slot must be occupied.
    #[inline]
    fn next_occupied(&self, from: usize) -> usize {
        let mut slot = (from + 1) % RING as usize;
        // WORDS + 1 steps: the first word may be visited again for the
        // slots below `from + 1` once the ring has wrapped.
        for _ in 0..=WORDS {
            let (word, bit) = (slot / 64, slot % 64);
            let bits = self.occupied[word] >> bit;
            if bits != 0 {
                return slot + bits.trailing_zeros() as usize;
            }
            slot = (word + 1) * 64 % RING as usize;
        }
        unreachable!("on_ring > 0 but no slot is occupied")
    }

    /// Bytes held by its buffers.
    pub(crate) fn retained_bytes(&self) -> usize {
        let entry = std::mem::size_of::<Entry>();
        (self.current.capacity()
            + self.far.capacity()
            + self.ring.iter().map(Vec::capacity).sum::<usize>())
            * entry
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drain(open: &mut OpenList) -> Vec<u32> {
        std::iter::from_fn(|| open.pop()).collect()
    }

    #[test]
    fn ties_go_to_the_larger_g_then_the_lower_index() {
        let mut h = OpenList::default();
        h.push(5.0, 1.0, 3);
        h.push(5.0, 2.0, 9);
        h.push(5.0, 2.0, 4);
        h.push(4.0, 0.0, 7);
        h.push(5.000_000_000_000_001, 4.0, 1);
        assert_eq!(drain(&mut h), [7, 4, 9, 3, 1]);
        assert_eq!(h.len(), 0);
    }

    #[test]
    fn far_keys_and_falling_keys_keep_the_order() {
        let mut h = OpenList::default();
        h.push(10.0, 0.0, 1);
        h.push(500.0, 0.0, 2); // far beyond the ring
        h.push(10.5, 0.0, 3);
        h.push(13.9, 0.0, 4); // the last bucket on the ring
        assert_eq!(h.pop(), Some(1));
        h.push(2.0, 0.0, 5); // below the current bucket
        h.push(499.0, 0.0, 6);
        assert_eq!(drain(&mut h), [5, 3, 4, 6, 2]);
        h.push(0.0, 0.0, 8);
        assert_eq!(drain(&mut h), [8]);
    }

    #[test]
    fn pops_in_key_order_on_random_keys() {
        // A deterministic LCG; keys mostly near the last one popped, some
        // far ahead and some below it, as weighted searches make them.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut h = OpenList::default();
        let mut reference: Vec<Entry> = Vec::new();
        let mut last = 100.0;
        let mut id = 0u32;
        for round in 0..5000 {
            for _ in 0..(round % 4) {
                let r = next();
                let f: f64 = match (r * 10.0) as u32 {
                    0 => last + 10.0 + r * 100.0,
                    1 => (last - 3.0 * r).max(0.0),
                    _ => last + r * 3.0,
                };
                let g = (f * 0.5).floor();
                h.push(f, g, id);
                reference.push(Entry::new(f, g, id));
                id += 1;
            }
            if let Some(i) = h.pop() {
                let (at, least) = reference
                    .iter()
                    .enumerate()
                    .min_by_key(|&(_, e)| *e)
                    .map(|(at, e)| (at, *e))
                    .unwrap();
                assert_eq!(
                    i,
                    least.index(),
                    "round {round}: popped a key that is not the least"
                );
                last = least.f();
                reference.swap_remove(at);
            }
            assert_eq!(h.len(), reference.len());
        }
        reference.sort();
        let rest: Vec<u32> = reference.iter().map(|e| e.index()).collect();
        assert_eq!(drain(&mut h), rest);
    }
}
