//! The paper's improved A*:
//! 1. evaluation `f = g + w·h` with `w = 1 − ln P` (`P` clamped below by
//!    `min_obstacle_rate`, or `w` given by the caller);
//! 2. five search directions facing the goal, never cutting corners, with a
//!    reported fallback to eight directions when five cannot reach the goal;
//! 3. Floyd smoothing (on by default).

use super::own::OwnOption;
use super::search::{search_on, Moves, SearchParams, Workspace};
use super::{
    with_expanded, Budget, GlobalPlanner, Opening, PlanError, PlanOutcome, PlanProblem, PlannerKind,
};

/// The improved A* of "Deep-Sea A*+".
#[derive(Debug, Clone, Copy, Default)]
pub struct ImprovedAStar;

/// `w = 1 − ln(max(P, min_obstacle_rate))`.
pub fn improved_weight(obstacle_rate: f64, min_obstacle_rate: f64) -> f64 {
    1.0 - obstacle_rate.max(min_obstacle_rate).ln()
}

/// Default lower clamp of the obstacle rate `P` in `w = 1 − ln P`
/// (`w ≤ 1 + ln 20 ≈ 4.0`).
pub const DEFAULT_MIN_OBSTACLE_RATE: f64 = 0.05;

/// Improved A*'s own option: `w` given instead of worked out from `P`.
pub const HEURISTIC_WEIGHT: OwnOption = OwnOption::number(
    "heuristic_weight",
    (0.0, true, 1000.0),
    None,
    "`w` in `f = g + w·h` instead of `1 − ln P`.",
);

/// Improved A*'s own option: the lower clamp of `P` in `w = 1 − ln P`.
pub const MIN_OBSTACLE_RATE: OwnOption = OwnOption::number(
    "min_obstacle_rate",
    (0.0, false, 1.0),
    Some(DEFAULT_MIN_OBSTACLE_RATE),
    "Lower clamp of `P` (so `w ≤ 1 − ln 0.05 ≈ 4.0` by default).",
);

/// Improved A*'s own option: `P` over the whole map instead of the
/// rectangle spanned by start and goal.
pub const WHOLE_MAP_OBSTACLE_RATE: OwnOption = OwnOption::flag(
    "whole_map_obstacle_rate",
    false,
    "Take `P` in `w = 1 − ln P` over the whole map instead of the rectangle spanned by start \
     and goal (the paper's), as implementations that weigh a map once do.",
);

impl GlobalPlanner for ImprovedAStar {
    fn kind(&self) -> PlannerKind {
        PlannerKind::IMPROVED_ASTAR
    }

    fn description(&self) -> &'static str {
        "The paper's improved A*: weighted evaluation 1 − ln P, five search directions, Floyd smoothing."
    }

    fn own_options(&self) -> &'static [OwnOption] {
        &[HEURISTIC_WEIGHT, MIN_OBSTACLE_RATE, WHOLE_MAP_OBSTACLE_RATE]
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        let options = problem.options;
        let mut open = Opening::of(problem, self.kind(), budget)?;
        if options.own.flag(&WHOLE_MAP_OBSTACLE_RATE) {
            open.obstacle_rate = problem.grid.obstacle_rate();
        }
        let min_obstacle_rate = options
            .own
            .number(&MIN_OBSTACLE_RATE)
            .unwrap_or(DEFAULT_MIN_OBSTACLE_RATE);
        let weight = options
            .own
            .number(&HEURISTIC_WEIGHT)
            .unwrap_or_else(|| improved_weight(open.obstacle_rate, min_obstacle_rate));
        if let Some(none) = open.unreachable(problem, ws, weight) {
            return Ok(none);
        }
        let mut params = SearchParams {
            heuristic: options.heuristic,
            weight,
            corner_cutting: false,
            moves: Moves::FiveTowardGoal,
        };
        let mut outcome = search_on(
            problem.grid,
            open.setting.terrain(problem),
            problem.start,
            problem.goal,
            &params,
            ws,
            budget,
        )?;
        let mut fallback = false;
        if outcome.path.is_none() {
            // Connected but not reachable with five directions (a maze, a
            // U-shaped bay): search again with all eight, counting both passes.
            fallback = true;
            params.moves = Moves::Eight;
            let first_expanded = outcome.expanded;
            outcome = search_on(
                problem.grid,
                open.setting.terrain(problem),
                problem.start,
                problem.goal,
                &params,
                ws,
                budget,
            )
            .map_err(|stopped| stopped.plus_expanded(first_expanded))?;
            outcome.expanded += first_expanded;
        }
        let smoothing = options.smoothing.unwrap_or(true);
        let planned = open.finish(problem, outcome, smoothing, true, weight, fallback)?;
        Ok(with_expanded(planned, problem, ws))
    }
}
