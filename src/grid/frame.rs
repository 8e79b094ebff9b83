//! The map frame of a grid: metres, `x` east along the columns and `y`
//! north, up the rows (grid row 0 is the northern edge). A ROS map's frame
//! is ROS's (its YAML's origin is the lower-left corner); any other grid's
//! origin is its south-west corner.

/// Where a grid lies in its map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    /// Cell side, m.
    pub resolution_m: f64,
    /// The map frame's position of the grid's south-west (lower-left) corner, m.
    pub origin_x_m: f64,
    pub origin_y_m: f64,
    /// Rows of the grid.
    pub height: u32,
}

impl MapFrame {
    /// The frame of a grid of `height` rows with its south-west corner at 0.
    pub fn south_west(resolution_m: f64, height: u32) -> Self {
        Self {
            resolution_m,
            origin_x_m: 0.0,
            origin_y_m: 0.0,
            height,
        }
    }

    /// The map frame's point (m) of a grid cell's centre.
    pub fn point_of(&self, x: u32, row: u32) -> (f64, f64) {
        let r = self.resolution_m;
        (
            self.origin_x_m + (f64::from(x) + 0.5) * r,
            self.origin_y_m + (f64::from(self.height) - 1.0 - f64::from(row) + 0.5) * r,
        )
    }

    /// A map-frame point (m) in the grid's cell units: `x` along the
    /// columns, `y` down the rows (a cell `(c, r)` is `[c, c+1] × [r, r+1]`).
    pub fn to_cells(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let r = self.resolution_m;
        (
            (x_m - self.origin_x_m) / r,
            f64::from(self.height) - (y_m - self.origin_y_m) / r,
        )
    }

    /// [`MapFrame::cell_of`], checked: `None` when the point is not finite
    /// or so far off that its cell numbers are not exact.
    pub fn checked_cell_of(&self, x_m: f64, y_m: f64) -> Option<(i64, i64)> {
        const EXACT: f64 = (1u64 << 52) as f64;
        let r = self.resolution_m;
        let col = ((x_m - self.origin_x_m) / r).floor();
        let up = ((y_m - self.origin_y_m) / r).floor();
        (col.abs() < EXACT && up.abs() < EXACT)
            .then(|| (col as i64, i64::from(self.height) - 1 - up as i64))
    }

    /// The map-frame box a grid `width` cells wide covers: x from, x to,
    /// y from, y to, m.
    pub fn extent_m(&self, width: u32) -> (f64, f64, f64, f64) {
        let r = self.resolution_m;
        (
            self.origin_x_m,
            self.origin_x_m + f64::from(width) * r,
            self.origin_y_m,
            self.origin_y_m + f64::from(self.height) * r,
        )
    }

    /// The grid cell (column, row) under a map-frame point (m); it may lie
    /// outside the grid.
    pub fn cell_of(&self, x_m: f64, y_m: f64) -> (i64, i64) {
        let r = self.resolution_m;
        let col = ((x_m - self.origin_x_m) / r).floor() as i64;
        let up = ((y_m - self.origin_y_m) / r).floor() as i64;
        (col, i64::from(self.height) - 1 - up)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_points_round_trip() {
        let f = MapFrame {
            resolution_m: 0.25,
            origin_x_m: -3.0,
            origin_y_m: 5.0,
            height: 40,
        };
        for (x, row) in [(0, 0), (7, 39), (13, 21)] {
            let (px, py) = f.point_of(x, row);
            assert_eq!(f.cell_of(px, py), (i64::from(x), i64::from(row)));
        }
        // Row 39 is the southern edge: its centre is half a cell above the origin.
        assert_eq!(f.point_of(0, 39), (-2.875, 5.125));
        let sw = MapFrame::south_west(1.0, 10);
        assert_eq!(sw.point_of(0, 9), (0.5, 0.5));
        assert_eq!(sw.cell_of(0.5, 9.9), (0, 0));
    }
}
