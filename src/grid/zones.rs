//! No-go zones burned into a grid: every cell whose square a zone touches
//! (closed squares, so a zone's edge along a cell's side blocks that cell)
//! becomes blocked. A zone is a polygon with holes, in cell units (`x`
//! along the columns, `y` down the rows, a cell `(c, r)` the square
//! `[c, c+1] × [r, r+1]`); a cell entirely inside a hole stays free.

use nalgebra::Point2;

use super::{Cell, Grid};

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
    /// holes are outside).
    pub fn contains(&self, p: Point2<f64>) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Whether the zone touches the closed square of cell `(c, r)`.
    fn touches(&self, c: f64, r: f64) -> bool {
        // An edge crossing or touching the square, or the square's centre
        // inside (the square within the zone), or a vertex inside the
        // square (the zone within it) — the last is an edge touching it.
        self.edges()
            .any(|(a, b)| segment_touches_square(a, b, c, r))
            || self.contains(Point2::new(c + 0.5, r + 0.5))
    }
}

/// Liang–Barsky clipping of segment `a`–`b` against `[c, c+1] × [r, r+1]`.
fn segment_touches_square(a: Point2<f64>, b: Point2<f64>, c: f64, r: f64) -> bool {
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
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Blocks every cell of `grid` a zone touches; returns how many cells
/// became blocked (free before).
pub fn burn(grid: &mut Grid, zones: &[Zone]) -> usize {
    let (w, h) = (i64::from(grid.width()), i64::from(grid.height()));
    let mut blocked = 0;
    for zone in zones {
        let points = zone.rings.iter().flatten();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in points {
            (x0, y0, x1, y1) = (x0.min(p.x), y0.min(p.y), x1.max(p.x), y1.max(p.y));
        }
        if x0 > x1 {
            continue;
        }
        let cols = (x0.floor() as i64 - 1).max(0)..=(x1.floor() as i64).min(w - 1);
        let rows = (y0.floor() as i64 - 1).max(0)..=(y1.floor() as i64).min(h - 1);
        for r in rows {
            for c in cols.clone() {
                let cell = Cell::new(c as u32, r as u32);
                if grid.is_free(cell) && zone.touches(c as f64, r as f64) {
                    grid.set_blocked(cell, true);
                    blocked += 1;
                }
            }
        }
    }
    blocked
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let n = burn(&mut g, &[zone]);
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
            rings: vec![ring(&[(0.1, 5.9), (5.9, 0.1), (5.9, 0.12)])],
        };
        let n = burn(&mut g, &[tiny, sliver]);
        assert!(!g.is_free(Cell::new(2, 2)));
        // The sliver runs along the anti-diagonal: it touches (0, 5) and (5, 0).
        assert!(!g.is_free(Cell::new(0, 5)) && !g.is_free(Cell::new(5, 0)));
        assert!(!g.is_free(Cell::new(3, 2)) || !g.is_free(Cell::new(2, 3)));
        assert!(g.is_free(Cell::new(0, 0)) && g.is_free(Cell::new(5, 5)));
        assert!(n >= 7, "{n}");
    }
}
