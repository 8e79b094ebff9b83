//! Classic A*: 8-connected, weight 1, optimal. The baseline of the paper's
//! comparison; with `allow_corner_cutting` it is the paper's "traditional A*".

use super::search::{search_on, Moves, SearchParams, Workspace};
use super::{
    with_expanded, Budget, GlobalPlanner, Opening, PlanError, PlanOutcome, PlanProblem, PlannerKind,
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
        let options = problem.options;
        let open = Opening::of(problem, self.kind(), budget)?;
        if let Some(none) = open.unreachable(problem, ws, 1.0) {
            return Ok(none);
        }
        let params = SearchParams {
            heuristic: options.heuristic,
            weight: 1.0,
            corner_cutting: options.astar.allow_corner_cutting,
            moves: Moves::Eight,
        };
        let outcome = search_on(
            problem.grid,
            open.setting.terrain(problem),
            problem.start,
            problem.goal,
            &params,
            ws,
            budget,
        )?;
        let smoothing = options.smoothing.unwrap_or(false);
        let planned = open.finish(
            problem,
            outcome,
            smoothing,
            !options.astar.allow_corner_cutting,
            1.0,
            false,
        )?;
        Ok(with_expanded(planned, problem, ws))
    }
}
