//! Ocean currents in the simulation: the vehicle drifts with the water,
//! crabs to hold its track, arrives when the closed form says, and bad
//! fields are refused with pointers.

use crate::common;

use auv_planner::sim::Simulation;
use auv_planner::wire::{Limits, SimRequest};
use axum::http::{Method, StatusCode};
use common::{call, post_conforming, test_config};
use serde_json::{json, Value};

const LIMITS: Limits = Limits { max_cells: 1 << 20 };

/// An open `w × h` map at 1 m, start and goal on the middle row.
fn open_water(w: usize, h: usize, current: Value) -> Value {
    let rows: Vec<String> = (0..h).map(|_| ".".repeat(w)).collect();
    json!({
        "grid": {"rows": rows},
        "start": {"x": 2, "y": h / 2},
        "goal": {"x": w - 3, "y": h / 2},
        "start_heading_rad": 0.0,
        "max_time_s": 900,
        "current": current,
    })
}

fn run(body: &Value) -> Simulation {
    let request: SimRequest = serde_json::from_value(body.clone()).unwrap();
    let mut sim = Simulation::new(request.validate(&LIMITS, 64).expect("valid request"));
    sim.run();
    sim
}

#[test]
fn a_cross_current_is_crabbed_through_and_the_track_holds() {
    // 0.3 m/s across a 1 m/s vehicle's track, on a 120 m run.
    let sim = run(&open_water(
        124,
        30,
        json!({"uniform": {"x": 0.0, "y": 0.3}}),
    ));
    let s = sim.summary();
    assert!(s.reached_goal, "{s:?}");
    assert!(!s.collided);
    // The bow points up-current (negative y) to hold the track.
    let mid = &sim.trajectory()[sim.trajectory().len() / 2];
    assert!(mid.heading_rad < -0.2, "heading {}", mid.heading_rad);
    // Crabbing keeps the vehicle within half a metre of its path.
    assert!(
        s.max_cross_track_error_m < 0.5,
        "{}",
        s.max_cross_track_error_m
    );
}

#[test]
fn with_and_against_the_current_the_mission_takes_the_closed_form_time() {
    let still = run(&open_water(
        124,
        20,
        json!({"uniform": {"x": 0.0, "y": 0.0}}),
    ));
    let still_s = still.summary().total_time_s;
    // d / V plus the lag of accelerating and stopping, measured here.
    let d = 119.0;
    let lag_s = still_s - d / 1.0;
    assert!(lag_s > 0.0 && lag_s < 20.0, "{lag_s}");
    for c in [0.3, -0.3, 0.5, -0.5] {
        let sim = run(&open_water(124, 20, json!({"uniform": {"x": c, "y": 0.0}})));
        let s = sim.summary();
        assert!(s.reached_goal, "{c}: {s:?}");
        // Over ground the vehicle makes V + c; the lag scales with 1/(V + c) too.
        let expected = (d + lag_s * 1.0) / (1.0 + c);
        let rel = (s.total_time_s - expected).abs() / expected;
        eprintln!(
            "current {c:+} m/s: {:.1} s, closed form {expected:.1} s ({:.1} %)",
            s.total_time_s,
            rel * 100.0
        );
        assert!(rel < 0.05, "{c}: {} s against {expected} s", s.total_time_s);
    }
}

#[test]
fn a_vortex_mission_reaches_the_goal_without_collision_and_runs_the_same_twice() {
    let rows: Vec<String> = (0..40)
        .map(|y| {
            (0..60)
                .map(|x| {
                    if (28..32).contains(&x) && (12..28).contains(&y) {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let body = json!({
        "grid": {"rows": rows},
        "start": {"x": 3, "y": 20},
        "goal": {"x": 56, "y": 20},
        "max_time_s": 900,
        "current": {"vortex": {"center_m": {"x": 30.0, "y": 20.0}, "max_speed_mps": 0.4, "core_radius_m": 8.0}},
    });
    let a = run(&body);
    let s = a.summary();
    assert!(s.reached_goal && !s.collided, "{s:?}");
    let b = run(&body);
    assert_eq!(a.trajectory(), b.trajectory());
}

#[tokio::test]
async fn bad_current_fields_are_refused_with_pointers() {
    let cases = [
        (
            json!({"uniform": {"x": 9.0, "y": 0.0}}),
            "/current/uniform/x",
        ),
        (json!({"uniform": {"x": 4.0, "y": 4.0}}), "/current/uniform"),
        (
            json!({"uniform": {"east": 0.1, "north": 0.2}}),
            "/current/uniform",
        ),
        (json!({"uniform": {"x": 0.1}}), "/current/uniform"),
        (
            json!({"uniform": {"x": 0.1, "y": 0.0}, "vortex": {"center_m": {"x": 1.0, "y": 1.0}, "max_speed_mps": 1.0, "core_radius_m": 1.0}}),
            "/current",
        ),
        (
            json!({"grid": {"width": 2, "height": 2, "resolution_m": 5.0, "x": [0.0, 0.0, 0.0], "y": [0.0, 0.0, 0.0, 0.0]}}),
            "/current/grid/x",
        ),
        (
            json!({"grid": {"width": 0, "height": 2, "resolution_m": 5.0, "x": [], "y": []}}),
            "/current/grid/width",
        ),
        (
            json!({"grid": {"width": 2, "height": 2, "resolution_m": 1.0, "x": [0.0, 0.0, 0.0, 0.0], "y": [0.0, 0.0, 0.0, 0.0]}}),
            "/current/grid",
        ),
        (
            json!({"grid": {"width": 2, "height": 2, "resolution_m": 50.0, "x": [0.0, 0.0, 0.0, 7.0], "y": [0.0, 0.0, 0.0, 0.0]}}),
            "/current/grid/x/3",
        ),
        (
            json!({"vortex": {"center_m": {"x": 1.0, "y": 1.0}, "max_speed_mps": 1.0, "core_radius_m": 0.0}}),
            "/current/vortex/core_radius_m",
        ),
    ];
    for (current, pointer) in cases {
        let body = open_water(20, 10, current.clone());
        let r = post_conforming("/api/v1/simulate", &body).await;
        assert_eq!(
            r.status,
            StatusCode::UNPROCESSABLE_ENTITY,
            "{current}: {:#}",
            r.body
        );
        assert_eq!(r.body["pointer"], pointer, "{current}: {:#}", r.body);
    }
    // A field that does not cover the map says which part it misses.
    let body = open_water(
        20,
        10,
        json!({"grid": {"width": 2, "height": 2, "resolution_m": 5.0, "x": [0.0, 0.0, 0.0, 0.0], "y": [0.0, 0.0, 0.0, 0.0]}}),
    );
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/simulate",
        Some(&body.to_string()),
    )
    .await;
    assert!(
        r.body["detail"]
            .as_str()
            .unwrap()
            .contains("the columns beyond x = 10 m"),
        "{:#}",
        r.body
    );
}
