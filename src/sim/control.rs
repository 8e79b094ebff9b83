//! The local controller's seam: what a controller sees each tick, what it
//! answers, what the engine asks of its safety rules, and the bounds on
//! what its ticks may cost.

use crate::grid::current::CurrentField;
use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use super::colreg::Manoeuvre;
use super::field::DistanceField;
use super::path::PathTracker;
use super::vehicle::{Command, VehicleParams, VehicleState};

/// What the controller is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Following the global path.
    Tracking,
    /// A moving obstacle is on a collision course: avoiding it.
    Avoiding,
    /// No admissible command: stopping in place.
    Blocked,
    /// Recovering from a stall: turning in place towards a new path.
    Recovering,
}

/// A moving obstacle as the controller sees it at one tick: as it is, or
/// as the contact estimator has it (see [`super::estimate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Index of the obstacle in the run.
    pub obstacle: usize,
    /// Centre at the tick's time (for an obstacle still to appear at a
    /// known time, extrapolated back), m.
    pub position_m: Point2<f64>,
    pub velocity_mps: nalgebra::Vector2<f64>,
    pub radius_m: f64,
    /// Widening of the safety distance for the estimate's uncertainty
    /// (0 for an obstacle seen as it is), m.
    pub uncertainty_m: f64,
    /// For a contact whose velocity is not known yet (one position fix):
    /// how fast it may be moving, m/s (0 once known). The controller keeps
    /// clear of every place it could reach so over its horizon.
    pub speed_doubt_mps: f64,
    /// When it appears (the tick's time or before, but for a known
    /// obstacle scheduled to appear later), s.
    pub appear_at_s: f64,
    /// The vehicle stands on for it (COLREG Rule 17): its clearance does
    /// not score, but a command that meets it is still not admitted.
    pub keep_course: bool,
    /// A COLREG manoeuvre chosen to pass it is being flown: braking to a
    /// stop in its way is not the vehicle's way out, flying on is, so the
    /// wait at rest after a stop does not count it (the roll-out and the
    /// braking still do).
    pub passing: bool,
}

impl Contact {
    /// Centre at `t_s`, at constant velocity.
    pub fn position_at(&self, now_s: f64, t_s: f64) -> Point2<f64> {
        self.position_m + self.velocity_mps * (t_s - now_s)
    }
}

/// Everything the controller sees at one tick.
pub struct ControlContext<'a> {
    pub t_s: f64,
    pub state: &'a VehicleState,
    pub vehicle: &'a VehicleParams,
    pub field: &'a DistanceField,
    pub path: &'a PathTracker,
    /// The moving obstacles as the controller knows them.
    pub contacts: &'a [Contact],
    /// The current the vehicle drifts in.
    pub current: &'a CurrentField,
    pub goal: Point2<f64>,
    /// Follow the path shifted sideways by this much (positive to
    /// starboard), m: how a head-on or overtaking encounter is avoided.
    pub lateral_offset_m: f64,
    /// A COLREG manoeuvre to fly instead of the route: a course to hold,
    /// a speed not to exceed.
    pub manoeuvre: Option<Manoeuvre>,
}

/// The controller's decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    pub command: Command,
    /// Number of admissible samples.
    pub admissible: usize,
    /// The smallest moving-obstacle gap along the chosen roll-out, m (infinite without obstacles).
    pub chosen_dynamic_gap_m: f64,
    pub lookahead: Point2<f64>,
    /// The speed the route alone asks for now (slowing for corners and
    /// the goal), m/s.
    pub cruise_mps: f64,
}

/// A local controller: one command per tick, and what the engine needs to
/// know of its safety rules.
pub trait LocalController: Send + Sync {
    /// The command for this tick.
    fn compute(&mut self, ctx: &ControlContext<'_>) -> ControlOutput;

    /// Whether holding `command` now is safe by the controller's own rules
    /// (a recovery's turn in place asks before it turns).
    fn admissible(&mut self, ctx: &ControlContext<'_>, command: Command) -> bool;

    /// Clearance the controller keeps from blocked cells beyond the hull, m:
    /// static cells that come closer to the path than this replan it.
    fn static_margin_m(&self) -> f64;

    /// Surface-to-surface gap under which a moving obstacle's closest
    /// approach is an encounter, m.
    fn safety_distance_m(&self) -> f64;

    /// The work of one tick with `obstacles` moving obstacles, in the units
    /// of [`MAX_TICK_COST`]: what the server's cost bounds count.
    fn tick_cost(&self, obstacles: usize) -> u64;

    /// How far from the vehicle (m) anything can change this controller's
    /// choice: its roll-outs, its look-ahead and the clearances it scores.
    /// Beyond it, on a straight path with nothing moving near, the command
    /// stays the same from tick to tick, so a run may hold it
    /// ([`super::SimParams::hold_s`]). Infinite (the default): never held.
    fn reach_m(&self, vehicle: &VehicleParams) -> f64 {
        let _ = vehicle;
        f64::INFINITY
    }
}

/// Largest [`LocalController::tick_cost`] a run may have (about 16 ms of CPU a tick).
pub const MAX_TICK_COST: u64 = 4_000_000;

/// Largest [`LocalController::tick_cost`] per simulated second (tick cost / `dt_s`; about
/// 160 ms of CPU a simulated second).
pub const MAX_COST_PER_SIMULATED_S: f64 = 40_000_000.0;

/// Checks a run's controller cost against [`MAX_TICK_COST`] and
/// [`MAX_COST_PER_SIMULATED_S`]; the error says which bound and by how much.
pub fn check_cost(
    controller: &dyn LocalController,
    obstacles: usize,
    dt_s: f64,
) -> Result<(), String> {
    let cost = controller.tick_cost(obstacles);
    let per_s = cost as f64 / dt_s;
    if cost > MAX_TICK_COST {
        return Err(format!(
            "a tick would cost {cost} roll-out steps (surge_samples × yaw_rate_samples × \
             horizon_s / rollout_dt_s × (1 + {obstacles} obstacles)), more than the limit of \
             {MAX_TICK_COST}: use fewer samples, a shorter horizon, a longer roll-out step or \
             fewer obstacles"
        ));
    }
    if per_s > MAX_COST_PER_SIMULATED_S {
        return Err(format!(
            "a simulated second would cost {per_s:.0} roll-out steps ({cost} a tick every \
             {dt_s} s), more than the limit of {MAX_COST_PER_SIMULATED_S:.0}: use a longer \
             dt_s or a cheaper controller"
        ));
    }
    Ok(())
}
