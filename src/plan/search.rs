//! The grid search shared by the A* planners: best-first search over the
//! padded grid with flat per-cell arrays, a bucketed open list with lazy
//! deletion (`open`), and buffers reused across queries (a
//! generation stamp replaces clearing).
//!
//! A node is expanded at most once: a closed node is never reopened. With
//! weight 1 and a consistent heuristic (Euclidean and octile both are on this
//! move model) that is still optimal; with an inflated weight it keeps the
//! search bounded by the size of the start's component instead of
//! re-expanding without end.
//!
//! Long because the search is one hot loop over the workspace's arrays
//! (the move model, the relaxation, the soft cost and the hull's check
//! share its locals), followed by its tests.

use super::open::OpenList;
use super::travel::{ground_speed_mps, Travel};
use super::{Budget, Heuristic, Stopped};
use crate::grid::current::CurrentField;
use crate::grid::hull::HullMap;
use crate::grid::{Cell, Grid};

const SQRT_2: f64 = std::f64::consts::SQRT_2;
/// `tan(22.5°)`: the bearing sector boundary between an axis and a diagonal.
const TAN_22_5: f64 = 0.414_213_562_373_095_03;
/// How many expansions pass between two budget checks.
const BUDGET_CHECK_EVERY: u64 = 1024;

pub(crate) use crate::grid::DIRECTIONS;

/// Which neighbours a node expands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moves {
    /// All 8 neighbours.
    Eight,
    /// The direction nearest to the goal's bearing and the two on each side
    /// of it: the half-plane facing the goal (the paper's five directions).
    FiveTowardGoal,
}

/// How one search runs.
#[derive(Debug, Clone, Copy)]
pub struct SearchParams {
    pub heuristic: Heuristic,
    /// `w` in `f = g + w·h`.
    pub weight: f64,
    /// Allow a diagonal step past one blocked orthogonal cell. A diagonal
    /// between two blocked cells is never allowed.
    pub corner_cutting: bool,
    pub moves: Moves,
}

/// Result of a search: the cell path (start to goal) if found, and the
/// number of expanded nodes.
#[derive(Debug, Clone)]
pub struct SearchOutcome {
    pub path: Option<Vec<Cell>>,
    pub expanded: u64,
    /// Path cost in cells (steps of 1 and √2, times the soft cost's factor
    /// and, minimising time, `V / s`), when found.
    pub cost_cells: f64,
}

/// Per-cell tag: the query's stamp above [`TAG_STAMP_SHIFT`] (`2·generation`
/// = seen this query, `2·generation + 1` = closed) and, below it, the
/// direction in [`DIRECTIONS`] of the step that reached the cell. The tags
/// are what almost every neighbour test reads, so they are kept apart from
/// `g` and small (4 bytes: a 512×512 map's tags fit in a core's L2 cache).
const TAG_STAMP_SHIFT: u32 = 3;
const TAG_DIRECTION: u32 = (1 << TAG_STAMP_SHIFT) - 1;
/// Generations before the tags are cleared (the stamp must fit the tag).
const MAX_GENERATION: u32 = (u32::MAX >> (TAG_STAMP_SHIFT + 1)) - 1;

/// Bytes a padded cell of the workspace holds: `g` as `f64` and a `u32` tag.
pub const BYTES_PER_CELL: usize = std::mem::size_of::<f64>() + std::mem::size_of::<u32>();
/// Bytes a padded cell adds for the current read at it (minimising time in
/// a non-uniform current).
pub const CURRENT_BYTES_PER_CELL: usize = std::mem::size_of::<[f32; 2]>();

/// Reusable search buffers: [`BYTES_PER_CELL`] a padded cell (`g` as `f64`,
/// a `u32` tag) plus the open list.
#[derive(Debug, Default)]
pub struct Workspace {
    g: Vec<f64>,
    tags: Vec<u32>,
    generation: u32,
    open: OpenList,
    /// The current at each cell's centre, for searches minimising time in
    /// a non-uniform current (made on first use).
    currents: Vec<[f32; 2]>,
    /// Other planners' own buffers, one of each type, made on first use.
    scratch: Vec<Box<dyn Scratch>>,
}

