//! The reference mission suite shared by `tests/integration/missions.rs` (its rates)
//! and `benches/simulation.rs` (its speed): 200 missions, seed 2026, the
//! four map kinds (the MovingAI crops from Berlin_0_256 and den520d) at 1 m
//! and 0.5 m cells, the default vehicle.

use auv_planner::grid::Grid;
use auv_planner::suite::{MapKind, SuiteConfig};

/// The reference suite with `obstacles` moving obstacles a mission.
pub fn reference_suite(obstacles: u32) -> SuiteConfig {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/movingai");
    let movingai = ["Berlin_0_256.map", "den520d.map"]
        .map(|f| {
            Grid::from_movingai(&std::fs::read_to_string(data.join(f)).unwrap(), u64::MAX).unwrap()
        })
        .to_vec();
    SuiteConfig {
        seed: 2026,
        count: 200,
        kinds: MapKind::ALL.to_vec(),
        size: 40,
        resolutions_m: vec![1.0, 0.5],
        obstacles,
        movingai,
        ..SuiteConfig::default()
    }
}
