//! Conservative line of sight on the grid.
//!
//! Coordinates are in cell units: cell `(x, y)` is the closed square
//! `[x, x+1] × [y, y+1]` and its centre is `(x + 0.5, y + 0.5)`. A segment is
//! clear when no blocked cell's closed square touches it (so grazing a
//! blocked corner counts as a hit) and, with a clearance, no blocked cell
//! lies closer than that. Cells outside the map are not obstacles (a segment
//! between two in-map cell centres never touches them; the clearance is
//! kept from blocked cells only, so that start and goal may lie on the map
//! edge).

use nalgebra::{Point2, Vector2};

use super::{Cell, Grid};

/// Slack added to every range so that rounding can only add cells to check.
const EPS: f64 = 1e-9;

/// The centre of a cell, in cell units.
pub fn centre(cell: Cell) -> Point2<f64> {
    Point2::new(f64::from(cell.x) + 0.5, f64::from(cell.y) + 0.5)
}

/// Whether the segment between two cell centres is clear, with a clearance
/// in cells (`0.0` for none).
pub fn cells_visible(grid: &Grid, a: Cell, b: Cell, clearance_cells: f64) -> bool {
    segment_clear(grid, centre(a), centre(b), clearance_cells)
}

/// Whether the segment `p0`–`p1` (cell units) is clear of blocked cells and,
/// when `clearance_cells > 0`, no blocked cell is closer than that.
pub fn segment_clear(grid: &Grid, p0: Point2<f64>, p1: Point2<f64>, clearance_cells: f64) -> bool {
    let (xmin, xmax) = (p0.x.min(p1.x), p0.x.max(p1.x));
    let reach = clearance_cells.max(0.0);
    let c_first = floor_i64(xmin - reach - EPS);
    let c_last = floor_i64(xmax + reach + EPS);
    // Walk from p0's end, so that a segment blocked near p0 fails at once.
    let leftwards = p1.x < p0.x;
    for k in 0..=(c_last - c_first) {
        let c = if leftwards { c_last - k } else { c_first + k };
        // The part of the segment that can touch column c (with the clearance).
        let lo = xmin.max(c as f64 - reach);
        let hi = xmax.min(c as f64 + 1.0 + reach);
        if lo > hi + EPS {
            continue;
        }
        let (ya, yb) = y_range(p0, p1, lo, hi);
        let (ylo, yhi) = (ya - reach, yb + reach);
        let r_first = -floor_i64(-(ylo - EPS)) - 1;
        let r_last = floor_i64(yhi + EPS);
        let upwards = p1.y < p0.y;
        for m in 0..=(r_last - r_first).max(-1) {
            let r = if upwards { r_last - m } else { r_first + m };
            if !grid.contains(c, r) || !grid.is_blocked_xy(c, r) {
                continue;
            }
            if reach == 0.0 {
                // Without clearance the column/row ranges are exact.
                if touches_square(p0, p1, c, r) {
                    return false;
                }
            } else if segment_square_distance(p0, p1, c, r) < reach {
                return false;
            }
        }
    }
    true
}

/// The distance from the segment `p0`–`p1` (cell units) to the nearest
/// blocked in-map square, or `reach` if none is closer. Visits only the
/// cells within `reach` of the segment, column by column.
pub fn segment_blocked_distance(grid: &Grid, p0: Point2<f64>, p1: Point2<f64>, reach: f64) -> f64 {
    let mut best = reach.max(0.0);
    let (xmin, xmax) = (p0.x.min(p1.x), p0.x.max(p1.x));
    let c_first = floor_i64(xmin - best - EPS).max(0);
    let c_last = floor_i64(xmax + best + EPS).min(i64::from(grid.width()) - 1);
    for c in c_first..=c_last {
        let lo = xmin.max(c as f64 - best);
        let hi = xmax.min(c as f64 + 1.0 + best);
        if lo > hi + EPS {
            continue;
        }
        let (ya, yb) = y_range(p0, p1, lo, hi);
        let r_first = (-floor_i64(-(ya - best - EPS)) - 1).max(0);
        let r_last = floor_i64(yb + best + EPS).min(i64::from(grid.height()) - 1);
        for r in r_first..=r_last {
            if grid.is_blocked_xy(c, r) {
                best = best.min(segment_square_distance(p0, p1, c, r));
            }
        }
    }
    best
}

