//! Rows of MovingAI characters: any text parses or is refused, and a grid
//! that parses can be planned on with every planner.
#![no_main]

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{Budget, PlanOptions, PlanProblem, PlannerKind, Workspace};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let rows: Vec<&str> = text.split('\n').collect();
    let Ok(grid) = Grid::from_rows(&rows, 1 << 14) else {
        return;
    };
    assert_eq!(grid.to_rows().len(), rows.len());
    let (w, h) = (grid.width(), grid.height());
    let (a, b) = (Cell::new(0, 0), Cell::new(w - 1, h - 1));
    let options = PlanOptions::default();
    if let Ok(problem) = PlanProblem::new(&grid, a, b, 1.0, &options) {
        let mut ws = Workspace::new();
        for kind in PlannerKind::all() {
            let outcome = kind.planner().plan(&problem, &mut ws, &Budget::unlimited()).unwrap();
            assert_eq!(outcome.found, grid.connected(a, b));
        }
    }
});
