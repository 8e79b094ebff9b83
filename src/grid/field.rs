//! Distance field: for every cell, the nearest blocked cell (the map's
//! outside counts as blocked: the vehicle cannot leave the map), found by a
//! two-pass vector propagation (8SSEDT). Queries measure the exact distance
//! from a point to the nearest-obstacle squares recorded around it.

use nalgebra::Point2;

use crate::grid::Grid;

/// Nearest blocked cell of every padded cell.
#[derive(Debug, Clone)]
pub struct DistanceField {
    stride: usize,
    width: u32,
    height: u32,
    resolution_m: f64,
    /// Padded index of the nearest blocked cell.
    nearest: Vec<u32>,
    /// Distance from each cell centre to that cell's square, cells.
    centre_distance: Vec<f32>,
}

/// Distance from the centre of padded cell `c` to the square of padded cell `o`, in cells.
#[inline]
fn centre_to_square(stride: usize, c: usize, o: usize) -> f64 {
    let dx = ((c % stride) as f64 - (o % stride) as f64).abs();
    let dy = ((c / stride) as f64 - (o / stride) as f64).abs();
    let (ex, ey) = ((dx - 0.5).max(0.0), (dy - 0.5).max(0.0));
    (ex * ex + ey * ey).sqrt()
}

impl DistanceField {
    pub fn new(grid: &Grid, resolution_m: f64) -> Self {
        let stride = grid.stride();
        let blocked = grid.blocked_padded();
        let n = blocked.len();
        let rows = n / stride;
        const NONE: u32 = u32::MAX;
        let mut nearest: Vec<u32> = (0..n)
            .map(|i| if blocked[i] { i as u32 } else { NONE })
            .collect();
        let mut dist: Vec<f64> = (0..n)
            .map(|i| if blocked[i] { 0.0 } else { f64::INFINITY })
            .collect();
        let relax = |nearest: &mut Vec<u32>, dist: &mut Vec<f64>, c: usize, from: usize| {
            let o = nearest[from];
            if o != NONE {
                let d = centre_to_square(stride, c, o as usize);
                if d < dist[c] {
                    dist[c] = d;
                    nearest[c] = o;
                }
            }
        };
        // Rows 0 and rows-1, columns 0 and stride-1 are the blocked border.
        for y in 1..rows - 1 {
            for x in 1..stride - 1 {
                let c = y * stride + x;
                for from in [c - 1, c - stride - 1, c - stride, c - stride + 1] {
                    relax(&mut nearest, &mut dist, c, from);
                }
            }
            for x in (1..stride - 1).rev() {
                let c = y * stride + x;
                relax(&mut nearest, &mut dist, c, c + 1);
            }
        }
        for y in (1..rows - 1).rev() {
            for x in (1..stride - 1).rev() {
                let c = y * stride + x;
                for from in [c + 1, c + stride + 1, c + stride, c + stride - 1] {
                    relax(&mut nearest, &mut dist, c, from);
                }
            }
            for x in 1..stride - 1 {
                let c = y * stride + x;
                relax(&mut nearest, &mut dist, c, c - 1);
            }
        }
        let centre_distance = dist.iter().map(|&d| d as f32).collect();
        Self {
            stride,
            width: grid.width(),
            height: grid.height(),
            resolution_m,
            nearest,
            centre_distance,
        }
    }

    /// [`DistanceField::clearance_m`], except that when the clearance is
    /// surely at least `enough_m` it may return any value `>= enough_m`
    /// without the exact computation (the distance is 1-Lipschitz, so the
    /// cell centre's distance minus half a cell diagonal bounds it below).
    #[inline]
    pub fn clearance_at_least_m(&self, p: Point2<f64>, enough_m: f64) -> f64 {
        let (cx, cy) = (p.x / self.resolution_m, p.y / self.resolution_m);
        if cx >= 0.0 && cy >= 0.0 && cx < f64::from(self.width) && cy < f64::from(self.height) {
            let i = (cy as usize + 1) * self.stride + cx as usize + 1;
            let bound = (f64::from(self.centre_distance[i]) - std::f64::consts::FRAC_1_SQRT_2)
                * self.resolution_m;
            if bound >= enough_m {
                return bound;
            }
        }
        self.clearance_m(p)
    }

