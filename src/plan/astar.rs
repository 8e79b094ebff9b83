//! Classic A*: 8-connected, weight 1, optimal. The baseline of the paper's
//! comparison; with `allow_corner_cutting` it is the paper's "traditional A*".

use std::time::Instant;

use super::search::{search_on, Moves, SearchParams, Workspace};
use super::{
    finish, unreachable, with_expanded, Budget, GlobalPlanner, PlanError, PlanOutcome, PlanProblem,
    PlannerKind, Setting,
};

/// Classic A*.
#[derive(Debug, Clone, Copy, Default)]
pub struct AStar;

/// Classic A*'s own options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AStarOptions {
    /// Allow a diagonal past one blocked orthogonal cell (the paper's
    /// "traditional A*"). The other planners never cut corners.
    pub allow_corner_cutting: bool,
}

impl GlobalPlanner for AStar {
    fn kind(&self) -> PlannerKind {
        PlannerKind::ASTAR
    }

    fn description(&self) -> &'static str {
        "Classic 8-connected A*: shortest paths on the grid, the paper's baseline."
    }

    fn optimal(&self) -> bool {
        true
    }

    fn own_options(&self) -> &'static [&'static str] {
        &["allow_corner_cutting"]
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        let started = Instant::now();
        let options = problem.options;
        let obstacle_rate = problem
            .grid
            .obstacle_rate_between(problem.start, problem.goal);
        let setting = Setting::of(problem);
        if !setting.reachable(problem) {
            return Ok(with_expanded(
                unreachable(
                    problem,
                    setting.hull(),
                    self.kind(),
                    1.0,
                    obstacle_rate,
                    started,
                ),
                problem,
                ws,
            ));
        }
        let params = SearchParams {
            heuristic: options.heuristic,
            weight: 1.0,
            corner_cutting: options.astar.allow_corner_cutting,
            moves: Moves::Eight,
        };
        let outcome = search_on(
            problem.grid,
            setting.terrain(),
            problem.start,
            problem.goal,
            &params,
            ws,
            budget,
        )?;
        let smoothing = options.smoothing.unwrap_or(false);
        Ok(with_expanded(
            finish(
                problem,
                self.kind(),
                outcome,
                smoothing,
                1.0,
                obstacle_rate,
                false,
                started,
            ),
            problem,
            ws,
        ))
    }
}
