//! The simulation's speed: one DWA step (default sampling, 10 moving
//! obstacles), a whole offline `paper-30x30-lateral` mission, and the
//! generated mission suite of `tests/integration/missions.rs` (its reach rate and mean
//! mission time are printed, without and with two moving obstacles).
//!
//! Targets: a DWA step at or under 100 µs on one core, in still water and
//! in a sampled current; an offline mission
//! at least 1000× faster than real time; every mission with a route for
//! the hull reaching the goal.

use std::hint::black_box;
use std::time::Instant;

use auv_planner::grid::current::CurrentField;
use auv_planner::grid::los::centre;
use auv_planner::grid::Cell;
use auv_planner::sim::control::{ControlContext, LocalController};
use auv_planner::sim::dwa::{Dwa, DwaParams};
use auv_planner::sim::field::DistanceField;
use auv_planner::sim::obstacles::{MovingObstacle, Xy};
use auv_planner::sim::path::PathTracker;
use auv_planner::sim::vehicle::{VehicleParams, VehicleState};
use auv_planner::sim::Simulation;
use auv_planner::suite::{self, SuiteReport};

#[path = "../tests/integration/common/reference_suite.rs"]
mod reference;
use auv_planner::wire::scenarios;
use auv_planner::wire::Limits;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point2;
use reference::reference_suite;

const LIMITS: Limits = Limits {
    max_cells: u64::MAX,
};

fn dwa_step(c: &mut Criterion) {
    let rows: Vec<&str> = scenarios::OPEN_40X20.to_vec();
    let grid = auv_planner::grid::Grid::from_rows_str(&rows).unwrap();
    let field = DistanceField::new(&grid, 1.0);
    let path = PathTracker::new(vec![centre(Cell::new(2, 10)), centre(Cell::new(37, 10))]);
    let vehicle = VehicleParams::default();
    let state = VehicleState {
        x_m: 12.0,
        y_m: 10.4,
        heading_rad: 0.05,
        surge_mps: 0.8,
        yaw_rate_radps: 0.02,
    };
    // Ten obstacles around the vehicle, moving in assorted directions.
    let obstacles: Vec<MovingObstacle> = (0..10)
        .map(|i| {
            let a = f64::from(i) * 0.628;
            MovingObstacle {
                id: format!("o{i}"),
                position_m: Xy {
                    x: 12.0 + 6.0 * a.cos(),
                    y: 10.5 + 5.0 * a.sin(),
                },
                velocity_mps: Xy {
                    x: -0.4 * a.sin(),
                    y: 0.3 * a.cos(),
                },
                radius_m: 0.5,
                appear_at_s: 0.0,
            }
        })
        .collect();
    // A sampled current over the map: a 40 × 20 grid of 1 m cells, a
    // shear across it (0.3 m/s along x at the top, −0.3 at the bottom).
    let sampled = CurrentField::Sampled {
        width: 40,
        height: 20,
        resolution_m: 1.0,
        x: (0..800)
            .map(|i| 0.3 - 0.6 * f64::from(i / 40) / 19.0)
            .collect(),
        y: vec![0.05; 800],
    };
    let still = CurrentField::none();
    let faint = CurrentField::Uniform(nalgebra::Vector2::new(0.001, 0.0));
    // Without obstacles too: what one obstacle and a current add to a tick
    // (for `tick_cost` and `CurrentField::cost_in_obstacles`).
    for (n, (water, current)) in [0, 10].into_iter().flat_map(|n| {
        [
            ("", &still),
            ("_faint_current", &faint),
            ("_grid_current", &sampled),
        ]
        .map(|w| (n, w))
    }) {
        let name = format!("dwa_step_{n}_obstacles{water}");
        let obstacles = &obstacles[..n];
        let mut dwa = Dwa::new(DwaParams::default());
        c.bench_function(&name, |b| {
            b.iter(|| {
                let ctx = ControlContext {
                    t_s: 10.0,
                    state: &state,
                    vehicle: &vehicle,
                    field: &field,
                    path: &path,
                    obstacles,
                    current,
                    goal: Point2::new(37.5, 10.5),
                    lateral_offset_m: 0.0,
                };
                black_box(dwa.compute(black_box(&ctx)))
            })
        });
    }
}

fn offline_mission(c: &mut Criterion) {
    let request = scenarios::request("paper-30x30-lateral").unwrap();
    // One run outside the timing loop, to report the real-time factor.
    let started = Instant::now();
    let mut sim = Simulation::new(request.clone().validate(&LIMITS, 64).unwrap());
    sim.run();
    let wall_s = started.elapsed().as_secs_f64();
    let s = sim.summary();
    eprintln!(
        "paper-30x30-lateral: {:.1} s simulated in {:.1} ms ({:.0}x real time), reached goal: {}",
        s.total_time_s,
        wall_s * 1e3,
        s.total_time_s / wall_s,
        s.reached_goal
    );
    let mut group = c.benchmark_group("offline");
    group.sample_size(20);
    group.bench_function("paper_30x30_lateral", |b| {
        b.iter(|| {
            let mut sim =
                Simulation::new(black_box(request.clone()).validate(&LIMITS, 64).unwrap());
            sim.run();
            black_box(sim.summary())
        })
    });
    group.finish();
}

fn mission_suite(c: &mut Criterion) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    for obstacles in [0, 2] {
        let config = reference_suite(obstacles);
        let missions = suite::generate(&config).unwrap();
        let started = Instant::now();
        let results = suite::run(&missions, &config.settings, threads, &|_| {}).unwrap();
        let wall_s = started.elapsed().as_secs_f64();
        let report = SuiteReport::of(config.seed, results);
        eprintln!("mission suite, {obstacles} moving obstacles per mission, {wall_s:.1} s on {threads} threads:\n{report}");
    }
    // The time of one mission of each kind, one after the other.
    let config = reference_suite(0);
    let missions: Vec<_> = suite::generate(&config)
        .unwrap()
        .into_iter()
        .take(8)
        .collect();
    let mut group = c.benchmark_group("suite");
    group.sample_size(10);
    group.bench_function("eight_generated_missions", |b| {
        b.iter(|| {
            black_box(suite::run(black_box(&missions), &config.settings, 1, &|_| {}).unwrap())
        })
    });
    group.finish();
}

criterion_group!(benches, dwa_step, offline_mission, mission_suite);
criterion_main!(benches);
