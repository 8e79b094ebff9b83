//! `POST /api/v1/simulate` and the scenario routes through the real router,
//! every reply checked against openapi.yaml.

use crate::common;

use auv_planner::api::Config;
use axum::http::{Method, StatusCode};
use common::{assert_conforms, call, test_config, Reply};
use serde_json::{json, Value};

async fn simulate_with(config: Config, body: &str) -> Reply {
    let r = call(config, Method::POST, "/api/v1/simulate", Some(body)).await;
    assert_conforms("/api/v1/simulate", "post", &r);
    r
}

async fn simulate(body: &str) -> Reply {
    simulate_with(test_config(), body).await
}

fn assert_problem(r: &Reply, status: StatusCode, slug: &str, pointer: Option<&str>) {
    assert_eq!(r.status, status, "{:#}", r.body);
    assert_eq!(r.content_type, "application/problem+json");
    assert_eq!(
        r.body["type"],
        format!("urn:auv-planner:problem:{slug}"),
        "{:#}",
        r.body
    );
    assert_eq!(
        r.body.get("pointer").and_then(Value::as_str),
        pointer,
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn a_scenario_runs_to_the_goal() {
    let r = simulate(r#"{"scenario": "paper-30x30-lateral"}"#).await;
    assert_eq!(r.status, StatusCode::OK);
    let b = &r.body;
    assert_eq!(b["reached_goal"], true);
    assert_eq!(b["collided"], false);
    assert_eq!(b["plan"]["planner"], "improved_astar");
    assert_eq!(b["plan"]["found"], true);
    let kinds: Vec<&str> = b["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    for k in ["encounter", "static_added", "replanned", "goal_reached"] {
        assert!(kinds.contains(&k), "no {k} in {kinds:?}");
    }
    assert_eq!(kinds.last(), Some(&"goal_reached"));
    let traj = b["trajectory"].as_array().unwrap();
    assert!(traj.len() > 100);
    let times: Vec<f64> = traj.iter().map(|t| t["t_s"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(b["summary"]["replans"], 1);
    assert_eq!(b["summary"]["total_time_s"], times[times.len() - 1]);
    // The default vehicle, planned for with the default margin.
    assert_eq!(b["parameters"]["vehicle"]["radius_m"], 0.4);
    assert_eq!(b["parameters"]["plan_required_clearance_m"], 0.5);
}

#[tokio::test]
async fn a_custom_mission_with_overrides_and_sampling() {
    let body = json!({
        "grid": {"rows": ["..........", "..........", "..........", "..........", ".........."]},
        "start": {"x": 0, "y": 2}, "goal": {"x": 9, "y": 2},
        "vehicle": {"max_surge_mps": 0.5},
        "obstacles": [{"id": "fish-1", "position_m": {"x": 5.5, "y": 0.2}, "velocity_mps": {"x": 0.0, "y": 0.3}, "radius_m": 0.3}],
        "max_time_s": 120, "sample_every": 5
    });
    let r = simulate(&body.to_string()).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.body["reached_goal"], true);
    let traj = r.body["trajectory"].as_array().unwrap();
    // Every 5th tick of 0.1 s, plus the final one.
    assert!((traj[1]["t_s"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert!(traj
        .iter()
        .all(|t| t["surge_mps"].as_f64().unwrap() <= 0.5 + 1e-12));
    assert_eq!(r.body["parameters"]["vehicle"]["max_surge_mps"], 0.5);
    // Unset vehicle fields keep their defaults.
    assert_eq!(r.body["parameters"]["vehicle"]["radius_m"], 0.4);
}

#[tokio::test]
async fn bad_simulation_requests_name_the_field() {
    let grid = r#""grid": {"rows": ["....", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 1}"#;
    let cases: Vec<(String, StatusCode, &str, &str)> = vec![
        (
            r#"{"scenario": "atlantis"}"#.into(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/scenario",
        ),
        (
            r#"{"start": {"x": 0, "y": 0}}"#.into(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-body",
            "",
        ),
        (
            format!(r#"{{{grid}, "vehicle": {{"radius_m": -1}}}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/vehicle/radius_m",
        ),
        (
            format!(r#"{{{grid}, "vehicle": {{"wings": 2}}}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-body",
            "/vehicle/wings",
        ),
        (
            format!(r#"{{{grid}, "dwa": {{"surge_samples": 1}}}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/dwa/surge_samples",
        ),
        (
            format!(
                r#"{{{grid}, "obstacles": [{{"id": "a", "position_m": {{"x": 1, "y": 1}}, "velocity_mps": {{"x": 0, "y": 0}}, "radius_m": 0.5}}, {{"id": "a", "position_m": {{"x": 2, "y": 1}}, "velocity_mps": {{"x": 0, "y": 0}}, "radius_m": 0.5}}]}}"#
            ),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/obstacles/1/id",
        ),
        (
            format!(
                r#"{{{grid}, "obstacles": [{{"id": "a", "position_m": {{"x": 1, "y": 1}}, "velocity_mps": {{"x": 0, "y": 0}}, "radius_m": 0}}]}}"#
            ),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/obstacles/0/radius_m",
        ),
        (
            format!(
                r#"{{{grid}, "static_events": [{{"at_s": 1, "cells": [{{"x": 9, "y": 0}}]}}]}}"#
            ),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-endpoint",
            "/static_events/0/cells/0",
        ),
        (
            format!(r#"{{{grid}, "max_time_s": 1e6}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/max_time_s",
        ),
        (
            format!(r#"{{{grid}, "dt_s": 0}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/dt_s",
        ),
        (
            format!(r#"{{{grid}, "sample_every": 0}}"#),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            "/sample_every",
        ),
        (
            r#"{"grid": {"rows": ["@..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}}"#
                .into(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-endpoint",
            "/start",
        ),
        (
            r#"{"scenario": "#.into(),
            StatusCode::BAD_REQUEST,
            "malformed-json",
            "/scenario",
        ),
    ];
    for (body, status, slug, pointer) in cases {
        let r = simulate(&body).await;
        assert_problem(&r, status, slug, Some(pointer));
    }
}

#[tokio::test]
async fn limits_on_obstacles_and_time() {
    let body = r#"{"scenario": "paper-30x30-lateral", "obstacles": [
        {"id": "a", "position_m": {"x": 1, "y": 1}, "velocity_mps": {"x": 0, "y": 0}, "radius_m": 0.5},
        {"id": "b", "position_m": {"x": 2, "y": 1}, "velocity_mps": {"x": 0, "y": 0}, "radius_m": 0.5}]}"#;
    let r = simulate_with(
        Config {
            max_obstacles: 1,
            ..test_config()
        },
        body,
    )
    .await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/obstacles"),
    );
    let r = simulate_with(
        Config {
            simulate_deadline_ms: 1,
            ..test_config()
        },
        r#"{"scenario": "paper-30x30-head-on"}"#,
    )
    .await;
    assert_problem(
        &r,
        StatusCode::SERVICE_UNAVAILABLE,
        "deadline-exceeded",
        None,
    );
    // The simulation's deadline names the simulation and how far it got.
    let detail = r.body["detail"].as_str().unwrap();
    assert!(
        detail.starts_with("the simulation exceeded its deadline of 1 ms after")
            || detail.ends_with("1 ms while planning its route, before its first tick")
            || detail.starts_with("the request's deadline of 1 ms passed while decoding the grid")
            || detail.starts_with("the request's deadline of 1 ms passed before a compute thread"),
        "{detail}"
    );
    // A controller heavier than the cost model allows: 101 × 101 samples,
    // 600 roll-out steps, 1 + 2 obstacles = 18.4 million a tick.
    let heavy = r#"{"scenario": "paper-30x30-lateral",
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60, "rollout_dt_s": 0.1},
        "obstacles": [
          {"id": "a", "position_m": {"x": 1, "y": 1}, "velocity_mps": {"x": 0, "y": 0}, "radius_m": 0.5},
          {"id": "b", "position_m": {"x": 2, "y": 1}, "velocity_mps": {"x": 0, "y": 0}, "radius_m": 0.5}]}"#;
    let r = simulate(heavy).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/dwa"),
    );
    let detail = r.body["detail"].as_str().unwrap();
    assert!(
        detail.starts_with("a tick would cost 18361800 roll-out steps"),
        "{detail}"
    );
    assert!(
        detail.contains("more than the limit of 4000000"),
        "{detail}"
    );
    // Ticks within the limit (101 × 101 × 24 × 2 = 489 648), but a hundred
    // of them a simulated second.
    let fine = r#"{"scenario": "paper-30x30-lateral", "dt_s": 0.01,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 6}}"#;
    let r = simulate(fine).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/dwa"),
    );
    assert!(
        r.body["detail"]
            .as_str()
            .unwrap()
            .starts_with("a simulated second would cost 48964800 roll-out steps"),
        "{}",
        r.body["detail"]
    );
}

#[tokio::test]
async fn a_mission_with_no_path_ends_at_once() {
    let body = r#"{"grid": {"rows": [".@.", ".@.", ".@."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 2}}"#;
    let r = simulate(body).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_eq!(r.body["reached_goal"], false);
    assert_eq!(r.body["plan"]["found"], false);
    assert_eq!(r.body["events"][0]["kind"], "no_path");
    assert_eq!(r.body["summary"]["end_reason"], "no_path");
}

#[tokio::test]
async fn scenarios_list_fetch_and_run() {
    let r = call(test_config(), Method::GET, "/api/v1/scenarios", None).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_conforms("/api/v1/scenarios", "get", &r);
    let ids: Vec<String> = r.body["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        ids,
        [
            "paper-20x20",
            "paper-30x30",
            "paper-30x30-lateral",
            "paper-30x30-head-on",
            "overtaking",
            "crossing-port",
            "crossing-starboard",
            "cluttered-field",
            "rooms-and-doors",
            "uniform-current-crossing",
            "vortex",
            "channel-crossing"
        ]
    );
    for id in &ids {
        let r = call(
            test_config(),
            Method::GET,
            &format!("/api/v1/scenarios/{id}"),
            None,
        )
        .await;
        assert_eq!(r.status, StatusCode::OK);
        assert_conforms("/api/v1/scenarios/{id}", "get", &r);
        let run = simulate(&r.body.to_string()).await;
        assert_eq!(run.status, StatusCode::OK);
        assert_eq!(run.body["reached_goal"], true, "{id}");
        assert_eq!(run.body["collided"], false, "{id}");
    }
    let r = call(
        test_config(),
        Method::GET,
        "/api/v1/scenarios/atlantis",
        None,
    )
    .await;
    assert_conforms("/api/v1/scenarios/{id}", "get", &r);
    assert_problem(&r, StatusCode::NOT_FOUND, "not-found", None);
}

/// Found by contract fuzzing: a vehicle that can hardly brake (a surge lag
/// of 9999 s) made each tick's braking check follow 40 000 steps, and a
/// 600 s mission ran for minutes. The check is bounded now: the mission
/// runs to its time limit and is answered well within the deadline.
#[tokio::test]
async fn a_vehicle_that_cannot_brake_does_not_stall_the_simulation() {
    let body = r#"{"grid": {"rows": ["..........", "..........", "..........", "..........", ".........."]},
        "start": {"x": 0, "y": 2}, "goal": {"x": 9, "y": 2}, "max_time_s": 600, "stall_time_s": 3600,
        "vehicle": {"surge_time_constant_s": 9999, "max_surge_accel_mps2": 0.0001}}"#;
    let r = simulate_with(
        Config {
            simulate_deadline_ms: 20_000,
            ..test_config()
        },
        body,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_conforms("/api/v1/simulate", "post", &r);
    assert_eq!(r.body["reached_goal"], false);
    assert!(
        (r.body["summary"]["total_time_s"].as_f64().unwrap() - 600.0).abs() < 0.2,
        "{:#}",
        r.body["summary"]
    );
}

#[tokio::test]
async fn a_trajectory_over_the_sample_bound_is_refused_at_validation() {
    // 3600 s at 0.01 s a tick, every tick sampled: 360 000 samples.
    let body = r#"{"scenario": "crossing-port", "dt_s": 0.01, "max_time_s": 3600}"#;
    let r = simulate(body).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/sample_every"),
    );
    assert_eq!(
        r.body["detail"],
        "the trajectory could hold 360000 samples (max_time_s / dt_s / sample_every), more than \
         the limit of 100000: sample every 4 ticks or more"
    );
    let ok =
        r#"{"scenario": "crossing-port", "dt_s": 0.01, "max_time_s": 3600, "sample_every": 4}"#;
    assert_eq!(simulate(ok).await.status, StatusCode::OK);
}

#[tokio::test]
async fn a_tiny_clearance_cap_is_a_valid_controller() {
    // Found by contract fuzzing: a cap of the smallest positive float
    // (below the floor the controller puts under its plan-relative cap).
    let body = r#"{"grid": {"rows": ["..........", "..........", "..........", "..........", ".........."]},
        "start": {"x": 0, "y": 2}, "goal": {"x": 9, "y": 2},
        "dwa": {"static_clearance_cap_m": 5e-324}, "max_time_s": 60}"#;
    let r = simulate(body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.body);
    assert_eq!(r.body["collided"], false);
}

#[tokio::test]
async fn moving_obstacles_faster_than_the_bound_are_refused() {
    let obstacle = |vx: f64, vy: f64| {
        format!(
            r#"{{"scenario": "overtaking", "obstacles": [{{"id": "fast", "position_m": {{"x": 20, "y": 5}},
            "velocity_mps": {{"x": {vx}, "y": {vy}}}, "radius_m": 0.5}}], "max_time_s": 5}}"#
        )
    };
    // 6 and 8 m/s make 10 m/s: at the bound, accepted.
    let r = simulate(&obstacle(6.0, 8.0)).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let r = simulate(&obstacle(6.0, 8.1)).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/obstacles/0/velocity_mps"),
    );
    assert!(
        r.body["detail"]
            .as_str()
            .unwrap()
            .contains("faster than the limit of 10 m/s"),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn a_mission_may_start_and_end_at_map_frame_points() {
    // The 40×20 open scenario at 1 m: (2.5 m, 9.5 m) east/north of the
    // south-west corner is column 2, row 20 − 1 − 9 = 10.
    let r = simulate(
        r#"{"scenario": "overtaking", "obstacles": [], "start": {"x_m": 2.5, "y_m": 9.5},
            "goal": {"x_m": 37.2, "y_m": 9.9}, "max_time_s": 120}"#,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let path = r.body["plan"]["path"].as_array().unwrap();
    assert_eq!(path[0], serde_json::json!({"x": 2, "y": 10}));
    assert_eq!(path.last().unwrap(), &serde_json::json!({"x": 37, "y": 10}));
    assert_eq!(r.body["summary"]["reached_goal"], true);
    // A point on a blocked cell names the point and the cell: (3.5, 16.5) is row 3, column 3.
    let r = simulate(r#"{"scenario": "overtaking", "start": {"x_m": 3.5, "y_m": 16.5}}"#).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-endpoint",
        Some("/start"),
    );
    assert_eq!(
        r.body["detail"],
        "start (3.5 m, 16.5 m) falls on cell (3, 3), which is blocked"
    );
}

#[tokio::test]
async fn options_a_simulation_takes_from_its_vehicle_are_refused_with_where_to_set_them() {
    for (option, value, own) in [
        ("vehicle_radius_m", 0.5, "radius_m"),
        ("cruise_speed_mps", 1.5, "max_surge_mps"),
        ("hotel_power_w", 80.0, "hotel_power_w"),
        ("drag_power_w_at_1mps", 40.0, "drag_power_w_at_1mps"),
    ] {
        let body = json!({"scenario": "paper-20x20", "options": {option: value}});
        let r = simulate(&body.to_string()).await;
        let pointer = format!("/options/{option}");
        assert_problem(
            &r,
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            Some(&pointer),
        );
        let detail = r.body["detail"].as_str().unwrap();
        assert!(
            detail.contains(&format!("set /vehicle/{own} instead")),
            "{detail}"
        );
    }
}
