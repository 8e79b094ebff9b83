//! Jump Point Search (Harabor & Grastien), the variant without corner
//! cutting: optimal on the 8-connected grid where a diagonal step needs
//! both cells beside it free, the same moves and costs as classic A*.
//!
//! Straight jumps scan 64 cells a step on the bit rows of [`BitGrid`] (and
//! its transposed copy for columns), as in block-based JPS; a diagonal
//! jump steps one cell at a time and looks both ways straight at each.
//! Without corner cutting a diagonal move has no forced neighbours, and a
//! straight move east has one at `n + (0, ±1)` when `n − (1, ∓0) + (0, ±1)`
//! is blocked and `n + (0, ±1)` is free (and likewise for the other
//! directions). No preprocessing: the map may change between queries.

use super::dense::{DenseSearch, NO_PARENT};
use super::search::{SearchOutcome, Workspace};
use super::{
    Budget, GlobalPlanner, Opening, PlanError, PlanOptions, PlanOutcome, PlanProblem, PlannerKind,
    Stopped, Unsupported,
};
use crate::grid::bits::{BitGrid, Scan};
use crate::grid::Cell;

impl PlannerKind {
    /// Jump Point Search: classic A*'s optimal paths, far fewer expansions.
    pub const JPS: Self = Self("jps");
}

/// Jump Point Search as a planner: the point robot on the grid's own
/// moves, with uniform step costs (it refuses a hull, the soft clearance
/// cost and corner cutting, which change the moves or their costs).
#[derive(Debug, Clone, Copy, Default)]
pub struct Jps;

impl GlobalPlanner for Jps {
    fn kind(&self) -> PlannerKind {
        PlannerKind::JPS
    }

    fn description(&self) -> &'static str {
        "Jump Point Search: the same shortest paths as classic A* from far fewer expansions (a point robot only)."
    }

    fn optimal(&self) -> bool {
        true
    }

    fn check(&self, options: &PlanOptions) -> Result<(), Unsupported> {
        let refused = [
            (
                options.vehicle_radius_m > 0.0,
                "vehicle_radius_m",
                "plans for a point, not a hull",
            ),
            (
                options.safety_margin_m > 0.0,
                "safety_margin_m",
                "plans for a point, without a margin",
            ),
            (
                options.clearance_weight > 0.0,
                "clearance_weight",
                "needs uniform step costs, not a clearance cost",
            ),
            (
                options.minimises_time_in_current(),
                "objective",
                "needs uniform step costs, not travel times in a current",
            ),
        ];
        match refused.into_iter().find(|(set, _, _)| *set) {
            Some((_, option, what)) => Err(Unsupported {
                option,
                detail: format!(
                    "jps {what}: it jumps over the grid's own moves at uniform cost; plan with \
                     astar or improved_astar for this"
                ),
            }),
            None => Ok(()),
        }
    }

    fn workspace_bound_bytes(&self, cells: usize, _options: &PlanOptions) -> usize {
        // Its own dense search state; it plans for distance only.
        cells * WORKSPACE_BYTES_PER_CELL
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
        let jws: &mut JpsWorkspace = ws.scratch();
        let found = jump_point_search(
            &problem.grid.bits(),
            problem.start,
            problem.goal,
            jws,
            budget,
        )?;
        // The path is the jump points (the same polyline as every cell of
        // it, measured in far fewer segments); the raw path lists every cell.
        let (cost_cells, jump_points, cells) = match found.path {
            Some(p) => (p.length_cells, Some(p.jump_points), Some(p.cells)),
            None => (0.0, None, None),
        };
        let outcome = SearchOutcome {
            cost_cells,
            path: jump_points,
            expanded: found.expanded,
        };
        let smoothing = problem.options.smoothing.unwrap_or(false);
        let mut planned = open.finish(problem, outcome, smoothing, true, 1.0, false)?;
        if let Some(cells) = cells {
            planned.raw_path = cells;
        }
        if problem.options.return_expanded {
            planned.expanded = Some(jws.expanded_cells());
        }
        Ok(planned)
    }
}

const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// How often the budget is checked, in expansions.
const CHECK_EVERY: u64 = 256;

