//! Real MovingAI benchmark data (tests/data/movingai, see its README for the
//! attribution): classic A* must return the published optimal lengths, and
//! improved A* must find every path, fall back in mazes and expand fewer
//! nodes than classic A* on open maps.

use std::path::PathBuf;

use auv_planner::grid::Grid;
use auv_planner::plan::{Heuristic, PlanOptions};
use auv_planner::scen::{self, Scenario};

const MAPS: [&str; 5] = [
    "Berlin_0_256",
    "den520d",
    "maze512-1-0",
    "random512-20-0",
    "8room_000",
];
/// Scenarios sampled per map, evenly over the file (so across all buckets).
const SAMPLES_PER_MAP: usize = 80;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/movingai")
        .join(name)
}

fn load(map: &str) -> (Grid, Vec<Scenario>) {
    let text = std::fs::read_to_string(data(&format!("{map}.map"))).unwrap();
    let grid = Grid::from_movingai(&text, u64::MAX).unwrap();
    let all =
        scen::parse(&std::fs::read_to_string(data(&format!("{map}.map.scen"))).unwrap()).unwrap();
    scen::check_against(&grid, &all).unwrap();
    let step = (all.len() / SAMPLES_PER_MAP).max(1);
    (
        grid,
        all.into_iter()
            .step_by(step)
            .take(SAMPLES_PER_MAP)
            .collect(),
    )
}

#[test]
fn classic_astar_lengths_equal_the_published_optima() {
    let mut total = 0;
    for (k, map) in MAPS.iter().enumerate() {
        let (grid, scenarios) = load(map);
        // Alternate heuristics between maps: both must be optimal.
        let heuristic = if k % 2 == 0 {
            Heuristic::Euclidean
        } else {
            Heuristic::Octile
        };
        let options = PlanOptions {
            heuristic,
            ..PlanOptions::default()
        };
        let summary = scen::run(map, &grid, &scenarios, &options, |_, _| {});
        assert_eq!(summary.scenarios, SAMPLES_PER_MAP, "{map}");
        assert_eq!(summary.astar_optimal, summary.scenarios, "{map}: {summary}");
        assert!(summary.mismatches.is_empty());
        total += summary.scenarios;
    }
    assert_eq!(total, 400);
}

#[test]
fn improved_astar_on_each_map_kind() {
    for map in MAPS {
        let (grid, scenarios) = load(map);
        let s = scen::run(map, &grid, &scenarios, &PlanOptions::default(), |_, _| {});
        assert_eq!(
            s.improved_found, s.scenarios,
            "{map}: improved A* missed a path"
        );
        match map {
            "maze512-1-0" => {
                // Corridors of width 1: five directions almost never suffice.
                assert!(s.improved_fallbacks > SAMPLES_PER_MAP / 2, "{s}");
                // Smoothing cannot cut a maze: the path keeps its optimal length.
                assert!((s.mean_length_ratio_improved - 1.0).abs() < 1e-9, "{s}");
            }
            _ => {
                assert!(
                    s.expansion_ratio < 0.65,
                    "{map}: improved/classic expansions {}",
                    s.expansion_ratio
                );
                assert!(
                    s.mean_length_ratio_improved < 1.05,
                    "{map}: {}",
                    s.mean_length_ratio_improved
                );
                assert!(
                    s.mean_turning_points_improved < s.mean_turning_points_astar,
                    "{s}"
                );
            }
        }
    }
}

#[test]
fn scenario_sampling_spans_the_buckets() {
    let (_, scenarios) = load("den520d");
    let first = scenarios.first().unwrap().bucket;
    let last = scenarios.last().unwrap().bucket;
    assert!(last >= first + 50, "buckets {first}..{last}");
}

/// Every map of `tests/data/movingai`, by name.
fn all_maps() -> Vec<String> {
    let mut maps: Vec<String> = std::fs::read_dir(data(""))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.strip_suffix(".map").map(str::to_string)
        })
        .collect();
    maps.sort();
    maps
}

/// Jump Point Search on every query of `map`; returns how many there were.
fn jps_against_the_published_optima(map: &str) -> usize {
    use auv_planner::plan::jps::{jump_point_search, JpsWorkspace};
    use auv_planner::plan::Budget;
    let text = std::fs::read_to_string(data(&format!("{map}.map"))).unwrap();
    let grid = Grid::from_movingai(&text, u64::MAX).unwrap();
    let scenarios =
        scen::parse(&std::fs::read_to_string(data(&format!("{map}.map.scen"))).unwrap()).unwrap();
    scen::check_against(&grid, &scenarios).unwrap();
    let bits = grid.bits();
    let mut ws = JpsWorkspace::default();
    for s in &scenarios {
        let out = jump_point_search(&bits, s.start, s.goal, &mut ws, &Budget::unlimited()).unwrap();
        let path = out
            .path
            .unwrap_or_else(|| panic!("{map} line {}: no path", s.line));
        assert!(
            (path.length_cells - s.optimal_length).abs()
                <= scen::length_tolerance(s.optimal_length),
            "{map} line {}: {} against the published {}",
            s.line,
            path.length_cells,
            s.optimal_length
        );
        assert_eq!(
            (path.cells[0], *path.cells.last().unwrap()),
            (s.start, s.goal)
        );
    }
    scenarios.len()
}

#[test]
fn jump_point_search_lengths_equal_the_published_optima_on_every_query() {
    let maps = all_maps();
    // Two threads take the maps in turn.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let total: usize = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                scope.spawn(|| {
                    let mut n = 0;
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(map) = maps.get(i) else { return n };
                        n += jps_against_the_published_optima(map);
                    }
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).sum()
    });
    // The 13 maps and all their queries.
    assert_eq!((maps.len(), total), (13, 34_577));
}
