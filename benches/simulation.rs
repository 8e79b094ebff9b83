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
use auv_planner::sim::control::{Contact, ControlContext, LocalController};
use auv_planner::sim::dwa::{Dwa, DwaParams};
use auv_planner::sim::estimate::{EstimatorParams, Fix, Kalman};
use auv_planner::sim::field::DistanceField;
use auv_planner::sim::obstacles::{MovingObstacle, Xy};
use auv_planner::sim::path::PathTracker;
use auv_planner::sim::vehicle::{VehicleParams, VehicleState};
use auv_planner::sim::Simulation;
use auv_planner::suite::{self, SuiteReport};

mod common;

use common::figures::{
    count, criterion_median_s, measured, num, ratio, run_started, text, Figures,
};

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
    run_started();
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
            MovingObstacle::constant(
                &format!("o{i}"),
                Xy {
                    x: 12.0 + 6.0 * a.cos(),
                    y: 10.5 + 5.0 * a.sin(),
                },
                Xy {
                    x: -0.4 * a.sin(),
                    y: 0.3 * a.cos(),
                },
                0.5,
            )
        })
        .collect();
    let contacts: Vec<Contact> = obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| Contact {
            obstacle: i,
            position_m: o.position_at(10.0),
            velocity_mps: o.velocity(),
            radius_m: o.radius_m,
            uncertainty_m: 0.0,
            speed_doubt_mps: 0.0,
            appear_at_s: 0.0,
            keep_course: false,
            passing: false,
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
        let contacts = &contacts[..n];
        let mut dwa = Dwa::new(DwaParams::default());
        c.bench_function(&name, |b| {
            b.iter(|| {
                let ctx = ControlContext {
                    t_s: 10.0,
                    state: &state,
                    vehicle: &vehicle,
                    field: &field,
                    path: &path,
                    contacts,
                    current,
                    goal: Point2::new(37.5, 10.5),
                    lateral_offset_m: 0.0,
                    manoeuvre: None,
                };
                black_box(dwa.compute(black_box(&ctx)))
            })
        });
    }
    // Ten contacts known only from noisy position fixes: each tick every
    // filter takes a fix (a sensor fixes at 1 Hz at most, so at 10 Hz this
    // is ten times the real work) and is predicted to the tick, then the
    // controller plans against the estimates, its reach widened by 2σ.
    let params = EstimatorParams::default();
    let mut rng = auv_planner::sim::rng::Rng::new(5);
    let mut filters: Vec<Kalman> = obstacles
        .iter()
        .map(|o| {
            let fix = Fix {
                t_s: 0.0,
                position_m: o.position_at(0.0),
                position_sigma_m: 0.3,
                velocity: None,
            };
            let mut k = Kalman::start(&fix, nalgebra::Vector2::zeros(), 2.0);
            for t in 1..10 {
                let t = f64::from(t);
                k.update(
                    &Fix {
                        t_s: t,
                        position_m: o.position_at(t),
                        ..fix
                    },
                    &params,
                );
            }
            k
        })
        .collect();
    let mut dwa = Dwa::new(DwaParams::default());
    let mut t_s = 10.0;
    let mut tracked = Vec::with_capacity(10);
    c.bench_function("dwa_step_10_tracked_contacts", |b| {
        b.iter(|| {
            t_s += 0.1;
            tracked.clear();
            for (i, (o, k)) in obstacles.iter().zip(&mut filters).enumerate() {
                let noise = nalgebra::Vector2::new(rng.gaussian(), rng.gaussian()) * 0.3;
                let fix = Fix {
                    t_s,
                    position_m: o.position_at(t_s) + noise,
                    position_sigma_m: 0.3,
                    velocity: None,
                };
                k.update(&fix, &params);
                let e = k.estimate(t_s, &params);
                tracked.push(Contact {
                    obstacle: i,
                    // The geometry of the untracked step: the same tick.
                    position_m: e.position_m - o.velocity() * (t_s - 10.0),
                    velocity_mps: e.velocity_mps,
                    radius_m: o.radius_m,
                    uncertainty_m: params.widening_m(&e),
                    speed_doubt_mps: 0.0,
                    appear_at_s: 0.0,
                    keep_course: false,
                    passing: false,
                });
            }
            let ctx = ControlContext {
                t_s: 10.0,
                state: &state,
                vehicle: &vehicle,
                field: &field,
                path: &path,
                contacts: &tracked,
                current: &still,
                goal: Point2::new(37.5, 10.5),
                lateral_offset_m: 0.0,
                manoeuvre: None,
            };
            black_box(dwa.compute(black_box(&ctx)))
        })
    });
}

