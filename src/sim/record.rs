//! What a run produces: its events, trajectory samples and summary, and
//! how a budget stopped it.

use serde::{Deserialize, Serialize};

use super::colreg::{Action, ColregRecord, Role, Trigger};
use super::control::Mode;
use super::obstacles::{Encounter, Xy};
use crate::grid::Cell;

/// Kinds of mission events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A moving obstacle is predicted to pass closer than the safety distance.
    Encounter,
    /// A COLREG action began or ended: a stand-on vessel's trigger, a
    /// manoeuvre renewed, the route resumed.
    ColregAction,
    /// The controller started avoiding (the first active encounter).
    AvoidanceStarted,
    /// No encounter is active any more.
    AvoidanceCleared,
    /// Static cells were added.
    StaticAdded,
    /// A new global plan: a new static obstacle blocked the remaining path,
    /// the current changed, or (at t = 0) the route planned for distance
    /// made no headway against the current.
    Replanned,
    /// A replan found no path; the vehicle keeps its old path.
    ReplanFailed,
    /// A moving obstacle was added or removed during the run.
    ObstacleAdded,
    ObstacleRemoved,
    /// The client changed the current (a forecast update).
    CurrentChanged,
    GoalReached,
    Collision,
    Timeout,
    /// The first plan found no path: the mission cannot start.
    NoPath,
    /// No progress along the path for `stall_time_s`.
    Stalled,
    /// A recovery began: a replan around the stalled area, then a turn in place.
    RecoveryStarted,
    /// The client stopped the run.
    Stopped,
}

/// One mission event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimEvent {
    /// The event's number in its mission, from 1, with no gaps: a client
    /// that has seen up to `seq` asks for what follows it.
    pub seq: u64,
    pub t_s: f64,
    pub kind: EventKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter: Option<Encounter>,
    /// For `encounter` and `colreg_action`: the COLREG role.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<Role>,
    /// ... the action taken.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action: Option<Action>,
    /// ... and the values it was decided on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trigger: Option<Trigger>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<Vec<Cell>>,
    /// For `replanned`: the new global plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replan: Option<ReplanInfo>,
    /// For `no_path` (and a failed recovery): why no path exists.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_path: Option<crate::plan::NoPath>,
    /// The vehicle's position when it happened.
    pub position_m: Xy,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

/// The new global plan of a `replanned` event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplanInfo {
    /// Waypoints (cells) from the vehicle's cell to the goal.
    pub path: Vec<Cell>,
    pub path_length_m: f64,
    pub expanded_nodes: u64,
    pub planning_time_ms: f64,
}

impl ReplanInfo {
    /// What an event tells of a new plan: its waypoints and what it cost.
    pub fn of(path: Vec<Cell>, metrics: &crate::plan::Metrics) -> Self {
        Self {
            path,
            path_length_m: metrics.path_length_m,
            expanded_nodes: metrics.expanded_nodes,
            planning_time_ms: metrics.planning_time_ms,
        }
    }
}

/// One trajectory sample, in the grid frame (as everything in a
/// simulation): metres from the grid's top-left corner, x along the
/// columns, y down the rows, headings from +x towards +y. The wire's
/// endpoints and `path_m` use the map frame (y up) instead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    pub t_s: f64,
    /// Grid frame: metres from the grid's left edge.
    pub x_m: f64,
    /// Grid frame: metres from the grid's top edge, down the rows.
    pub y_m: f64,
    pub heading_rad: f64,
    pub surge_mps: f64,
    pub yaw_rate_radps: f64,
    pub commanded_surge_mps: f64,
    pub commanded_yaw_rate_radps: f64,
    /// Heading of the global path segment being followed.
    pub planned_heading_rad: f64,
    /// Distance from the vehicle to the global path.
    pub cross_track_error_m: f64,
    pub mode: Mode,
}

