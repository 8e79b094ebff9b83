//! Global planners on the grid: classic A* (the baseline), the paper's
//! improved A* and Jump Point Search, behind one [`GlobalPlanner`] trait
//! and one registry (`PLANNERS`), plus Floyd smoothing and the paper's path
//! metrics. A new planner is a file of its own (its kind, its options check,
//! its search) and one line in the registry.
//!
//! A planner is handed the map and a [`Budget`] (deadline / cancel flag) per
//! query; it owns neither. "No path" is a result (`found: false`), not an
//! error; errors are reserved for queries that cannot be answered.

mod astar;
pub mod dense;
mod improved;
pub mod jps;
pub mod metrics;
mod open;
pub mod search;
pub mod smoothing;
pub mod theta;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

pub use astar::AStar;
pub use improved::{improved_weight, ImprovedAStar};
pub use metrics::Metrics;
pub use search::{SoftCost, Terrain, Workspace};

use crate::grid::hull::{widest_route, HullMap};
use crate::grid::{Cell, Grid};

/// Default lower clamp of the obstacle rate `P` in `w = 1 − ln P`
/// (`w ≤ 1 + ln 20 ≈ 4.0`).
pub const DEFAULT_MIN_OBSTACLE_RATE: f64 = 0.05;

/// Default distance over which the soft clearance cost falls to zero, m.
pub const DEFAULT_CLEARANCE_DECAY_M: f64 = 1.0;

/// Every planner, by name: the one list a new planner joins (its own file
/// holds the rest). The order is the order of `PlannerKind::all`.
static PLANNERS: &[&dyn GlobalPlanner] = &[&AStar, &ImprovedAStar, &jps::Jps, &theta::ThetaStar];

/// A planner's name, as it appears on the wire (`"astar"`); only names of
/// registered planners can be made from outside the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlannerKind(&'static str);

impl PlannerKind {
    /// Classic 8-connected A*.
    pub const ASTAR: Self = Self("astar");
    /// The paper's improved A*: weighted evaluation, five directions, smoothing.
    pub const IMPROVED_ASTAR: Self = Self("improved_astar");
    /// The paper's comparison, what a request without `planners` runs.
    pub const PAPER: [Self; 2] = [Self::ASTAR, Self::IMPROVED_ASTAR];

    /// Every registered planner.
    pub fn all() -> impl Iterator<Item = Self> {
        PLANNERS.iter().map(|p| p.kind())
    }

    /// The registered planner of this name.
    pub fn named(name: &str) -> Result<Self, UnknownPlanner> {
        Self::all()
            .find(|k| k.0 == name)
            .ok_or_else(|| UnknownPlanner(name.to_string()))
    }

    /// The planner implementing this kind.
    pub fn planner(self) -> &'static dyn GlobalPlanner {
        *PLANNERS
            .iter()
            .find(|p| p.kind() == self)
            .expect("kinds are made from registered planners")
    }

    pub fn as_str(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A planner name no planner has.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown planner {:?}; planners are {}", .0, planner_names())]
pub struct UnknownPlanner(pub String);

/// The registered planners' names, comma-separated.
fn planner_names() -> String {
    PlannerKind::all()
        .map(|k| k.0)
        .collect::<Vec<_>>()
        .join(", ")
}

impl Serialize for PlannerKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

impl<'de> Deserialize<'de> for PlannerKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = std::borrow::Cow::<'de, str>::deserialize(d)?;
        Self::named(&name).map_err(serde::de::Error::custom)
    }
}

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

/// One planning query: the map and the two endpoints.
#[derive(Debug, Clone, Copy)]
pub struct PlanProblem<'a> {
    pub grid: &'a Grid,
    pub start: Cell,
    pub goal: Cell,
    /// Cell side in metres.
    pub resolution_m: f64,
    pub options: &'a PlanOptions,
}

impl<'a> PlanProblem<'a> {
    /// Checks that start and goal are inside the map and free.
    pub fn new(
        grid: &'a Grid,
        start: Cell,
        goal: Cell,
        resolution_m: f64,
        options: &'a PlanOptions,
    ) -> Result<Self, PlanError> {
        for (which, cell) in [(Endpoint::Start, start), (Endpoint::Goal, goal)] {
            if !grid.contains(i64::from(cell.x), i64::from(cell.y)) {
                return Err(PlanError::OutOfBounds {
                    which,
                    cell,
                    width: grid.width(),
                    height: grid.height(),
                });
            }
            if !grid.is_free(cell) {
                return Err(PlanError::Blocked { which, cell });
            }
        }
        Ok(Self {
            grid,
            start,
            goal,
            resolution_m,
            options,
        })
    }
}

