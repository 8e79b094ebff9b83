//! The grid as a vehicle with a round hull sees it: its configuration space.
//!
//! A hull of radius `R` (the vehicle's radius plus a safety margin, in
//! cells) may stand on a cell when the exact clearance of the cell's centre
//! (distance to the nearest blocked square, the map's outside counting as
//! blocked) is at least `R`, and may move between two neighbouring cells
//! when the whole segment between their centres keeps that clearance.
//!
//! The segment rule needs no sampling. Along an orthogonal step between two
//! centres, the distance to any grid-aligned square is smallest at one of
//! the ends, so the step keeps `R` when both cells do. Along a diagonal
//! step, the distance to a square is smallest inside the segment only for
//! the squares on the anti-diagonal through the shared corner: the two
//! orthogonal cells (distance 0: never cut a corner) and, beyond them, cells
//! `k` steps further out at distance `k·√2`. So a diagonal keeps `R` when
//! both ends do and no blocked square of that anti-diagonal lies within `R`
//! of the corner.

use super::components::Components;
use super::field::DistanceField;
use super::{Cell, Grid, DIRECTIONS};
use crate::budget::{Budget, Stopped};

/// The configuration space of one hull radius on one grid.
#[derive(Debug, Clone)]
pub struct HullMap {
    radius_cells: f64,
    /// Centre clearances are exact up to this, and this above it, cells.
    cap_cells: f64,
    /// Padded like the grid: `true` where the hull cannot stand.
    blocked: Vec<bool>,
    /// Legal moves per padded cell, bit `d` for `DIRECTIONS[d]`.
    moves: Vec<u8>,
    /// Clearance of each padded cell's centre, exact up to the cap, cells
    /// (0 where blocked).
    clearance_cells: Vec<f32>,
    traversable: usize,
    components: Components,
}

impl HullMap {
    /// The configuration space of a hull of `radius_cells` (0 is a point:
    /// every free cell, no corner cutting), with centre clearances exact up
    /// to `cap_cells` (at least the radius; infinite for all of them).
    pub fn new(grid: &Grid, radius_cells: f64, cap_cells: f64) -> Self {
        Self::new_within(grid, radius_cells, cap_cells, &Budget::unlimited())
            .expect("an unlimited budget never stops")
    }

    /// [`HullMap::new`] within a request's budget, checked every row (a
    /// 2048² map with a wide hull takes seconds).
    pub fn new_within(
        grid: &Grid,
        radius_cells: f64,
        cap_cells: f64,
        budget: &Budget,
    ) -> Result<Self, Stopped> {
        let cap_cells = cap_cells.max(radius_cells);
        let (w, h) = (grid.width(), grid.height());
        let stride = grid.stride();
        let len = grid.padded_len();
        let clearance_cells = centre_clearances(grid, cap_cells, budget)?;
        let mut blocked = vec![true; len];
        let mut traversable = 0;
        // Compared as stored, in f32: rounding keeps order, so a clearance
        // of at least the radius (the cap among them, whatever its f32
        // rounding) is never taken for less.
        let radius_f32 = radius_cells as f32;
        for (i, &c) in clearance_cells.iter().enumerate() {
            if !grid.blocked_padded()[i] && c >= radius_f32 {
                blocked[i] = false;
                traversable += 1;
            }
        }
        let mut moves = vec![0u8; len];
        let step = |dx: i64, dy: i64| dy as isize * stride as isize + dx as isize;
        for y in 0..i64::from(h) {
            budget.check(0)?;
            let row = (y as usize + 1) * stride + 1;
            for x in 0..i64::from(w) {
                let i = row + x as usize;
                if blocked[i] {
                    continue;
                }
                let at = |delta: isize| blocked[(i as isize + delta) as usize];
                let mut mask = 0u8;
                for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
                    if at(step(dx, dy)) {
                        continue;
                    }
                    // A diagonal with both orthogonal cells clear enough:
                    // the anti-diagonal squares are then farther than `R`
                    // from the corner too (k·√2 > (k − ½)·√2 ≥ R).
                    let ok = dx == 0
                        || dy == 0
                        || (!at(step(dx, 0)) && !at(step(0, dy)))
                        || diagonal_keeps(grid, x, y, dx, dy, radius_cells);
                    mask |= u8::from(ok) << d;
                }
                moves[i] = mask;
            }
        }
        budget.check(0)?;
        let components = Components::label_with(grid, &blocked, Some(&moves));
        Ok(Self {
            radius_cells,
            cap_cells,
            blocked,
            moves,
            clearance_cells,
            traversable,
            components,
        })
    }

    /// The hull radius this map was built for, cells.
    pub fn radius_cells(&self) -> f64 {
        self.radius_cells
    }

    /// Centre clearances are exact up to this, cells.
    pub fn cap_cells(&self) -> f64 {
        self.cap_cells
    }

    /// Whether the hull may stand on the cell (inside the map, clear enough).
    pub fn traversable(&self, grid: &Grid, cell: Cell) -> bool {
        grid.contains(i64::from(cell.x), i64::from(cell.y))
            && !self.blocked[grid.padded_index(cell)]
    }

    /// Number of cells the hull may stand on.
    pub fn traversable_count(&self) -> usize {
        self.traversable
    }

    /// Whether the hull can get from `a` to `b`.
    pub fn connected(&self, grid: &Grid, a: Cell, b: Cell) -> bool {
        if !self.traversable(grid, a) || !self.traversable(grid, b) {
            return false;
        }
        self.components.of(a) == self.components.of(b)
    }

    #[inline]
    pub(crate) fn moves(&self) -> &[u8] {
        &self.moves
    }

    #[inline]
    pub(crate) fn clearance_padded(&self) -> &[f32] {
        &self.clearance_cells
    }
}