/// A planner's own reusable buffers, kept in the [`Workspace`] between
/// queries (Jump Point Search's and Theta*'s dense search state).
pub trait Scratch: std::any::Any + Send + Sync + std::fmt::Debug {
    /// Bytes its buffers hold, counted in [`Workspace::retained_bytes`].
    fn retained_bytes(&self) -> usize;
}

impl Workspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// A planner's own reusable buffers of type `T`, made on first use and
    /// kept with the rest of the workspace.
    pub fn scratch<T: Scratch + Default>(&mut self) -> &mut T {
        let is_t = |b: &dyn Scratch| (b as &dyn std::any::Any).is::<T>();
        let i = match self.scratch.iter().position(|b| is_t(&**b)) {
            Some(i) => i,
            None => {
                self.scratch.push(Box::new(T::default()));
                self.scratch.len() - 1
            }
        };
        (&mut *self.scratch[i] as &mut dyn std::any::Any)
            .downcast_mut()
            .expect("found by its type")
    }

    /// Bytes held by every buffer: the per-cell ones, the open list, and
    /// every planner's own scratch.
    pub fn retained_bytes(&self) -> usize {
        self.g.capacity() * std::mem::size_of::<f64>()
            + self.tags.capacity() * std::mem::size_of::<u32>()
            + self.currents.capacity() * CURRENT_BYTES_PER_CELL
            + self.open.retained_bytes()
            + self
                .scratch
                .iter()
                .map(|s| s.retained_bytes())
                .sum::<usize>()
    }

    /// The cells the last search expanded (closed), in index order.
    pub fn expanded_cells(&self, grid: &Grid) -> Vec<Cell> {
        let closed = self.generation * 2 + 1;
        self.tags[..grid.padded_len().min(self.tags.len())]
            .iter()
            .enumerate()
            .filter(|&(_, &t)| t >> TAG_STAMP_SHIFT == closed)
            .map(|(i, _)| grid.cell_at(i))
            .collect()
    }

    /// Number of cells the buffers are sized for.
    pub fn capacity_cells(&self) -> usize {
        self.tags.len()
    }

    fn prepare(&mut self, len: usize) {
        if self.tags.len() < len {
            self.g.resize(len, 0.0);
            self.tags.resize(len, 0);
        }
        self.open.clear();
        if self.generation >= MAX_GENERATION {
            self.tags.iter_mut().for_each(|t| *t = 0);
            self.generation = 0;
        }
        self.generation += 1;
    }
}

/// The index of the direction in [`DIRECTIONS`] nearest to the bearing
/// `(dx, dy)`. Integer offsets never fall exactly on a sector boundary.
#[inline]
pub(crate) fn nearest_direction(dx: i64, dy: i64) -> usize {
    let (ax, ay) = (dx.abs() as f64, dy.abs() as f64);
    if ay <= ax * TAN_22_5 {
        if dx >= 0 {
            0
        } else {
            4
        }
    } else if ax <= ay * TAN_22_5 {
        if dy >= 0 {
            2
        } else {
            6
        }
    } else {
        match (dx > 0, dy > 0) {
            (true, true) => 1,
            (false, true) => 3,
            (false, false) => 5,
            (true, false) => 7,
        }
    }
}

#[inline]
fn heuristic(h: Heuristic, dx: i64, dy: i64) -> f64 {
    // i64 → f64 is one instruction; u64 → f64 is several.
    let (ax, ay) = ((dx as f64).abs(), (dy as f64).abs());
    match h {
        // Not `hypot`: libm's overflow-safe version costs several times more.
        Heuristic::Euclidean => (ax * ax + ay * ay).sqrt(),
        Heuristic::Octile => ax.max(ay) + (SQRT_2 - 1.0) * ax.min(ay),
    }
}