/// Start or goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    Start,
    Goal,
}

impl Endpoint {
    pub fn as_str(self) -> &'static str {
        match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        }
    }
}

/// Why a query could not be answered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{} {cell} is outside the {width}×{height} grid", which.as_str())]
    OutOfBounds {
        which: Endpoint,
        cell: Cell,
        width: u32,
        height: u32,
    },
    #[error("{} {cell} is on a blocked cell", which.as_str())]
    Blocked { which: Endpoint, cell: Cell },
    #[error("{0}")]
    Stopped(#[from] Stopped),
}

/// Why a search stopped before it finished.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Stopped {
    #[error("planning exceeded its deadline of {deadline_ms} ms after {expanded} expansions")]
    DeadlineExceeded { deadline_ms: u64, expanded: u64 },
    #[error("planning was cancelled after {expanded} expansions")]
    Cancelled { expanded: u64 },
}

impl Stopped {
    /// The same stop, with `more` expansions of an earlier pass added.
    pub fn plus_expanded(self, more: u64) -> Self {
        match self {
            Self::DeadlineExceeded {
                deadline_ms,
                expanded,
            } => Self::DeadlineExceeded {
                deadline_ms,
                expanded: expanded + more,
            },
            Self::Cancelled { expanded } => Self::Cancelled {
                expanded: expanded + more,
            },
        }
    }
}

/// Limits a search may run under: a deadline and/or a cancel flag.
#[derive(Debug, Clone, Default)]
pub struct Budget {
    deadline: Option<(Instant, u64)>,
    cancel: Option<Arc<AtomicBool>>,
}

impl Budget {
    /// No deadline, no cancel flag.
    pub fn unlimited() -> Self {
        Self::default()
    }

    /// Stops searches once `timeout` has passed since `since`.
    pub fn with_deadline(mut self, since: Instant, timeout: Duration) -> Self {
        self.deadline = Some((since + timeout, timeout.as_millis() as u64));
        self
    }

    /// Stops searches once `flag` is set.
    pub fn with_cancel_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// `Err` once the deadline has passed or the flag is set.
    pub fn check(&self, expanded: u64) -> Result<(), Stopped> {
        if let Some(flag) = &self.cancel {
            if flag.load(Ordering::Relaxed) {
                return Err(Stopped::Cancelled { expanded });
            }
        }
        if let Some((at, deadline_ms)) = self.deadline {
            if Instant::now() >= at {
                return Err(Stopped::DeadlineExceeded {
                    deadline_ms,
                    expanded,
                });
            }
        }
        Ok(())
    }
}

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

/// An option a planner cannot honour: where it is and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsupported {
    /// The option's name, e.g. `vehicle_radius_m`.
    pub option: &'static str,
    pub detail: String,
}

/// A global planner: finds a path on the grid for one query.
pub trait GlobalPlanner: Send + Sync {
    fn kind(&self) -> PlannerKind;

    /// One line on what it does, for clients choosing planners.
    fn description(&self) -> &'static str;

    /// Whether its raw paths are shortest on the point robot's moves (with
    /// the default options), so that a benchmark can count optimal answers.
    fn optimal(&self) -> bool {
        false
    }

    /// Whether the planner can honour `options`; checked before planning.
    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        let _ = options;
        Ok(())
    }

    /// Plans the query. `ws` holds reusable buffers; `budget` can stop the search.
    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError>;
}

/// A reference to a planner plans as the planner does (so that registered
/// planners, `&'static`, can be boxed where an owned planner is wanted).
impl<P: GlobalPlanner + ?Sized> GlobalPlanner for &P {
    fn kind(&self) -> PlannerKind {
        (**self).kind()
    }

    fn description(&self) -> &'static str {
        (**self).description()
    }

    fn optimal(&self) -> bool {
        (**self).optimal()
    }

    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        (**self).check(options)
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        (**self).plan(problem, ws, budget)
    }
}

/// What one query plans on: the hull's configuration space (when it has a
/// hull) and the soft clearance cost (when asked for).
pub(crate) struct Setting {
    hull: Option<Arc<HullMap>>,
    /// The map whose centre clearances the soft cost reads.
    soft: Option<Arc<HullMap>>,
    required_cells: f64,
    weight: f64,
    decay_cells: f64,
}

impl Setting {
    pub(crate) fn of(problem: &PlanProblem<'_>) -> Self {
        let options = problem.options;
        let r = problem.resolution_m;
        let required_cells = options.required_clearance_m() / r;
        let map = (required_cells > 0.0 || options.clearance_weight > 0.0)
            .then(|| options.hull_map(problem.grid, r));
        let hull = map.clone().filter(|_| required_cells > 0.0);
        let soft = map.filter(|_| options.clearance_weight > 0.0);
        Self {
            hull,
            soft,
            required_cells,
            weight: options.clearance_weight,
            decay_cells: options.clearance_decay_m / r,
        }
    }

