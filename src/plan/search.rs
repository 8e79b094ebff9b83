//! The grid search shared by both planners: best-first search over the
//! padded grid with flat per-cell arrays, a binary heap with lazy deletion,
//! and buffers reused across queries (a generation stamp replaces clearing).
//!
//! A node is expanded at most once: a closed node is never reopened. With
//! weight 1 and a consistent heuristic (Euclidean and octile both are on this
//! move model) that is still optimal; with an inflated weight it keeps the
//! search bounded by the size of the start's component instead of
//! re-expanding without end.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{Budget, Heuristic, Stopped};
use crate::grid::{Cell, Grid};

const SQRT_2: f64 = std::f64::consts::SQRT_2;
/// `tan(22.5°)`: the bearing sector boundary between an axis and a diagonal.
const TAN_22_5: f64 = 0.414_213_562_373_095_03;
/// How many expansions pass between two budget checks.
const BUDGET_CHECK_EVERY: u64 = 1024;

/// The 8 moves in circular order, so that `d ± 1` are the adjacent bearings:
/// E, SE, S, SW, W, NW, N, NE (y grows downwards, row 0 first).
pub(crate) const DIRECTIONS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Which neighbours a node expands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moves {
    /// All 8 neighbours.
    Eight,
    /// The direction nearest to the goal's bearing and the two on each side
    /// of it: the half-plane facing the goal (the paper's five directions).
    FiveTowardGoal,
}

/// How one search runs.
#[derive(Debug, Clone, Copy)]
pub struct SearchParams {
    pub heuristic: Heuristic,
    /// `w` in `f = g + w·h`.
    pub weight: f64,
    /// Allow a diagonal step past one blocked orthogonal cell. A diagonal
    /// between two blocked cells is never allowed.
    pub corner_cutting: bool,
    pub moves: Moves,
}

/// Result of a search: the cell path (start to goal) if found, and the
/// number of expanded nodes.
#[derive(Debug, Clone)]
pub struct SearchOutcome {
    pub path: Option<Vec<Cell>>,
    pub expanded: u64,
    /// Path cost in cells (steps of 1 and √2), when found.
    pub cost_cells: f64,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    f: f64,
    g: f64,
    index: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Max-heap order: lower `f` first, then larger `g`, then lower index.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.index.cmp(&self.index))
    }
}

/// Reusable search buffers: 16 bytes per padded cell (`g` as f64, parent and
/// stamp as u32) plus the open list.
#[derive(Debug, Default)]
pub struct Workspace {
    g: Vec<f64>,
    parent: Vec<u32>,
    /// `2·generation` = seen this query, `2·generation + 1` = closed.
    stamp: Vec<u32>,
    generation: u32,
    open: BinaryHeap<Entry>,
}

impl Workspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes held by the per-cell buffers and the open list.
    pub fn retained_bytes(&self) -> usize {
        self.g.capacity() * 8
            + self.parent.capacity() * 4
            + self.stamp.capacity() * 4
            + self.open.capacity() * std::mem::size_of::<Entry>()
    }

    /// The cells the last search expanded (closed), in index order.
    pub fn expanded_cells(&self, grid: &Grid) -> Vec<Cell> {
        let closed = self.generation * 2 + 1;
        self.stamp[..grid.padded_len().min(self.stamp.len())]
            .iter()
            .enumerate()
            .filter(|&(_, &s)| s == closed)
            .map(|(i, _)| grid.cell_at(i))
            .collect()
    }

    /// Number of cells the buffers are sized for.
    pub fn capacity_cells(&self) -> usize {
        self.stamp.len()
    }

    fn prepare(&mut self, len: usize) {
        if self.stamp.len() < len {
            self.g.resize(len, 0.0);
            self.parent.resize(len, 0);
            self.stamp.resize(len, 0);
        }
        self.open.clear();
        if self.generation >= (u32::MAX >> 1) - 1 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 0;
        }
        self.generation += 1;
    }
}