/// Five adjacent directions from bit 0: rotated to start at the first one.
const FIVE: u8 = 0b1_1111;
/// The diagonal moves' bits in [`DIRECTIONS`] order.
const DIAGONALS: u8 = 0b1010_1010;

/// Map coordinates of an in-map padded index (`u32` division is the cheap one).
#[inline]
fn coordinates(index: usize, stride: i64) -> (i64, i64) {
    let (i, s) = (index as u32, stride as u32);
    (i64::from(i % s) - 1, i64::from(i / s) - 1)
}

/// The moves out of padded cell `i`, bit `d` for `DIRECTIONS[d]`: into a
/// free cell, and on a diagonal past free orthogonal cells (one of the two
/// is enough with corner cutting). Branch-free: the orthogonal neighbours
/// of diagonal `d` are `d − 1` and `d + 1`, a rotation of the free mask.
/// The three rows around `i` are read as slices (the blocked border keeps
/// them in range for any in-map cell).
#[inline]
fn legal_moves(blocked: &[bool], i: usize, stride: usize, corner_cutting: bool) -> u8 {
    let up = &blocked[i - stride - 1..i - stride + 2];
    let mid = &blocked[i - 1..i + 2];
    let down = &blocked[i + stride - 1..i + stride + 2];
    // DIRECTIONS order: E, SE, S, SW, W, NW, N, NE.
    let around = [
        mid[2], down[2], down[1], down[0], mid[0], up[0], up[1], up[2],
    ];
    let mut free = 0u8;
    for (d, &b) in around.iter().enumerate() {
        free |= u8::from(!b) << d;
    }
    let (before, after) = (free.rotate_left(1), free.rotate_right(1));
    let sides = if corner_cutting {
        before | after
    } else {
        before & after
    };
    free & (!DIAGONALS | sides)
}

/// Where a search may go and what a step costs, beyond the grid itself.
#[derive(Debug, Clone, Copy, Default)]
pub struct Terrain<'a> {
    /// Plan for a hull: moves from its configuration space, not the grid's
    /// free cells (corner cutting does not apply).
    pub hull: Option<&'a HullMap>,
    /// A soft clearance cost on top of the step length.
    pub soft: Option<SoftCost<'a>>,
    /// Minimise travel time in this current instead of length.
    pub time: Option<Travel<'a>>,
}

/// A step cost that grows near obstacles, in the spirit of Nav2's inflation
/// layer: a step of length `l` between cells `a` and `b` costs
/// `l · (1 + (p(a) + p(b)) / 2)` with `p(c) = weight · max(0, 1 − (d(c) − required) / decay)`,
/// `d(c)` the exact clearance of `c`'s centre. Every step costs at least its
/// length, so the Euclidean and octile heuristics stay consistent and A*
/// stays optimal for this cost.
#[derive(Debug, Clone, Copy)]
pub struct SoftCost<'a> {
    /// Exact centre clearance per padded cell, cells.
    pub clearance_cells: &'a [f32],
    /// Clearance at which the cost is largest (the hull's requirement), cells.
    pub required_cells: f64,
    /// Extra cost per unit length at the required clearance.
    pub weight: f64,
    /// Clearance beyond the required one over which the cost falls to zero, cells.
    pub decay_cells: f64,
}

impl SoftCost<'_> {
    /// The extra cost factor of one cell.
    #[inline]
    pub fn penalty(&self, padded: usize) -> f64 {
        let d = f64::from(self.clearance_cells[padded]);
        self.weight * (1.0 - (d - self.required_cells) / self.decay_cells).clamp(0.0, 1.0)
    }
}

/// Legal moves out of a padded cell.
trait MoveRule {
    fn moves(&self, i: usize) -> u8;
}

