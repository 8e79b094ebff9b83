//! The AUV mission simulation: a global improved-A* plan followed by the DWA
//! controller on the planar vehicle model, with moving obstacles (and their
//! encounter analysis), static obstacles added mid-run (and replanning), and
//! the paper's mission metrics. Fixed time step, no wall clock: the same
//! setup gives the same trajectory bit for bit.

pub mod dwa;
/// The distance field lives with the grid (the planners use it too).
pub use crate::grid::field;
pub mod obstacles;
pub mod path;
pub mod vehicle;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::grid::los::centre;
use crate::grid::{Cell, Grid};
use crate::plan::{
    metrics, Budget, GlobalPlanner, ImprovedAStar, PlanOptions, PlanOutcome, PlanProblem, Workspace,
};
use dwa::{ControlContext, Dwa, DwaParams, LocalController, Mode};
use field::DistanceField;
use obstacles::{analyse, Encounter, EncounterKind, MovingObstacle, Xy};
use path::PathTracker;
use vehicle::{Command, VehicleParams, VehicleState};

/// Bytes a simulation holds per grid cell, at most: the grid, its
/// distance field, the hull's configuration space and the planner's
/// workspace, as measured on open and maze-like maps up to 2048 × 2048
/// (the abuse tests check the bound against the server's RSS).
pub const BYTES_PER_CELL: usize = 40;
/// Bytes a simulation holds whatever its map.
const MEMORY_FIXED_BYTES: usize = 128 * 1024;
/// Bytes one moving obstacle holds, with its track.
const OBSTACLE_BYTES: usize = 4096;

/// Tolerance of the trail simplification before its turning points are
/// counted, m: wobbles smaller than this are not turns.
pub const TRAIL_SIMPLIFY_TOLERANCE_M: f64 = 0.2;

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
/// Cells around a stall point the recovery plan avoids, m (radius).
pub const STALL_AREA_RADIUS_M: f64 = 1.0;
/// Heading error below which the turn in place of a recovery ends, rad.
pub const RECOVERY_ALIGNED_RAD: f64 = 0.15;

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
    /// Options of the improved-A* plans (the first and every replan).
    pub plan_options: PlanOptions,
    pub obstacles: Vec<MovingObstacle>,
    pub static_events: Vec<StaticEvent>,
    pub params: SimParams,
}

/// Kinds of mission events.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A moving obstacle is predicted to pass closer than the safety distance.
    Encounter,
    /// The controller started avoiding (the first active encounter).
    AvoidanceStarted,
    /// No encounter is active any more.
    AvoidanceCleared,
    /// Static cells were added.
    StaticAdded,
    /// A new static obstacle blocked the remaining path: a new global plan.
    Replanned,
    /// A replan found no path; the vehicle keeps its old path.
    ReplanFailed,
    /// A moving obstacle was added or removed during the run.
    ObstacleAdded,
    ObstacleRemoved,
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
    pub t_s: f64,
    pub kind: EventKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter: Option<Encounter>,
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

/// One trajectory sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    pub t_s: f64,
    pub x_m: f64,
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

pub use obstacles::ObstacleStateView as ObstacleState;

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
    pub reached_goal: bool,
    pub collided: bool,
    pub end_reason: Option<EndReason>,
}