/// A moving obstacle's state at one instant, as sent to clients: its true
/// motion, and the controller's estimate of it where it has one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleStateView {
    pub id: String,
    /// Where it truly is (for a `reported` contact: its latest report,
    /// moved on), m.
    pub position_m: Xy,
    pub velocity_mps: Xy,
    pub radius_m: f64,
    /// The contact estimator's picture of it (absent when the controller
    /// sees it as it is, or does not see it yet).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimate: Option<EstimateView>,
    /// Its COLREG role, while an encounter with it is active.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub role: Option<Role>,
    /// Whether the simulation knows it only from a client's track updates.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub reported: bool,
}

/// A contact's estimate, as sent to clients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimateView {
    pub position_m: Xy,
    pub velocity_mps: Xy,
    /// The position's 1σ ellipse: semi-axes (m) and the major axis's
    /// angle from +x towards +y (rad).
    pub sigma_major_m: f64,
    pub sigma_minor_m: f64,
    pub sigma_angle_rad: f64,
    /// How much the safety distance is widened for it (`sigmas` × the
    /// major semi-axis), m.
    pub uncertainty_m: f64,
    /// Fixes taken, and the time of the last, s.
    pub fixes: u32,
    pub last_fix_s: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    GoalReached,
    Collision,
    Timeout,
    NoPath,
    /// Stalled, and every recovery failed.
    Stalled,
    Stopped,
}

/// The mission metrics (the paper's Tables III–IV and more).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSummary {
    pub total_time_s: f64,
    pub distance_travelled_m: f64,
    /// Energy drawn by the vehicle's power model (hotel load plus drag
    /// power at each tick's speed through the water), kJ.
    pub energy_used_kj: f64,
    /// Turning points of the travelled path (simplified to 0.2 m first).
    pub turning_points: u32,
    pub turning_angle_deg: f64,
    /// Smallest surface-to-surface gap to any obstacle, static or moving, m.
    pub min_clearance_m: f64,
    /// Smallest surface-to-surface gap to a moving obstacle, m (`null` without any).
    pub min_obstacle_clearance_m: Option<f64>,
    /// Largest distance from the vehicle to the global path, m.
    pub max_cross_track_error_m: f64,
    pub encounters: u32,
    pub replans: u32,
    /// Times the vehicle stalled (each followed by a recovery while attempts remain).
    pub stalls: u32,
    /// Planning time of the first plan and every replan, ms.
    pub planning_time_ms: f64,
    /// Nodes expanded by the first plan and every replan.
    pub expanded_nodes: u64,
    /// Ticks run on a held command, the controller not asked (see
    /// `SimParams::hold_s`; 0 without holds).
    #[serde(default)]
    pub held_ticks: u64,
    pub reached_goal: bool,
    pub collided: bool,
    pub end_reason: Option<EndReason>,
    /// The COLREG report: every encounter's role, action, closest approach
    /// and whether it complied, in the order they ended.
    #[serde(default)]
    pub colreg: Vec<ColregRecord>,
}

/// A simulation stopped by its budget, and how far it had got.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct SimStopped {
    pub stopped: crate::plan::Stopped,
    /// Simulated time reached, s.
    pub t_s: f64,
    pub ticks: u64,
}

impl SimStopped {
    fn describe(&self) -> String {
        match self.stopped {
            crate::plan::Stopped::DeadlineExceeded { deadline_ms, .. } if self.ticks == 0 => {
                format!(
                    "the simulation exceeded its deadline of {deadline_ms} ms while planning its \
                     route, before its first tick"
                )
            }
            crate::plan::Stopped::DeadlineExceeded { deadline_ms, .. } => format!(
                "the simulation exceeded its deadline of {deadline_ms} ms after {:.1} s of simulated time ({} ticks)",
                self.t_s, self.ticks
            ),
            crate::plan::Stopped::Cancelled { .. } => format!(
                "the simulation was cancelled after {:.1} s of simulated time ({} ticks)",
                self.t_s, self.ticks
            ),
        }
    }
}