/// The index of the direction in [`DIRECTIONS`] nearest to the bearing
/// `(dx, dy)`. Integer offsets never fall exactly on a sector boundary.
#[inline]
pub(crate) fn nearest_direction(dx: i64, dy: i64) -> usize {
    let (ax, ay) = (dx.abs() as f64, dy.abs() as f64);
    if ay <= ax * TAN_22_5 {
        if dx >= 0 {
            0
        } else {
            4
        }
    } else if ax <= ay * TAN_22_5 {
        if dy >= 0 {
            2
        } else {
            6
        }
    } else {
        match (dx > 0, dy > 0) {
            (true, true) => 1,
            (false, true) => 3,
            (false, false) => 5,
            (true, false) => 7,
        }
    }
}

#[inline]
fn heuristic(h: Heuristic, dx: i64, dy: i64) -> f64 {
    let (ax, ay) = (dx.unsigned_abs() as f64, dy.unsigned_abs() as f64);
    match h {
        // Not `hypot`: libm's overflow-safe version costs several times more.
        Heuristic::Euclidean => (ax * ax + ay * ay).sqrt(),
        Heuristic::Octile => ax.max(ay) + (SQRT_2 - 1.0) * ax.min(ay),
    }
}

/// Best-first search from `start` to `goal` (both free, inside the grid).
pub fn search(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    params: &SearchParams,
    ws: &mut Workspace,
    budget: &Budget,
) -> Result<SearchOutcome, Stopped> {
    ws.prepare(grid.padded_len());
    let blocked = grid.blocked_padded();
    let stride = grid.stride() as i64;
    let offsets: [isize; 8] = DIRECTIONS.map(|(dx, dy)| (dy * stride + dx) as isize);
    let step_cost: [f64; 8] =
        DIRECTIONS.map(|(dx, dy)| if dx != 0 && dy != 0 { SQRT_2 } else { 1.0 });
    let seen = ws.generation * 2;
    let closed = seen + 1;
    let (gx, gy) = (i64::from(goal.x), i64::from(goal.y));
    let start_i = grid.padded_index(start);
    let goal_i = grid.padded_index(goal);
    let weight = params.weight;

    ws.g[start_i] = 0.0;
    ws.parent[start_i] = start_i as u32;
    ws.stamp[start_i] = seen;
    let h0 = heuristic(
        params.heuristic,
        gx - i64::from(start.x),
        gy - i64::from(start.y),
    );
    ws.open.push(Entry {
        f: weight * h0,
        g: 0.0,
        index: start_i as u32,
    });
    let mut expanded = 0u64;

    while let Some(Entry { g, index, .. }) = ws.open.pop() {
        let i = index as usize;
        if ws.stamp[i] == closed || g > ws.g[i] {
            continue; // stale entry
        }
        ws.stamp[i] = closed;
        expanded += 1;
        if i == goal_i {
            return Ok(SearchOutcome {
                path: Some(reconstruct(grid, ws, start_i, goal_i)),
                expanded,
                cost_cells: g,
            });
        }
        if expanded % BUDGET_CHECK_EVERY == 0 {
            budget.check(expanded)?;
        }
        let cell = grid.cell_at(i);
        let (cx, cy) = (i64::from(cell.x), i64::from(cell.y));
        let (first, count) = match params.moves {
            Moves::Eight => (0, 8),
            Moves::FiveTowardGoal => ((nearest_direction(gx - cx, gy - cy) + 6) % 8, 5),
        };
        for k in 0..count {
            let d = (first + k) % 8;
            let n = i.wrapping_add_signed(offsets[d]);
            if blocked[n] {
                continue;
            }
            let (dx, dy) = DIRECTIONS[d];
            if dx != 0 && dy != 0 {
                // The two orthogonal cells the diagonal passes between.
                let side_a = blocked[i.wrapping_add_signed(offsets[(d + 7) % 8])];
                let side_b = blocked[i.wrapping_add_signed(offsets[(d + 1) % 8])];
                if (side_a && side_b) || (!params.corner_cutting && (side_a || side_b)) {
                    continue;
                }
            }
            let stamp = ws.stamp[n];
            if stamp == closed {
                continue;
            }
            let ng = g + step_cost[d];
            if stamp == seen && ng >= ws.g[n] {
                continue;
            }
            ws.g[n] = ng;
            ws.parent[n] = index;
            ws.stamp[n] = seen;
            let h = heuristic(params.heuristic, gx - (cx + dx), gy - (cy + dy));
            ws.open.push(Entry {
                f: ng + weight * h,
                g: ng,
                index: n as u32,
            });
        }
    }
    Ok(SearchOutcome {
        path: None,
        expanded,
        cost_cells: f64::INFINITY,
    })
}

