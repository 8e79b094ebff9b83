//! Search memory over a whole map, for the planners that keep their own
//! (Jump Point Search, Theta*): `g`, the parent and a stamp per cell (16
//! bytes a cell, allocated once per map size and reused), and a monotone
//! open list of `(f, cell)`. Stamps tell this search's cells from older ones, so a
//! new search clears nothing.

use crate::grid::Cell;

/// No parent: the start.
pub const NO_PARENT: u32 = u32::MAX;
/// Stamp bit: the cell was expanded in this search.
const CLOSED: u32 = 1 << 31;

/// Bytes of search memory per cell of the map.
pub const BYTES_PER_CELL: usize = std::mem::size_of::<f64>() + 2 * std::mem::size_of::<u32>();

/// Reusable search memory for one map size at a time.
#[derive(Debug, Default)]
pub struct DenseSearch {
    g: Vec<f64>,
    parent: Vec<u32>,
    /// The search that last touched a cell; older values are stale.
    stamp: Vec<u32>,
    search: u32,
    /// Width of the map searched.
    width: usize,
    open: RadixHeap,
}

/// A monotone priority queue (a radix heap) on the bits of non-negative
/// `f64` keys, whose order they keep: push is O(1), pop amortised
/// O(log range). A key below the last one popped (a float rounding a
/// consistent heuristic's `f` down by an ulp, or a planner whose keys are
/// not monotone) is taken as that one.
#[derive(Debug)]
struct RadixHeap {
    /// Bucket `i > 0` holds keys whose highest bit differing from `last`
    /// is bit `i − 1`; bucket 0 holds keys equal to `last`.
    buckets: Vec<Vec<(u64, u32)>>,
    last: u64,
    len: usize,
}

impl Default for RadixHeap {
    fn default() -> Self {
        Self {
            buckets: vec![Vec::new(); 65],
            last: 0,
            len: 0,
        }
    }
}

impl RadixHeap {
    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }

    fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.last = 0;
        self.len = 0;
    }

    fn push(&mut self, key: u64, value: u32) {
        let key = key.max(self.last);
        let b = self.bucket(key);
        self.buckets[b].push((key, value));
        self.len += 1;
    }

    fn pop(&mut self) -> Option<(u64, u32)> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = (1..65)
                .find(|&i| !self.buckets[i].is_empty())
                .expect("len counts the entries");
            let items = std::mem::take(&mut self.buckets[i]);
            self.last = items.iter().map(|&(k, _)| k).min().expect("not empty");
            for &(k, v) in &items {
                let b = self.bucket(k);
                self.buckets[b].push((k, v));
            }
            // Hand the emptied vector's memory back to its bucket.
            let mut items = items;
            items.clear();
            if self.buckets[i].is_empty() {
                self.buckets[i] = items;
            }
        }
        self.len -= 1;
        self.buckets[0].pop()
    }
}

impl super::search::Scratch for DenseSearch {
    fn retained_bytes(&self) -> usize {
        self.g.capacity() * std::mem::size_of::<f64>()
            + (self.parent.capacity() + self.stamp.capacity()) * std::mem::size_of::<u32>()
            + self
                .open
                .buckets
                .iter()
                .map(|b| b.capacity() * std::mem::size_of::<(u64, u32)>())
                .sum::<usize>()
    }
}

impl DenseSearch {
    /// Starts a search on a `width`-wide map of `cells` cells.
    pub fn reset(&mut self, width: usize, cells: usize) {
        self.width = width;
        if self.g.len() != cells {
            self.g = vec![0.0; cells];
            self.parent = vec![NO_PARENT; cells];
            self.stamp = vec![0; cells];
            self.search = 0;
        }
        self.search += 1;
        if self.search >= CLOSED {
            self.stamp.fill(0);
            self.search = 1;
        }
        self.open.clear();
    }

    pub fn index(&self, x: i64, y: i64) -> usize {
        y as usize * self.width + x as usize
    }

    pub fn coords(&self, i: u32) -> (i64, i64) {
        (
            (i as usize % self.width) as i64,
            (i as usize / self.width) as i64,
        )
    }

    pub fn cell(&self, i: u32) -> Cell {
        let (x, y) = self.coords(i);
        Cell::new(x as u32, y as u32)
    }

    /// Whether this search has reached the cell.
    pub fn seen(&self, i: usize) -> bool {
        self.stamp[i] & !CLOSED == self.search
    }

    pub fn closed(&self, i: usize) -> bool {
        self.stamp[i] == self.search | CLOSED
    }

    pub fn g(&self, i: usize) -> f64 {
        self.g[i]
    }

    pub fn parent(&self, i: usize) -> u32 {
        self.parent[i]
    }

    /// Sets the cell's cost and parent (without queueing it).
    pub fn set(&mut self, i: usize, g: f64, parent: u32) {
        self.g[i] = g;
        self.parent[i] = parent;
        if !self.closed(i) {
            self.stamp[i] = self.search;
        }
    }

    /// Lowers the cell's cost to `g` through `parent` when that is better
    /// (or the cell is new), and queues it at `g + h`; `false` otherwise.
    pub fn relax(&mut self, i: usize, g: f64, parent: u32, h: f64) -> bool {
        if self.closed(i) || (self.seen(i) && g >= self.g[i]) {
            return false;
        }
        self.set(i, g, parent);
        self.open.push((g + h).to_bits(), i as u32);
        true
    }

    /// The open cell of least `f`, closed now; `None` when none is left.
    pub fn pop(&mut self) -> Option<u32> {
        while let Some((_, i)) = self.open.pop() {
            if !self.closed(i as usize) {
                self.stamp[i as usize] = self.search | CLOSED;
                return Some(i);
            }
        }
        None
    }

    /// The parents back from `end` to the start, start first.
    pub fn chain(&self, end: u32) -> Vec<Cell> {
        let mut cells = vec![self.cell(end)];
        let mut i = end;
        while self.parent[i as usize] != NO_PARENT {
            i = self.parent[i as usize];
            cells.push(self.cell(i));
        }
        cells.reverse();
        cells
    }

    /// The cells this search expanded, in index order.
    pub fn expanded_cells(&self) -> Vec<Cell> {
        let closed = self.search | CLOSED;
        (0..self.stamp.len())
            .filter(|&i| self.stamp[i] == closed)
            .map(|i| self.cell(i as u32))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radix_heap_pops_in_key_order_while_keys_only_grow() {
        // Pushes interleaved with pops, every key at or above the last
        // popped, as in A* with a consistent heuristic; a sorted list is
        // the oracle.
        let mut seed = 0x1234_5678_9abc_def1u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut heap = RadixHeap::default();
        let mut oracle: Vec<u64> = Vec::new();
        let mut last = 0.0f64;
        for round in 0..20_000u32 {
            if next() % 3 != 0 || oracle.is_empty() {
                let key = last + (next() % 1000) as f64 / 7.0;
                heap.push(key.to_bits(), round);
                oracle.push(key.to_bits());
            } else {
                oracle.sort_unstable_by(|a, b| b.cmp(a));
                let want = oracle.pop().unwrap();
                let (got, _) = heap.pop().unwrap();
                assert_eq!(got, want, "round {round}");
                last = f64::from_bits(got);
            }
        }
        oracle.sort_unstable();
        for want in oracle {
            assert_eq!(heap.pop().map(|(k, _)| k), Some(want));
        }
        assert_eq!(heap.pop(), None);
    }
}
