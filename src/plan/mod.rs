//! Global planners on the grid: classic A* (the baseline), the paper's
//! improved A*, Jump Point Search and Theta*, behind one [`GlobalPlanner`]
//! trait and one registry (`PLANNERS`), plus Floyd smoothing and the paper's
//! path metrics. A new planner is a file of its own (its kind, its options
//! check, its search) and one line in the registry.
//!
//! A planner is handed the map and a [`Budget`] (deadline / cancel flag) per
//! query; it owns neither. "No path" is a result (`found: false`), not an
//! error; errors are reserved for queries that cannot be answered.
//!
//! - [`kind`]: planner names and the registry's lookups.
//! - [`options`]: the options of a query; [`own`]: the options a planner
//!   declares as its own.
//! - [`Budget`] and [`Stopped`] (from [`crate::budget`]): deadlines and
//!   cancel flags, and how a search was stopped.
//! - [`outcome`]: what a planner returns, and why no path was found.
//! - `common`: what every planner's plan does around its search (the hull's
//!   setting, smoothing and measuring the result).
//! - [`search`], [`dense`], `open`: the shared grid search and its memory.
//! - [`smoothing`], [`metrics`]: Floyd smoothing and the paper's metrics.
//! - [`travel`]: time and energy in a current, and the time objective.
//! - `astar`, `improved`, [`jps`], [`theta`]: the planners.

mod astar;
mod common;
pub mod dense;
mod improved;
pub mod jps;
pub mod kind;
pub mod metrics;
mod open;
pub mod options;
pub mod outcome;
pub mod own;
pub mod search;
pub mod smoothing;
pub mod theta;
mod tighten;
pub mod travel;

pub use crate::budget::{Budget, Stopped};
pub use astar::{AStar, ALLOW_CORNER_CUTTING};
pub(crate) use common::{with_expanded, Opening};
pub use improved::{
    improved_weight, ImprovedAStar, DEFAULT_MIN_OBSTACLE_RATE, HEURISTIC_WEIGHT, MIN_OBSTACLE_RATE,
};
pub use kind::{PlannerKind, UnknownPlanner};
pub use metrics::Metrics;
pub use options::{Heuristic, PlanOptions, DEFAULT_CLEARANCE_DECAY_M};
pub use outcome::{NoPath, NoPathReason, PlanOutcome};
pub use own::{OwnKind, OwnOption, OwnValue, OwnValueError, OwnValues};
pub use search::{SoftCost, Terrain, Workspace};
pub use travel::{Objective, PowerModel, Travel};

use crate::grid::{Cell, Grid};

/// Every planner, by name: the one list a new planner joins (its own file
/// holds the rest). The order is the order of `PlannerKind::all`.
static PLANNERS: &[&dyn GlobalPlanner] = &[&AStar, &ImprovedAStar, &jps::Jps, &theta::ThetaStar];

/// An option a planner cannot honour: where it is and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{detail}")]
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

    /// The options that are this planner's own, which the others do not
    /// read: the wire decodes, checks and documents them from these
    /// declarations, and the planner reads them from
    /// [`PlanOptions::own`].
    fn own_options(&self) -> &'static [OwnOption] {
        &[]
    }

    /// Whether the planner can honour `options`; checked before planning.
    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        let _ = options;
        Ok(())
    }

    /// An upper bound on the bytes its workspace holds for a query on a
    /// map of `cells` cells with `options` (what a simulation reserves for
    /// it). By default A*'s: 12 bytes a cell, and 8 more for the current at
    /// each cell when planning for time.
    fn workspace_bound_bytes(&self, cells: usize, options: &PlanOptions) -> usize {
        cells * (search::BYTES_PER_CELL + timed_bytes_per_cell(options))
    }

    /// Plans the query. `ws` holds reusable buffers; `budget` can stop the search.
    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError>;
}

/// Bytes a cell the workspace adds planning for time, where the current
/// at each cell is read once into it (or may be: a session can change the
/// current, and a route for distance in a current may be checked by one
/// for time).
pub fn timed_bytes_per_cell(options: &PlanOptions) -> usize {
    if options.objective == Objective::Time || options.current.is_some() {
        search::CURRENT_BYTES_PER_CELL
    } else {
        0
    }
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

    fn own_options(&self) -> &'static [OwnOption] {
        (**self).own_options()
    }

    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        (**self).check(options)
    }

    fn workspace_bound_bytes(&self, cells: usize, options: &PlanOptions) -> usize {
        (**self).workspace_bound_bytes(cells, options)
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
    /// The planner cannot honour an option (see [`GlobalPlanner::check`]).
    #[error("{0}")]
    Unsupported(#[from] Unsupported),
}