/// The point robot's moves: into free cells, corners per the option.
struct PointMoves<'a> {
    blocked: &'a [bool],
    stride: usize,
    corner_cutting: bool,
}

impl MoveRule for PointMoves<'_> {
    #[inline]
    fn moves(&self, i: usize) -> u8 {
        legal_moves(self.blocked, i, self.stride, self.corner_cutting)
    }
}

/// Precomputed moves (a hull's configuration space).
struct MaskMoves<'a>(&'a [u8]);

impl MoveRule for MaskMoves<'_> {
    #[inline]
    fn moves(&self, i: usize) -> u8 {
        self.0[i]
    }
}

/// One step of the search: padded cells `from` and `to`, its direction
/// `d` in [`DIRECTIONS`], the cell `(x, y)` it leaves, its length in cells,
/// and whether the search has not seen `to` this query (`fresh`).
#[derive(Clone, Copy)]
struct Step {
    from: usize,
    to: usize,
    d: usize,
    x: i64,
    y: i64,
    length: f64,
    fresh: bool,
}

/// The cost of one step.
trait StepCost {
    fn cost(&mut self, step: Step) -> f64;

    /// Readies the cost for a search from padded cell `i` at `(x, y)`.
    fn prime(&mut self, i: usize, x: i64, y: i64) {
        let _ = (i, x, y);
    }

    /// A lower bound on the cost of reaching a cell `(dx, dy)` away, on
    /// which the search's heuristic stands (the distance for lengths).
    fn estimate(&self, kind: Heuristic, dx: i64, dy: i64) -> f64 {
        heuristic(kind, dx, dy)
    }
}

/// The step's length.
struct Length;

impl StepCost for Length {
    #[inline]
    fn cost(&mut self, step: Step) -> f64 {
        step.length
    }
}

impl StepCost for SoftCost<'_> {
    #[inline]
    fn cost(&mut self, step: Step) -> f64 {
        step.length * (1.0 + 0.5 * (self.penalty(step.from) + self.penalty(step.to)))
    }
}

/// Travel time instead of length, in the units of length: a step costs its
/// cost on `C` times `V / s`, `s` the ground speed along it in the mean of
/// the currents at the two cell centres (so in still water exactly its
/// length), and infinity when the vehicle cannot make headway along it.
/// A non-uniform field is read once per cell the search sees, into the
/// workspace's current buffer (single precision), as it first sees it.
struct Timed<'a, C> {
    inner: C,
    field: &'a CurrentField,
    speed_mps: f64,
    resolution_m: f64,
    /// `V / s` per direction in a uniform current.
    uniform: Option<[f64; 8]>,
    /// The current at each padded cell's centre, valid for the cells seen.
    cells: &'a mut [[f32; 2]],
    units: [nalgebra::Vector2<f64>; 8],
    scale: f64,
}

/// The unit vectors of [`DIRECTIONS`].
fn unit_directions() -> [nalgebra::Vector2<f64>; 8] {
    DIRECTIONS.map(|(dx, dy)| nalgebra::Vector2::new(dx as f64, dy as f64).normalize())
}

impl<'a, C> Timed<'a, C> {
    fn new(inner: C, travel: Travel<'a>, cells: &'a mut [[f32; 2]]) -> Self {
        let v = travel.speed_mps;
        let factor = |c, e| ground_speed_mps(c, e, v).map_or(f64::INFINITY, |s| v / s);
        let units = unit_directions();
        let uniform = match travel.field {
            CurrentField::Uniform(c) => Some(units.map(|e| factor(*c, e))),
            _ => None,
        };
        Self {
            inner,
            field: travel.field,
            speed_mps: v,
            resolution_m: travel.resolution_m,
            uniform,
            cells,
            units,
            scale: travel.heuristic_scale(),
        }
    }

