//! Time-optimal planning in currents, judged by oracles written here: the
//! closed form of a uniform current, a band crossing minimised over its
//! entry and exit points, a Dijkstra on the documented step costs, and
//! the simulation of the planned routes.

use crate::common;
use crate::common::oracle;

use std::sync::Arc;

use auv_planner::grid::current::CurrentField;
use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{
    AStar, Budget, GlobalPlanner, Objective, PlanOptions, PlanProblem, Workspace,
};
use auv_planner::sim::{EventKind, SimEvent, Simulation};
use auv_planner::wire::{Limits, SimRequest};
use axum::http::StatusCode;
use common::post_conforming;
use nalgebra::Point2;
use serde_json::{json, Value};

const LIMITS: Limits = Limits { max_cells: 1 << 20 };

/// A small deterministic generator (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Ground speed along unit `e` at water speed `v` in current `c` (the
/// crabbing triangle, solved here again): `None` without headway.
fn ground_speed(c: (f64, f64), e: (f64, f64), v: f64) -> Option<f64> {
    let along = c.0 * e.0 + c.1 * e.1;
    let across = c.0 * e.1 - c.1 * e.0;
    let s = along + (v * v - across * across).sqrt();
    (v * v >= across * across && s > 0.0).then_some(s)
}

fn open_rows(w: usize, h: usize) -> Vec<String> {
    (0..h).map(|_| ".".repeat(w)).collect()
}

