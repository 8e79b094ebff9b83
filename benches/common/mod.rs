//! Shared by the benchmarks: the MovingAI maps and scenarios kept in
//! `tests/data/movingai/` (no downloads), and a stratified query sample.

#![allow(dead_code)] // each bench uses its own part

pub mod figures;

use std::path::PathBuf;

use auv_planner::grid::Grid;
use auv_planner::scen::{self, Scenario};

/// The maps the benchmarks compare on: two street maps, a game map, a
/// maze, random 20 % and a room map.
pub const MAPS: [(&str, &str); 6] = [
    ("street", "Berlin_0_256.map"),
    ("boston", "Boston_0_512.map"),
    ("game", "den520d.map"),
    ("maze", "maze512-1-0.map"),
    ("random20", "random512-20-0.map"),
    ("room", "8room_000.map"),
];

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/movingai")
}

/// A map and its whole scenario file, checked against each other.
pub fn load(file: &str) -> (Grid, Vec<Scenario>) {
    load_from(&data_dir(), file)
}

pub fn load_from(dir: &std::path::Path, file: &str) -> (Grid, Vec<Scenario>) {
    let map = std::fs::read_to_string(dir.join(file))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()));
    let grid = Grid::from_movingai(&map, u64::MAX).expect("a valid MovingAI map");
    let text = std::fs::read_to_string(dir.join(format!("{file}.scen"))).expect("its .scen file");
    let scenarios = scen::parse(&text).expect("a valid scenario file");
    scen::check_against(&grid, &scenarios).expect("scenarios fit the map");
    (grid, scenarios)
}

/// `n` queries spread evenly over the file (so over all its length buckets).
pub fn sample(scenarios: &[Scenario], n: usize) -> Vec<Scenario> {
    let step = (scenarios.len() as f64 / n as f64).max(1.0);
    (0..n.min(scenarios.len()))
        .map(|i| scenarios[(i as f64 * step) as usize].clone())
        .collect()
}
