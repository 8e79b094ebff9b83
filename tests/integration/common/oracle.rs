//! Shortest paths worked out here, independently of the planners:
//! `pathfinding`'s Dijkstra over a grid's eight moves, each test saying
//! which steps exist and what they cost (a length, a length with a
//! clearance penalty, a travel time in a current).

use auv_planner::grid::Grid;
use ordered_float::OrderedFloat;

/// A grid position (x, y), y down, as the tests' step costs see it.
pub type Xy = (i64, i64);

/// The eight moves.
pub const MOVES: [Xy; 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// The least total cost from `start` to `goal` over the eight moves, where
/// `step(a, b)` is what the step from `a` to `b` costs (`None`: no such
/// step); `None` when the goal cannot be reached.
pub fn least_cost(start: Xy, goal: Xy, step: impl Fn(Xy, Xy) -> Option<f64>) -> Option<f64> {
    let successors = |&a: &Xy| -> Vec<(Xy, OrderedFloat<f64>)> {
        MOVES
            .iter()
            .filter_map(|&(dx, dy)| {
                let b = (a.0 + dx, a.1 + dy);
                step(a, b).map(|cost| (b, OrderedFloat(cost)))
            })
            .collect()
    };
    pathfinding::prelude::dijkstra(&start, successors, |&p| p == goal).map(|(_, cost)| cost.0)
}

/// The length of a step on `g`'s free cells (1 straight, √2 diagonal):
/// never a diagonal between two blocked cells, nor past one unless
/// `corner_cutting`.
pub fn grid_step(g: &Grid, corner_cutting: bool) -> impl Fn(Xy, Xy) -> Option<f64> + '_ {
    move |a, b| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        if g.is_blocked_xy(b.0, b.1) {
            return None;
        }
        if dx != 0 && dy != 0 {
            let (side_x, side_y) = (g.is_blocked_xy(b.0, a.1), g.is_blocked_xy(a.0, b.1));
            if (side_x && side_y) || (!corner_cutting && (side_x || side_y)) {
                return None;
            }
            return Some(std::f64::consts::SQRT_2);
        }
        Some(1.0)
    }
}

/// The paper's obstacle rate P of the rectangle spanned by two cells,
/// counted cell by cell.
pub fn obstacle_rate(g: &Grid, a: auv_planner::grid::Cell, b: auv_planner::grid::Cell) -> f64 {
    let (xs, ys) = (a.x.min(b.x)..=a.x.max(b.x), a.y.min(b.y)..=a.y.max(b.y));
    let cells = xs.clone().count() * ys.clone().count();
    let blocked = ys
        .flat_map(|y| xs.clone().map(move |x| auv_planner::grid::Cell::new(x, y)))
        .filter(|&c| !g.is_free(c))
        .count();
    blocked as f64 / cells as f64
}

/// A cell as a position.
pub fn xy(c: auv_planner::grid::Cell) -> Xy {
    (i64::from(c.x), i64::from(c.y))
}