/// An encounter being avoided.
#[derive(Debug, Clone)]
struct ActiveEncounter {
    id: String,
    /// Path offset this encounter asks for (0 for crossings, which the DWA
    /// handles by slowing or steering), m.
    offset_m: f64,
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

/// A running mission.
pub struct Simulation {
    grid: Grid,
    resolution_m: f64,
    field: DistanceField,
    goal_cell: Cell,
    goal: Point2<f64>,
    vehicle: VehicleParams,
    controller: Dwa,
    plan_options: PlanOptions,
    params: SimParams,
    plan: PlanOutcome,
    tracker: PathTracker,
    state: VehicleState,
    command: Command,
    mode: Mode,
    t_s: f64,
    tick: u64,
    obstacles: Vec<MovingObstacle>,
    pending_static: Vec<StaticEvent>,
    active_encounters: Vec<ActiveEncounter>,
    events: Vec<SimEvent>,
    trajectory: Vec<TrajectorySample>,
    trail: Vec<Point2<f64>>,
    end: Option<EndReason>,
    distance_m: f64,
    min_clearance_m: f64,
    min_obstacle_clearance_m: f64,
    max_cte_m: f64,
    encounters: u32,
    replans: u32,
    planning_time_ms: f64,
    expanded_nodes: u64,
    workspace: Workspace,
    /// Progress along the current path at the last time it grew by
    /// `stall_progress_m`, and that time.
    progress_mark: (f64, f64),
    stalls: u32,
    /// Cells the recovery plans keep out of (the stalled areas so far).
    stall_cells: Vec<Cell>,
    /// Turning in place towards the new path after a recovery replan.
    recovering: bool,
}

impl Simulation {
    /// Plans the global path and places the vehicle at the start.
    /// An upper bound on the memory this simulation holds, and may grow to
    /// by the end of its run, in bytes: its maps and the planner's workspace
    /// ([`BYTES_PER_CELL`] a grid cell), the trajectory and the trail filled
    /// to the run's limits, the obstacles and the static cells still to come.
    pub fn memory_bound_bytes(&self) -> usize {
        let cells = self.grid.width() as usize * self.grid.height() as usize;
        let ticks = (self.params.max_time_s / self.params.dt_s).ceil() as usize + 1;
        let samples = ticks / self.params.sample_every.max(1) as usize + 1;
        MEMORY_FIXED_BYTES
            + cells * BYTES_PER_CELL
            + samples * std::mem::size_of::<TrajectorySample>()
            + ticks * std::mem::size_of::<Point2<f64>>()
            + self.obstacles.len() * OBSTACLE_BYTES
            + self
                .pending_static
                .iter()
                .map(|e| e.cells.len() * std::mem::size_of::<Cell>())
                .sum::<usize>()
    }

    pub fn new(setup: SimSetup) -> Self {
        Self::new_within(setup, &Budget::unlimited()).expect("no budget: plans always finish")
    }

    /// [`Simulation::new`], with the first plan under `budget`: `Err` when
    /// it stops the plan (a deadline, a cancel).
    pub fn new_within(setup: SimSetup, budget: &Budget) -> Result<Self, SimStopped> {
        let SimSetup {
            grid,
            start,
            goal,
            resolution_m,
            start_heading_rad,
            vehicle,
            dwa,
            plan_options,
            obstacles,
            mut static_events,
            params,
        } = setup;
        static_events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        let field = DistanceField::new(&grid, resolution_m);
        let mut workspace = Workspace::new();
        let plan = {
            let problem = PlanProblem {
                grid: &grid,
                start,
                goal,
                resolution_m,
                options: &plan_options,
            };
            ImprovedAStar
                .plan(&problem, &mut workspace, budget)
                .map_err(|e| match e {
                    crate::plan::PlanError::Stopped(stopped) => SimStopped {
                        stopped,
                        t_s: 0.0,
                        ticks: 0,
                    },
                    endpoint => panic!("a validated setup has valid endpoints: {endpoint}"),
                })?
        };
        let to_world = |c: Cell| centre(c) * resolution_m;
        let points: Vec<Point2<f64>> = plan.path.iter().map(|&c| to_world(c)).collect();
        let start_point = to_world(start);
        let tracker = tracker_on(
            &grid,
            resolution_m,
            if points.is_empty() {
                vec![start_point]
            } else {
                points
            },
        );
        let heading = start_heading_rad.unwrap_or_else(|| tracker.heading_rad());
        let state = VehicleState::at_rest(start_point, heading);
        let mut sim = Self {
            field,
            goal_cell: goal,
            goal: to_world(goal),
            vehicle,
            controller: Dwa::new(dwa),
            params,
            planning_time_ms: plan.metrics.planning_time_ms,
            expanded_nodes: plan.metrics.expanded_nodes,
            plan,
            tracker,
            state,
            command: Command::default(),
            mode: Mode::Tracking,
            t_s: 0.0,
            tick: 0,
            obstacles,
            pending_static: static_events,
            active_encounters: Vec::new(),
            events: Vec::new(),
            trajectory: Vec::new(),
            trail: vec![start_point],
            end: None,
            distance_m: 0.0,
            min_clearance_m: f64::INFINITY,
            min_obstacle_clearance_m: f64::INFINITY,
            max_cte_m: 0.0,
            encounters: 0,
            replans: 0,
            workspace,
            grid,
            resolution_m,
            plan_options,
            progress_mark: (0.0, 0.0),
            stalls: 0,
            stall_cells: Vec::new(),
            recovering: false,
        };
        sim.record_sample();
        if !sim.plan.found {
            let no_path = sim.plan.no_path.clone();
            let detail = no_path.as_ref().map_or_else(
                || "no path from start to goal".to_string(),
                |n| n.detail.clone(),
            );
            sim.finish(EventKind::NoPath, EndReason::NoPath, Some(detail));
            if let Some(ev) = sim.events.last_mut() {
                ev.no_path = no_path;
            }
        }
        Ok(sim)
    }