/// The clearance of every free cell's centre (padded like the grid, 0 where
/// blocked, cells), exact up to `cap` and `cap` above it, compared in `f32`
/// as the maps keep it.
///
/// The nearest blocked square to a free centre always has a free
/// neighbour (the segment to it would otherwise cross a nearer one), so
/// only those boundary squares matter. For a small cap each of them marks
/// the centres within the cap around it; when that would be more work than
/// a whole-map distance field (a large cap), the field gives the exact
/// values instead.
fn centre_clearances(grid: &Grid, cap: f64, budget: &Budget) -> Result<Vec<f32>, Stopped> {
    let (w, h) = (i64::from(grid.width()), i64::from(grid.height()));
    let stride = grid.stride();
    let blocked = grid.blocked_padded();
    let mut out = vec![0.0f32; grid.padded_len()];
    // Padded indices of the blocked cells inside the map with a free neighbour.
    let neighbours: Vec<isize> = DIRECTIONS
        .iter()
        .map(|&(dx, dy)| dy as isize * stride as isize + dx as isize)
        .collect();
    let mut boundary: Vec<usize> = Vec::new();
    for y in 0..h as usize {
        let row = (y + 1) * stride + 1;
        for i in row..row + w as usize {
            if blocked[i]
                && neighbours
                    .iter()
                    .any(|&d| !blocked[(i as isize + d) as usize])
            {
                boundary.push(i);
            }
        }
    }
    // The offsets from a square to the centres within `cap` of it, with
    // their distances.
    let reach = if cap.is_finite() {
        cap.ceil() as i64 + 1
    } else {
        i64::MAX
    };
    let offsets: Vec<(i64, i64, f32)> = if reach <= 64 {
        (-reach..=reach)
            .flat_map(|dy| (-reach..=reach).map(move |dx| (dx, dy)))
            .filter_map(|(dx, dy)| {
                let ex = (dx.abs() as f64 - 0.5).max(0.0);
                let ey = (dy.abs() as f64 - 0.5).max(0.0);
                let d = ex.hypot(ey);
                (d < cap).then_some((dx, dy, d as f32))
            })
            .collect()
    } else {
        Vec::new()
    };
    let cells = grid.cell_count();
    let dilate = reach <= 64 && boundary.len().saturating_mul(offsets.len()) <= 8 * cells;
    budget.check(0)?;
    let field = (!dilate).then(|| DistanceField::new(grid, 1.0));
    for y in 0..h {
        budget.check(0)?;
        for x in 0..w {
            let i = (y as usize + 1) * stride + x as usize + 1;
            if blocked[i] {
                continue;
            }
            out[i] = match &field {
                Some(f) => f.centre_clearance_m(Cell::new(x as u32, y as u32)).min(cap) as f32,
                // The map's edge, exactly; the squares come next.
                None => {
                    let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                    cx.min(cy).min(w as f64 - cx).min(h as f64 - cy).min(cap) as f32
                }
            };
        }
    }
    if dilate {
        let deltas: Vec<(isize, i64, i64, f32)> = offsets
            .iter()
            .map(|&(dx, dy, d)| (dy as isize * stride as isize + dx as isize, dx, dy, d))
            .collect();
        for (k, &b) in boundary.iter().enumerate() {
            if k % 1024 == 0 {
                budget.check(0)?;
            }
            let (bx, by) = ((b % stride) as i64 - 1, (b / stride) as i64 - 1);
            // Squares at least `reach` from the edges need no bounds checks.
            let inside = bx >= reach && by >= reach && bx + reach < w && by + reach < h;
            for &(delta, dx, dy, d) in &deltas {
                if !inside && !grid.contains(bx + dx, by + dy) {
                    continue;
                }
                let i = (b as isize + delta) as usize;
                if !blocked[i] && d < out[i] {
                    out[i] = d;
                }
            }
        }
    }
    Ok(out)
}

