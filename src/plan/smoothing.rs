//! Floyd path smoothing (the paper's third change).
//!
//! 1. Drop collinear intermediate cells: keep start, goal and every cell
//!    where the step direction changes.
//! 2. Forward pass: from each kept point jump to the farthest later point in
//!    line of sight ([`crate::grid::los`]). The scan gives up after
//!    [`MAX_HIDDEN_RUN`] hidden points in a row, which keeps smoothing linear
//!    in the path length (a maze path has thousands of kept points).
//! 3. Backward pass: the same from the goal towards the start.
//!
//! Every shortcut replaces a sub-path by a straight segment between its ends,
//! so by the triangle inequality smoothing never makes a path longer.

use crate::grid::los::cells_visible;
use crate::grid::{Cell, Grid};

/// How many consecutive hidden points the farthest-visible scan passes over
/// before it stops. On the MovingAI street, game, random and room maps the
/// smoothed lengths equal those of an unbounded scan to 0.1 %, at a fraction
/// of its cost (an unbounded scan is quadratic: 26 ms per maze query).
pub const MAX_HIDDEN_RUN: usize = 8;

/// Smooths a cell path; `clearance_cells` is the minimum distance a shortcut
/// keeps from blocked cells (0 for none). The result keeps start and goal.
pub fn smooth(grid: &Grid, path: &[Cell], clearance_cells: f64) -> Vec<Cell> {
    let kept = drop_collinear(path);
    let forward = shortcut(grid, &kept, clearance_cells);
    let mut reversed: Vec<Cell> = forward.into_iter().rev().collect();
    reversed = shortcut(grid, &reversed, clearance_cells);
    reversed.reverse();
    reversed
}

/// Keeps the ends and every cell where the step direction changes.
pub fn drop_collinear(path: &[Cell]) -> Vec<Cell> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let step = |a: Cell, b: Cell| {
        (
            i64::from(b.x) - i64::from(a.x),
            i64::from(b.y) - i64::from(a.y),
        )
    };
    let mut out = vec![path[0]];
    for w in path.windows(3) {
        if step(w[0], w[1]) != step(w[1], w[2]) {
            out.push(w[1]);
        }
    }
    out.push(path[path.len() - 1]);
    out
}

/// Greedy pass: from each kept point, jump to the farthest later point in
/// line of sight (within the bounded scan). Consecutive points are always
/// joined (their straight run is part of the input path).
fn shortcut(grid: &Grid, points: &[Cell], clearance_cells: f64) -> Vec<Cell> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut out = vec![points[0]];
    let mut i = 0;
    while i + 1 < points.len() {
        let mut next = i + 1;
        let mut hidden = 0usize;
        for j in i + 2..points.len() {
            if leaves_freely(grid, points[i], points[j])
                && leaves_freely(grid, points[j], points[i])
                && cells_visible(grid, points[i], points[j], clearance_cells)
            {
                next = j;
                hidden = 0;
            } else {
                hidden += 1;
                if hidden > MAX_HIDDEN_RUN {
                    break;
                }
            }
        }
        out.push(points[next]);
        i = next;
    }
    out
}

/// A cheap necessary condition for line of sight from `a` towards `b`: the
/// neighbour of `a` through whose edge (or corner) the segment leaves `a`'s
/// cell is free. Rejects most candidates in mazes before the full check.
#[inline]
fn leaves_freely(grid: &Grid, a: Cell, b: Cell) -> bool {
    let (ax, ay) = (i64::from(a.x), i64::from(a.y));
    let (dx, dy) = (i64::from(b.x) - ax, i64::from(b.y) - ay);
    let (sx, sy) = (dx.signum(), dy.signum());
    match dx.abs().cmp(&dy.abs()) {
        std::cmp::Ordering::Greater => !grid.is_blocked_xy(ax + sx, ay),
        std::cmp::Ordering::Less => !grid.is_blocked_xy(ax, ay + sy),
        std::cmp::Ordering::Equal => {
            !grid.is_blocked_xy(ax + sx, ay)
                && !grid.is_blocked_xy(ax, ay + sy)
                && !grid.is_blocked_xy(ax + sx, ay + sy)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::metrics::path_length_cells;

    fn cells(v: &[(u32, u32)]) -> Vec<Cell> {
        v.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    #[test]
    fn collinear_cells_are_dropped() {
        let p = cells(&[(0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (4, 3)]);
        assert_eq!(drop_collinear(&p), cells(&[(0, 0), (2, 0), (4, 2), (4, 3)]));
    }

    #[test]
    fn open_map_becomes_one_segment() {
        let g = Grid::open(10, 10);
        let p = cells(&[(0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (5, 3)]);
        assert_eq!(smooth(&g, &p, 0.0), cells(&[(0, 0), (5, 3)]));
    }

    #[test]
    fn shortcut_stops_at_an_obstacle_corner() {
        // Around a block: the straight line from start to goal would cut it.
        let g = Grid::from_rows_str(&["....", ".@@.", "...."]).unwrap();
        let raw = cells(&[(0, 1), (0, 2), (1, 2), (2, 2), (3, 2), (3, 1)]);
        let s = smooth(&g, &raw, 0.0);
        assert_eq!(s.first(), Some(&Cell::new(0, 1)));
        assert_eq!(s.last(), Some(&Cell::new(3, 1)));
        assert!(s.len() > 2);
        assert!(path_length_cells(&s) <= path_length_cells(&raw) + 1e-12);
        for w in s.windows(2) {
            assert!(cells_visible(&g, w[0], w[1], 0.0), "{:?}", w);
        }
    }
}