async fn plan(body: &Value) -> Value {
    let r = post_conforming("/api/v1/plan", body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    r.body
}

fn simulate(body: &Value) -> Simulation {
    let request: SimRequest = serde_json::from_value(body.clone()).unwrap();
    let mut sim = Simulation::new(request.validate(&LIMITS, 64).expect("valid request"));
    sim.run();
    sim
}

fn metric(result: &Value, name: &str) -> f64 {
    result["metrics"][name]
        .as_f64()
        .unwrap_or_else(|| panic!("{name} in {:#}", result["metrics"]))
}

#[tokio::test]
async fn in_a_uniform_current_the_planned_time_is_the_closed_form() {
    // Random directions and strengths from 0.2 V to 0.7 V, random
    // endpoints on open water, V = 1.5 m/s.
    let v = 1.5;
    let mut rng = Rng(0x7157_a11e);
    let mut worst = 0.0f64;
    for case in 0..24 {
        let angle = rng.range(0.0, std::f64::consts::TAU);
        let c = rng.range(0.2, 0.7) * v;
        let current = (c * angle.cos(), c * angle.sin());
        let (start, goal) = loop {
            let s = (rng.range(0.0, 80.0) as u32, rng.range(0.0, 80.0) as u32);
            let g = (rng.range(0.0, 80.0) as u32, rng.range(0.0, 80.0) as u32);
            if (f64::from(g.0) - f64::from(s.0)).hypot(f64::from(g.1) - f64::from(s.1)) >= 30.0 {
                break (s, g);
            }
        };
        let (dx, dy) = (
            f64::from(goal.0) - f64::from(start.0),
            f64::from(goal.1) - f64::from(start.1),
        );
        let d = dx.hypot(dy);
        let s = ground_speed(current, (dx / d, dy / d), v).expect("0.7 V leaves headway");
        let closed_form_s = d / s;
        let body = json!({
            "grid": {"rows": open_rows(80, 80)},
            "start": {"x": start.0, "y": start.1},
            "goal": {"x": goal.0, "y": goal.1},
            "planners": ["improved_astar", "theta_star"],
            "options": {"objective": "time", "cruise_speed_mps": v},
            "current": {"uniform": {"x": current.0, "y": current.1}},
        });
        let answer = plan(&body).await;
        for result in answer["results"].as_array().unwrap() {
            let name = &result["planner"];
            // The smoothed path is the straight line.
            assert_eq!(
                result["path"].as_array().unwrap().len(),
                2,
                "case {case} {name}: {:#}",
                result["path"]
            );
            let t = metric(result, "travel_time_s");
            let rel = (t - closed_form_s).abs() / closed_form_s;
            worst = worst.max(rel);
            assert!(
                rel < 0.02,
                "case {case} {name}: {t} s against {closed_form_s} s"
            );
            // Energy: (hotel + drag·V³)·T with the defaults 100 W and 50 W.
            let energy = metric(result, "energy_kj");
            let expected_kj = (100.0 + 50.0 * v.powi(3)) * t / 1e3;
            assert!((energy - expected_kj).abs() < 1e-9 * expected_kj);
        }
    }
    eprintln!(
        "uniform current: 24 cases, worst planned time {:.4} % off d / s",
        worst * 100.0
    );
}

#[test]
fn in_a_uniform_current_the_mission_takes_the_planned_time_plus_the_lag() {
    let (w, h) = (124usize, 40usize);
    let mission = |current: (f64, f64)| {
        json!({
            "grid": {"rows": open_rows(w, h)},
            "start": {"x": 2, "y": h / 2},
            "goal": {"x": w - 3, "y": h / 2},
            "start_heading_rad": 0.0,
            "max_time_s": 1500,
            "options": {"objective": "time"},
            "current": {"uniform": {"x": current.0, "y": current.1}},
        })
    };
    // The documented lag of the default vehicle: the still-water mission
    // takes d / V plus the time lost accelerating from rest and slowing
    // to stop on the goal.
    let still = simulate(&mission((0.0, 0.0)));
    let d = 119.0;
    let lag_s = still.summary().total_time_s - d;
    assert!(
        (lag_s - 4.2).abs() < 0.5,
        "the still-water lag is {lag_s} s"
    );
    let mut rng = Rng(0x1a6);
    for case in 0..6 {
        let angle = rng.range(0.0, std::f64::consts::TAU);
        let c = rng.range(0.2, 0.7);
        let current = (c * angle.cos(), c * angle.sin());
        let sim = simulate(&mission(current));
        let planned_s = sim.plan().metrics.travel_time_s.expect("a planned time");
        let s = sim.summary();
        assert!(s.reached_goal && !s.collided, "case {case}: {s:?}");
        // The lag's distance, covered at the ground speed along the track.
        let ground_mps = d / planned_s;
        let expected_s = planned_s + lag_s / ground_mps;
        let rel = (s.total_time_s - expected_s).abs() / expected_s;
        eprintln!(
            "case {case}: current {c:.2} m/s at {:.0}°: {:.1} s, planned {planned_s:.1} s + lag \
             = {expected_s:.1} s ({:.1} %)",
            angle.to_degrees(),
            s.total_time_s,
            rel * 100.0
        );
        assert!(rel < 0.05, "case {case}: {} s", s.total_time_s);
        assert!(s.energy_used_kj > 0.0);
    }
}

/// The band-crossing optimum: still water, then a band `x0..x1` of the
/// current `(0, c)`, then still water again; the route is straight in each
/// part, so its time is a function of where it enters and leaves the band.
fn band_optimum_s(start: (f64, f64), goal: (f64, f64), x0: f64, x1: f64, c: f64) -> f64 {
    let time = |y0: f64, y1: f64| {
        let still_a = (x0 - start.0).hypot(y0 - start.1);
        let still_b = (goal.0 - x1).hypot(goal.1 - y1);
        let (dx, dy) = (x1 - x0, y1 - y0);
        let l = dx.hypot(dy);
        match ground_speed((0.0, c), (dx / l, dy / l), 1.0) {
            Some(s) => still_a + l / s + still_b,
            None => f64::INFINITY,
        }
    };
    // A coarse scan, then finer scans round the best point.
    let (mut best, mut at) = (f64::INFINITY, (0.0, 0.0));
    let mut step = 1.0;
    let (mut lo0, mut hi0, mut lo1, mut hi1) = (-60.0, 180.0, -60.0, 180.0);
    for _ in 0..6 {
        let mut y0 = lo0;
        while y0 <= hi0 {
            let mut y1 = lo1;
            while y1 <= hi1 {
                let t = time(y0, y1);
                if t < best {
                    (best, at) = (t, (y0, y1));
                }
                y1 += step;
            }
            y0 += step;
        }
        (lo0, hi0, lo1, hi1) = (at.0 - step, at.0 + step, at.1 - step, at.1 + step);
        step /= 10.0;
    }
    best
}

#[tokio::test]
async fn a_band_crossing_is_planned_within_three_percent_of_the_optimum() {
    // 160 × 120 m of open water; a 40 m band (columns 60..100) of 0.8 m/s
    // running down the rows, across the route from (10, 60) to (149, 60).
    let (w, h) = (160usize, 120usize);
    let c = 0.8;
    let y: Vec<f64> = (0..w * h)
        .map(|i| if (60..100).contains(&(i % w)) { c } else { 0.0 })
        .collect();
    let current = json!({"grid": {"width": w, "height": h, "resolution_m": 1.0, "x": vec![0.0; w * h], "y": y}});
    // The oracle's band edges are halfway up the field's one-cell ramps.
    let optimum_s = band_optimum_s((10.5, 60.5), (149.5, 60.5), 60.0, 100.0, c);
    let request = |objective: &str| {
        json!({
            "grid": {"rows": open_rows(w, h)},
            "start": {"x": 10, "y": 60},
            "goal": {"x": 149, "y": 60},
            "planners": ["astar", "improved_astar", "theta_star"],
            "options": {"objective": objective, "smoothing": true},
            "current": current,
        })
    };
    let timed = plan(&request("time")).await;
    let distance = plan(&request("distance")).await;
    let straight_s = metric(&distance["results"][0], "travel_time_s");
    let mut checks = Vec::new();
    for (t, d) in timed["results"]
        .as_array()
        .unwrap()
        .iter()
        .zip(distance["results"].as_array().unwrap())
    {
        let name = t["planner"].as_str().unwrap();
        let planned_s = metric(t, "travel_time_s");
        let rel = (planned_s - optimum_s) / optimum_s;
        let distance_s = metric(d, "travel_time_s");
        eprintln!(
            "band crossing, {name}: time objective {planned_s:.2} s ({:+.2} % of the optimum \
             {optimum_s:.2} s); distance objective {distance_s:.2} s ({:+.1} %)",
            rel * 100.0,
            (distance_s - planned_s) / planned_s * 100.0
        );
        checks.push((name.to_string(), rel, planned_s, distance_s));
    }
    for (name, rel, planned_s, distance_s) in checks {
        assert!(rel.abs() < 0.03, "{name}: {planned_s} s");
        // The shortest route crabs straight across: measurably slower.
        assert!(distance_s > planned_s * 1.05, "{name}: {distance_s} s");
    }
    // The straight line's time is the closed form, 49.5 m + 40 m at 0.6 m/s
    // + 49.5 m, up to the field's one-cell ramps at the band's edges.
    assert!(
        (straight_s - (49.5 + 40.0 / 0.6 + 49.5)).abs() < 0.5,
        "{straight_s}"
    );
}

#[tokio::test]
async fn a_current_stronger_than_the_vehicle_against_the_goal_is_current_too_strong() {
    let body = json!({
        "grid": {"rows": open_rows(60, 30)},
        "start": {"x": 5, "y": 15},
        "goal": {"x": 50, "y": 15},
        "planners": ["astar", "improved_astar", "theta_star"],
        "options": {"objective": "time"},
        "current": {"uniform": {"x": -1.2, "y": 0.0}},
    });
    let answer = plan(&body).await;
    for result in answer["results"].as_array().unwrap() {
        assert_eq!(result["found"], false, "{:#}", result);
        assert_eq!(result["no_path"]["reason"], "current_too_strong");
        // Answered by the search running out of passable steps, not a deadline.
        assert!(metric(result, "expanded_nodes") <= 60.0 * 30.0);
        assert!(result["metrics"]["travel_time_s"].is_null());
    }
    // The distance objective finds its line, but no time along it.
    let mut distance = body.clone();
    distance["options"]["objective"] = json!("distance");
    let answer = plan(&distance).await;
    assert_eq!(answer["results"][0]["found"], true);
    assert!(answer["results"][0]["metrics"]["travel_time_s"].is_null());
    // A mission ends at once with the reason, planned for time or for
    // distance (whose route the vehicle could not fly).
    for objective in ["time", "distance"] {
        let sim = simulate(&json!({
            "grid": {"rows": open_rows(60, 30)},
            "start": {"x": 5, "y": 15},
            "goal": {"x": 50, "y": 15},
            "options": {"objective": objective},
            "current": {"uniform": {"x": -1.2, "y": 0.0}},
        }));
        let s = sim.summary();
        assert_eq!(s.total_time_s, 0.0, "{objective}");
        assert_eq!(
            serde_json::to_value(s.end_reason).unwrap(),
            json!("no_path"),
            "{objective}: {s:?}"
        );
        assert_eq!(
            serde_json::to_value(sim.plan().no_path.as_ref().unwrap().reason).unwrap(),
            json!("current_too_strong"),
            "{objective}"
        );
    }
}

#[test]
fn a_distance_route_without_headway_gives_way_to_one_with_it() {
    // A block of 1.3 m/s current against the vehicle (whose largest surge
    // is 1 m/s), x 20..35 and y 12..18 m, in still water; start and goal on
    // either side of it, on its middle line. The distance route runs
    // straight through the block, where the vehicle makes no headway: the
    // mission flies the route planned for time instead, round the block.
    let (w, h) = (60usize, 30usize);
    let x: Vec<f64> = (0..w * h)
        .map(|i| {
            if (12..18).contains(&(i / w)) && (20..35).contains(&(i % w)) {
                -1.3
            } else {
                0.0
            }
        })
        .collect();
    let request = json!({
        "grid": {"rows": open_rows(w, h)},
        "start": {"x": 5, "y": 15},
        "goal": {"x": 50, "y": 15},
        "start_heading_rad": 0.0,
        "current": {"grid": {"width": w, "height": h, "resolution_m": 1.0, "x": x, "y": vec![0.0; w * h]}},
        "max_time_s": 600.0,
    });
    let sim = simulate(&request);
    let s = sim.summary();
    assert!(s.reached_goal && !s.collided, "{s:?}");
    let rerouted: Vec<&SimEvent> = sim
        .events()
        .iter()
        .filter(|e| e.kind == EventKind::Replanned)
        .collect();
    assert_eq!(rerouted.len(), 1, "{:?}", sim.events());
    assert_eq!(rerouted[0].t_s, 0.0);
    assert!(
        rerouted[0]
            .detail
            .as_deref()
            .unwrap()
            .contains("makes no headway"),
        "{:?}",
        rerouted[0]
    );
    // Round the block in still water: the shortest way from the start's
    // centre (5.5, 15.5) to the goal's (50.5, 15.5) touches the block's
    // corners (20, 12) and (35, 12) (or their mirror images below), at 1 m/s;
    // plus the documented lag of the default vehicle (about 4.2 s).
    let round_m = (14.5f64).hypot(3.5) + 15.0 + (15.5f64).hypot(3.5);
    let expected_s = round_m / 1.0 + 4.2;
    let rel = (s.total_time_s - expected_s).abs() / expected_s;
    eprintln!(
        "round the block: {:.1} s against {expected_s:.1} s ({:.1} %)",
        s.total_time_s,
        rel * 100.0
    );
    assert!(rel < 0.05, "{} s against {expected_s} s", s.total_time_s);
}

#[tokio::test]
async fn jps_refuses_the_time_objective_in_a_current() {
    let body = json!({
        "grid": {"rows": open_rows(20, 10)},
        "start": {"x": 1, "y": 5},
        "goal": {"x": 18, "y": 5},
        "planners": ["jps"],
        "options": {"objective": "time"},
        "current": {"uniform": {"x": 0.2, "y": 0.0}},
    });
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(r.body["pointer"], "/options/objective");
    // In still water time is length over speed: jps answers.
    let mut still = body.clone();
    still["current"] = json!({"uniform": {"x": 0.0, "y": 0.0}});
    let answer = plan(&still).await;
    assert_eq!(answer["results"][0]["found"], true);
    assert!((metric(&answer["results"][0], "travel_time_s") - 17.0).abs() < 1e-9);
}

#[test]
fn vortex_missions_reach_the_goal_and_the_time_route_saves_time() {
    // A clockwise vortex on the route: north of its centre the water runs
    // east, with the vehicle; an island south of it.
    let (w, h) = (80usize, 60usize);
    let rows: Vec<String> = (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    if (36..44).contains(&x) && (44..50).contains(&y) {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let mission = |objective: &str| {
        json!({
            "grid": {"rows": rows},
            "start": {"x": 5, "y": 30},
            "goal": {"x": 74, "y": 30},
            "max_time_s": 900,
            "options": {"objective": objective},
            "current": {"vortex": {"center_m": {"x": 40.0, "y": 30.5}, "max_speed_mps": 0.6, "core_radius_m": 10.0}},
        })
    };
    let distance = simulate(&mission("distance"));
    let time = simulate(&mission("time"));
    for (name, sim) in [("distance", &distance), ("time", &time)] {
        let s = sim.summary();
        assert!(s.reached_goal && !s.collided, "{name}: {s:?}");
        assert!(s.min_clearance_m > 0.0);
    }
    let planned = |sim: &Simulation| sim.plan().metrics.travel_time_s.unwrap();
    let (pd, pt) = (planned(&distance), planned(&time));
    let (sd, st) = (distance.summary().total_time_s, time.summary().total_time_s);
    eprintln!(
        "vortex: planned {pd:.1} s (distance) against {pt:.1} s (time), {:.1} % saved; \
         simulated {sd:.1} s against {st:.1} s, {:.1} % saved; energy {:.1} against {:.1} kJ",
        (pd - pt) / pd * 100.0,
        (sd - st) / sd * 100.0,
        distance.summary().energy_used_kj,
        time.summary().energy_used_kj
    );
    assert!(pt < pd * 0.97, "planned {pt} s against {pd} s");
    assert!(st < sd, "simulated {st} s against {sd} s");
}

/// The current a field holds at a point, computed here from the documented
/// forms (bilinear between cell centres and flat beyond them; Rankine).
fn field_at(field: &CurrentField, p: (f64, f64)) -> (f64, f64) {
    match field {
        CurrentField::Uniform(c) => (c.x, c.y),
        CurrentField::Sampled {
            width,
            height,
            resolution_m,
            x,
            y,
        } => {
            let fx = (p.0 / resolution_m - 0.5).clamp(0.0, (*width - 1) as f64);
            let fy = (p.1 / resolution_m - 0.5).clamp(0.0, (*height - 1) as f64);
            let (i0, j0) = (fx as usize, fy as usize);
            let (i1, j1) = ((i0 + 1).min(width - 1), (j0 + 1).min(height - 1));
            let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
            let at = |v: &[f64]| {
                let row = |j: usize| v[j * width + i0] * (1.0 - tx) + v[j * width + i1] * tx;
                row(j0) * (1.0 - ty) + row(j1) * ty
            };
            (at(x), at(y))
        }
        CurrentField::Vortex {
            center_m,
            max_speed_mps,
            core_radius_m,
            clockwise,
        } => {
            let (dx, dy) = (p.0 - center_m.x, p.1 - center_m.y);
            let r = dx.hypot(dy);
            if r == 0.0 {
                return (0.0, 0.0);
            }
            let speed = max_speed_mps * (r / core_radius_m).min(core_radius_m / r);
            let sign = if *clockwise { 1.0 } else { -1.0 };
            (-dy / r * speed * sign, dx / r * speed * sign)
        }
    }
}

/// The documented step cost minimising time: a step of `l` cells takes
/// `l·r / s`, `s` in the mean of the currents at the two cell centres.
fn step_time_s(field: &CurrentField, r: f64, v: f64, a: (i64, i64), b: (i64, i64)) -> Option<f64> {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let l = dx.hypot(dy);
    let at = |p: (i64, i64)| field_at(field, ((p.0 as f64 + 0.5) * r, (p.1 as f64 + 0.5) * r));
    let (ca, cb) = (at(a), at(b));
    let c = ((ca.0 + cb.0) / 2.0, (ca.1 + cb.1) / 2.0);
    ground_speed(c, (dx / l, dy / l), v).map(|s| l * r / s)
}

/// The least time over classic A*'s moves (8-connected, no corner cut)
/// with the time costs, by the shared oracle.
fn dijkstra_time_s(
    grid: &Grid,
    field: &CurrentField,
    r: f64,
    v: f64,
    s: Cell,
    t: Cell,
) -> Option<f64> {
    let moves = oracle::grid_step(grid, false);
    oracle::least_cost(oracle::xy(s), oracle::xy(t), |a, b| {
        moves(a, b).and_then(|_| step_time_s(field, r, v, a, b))
    })
}

#[test]
fn classic_astar_minimising_time_matches_dijkstra() {
    let mut rng = Rng(0xd1a5);
    let (w, h, r, v) = (40u32, 30u32, 2.0, 1.0);
    let (mut found, mut none) = (0, 0);
    for case in 0..40 {
        let rows: Vec<String> = (0..h)
            .map(|_| {
                (0..w)
                    .map(|_| if rng.range(0.0, 1.0) < 0.2 { '@' } else { '.' })
                    .collect()
            })
            .collect();
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let mut grid = Grid::from_rows_str(&rows).unwrap();
        let start = Cell::new(1, rng.range(0.0, f64::from(h)) as u32);
        let goal = Cell::new(w - 2, rng.range(0.0, f64::from(h)) as u32);
        grid.set_blocked(start, false);
        grid.set_blocked(goal, false);
        // A third of the cases a coarse random sampled field up to 1.1 m/s
        // (some steps impassable), a third a vortex, a third a uniform
        // current up to 1.2 m/s (the heuristic is then the straight line's
        // time; past 1 m/s some goals are out of reach).
        let field = if case % 3 == 2 {
            let (speed, angle) = (rng.range(0.2, 1.2), rng.range(0.0, std::f64::consts::TAU));
            CurrentField::Uniform(nalgebra::Vector2::new(
                speed * angle.cos(),
                speed * angle.sin(),
            ))
        } else if case % 3 == 0 {
            let (fw, fh) = (10usize, 8usize);
            let speed = |rng: &mut Rng| rng.range(-0.8, 0.8);
            CurrentField::Sampled {
                width: fw,
                height: fh,
                resolution_m: 8.0,
                x: (0..fw * fh).map(|_| speed(&mut rng)).collect(),
                y: (0..fw * fh).map(|_| speed(&mut rng)).collect(),
            }
        } else {
            CurrentField::Vortex {
                center_m: Point2::new(rng.range(0.0, 80.0), rng.range(0.0, 60.0)),
                max_speed_mps: rng.range(0.3, 1.2),
                core_radius_m: rng.range(4.0, 20.0),
                clockwise: case % 2 == 1,
            }
        };
        let options = PlanOptions {
            objective: Objective::Time,
            current: Some(Arc::new(field.clone())),
            cruise_speed_mps: v,
            ..PlanOptions::default()
        };
        let problem = PlanProblem::new(&grid, start, goal, r, &options).unwrap();
        let outcome = AStar
            .plan(&problem, &mut Workspace::new(), &Budget::unlimited())
            .unwrap();
        let expected = dijkstra_time_s(&grid, &field, r, v, start, goal);
        match expected {
            None => {
                none += 1;
                assert!(!outcome.found, "case {case}: Dijkstra found nothing");
            }
            Some(best) => {
                found += 1;
                assert!(outcome.found, "case {case}: Dijkstra found {best} s");
                let xy = |c: &Cell| (i64::from(c.x), i64::from(c.y));
                let cost: f64 = outcome
                    .raw_path
                    .windows(2)
                    .map(|p| step_time_s(&field, r, v, xy(&p[0]), xy(&p[1])).unwrap())
                    .sum();
                // The search reads the currents in single precision.
                assert!(
                    (cost - best).abs() <= 1e-6 * best,
                    "case {case}: A* {cost} s, Dijkstra {best} s"
                );
            }
        }
    }
    eprintln!(
        "time objective against Dijkstra: {found} paths equal, {none} without a path in both"
    );
    assert_eq!(found + none, 40);
    assert!(found >= 20 && none >= 1, "{found} paths, {none} without");
}
