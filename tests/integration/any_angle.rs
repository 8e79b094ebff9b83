//! Theta* against the exact any-angle optimum: on small random grids, the
//! shortest path between two cell centres that keeps out of every blocked
//! square, from a visibility graph over the squares' corners (written here,
//! independent of the planner's line of sight).

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{Budget, PlanOptions, PlanProblem, PlannerKind, Workspace};

/// A point in cell units: cell `(x, y)` is the square `[x, x+1] × [y, y+1]`.
type P = (f64, f64);

const EPS: f64 = 1e-9;

struct World {
    w: i64,
    h: i64,
    blocked: Vec<bool>,
}

impl World {
    /// Outside the map counts as blocked: paths stay on it.
    fn blocked(&self, x: i64, y: i64) -> bool {
        x < 0 || y < 0 || x >= self.w || y >= self.h || self.blocked[(y * self.w + x) as usize]
    }

    /// Whether the segment enters a blocked square's interior, or slips
    /// through a corner where two blocked squares meet diagonally (a gap of
    /// width zero). Touching an edge or a corner otherwise is allowed: the
    /// optimum is the infimum over paths that keep strictly clear.
    fn segment_ok(&self, a: P, b: P) -> bool {
        for (x, y) in around(a, b) {
            if self.blocked(x, y) && enters_square(a, b, x as f64, y as f64) {
                return false;
            }
            // Along an edge between two blocked squares (width zero).
            let horizontal = (a.1 - y as f64).abs() < EPS && (b.1 - y as f64).abs() < EPS;
            if horizontal
                && self.blocked(x, y - 1)
                && self.blocked(x, y)
                && overlap(a.0, b.0, x as f64)
            {
                return false;
            }
            let vertical = (a.0 - x as f64).abs() < EPS && (b.0 - x as f64).abs() < EPS;
            if vertical
                && self.blocked(x - 1, y)
                && self.blocked(x, y)
                && overlap(a.1, b.1, y as f64)
            {
                return false;
            }
            // The grid point (x, y) as a pinch between diagonal squares.
            let pinch = (self.blocked(x - 1, y - 1) && self.blocked(x, y))
                || (self.blocked(x, y - 1) && self.blocked(x - 1, y));
            if pinch && passes_through(a, b, (x as f64, y as f64)) {
                return false;
            }
        }
        true
    }

    /// Corners of blocked squares that a shortest path may bend at: not
    /// pinches, and not surrounded.
    fn corners(&self) -> Vec<P> {
        let mut out = Vec::new();
        for y in 0..=self.h {
            for x in 0..=self.w {
                let around = [
                    self.blocked(x - 1, y - 1),
                    self.blocked(x, y - 1),
                    self.blocked(x - 1, y),
                    self.blocked(x, y),
                ];
                let n = around.iter().filter(|&&b| b).count();
                // A convex corner: exactly one of the four squares blocked.
                if n == 1 {
                    out.push((x as f64, y as f64));
                }
            }
        }
        out
    }

    /// Whether the closed segment keeps off every closed blocked square:
    /// the conservative line of sight, where touching a corner is a hit.
    fn segment_clear(&self, a: P, b: P) -> bool {
        for (x, y) in around(a, b) {
            if x >= 0
                && y >= 0
                && x < self.w
                && y < self.h
                && self.blocked(x, y)
                && touches_square(a, b, x as f64, y as f64)
            {
                return false;
            }
        }
        true
    }

    /// The shortest length through free cell centres with segments of the
    /// conservative line of sight: the best any path of that kind (Theta*'s)
    /// can do.
    fn centre_optimum(&self, s: Cell, g: Cell) -> Option<f64> {
        let centre = |x: i64, y: i64| (x as f64 + 0.5, y as f64 + 0.5);
        let mut nodes = vec![
            centre(i64::from(s.x), i64::from(s.y)),
            centre(i64::from(g.x), i64::from(g.y)),
        ];
        for y in 0..self.h {
            for x in 0..self.w {
                if !self.blocked(x, y) {
                    nodes.push(centre(x, y));
                }
            }
        }
        shortest(&nodes, |a, b| self.segment_clear(a, b))
    }

    /// The exact shortest length from centre to centre (Dijkstra on the
    /// visibility graph), or `None`.
    fn optimum(&self, s: Cell, g: Cell) -> Option<f64> {
        let centre = |c: Cell| (f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
        let mut nodes = vec![centre(s), centre(g)];
        nodes.extend(self.corners());
        shortest(&nodes, |a, b| self.segment_ok(a, b))
    }
}

/// Dijkstra from `nodes[0]` to `nodes[1]` over the segments `ok` allows.
fn shortest(nodes: &[P], ok: impl Fn(P, P) -> bool) -> Option<f64> {
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let u = (0..n)
            .filter(|&i| !done[i])
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
        if !dist[u].is_finite() {
            return None;
        }
        if u == 1 {
            return Some(dist[1]);
        }
        done[u] = true;
        for v in 0..n {
            if !done[v] {
                let d = dist[u] + len(nodes[u], nodes[v]);
                if d < dist[v] - EPS && ok(nodes[u], nodes[v]) {
                    dist[v] = d;
                }
            }
        }
    }
    None
}