    /// Clearance of a cell's centre, m (exact).
    pub fn centre_clearance_m(&self, cell: crate::grid::Cell) -> f64 {
        self.clearance_m(crate::grid::los::centre(cell) * self.resolution_m)
    }

    /// Distance in metres from a world point to the nearest blocked cell or
    /// the map's edge; 0 inside a blocked cell or outside the map.
    pub fn clearance_m(&self, p: Point2<f64>) -> f64 {
        let (cx, cy) = (p.x / self.resolution_m, p.y / self.resolution_m);
        if !(cx >= 0.0 && cy >= 0.0 && cx < f64::from(self.width) && cy < f64::from(self.height)) {
            return 0.0;
        }
        // The four cells whose centres surround p (padded indices): the
        // nearest obstacle of p is among theirs (checked against brute force
        // in the tests).
        let (ix, iy) = ((cx + 0.5).floor() as usize, (cy + 0.5).floor() as usize);
        let mut best = f64::INFINITY;
        for oy in [iy, iy + 1] {
            for ox in [ix, ix + 1] {
                let o = self.nearest[oy * self.stride + ox] as usize;
                // Square of padded cell o spans [ox-1, ox] in cell units.
                let (sx, sy) = (
                    (o % self.stride) as f64 - 1.0,
                    (o / self.stride) as f64 - 1.0,
                );
                let dx = (sx - cx).max(cx - (sx + 1.0)).max(0.0);
                let dy = (sy - cy).max(cy - (sy + 1.0)).max(0.0);
                best = best.min(dx * dx + dy * dy);
            }
        }
        best.sqrt() * self.resolution_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_to_walls_and_edges() {
        let g = Grid::from_rows_str(&[".....", ".....", "..@..", ".....", "....."]).unwrap();
        let f = DistanceField::new(&g, 1.0);
        // The centre of (2, 1) is 0.5 above the blocked (2, 2).
        assert!((f.clearance_m(Point2::new(2.5, 1.5)) - 0.5).abs() < 1e-12);
        // The centre of (0, 0) is 0.5 from the map's edges.
        assert!((f.clearance_m(Point2::new(0.5, 0.5)) - 0.5).abs() < 1e-12);
        // Diagonal to the block's corner (2, 2): from (1.5, 1.5) that is √0.5.
        assert!((f.clearance_m(Point2::new(1.5, 1.5)) - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(f.clearance_m(Point2::new(2.5, 2.5)), 0.0);
        assert_eq!(f.clearance_m(Point2::new(-1.0, 2.5)), 0.0);
    }

    #[test]
    fn matches_brute_force_on_a_random_map() {
        let rows: Vec<String> = (0..30)
            .map(|y: u32| {
                (0..40u32)
                    .map(|x| if (x * 7 + y * 13) % 11 == 0 { '@' } else { '.' })
                    .collect()
            })
            .collect();
        let g = Grid::from_rows(&rows, u64::MAX).unwrap();
        let r = 0.5;
        let f = DistanceField::new(&g, r);
        for k in 0..5000u32 {
            let p = Point2::new(
                f64::from(k * 37 % 400) / 10.0 * r,
                f64::from(k * 53 % 300) / 10.0 * r,
            );
            let (cx, cy) = (p.x / r, p.y / r);
            let mut exact = cx.min(cy).min(40.0 - cx).min(30.0 - cy);
            for y in 0..30 {
                for x in 0..40 {
                    if !g.is_free(crate::grid::Cell::new(x, y)) {
                        let dx = (f64::from(x) - cx).max(cx - f64::from(x + 1)).max(0.0);
                        let dy = (f64::from(y) - cy).max(cy - f64::from(y + 1)).max(0.0);
                        exact = exact.min(dx.hypot(dy));
                    }
                }
            }
            let got = f.clearance_m(p) / r;
            assert!(
                (got - exact).abs() < 1e-9,
                "at {p:?}: field {got}, exact {exact}"
            );
            let quick = f.clearance_at_least_m(p, 1.0) / r;
            assert!(
                quick <= exact + 1e-6,
                "a lower bound may not exceed the exact value"
            );
            assert!(quick >= exact.min(1.0 / r) - 1e-6 || (quick - exact).abs() < 1e-9);
        }
    }
}