    /// The first global plan.
    pub fn plan(&self) -> &PlanOutcome {
        &self.plan
    }

    /// The global path being followed now (world points).
    pub fn current_path(&self) -> &[Point2<f64>] {
        self.tracker.points()
    }

    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn state(&self) -> &VehicleState {
        &self.state
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn is_finished(&self) -> bool {
        self.end.is_some()
    }

    pub fn end_reason(&self) -> Option<EndReason> {
        self.end
    }

    /// Every event so far, in order.
    pub fn events(&self) -> &[SimEvent] {
        &self.events
    }

    /// The recorded trajectory samples (every `sample_every`-th tick).
    pub fn trajectory(&self) -> &[TrajectorySample] {
        &self.trajectory
    }

    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    pub fn vehicle_params(&self) -> &VehicleParams {
        &self.vehicle
    }

    pub fn dwa_params(&self) -> &DwaParams {
        &self.controller.params
    }

    pub fn sim_params(&self) -> &SimParams {
        &self.params
    }

    /// The moving obstacles present now.
    pub fn obstacle_states(&self) -> Vec<ObstacleState> {
        self.obstacles
            .iter()
            .filter(|o| o.present(self.t_s))
            .map(|o| ObstacleState {
                id: o.id.clone(),
                position_m: o.position_at(self.t_s).into(),
                velocity_mps: o.velocity_mps,
                radius_m: o.radius_m,
            })
            .collect()
    }

    /// The current sample (as it would be recorded now).
    pub fn current_sample(&self) -> TrajectorySample {
        TrajectorySample {
            t_s: self.t_s,
            x_m: self.state.x_m,
            y_m: self.state.y_m,
            heading_rad: self.state.heading_rad,
            surge_mps: self.state.surge_mps,
            yaw_rate_radps: self.state.yaw_rate_radps,
            commanded_surge_mps: self.command.surge_mps,
            commanded_yaw_rate_radps: self.command.yaw_rate_radps,
            planned_heading_rad: self.tracker.heading_rad(),
            cross_track_error_m: self.tracker.distance_to(self.state.position()),
            mode: self.mode,
        }
    }

    fn record_sample(&mut self) {
        self.trajectory.push(self.current_sample());
    }

    fn event(&mut self, kind: EventKind) -> &mut SimEvent {
        self.events.push(SimEvent {
            t_s: self.t_s,
            kind,
            obstacle_id: None,
            encounter: None,
            cells: None,
            replan: None,
            no_path: None,
            position_m: self.state.position().into(),
            detail: None,
        });
        self.events.last_mut().expect("just pushed")
    }

    fn finish(&mut self, kind: EventKind, reason: EndReason, detail: Option<String>) {
        if self.end.is_none() {
            self.event(kind).detail = detail;
            self.end = Some(reason);
            if self.trajectory.last().is_none_or(|s| s.t_s != self.t_s) {
                self.record_sample();
            }
        }
    }

    /// Adds a moving obstacle; it takes effect at the next tick. Ids are unique.
    pub fn add_obstacle(&mut self, obstacle: MovingObstacle) -> Result<(), String> {
        if self.obstacles.iter().any(|o| o.id == obstacle.id) {
            return Err(format!(
                "an obstacle with id {:?} already exists",
                obstacle.id
            ));
        }
        self.event(EventKind::ObstacleAdded).obstacle_id = Some(obstacle.id.clone());
        self.obstacles.push(obstacle);
        Ok(())
    }

    /// Removes a moving obstacle by id.
    pub fn remove_obstacle(&mut self, id: &str) -> Result<(), String> {
        let before = self.obstacles.len();
        self.obstacles.retain(|o| o.id != id);
        if self.obstacles.len() == before {
            return Err(format!("no obstacle with id {id:?}"));
        }
        self.active_encounters.retain(|a| a.id != id);
        self.event(EventKind::ObstacleRemoved).obstacle_id = Some(id.to_string());
        Ok(())
    }

    /// Number of moving obstacles (present or still to appear).
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Blocks cells now (they take effect at the next tick); replans if they block the path.
    pub fn add_static(&mut self, cells: Vec<Cell>) {
        self.apply_static(cells);
    }

    /// Ends the run at the client's request.
    pub fn stop(&mut self) {
        self.finish(EventKind::Stopped, EndReason::Stopped, None);
    }

    fn apply_static(&mut self, cells: Vec<Cell>) {
        let pos = self.state.position();
        let r = self.resolution_m;
        let reach = self.vehicle.radius_m;
        let (mut added, mut skipped) = (Vec::new(), Vec::new());
        for c in cells {
            if !self.grid.contains(i64::from(c.x), i64::from(c.y)) || !self.grid.is_free(c) {
                continue;
            }
            // A cell may not appear on top of the vehicle or on the goal.
            let (x0, y0) = (f64::from(c.x) * r, f64::from(c.y) * r);
            let dx = (x0 - pos.x).max(pos.x - (x0 + r)).max(0.0);
            let dy = (y0 - pos.y).max(pos.y - (y0 + r)).max(0.0);
            if dx.hypot(dy) < reach || c == self.goal_cell {
                skipped.push(c);
                continue;
            }
            self.grid.set_blocked(c, true);
            added.push(c);
        }
        if added.is_empty() && skipped.is_empty() {
            return;
        }
        let ev = self.event(EventKind::StaticAdded);
        ev.cells = Some(added.clone());
        if !skipped.is_empty() {
            ev.detail = Some(format!(
                "skipped {} cell(s) under the vehicle or on the goal: {skipped:?}",
                skipped.len()
            ));
        }
        if added.is_empty() {
            return;
        }
        self.field = DistanceField::new(&self.grid, self.resolution_m);
        if self.path_blocked(&added) {
            self.replan(added, &[]);
        } else {
            let clearances = segment_clearances_m(&self.grid, r, self.tracker.points());
            self.tracker.set_segment_clearances(clearances);
        }
    }

    /// Whether any of the cells comes within the hull radius plus margin of the remaining path.
    fn path_blocked(&self, cells: &[Cell]) -> bool {
        let r = self.resolution_m;
        let reach = (self.vehicle.radius_m + self.controller.params.static_margin_m) / r;
        let remaining: Vec<Point2<f64>> = self.tracker.remaining().iter().map(|p| p / r).collect();
        remaining.windows(2).any(|w| {
            cells
                .iter()
                .any(|&c| crate::grid::los::segment_cell_distance(w[0], w[1], c) < reach)
        })
    }

    /// The cell a replan starts from: the vehicle's own cell or the nearest
    /// one around it the hull may stand on.
    fn replan_start(&self, grid: &Grid) -> Option<Cell> {
        let r = self.resolution_m;
        let pos = self.state.position();
        let hull = self.plan_options.hull_map(grid, r);
        let (cx, cy) = ((pos.x / r).floor() as i64, (pos.y / r).floor() as i64);
        let mut best: Option<(f64, Cell)> = None;
        for y in cy - 2..=cy + 2 {
            for x in cx - 2..=cx + 2 {
                if !grid.contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                if !hull.traversable(grid, c) {
                    continue;
                }
                let d = (centre(c) * r - pos).norm();
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Plans from the vehicle to the goal, keeping out of `avoid` (cells
    /// away from the vehicle and the goal), and follows the new path.
    /// `cells` are the static cells that caused it, for the event.
    fn replan(&mut self, cells: Vec<Cell>, avoid: &[Cell]) -> bool {
        let r = self.resolution_m;
        let penalised;
        let grid = if avoid.is_empty() {
            &self.grid
        } else {
            let mut g = self.grid.clone();
            let pos = self.state.position();
            for &c in avoid {
                let keep = (centre(c) * r - pos).norm() < 1.5 * r || c == self.goal_cell;
                if !keep {
                    g.set_blocked(c, true);
                }
            }
            penalised = g;
            &penalised
        };
        let outcome = self.replan_start(grid).and_then(|start| {
            let problem =
                PlanProblem::new(grid, start, self.goal_cell, r, &self.plan_options).ok()?;
            ImprovedAStar
                .plan(&problem, &mut self.workspace, &Budget::unlimited())
                .ok()
        });
        match outcome {
            Some(plan) if plan.found => {
                self.replans += 1;
                self.planning_time_ms += plan.metrics.planning_time_ms;
                self.expanded_nodes += plan.metrics.expanded_nodes;
                self.tracker = tracker_on(
                    &self.grid,
                    r,
                    plan.path.iter().map(|&c| centre(c) * r).collect(),
                );
                self.progress_mark = (0.0, self.t_s);
                let ev = self.event(EventKind::Replanned);
                ev.cells = Some(cells);
                ev.detail = Some(format!(
                    "new path of {:.2} m with {} waypoints, {} nodes expanded{}",
                    plan.metrics.path_length_m,
                    plan.path.len(),
                    plan.metrics.expanded_nodes,
                    if avoid.is_empty() {
                        String::new()
                    } else {
                        format!(", avoiding {} cells where the vehicle stalled", avoid.len())
                    }
                ));
                ev.replan = Some(ReplanInfo {
                    path: plan.path,
                    path_length_m: plan.metrics.path_length_m,
                    expanded_nodes: plan.metrics.expanded_nodes,
                    planning_time_ms: plan.metrics.planning_time_ms,
                });
                true
            }
            other => {
                let no_path = other.and_then(|p| p.no_path);
                let ev = self.event(EventKind::ReplanFailed);
                ev.cells = Some(cells);
                ev.detail = Some(no_path.as_ref().map_or_else(
                    || "no path from the vehicle's cell to the goal".to_string(),
                    |n| format!("no path from the vehicle's cell to the goal: {}", n.detail),
                ));
                ev.no_path = no_path;
                false
            }
        }
    }

    /// No progress for `stall_time_s`: report it, then recover (replan
    /// around the stalled area and turn in place towards the new path)
    /// while attempts remain, or end the run `stalled`.
    fn on_stall(&mut self) {
        self.stalls += 1;
        let p = self.params;
        let detail = format!(
            "less than {} m of progress along the path in {} s",
            p.stall_progress_m, p.stall_time_s
        );
        if self.stalls > p.max_recoveries {
            let detail = format!(
                "{detail}; {} recover{} did not help",
                p.max_recoveries,
                if p.max_recoveries == 1 { "y" } else { "ies" }
            );
            self.finish(EventKind::Stalled, EndReason::Stalled, Some(detail));
            return;
        }
        self.event(EventKind::Stalled).detail = Some(detail);
        self.event(EventKind::RecoveryStarted).detail = Some(format!(
            "recovery {} of {}: replanning around the stalled area, then turning in place",
            self.stalls, p.max_recoveries
        ));
        // The stalled area: the cells around the stretch of path just ahead,
        // where the vehicle could not get through.
        let r = self.resolution_m;
        let ahead = self
            .tracker
            .point_at(self.tracker.progress_m() + self.vehicle.radius_m + STALL_AREA_RADIUS_M);
        let reach = STALL_AREA_RADIUS_M / r;
        let (ax, ay) = (ahead.x / r, ahead.y / r);
        for y in (ay - reach).floor() as i64..=(ay + reach).floor() as i64 {
            for x in (ax - reach).floor() as i64..=(ax + reach).floor() as i64 {
                if !self.grid.contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                let d = (centre(c) - Point2::new(ax, ay)).norm();
                if d <= reach && !self.stall_cells.contains(&c) {
                    self.stall_cells.push(c);
                }
            }
        }
        let avoid = std::mem::take(&mut self.stall_cells);
        let replanned = self.replan(Vec::new(), &avoid) || self.replan(Vec::new(), &[]);
        self.stall_cells = avoid;
        self.recovering = replanned;
        self.progress_mark = (self.tracker.progress_m(), self.t_s);
    }

    fn update_encounters(&mut self) {
        let (p_a, v_a, heading) = (
            self.state.position(),
            self.state.velocity(),
            self.state.heading_rad,
        );
        let horizon = self.params.encounter_horizon_s;
        let safety = self.controller.params.safety_distance_m;
        let mut started = Vec::new();
        let mut cleared = Vec::new();
        for o in self.obstacles.iter().filter(|o| o.present(self.t_s)) {
            let e = analyse(p_a, v_a, heading, o.position_at(self.t_s), o.velocity());
            let limit = self.vehicle.radius_m + o.radius_m + safety;
            let threat = e.cpa_distance_m < limit && e.cpa_time_s <= horizon && e.cpa_time_s > 0.0;
            let active = self.active_encounters.iter().any(|a| a.id == o.id);
            // Hysteresis: an encounter ends once the obstacle recedes (or is
            // far off), not as soon as the avoidance makes the miss safe.
            let over =
                e.cpa_time_s <= 0.0 || e.cpa_time_s > horizon || e.cpa_distance_m > 2.0 * limit;
            if threat && !active {
                let offset_m = match e.kind {
                    EncounterKind::Crossing => 0.0,
                    kind => self.avoidance_offset(kind, limit),
                };
                started.push((o.id.clone(), e, offset_m));
            } else if active && over {
                cleared.push(o.id.clone());
            }
        }
        let was_avoiding = !self.active_encounters.is_empty();
        for (id, e, offset_m) in started {
            self.encounters += 1;
            self.active_encounters.push(ActiveEncounter {
                id: id.clone(),
                offset_m,
            });
            let ev = self.event(EventKind::Encounter);
            ev.obstacle_id = Some(id);
            ev.encounter = Some(e);
            if offset_m != 0.0 {
                ev.detail = Some(format!(
                    "passing {:.2} m to {}",
                    offset_m.abs(),
                    if offset_m > 0.0 { "starboard" } else { "port" }
                ));
            }
        }
        self.active_encounters.retain(|a| !cleared.contains(&a.id));
        let avoiding = !self.active_encounters.is_empty();
        if avoiding && !was_avoiding {
            self.event(EventKind::AvoidanceStarted);
        } else if was_avoiding && !avoiding {
            self.event(EventKind::AvoidanceCleared);
        }
    }

    /// The side to pass a head-on or overtaken obstacle: starboard for
    /// head-on (as ships do) unless that side is blocked; for overtaking the
    /// side with more room a few metres ahead.
    fn avoidance_offset(&self, kind: EncounterKind, limit_m: f64) -> f64 {
        // Abreast, the surface gap is then the safety distance plus 0.3 m.
        let offset = limit_m + 0.3;
        let s = self.tracker.progress_m() + 3.0;
        let (p, n) = (self.tracker.point_at(s), self.tracker.normal_at(s));
        let room = |side: f64| self.field.clearance_m(p + n * (offset * side));
        let (starboard, port) = (room(1.0), room(-1.0));
        let side = match kind {
            EncounterKind::HeadOn if starboard > self.vehicle.radius_m || starboard >= port => 1.0,
            EncounterKind::HeadOn => -1.0,
            _ if starboard >= port => 1.0,
            _ => -1.0,
        };
        side * offset
    }

    /// Advances the mission by one tick. Does nothing once it has ended.
    pub fn step(&mut self) {
        if self.end.is_some() {
            return;
        }
        while self
            .pending_static
            .first()
            .is_some_and(|e| e.at_s <= self.t_s + 1e-9)
        {
            let e = self.pending_static.remove(0);
            self.apply_static(e.cells);
        }
        self.update_encounters();
        self.tracker.update(self.state.position());
        let ctx = ControlContext {
            t_s: self.t_s,
            state: &self.state,
            vehicle: &self.vehicle,
            field: &self.field,
            path: &self.tracker,
            obstacles: &self.obstacles,
            goal: self.goal,
            lateral_offset_m: self
                .active_encounters
                .iter()
                .map(|a| a.offset_m)
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(0.0),
        };
        let recovery = if self.recovering {
            recovery_turn(&ctx, &mut self.controller)
        } else {
            None
        };
        let out = match recovery {
            Some(command) => dwa::ControlOutput {
                command,
                admissible: 1,
                chosen_dynamic_gap_m: f64::INFINITY,
                lookahead: ctx.path.lookahead(0.0),
            },
            None => self.controller.compute(&ctx),
        };
        // A recovery's turn ends once the vehicle faces the new path.
        self.recovering &= recovery.is_some();
        self.command = out.command;
        self.mode = if recovery.is_some() {
            Mode::Recovering
        } else if out.admissible == 0 {
            Mode::Blocked
        } else if self.active_encounters.is_empty() {
            Mode::Tracking
        } else {
            Mode::Avoiding
        };
        let before = self.state.position();
        self.state = vehicle::step(&self.vehicle, &self.state, self.command, self.params.dt_s);
        self.tick += 1;
        self.t_s = self.tick as f64 * self.params.dt_s;
        let pos = self.state.position();
        self.distance_m += (pos - before).norm();
        self.trail.push(pos);
        self.tracker.update(pos);
        self.max_cte_m = self.max_cte_m.max(self.tracker.distance_to(pos));

        let static_gap = self.field.clearance_m(pos) - self.vehicle.radius_m;
        let mut gap = static_gap;
        let mut hit = (static_gap < 0.0).then(|| "a blocked cell".to_string());
        for o in self.obstacles.iter().filter(|o| o.present(self.t_s)) {
            let d = (pos - o.position_at(self.t_s)).norm() - self.vehicle.radius_m - o.radius_m;
            gap = gap.min(d);
            self.min_obstacle_clearance_m = self.min_obstacle_clearance_m.min(d);
            if d < 0.0 && hit.is_none() {
                hit = Some(format!("moving obstacle {:?}", o.id));
            }
        }
        self.min_clearance_m = self.min_clearance_m.min(gap);

        if self.tick % u64::from(self.params.sample_every.max(1)) == 0 {
            self.record_sample();
        }
        if let Some(what) = hit {
            self.finish(
                EventKind::Collision,
                EndReason::Collision,
                Some(format!("hit {what}")),
            );
        } else if (pos - self.goal).norm() <= self.params.goal_tolerance_m {
            self.finish(EventKind::GoalReached, EndReason::GoalReached, None);
        } else if self.t_s >= self.params.max_time_s - 1e-9 {
            self.finish(
                EventKind::Timeout,
                EndReason::Timeout,
                Some(format!("{} s elapsed", self.params.max_time_s)),
            );
        } else {
            let progress = self.tracker.progress_m();
            if progress >= self.progress_mark.0 + self.params.stall_progress_m {
                self.progress_mark = (progress, self.t_s);
            } else if self.t_s - self.progress_mark.1 >= self.params.stall_time_s - 1e-9 {
                self.on_stall();
            }
        }
    }

    /// Runs to the end (goal, collision or timeout).
    pub fn run(&mut self) {
        while self.end.is_none() {
            self.step();
        }
    }

    /// Runs to the end unless the budget (deadline, cancel flag) stops it
    /// first; the budget is checked before every tick (a clock read, against
    /// tens of microseconds a tick), so a deadline holds to within one tick.
    pub fn run_within(&mut self, budget: &Budget) -> Result<(), SimStopped> {
        while self.end.is_none() {
            budget.check(self.tick).map_err(|stopped| SimStopped {
                stopped,
                t_s: self.t_s,
                ticks: self.tick,
            })?;
            self.step();
        }
        Ok(())
    }

    /// The mission metrics so far.
    pub fn summary(&self) -> SimSummary {
        let simplified = simplify(&self.trail, TRAIL_SIMPLIFY_TOLERANCE_M);
        let (turning_points, turning_rad) = metrics::polyline_turning(&simplified);
        SimSummary {
            total_time_s: self.t_s,
            distance_travelled_m: self.distance_m,
            turning_points,
            turning_angle_deg: turning_rad.to_degrees(),
            min_clearance_m: if self.min_clearance_m.is_finite() {
                self.min_clearance_m
            } else {
                0.0
            },
            min_obstacle_clearance_m: self
                .min_obstacle_clearance_m
                .is_finite()
                .then_some(self.min_obstacle_clearance_m),
            max_cross_track_error_m: self.max_cte_m,
            encounters: self.encounters,
            replans: self.replans,
            stalls: self.stalls,
            planning_time_ms: self.planning_time_ms,
            expanded_nodes: self.expanded_nodes,
            reached_goal: self.end == Some(EndReason::GoalReached),
            collided: self.end == Some(EndReason::Collision),
            end_reason: self.end,
        }
    }
}

/// A tracker on `points` (m) that knows each segment's clearance on `grid`.
fn tracker_on(grid: &Grid, resolution_m: f64, points: Vec<Point2<f64>>) -> PathTracker {
    let clearances = segment_clearances_m(grid, resolution_m, &points);
    let mut tracker = PathTracker::new(points);
    tracker.set_segment_clearances(clearances);
    tracker
}

/// The exact clearance of each segment of a path (m) on `grid`.
fn segment_clearances_m(grid: &Grid, resolution_m: f64, points: &[Point2<f64>]) -> Vec<f64> {
    points
        .windows(2)
        .map(|w| {
            let cells = [w[0] / resolution_m, w[1] / resolution_m];
            crate::grid::clearance::polyline_clearance_cells(grid, &cells).unwrap_or(0.0)
                * resolution_m
        })
        .collect()
}

/// The turn in place of a recovery: towards the path, surge 0, while the
/// controller finds the turn admissible (else stand still); `None` once the
/// vehicle faces the path.
fn recovery_turn(ctx: &ControlContext<'_>, controller: &mut Dwa) -> Option<Command> {
    let target = ctx.path.lookahead(ctx.vehicle.radius_m + 0.5);
    let pos = ctx.state.position();
    let error =
        vehicle::wrap_angle((target.y - pos.y).atan2(target.x - pos.x) - ctx.state.heading_rad);
    if error.abs() < RECOVERY_ALIGNED_RAD || (target - pos).norm() < 1e-6 {
        return None;
    }
    let v = ctx.vehicle;
    let turn = Command {
        surge_mps: 0.0,
        yaw_rate_radps: (2.0 * error).clamp(-v.max_yaw_rate_radps, v.max_yaw_rate_radps),
    };
    if controller.admissible(ctx, turn) {
        Some(turn)
    } else {
        Some(Command::default())
    }
}

/// Ramer–Douglas–Peucker simplification of a polyline (iterative).
pub fn simplify(points: &[Point2<f64>], tolerance: f64) -> Vec<Point2<f64>> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (mut worst, mut at) = (0.0, a);
        for (i, p) in points.iter().enumerate().take(b).skip(a + 1) {
            let d = crate::grid::los::point_segment_distance(*p, points[a], points[b]);
            if d > worst {
                worst = d;
                at = i;
            }
        }
        if worst > tolerance {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
    points
        .iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}
