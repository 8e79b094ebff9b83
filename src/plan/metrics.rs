//! The paper's path metrics, computed from a path alone so that anyone can
//! recompute them from a response.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::grid::los::centre;
use crate::grid::Cell;

/// Heading changes smaller than this (radians) are not turns.
pub const TURN_EPS_RAD: f64 = 1e-9;

/// Metrics of one planner result. Every field applies to every planner
/// (the weight is 1 for the unweighted ones; only improved A* has a
/// fallback), so the JSON of every result has the same fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Nodes taken off the open list and closed (the paper's "traversed nodes").
    pub expanded_nodes: u64,
    /// Length of the cell-by-cell search path, metres.
    pub raw_path_length_m: f64,
    /// Length of the returned waypoint path, metres.
    pub path_length_m: f64,
    /// Interior waypoints where the heading changes.
    pub turning_points: u32,
    /// Sum of absolute heading changes, degrees.
    pub turning_angle_deg: f64,
    /// The same sum in radians.
    pub turning_angle_rad: f64,
    /// Wall time of search and smoothing, milliseconds.
    pub planning_time_ms: f64,
    /// `w` in `f = g + w·h` (1 for classic A*).
    pub heuristic_weight: f64,
    /// Obstacle rate `P` of the rectangle spanned by start and goal.
    pub obstacle_rate: f64,
    /// Whether the planner fell back to a wider search (improved A*: from
    /// five directions to eight); false for planners without a fallback.
    pub fallback_used: bool,
    /// The smallest clearance along the returned path (distance to the
    /// nearest blocked cell or the map's edge), m; `null` without a path.
    pub min_clearance_m: Option<f64>,
    /// Predicted time along the returned path at the cruise speed through
    /// the water, in the current, s; `null` without a path, or where the
    /// current is too strong to make headway along some leg of it.
    pub travel_time_s: Option<f64>,
    /// Predicted energy of that travel by the power model, kJ; `null` as
    /// `travel_time_s` is.
    pub energy_kj: Option<f64>,
}

/// Length of a cell path between cell centres, in cells.
pub fn path_length_cells(path: &[Cell]) -> f64 {
    polyline_length(&points(path))
}

/// The smallest clearance along a cell path between cell centres (to a
/// blocked cell or the map's edge), in cells; `None` for an empty path.
pub fn path_clearance_cells(grid: &crate::grid::Grid, path: &[Cell]) -> Option<f64> {
    path_clearance_above(grid, path, 0.0)
}

/// [`path_clearance_cells`] of a path known to keep at least `floor_cells`
/// (see [`crate::grid::clearance::polyline_clearance_above`]).
pub fn path_clearance_above(
    grid: &crate::grid::Grid,
    path: &[Cell],
    floor_cells: f64,
) -> Option<f64> {
    crate::grid::clearance::polyline_clearance_above(grid, &points(path), floor_cells)
}

/// Turning points and total absolute heading change (radians) of a cell path.
pub fn turning(path: &[Cell]) -> (u32, f64) {
    polyline_turning(&points(path))
}

fn points(path: &[Cell]) -> Vec<Point2<f64>> {
    path.iter().map(|&c| centre(c)).collect()
}

/// Length of a polyline.
pub fn polyline_length(points: &[Point2<f64>]) -> f64 {
    // A fold from +0 (an empty `sum` of floats is -0.0).
    points
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .fold(0.0, |a, b| a + b)
}

/// Turning points and total absolute heading change (radians) of a polyline.
/// Zero-length segments are skipped.
pub fn polyline_turning(points: &[Point2<f64>]) -> (u32, f64) {
    let mut turns = 0;
    let mut total_rad = 0.0;
    let mut previous = None;
    for w in points.windows(2) {
        let v = w[1] - w[0];
        if v.norm_squared() == 0.0 {
            continue;
        }
        if let Some(p) = previous {
            let p: nalgebra::Vector2<f64> = p;
            let change = p.perp(&v).atan2(p.dot(&v)).abs();
            if change > TURN_EPS_RAD {
                turns += 1;
                total_rad += change;
            }
        }
        previous = Some(v);
    }
    (turns, total_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(v: &[(u32, u32)]) -> Vec<Cell> {
        v.iter().map(|&(x, y)| Cell::new(x, y)).collect()
    }

    #[test]
    fn straight_and_diagonal_lengths() {
        assert_eq!(path_length_cells(&cells(&[(0, 0), (3, 0)])), 3.0);
        let l = path_length_cells(&cells(&[(0, 0), (1, 1), (2, 1)]));
        assert!((l - (2f64.sqrt() + 1.0)).abs() < 1e-12);
        assert_eq!(path_length_cells(&cells(&[(4, 4)])), 0.0);
    }

    #[test]
    fn turns_count_heading_changes_only() {
        // Collinear interior points are not turns.
        assert_eq!(turning(&cells(&[(0, 0), (1, 0), (2, 0)])), (0, 0.0));
        let (n, rad) = turning(&cells(&[(0, 0), (1, 0), (2, 1), (2, 2)]));
        assert_eq!(n, 2);
        assert!((rad.to_degrees() - 90.0).abs() < 1e-9);
        // A U-turn is a 180° change.
        let (n, rad) = turning(&cells(&[(0, 0), (2, 0), (0, 0)]));
        assert_eq!(n, 1);
        assert!((rad - std::f64::consts::PI).abs() < 1e-12);
    }
}
