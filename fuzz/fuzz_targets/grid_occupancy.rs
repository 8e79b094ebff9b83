//! ROS-style occupancy grids: any sides, data and threshold parse or are refused.
#![no_main]

use auv_planner::grid::{Grid, OccupancyOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|input: (i64, i64, Vec<i64>, i64, bool)| {
    let (width, height, data, occupied_threshold, unknown_is_free) = input;
    let options = OccupancyOptions {
        occupied_threshold,
        unknown_is_free,
    };
    if let Ok(grid) = Grid::from_occupancy(width, height, &data, options, 1 << 16) {
        assert_eq!(grid.cell_count() as i64, width * height);
        assert_eq!(grid.cell_count(), data.len());
    }
});
