//! The AUV mission simulation: a global plan followed by a local controller
//! on the planar vehicle model, with moving obstacles (and their encounter
//! analysis), static obstacles added mid-run (and replanning), stalls and
//! their recoveries, and the paper's mission metrics. Fixed time step, no
//! wall clock: the same setup gives the same trajectory bit for bit.
//!
//! [`Simulation`] takes any [`GlobalPlanner`] and any [`LocalController`];
//! [`Simulation::new`] uses the setup's planner (the paper's improved A* by
//! default) and the DWA controller.
//!
//! - [`setup`]: what a run needs ([`SimSetup`]) and the engine's settings.
//! - [`record`]: what a run produces: events, trajectory samples, the summary.
//! - `engine`: construction, the tick, the run and the summary.
//! - `replan`: static cells added mid-run, replanning, stalls and recoveries.
//! - `hold`: the controller's command held over several ticks while nothing is
//!   near, for chart-scale transits offline ([`SimParams::hold_s`]).
//! - `encounters`: which moving obstacles are threats, and how to pass them.
//! - [`simplify`](mod@simplify): the trail's simplification before its turns are counted.
//! - [`vehicle`], [`dwa`], [`path`], [`obstacles`]: the vehicle model, the
//!   controller, path tracking, moving obstacles and encounter analysis.

pub mod colreg;
pub mod control;
pub mod dwa;
mod encounters;
mod engine;
pub mod estimate;
mod hold;
mod judge;
/// The distance field lives with the grid (the planners use it too).
pub use crate::grid::field;
pub mod obstacles;
pub mod path;
mod picture;
pub mod record;
mod replan;
pub mod rng;
pub mod setup;
pub mod simplify;
pub mod vehicle;

use crate::grid::current::CurrentField;
use nalgebra::Point2;

use crate::grid::{Cell, Grid};
use crate::plan::{GlobalPlanner, PlanOptions, PlanOutcome, Workspace};
use control::{LocalController, Mode};
use encounters::ActiveEncounter;
use field::DistanceField;
use obstacles::MovingObstacle;
use path::PathTracker;
use vehicle::{Command, VehicleParams, VehicleState};

pub use picture::{ContactView, TrackUpdate, UpdateRefused, MAX_PENDING_UPDATES, MAX_UPDATE_AGE_S};
pub use record::ObstacleStateView as ObstacleState;
pub use record::{
    EndReason, EventKind, ReplanInfo, SimEvent, SimStopped, SimSummary, TrajectorySample,
};
pub use replan::{RECOVERY_ALIGNED_RAD, STALL_AREA_RADIUS_M};
pub use setup::{
    SimParams, SimSetup, StaticEvent, DEFAULT_CLEARANCE_WEIGHT, DEFAULT_MAX_RECOVERIES,
    DEFAULT_SAFETY_MARGIN_M, DEFAULT_STALL_PROGRESS_M, DEFAULT_STALL_TIME_S,
};
pub use simplify::simplify;

/// Bytes a simulation holds per grid cell besides the planner's
/// workspace, at most: the grid, its distance field and the hull's
/// configuration space. With A*'s 12 bytes a cell of workspace, 40 in
/// all, as measured on open and maze-like maps up to 2048 × 2048 (the
/// abuse tests check the bound against the server's RSS).
pub const MAP_BYTES_PER_CELL: usize = 28;
/// Bytes a simulation holds whatever its map.
const MEMORY_FIXED_BYTES: usize = 128 * 1024;
/// Bytes a sampled current holds per sample (its two components).
pub const CURRENT_SAMPLE_BYTES: usize = 2 * std::mem::size_of::<f64>();
/// Bytes one moving obstacle holds, with its track.
const OBSTACLE_BYTES: usize = 4096;

/// Tolerance of the trail simplification before its turning points are
/// counted, m: wobbles smaller than this are not turns.
pub const TRAIL_SIMPLIFY_TOLERANCE_M: f64 = 0.2;

/// A running mission.
pub struct Simulation {
    grid: Grid,
    resolution_m: f64,
    field: DistanceField,
    goal_cell: Cell,
    goal: Point2<f64>,
    vehicle: VehicleParams,
    planner: Box<dyn GlobalPlanner>,
    controller: Box<dyn LocalController>,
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
    /// How the controller learns of each obstacle (one per obstacle).
    tracked: Vec<picture::Tracked>,
    /// This tick's contacts: the obstacles as the controller knows them.
    contacts: Vec<control::Contact>,
    /// Track updates waiting for the next tick.
    pending_updates: Vec<TrackUpdate>,
    /// The speed the route asked for at the last tick, m/s.
    cruise_mps: f64,
    /// Encounters ended so far, judged.
    colreg_records: Vec<colreg::ColregRecord>,
    current: CurrentField,
    pending_static: Vec<StaticEvent>,
    active_encounters: Vec<ActiveEncounter>,
    events: Vec<SimEvent>,
    trajectory: Vec<TrajectorySample>,
    trail: Vec<Point2<f64>>,
    end: Option<EndReason>,
    distance_m: f64,
    /// Energy drawn so far, J.
    energy_j: f64,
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
    /// Ticks run on a held command (see `hold`).
    held_ticks: u64,
}

impl Simulation {
    /// The planner's workspace bound, and in a current that of the plan a
    /// first route for distance may be checked with.
    fn workspace_bound_bytes(&self, cells: usize) -> usize {
        let own = self
            .planner
            .workspace_bound_bytes(cells, &self.plan_options);
        if self.plan_options.current.is_some() {
            let (planner, timed) = engine::time_check(&*self.planner, &self.plan_options);
            own.max(planner.workspace_bound_bytes(cells, &timed))
        } else {
            own
        }
    }

