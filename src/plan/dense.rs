//! Search memory over a whole map, for the planners that keep their own
//! (Jump Point Search, Theta*): `g`, the parent and a stamp per cell (16
//! bytes a cell, allocated once per map size and reused), and an open list
//! of `(f, cell)`. Stamps tell this search's cells from older ones, so a
//! new search clears nothing.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
    open: BinaryHeap<Reverse<(u64, u32)>>,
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
        self.open.push(Reverse(((g + h).to_bits(), i as u32)));
        true
    }

    /// The open cell of least `f`, closed now; `None` when none is left.
    pub fn pop(&mut self) -> Option<u32> {
        while let Some(Reverse((_, i))) = self.open.pop() {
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
