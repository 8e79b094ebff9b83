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
//! Minimising time in a current, a shortcut is taken only when its travel
//! time (sampled along it) is no longer than that of the sub-path it
//! replaces: a straight line across a current can be slower than a bend
//! that rides it; and the shortcut path is then pulled tight
//! as an elastic band (`tighten::relax`): the grid's zigzags need it, and
//! a straight shortcut may be worth bending.

use super::tighten::{self, Segments};
use super::travel::Travel;
use crate::budget::{Budget, Stopped};
use crate::grid::los::cells_visible;
use crate::grid::{Cell, Grid};

/// How many consecutive hidden points the farthest-visible scan passes over
/// before it stops. On the MovingAI street, game, random and room maps the
/// smoothed lengths equal those of an unbounded scan to 0.1 %, at a fraction
/// of its cost (an unbounded scan is quadratic: 26 ms per maze query).
pub const MAX_HIDDEN_RUN: usize = 8;

/// How many line-of-sight checks a pass makes between two looks at the
/// budget (each walks a segment of up to the map's diagonal).
const CHECKS_PER_BUDGET_LOOK: u32 = 1024;

/// Smooths a cell path; `clearance_cells` is the minimum distance a shortcut
/// keeps from blocked cells (0 for none). The result keeps start and goal.
pub fn smooth(grid: &Grid, path: &[Cell], clearance_cells: f64) -> Vec<Cell> {
    smooth_timed(grid, path, clearance_cells, None, &Budget::unlimited())
        .expect("an unlimited budget never stops")
}

/// [`smooth`], taking only shortcuts that do not increase the travel time
/// when `travel` is given, and stopping when `budget` is spent.
pub fn smooth_timed(
    grid: &Grid,
    path: &[Cell],
    clearance_cells: f64,
    travel: Option<&Travel<'_>>,
    budget: &Budget,
) -> Result<Vec<Cell>, Stopped> {
    let kept = drop_collinear(path);
    let pass = Pass {
        grid,
        clearance_cells,
        budget,
    };
    let forward = pass.shortcut(&kept, travel.map(|t| (t, false)))?;
    let mut reversed: Vec<Cell> = forward.into_iter().rev().collect();
    reversed = pass.shortcut(&reversed, travel.map(|t| (t, true)))?;
    reversed.reverse();
    match travel {
        // Shortcuts alone leave the grid's zigzags where the straight line
        // is slower; pulling the waypoints tight removes them. In a uniform
        // current a straight line is the fastest way between its ends (the
        // points reachable in a time are a disc drifting with the water),
        // so the shortcuts are enough there.
        Some(&travel) if !travel.field.is_uniform() => tighten::relax(
            &TimedSegments {
                grid,
                clearance_cells,
                travel,
            },
            reversed,
            RELAX_SPACING_CELLS,
            budget,
        ),
        _ => Ok(reversed),
    }
}

/// Waypoint spacing of the elastic band that time-aware smoothing relaxes,
/// cells.
const RELAX_SPACING_CELLS: i64 = 8;

/// Segments costed by their travel time, visible with the clearance.
struct TimedSegments<'a> {
    grid: &'a Grid,
    clearance_cells: f64,
    travel: Travel<'a>,
}

impl Segments for TimedSegments<'_> {
    fn grid(&self) -> &Grid {
        self.grid
    }

    fn visible(&self, a: Cell, b: Cell) -> bool {
        cells_visible(self.grid, a, b, self.clearance_cells)
    }

    fn traversable(&self, c: Cell) -> bool {
        self.grid.is_free(c)
    }

    fn cost(&self, a: (i64, i64), b: (i64, i64)) -> f64 {
        tighten::segment_cost(Some(&self.travel), a, b)
    }
}

/// Travel times of the legs into each point from the start of `points`
/// (cumulative; `reversed`: the points run against the direction of
/// travel). An impassable leg counts as infinitely long.
fn arrival_times_s(travel: &Travel<'_>, points: &[Cell], reversed: bool) -> Vec<f64> {
    let mut at = Vec::with_capacity(points.len());
    let mut sum = 0.0;
    at.push(sum);
    for w in points.windows(2) {
        sum += leg_time_s(travel, w[0], w[1], reversed);
        at.push(sum);
    }
    at
}

/// The time of the leg from `a` to `b` in the list, travelled in the
/// direction of travel; infinity when impassable.
fn leg_time_s(travel: &Travel<'_>, a: Cell, b: Cell, reversed: bool) -> f64 {
    let (from, to) = if reversed { (b, a) } else { (a, b) };
    travel.cells_time_s(from, to).unwrap_or(f64::INFINITY)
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

/// What both shortcut passes share: the map, the clearance kept, and the
/// request's budget.
struct Pass<'a> {
    grid: &'a Grid,
    clearance_cells: f64,
    budget: &'a Budget,
}

impl Pass<'_> {
    /// Greedy pass: from each kept point, jump to the farthest later point
    /// in line of sight (within the bounded scan), and with `timed` no
    /// slower than the points it skips. Consecutive points are always
    /// joined (their straight run is part of the input path).
    fn shortcut(
        &self,
        points: &[Cell],
        timed: Option<(&Travel<'_>, bool)>,
    ) -> Result<Vec<Cell>, Stopped> {
        if points.len() <= 2 {
            return Ok(points.to_vec());
        }
        let grid = self.grid;
        let arrivals = timed.map(|(t, reversed)| arrival_times_s(t, points, reversed));
        let no_slower = |i: usize, j: usize| match (timed, &arrivals) {
            (Some((t, reversed)), Some(at)) => {
                // A relative tolerance for sums of the same legs' rounding.
                let via = at[j] - at[i];
                leg_time_s(t, points[i], points[j], reversed) <= via * (1.0 + 1e-12)
            }
            _ => true,
        };
        let mut out = vec![points[0]];
        let mut i = 0;
        let mut until_look = CHECKS_PER_BUDGET_LOOK;
        while i + 1 < points.len() {
            let mut next = i + 1;
            let mut hidden = 0usize;
            for j in i + 2..points.len() {
                until_look -= 1;
                if until_look == 0 {
                    until_look = CHECKS_PER_BUDGET_LOOK;
                    self.budget.check(0)?;
                }
                if leaves_freely(grid, points[i], points[j])
                    && leaves_freely(grid, points[j], points[i])
                    && cells_visible(grid, points[i], points[j], self.clearance_cells)
                    && no_slower(i, j)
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
        Ok(out)
    }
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

    #[test]
    fn a_spent_budget_stops_smoothing_and_a_free_one_does_not() {
        use std::sync::atomic::AtomicBool;
        use std::sync::Arc;
        let g = Grid::open(600, 600);
        // A staircase, every interior cell a turn: 1197 candidates seen
        // from the start, past the first look at the budget.
        let p: Vec<Cell> = (0..1199u32)
            .map(|k| Cell::new(k.div_ceil(2), k / 2))
            .collect();
        let spent = Budget::unlimited().with_cancel_flag(Arc::new(AtomicBool::new(true)));
        assert_eq!(
            smooth_timed(&g, &p, 0.0, None, &spent),
            Err(Stopped::Cancelled { expanded: 0 })
        );
        assert_eq!(smooth(&g, &p, 0.0), vec![p[0], Cell::new(599, 599)]);
    }
}