    /// An upper bound on the memory this simulation holds, and may grow to
    /// by the end of its run, in bytes: its maps ([`MAP_BYTES_PER_CELL`] a
    /// grid cell), the workspace its planner says it needs (or classic
    /// A*'s, planning for time, when the first plan for distance in a
    /// current is checked by it), the trajectory and the trail filled to
    /// the run's limits, the obstacles and the static cells still to come.
    pub fn memory_bound_bytes(&self) -> usize {
        let cells = self.grid.width() as usize * self.grid.height() as usize;
        let ticks = (self.params.max_time_s / self.params.dt_s).ceil() as usize + 1;
        let samples = ticks / self.params.sample_every.max(1) as usize + 1;
        MEMORY_FIXED_BYTES
            + cells * MAP_BYTES_PER_CELL
            + self.workspace_bound_bytes(cells)
            + samples * std::mem::size_of::<TrajectorySample>()
            + ticks * std::mem::size_of::<Point2<f64>>()
            + self.obstacles.len() * OBSTACLE_BYTES
            + self
                .obstacles
                .iter()
                .map(|o| o.track.len() * std::mem::size_of::<obstacles::TrackPoint>())
                .sum::<usize>()
            + self.current.samples() * CURRENT_SAMPLE_BYTES
            + self
                .pending_static
                .iter()
                .map(|e| e.cells.len() * std::mem::size_of::<Cell>())
                .sum::<usize>()
    }

    /// The first global plan.
    pub fn plan(&self) -> &PlanOutcome {
        &self.plan
    }

    /// The global path being followed now (world points).
    pub fn current_path(&self) -> &[Point2<f64>] {
        self.tracker.points()
    }

    /// Cell side, m.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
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

    /// The global planner of the first plan and every replan.
    pub fn planner(&self) -> &dyn GlobalPlanner {
        self.planner.as_ref()
    }

    /// The local controller.
    pub fn controller(&self) -> &dyn LocalController {
        self.controller.as_ref()
    }

    /// The current the vehicle drifts in.
    pub fn current(&self) -> &CurrentField {
        &self.current
    }

    pub fn sim_params(&self) -> &SimParams {
        &self.params
    }

    /// The moving obstacles present now, with the controller's estimates
    /// and the roles of active encounters.
    pub fn obstacle_states(&self) -> Vec<ObstacleState> {
        self.obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.present(self.t_s))
            .map(|(i, o)| {
                let view = self.contact_view(i);
                ObstacleState {
                    id: o.id.clone(),
                    position_m: o.position_at(self.t_s).into(),
                    velocity_mps: o.velocity_at(self.t_s).into(),
                    radius_m: o.radius_m,
                    estimate: view.map(|v| {
                        let (major, minor, angle) = v.estimate.ellipse();
                        record::EstimateView {
                            position_m: v.estimate.position_m.into(),
                            velocity_mps: v.estimate.velocity_mps.into(),
                            sigma_major_m: major,
                            sigma_minor_m: minor,
                            sigma_angle_rad: angle,
                            uncertainty_m: v.uncertainty_m,
                            fixes: v.fixes,
                            last_fix_s: v.last_fix_s,
                        }
                    }),
                    role: self
                        .active_encounters
                        .iter()
                        .find(|a| a.id == o.id)
                        .map(|a| a.role),
                    reported: view.is_some_and(|v| v.reported),
                }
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

    /// Adds a moving obstacle; it takes effect at the next tick. Ids are unique.
    pub fn add_obstacle(&mut self, obstacle: MovingObstacle) -> Result<(), String> {
        if self.obstacles.iter().any(|o| o.id == obstacle.id) {
            return Err(format!(
                "an obstacle with id {:?} already exists",
                obstacle.id
            ));
        }
        self.event(EventKind::ObstacleAdded).obstacle_id = Some(obstacle.id.clone());
        let mut tracked =
            picture::Tracked::new(&obstacle, self.obstacles.len(), self.params.sensing);
        tracked.not_before(self.t_s);
        self.tracked.push(tracked);
        self.obstacles.push(obstacle);
        Ok(())
    }

    /// Removes a moving obstacle by id.
    pub fn remove_obstacle(&mut self, id: &str) -> Result<(), String> {
        let Some(i) = self.obstacles.iter().position(|o| o.id == id) else {
            return Err(format!("no obstacle with id {id:?}"));
        };
        self.obstacles.remove(i);
        self.tracked.remove(i);
        self.pending_updates.retain(|u| u.id != id);
        // Its encounter ends here, judged on what happened so far.
        if let Some(k) = self.active_encounters.iter().position(|a| a.id == id) {
            let a = self.active_encounters.remove(k);
            let record = self.judge(a, true);
            self.colreg_records.push(record);
        }
        self.event(EventKind::ObstacleRemoved).obstacle_id = Some(id.to_string());
        Ok(())
    }

    /// Changes the current from the next tick on (a forecast update).
    /// Planning for time, the vehicle replans from where it is in the new
    /// current, keeping its old path when no new one is found.
    pub fn set_current(&mut self, field: CurrentField) {
        self.plan_options.current = (!field.is_still()).then(|| std::sync::Arc::new(field.clone()));
        self.current = field;
        self.event(EventKind::CurrentChanged);
        if self.plan_options.objective == crate::plan::Objective::Time {
            self.replan(Vec::new(), &[]);
        }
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