/// A path found by [`jump_point_search`].
#[derive(Debug, Clone, PartialEq)]
pub struct JpsPath {
    /// The jump points from start to goal.
    pub jump_points: Vec<Cell>,
    /// Every cell from start to goal (the lines between jump points filled in).
    pub cells: Vec<Cell>,
    /// Length in cells (1 a straight step, √2 a diagonal one).
    pub length_cells: f64,
}

/// What a search did.
#[derive(Debug, Clone, PartialEq)]
pub struct JpsOutcome {
    pub path: Option<JpsPath>,
    /// Jump points taken off the open list.
    pub expanded: u64,
}

/// Jump Point Search's memory: the dense search memory of [`DenseSearch`].
pub type JpsWorkspace = DenseSearch;

/// Bytes of search memory per cell of the map.
pub const WORKSPACE_BYTES_PER_CELL: usize = super::dense::BYTES_PER_CELL;

/// The octile distance: the length of the shortest 8-connected path on an
/// empty grid.
fn octile(a: (i64, i64), b: (i64, i64)) -> f64 {
    let (dx, dy) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
    let (lo, hi) = (dx.min(dy), dx.max(dy));
    (hi - lo) as f64 + SQRT_2 * lo as f64
}

struct Search<'a> {
    map: &'a BitGrid,
    goal: (i64, i64),
}

impl Search<'_> {
    fn free(&self, x: i64, y: i64) -> bool {
        !self.map.is_blocked(x, y)
    }

    /// The jump point straight from `(x, y)` towards `(dx, dy)`, if any.
    fn straight(&self, x: i64, y: i64, dx: i64, dy: i64) -> Option<(i64, i64)> {
        let (goal_along, goal_on_line, from) = if dy == 0 {
            (self.goal.0, self.goal.1 == y, x)
        } else {
            (self.goal.1, self.goal.0 == x, y)
        };
        let dir = dx + dy;
        let (stop, forced) = match self.map.scan(x, y, dx, dy) {
            Scan::Forced(c) => (c, true),
            Scan::Blocked(c) => (c, false),
        };
        // The goal ends the jump if the scan passes it.
        if goal_on_line {
            let ahead = (goal_along - from) * dir;
            let reach = (stop - from) * dir;
            if ahead > 0 && (ahead < reach || (ahead == reach && forced)) {
                return Some(self.goal);
            }
        }
        if !forced {
            return None;
        }
        Some(if dy == 0 { (stop, y) } else { (x, stop) })
    }

    /// The jump point diagonally from `(x, y)` towards `(dx, dy)`, if any.
    fn diagonal(&self, mut x: i64, mut y: i64, dx: i64, dy: i64) -> Option<(i64, i64)> {
        loop {
            // No corner cutting: both cells beside the step must be free.
            if !(self.free(x + dx, y) && self.free(x, y + dy) && self.free(x + dx, y + dy)) {
                return None;
            }
            x += dx;
            y += dy;
            if (x, y) == self.goal
                || self.straight(x, y, dx, 0).is_some()
                || self.straight(x, y, 0, dy).is_some()
            {
                return Some((x, y));
            }
        }
    }

    fn jump(&self, x: i64, y: i64, (dx, dy): (i64, i64)) -> Option<(i64, i64)> {
        if dx != 0 && dy != 0 {
            self.diagonal(x, y, dx, dy)
        } else {
            self.straight(x, y, dx, dy)
        }
    }

    /// The directions worth jumping in from `(x, y)`, reached from `parent`:
    /// all eight at the start, else the natural ones and the forced ones.
    fn successors(&self, x: i64, y: i64, parent: Option<(i64, i64)>, out: &mut Vec<(i64, i64)>) {
        out.clear();
        let Some((px, py)) = parent else {
            out.extend(crate::grid::DIRECTIONS);
            return;
        };
        let (dx, dy) = ((x - px).signum(), (y - py).signum());
        if dx != 0 && dy != 0 {
            out.extend([(dx, 0), (0, dy), (dx, dy)]);
            return;
        }
        out.push((dx, dy));
        // The side axis of a straight move, both ways.
        let (sx, sy) = (dy.abs(), dx.abs());
        for s in [-1, 1] {
            let (ox, oy) = (s * sx, s * sy);
            let back_blocked = !self.free(x - dx + ox, y - dy + oy);
            if back_blocked && self.free(x + ox, y + oy) {
                out.push((ox, oy));
                out.push((dx + ox, dy + oy));
            }
        }
    }
}