/// Whether the diagonal step from `(x, y)` by `(dx, dy)` keeps `radius`
/// cells from every blocked square on the anti-diagonal through the shared
/// corner (both ends are known to be clear enough). A point (radius 0)
/// never passes a blocked orthogonal cell: no corner cutting.
fn diagonal_keeps(grid: &Grid, x: i64, y: i64, dx: i64, dy: i64, radius: f64) -> bool {
    if radius == 0.0 {
        return !grid.is_blocked_xy(x + dx, y) && !grid.is_blocked_xy(x, y + dy);
    }
    diagonal_clearance(grid, x, y, dx, dy, radius) >= radius
}

/// The widest route's clearance between two free cells for a point that
/// never cuts corners: the largest `c` such that some 8-connected path
/// keeps clearance `c` along its whole length (cells), and where that
/// route is narrowest. `None` when no point path joins them.
///
/// A bottleneck ("widest path") Dijkstra over the exact clearance of the
/// cells and of the diagonal steps. `hull` may be the configuration space
/// of any radius on this grid: only its centre clearances (kept for every
/// free cell) are read, so the answer is exact up to its cap (a hull's
/// widest route when it does not fit is narrower than its radius).
pub fn widest_route(grid: &Grid, hull: &HullMap, a: Cell, b: Cell) -> Option<(f64, Cell)> {
    use std::collections::BinaryHeap;
    if !grid.connected(a, b) {
        return None;
    }
    let stride = grid.stride() as i64;
    let clearance = hull.clearance_padded();
    let blocked = grid.blocked_padded();
    let len = grid.padded_len();
    // Best bottleneck found so far per cell, as f32 bits (non-negative
    // floats order as their bits do), and where it is narrowest.
    let mut best = vec![-1.0f32; len];
    let mut narrowest = vec![u32::MAX; len];
    let mut done = vec![false; len];
    let (ai, bi) = (grid.padded_index(a), grid.padded_index(b));
    best[ai] = clearance[ai];
    narrowest[ai] = ai as u32;
    let mut heap = BinaryHeap::new();
    heap.push((clearance[ai].to_bits(), ai as u32));
    while let Some((bits, i)) = heap.pop() {
        let i = i as usize;
        if done[i] {
            continue;
        }
        done[i] = true;
        let here = f32::from_bits(bits);
        if i == bi {
            return Some((f64::from(here), grid.cell_at(narrowest[i] as usize)));
        }
        let (x, y) = ((i as i64 % stride) - 1, (i as i64 / stride) - 1);
        for &(dx, dy) in &DIRECTIONS {
            let n = ((y + dy + 1) * stride + x + dx + 1) as usize;
            if blocked[n] || done[n] {
                continue;
            }
            let mut edge = clearance[n].min(here);
            if dx != 0 && dy != 0 {
                edge = edge.min(diagonal_clearance(grid, x, y, dx, dy, f64::from(edge)) as f32);
            }
            if edge > best[n] {
                best[n] = edge;
                // The step's own limit is its far cell, or the corner when
                // the diagonal is narrower than both ends.
                narrowest[n] = if edge < here { n as u32 } else { narrowest[i] };
                heap.push((edge.to_bits(), n as u32));
            }
        }
    }
    None
}

