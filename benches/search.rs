//! Grid search side by side with the `pathfinding` crate's `astar`, on the
//! same MovingAI maps and queries: 8-connected, no corner cutting, the
//! Euclidean heuristic, costs 1 and √2 (as `OrderedFloat<f64>` for the
//! crate, which needs an `Ord` cost).
//!
//! Before timing, every sampled query is checked: our classic A*, the
//! crate's A* and the scenario file agree on the optimal length.
//!
//! Target: classic A* at least 3× faster per query than `pathfinding::astar`
//! on every map, improved A* faster still. Besides criterion's figures the
//! bench prints a ratio table from interleaved rounds (best of 6), so that
//! the machine's noise hits all three alike.

mod common;

use common::figures::{count, num, ratio, text, Figures};

use std::hint::black_box;
use std::time::{Duration, Instant};

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::jps::{jump_point_search, Jps, JpsWorkspace, WORKSPACE_BYTES_PER_CELL};
use auv_planner::plan::{
    AStar, Budget, GlobalPlanner, ImprovedAStar, PlanOptions, PlanProblem, PlannerKind, Workspace,
};
use auv_planner::scen::{length_tolerance, Scenario};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ordered_float::OrderedFloat;
use pathfinding::prelude::astar;

/// Queries per map, spread over the scenario file's length buckets.
const QUERIES: usize = 60;

const MOVES: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// The crate's A* on our grid, written as its documentation shows:
/// successors as an iterator, no allocation per node on our side.
fn pathfinding_astar(grid: &Grid, start: Cell, goal: Cell) -> Option<(Vec<(i32, i32)>, f64)> {
    let blocked = |x: i32, y: i32| grid.is_blocked_xy(i64::from(x), i64::from(y));
    let goal = (goal.x as i32, goal.y as i32);
    astar(
        &(start.x as i32, start.y as i32),
        |&(x, y)| {
            MOVES.iter().filter_map(move |&(dx, dy)| {
                let (nx, ny) = (x + dx, y + dy);
                if blocked(nx, ny) {
                    return None;
                }
                let diagonal = dx != 0 && dy != 0;
                if diagonal && (blocked(x + dx, y) || blocked(x, y + dy)) {
                    return None;
                }
                let cost = if diagonal {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                };
                Some(((nx, ny), OrderedFloat(cost)))
            })
        },
        |&(x, y)| {
            let (dx, dy) = (f64::from(x - goal.0), f64::from(y - goal.1));
            OrderedFloat((dx * dx + dy * dy).sqrt())
        },
        |&p| p == goal,
    )
    .map(|(path, cost)| (path, cost.0))
}

struct Case {
    label: &'static str,
    /// The map file's name without `.map`.
    map: &'static str,
    grid: Grid,
    queries: Vec<Scenario>,
}

fn cases() -> Vec<Case> {
    common::MAPS
        .iter()
        .map(|&(label, file)| {
            let (grid, scenarios) = common::load(file);
            let queries = common::sample(&scenarios, QUERIES);
            Case {
                label,
                map: file.trim_end_matches(".map"),
                grid,
                queries,
            }
        })
        .collect()
}

fn problem<'a>(grid: &'a Grid, s: &Scenario, options: &'a PlanOptions) -> PlanProblem<'a> {
    PlanProblem::new(grid, s.start, s.goal, 1.0, options).expect("scenario endpoints are free")
}

/// Runs all of a case's queries with one planner; returns a checksum.
fn run_ours(
    case: &Case,
    planner: &dyn GlobalPlanner,
    ws: &mut Workspace,
    options: &PlanOptions,
) -> f64 {
    let budget = Budget::unlimited();
    case.queries
        .iter()
        .map(|s| {
            planner
                .plan(&problem(&case.grid, s, options), ws, &budget)
                .expect("no budget")
                .metrics
                .path_length_m
        })
        .sum()
}

/// Runs all of a case's queries with Jump Point Search alone (no metrics,
/// no smoothing); returns a checksum.
fn run_jps_search(case: &Case, ws: &mut JpsWorkspace) -> f64 {
    let bits = case.grid.bits();
    case.queries
        .iter()
        .map(|s| {
            jump_point_search(&bits, s.start, s.goal, ws, &Budget::unlimited())
                .expect("no budget")
                .path
                .map_or(0.0, |p| p.length_cells)
        })
        .sum()
}

fn run_pathfinding(case: &Case) -> f64 {
    case.queries
        .iter()
        .map(|s| pathfinding_astar(&case.grid, s.start, s.goal).map_or(0.0, |(_, c)| c))
        .sum()
}

/// Both A* implementations return the file's optimal length on every query.
fn check_lengths(case: &Case, ws: &mut Workspace, options: &PlanOptions) {
    for s in &case.queries {
        let ours = AStar
            .plan(&problem(&case.grid, s, options), ws, &Budget::unlimited())
            .unwrap();
        let (path, theirs) = pathfinding_astar(&case.grid, s.start, s.goal).unwrap_or_else(|| {
            panic!(
                "{}: pathfinding found no path for line {}",
                case.label, s.line
            )
        });
        let tol = length_tolerance(s.optimal_length);
        assert!(
            ours.found && (ours.metrics.raw_path_length_m - s.optimal_length).abs() <= tol,
            "{} line {}: ours {} vs optimal {}",
            case.label,
            s.line,
            ours.metrics.raw_path_length_m,
            s.optimal_length
        );
        assert!(
            (theirs - s.optimal_length).abs() <= tol,
            "{} line {}: pathfinding {theirs} vs optimal {}",
            case.label,
            s.line,
            s.optimal_length
        );
        assert_eq!(path.first(), Some(&(s.start.x as i32, s.start.y as i32)));
        let jps = jump_point_search(
            &case.grid.bits(),
            s.start,
            s.goal,
            &mut JpsWorkspace::default(),
            &Budget::unlimited(),
        )
        .unwrap()
        .path
        .expect("jps finds the path");
        assert!(
            (jps.length_cells - s.optimal_length).abs() <= tol,
            "{} line {}: jps {} vs optimal {}",
            case.label,
            s.line,
            jps.length_cells,
            s.optimal_length
        );
    }
}