/// Searches `map` from `start` to `goal` (both free), optimal for the
/// 8-connected moves without corner cutting.
pub fn jump_point_search(
    map: &BitGrid,
    start: Cell,
    goal: Cell,
    ws: &mut JpsWorkspace,
    budget: &Budget,
) -> Result<JpsOutcome, Stopped> {
    ws.reset(
        map.width() as usize,
        map.width() as usize * map.height() as usize,
    );
    let goal_xy = (i64::from(goal.x), i64::from(goal.y));
    let start_xy = (i64::from(start.x), i64::from(start.y));
    let search = Search { map, goal: goal_xy };
    let s = ws.index(start_xy.0, start_xy.1);
    ws.relax(s, 0.0, NO_PARENT, octile(start_xy, goal_xy));
    let mut expanded = 0u64;
    let mut directions = Vec::with_capacity(8);
    while let Some(node) = ws.pop() {
        let n = node as usize;
        expanded += 1;
        if expanded % CHECK_EVERY == 0 {
            budget.check(expanded)?;
        }
        let (x, y) = ws.coords(node);
        if (x, y) == goal_xy {
            return Ok(JpsOutcome {
                path: Some(reconstruct(ws, node)),
                expanded,
            });
        }
        let parent = (ws.parent(n) != NO_PARENT).then(|| ws.coords(ws.parent(n)));
        search.successors(x, y, parent, &mut directions);
        for &d in &directions {
            let Some((jx, jy)) = search.jump(x, y, d) else {
                continue;
            };
            let g = ws.g(n) + octile((x, y), (jx, jy));
            ws.relax(ws.index(jx, jy), g, node, octile((jx, jy), goal_xy));
        }
    }
    Ok(JpsOutcome {
        path: None,
        expanded,
    })
}

