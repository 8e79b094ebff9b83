//! Lazy Theta* (Nash, Koenig & Tovey 2010): any-angle paths between cell
//! centres. A cell reached from `n` takes `n`'s parent as its own,
//! assuming the parent sees it; the assumption is checked only when the
//! cell is expanded, with the same conservative line of sight as smoothing
//! (a segment that touches a blocked square is blocked) and the hull's
//! clearance. When it fails, the cell falls back to its best expanded grid
//! neighbour, so every path is made of visible segments.

use super::dense::{DenseSearch, NO_PARENT};
use super::search::{SearchOutcome, Workspace};
use super::{
    Budget, GlobalPlanner, Opening, PlanError, PlanOptions, PlanOutcome, PlanProblem, PlannerKind,
    Unsupported,
};
use crate::grid::hull::HullMap;
use crate::grid::los::cells_visible;
use crate::grid::{Cell, Grid, DIRECTIONS};

impl PlannerKind {
    /// Lazy Theta*: any-angle paths through the cell centres.
    pub const THETA_STAR: Self = Self("theta_star");
}

/// How often the budget is checked, in expansions.
const CHECK_EVERY: u64 = 256;

/// Lazy Theta* as a planner, for the point or for the hull.
#[derive(Debug, Clone, Copy, Default)]
pub struct ThetaStar;

impl GlobalPlanner for ThetaStar {
    fn kind(&self) -> PlannerKind {
        PlannerKind::THETA_STAR
    }

    fn description(&self) -> &'static str {
        "Lazy Theta*: any-angle paths between cell centres, shorter than the grid's, keeping the hull's clearance."
    }

    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        let why = "plan with astar or improved_astar for this";
        if options.clearance_weight > 0.0 {
            return Err(Unsupported {
                option: "clearance_weight",
                detail: format!(
                    "theta_star measures paths by their length only, without a clearance \
                     cost: {why}"
                ),
            });
        }
        Ok(())
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        if let Err(e) = self.check(problem.options) {
            panic!(
                "theta_star was asked for an option it refuses: {}",
                e.detail
            );
        }
        let open = Opening::of(problem, self.kind());
        if let Some(none) = open.unreachable(problem, ws, 1.0) {
            return Ok(none);
        }
        let options = problem.options;
        // Segments keep the hull's clearance, or the asked-for one if larger.
        let clearance_cells =
            options.clearance_m.max(options.required_clearance_m()) / problem.resolution_m;
        let space = Space {
            grid: problem.grid,
            hull: open.setting.hull(),
            clearance_cells,
        };
        let dense: &mut DenseSearch = ws.scratch();
        let mut outcome = lazy_theta_star(&space, problem.start, problem.goal, dense, budget)?;
        if let Some(path) = outcome.path.take() {
            outcome.path = Some(space.refine(path));
        }
        let smoothing = options.smoothing.unwrap_or(true);
        let mut planned = open.finish(problem, outcome, smoothing, false, 1.0, false);
        if options.return_expanded {
            planned.expanded = Some(dense.expanded_cells());
        }
        Ok(planned)
    }
}

/// Where the vehicle may be and what it can see.
struct Space<'a> {
    grid: &'a Grid,
    hull: Option<&'a HullMap>,
    clearance_cells: f64,
}

