//! What every planner's plan does around its own search: the setting of a
//! query (the hull's configuration space, the soft clearance cost), the
//! answer for an unreachable goal, and the smoothing and measuring of a
//! finished search.

use std::sync::Arc;
use std::time::Instant;

use super::{metrics, search, smoothing, Metrics, PlanOutcome, PlanProblem, PlannerKind};
use super::{Budget, NoPath, SoftCost, Stopped, Terrain, Workspace};
use crate::grid::hull::HullMap;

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
    pub(crate) fn of(problem: &PlanProblem<'_>, budget: &Budget) -> Result<Self, Stopped> {
        let options = problem.options;
        let r = problem.resolution_m;
        let required_cells = options.required_clearance_m() / r;
        let map = (required_cells > 0.0 || options.clearance_weight > 0.0)
            .then(|| options.hull_map_within(problem.grid, r, budget))
            .transpose()?;
        let hull = map.clone().filter(|_| required_cells > 0.0);
        let soft = map.filter(|_| options.clearance_weight > 0.0);
        Ok(Self {
            hull,
            soft,
            required_cells,
            weight: options.clearance_weight,
            decay_cells: options.clearance_decay_m / r,
        })
    }

    /// What the search of `problem` runs on.
    pub(crate) fn terrain<'a>(&'a self, problem: &PlanProblem<'a>) -> Terrain<'a> {
        Terrain {
            time: problem.options.timed(problem.resolution_m),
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

/// What every plan begins with: the clock, the obstacle rate of the
/// rectangle spanned by start and goal, and the query's setting; and how
/// every plan ends, from there.
pub(crate) struct Opening {
    kind: PlannerKind,
    started: Instant,
    /// The request's budget, which smoothing spends too.
    budget: Budget,
    pub(crate) obstacle_rate: f64,
    pub(crate) setting: Setting,
}

impl Opening {
    /// Starts the clock on `kind`'s plan of `problem`.
    pub(crate) fn of(
        problem: &PlanProblem<'_>,
        kind: PlannerKind,
        budget: &Budget,
    ) -> Result<Self, Stopped> {
        Ok(Self {
            kind,
            started: Instant::now(),
            budget: budget.clone(),
            obstacle_rate: problem
                .grid
                .obstacle_rate_between(problem.start, problem.goal),
            setting: Setting::of(problem, budget)?,
        })
    }

    /// The answer when the hull (or the point) cannot reach the goal at all:
    /// nothing found, nothing expanded, and why.
    pub(crate) fn unreachable(
        &self,
        problem: &PlanProblem<'_>,
        ws: &Workspace,
        weight: f64,
    ) -> Option<PlanOutcome> {
        if self.setting.reachable(problem) {
            return None;
        }
        let none = unreachable(
            problem,
            self.setting.hull(),
            self.kind,
            weight,
            self.obstacle_rate,
            self.started,
        );
        Some(with_expanded(none, problem, ws))
    }

    /// The answer of a finished search: smoothed when asked (within the
    /// budget), measured. `grid_moves`: the search's path is made of the
    /// grid's own moves without cutting a corner (so, unsmoothed, it keeps
    /// half a cell from every blocked square).
    pub(crate) fn finish(
        &self,
        problem: &PlanProblem<'_>,
        outcome: search::SearchOutcome,
        smoothing: bool,
        grid_moves: bool,
        weight: f64,
        fallback_used: bool,
    ) -> Result<PlanOutcome, Stopped> {
        let path = Finished {
            outcome,
            smoothing,
            grid_moves,
            weight,
            fallback_used,
        };
        finish(problem, path, self)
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
            travel_time_s: None,
            energy_kj: None,
        },
    }
}

/// A finished search and how to finish its answer.
struct Finished {
    outcome: search::SearchOutcome,
    smoothing: bool,
    grid_moves: bool,
    weight: f64,
    fallback_used: bool,
}

/// Smooths (when asked) and measures a finished search.
fn finish(
    problem: &PlanProblem<'_>,
    finished: Finished,
    opening: &Opening,
) -> Result<PlanOutcome, Stopped> {
    let (planner, obstacle_rate, started) = (opening.kind, opening.obstacle_rate, opening.started);
    let Finished {
        outcome,
        smoothing,
        grid_moves,
        weight,
        fallback_used,
    } = finished;
    let Some(raw_path) = outcome.path else {
        let mut none = unreachable(problem, None, planner, weight, obstacle_rate, started);
        if problem.options.timed(problem.resolution_m).is_some() {
            // The point or hull can get there, but not against this current.
            none.no_path = Some(NoPath::current_too_strong(problem));
        }
        none.metrics.expanded_nodes = outcome.expanded;
        none.metrics.fallback_used = fallback_used;
        return Ok(none);
    };
    let r = problem.resolution_m;
    let path = if smoothing {
        // Shortcuts keep the hull's clearance, or the asked-for one if larger.
        let clearance_cells = (problem
            .options
            .clearance_m
            .max(problem.options.required_clearance_m()))
            / r;
        let timed = problem.options.timed(r);
        smoothing::smooth_timed(
            problem.grid,
            &raw_path,
            clearance_cells,
            timed.as_ref(),
            &opening.budget,
        )
        .map_err(|stopped| stopped.plus_expanded(outcome.expanded))?
    } else {
        raw_path.clone()
    };
    // Every path keeps the hull's clearance; one on the grid's own moves,
    // unsmoothed and without a cut corner, half a cell as well.
    let required_cells = problem.options.required_clearance_m() / r;
    let floor_cells = if grid_moves && !smoothing {
        required_cells.max(0.5)
    } else {
        required_cells
    };
    let min_clearance_m =
        metrics::path_clearance_above(problem.grid, &path, floor_cells).map(|c| c * r);
    let planning_time_ms = elapsed_ms(started);
    let (turning_points, turning_angle_rad) = metrics::turning(&path);
    let options = problem.options;
    let travel_time_s = options.travel(r).path_time_s(&path);
    let energy_kj = travel_time_s.map(|t| options.power.energy_kj(options.cruise_speed_mps, t));
    Ok(PlanOutcome {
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
            travel_time_s,
            energy_kj,
        },
        path,
        raw_path,
    })
}

/// Adds the expanded cells to an outcome when the options ask for them.
pub(crate) fn with_expanded(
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
