//! Lazy Theta* (Nash, Koenig & Tovey 2010): any-angle paths between cell
//! centres. A cell reached from `n` takes `n`'s parent as its own,
//! assuming the parent sees it; the assumption is checked only when the
//! cell is expanded, with the same conservative line of sight as smoothing
//! (a segment that touches a blocked square is blocked) and the hull's
//! clearance. When it fails, the cell falls back to its best expanded grid
//! neighbour, so every path is made of visible segments.
//!
//! Minimising time in a non-uniform current, a parent's line costs a
//! sample of the field every piece; the search keeps the lines it costed
//! in a small direct-mapped memo, since the cells round an expanded one
//! share its parent and ask for the same lines again.

use super::dense::{DenseSearch, NO_PARENT};
use super::search::{SearchOutcome, Workspace};
use super::tighten::{self, distance, Segments};
use super::travel::Travel;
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

    fn workspace_bound_bytes(&self, cells: usize, options: &PlanOptions) -> usize {
        // Its own dense search state, and planning for time the current at
        // each cell and the costs of the lines it tried.
        let timed = super::timed_bytes_per_cell(options);
        cells * (super::dense::BYTES_PER_CELL + timed) + if timed > 0 { LINE_MEMO_BYTES } else { 0 }
    }

    fn plan(
        &self,
        problem: &PlanProblem<'_>,
        ws: &mut Workspace,
        budget: &Budget,
    ) -> Result<PlanOutcome, PlanError> {
        self.check(problem.options)?;
        let open = Opening::of(problem, self.kind(), budget)?;
        if let Some(none) = open.unreachable(problem, ws, 1.0) {
            return Ok(none);
        }
        let options = problem.options;
        // Segments keep the hull's clearance, or the asked-for one if larger.
        let clearance_cells =
            options.clearance_m.max(options.required_clearance_m()) / problem.resolution_m;
        let time = options.timed(problem.resolution_m);
        let space = Space {
            grid: problem.grid,
            hull: open.setting.hull(),
            clearance_cells,
            heuristic_scale: time.as_ref().map_or(1.0, Travel::heuristic_scale),
            time,
        };
        let dense: &mut DenseSearch = ws.scratch();
        let mut outcome = lazy_theta_star(&space, problem.start, problem.goal, dense, budget)?;
        if let Some(path) = outcome.path.take() {
            let expanded = outcome.expanded;
            outcome.path = Some(
                tighten::refine(&space, path, budget)
                    .map_err(|stopped| stopped.plus_expanded(expanded))?,
            );
        }
        let smoothing = options.smoothing.unwrap_or(true);
        let mut planned = open.finish(problem, outcome, smoothing, false, 1.0, false)?;
        if options.return_expanded {
            planned.expanded = Some(dense.expanded_cells());
        }
        Ok(planned)
    }
}

/// Where the vehicle may be, what it can see, and what a segment costs.
struct Space<'a> {
    grid: &'a Grid,
    hull: Option<&'a HullMap>,
    clearance_cells: f64,
    /// Minimise travel time in this current instead of length.
    time: Option<Travel<'a>>,
    /// What the distance to the goal is multiplied by to stay a lower bound.
    heuristic_scale: f64,
}

impl Space<'_> {
    /// A lower bound on the cost from `a` to the goal: in a uniform
    /// current the straight line's time (no path is faster), elsewhere the
    /// distance scaled by `V / (V + max |c|)` minimising time.
    fn estimate(&self, a: (i64, i64), goal: (i64, i64)) -> f64 {
        match &self.time {
            Some(t) if t.field.is_uniform() => tighten::segment_cost(Some(t), a, goal),
            _ => distance(a, goal) * self.heuristic_scale,
        }
    }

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
}

impl Segments for Space<'_> {
    fn grid(&self) -> &Grid {
        self.grid
    }

    fn visible(&self, a: Cell, b: Cell) -> bool {
        cells_visible(self.grid, a, b, self.clearance_cells)
    }

    fn traversable(&self, c: Cell) -> bool {
        match self.hull {
            Some(h) => h.traversable(self.grid, c),
            None => self.grid.is_free(c),
        }
    }

    fn cost(&self, a: (i64, i64), b: (i64, i64)) -> f64 {
        tighten::segment_cost(self.time.as_ref(), a, b)
    }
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
    let h0 = space.estimate(xy(start), goal_xy);
    if h0 == f64::INFINITY {
        // No headway towards the goal in a uniform current: unreachable.
        return Ok(SearchOutcome {
            path: None,
            expanded: 0,
            cost_cells: 0.0,
        });
    }
    ws.relax(s, 0.0, NO_PARENT, h0);
    let mut memo = space
        .time
        .as_ref()
        .is_some_and(|t| !t.field.is_uniform())
        .then(LineMemo::new);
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
                    let g = ws.g(m) + space.cost((mx, my), (x, y));
                    if g < best.0 {
                        best = (g, m as u32);
                    }
                }
            }
            if best.1 == NO_PARENT {
                // Every step in is against too strong a current (only
                // minimising time; in still water the neighbour that
                // queued this cell can always step to it).
                continue;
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
            if ws.closed(m) {
                continue; // relaxing it would change nothing
            }
            let line = match memo.as_mut() {
                Some(memo) => memo.cost(from, m as u32, || space.cost(from_xy, (mx, my))),
                None => space.cost(from_xy, (mx, my)),
            };
            let mut best = (from_g + line, from);
            if memo.is_some() && from != node {
                // In a non-uniform current time has no triangle inequality:
                // the parent's straight line can be slower than the step
                // from here (in a uniform one it never is).
                let step = ws.g(n) + space.cost((x, y), (mx, my));
                if step < best.0 {
                    best = (step, node);
                }
            }
            let h = space.estimate((mx, my), goal_xy);
            if best.0 < f64::INFINITY && h < f64::INFINITY {
                ws.relax(m, best.0, best.1, h);
            }
        }
    }
    Ok(SearchOutcome {
        path: None,
        expanded,
        cost_cells: 0.0,
    })
}

/// The costs of the parent lines a search in a non-uniform current has
/// already asked for, direct-mapped on `(parent, cell)`. Such a line costs
/// a sample of the field every piece, and the cells round an expanded one
/// share its parent, so their neighbours ask for the same lines again.
struct LineMemo {
    slots: Vec<(u64, f64)>,
}

/// Bytes of a Theta* search's line memo (planning for time in a
/// non-uniform current).
pub const LINE_MEMO_BYTES: usize = LineMemo::SLOTS * std::mem::size_of::<(u64, f64)>();

impl LineMemo {
    /// Slots, a power of two (64 KiB).
    const SLOTS: usize = 1 << 12;

    fn new() -> Self {
        Self {
            slots: vec![(u64::MAX, 0.0); Self::SLOTS],
        }
    }

    /// The cost of the line from `from` to `to`, computed by `cost` when
    /// not kept.
    fn cost(&mut self, from: u32, to: u32, cost: impl FnOnce() -> f64) -> f64 {
        let key = u64::from(from) << 32 | u64::from(to);
        let slot = (key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - Self::SLOTS.trailing_zeros()))
            as usize;
        match self.slots[slot] {
            (k, c) if k == key => c,
            _ => {
                let c = cost();
                self.slots[slot] = (key, c);
                c
            }
        }
    }
}
