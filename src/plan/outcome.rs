//! What a planner returns for one query, and why it found no path.

use serde::{Deserialize, Serialize};

use super::{Metrics, PlanProblem, PlannerKind};
use crate::grid::hull::{widest_route, HullMap};
use crate::grid::Cell;

/// What a planner returns for one query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanOutcome {
    pub planner: PlannerKind,
    pub found: bool,
    /// Waypoints from start to goal (smoothed where smoothing is on).
    pub path: Vec<Cell>,
    /// The cell-by-cell search path from start to goal.
    pub raw_path: Vec<Cell>,
    pub metrics: Metrics,
    /// The expanded cells, when asked for (`return_expanded`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expanded: Option<Vec<Cell>>,
    /// Why nothing was found (only when `found` is false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_path: Option<NoPath>,
}

/// Why a planner found no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoPathReason {
    /// Not even a point can get from start to goal: they are in different
    /// parts of the map.
    Unreachable,
    /// A point could get there, but every route is narrower than the hull
    /// needs (or the hull does not fit at the start or the goal).
    TooNarrow,
    /// The hull could get there in still water, but no route makes
    /// headway against the current at the cruise speed.
    CurrentTooStrong,
}

/// The explanation of a `found: false` result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoPath {
    pub reason: NoPathReason,
    /// Clearance the hull needs: its radius plus the safety margin, m.
    pub required_clearance_m: f64,
    /// The clearance of the widest point route (the largest that some route
    /// keeps along its whole length), m; `null` when `unreachable`.
    pub best_clearance_m: Option<f64>,
    /// Where that widest route is narrowest; `null` when `unreachable`.
    pub narrowest: Option<Cell>,
    /// The same, in words.
    pub detail: String,
}

impl NoPath {
    /// A route exists, but the current sweeps the vehicle off every one.
    pub fn current_too_strong(problem: &PlanProblem<'_>) -> Self {
        let options = problem.options;
        let max_mps = options
            .current
            .as_deref()
            .map_or(0.0, |c| c.max_speed_mps());
        Self {
            reason: NoPathReason::CurrentTooStrong,
            required_clearance_m: options.required_clearance_m(),
            best_clearance_m: None,
            narrowest: None,
            detail: format!(
                "no route from {} to {} makes headway at {} m/s through the water: the \
                 current (up to {max_mps:.2} m/s) is too strong somewhere on every one",
                problem.start, problem.goal, options.cruise_speed_mps
            ),
        }
    }

    /// Explains why no path joins `start` and `goal` for the options' hull.
    /// `hull` is a configuration space already built for this grid (any
    /// radius: every one holds the centre clearances of all free cells);
    /// without one, the point's is built when the explanation needs it.
    pub fn explain(problem: &PlanProblem<'_>, hull: Option<&HullMap>) -> Self {
        let r = problem.resolution_m;
        let required_m = problem.options.required_clearance_m();
        let widest = if problem.grid.connected(problem.start, problem.goal) {
            let built;
            let map = match hull {
                Some(h) => h,
                None => {
                    built = problem.options.hull_map(problem.grid, r);
                    &built
                }
            };
            widest_route(problem.grid, map, problem.start, problem.goal)
        } else {
            None
        };
        match widest {
            None => Self {
                reason: NoPathReason::Unreachable,
                required_clearance_m: required_m,
                best_clearance_m: None,
                narrowest: None,
                detail: format!(
                    "the goal {} is not reachable from the start {}: obstacles separate them",
                    problem.goal, problem.start
                ),
            },
            Some((best_cells, at)) => {
                let best_m = best_cells * r;
                Self {
                    reason: NoPathReason::TooNarrow,
                    required_clearance_m: required_m,
                    best_clearance_m: Some(best_m),
                    narrowest: Some(at),
                    detail: format!(
                        "too narrow for the hull: it needs {required_m:.2} m of clearance \
                         (radius {:.2} m + margin {:.2} m), but the widest route keeps only \
                         {best_m:.2} m, at cell {at}",
                        problem.options.vehicle_radius_m, problem.options.safety_margin_m
                    ),
                }
            }
        }
    }
}
