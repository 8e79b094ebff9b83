//! MovingAI `.map` text: parses or is refused with a line number.
#![no_main]

use auv_planner::grid::Grid;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    if let Ok(grid) = Grid::from_movingai(text, 1 << 16) {
        assert!(grid.width() > 0 && grid.height() > 0);
        assert!(grid.obstacle_rate() <= 1.0);
    }
});