/// Whether the closed segment meets the closed square `[x, x+1] × [y, y+1]`.
fn touches_square(a: P, b: P, x: f64, y: f64) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x),
        (dx, x + 1.0 - a.0),
        (-dy, a.1 - y),
        (dy, y + 1.0 - a.1),
    ] {
        if p.abs() < EPS {
            if q < -EPS {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t1 >= t0 - EPS
}

/// Whether `[min(u, v), max(u, v)]` overlaps `[k, k + 1]` over a positive length.
fn overlap(u: f64, v: f64, k: f64) -> bool {
    u.max(v).min(k + 1.0) - u.min(v).max(k) > EPS
}

/// The grid points and squares (by their lower corner) within one cell of
/// the segment's bounding box.
fn around(a: P, b: P) -> impl Iterator<Item = (i64, i64)> {
    let (x0, x1) = (
        a.0.min(b.0).floor() as i64 - 1,
        a.0.max(b.0).ceil() as i64 + 1,
    );
    let (y0, y1) = (
        a.1.min(b.1).floor() as i64 - 1,
        a.1.max(b.1).ceil() as i64 + 1,
    );
    (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (x, y)))
}

fn len(a: P, b: P) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// Whether the segment meets the open square `(x, x+1) × (y, y+1)`.
fn enters_square(a: P, b: P, x: f64, y: f64) -> bool {
    // Clip the segment to the closed square (Liang–Barsky), then test the
    // middle of what is left against the open square.
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x),
        (dx, x + 1.0 - a.0),
        (-dy, a.1 - y),
        (dy, y + 1.0 - a.1),
    ] {
        if p.abs() < EPS {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t1 - t0 < EPS {
        return false;
    }
    let t = 0.5 * (t0 + t1);
    let (mx, my) = (a.0 + t * dx, a.1 + t * dy);
    mx > x + EPS && mx < x + 1.0 - EPS && my > y + EPS && my < y + 1.0 - EPS
}

/// Whether the open segment passes through the point.
fn passes_through(a: P, b: P, p: P) -> bool {
    let cross = (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
    if cross.abs() > EPS {
        return false;
    }
    let t = ((p.0 - a.0) * (b.0 - a.0) + (p.1 - a.1) * (b.1 - a.1)) / len(a, b).powi(2);
    t > EPS && t < 1.0 - EPS
}

#[test]
fn theta_star_against_the_any_angle_optima() {
    let mut seed = 0x5151_2026_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let options = PlanOptions::default();
    let mut ws = Workspace::new();
    let plan = |kind: PlannerKind, problem: &PlanProblem<'_>, ws: &mut Workspace| {
        kind.planner()
            .plan(problem, ws, &Budget::unlimited())
            .unwrap()
    };
    // Sums of length / optimum: Theta* against the two optima, and improved
    // A* with Floyd smoothing against the cell-centre one.
    let (mut theta_centre, mut theta_exact, mut improved_centre) = (0.0, 0.0, 0.0);
    let (mut queries, mut worst) = (0usize, 1.0f64);
    for _ in 0..40 {
        let (w, h) = (12 + (next() % 7) as i64, 12 + (next() % 7) as i64);
        let density = 8 + next() % 20;
        let blocked: Vec<bool> = (0..w * h).map(|_| next() % 100 < density).collect();
        let world = World { w, h, blocked };
        let grid = Grid::from_blocked(w as u32, h as u32, &world.blocked);
        let free: Vec<Cell> = (0..h)
            .flat_map(|y| (0..w).map(move |x| Cell::new(x as u32, y as u32)))
            .filter(|c| grid.is_free(*c))
            .collect();
        for _ in 0..3 {
            let s = free[(next() % free.len() as u64) as usize];
            let g = free[(next() % free.len() as u64) as usize];
            let problem = PlanProblem::new(&grid, s, g, 1.0, &options).unwrap();
            let theta = plan(PlannerKind::THETA_STAR, &problem, &mut ws);
            let improved = plan(PlannerKind::IMPROVED_ASTAR, &problem, &mut ws);
            let (Some(exact), Some(centre)) = (world.optimum(s, g), world.centre_optimum(s, g))
            else {
                assert!(!theta.found, "{s}→{g}: a path where none exists");
                assert!(world.optimum(s, g).is_none() && world.centre_optimum(s, g).is_none());
                continue;
            };
            assert!(theta.found, "{s}→{g}: no path, the optimum is {exact}");
            let length = theta.metrics.path_length_m;
            // Every segment keeps off the blocked squares, by this test's own check.
            let centre_of = |c: &Cell| (f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
            for pair in theta.path.windows(2) {
                assert!(
                    world.segment_clear(centre_of(&pair[0]), centre_of(&pair[1])),
                    "{s}→{g}: segment {} → {} touches a blocked square",
                    pair[0],
                    pair[1]
                );
            }
            // Each optimum bounds the paths of its kind from below.
            assert!(exact <= centre + 1e-6, "{s}→{g}: {exact} over {centre}");
            assert!(
                length >= centre - 1e-6,
                "{s}→{g}: {length} under the optimum {centre}"
            );
            if exact > 0.0 {
                theta_centre += length / centre;
                theta_exact += length / exact;
                improved_centre += improved.metrics.path_length_m / centre;
                worst = worst.max(length / centre);
                queries += 1;
            }
        }
    }
    let n = queries as f64;
    let (theta_centre, theta_exact, improved_centre) =
        (theta_centre / n, theta_exact / n, improved_centre / n);
    eprintln!(
        "{queries} queries: theta_star / centre optimum {theta_centre:.4} (worst {worst:.4}), \
         / exact optimum {theta_exact:.4}; improved A* + smoothing / centre optimum {improved_centre:.4}"
    );
    assert!(queries > 90, "{queries}");
    assert!(theta_centre <= 1.01, "mean ratio {theta_centre}");
    assert!(
        theta_centre < improved_centre,
        "{theta_centre} against {improved_centre}"
    );
}