    /// Reads the field at the centre of cell `(x, y)` (padded index `i`):
    /// once a cell, so kept out of line of the step cost.
    #[inline(never)]
    fn read(&mut self, i: usize, x: i64, y: i64) {
        let r = self.resolution_m;
        let c = self.field.at(nalgebra::Point2::new(
            (x as f64 + 0.5) * r,
            (y as f64 + 0.5) * r,
        ));
        self.cells[i] = [c.x as f32, c.y as f32];
    }
}

impl<C: StepCost> StepCost for Timed<'_, C> {
    #[inline(always)]
    fn cost(&mut self, step: Step) -> f64 {
        let Step { from, to, d, .. } = step;
        let factor = match &self.uniform {
            Some(f) => f[d],
            None => {
                if step.fresh {
                    let (dx, dy) = DIRECTIONS[d];
                    self.read(to, step.x + dx, step.y + dy);
                }
                let (a, b) = (self.cells[from], self.cells[to]);
                let c = nalgebra::Vector2::new(
                    0.5 * (f64::from(a[0]) + f64::from(b[0])),
                    0.5 * (f64::from(a[1]) + f64::from(b[1])),
                );
                ground_speed_mps(c, self.units[d], self.speed_mps)
                    .map_or(f64::INFINITY, |s| self.speed_mps / s)
            }
        };
        self.inner.cost(step) * factor
    }

    fn prime(&mut self, i: usize, x: i64, y: i64) {
        if self.uniform.is_none() {
            self.read(i, x, y);
        }
    }

    /// In a uniform current the straight line's time, which no path beats
    /// (the points reachable in a given time form a disc drifting with the
    /// water) and which keeps the triangle inequality: exact in open water.
    /// Elsewhere the distance over `V + max |c|`.
    fn estimate(&self, kind: Heuristic, dx: i64, dy: i64) -> f64 {
        let CurrentField::Uniform(c) = self.field else {
            return self.inner.estimate(kind, dx, dy) * self.scale;
        };
        let (x, y) = (dx as f64, dy as f64);
        let d = (x * x + y * y).sqrt();
        if d == 0.0 {
            return 0.0;
        }
        let e = nalgebra::Vector2::new(x / d, y / d);
        ground_speed_mps(*c, e, self.speed_mps).map_or(f64::INFINITY, |s| d * self.speed_mps / s)
    }
}

/// Best-first search from `start` to `goal` (both free, inside the grid).
pub fn search(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    params: &SearchParams,
    ws: &mut Workspace,
    budget: &Budget,
) -> Result<SearchOutcome, Stopped> {
    search_on(grid, Terrain::default(), start, goal, params, ws, budget)
}

/// [`search`] on a terrain: a hull's configuration space and/or a soft
/// clearance cost (start and goal must be traversable for the hull).
pub fn search_on(
    grid: &Grid,
    terrain: Terrain<'_>,
    start: Cell,
    goal: Cell,
    params: &SearchParams,
    ws: &mut Workspace,
    budget: &Budget,
) -> Result<SearchOutcome, Stopped> {
    ws.prepare(grid.padded_len());
    let seen = ws.generation * 2;
    if terrain.time.is_some_and(|t| !t.field.is_uniform()) && ws.currents.len() < grid.padded_len()
    {
        ws.currents.resize(grid.padded_len(), [0.0; 2]);
    }
    let Workspace {
        g,
        tags,
        open,
        currents,
        ..
    } = ws;
    let buffers = Buffers {
        g,
        tags,
        open,
        seen,
    };
    let point = PointMoves {
        blocked: grid.blocked_padded(),
        stride: grid.stride(),
        corner_cutting: params.corner_cutting,
    };
    let query = Query {
        grid,
        start,
        goal,
        params,
        budget,
    };
    // One monomorphised search per combination: the point robot's loop
    // stays exactly as fast as before.
    match terrain.hull {
        None => with_costs(&query, &point, terrain, buffers, currents),
        Some(h) => with_costs(&query, &MaskMoves(h.moves()), terrain, buffers, currents),
    }
}

