//! The options of one planning query.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::own::OwnValues;
use super::travel::{Objective, PowerModel, Travel, DEFAULT_CRUISE_SPEED_MPS};
use crate::budget::{Budget, Stopped};
use crate::grid::current::CurrentField;
use crate::grid::hull::HullMap;
use crate::grid::Grid;

/// The still water, for queries without a current.
static STILL_WATER: CurrentField = CurrentField::Uniform(nalgebra::Vector2::new(0.0, 0.0));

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

/// Per-query options: those every planner reads, then each planner's own
/// (in its own type, in its own file).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    pub heuristic: Heuristic,
    /// Smooth the path; `None`: each planner's default (classic A* and JPS
    /// raw, improved A* and Theta* smoothed).
    pub smoothing: Option<bool>,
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
    /// The values of the options planners own (declared in each
    /// planner's file, see [`super::own`]).
    pub own: OwnValues,
    /// What the planners minimise.
    pub objective: Objective,
    /// The water's motion (`None`: still water).
    pub current: Option<Arc<CurrentField>>,
    /// Speed through the water at which times are predicted, m/s.
    pub cruise_speed_mps: f64,
    /// The power model energies are predicted with.
    pub power: PowerModel,
}

impl PlanOptions {
    /// The clearance every cell and step of a path keeps, m: the hull's
    /// radius plus the safety margin.
    pub fn required_clearance_m(&self) -> f64 {
        self.vehicle_radius_m + self.safety_margin_m
    }

    /// How long paths take at the cruise speed in this query's current.
    pub fn travel(&self, resolution_m: f64) -> Travel<'_> {
        Travel {
            field: self.current.as_deref().unwrap_or(&STILL_WATER),
            speed_mps: self.cruise_speed_mps,
            resolution_m,
        }
    }

    /// The travel a search must minimise the time of: with the time
    /// objective in a current (in still water time is length over speed,
    /// and the distance search already minimises it).
    pub fn timed(&self, resolution_m: f64) -> Option<Travel<'_>> {
        self.minimises_time_in_current()
            .then(|| self.travel(resolution_m))
    }

    /// Whether the objective is time and the water moves.
    pub fn minimises_time_in_current(&self) -> bool {
        let moving = self.current.as_deref().is_some_and(|c| !c.is_still());
        self.objective == Objective::Time && moving
    }

    /// The configuration space these options plan on (on a grid of
    /// `resolution_m` cells): the hull plus margin, its centre clearances
    /// exact as far out as the soft cost reads them.
    pub fn hull_map(&self, grid: &Grid, resolution_m: f64) -> Arc<HullMap> {
        self.hull_map_within(grid, resolution_m, &Budget::unlimited())
            .expect("an unlimited budget never stops")
    }

    /// [`PlanOptions::hull_map`] within a request's budget.
    pub fn hull_map_within(
        &self,
        grid: &Grid,
        resolution_m: f64,
        budget: &Budget,
    ) -> Result<Arc<HullMap>, Stopped> {
        let radius_cells = self.required_clearance_m() / resolution_m;
        grid.hull_within(
            radius_cells,
            radius_cells + self.clearance_decay_m.max(0.0) / resolution_m,
            budget,
        )
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            heuristic: Heuristic::Euclidean,
            smoothing: None,
            clearance_m: 0.0,
            return_expanded: false,
            vehicle_radius_m: 0.0,
            safety_margin_m: 0.0,
            clearance_weight: 0.0,
            clearance_decay_m: DEFAULT_CLEARANCE_DECAY_M,
            own: OwnValues::default(),
            objective: Objective::Distance,
            current: None,
            cruise_speed_mps: DEFAULT_CRUISE_SPEED_MPS,
            power: PowerModel::default(),
        }
    }
}
