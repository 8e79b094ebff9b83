//! Classic A*: 8-connected, weight 1, optimal. The baseline of the paper's
//! comparison; with `allow_corner_cutting` it is the paper's "traditional A*".

use super::own::OwnOption;
use super::search::{search_on, Moves, SearchParams, Workspace};
use super::{
    with_expanded, Budget, GlobalPlanner, Opening, PlanError, PlanOutcome, PlanProblem, PlannerKind,
};

/// Classic A*.
#[derive(Debug, Clone, Copy, Default)]
pub struct AStar;

/// Classic A*'s own option: a diagonal may pass one blocked orthogonal cell.
pub const ALLOW_CORNER_CUTTING: OwnOption = OwnOption::flag(
    "allow_corner_cutting",
    false,
    "Allow a diagonal step past one blocked orthogonal cell (the paper's \"traditional A*\"). \
     The other planners never cut corners.",
);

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

    fn own_options(&self) -> &'static [OwnOption] {
        &[ALLOW_CORNER_CUTTING]
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        let options = problem.options;
        let corner_cutting = options.own.flag(&ALLOW_CORNER_CUTTING);
        let open = Opening::of(problem, self.kind(), budget)?;
        if let Some(none) = open.unreachable(problem, ws, 1.0) {
            return Ok(none);
        }
        let params = SearchParams {
            heuristic: options.heuristic,
            weight: 1.0,
            corner_cutting,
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
        let planned = open.finish(problem, outcome, smoothing, !corner_cutting, 1.0, false)?;
        Ok(with_expanded(planned, problem, ws))
    }
}