fn offline_mission(c: &mut Criterion) {
    let request = scenarios::request("paper-30x30-lateral").unwrap();
    let mut sim = Simulation::new(request.clone().validate(&LIMITS, 64).unwrap());
    sim.run();
    SIMULATED_S.get_or_init(|| sim.summary().total_time_s);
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
        SUITES
            .lock()
            .unwrap()
            .push((obstacles, report, wall_s, threads));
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

/// The simulated time of the offline mission.
static SIMULATED_S: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
/// The suites' reports: moving obstacles per mission, report, wall time, threads.
static SUITES: std::sync::Mutex<Vec<(u32, SuiteReport, f64, usize)>> =
    std::sync::Mutex::new(Vec::new());

/// This run's figures: the controller's step, the offline mission, the suite.
fn figures(_: &mut Criterion) {
    let mut figures = Figures::new("simulation");
    let micros = |s: Option<f64>| measured(s, |s| num(s * 1e6, 0, "µs"));
    let table = figures.table(
        "dwa_step",
        "one DWA step with the default sampling (7 × 15), median of criterion's samples",
        &[
            "moving obstacles",
            "still water",
            "faint uniform current",
            "sampled current",
        ],
    );
    for n in [0u64, 10] {
        let step = |water: &str| criterion_median_s(&format!("dwa_step_{n}_obstacles{water}"), "");
        table.row(vec![
            count(n),
            micros(step("")),
            micros(step("_faint_current")),
            micros(step("_grid_current")),
        ]);
    }
    let table = figures.table(
        "dwa_step_tracked",
        "one DWA step with 10 moving obstacles known only from noisy position fixes (0.3 m): \
         each contact's Kalman filter takes a fix and is predicted to the tick, then the DWA plans \
         against the estimates with their 2σ widening; median of criterion's samples",
        &[
            "contacts",
            "estimator and DWA step",
            "the same step on true obstacles",
        ],
    );
    table.row(vec![
        count(10),
        micros(criterion_median_s("dwa_step_10_tracked_contacts", "")),
        micros(criterion_median_s("dwa_step_10_obstacles", "")),
    ]);
    let table = figures.table(
        "offline_mission",
        "the whole offline `paper-30x30-lateral` mission (the default vehicle, its plan and a \
         replan), median of criterion's samples",
        &["simulated", "wall time", "faster than real time"],
    );
    let simulated_s = SIMULATED_S.get().copied();
    let wall_s = criterion_median_s("offline", "paper_30x30_lateral");
    table.row(vec![
        simulated_s.map_or_else(|| text("—"), |s| num(s, 1, "s")),
        measured(wall_s, |s| num(s * 1e3, 0, "ms")),
        match (simulated_s, wall_s) {
            (Some(sim), Some(wall)) => ratio(sim / wall, 0),
            _ => text("—"),
        },
    ]);
    let eight = criterion_median_s("suite", "eight_generated_missions");
    let table =
        figures.table(
            "suite",
            &format!(
            "the mission suite of `tests/integration/missions.rs` (200 generated missions, seed \
             2026, four map kinds, 1 m and 0.5 m cells, the default vehicle); eight of its \
             missions one after the other take {}",
            eight.map_or_else(|| "(not measured)".to_string(), |s| format!("{:.0} ms", s * 1e3))
        ),
            &[
                "moving obstacles per mission",
                "missions",
                "reached",
                "no path at t = 0",
                "collisions",
                "stalled",
                "reach rate",
                "reach rate with a route",
                "mean mission time",
                "wall time",
            ],
        );
    for (obstacles, report, wall_s, threads) in SUITES.lock().unwrap().iter() {
        let all = &report.all;
        table.row(vec![
            count(u64::from(*obstacles)),
            count(all.missions as u64),
            count(all.reached as u64),
            count(all.no_path as u64),
            count(all.collisions as u64),
            count(all.ended_stalled as u64),
            num(report.reach_rate * 100.0, 1, "%"),
            report
                .routed_reach_rate
                .map_or_else(|| text("—"), |r| num(r * 100.0, 1, "%")),
            report
                .mean_time_s
                .map_or_else(|| text("—"), |t| num(t, 1, "s")),
            num(*wall_s, 1, &format!("s on {threads} threads")),
        ]);
    }
    figures.write();
}

criterion_group!(benches, dwa_step, offline_mission, mission_suite, figures);
criterion_main!(benches);
