//! No-go zones burned into a grid: every cell whose square a zone touches
//! (closed squares, so a zone's edge along a cell's side blocks that cell)
//! becomes blocked. A zone is a polygon with holes, in cell units (`x`
//! along the columns, `y` down the rows, a cell `(c, r)` the square
//! `[c, c+1] × [r, r+1]`); a cell entirely inside a hole stays free.

use nalgebra::Point2;

use super::Grid;
use crate::budget::{Budget, Stopped};

/// A polygon: its outer ring, then its holes; each ring closed (first
/// point = last) or not, in cell units.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    pub rings: Vec<Vec<Point2<f64>>>,
}

impl Zone {
    /// The ring edges, each ring closed.
    fn edges(&self) -> impl Iterator<Item = (Point2<f64>, Point2<f64>)> + '_ {
        self.rings.iter().flat_map(|ring| {
            let n = ring.len();
            (0..n).map(move |i| (ring[i], ring[(i + 1) % n]))
        })
    }

    /// Whether a point is inside the zone (even-odd over all rings, so
    /// holes are outside), with the crossings [`burn`] computes.
    pub fn contains(&self, p: Point2<f64>) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if let Some(x) = Edge::new(a, b).crossing(p.y) {
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

/// An edge sorted by height (`top.y <= bottom.y`), with its run in x per
/// unit of y.
#[derive(Debug, Clone, Copy)]
struct Edge {
    top: Point2<f64>,
    bottom: Point2<f64>,
    dx_dy: f64,
}

impl Edge {
    fn new(a: Point2<f64>, b: Point2<f64>) -> Self {
        let (top, bottom) = if a.y <= b.y { (a, b) } else { (b, a) };
        let dy = bottom.y - top.y;
        let dx_dy = if dy > 0.0 {
            (bottom.x - top.x) / dy
        } else {
            0.0
        };
        Self { top, bottom, dx_dy }
    }

    /// The edge's x at height `y`, which it spans.
    #[inline]
    fn x_at(&self, y: f64) -> f64 {
        if y == self.top.y {
            self.top.x
        } else if y == self.bottom.y {
            self.bottom.x
        } else {
            self.top.x + (y - self.top.y) * self.dx_dy
        }
    }

    /// Where the edge crosses the line at height `y`, counted half-open
    /// (an edge ending on the line counts on one side only), as the
    /// even-odd rule counts it.
    #[inline]
    fn crossing(&self, y: f64) -> Option<f64> {
        (self.top.y <= y && y < self.bottom.y).then(|| self.x_at(y))
    }

    /// The x extent of the part of the edge within the closed band
    /// `y0 <= y <= y0 + 1`, if it reaches the band.
    #[inline]
    fn x_range_in_band(&self, y0: f64) -> Option<(f64, f64)> {
        let (p, q) = (self.top, self.bottom);
        let (lo, hi) = (p.y.max(y0), q.y.min(y0 + 1.0));
        if lo > hi {
            return None;
        }
        if p.y == q.y {
            return Some((p.x.min(q.x), p.x.max(q.x)));
        }
        let (x0, x1) = (self.x_at(lo), self.x_at(hi));
        Some((x0.min(x1), x0.max(x1)))
    }
}

/// `⌊x⌋` clamped to `0..=hi`, inline (the baseline x86-64 target has no
/// rounding instruction, and `f64::floor` is a library call there).
#[inline]
fn floor_within(x: f64, hi: f64) -> f64 {
    let x = x.clamp(-1.0, hi + 1.0);
    let t = x as i64 as f64;
    (if t > x { t - 1.0 } else { t }).clamp(0.0, hi)
}

/// `⌈x⌉` clamped to `0..=hi`.
#[inline]
fn ceil_within(x: f64, hi: f64) -> f64 {
    let x = x.clamp(-1.0, hi + 1.0);
    let t = x as i64 as f64;
    (if t < x { t + 1.0 } else { t }).clamp(0.0, hi)
}

/// `⌈x⌉ − 1` clamped to `0..=hi`: the first square `[c, c+1]` that
/// reaches `x` from the left.
#[inline]
fn ceil_less_one_within(x: f64, hi: f64) -> f64 {
    let x = x.clamp(-1.0, hi + 1.0);
    let t = x as i64 as f64;
    (if t < x { t } else { t - 1.0 }).clamp(0.0, hi)
}

/// Blocks every cell of `grid` a zone touches; returns how many cells
/// became blocked (free before).
///
/// A scanline pass: each zone's edges, sorted by height, are walked down
/// the rows its box spans, with only the edges that reach a row looked at
/// in it. An edge blocks the run of cells its part within the row's band
/// touches; the cells between a row's centre-line crossings, paired in
/// order (the even-odd rule), are inside. The work is the rows each edge
/// spans plus the cells blocked, not the box's cells times the edges; the
/// budget is checked every few thousand edge-rows.
pub fn burn(grid: &mut Grid, zones: &[Zone], budget: &Budget) -> Result<usize, Stopped> {
    let h = f64::from(grid.height());
    let mut sweeps: Vec<Sweep> = Vec::with_capacity(zones.len());
    for zone in zones {
        budget.check(0)?;
        sweeps.extend(Sweep::of(zone, h));
    }
    sweeps.sort_by_key(|s| s.first);
    let mut row = Row::default();
    let mut blocked = 0;
    // Edges looked at since the budget was last checked.
    let mut work = 0usize;
    // Bands of rows, each with every zone that reaches it: the rows a band
    // touches stay in the cache while thousands of zones are burned into
    // them (a zone at a time down the map would miss it on every row).
    let mut live: Vec<usize> = Vec::new();
    let mut next = 0;
    for band in (0..grid.height()).step_by(BAND_ROWS) {
        let band_last = (band + BAND_ROWS as u32 - 1).min(grid.height() - 1);
        while next < sweeps.len() && sweeps[next].first <= band_last {
            live.push(next);
            next += 1;
        }
        live.retain(|&i| sweeps[i].last >= band);
        for &i in &live {
            let sweep = &mut sweeps[i];
            for r in sweep.first.max(band)..=sweep.last.min(band_last) {
                work += sweep.active.len() + 1;
                if work >= CHECK_EVERY {
                    work = 0;
                    budget.check(0)?;
                }
                blocked += sweep.burn_row(r, grid, &mut row);
            }
        }
    }
    if blocked > 0 {
        grid.forget_derived();
    }
    Ok(blocked)
}

/// Rows burned together, for every zone that reaches them (256 KiB of the
/// largest map's cells).
const BAND_ROWS: usize = 128;

/// One zone on its way down the rows: its edges by height, and those that
/// reach the current row.
struct Sweep {
    edges: Vec<Edge>,
    next: usize,
    active: Vec<Edge>,
    first: u32,
    last: u32,
}

/// A row's scratch: centre-line crossings and runs of cells to block.
#[derive(Default)]
struct Row {
    crossings: Vec<f64>,
    runs: Vec<(f64, f64)>,
}

impl Sweep {
    /// The sweep of `zone` over a map of `h` rows, if it reaches one.
    fn of(zone: &Zone, h: f64) -> Option<Self> {
        let mut edges: Vec<Edge> = zone.edges().map(|(a, b)| Edge::new(a, b)).collect();
        edges.sort_by(|e, f| e.top.y.total_cmp(&f.top.y));
        let y_min = edges.first()?.top.y;
        let y_max = edges.iter().map(|e| e.bottom.y).fold(f64::MIN, f64::max);
        // Rows whose closed band meets [y_min, y_max], within the map.
        let first = (y_min.floor() - 1.0).max(0.0);
        let last = y_max.floor().min(h - 1.0);
        (first <= last).then(|| Self {
            edges,
            next: 0,
            active: Vec::new(),
            first: first as u32,
            last: last as u32,
        })
    }

    /// Blocks what the zone touches in row `r` (rows come in order);
    /// returns how many cells became blocked.
    fn burn_row(&mut self, r: u32, grid: &mut Grid, row: &mut Row) -> usize {
        let w = f64::from(grid.width());
        let y0 = f64::from(r);
        while self.next < self.edges.len() && self.edges[self.next].top.y <= y0 + 1.0 {
            self.active.push(self.edges[self.next]);
            self.next += 1;
        }
        if self.active.iter().any(|e| e.bottom.y < y0) {
            self.active.retain(|e| e.bottom.y >= y0);
        }
        row.crossings.clear();
        row.runs.clear();
        for e in &self.active {
            if let Some((x0, x1)) = e.x_range_in_band(y0) {
                // Squares [c, c+1] with c + 1 >= x0 and c <= x1, in the map.
                if x1 >= 0.0 && x0 <= w {
                    row.runs
                        .push((ceil_less_one_within(x0, w - 1.0), floor_within(x1, w - 1.0)));
                }
            }
            if let Some(x) = e.crossing(y0 + 0.5) {
                row.crossings.push(x);
            }
        }
        row.crossings.sort_by(f64::total_cmp);
        // Centres c + 0.5 in [x_2k, x_2k+1) are inside: c from ⌈x_2k − ½⌉
        // to ⌈x_2k+1 − ½⌉ − 1.
        for pair in row.crossings.chunks_exact(2) {
            if pair[1] <= 0.5 || pair[0] > w - 0.5 {
                continue;
            }
            let from = ceil_within(pair[0] - 0.5, w - 1.0);
            let to = ceil_less_one_within(pair[1] - 0.5, w - 1.0);
            if from <= to {
                row.runs.push((from, to));
            }
        }
        // The row's runs merged, each cell blocked once.
        row.runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut blocked = 0;
        let mut merged: Option<(f64, f64)> = None;
        for &(from, to) in &row.runs {
            merged = match merged {
                Some((f, t)) if from <= t + 1.0 => Some((f, t.max(to))),
                Some((f, t)) => {
                    blocked += grid.block_run_kept(r, f as u32, t as u32);
                    Some((from, to))
                }
                None => Some((from, to)),
            };
        }
        if let Some((f, t)) = merged {
            blocked += grid.block_run_kept(r, f as u32, t as u32);
        }
        blocked
    }
}

/// Edge-rows of work between checks of the budget (tens of microseconds).
const CHECK_EVERY: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    /// The definition, cell by cell: a cell is blocked when an edge meets
    /// its closed square (Liang–Barsky clipping) or its centre is inside.
    fn oracle(grid: &mut Grid, zones: &[Zone]) -> usize {
        fn touches_square(a: Point2<f64>, b: Point2<f64>, c: f64, r: f64) -> bool {
            let d = b - a;
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            for (p, q) in [
                (-d.x, a.x - c),
                (d.x, c + 1.0 - a.x),
                (-d.y, a.y - r),
                (d.y, r + 1.0 - a.y),
            ] {
                if p == 0.0 {
                    if q < 0.0 {
                        return false;
                    }
                } else if p < 0.0 {
                    t0 = t0.max(q / p);
                } else {
                    t1 = t1.min(q / p);
                }
                if t0 > t1 {
                    return false;
                }
            }
            true
        }
        let mut blocked = 0;
        for r in 0..grid.height() {
            for c in 0..grid.width() {
                let (x, y) = (f64::from(c), f64::from(r));
                let hit = zones.iter().any(|z| {
                    z.edges().any(|(a, b)| touches_square(a, b, x, y))
                        || z.contains(Point2::new(x + 0.5, y + 0.5))
                });
                let cell = Cell::new(c, r);
                if hit && grid.is_free(cell) {
                    grid.set_blocked(cell, true);
                    blocked += 1;
                }
            }
        }
        blocked
    }

    /// A generator of fixed-seed numbers in [0, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn the_scanline_blocks_exactly_what_the_definition_blocks() {
        // 300 generated zones on a 40 × 30 map: star-shaped rings (some
        // self-crossing), some reaching past the map, with and without
        // holes, with vertices on the cell lattice for a third of them.
        let mut rng = Lcg(7);
        let mut differing = 0;
        for case in 0..300 {
            let mut ring = |cx: f64, cy: f64, radius: f64, n: usize, snap: bool| {
                (0..n)
                    .map(|k| {
                        let angle =
                            std::f64::consts::TAU * (k as f64 + rng.next() * 0.9) / n as f64;
                        let rho = radius * (0.3 + 0.7 * rng.next());
                        let (mut x, mut y) = (cx + rho * angle.cos(), cy + rho * angle.sin());
                        if snap {
                            (x, y) = (x.round(), y.round());
                        }
                        Point2::new(x, y)
                    })
                    .collect::<Vec<_>>()
            };
            let snap = case % 3 == 0;
            let (cx, cy) = (
                -5.0 + 50.0 * Lcg(case).next(),
                -5.0 + 40.0 * Lcg(case + 999).next(),
            );
            let n = 3 + case as usize % 20;
            let mut rings = vec![ring(cx, cy, 4.0 + (case % 17) as f64, n, snap)];
            if case % 4 == 1 {
                rings.push(ring(cx, cy, 2.0, 5, snap));
            }
            let zones = [Zone { rings }];
            let (mut fast, mut slow) = (Grid::open(40, 30), Grid::open(40, 30));
            let n_fast = burn(&mut fast, &zones, &Budget::unlimited()).unwrap();
            let n_slow = oracle(&mut slow, &zones);
            if fast.to_rows() != slow.to_rows() || n_fast != n_slow {
                differing += 1;
                eprintln!("case {case}: {n_fast} blocked against {n_slow}");
            }
        }
        assert_eq!(differing, 0);
    }

    #[test]
    fn a_spent_budget_stops_the_burn() {
        let zone = Zone {
            rings: vec![ring(&[(1.0, 1.0), (9.0, 1.0), (9.0, 9.0)])],
        };
        let spent = Budget::unlimited().with_deadline(
            std::time::Instant::now() - std::time::Duration::from_millis(5),
            std::time::Duration::from_millis(1),
        );
        let mut g = Grid::open(10, 10);
        assert!(matches!(
            burn(&mut g, &[zone], &spent),
            Err(Stopped::DeadlineExceeded { deadline_ms: 1, .. })
        ));
    }

    fn ring(points: &[(f64, f64)]) -> Vec<Point2<f64>> {
        points.iter().map(|&(x, y)| Point2::new(x, y)).collect()
    }

    #[test]
    fn a_square_with_a_hole_blocks_what_it_touches() {
        // Outer square from (1.5, 1.5) to (8.5, 8.5); a hole from (3, 3) to (7, 7).
        let zone = Zone {
            rings: vec![
                ring(&[(1.5, 1.5), (8.5, 1.5), (8.5, 8.5), (1.5, 8.5)]),
                ring(&[(3.0, 3.0), (7.0, 3.0), (7.0, 7.0), (3.0, 7.0), (3.0, 3.0)]),
            ],
        };
        let mut g = Grid::open(10, 10);
        let n = burn(&mut g, &[zone], &Budget::unlimited()).unwrap();
        let blocked = |c: u32, r: u32| !g.is_free(Cell::new(c, r));
        assert!(blocked(1, 1) && blocked(8, 8) && blocked(1, 8));
        assert!(!blocked(0, 0) && !blocked(9, 9) && !blocked(0, 5));
        // Inside the hole, away from its edges: free.
        assert!(!blocked(4, 4) && !blocked(5, 5) && !blocked(4, 5));
        // Touching the hole's edge from inside (square [3,4] meets x = 3): blocked.
        assert!(blocked(3, 4) && blocked(6, 5) && blocked(4, 6));
        // The outer ring touches columns and rows 1..=8 (64 cells); of the
        // hole's, only the 2 × 2 whose squares miss its edges stay free.
        assert_eq!(n, 64 - 4);
    }

    #[test]
    fn a_thin_zone_inside_one_cell_and_a_diagonal_sliver_still_block() {
        let mut g = Grid::open(6, 6);
        let tiny = Zone {
            rings: vec![ring(&[(2.2, 2.2), (2.4, 2.2), (2.3, 2.4)])],
        };
        let sliver = Zone {
            rings: vec![ring(&[(0.1, 5.8), (5.8, 0.1), (5.8, 0.12)])],
        };
        let zones = [tiny, sliver];
        let n = burn(&mut g, &zones, &Budget::unlimited()).unwrap();
        assert!(!g.is_free(Cell::new(2, 2)));
        // The sliver runs along the anti-diagonal (x + y = 5.9, through no
        // cell corner, so no touch hangs on rounding): it touches (0, 5) and (5, 0).
        assert!(!g.is_free(Cell::new(0, 5)) && !g.is_free(Cell::new(5, 0)));
        assert!(!g.is_free(Cell::new(3, 2)) || !g.is_free(Cell::new(2, 3)));
        assert!(g.is_free(Cell::new(0, 0)) && g.is_free(Cell::new(5, 5)));
        let mut by_definition = Grid::open(6, 6);
        assert_eq!(n, oracle(&mut by_definition, &zones));
        assert_eq!(g.to_rows(), by_definition.to_rows());
    }
}
