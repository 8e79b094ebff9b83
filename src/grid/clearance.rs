//! Exact clearance of polylines (and points) on the grid, computed locally
//! (no distance field): what a path's `min_clearance_m` is made of.
//!
//! Coordinates are in cell units, as in [`super::los`]. The clearance of a
//! point is its distance to the nearest blocked square or to the map's edge
//! (the outside counts as blocked); 0 inside a blocked cell.

use nalgebra::Point2;

use super::los::segment_blocked_distance;
use super::Grid;

/// The smallest clearance along a polyline (cell units); `None` without
/// points. Exact: the distance to the map's edge is concave along a
/// segment (smallest at an end), and the distance to each blocked square
/// is measured segment to square. The squares looked at are those within a
/// cap of the line, and the cap is doubled while the whole line clears it,
/// so that a path through open water costs no scan of the whole map.
pub fn polyline_clearance_cells(grid: &Grid, points: &[Point2<f64>]) -> Option<f64> {
    polyline_clearance_above(grid, points, 0.0)
}

/// [`polyline_clearance_cells`] of a polyline known to keep at least
/// `floor_cells` everywhere (a path on the grid's own moves keeps half a
/// cell; one planned for a hull keeps its clearance): the scan stops at the
/// first segment that comes within `1e-12` of the floor, which is then the
/// answer, exact to that tolerance.
pub fn polyline_clearance_above(
    grid: &Grid,
    points: &[Point2<f64>],
    floor_cells: f64,
) -> Option<f64> {
    let (w, h) = (f64::from(grid.width()), f64::from(grid.height()));
    let edge = points
        .iter()
        .map(|p| p.x.min(p.y).min(w - p.x).min(h - p.y).max(0.0))
        .reduce(f64::min)?;
    let mut cap = 2.0f64.min(edge);
    loop {
        let mut best = cap;
        if let [p] = points {
            best = segment_blocked_distance(grid, *p, *p, cap);
        }
        for seg in points.windows(2) {
            best = segment_blocked_distance(grid, seg[0], seg[1], best);
            if best <= floor_cells + 1e-12 {
                return Some(best.min(edge));
            }
        }
        if best < cap || cap >= edge {
            return Some(best.min(edge));
        }
        cap = (cap * 2.0).min(edge);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::field::DistanceField;

    #[test]
    fn agrees_with_the_distance_field() {
        let rows: Vec<String> = (0..25)
            .map(|y: u32| {
                (0..31u32)
                    .map(|x| if (x * 5 + y * 11) % 13 == 0 { '@' } else { '.' })
                    .collect()
            })
            .collect();
        let g = Grid::from_rows(&rows, u64::MAX).unwrap();
        let f = DistanceField::new(&g, 1.0);
        for k in 0..3000u32 {
            let p = Point2::new(
                f64::from(k * 37 % 310) / 10.0,
                f64::from(k * 53 % 250) / 10.0,
            );
            let exact = f.clearance_m(p);
            let got = polyline_clearance_cells(&g, &[p]).unwrap();
            assert!((got - exact).abs() < 1e-9, "{p:?}: {got} vs {exact}");
            // Capped: no more than the cap, and the edge counted apart.
            let edge = p.x.min(p.y).min(31.0 - p.x).min(25.0 - p.y);
            let capped = segment_blocked_distance(&g, p, p, 0.3).min(edge);
            assert!((capped - exact.min(0.3)).abs() < 1e-9, "{p:?}: {capped}");
        }
        // A segment's minimum: between two blocks one cell apart, the
        // segment through the gap keeps 0.5 from both.
        let g = Grid::from_rows_str(&["......", "..@...", "......", "..@...", "......"]).unwrap();
        let line = [Point2::new(0.5, 2.5), Point2::new(5.5, 2.5)];
        let c = polyline_clearance_cells(&g, &line).unwrap();
        assert!((c - 0.5).abs() < 1e-5, "{c}");
        // Open water: the map's edge limits it, 0.5 from the short sides at
        // the ends, 2.5 from the long sides in the middle.
        let g = Grid::open(40, 5);
        let c = polyline_clearance_cells(&g, &line).unwrap();
        assert!((c - 0.5).abs() < 1e-5, "{c}");
        let mid = [Point2::new(10.5, 2.5), Point2::new(30.5, 2.5)];
        let c = polyline_clearance_cells(&g, &mid).unwrap();
        assert!((c - 2.5).abs() < 1e-5, "{c}");
    }
}