fn best_of<F: FnMut() -> f64>(rounds: usize, mut f: F) -> Duration {
    (0..rounds)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed()
        })
        .min()
        .expect("at least one round")
}

fn side_by_side(cases: &[Case]) {
    let options = PlanOptions::default();
    let mut ws = Workspace::new();
    let mut jws = JpsWorkspace::default();
    let mut figures = Figures::new("search");
    let table = figures.table(
        "side_by_side",
        &format!(
            "ms per query ({QUERIES} queries per map), best of 6 interleaved rounds; pf: \
             `pathfinding::astar`"
        ),
        &[
            "map",
            "pathfinding",
            "classic A*",
            "pf / classic",
            "improved A*",
            "pf / improved",
            "jps",
            "pf / jps",
            "jps search",
            "pf / jps search",
        ],
    );
    for case in cases {
        let (mut pf, mut ours, mut improved, mut jps, mut jps_search) = (
            Duration::MAX,
            Duration::MAX,
            Duration::MAX,
            Duration::MAX,
            Duration::MAX,
        );
        for round in 0..6 {
            pf = pf.min(best_of(1, || run_pathfinding(case)));
            ours = ours.min(best_of(1, || run_ours(case, &AStar, &mut ws, &options)));
            improved = improved.min(best_of(1, || {
                run_ours(case, &ImprovedAStar, &mut ws, &options)
            }));
            // Alternately first, so that neither always follows the A*
            // runs' cache traffic.
            for search_alone in [round % 2 == 1, round % 2 == 0] {
                if search_alone {
                    jps_search = jps_search.min(best_of(1, || run_jps_search(case, &mut jws)));
                } else {
                    jps = jps.min(best_of(1, || run_ours(case, &Jps, &mut ws, &options)));
                }
            }
        }
        let per = |d: Duration| num(d.as_secs_f64() * 1e3 / case.queries.len() as f64, 3, "");
        let over = |d: Duration, decimals| ratio(pf.as_secs_f64() / d.as_secs_f64(), decimals);
        table.row(vec![
            text(format!("{} ({})", case.label, case.map)),
            per(pf),
            per(ours),
            over(ours, 2),
            per(improved),
            over(improved, 2),
            per(jps),
            over(jps, 1),
            per(jps_search),
            over(jps_search, 1),
        ]);
    }
    println!(
        "jps search memory: {WORKSPACE_BYTES_PER_CELL} bytes a cell (g, parent, stamp), \
         plus 2 bits a cell for the bit rows and columns"
    );
    any_angle(&mut figures);
    figures.write();
}

/// Every 20th query of every map kept in the repository, with improved A*,
/// Theta* and JPS: returned length over the published 8-connected optimum,
/// and ms per query.
fn any_angle(figures: &mut Figures) {
    let dir = common::data_dir();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("the MovingAI data")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|f| f.ends_with(".map") && dir.join(format!("{f}.scen")).exists())
        .collect();
    files.sort();
    let table = figures.table(
        "any_angle",
        "every 20th query of each map: returned length over the 8-connected optimum, and ms \
         per query",
        &[
            "map",
            "queries",
            "improved A* length",
            "theta_star length",
            "improved A* ms",
            "theta_star ms",
            "jps ms",
            "jps optimal",
        ],
    );
    let planners = [
        PlannerKind::IMPROVED_ASTAR,
        PlannerKind::named("theta_star").expect("registered"),
        PlannerKind::named("jps").expect("registered"),
    ];
    for file in files {
        let (grid, scenarios) = common::load(&file);
        let every: Vec<Scenario> = scenarios.iter().step_by(20).cloned().collect();
        let rows = auv_planner::scen::run_planners(
            &grid,
            &every,
            &PlanOptions::default(),
            &planners,
            |_, _| {},
        );
        table.row(vec![
            text(file.trim_end_matches(".map")),
            count(every.len() as u64),
            num(rows[0].mean_length_ratio, 4, ""),
            num(rows[1].mean_length_ratio, 4, ""),
            num(rows[0].time_per_query_ms, 3, ""),
            num(rows[1].time_per_query_ms, 3, ""),
            num(rows[2].time_per_query_ms, 3, ""),
            count(rows[2].optimal.unwrap_or(0) as u64),
        ]);
    }
}

fn search(c: &mut Criterion) {
    let cases = cases();
    let options = PlanOptions::default();
    let mut ws = Workspace::new();
    for case in &cases {
        check_lengths(case, &mut ws, &options);
    }
    side_by_side(&cases);
    for case in &cases {
        let mut group = c.benchmark_group(format!("search/{}", case.label));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .throughput(Throughput::Elements(case.queries.len() as u64));
        group.bench_function("pathfinding_astar", |b| b.iter(|| run_pathfinding(case)));
        group.bench_function("astar", |b| {
            b.iter(|| run_ours(case, &AStar, &mut ws, &options))
        });
        group.bench_function("improved_astar", |b| {
            b.iter(|| run_ours(case, &ImprovedAStar, &mut ws, &options))
        });
        group.bench_function("jps", |b| {
            b.iter(|| run_ours(case, &Jps, &mut ws, &options))
        });
        group.finish();
    }
}

criterion_group!(benches, search);
criterion_main!(benches);
