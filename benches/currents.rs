//! Planning for time in a current against planning for distance, on the
//! 512² MovingAI maps of `tests/data/movingai`: 60 queries a map, classic
//! A*, improved A* and Theta*, in a uniform current of 0.3 m/s and in a
//! sampled field (16-cell samples, smooth random eddies up to 0.5 m/s) at
//! a cruise speed of 1.5 m/s. The target: time costs at most 2× distance.
//!
//! ```sh
//! cargo bench --bench currents
//! ```

mod common;

use common::figures::{num, ratio, text, Figures};

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use auv_planner::grid::current::CurrentField;
use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{Budget, Objective, PlanOptions, PlanProblem, PlannerKind, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector2;

const MAPS: [&str; 3] = ["den520d.map", "random512-20-0.map", "8room_000.map"];
const PLANNERS: [PlannerKind; 3] = [
    PlannerKind::ASTAR,
    PlannerKind::IMPROVED_ASTAR,
    PlannerKind::THETA_STAR,
];
const CRUISE_MPS: f64 = 1.5;

/// Smooth eddies: a sum of a few sines, scaled to at most `max_mps`.
fn eddies(width: u32, height: u32, sample_cells: u32, max_mps: f64) -> CurrentField {
    let (w, h) = (
        width.div_ceil(sample_cells) as usize,
        height.div_ceil(sample_cells) as usize,
    );
    let (mut x, mut y) = (Vec::with_capacity(w * h), Vec::with_capacity(w * h));
    for j in 0..h {
        for i in 0..w {
            let (u, v) = (i as f64 / w as f64, j as f64 / h as f64);
            x.push((6.0 * v).sin() + 0.5 * (11.0 * u + 1.0).cos());
            y.push((5.0 * u + 0.3).sin() - 0.5 * (9.0 * v).cos());
        }
    }
    let top = x
        .iter()
        .zip(&y)
        .fold(0.0f64, |m, (a, b)| m.max(a.hypot(*b)));
    let scale = max_mps / top;
    CurrentField::Sampled {
        width: w,
        height: h,
        resolution_m: f64::from(sample_cells),
        x: x.iter().map(|v| v * scale).collect(),
        y: y.iter().map(|v| v * scale).collect(),
    }
}

fn queries(file: &str) -> (Grid, Vec<(Cell, Cell)>) {
    let (grid, scenarios) = common::load(file);
    let qs = common::sample(&scenarios, 60)
        .into_iter()
        .map(|s| (s.start, s.goal))
        .collect();
    (grid, qs)
}

fn run(
    grid: &Grid,
    qs: &[(Cell, Cell)],
    kind: PlannerKind,
    options: &PlanOptions,
    ws: &mut Workspace,
) -> (f64, u64) {
    let (mut time_s, mut expanded) = (0.0, 0);
    for &(a, b) in qs {
        let p = PlanProblem::new(grid, a, b, 1.0, options).expect("free endpoints");
        let out = kind
            .planner()
            .plan(&p, ws, &Budget::unlimited())
            .expect("no budget");
        time_s += out.metrics.travel_time_s.unwrap_or(0.0);
        expanded += out.metrics.expanded_nodes;
    }
    (time_s, expanded)
}

/// The objectives compared: distance, then time in each current.
fn settings(grid: &Grid) -> Vec<(&'static str, PlanOptions)> {
    let base = PlanOptions {
        cruise_speed_mps: CRUISE_MPS,
        ..PlanOptions::default()
    };
    let timed = |field: CurrentField| PlanOptions {
        objective: Objective::Time,
        current: Some(Arc::new(field)),
        ..base.clone()
    };
    vec![
        ("distance", base.clone()),
        (
            "time_uniform",
            timed(CurrentField::Uniform(Vector2::new(0.3, 0.0))),
        ),
        (
            "time_eddies",
            timed(eddies(grid.width(), grid.height(), 16, 0.5)),
        ),
    ]
}

/// Best of three rounds, ms per query, and the ratio to distance.
fn report() {
    let mut figures = Figures::new("currents");
    let table = figures.table(
        "objective",
        "ms per query planning for distance and for time (best of 3 rounds, 60 queries), the \
         time's cost against the distance's, and the travel time the time objective saves",
        &[
            "map",
            "planner",
            "distance",
            "time, uniform 0.3 m/s",
            "uniform / distance",
            "time, eddies ≤ 0.5 m/s",
            "eddies / distance",
            "expansions, eddies / distance",
            "time saved (eddies)",
        ],
    );
    for file in MAPS {
        let (grid, qs) = queries(file);
        let settings = settings(&grid);
        for kind in PLANNERS {
            let mut ws = Workspace::new();
            let mut best = vec![f64::INFINITY; settings.len()];
            let mut travel = vec![0.0; settings.len()];
            let mut expanded = vec![0; settings.len()];
            for _ in 0..3 {
                for (k, (_, options)) in settings.iter().enumerate() {
                    let t0 = Instant::now();
                    let (time_s, nodes) = run(&grid, &qs, kind, options, &mut ws);
                    let ms = t0.elapsed().as_secs_f64() * 1e3 / qs.len() as f64;
                    best[k] = best[k].min(ms);
                    travel[k] = time_s;
                    expanded[k] = nodes;
                }
            }
            // The distance routes' times in the eddies, for the saving.
            let mut in_eddies = settings[0].1.clone();
            in_eddies.current = settings[2].1.current.clone();
            let (distance_in_eddies_s, _) = run(&grid, &qs, kind, &in_eddies, &mut ws);
            table.row(vec![
                text(file.trim_end_matches(".map")),
                text(kind.as_str()),
                num(best[0], 3, ""),
                num(best[1], 3, ""),
                ratio(best[1] / best[0], 2),
                num(best[2], 3, ""),
                ratio(best[2] / best[0], 2),
                ratio(expanded[2] as f64 / expanded[0] as f64, 2),
                num(
                    (distance_in_eddies_s - travel[2]) / distance_in_eddies_s * 100.0,
                    1,
                    "%",
                ),
            ]);
        }
    }
    figures.write();
}

fn currents(c: &mut Criterion) {
    report();
    let mut group = c.benchmark_group("objective");
    group.sample_size(10);
    for file in MAPS {
        let (grid, qs) = queries(file);
        let mut ws = Workspace::new();
        for (name, options) in settings(&grid) {
            group.bench_function(format!("{file}/astar/{name}"), |b| {
                b.iter(|| black_box(run(&grid, &qs, PlannerKind::ASTAR, &options, &mut ws)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, currents);
criterion_main!(benches);