impl Space<'_> {
    /// Whether the grid step `d` (an index into `DIRECTIONS`) from `(x, y)`
    /// is legal: for the hull, a move of its configuration space; for the
    /// point, onto a free cell, a diagonal only between two free cells.
    fn step(&self, x: i64, y: i64, d: usize) -> bool {
        let (dx, dy) = DIRECTIONS[d];
        match self.hull {
            Some(h) => {
                let i = self.grid.padded_index(Cell::new(x as u32, y as u32));
                h.moves()[i] >> d & 1 == 1
            }
            None => {
                let free = |x: i64, y: i64| !self.grid.is_blocked_xy(x, y);
                free(x + dx, y + dy) && (dx == 0 || dy == 0 || (free(x + dx, y) && free(x, y + dy)))
            }
        }
    }

    fn visible(&self, a: Cell, b: Cell) -> bool {
        cells_visible(self.grid, a, b, self.clearance_cells)
    }

    /// Whether the vehicle may stand on the cell.
    fn traversable(&self, c: Cell) -> bool {
        match self.hull {
            Some(h) => h.traversable(self.grid, c),
            None => self.grid.is_free(c),
        }
    }

    /// Pulls the path tight: drops a waypoint its neighbours see past, or
    /// moves it to an adjacent cell centre where both its segments stay
    /// visible and get shorter, until nothing changes (a bounded number of
    /// passes). The search puts bends at the centres its parents allow;
    /// this finds the nearby centres that bend less.
    fn refine(&self, mut path: Vec<Cell>) -> Vec<Cell> {
        let xy = |c: Cell| (i64::from(c.x), i64::from(c.y));
        for _ in 0..REFINE_PASSES {
            let mut changed = false;
            let mut i = 1;
            while i + 1 < path.len() {
                let (a, b) = (path[i - 1], path[i + 1]);
                if self.visible(a, b) {
                    path.remove(i);
                    changed = true;
                    continue;
                }
                let here = distance(xy(a), xy(path[i])) + distance(xy(path[i]), xy(b));
                let mut best = (here - 1e-9, path[i]);
                for (dx, dy) in DIRECTIONS {
                    let (x, y) = (i64::from(path[i].x) + dx, i64::from(path[i].y) + dy);
                    if !self.grid.contains(x, y) {
                        continue;
                    }
                    let c = Cell::new(x as u32, y as u32);
                    let through = distance(xy(a), (x, y)) + distance((x, y), xy(b));
                    if through < best.0
                        && self.traversable(c)
                        && self.visible(a, c)
                        && self.visible(c, b)
                    {
                        best = (through, c);
                    }
                }
                if best.1 != path[i] {
                    path[i] = best.1;
                    changed = true;
                }
                i += 1;
            }
            if !changed && !self.cut_corners(&mut path) {
                break;
            }
        }
        path
    }

    /// Bends earlier: for each waypoint, a centre on the segment leading to
    /// it that sees one of the next [`CUT_REACH`] waypoints directly, when
    /// that is shorter. Returns whether the path changed.
    fn cut_corners(&self, path: &mut Vec<Cell>) -> bool {
        let xy = |c: Cell| (i64::from(c.x), i64::from(c.y));
        let length = |p: &[Cell]| {
            p.windows(2)
                .map(|w| distance(xy(w[0]), xy(w[1])))
                .sum::<f64>()
        };
        for i in 1..path.len().saturating_sub(1) {
            let (a, b) = (xy(path[i - 1]), xy(path[i]));
            let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs());
            for k in (i + 1..path.len()).take(CUT_REACH) {
                let old = length(&path[i - 1..=k]);
                for t in 1..steps {
                    // The centre nearest the segment at this step.
                    let c = Cell::new(
                        (a.0 + (b.0 - a.0) * t / steps) as u32,
                        (a.1 + (b.1 - a.1) * t / steps) as u32,
                    );
                    let new = distance(a, xy(c)) + distance(xy(c), xy(path[k]));
                    if new < old - 1e-9
                        && self.traversable(c)
                        && self.visible(path[i - 1], c)
                        && self.visible(c, path[k])
                    {
                        path.splice(i..k, [c]);
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// Most passes of [`Space::refine`].
const REFINE_PASSES: usize = 64;
/// How many waypoints ahead [`Space::cut_corners`] looks.
const CUT_REACH: usize = 3;

fn distance(a: (i64, i64), b: (i64, i64)) -> f64 {
    (((a.0 - b.0).pow(2) + (a.1 - b.1).pow(2)) as f64).sqrt()
}

/// The search: start and goal are traversable.
fn lazy_theta_star(
    space: &Space<'_>,
    start: Cell,
    goal: Cell,
    ws: &mut DenseSearch,
    budget: &Budget,
) -> Result<SearchOutcome, super::Stopped> {
    let grid = space.grid;
    ws.reset(
        grid.width() as usize,
        grid.width() as usize * grid.height() as usize,
    );
    let xy = |c: Cell| (i64::from(c.x), i64::from(c.y));
    let goal_xy = xy(goal);
    let s = ws.index(i64::from(start.x), i64::from(start.y));
    ws.relax(s, 0.0, NO_PARENT, distance(xy(start), goal_xy));
    let mut expanded = 0u64;
    while let Some(node) = ws.pop() {
        let n = node as usize;
        expanded += 1;
        if expanded % CHECK_EVERY == 0 {
            budget.check(expanded)?;
        }
        let (x, y) = ws.coords(node);
        let here = ws.cell(node);
        // The lazy check: does the assumed parent see this cell?
        let parent = ws.parent(n);
        if parent != NO_PARENT && !space.visible(ws.cell(parent), here) {
            // The best expanded neighbour it can step from instead.
            let mut best = (f64::INFINITY, NO_PARENT);
            for (d, (dx, dy)) in DIRECTIONS.iter().enumerate() {
                let (mx, my) = (x + dx, y + dy);
                if !grid.contains(mx, my) {
                    continue;
                }
                let m = ws.index(mx, my);
                // The step back from the neighbour to here.
                let back = (d + 4) % 8;
                if ws.closed(m) && space.step(mx, my, back) {
                    let g = ws.g(m) + distance((mx, my), (x, y));
                    if g < best.0 {
                        best = (g, m as u32);
                    }
                }
            }
            ws.set(n, best.0, best.1);
        }
        if (x, y) == goal_xy {
            return Ok(SearchOutcome {
                cost_cells: ws.g(n),
                path: Some(ws.chain(node)),
                expanded,
            });
        }
        // Neighbours take this cell's parent, or this cell at the start.
        let from = match ws.parent(n) {
            NO_PARENT => node,
            p => p,
        };
        let from_xy = ws.coords(from);
        let from_g = ws.g(from as usize);
        for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            if !space.step(x, y, d) {
                continue;
            }
            let (mx, my) = (x + dx, y + dy);
            let m = ws.index(mx, my);
            let g = from_g + distance(from_xy, (mx, my));
            ws.relax(m, g, from, distance((mx, my), goal_xy));
        }
    }
    Ok(SearchOutcome {
        path: None,
        expanded,
        cost_cells: 0.0,
    })
}