    pub(crate) fn terrain(&self) -> Terrain<'_> {
        Terrain {
            hull: self.hull.as_deref(),
            soft: self.soft.as_deref().map(|map| SoftCost {
                clearance_cells: map.clearance_padded(),
                required_cells: self.required_cells,
                weight: self.weight,
                decay_cells: self.decay_cells,
            }),
        }
    }

    /// The hull's configuration space, when planning for a hull.
    pub(crate) fn hull(&self) -> Option<&HullMap> {
        self.hull.as_deref()
    }

    /// Whether the hull (or the point) can get from start to goal at all.
    pub(crate) fn reachable(&self, problem: &PlanProblem<'_>) -> bool {
        match &self.hull {
            Some(h) => h.connected(problem.grid, problem.start, problem.goal),
            None => problem.grid.connected(problem.start, problem.goal),
        }
    }
}

/// The result for a goal the hull cannot reach: found nothing, expanded
/// nothing, and why (`hull`: the configuration space planned on, if any).
fn unreachable(
    problem: &PlanProblem<'_>,
    hull: Option<&HullMap>,
    planner: PlannerKind,
    weight: f64,
    obstacle_rate: f64,
    started: Instant,
) -> PlanOutcome {
    PlanOutcome {
        planner,
        // Filled in by the planner from its workspace when asked for.
        expanded: None,
        found: false,
        path: Vec::new(),
        raw_path: Vec::new(),
        no_path: Some(NoPath::explain(problem, hull)),
        metrics: Metrics {
            expanded_nodes: 0,
            raw_path_length_m: 0.0,
            path_length_m: 0.0,
            turning_points: 0,
            turning_angle_deg: 0.0,
            turning_angle_rad: 0.0,
            planning_time_ms: elapsed_ms(started),
            heuristic_weight: weight,
            obstacle_rate,
            fallback_used: false,
            min_clearance_m: None,
        },
    }
}

/// Smooths (when asked) and measures a finished search.
#[allow(clippy::too_many_arguments)] // one call site per planner; a struct would only rename them
fn finish(
    problem: &PlanProblem<'_>,
    planner: PlannerKind,
    outcome: search::SearchOutcome,
    smoothing: bool,
    weight: f64,
    obstacle_rate: f64,
    fallback_used: bool,
    started: Instant,
) -> PlanOutcome {
    let Some(raw_path) = outcome.path else {
        let mut none = unreachable(problem, None, planner, weight, obstacle_rate, started);
        none.metrics.expanded_nodes = outcome.expanded;
        none.metrics.fallback_used = fallback_used;
        return none;
    };
    let r = problem.resolution_m;
    let path = if smoothing {
        // Shortcuts keep the hull's clearance, or the asked-for one if larger.
        let clearance_cells = (problem
            .options
            .clearance_m
            .max(problem.options.required_clearance_m()))
            / r;
        smoothing::smooth(problem.grid, &raw_path, clearance_cells)
    } else {
        raw_path.clone()
    };
    let min_clearance_m = metrics::path_clearance_cells(problem.grid, &path).map(|c| c * r);
    let planning_time_ms = elapsed_ms(started);
    let (turning_points, turning_angle_rad) = metrics::turning(&path);
    PlanOutcome {
        planner,
        expanded: None,
        found: true,
        no_path: None,
        metrics: Metrics {
            expanded_nodes: outcome.expanded,
            raw_path_length_m: metrics::path_length_cells(&raw_path) * r,
            path_length_m: metrics::path_length_cells(&path) * r,
            turning_points,
            turning_angle_deg: turning_angle_rad.to_degrees(),
            turning_angle_rad,
            planning_time_ms,
            heuristic_weight: weight,
            obstacle_rate,
            fallback_used,
            min_clearance_m,
        },
        path,
        raw_path,
    }
}

/// Adds the expanded cells to an outcome when the options ask for them.
fn with_expanded(
    mut outcome: PlanOutcome,
    problem: &PlanProblem<'_>,
    ws: &Workspace,
) -> PlanOutcome {
    if problem.options.return_expanded {
        outcome.expanded = Some(if outcome.metrics.expanded_nodes == 0 {
            Vec::new()
        } else {
            ws.expanded_cells(problem.grid)
        });
    }
    outcome
}

fn elapsed_ms(started: Instant) -> f64 {
    started.elapsed().as_secs_f64() * 1e3
}