/// The jump points back from `end`, and the cells between them.
fn reconstruct(ws: &JpsWorkspace, end: u32) -> JpsPath {
    let jump_points = ws.chain(end);
    let mut cells = vec![jump_points[0]];
    for pair in jump_points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let dx = i64::from(b.x).cmp(&i64::from(a.x)) as i64;
        let dy = i64::from(b.y).cmp(&i64::from(a.y)) as i64;
        let (mut x, mut y) = (i64::from(a.x), i64::from(a.y));
        while (x, y) != (i64::from(b.x), i64::from(b.y)) {
            x += dx;
            y += dy;
            cells.push(Cell::new(x as u32, y as u32));
        }
    }
    JpsPath {
        length_cells: ws.g(end as usize),
        jump_points,
        cells,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    /// An ordered key for a non-negative `f64`.
    fn key(f: f64) -> u64 {
        f.to_bits()
    }

    /// Dijkstra over the 8-connected moves without corner cutting: the
    /// optimum JPS must match.
    fn dijkstra(g: &BitGrid, start: Cell, goal: Cell) -> Option<f64> {
        let (w, h) = (i64::from(g.width()), i64::from(g.height()));
        let mut dist = vec![f64::INFINITY; (w * h) as usize];
        let mut open = BinaryHeap::new();
        let s = (i64::from(start.y) * w + i64::from(start.x)) as usize;
        dist[s] = 0.0;
        open.push(Reverse((key(0.0), s)));
        while let Some(Reverse((k, i))) = open.pop() {
            let d = f64::from_bits(k);
            if d > dist[i] {
                continue;
            }
            let (x, y) = (i as i64 % w, i as i64 / w);
            if (x, y) == (i64::from(goal.x), i64::from(goal.y)) {
                return Some(d);
            }
            for (dx, dy) in crate::grid::DIRECTIONS {
                let (nx, ny) = (x + dx, y + dy);
                if g.is_blocked(nx, ny)
                    || (dx != 0 && dy != 0 && (g.is_blocked(x + dx, y) || g.is_blocked(x, y + dy)))
                {
                    continue;
                }
                let nd = d + if dx != 0 && dy != 0 { SQRT_2 } else { 1.0 };
                let j = (ny * w + nx) as usize;
                if nd < dist[j] {
                    dist[j] = nd;
                    open.push(Reverse((key(nd), j)));
                }
            }
        }
        None
    }

    /// The path is made of legal moves, and its length adds up.
    fn check_path(g: &BitGrid, path: &JpsPath, start: Cell, goal: Cell) {
        assert_eq!(path.cells.first(), Some(&start));
        assert_eq!(path.cells.last(), Some(&goal));
        let mut length = 0.0;
        for pair in path.cells.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (x, y) = (i64::from(a.x), i64::from(a.y));
            let (dx, dy) = (i64::from(b.x) - x, i64::from(b.y) - y);
            assert!(dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0));
            assert!(!g.is_blocked(x + dx, y + dy));
            if dx != 0 && dy != 0 {
                assert!(
                    !g.is_blocked(x + dx, y) && !g.is_blocked(x, y + dy),
                    "a cut corner at {a}"
                );
                length += SQRT_2;
            } else {
                length += 1.0;
            }
        }
        assert!((length - path.length_cells).abs() < 1e-9);
    }

    #[test]
    fn lengths_equal_dijkstra_on_random_grids() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut ws = JpsWorkspace::default();
        let (mut found, mut none) = (0, 0);
        for case in 0..400u64 {
            let (w, h) = (1 + (next() % 90) as u32, 1 + (next() % 70) as u32);
            let density = next() % 45;
            let blocked: Vec<bool> = (0..w * h).map(|_| next() % 100 < density).collect();
            let g = BitGrid::new(w, h, |x, y| blocked[(y * w + x) as usize]);
            let free: Vec<Cell> = (0..h)
                .flat_map(|y| (0..w).map(move |x| Cell::new(x, y)))
                .filter(|c| !blocked[(c.y * w + c.x) as usize])
                .collect();
            if free.is_empty() {
                continue;
            }
            for _ in 0..5 {
                let start = free[(next() % free.len() as u64) as usize];
                let goal = free[(next() % free.len() as u64) as usize];
                let outcome =
                    jump_point_search(&g, start, goal, &mut ws, &Budget::unlimited()).unwrap();
                match (dijkstra(&g, start, goal), outcome.path) {
                    (Some(best), Some(path)) => {
                        assert!(
                            (best - path.length_cells).abs() < 1e-9,
                            "case {case}: {w}×{h} {start}→{goal}: {} against {best}",
                            path.length_cells
                        );
                        check_path(&g, &path, start, goal);
                        found += 1;
                    }
                    (None, None) => none += 1,
                    (best, path) => {
                        panic!("case {case}: {start}→{goal}: {best:?} against {path:?}")
                    }
                }
            }
        }
        // Both kinds of answer were exercised.
        assert!(
            found > 1000 && none > 100,
            "{found} found, {none} without a path"
        );
    }

    #[test]
    fn the_start_is_the_goal() {
        let g = BitGrid::new(3, 3, |_, _| false);
        let c = Cell::new(1, 1);
        let out = jump_point_search(&g, c, c, &mut JpsWorkspace::default(), &Budget::unlimited())
            .unwrap();
        let path = out.path.unwrap();
        assert_eq!(path.cells, vec![c]);
        assert_eq!(path.length_cells, 0.0);
    }

    #[test]
    fn a_passed_deadline_stops_the_search() {
        use std::time::{Duration, Instant};
        let g = BitGrid::new(400, 400, |x, y| x % 4 == 2 && y % 50 != 7);
        let passed = Budget::unlimited()
            .with_deadline(Instant::now() - Duration::from_secs(1), Duration::ZERO);
        let r = jump_point_search(
            &g,
            Cell::new(0, 0),
            Cell::new(399, 399),
            &mut JpsWorkspace::default(),
            &passed,
        );
        assert!(matches!(r, Err(Stopped::DeadlineExceeded { .. })), "{r:?}");
    }
}