/// `⌊x⌋` for map coordinates, inline: the baseline x86-64 target has no
/// rounding instruction and `f64::floor` becomes a library call there.
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64; // truncates toward zero
    t - i64::from((t as f64) > x)
}

/// The segment's `y` range over `x ∈ [lo, hi]` (its whole `y` range when vertical).
fn y_range(p0: Point2<f64>, p1: Point2<f64>, lo: f64, hi: f64) -> (f64, f64) {
    let dx = p1.x - p0.x;
    if dx.abs() < EPS {
        return (p0.y.min(p1.y), p0.y.max(p1.y));
    }
    let y_at = |x: f64| p0.y + ((x - p0.x) / dx).clamp(0.0, 1.0) * (p1.y - p0.y);
    let (ya, yb) = (y_at(lo), y_at(hi));
    (ya.min(yb), ya.max(yb))
}

/// Whether the segment touches the closed square of cell `(c, r)`
/// (Liang–Barsky clipping with a little slack).
fn touches_square(p0: Point2<f64>, p1: Point2<f64>, c: i64, r: i64) -> bool {
    let d = p1 - p0;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let bounds = [
        (-d.x, p0.x - (c as f64 - EPS)),
        (d.x, (c as f64 + 1.0 + EPS) - p0.x),
        (-d.y, p0.y - (r as f64 - EPS)),
        (d.y, (r as f64 + 1.0 + EPS) - p0.y),
    ];
    for (p, q) in bounds {
        if p.abs() < 1e-15 {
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

/// Distance from a point to a segment.
pub fn point_segment_distance(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let ab: Vector2<f64> = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 == 0.0 {
        0.0
    } else {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    };
    (p - (a + ab * t)).norm()
}

/// Distance (cell units) from the segment `p0`–`p1` (cell units) to the
/// closed square of `cell`; 0 when they touch.
pub fn segment_cell_distance(p0: Point2<f64>, p1: Point2<f64>, cell: Cell) -> f64 {
    segment_square_distance(p0, p1, i64::from(cell.x), i64::from(cell.y))
}

/// Distance from the segment to the closed square of cell `(c, r)`; 0 when they touch.
fn segment_square_distance(p0: Point2<f64>, p1: Point2<f64>, c: i64, r: i64) -> f64 {
    if touches_square(p0, p1, c, r) {
        return 0.0;
    }
    let (x0, y0) = (c as f64, r as f64);
    let corners = [
        Point2::new(x0, y0),
        Point2::new(x0 + 1.0, y0),
        Point2::new(x0, y0 + 1.0),
        Point2::new(x0 + 1.0, y0 + 1.0),
    ];
    let to_box = |p: Point2<f64>| {
        let dx = (x0 - p.x).max(p.x - (x0 + 1.0)).max(0.0);
        let dy = (y0 - p.y).max(p.y - (y0 + 1.0)).max(0.0);
        dx.hypot(dy)
    };
    // Two disjoint convex sets are closest at a vertex of one and the other set.
    corners
        .iter()
        .map(|&q| point_segment_distance(q, p0, p1))
        .chain([to_box(p0), to_box(p1)])
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_floor_matches_the_library() {
        for x in [
            -3.5,
            -3.0,
            -2.999,
            -0.5,
            -1e-12,
            0.0,
            1e-12,
            0.5,
            2.0,
            2.0000001,
            1_023.999_999,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
            assert_eq!(-floor_i64(-x), x.ceil() as i64, "ceil {x}");
        }
    }

    fn grid(rows: &[&str]) -> Grid {
        Grid::from_rows_str(rows).unwrap()
    }

    #[test]
    fn straight_lines_see_along_free_rows() {
        let g = grid(&["....", "@@@@"]);
        assert!(cells_visible(&g, Cell::new(0, 0), Cell::new(3, 0), 0.0));
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(3, 1), 0.0));
    }

    #[test]
    fn vertical_segments_check_their_whole_column() {
        let g = grid(&["..", "@.", ".."]);
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(0, 2), 0.0));
        assert!(!cells_visible(&g, Cell::new(0, 2), Cell::new(0, 0), 0.0));
        assert!(cells_visible(&g, Cell::new(1, 0), Cell::new(1, 2), 0.0));
        assert!(!cells_visible(&g, Cell::new(1, 0), Cell::new(1, 2), 0.6));
    }

    #[test]
    fn grazing_a_blocked_corner_is_a_hit() {
        // The diagonal from (0,0) to (1,1) passes through the corner shared with (1,0).
        let g = grid(&[".@", ".."]);
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(1, 1), 0.0));
        let g = grid(&["..", ".."]);
        assert!(cells_visible(&g, Cell::new(0, 0), Cell::new(1, 1), 0.0));
    }

    #[test]
    fn shallow_segment_checks_every_crossed_cell() {
        // From (0,0) to (4,1): the line crosses row 0 → row 1 at x = 2.5.
        let g = grid(&[".....", "....."]);
        assert!(cells_visible(&g, Cell::new(0, 0), Cell::new(4, 1), 0.0));
        let g = grid(&["..@..", "....."]);
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(4, 1), 0.0));
        let g = grid(&[".....", "..@.."]);
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(4, 1), 0.0));
        // (3,0) lies above the line at x ∈ [3, 4], where y ∈ [1.25, 1.5]: not touched.
        let g = grid(&["...@.", "....."]);
        assert!(cells_visible(&g, Cell::new(0, 0), Cell::new(4, 1), 0.0));
    }

    #[test]
    fn clearance_keeps_distance_from_blocked_cells() {
        let g = grid(&[".....", ".....", ".....", "@@@@@"]);
        // The row-1 segment runs 1.5 cells from the blocked row's top edge.
        assert!(cells_visible(&g, Cell::new(0, 1), Cell::new(4, 1), 1.4));
        assert!(!cells_visible(&g, Cell::new(0, 1), Cell::new(4, 1), 1.6));
        // The map edge is not an obstacle.
        assert!(cells_visible(&g, Cell::new(0, 0), Cell::new(4, 0), 2.4));
        assert!(!cells_visible(&g, Cell::new(0, 0), Cell::new(4, 0), 2.6));
        // A single blocked cell diagonal to the segment's end.
        let g = grid(&["....", "....", "...@"]);
        let d = 0.5f64.hypot(0.5); // from (2.5, 1.5)... to the corner (3, 2)
        assert!(cells_visible(
            &g,
            Cell::new(0, 1),
            Cell::new(2, 1),
            d - 1e-6
        ));
        assert!(!cells_visible(
            &g,
            Cell::new(0, 1),
            Cell::new(2, 1),
            d + 1e-6
        ));
    }

    #[test]
    fn segment_square_distance_matches_geometry() {
        let d = segment_square_distance(Point2::new(0.5, 0.5), Point2::new(4.5, 0.5), 2, 2);
        assert!((d - 1.5).abs() < 1e-12);
        let d = segment_square_distance(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0), 2, 0);
        assert!((d - 1.0).abs() < 1e-12, "{d}");
        let d = segment_square_distance(Point2::new(0.0, 3.0), Point2::new(3.0, 0.0), 2, 2);
        assert!((d - 0.5f64.sqrt()).abs() < 1e-12, "{d}");
    }
}