fn reconstruct(grid: &Grid, ws: &Workspace, start_i: usize, goal_i: usize) -> Vec<Cell> {
    let mut path = vec![grid.cell_at(goal_i)];
    let mut i = goal_i;
    while i != start_i {
        i = ws.parent[i] as usize;
        path.push(grid.cell_at(i));
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_direction_sectors() {
        assert_eq!(nearest_direction(5, 0), 0);
        assert_eq!(nearest_direction(5, 2), 0); // 21.8° → E
        assert_eq!(nearest_direction(5, 3), 1); // 31.0° → SE
        assert_eq!(nearest_direction(1, 1), 1);
        assert_eq!(nearest_direction(0, 4), 2);
        assert_eq!(nearest_direction(-3, 3), 3);
        assert_eq!(nearest_direction(-9, 1), 4);
        assert_eq!(nearest_direction(-2, -2), 5);
        assert_eq!(nearest_direction(1, -7), 6);
        assert_eq!(nearest_direction(4, -3), 7);
    }

    #[test]
    fn five_directions_face_the_goal() {
        // Goal due east: E, SE, NE, S and N are expanded; W, SW, NW are not.
        let first = (nearest_direction(10, 0) + 6) % 8;
        let dirs: Vec<_> = (0..5).map(|k| DIRECTIONS[(first + k) % 8]).collect();
        assert_eq!(dirs, [(0, -1), (1, -1), (1, 0), (1, 1), (0, 1)]);
    }

    #[test]
    fn heap_order_breaks_ties_by_larger_g_then_lower_index() {
        let mut h = BinaryHeap::new();
        h.push(Entry {
            f: 5.0,
            g: 1.0,
            index: 3,
        });
        h.push(Entry {
            f: 5.0,
            g: 2.0,
            index: 9,
        });
        h.push(Entry {
            f: 5.0,
            g: 2.0,
            index: 4,
        });
        h.push(Entry {
            f: 4.0,
            g: 0.0,
            index: 7,
        });
        let order: Vec<u32> = std::iter::from_fn(|| h.pop().map(|e| e.index)).collect();
        assert_eq!(order, [7, 4, 9, 3]);
    }

    #[test]
    fn workspace_is_reused_between_queries() {
        let grid = Grid::open(16, 16);
        let params = SearchParams {
            heuristic: Heuristic::Octile,
            weight: 1.0,
            corner_cutting: false,
            moves: Moves::Eight,
        };
        let mut ws = Workspace::new();
        let budget = Budget::unlimited();
        let a = search(
            &grid,
            Cell::new(0, 0),
            Cell::new(15, 15),
            &params,
            &mut ws,
            &budget,
        )
        .unwrap();
        let held = ws.retained_bytes();
        let b = search(
            &grid,
            Cell::new(0, 0),
            Cell::new(15, 15),
            &params,
            &mut ws,
            &budget,
        )
        .unwrap();
        assert_eq!(a.path, b.path);
        assert_eq!(a.expanded, b.expanded);
        assert_eq!(ws.retained_bytes(), held);
        assert_eq!(ws.expanded_cells(&grid).len() as u64, b.expanded);
        assert!((a.cost_cells - 15.0 * SQRT_2).abs() < 1e-9);
    }
}