/// What one search is asked.
struct Query<'a> {
    grid: &'a Grid,
    start: Cell,
    goal: Cell,
    params: &'a SearchParams,
    budget: &'a Budget,
}

/// [`run`] with the step cost the terrain asks for.
fn with_costs<M: MoveRule>(
    query: &Query<'_>,
    rule: &M,
    terrain: Terrain<'_>,
    buffers: Buffers<'_>,
    currents: &mut [[f32; 2]],
) -> Result<SearchOutcome, Stopped> {
    match (terrain.soft, terrain.time) {
        (None, None) => run(query, rule, Length, buffers),
        (Some(soft), None) => run(query, rule, soft, buffers),
        (None, Some(t)) => run(query, rule, Timed::new(Length, t, currents), buffers),
        (Some(soft), Some(t)) => run(query, rule, Timed::new(soft, t, currents), buffers),
    }
}

/// The workspace taken apart for the borrow checker, with this query's stamp.
struct Buffers<'a> {
    g: &'a mut [f64],
    tags: &'a mut [u32],
    open: &'a mut OpenList,
    seen: u32,
}

/// The search proper.
fn run<M: MoveRule, C: StepCost>(
    query: &Query<'_>,
    rule: &M,
    mut cost: C,
    buffers: Buffers<'_>,
) -> Result<SearchOutcome, Stopped> {
    let &Query {
        grid,
        start,
        goal,
        params,
        budget,
    } = query;
    let Buffers {
        g: g_of,
        tags,
        open,
        seen,
    } = buffers;
    let stride = grid.stride() as i64;
    let offsets: [isize; 8] = DIRECTIONS.map(|(dx, dy)| (dy * stride + dx) as isize);
    let step_length: [f64; 8] =
        DIRECTIONS.map(|(dx, dy)| if dx != 0 && dy != 0 { SQRT_2 } else { 1.0 });
    let closed = seen + 1;
    let (gx, gy) = (i64::from(goal.x), i64::from(goal.y));
    let start_i = grid.padded_index(start);
    let goal_i = grid.padded_index(goal);
    let weight = params.weight;

    g_of[start_i] = 0.0;
    tags[start_i] = seen << TAG_STAMP_SHIFT;
    cost.prime(start_i, i64::from(start.x), i64::from(start.y));
    let h0 = cost.estimate(
        params.heuristic,
        gx - i64::from(start.x),
        gy - i64::from(start.y),
    );
    if h0 == f64::INFINITY {
        // No headway towards the goal in a uniform current: nothing can
        // reach it (the current sweeps every course that way aside).
        return Ok(SearchOutcome {
            path: None,
            expanded: 0,
            cost_cells: f64::INFINITY,
        });
    }
    open.push(weight * h0, 0.0, start_i as u32);
    let mut expanded = 0u64;

    while let Some(index) = open.pop() {
        let i = index as usize;
        let tag = &mut tags[i];
        if *tag >> TAG_STAMP_SHIFT == closed {
            continue; // stale: a better entry of this node came out first
        }
        *tag = closed << TAG_STAMP_SHIFT | (*tag & TAG_DIRECTION);
        let g = g_of[i];
        expanded += 1;
        if i == goal_i {
            return Ok(SearchOutcome {
                path: Some(reconstruct(grid, tags, &offsets, start_i, goal_i)),
                expanded,
                cost_cells: g,
            });
        }
        if expanded % BUDGET_CHECK_EVERY == 0 {
            budget.check(expanded)?;
        }
        let (cx, cy) = coordinates(i, stride);
        let directions = match params.moves {
            Moves::Eight => 0xff,
            Moves::FiveTowardGoal => {
                let first = (nearest_direction(gx - cx, gy - cy) + 6) % 8;
                FIVE.rotate_left(first as u32)
            }
        };
        let mut moves = rule.moves(i) & directions;
        while moves != 0 {
            let d = moves.trailing_zeros() as usize;
            moves &= moves - 1;
            let n = i.wrapping_add_signed(offsets[d]);
            let stamp = tags[n] >> TAG_STAMP_SHIFT;
            if stamp == closed {
                continue;
            }
            let step = cost.cost(Step {
                from: i,
                to: n,
                d,
                x: cx,
                y: cy,
                length: step_length[d],
                fresh: stamp != seen,
            });
            if step == f64::INFINITY {
                continue; // no headway against the current
            }
            let ng = g + step;
            if stamp == seen && ng >= g_of[n] {
                continue;
            }
            g_of[n] = ng;
            tags[n] = seen << TAG_STAMP_SHIFT | d as u32;
            let (dx, dy) = DIRECTIONS[d];
            let h = cost.estimate(params.heuristic, gx - (cx + dx), gy - (cy + dy));
            if h < f64::INFINITY {
                open.push(ng + weight * h, ng, n as u32);
            }
        }
    }
    Ok(SearchOutcome {
        path: None,
        expanded,
        cost_cells: f64::INFINITY,
    })
}

