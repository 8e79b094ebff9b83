//! What a run needs: the validated setup and the engine's settings, every
//! one with a documented default.

use serde::{Deserialize, Serialize};

use super::colreg::ColregParams;
use super::dwa::DwaParams;
use super::estimate::{EstimatorParams, Sensing};
use super::obstacles::MovingObstacle;
use super::vehicle::VehicleParams;
use crate::grid::current::CurrentField;
use crate::grid::{Cell, Grid};
use crate::plan::{PlanOptions, PlannerKind};

/// Engine settings of one run; every field has a documented default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Physics and control step, s.
    pub dt_s: f64,
    /// The run ends with `timeout` at this simulated time, s.
    pub max_time_s: f64,
    /// The goal counts as reached within this distance of its cell centre, m.
    pub goal_tolerance_m: f64,
    /// Encounters whose closest approach lies further ahead than this are ignored, s.
    pub encounter_horizon_s: f64,
    /// Keep every n-th tick in the trajectory (the last one always).
    pub sample_every: u32,
    /// The vehicle has stalled when it has not made `stall_progress_m` of
    /// progress along the path within this time, s.
    pub stall_time_s: f64,
    /// Progress along the path that counts as moving on, m.
    pub stall_progress_m: f64,
    /// Recoveries (replan around the stalled area, turn in place) tried
    /// before the run ends `stalled`.
    pub max_recoveries: u32,
    /// Longest the controller's command is held while nothing is near, s
    /// (the vehicle model still steps every `dt_s`); 0: the controller is
    /// asked every tick, as in the paper. See `hold`.
    #[serde(default)]
    pub hold_s: f64,
    /// How every obstacle without its own `sensing` is sensed (`None`:
    /// the controller sees those as they are).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<Sensing>,
    /// The contact estimator's settings.
    #[serde(default)]
    pub estimator: EstimatorParams,
    /// The COLREG behaviour's settings.
    #[serde(default)]
    pub colreg: ColregParams,
}

/// Default [`SimParams::stall_time_s`], s.
pub const DEFAULT_STALL_TIME_S: f64 = 15.0;
/// Default [`SimParams::stall_progress_m`], m.
pub const DEFAULT_STALL_PROGRESS_M: f64 = 0.5;
/// Default [`SimParams::max_recoveries`].
pub const DEFAULT_MAX_RECOVERIES: u32 = 3;
/// Default clearance a simulated vehicle's plan keeps beyond its hull, m.
pub const DEFAULT_SAFETY_MARGIN_M: f64 = 0.1;
/// Default soft clearance cost of a simulated vehicle's plan.
pub const DEFAULT_CLEARANCE_WEIGHT: f64 = 5.0;
impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt_s: 0.1,
            max_time_s: 600.0,
            goal_tolerance_m: 0.5,
            encounter_horizon_s: 20.0,
            sample_every: 1,
            stall_time_s: DEFAULT_STALL_TIME_S,
            stall_progress_m: DEFAULT_STALL_PROGRESS_M,
            max_recoveries: DEFAULT_MAX_RECOVERIES,
            hold_s: 0.0,
            sensing: None,
            estimator: EstimatorParams::default(),
            colreg: ColregParams::default(),
        }
    }
}

/// Cells that become blocked at a given time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticEvent {
    pub at_s: f64,
    pub cells: Vec<Cell>,
}

/// Everything a run needs, validated.
#[derive(Debug, Clone)]
pub struct SimSetup {
    pub grid: Grid,
    pub start: Cell,
    pub goal: Cell,
    pub resolution_m: f64,
    /// Initial heading; `None`: along the first segment of the plan.
    pub start_heading_rad: Option<f64>,
    pub vehicle: VehicleParams,
    pub dwa: DwaParams,
    /// The global planner of the first plan and every replan.
    pub planner: PlannerKind,
    /// Options of those plans.
    pub plan_options: PlanOptions,
    pub obstacles: Vec<MovingObstacle>,
    pub static_events: Vec<StaticEvent>,
    /// The water's motion (still by default): the vehicle drifts with it.
    pub current: CurrentField,
    pub params: SimParams,
}
