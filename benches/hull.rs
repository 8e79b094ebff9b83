//! Planning for the hull against planning for a point, on the 512² MovingAI
//! maps of `tests/data/movingai`: classic A* with the default vehicle's
//! radius (0.4 m) plus the simulations' 0.1 m margin, 60 queries a map.
//! "warm" reuses the grid's configuration space (as a session's replans
//! and repeated queries on one map do); "build" is building it once;
//! "request" is one REST request on a new map (parse the map, check
//! reachability, plan one query), for a point and for the hull.
//!
//! ```sh
//! cargo bench --bench hull
//! ```

mod common;

use common::figures::{
    count, criterion_median_s, measured, num, ratio, run_started, text, Figures,
};

use std::hint::black_box;

use auv_planner::grid::Grid;
use auv_planner::plan::{AStar, Budget, GlobalPlanner, PlanOptions, PlanProblem, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};

const MAPS: [&str; 3] = ["den520d.map", "random512-20-0.map", "8room_000.map"];

fn queries(grid: &Grid, file: &str) -> Vec<(auv_planner::grid::Cell, auv_planner::grid::Cell)> {
    let (_, scenarios) = common::load(file);
    let hull = grid.hull(0.5, 0.5);
    common::sample(&scenarios, 400)
        .into_iter()
        .map(|s| (s.start, s.goal))
        // Queries the hull can fly too, so both plan the same kind of work.
        .filter(|&(a, b)| hull.connected(grid, a, b))
        .take(60)
        .collect()
}

fn run(
    grid: &Grid,
    qs: &[(auv_planner::grid::Cell, auv_planner::grid::Cell)],
    options: &PlanOptions,
    ws: &mut Workspace,
) -> f64 {
    let mut total = 0.0;
    for &(a, b) in qs {
        let p = PlanProblem::new(grid, a, b, 1.0, options).expect("free endpoints");
        let out = AStar.plan(&p, ws, &Budget::unlimited()).expect("no budget");
        total += out.metrics.raw_path_length_m;
    }
    total
}

fn hull_vs_point(c: &mut Criterion) {
    run_started();
    let mut group = c.benchmark_group("hull_vs_point");
    group.sample_size(10);
    let point = PlanOptions::default();
    let hull = PlanOptions {
        vehicle_radius_m: 0.4,
        safety_margin_m: 0.1,
        ..PlanOptions::default()
    };
    for file in MAPS {
        let (grid, _) = common::load(file);
        let qs = queries(&grid, file);
        let mut ws = Workspace::new();
        group.bench_function(format!("{file}/point"), |b| {
            b.iter(|| black_box(run(&grid, &qs, &point, &mut ws)))
        });
        group.bench_function(format!("{file}/hull_warm"), |b| {
            b.iter(|| black_box(run(&grid, &qs, &hull, &mut ws)))
        });
        group.bench_function(format!("{file}/hull_build"), |b| {
            b.iter(|| {
                // The default vehicle with the default soft cost: exact clearances to 1.5 cells.
                black_box(
                    auv_planner::grid::hull::HullMap::new(&grid, 0.5, 1.5).traversable_count(),
                )
            })
        });
        // One REST request on a map the server has not seen: parse it, then
        // plan one query (the reachability check included).
        let text = std::fs::read_to_string(common::data_dir().join(file)).unwrap();
        for (name, options) in [("point", &point), ("hull", &hull)] {
            group.bench_function(format!("{file}/request_{name}"), |b| {
                b.iter(|| {
                    let grid = Grid::from_movingai(black_box(&text), u64::MAX).unwrap();
                    black_box(run(&grid, &qs[..1], options, &mut ws))
                })
            });
        }
    }
    group.finish();
}

/// The figures of this run's measurements: per query, warm and through a
/// request on a map the server has not seen.
fn figures(_: &mut Criterion) {
    let mut figures = Figures::new("hull");
    let median = |function: String| criterion_median_s("hull_vs_point", &function);
    let ms = |s: Option<f64>, per: usize| measured(s, |s| num(s * 1e3 / per as f64, 3, "ms"));
    let over = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => ratio(a / b, 2),
        _ => text("—"),
    };
    let mut rows = Vec::new();
    for file in MAPS {
        let (grid, _) = common::load(file);
        let n = queries(&grid, file).len();
        let point = median(format!("{file}/point"));
        let hull = median(format!("{file}/hull_warm"));
        let build = median(format!("{file}/hull_build"));
        let request = (
            median(format!("{file}/request_point")),
            median(format!("{file}/request_hull")),
        );
        rows.push((
            file.trim_end_matches(".map"),
            n,
            point,
            hull,
            build,
            request,
        ));
    }
    let table = figures.table(
        "warm",
        "classic A* per query for a point and for the default hull (0.4 m + 0.1 m on 1 m \
         cells), its configuration space reused; building that space once",
        &[
            "map",
            "queries",
            "point",
            "hull, space reused",
            "hull / point",
            "building the space",
        ],
    );
    for &(map, n, point, hull, build, _) in &rows {
        table.row(vec![
            text(map),
            count(n as u64),
            ms(point, n),
            ms(hull, n),
            over(hull, point),
            ms(build, 1),
        ]);
    }
    let table = figures.table(
        "request",
        "one request on a map not seen before: the map parsed, then one query planned",
        &["map", "point", "hull", "hull / point"],
    );
    for &(map, _, _, _, _, (point, hull)) in &rows {
        table.row(vec![
            text(map),
            ms(point, 1),
            ms(hull, 1),
            over(hull, point),
        ]);
    }
    figures.write();
}

criterion_group!(benches, hull_vs_point, figures);
criterion_main!(benches);