/// Walks the recorded directions back from the goal.
fn reconstruct(
    grid: &Grid,
    tags: &[u32],
    offsets: &[isize; 8],
    start_i: usize,
    goal_i: usize,
) -> Vec<Cell> {
    let mut path = vec![grid.cell_at(goal_i)];
    let mut i = goal_i;
    while i != start_i {
        let d = (tags[i] & TAG_DIRECTION) as usize;
        i = i.wrapping_add_signed(-offsets[d]);
        path.push(grid.cell_at(i));
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_direction_sectors() {
        assert_eq!(nearest_direction(5, 0), 0);
        assert_eq!(nearest_direction(5, 2), 0); // 21.8° → E
        assert_eq!(nearest_direction(5, 3), 1); // 31.0° → SE
        assert_eq!(nearest_direction(1, 1), 1);
        assert_eq!(nearest_direction(0, 4), 2);
        assert_eq!(nearest_direction(-3, 3), 3);
        assert_eq!(nearest_direction(-9, 1), 4);
        assert_eq!(nearest_direction(-2, -2), 5);
        assert_eq!(nearest_direction(1, -7), 6);
        assert_eq!(nearest_direction(4, -3), 7);
    }

    #[test]
    fn five_directions_face_the_goal() {
        // Goal due east: E, SE, NE, S and N are expanded; W, SW, NW are not.
        let first = (nearest_direction(10, 0) + 6) % 8;
        let dirs: Vec<_> = (0..5).map(|k| DIRECTIONS[(first + k) % 8]).collect();
        assert_eq!(dirs, [(0, -1), (1, -1), (1, 0), (1, 1), (0, 1)]);
    }

    #[test]
    fn workspace_is_reused_between_queries() {
        let grid = Grid::open(16, 16);
        let params = SearchParams {
            heuristic: Heuristic::Octile,
            weight: 1.0,
            corner_cutting: false,
            moves: Moves::Eight,
        };
        let mut ws = Workspace::new();
        let budget = Budget::unlimited();
        let a = search(
            &grid,
            Cell::new(0, 0),
            Cell::new(15, 15),
            &params,
            &mut ws,
            &budget,
        )
        .unwrap();
        let held = ws.retained_bytes();
        let b = search(
            &grid,
            Cell::new(0, 0),
            Cell::new(15, 15),
            &params,
            &mut ws,
            &budget,
        )
        .unwrap();
        assert_eq!(a.path, b.path);
        assert_eq!(a.expanded, b.expanded);
        assert_eq!(ws.retained_bytes(), held);
        assert_eq!(ws.expanded_cells(&grid).len() as u64, b.expanded);
        assert!((a.cost_cells - 15.0 * SQRT_2).abs() < 1e-9);
    }
}