/// The clearance the anti-diagonal squares leave a diagonal step, capped
/// at `cap` (the step's ends already limit it to that): the two orthogonal
/// cells (distance 0), then outwards along the anti-diagonal from
/// `(x+dx, y)` by `(dx, -dy)` and from `(x, y+dy)` by `(-dx, dy)`, the
/// `k`-th cell `k·√2` from the corner.
fn diagonal_clearance(grid: &Grid, x: i64, y: i64, dx: i64, dy: i64, cap: f64) -> f64 {
    let mut result = cap;
    for (ox, oy, sx, sy) in [(x + dx, y, dx, -dy), (x, y + dy, -dx, dy)] {
        let mut k = 0i64;
        while (std::f64::consts::SQRT_2 * k as f64) < result {
            if grid.is_blocked_xy(ox + k * sx, oy + k * sy) {
                result = std::f64::consts::SQRT_2 * k as f64;
                break;
            }
            k += 1;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cap_at_the_radius_keeps_every_clear_cell() {
        // 0.65 has no exact f32: capped clearances stored as f32 round below
        // it, yet the cells past the cap are clear.
        let g = Grid::from_rows_str(&["........", "..@.....", "......@@", "........"]).unwrap();
        for cap in [0.65, 0.65 + 1e-12, 2.0] {
            let hull = HullMap::new(&g, 0.65, cap);
            assert!(hull.traversable(&g, Cell::new(4, 1)), "cap {cap}");
            assert!(!hull.traversable(&g, Cell::new(0, 0)), "cap {cap}");
            assert_eq!(hull.traversable_count(), 5, "cap {cap}");
        }
    }

    #[test]
    fn capped_clearances_are_the_exact_ones_up_to_the_cap() {
        // Scattered blocks (dense and sparse parts) and a long wall.
        let rows: Vec<String> = (0..37u32)
            .map(|y| {
                (0..53u32)
                    .map(|x| {
                        let dense = x < 20 && (x * 7 + y * 13) % 5 == 0;
                        let sparse = (x * 31 + y * 17) % 41 == 0;
                        if dense || sparse || (y == 30 && x > 25) {
                            '@'
                        } else {
                            '.'
                        }
                    })
                    .collect()
            })
            .collect();
        let g = Grid::from_rows(&rows, u64::MAX).unwrap();
        let field = DistanceField::new(&g, 1.0);
        // Small caps dilate from the boundary; large ones use the field.
        for cap in [0.5, 1.0, 1.5, 2.9, 7.0, 70.0, f64::INFINITY] {
            let c = centre_clearances(&g, cap, &Budget::unlimited()).unwrap();
            for y in 0..g.height() {
                for x in 0..g.width() {
                    let cell = Cell::new(x, y);
                    let got = f64::from(c[g.padded_index(cell)]);
                    let want = if g.is_free(cell) {
                        field.centre_clearance_m(cell).min(cap)
                    } else {
                        0.0
                    };
                    assert!(
                        (got - want).abs() < 1e-5,
                        "cap {cap}, {cell}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn one_cell_door_admits_half_a_cell_only() {
        // A wall with a one-cell door at x = 2.
        let g = Grid::from_rows_str(&[
            ".....", ".....", ".....", "@@.@@", ".....", ".....", ".....",
        ])
        .unwrap();
        let (a, b) = (Cell::new(2, 1), Cell::new(2, 5));
        assert!(HullMap::new(&g, 0.5, f64::INFINITY).connected(&g, a, b));
        assert!(!HullMap::new(&g, 0.51, f64::INFINITY).connected(&g, a, b));
        let hull = HullMap::new(&g, 0.51, f64::INFINITY);
        let (width, at) = widest_route(&g, &hull, a, b).unwrap();
        assert!((width - 0.5).abs() < 1e-6, "{width}");
        // The narrowest place is the door.
        assert_eq!(at, Cell::new(2, 3));
    }

    #[test]
    fn diagonal_gap_between_two_blocks() {
        // Blocks at (0, 0) and (2, 2) leave a √2-wide diagonal gap through (1, 1).
        let g = Grid::from_rows_str(&["@..", "...", "..@"]).unwrap();
        // (1, 1)'s centre is √0.5 from both corners.
        let hull = HullMap::new(&g, 0.7, f64::INFINITY);
        assert!(hull.traversable(&g, Cell::new(1, 1)));
        let hull = HullMap::new(&g, 0.71, f64::INFINITY);
        assert!(!hull.traversable(&g, Cell::new(1, 1)));
    }

    #[test]
    fn diagonal_past_far_squares() {
        // The diagonal (1,1)→(2,2) passes the corner (2,2); blocked (3,0) is
        // one anti-diagonal step beyond (2,1), √2 from that corner.
        let rows = [".......", ".......", ".......", ".......", "......."];
        let mut g = Grid::from_rows_str(&rows).unwrap();
        g.set_blocked(Cell::new(3, 0), true);
        let moves_of = |h: &HullMap, c: Cell| h.moves()[g.padded_index(c)];
        // Radius 0.5: every cell here has 0.5 (the map edge at least), and
        // the SE diagonal from (1, 1) is clear.
        let h = HullMap::new(&g, 0.5, f64::INFINITY);
        assert_ne!(moves_of(&h, Cell::new(1, 1)) & 0b10, 0);
        assert!(diagonal_keeps(&g, 1, 1, 1, 1, 1.4));
        assert!(!diagonal_keeps(&g, 1, 1, 1, 1, 1.42));
        assert_ne!(
            moves_of(&HullMap::new(&g, 1.4, f64::INFINITY), Cell::new(1, 1)) & 0b10,
            0
        );
        assert_eq!(
            moves_of(&HullMap::new(&g, 1.42, f64::INFINITY), Cell::new(1, 1)) & 0b10,
            0
        );
    }
}
