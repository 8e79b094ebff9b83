//! The options of one planning query.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::grid::hull::HullMap;
use crate::grid::Grid;

/// Default lower clamp of the obstacle rate `P` in `w = 1 − ln P`
/// (`w ≤ 1 + ln 20 ≈ 4.0`).
pub const DEFAULT_MIN_OBSTACLE_RATE: f64 = 0.05;

/// Default distance over which the soft clearance cost falls to zero, m.
pub const DEFAULT_CLEARANCE_DECAY_M: f64 = 1.0;

/// Distance estimate to the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heuristic {
    /// Straight-line distance (the paper's choice).
    #[default]
    Euclidean,
    /// Exact distance on an empty 8-connected grid: tighter, fewer expansions.
    Octile,
}

/// Per-query options, shared by both planners where they apply.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    pub heuristic: Heuristic,
    /// Classic A* only: allow a diagonal past one blocked orthogonal cell
    /// (the paper's "traditional A*"). Improved A* never cuts corners.
    pub allow_corner_cutting: bool,
    /// Smooth the path; `None` follows the paper (classic raw, improved smoothed).
    pub smoothing: Option<bool>,
    /// Improved A* only: use this `w` instead of `1 − ln P`.
    pub heuristic_weight: Option<f64>,
    /// Improved A* only: lower clamp of `P`, in `(0, 1]`.
    pub min_obstacle_rate: f64,
    /// Smoothing keeps shortcuts at least this far from blocked cells, in metres.
    pub clearance_m: f64,
    /// Return the cells the search expanded (of the last pass when improved
    /// A* fell back to eight directions).
    pub return_expanded: bool,
    /// Plan for a round hull of this radius, m (0: the paper's point robot).
    pub vehicle_radius_m: f64,
    /// Clearance kept beyond the hull's radius, m.
    pub safety_margin_m: f64,
    /// Soft clearance cost: extra cost per metre of path at the required
    /// clearance, falling linearly to zero `clearance_decay_m` further out
    /// (0: off).
    pub clearance_weight: f64,
    /// Distance beyond the required clearance over which the soft cost
    /// falls to zero, m.
    pub clearance_decay_m: f64,
}

impl PlanOptions {
    /// The clearance every cell and step of a path keeps, m: the hull's
    /// radius plus the safety margin.
    pub fn required_clearance_m(&self) -> f64 {
        self.vehicle_radius_m + self.safety_margin_m
    }

    /// The configuration space these options plan on (on a grid of
    /// `resolution_m` cells): the hull plus margin, its centre clearances
    /// exact as far out as the soft cost reads them.
    pub fn hull_map(&self, grid: &Grid, resolution_m: f64) -> Arc<HullMap> {
        let radius_cells = self.required_clearance_m() / resolution_m;
        grid.hull(
            radius_cells,
            radius_cells + self.clearance_decay_m.max(0.0) / resolution_m,
        )
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            heuristic: Heuristic::Euclidean,
            allow_corner_cutting: false,
            smoothing: None,
            heuristic_weight: None,
            min_obstacle_rate: DEFAULT_MIN_OBSTACLE_RATE,
            clearance_m: 0.0,
            return_expanded: false,
            vehicle_radius_m: 0.0,
            safety_margin_m: 0.0,
            clearance_weight: 0.0,
            clearance_decay_m: DEFAULT_CLEARANCE_DECAY_M,
        }
    }
}
