//! The REST API through the real router: answers, problem documents for
//! every kind of bad input, and conformance of every reply to openapi.yaml.

use crate::common;

use auv_planner::api::Config;
use axum::http::{Method, StatusCode};
use common::{assert_conforms, assert_schema, call, comb_request, test_config, Reply};
use serde_json::{json, Value};

const EXAMPLE: &str = r#"{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}"#;

async fn plan(body: &str) -> Reply {
    let r = call(test_config(), Method::POST, "/api/v1/plan", Some(body)).await;
    assert_conforms("/api/v1/plan", "post", &r);
    r
}

/// Asserts a problem document with this status, type slug and pointer.
fn assert_problem(r: &Reply, status: StatusCode, slug: &str, pointer: Option<&str>) {
    assert_eq!(r.status, status, "{:#}", r.body);
    assert_eq!(r.content_type, "application/problem+json");
    assert_eq!(r.body["status"], status.as_u16());
    assert_eq!(
        r.body["type"],
        format!("urn:auv-planner:problem:{slug}"),
        "{:#}",
        r.body
    );
    assert!(!r.body["detail"].as_str().unwrap().is_empty());
    assert_eq!(
        r.body.get("pointer").and_then(Value::as_str),
        pointer,
        "{:#}",
        r.body
    );
    assert_schema("Problem", &r.body);
}

#[tokio::test]
async fn documented_example_plans_with_both_planners() {
    let r = plan(EXAMPLE).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_eq!(r.content_type, "application/json");
    assert_eq!(
        r.body["grid"],
        json!({"width": 5, "height": 2, "obstacle_rate": 0.1})
    );
    let results = r.body["results"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    let (a, b) = (&results[0], &results[1]);
    assert_eq!(a["planner"], "astar");
    assert_eq!(b["planner"], "improved_astar");
    for res in results {
        assert_eq!(res["found"], true);
        assert_eq!(res["raw_path"][0], json!({"x": 0, "y": 0}));
        let m = &res["metrics"];
        assert!((m["raw_path_length_m"].as_f64().unwrap() - (3.0 + 2f64.sqrt())).abs() < 1e-9);
        assert_eq!(m["obstacle_rate"], 0.1);
    }
    // Classic: raw, one diagonal; improved: smoothed into one straight segment.
    assert_eq!(a["path"], a["raw_path"]);
    assert_eq!(a["metrics"]["heuristic_weight"], 1.0);
    assert_eq!(b["path"], json!([{"x": 0, "y": 0}, {"x": 4, "y": 1}]));
    assert_eq!(b["metrics"]["turning_points"], 0);
    assert!((b["metrics"]["path_length_m"].as_f64().unwrap() - 17f64.sqrt()).abs() < 1e-9);
    assert!(
        (b["metrics"]["heuristic_weight"].as_f64().unwrap() - (1.0 - 0.1f64.ln())).abs() < 1e-12
    );
}

#[tokio::test]
async fn resolution_scales_lengths_and_planners_select() {
    let body = r#"{"grid": {"rows": ["....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 0},
                   "resolution_m": 2.5, "planners": ["improved_astar"], "options": {"smoothing": false}}"#;
    let r = plan(body).await;
    assert_eq!(r.status, StatusCode::OK);
    let results = r.body["results"].as_array().unwrap();
    assert_eq!(results.len(), 1);
    assert_eq!(results[0]["metrics"]["path_length_m"], 10.0);
    assert_eq!(
        results[0]["path"].as_array().unwrap().len(),
        5,
        "smoothing off keeps every cell"
    );
}

#[tokio::test]
async fn occupancy_and_movingai_forms() {
    let occ = r#"{"grid": {"occupancy": {"width": 3, "height": 2, "data": [0, 100, 0, 0, -1, 0], "unknown_is_free": true}},
                  "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "planners": ["astar"]}"#;
    let r = plan(occ).await;
    assert_eq!(r.status, StatusCode::OK);
    // Around the blocked (1, 0): down, across (1, 1), up — no corner cutting: 1 + 1 + 1 + 1.
    assert_eq!(r.body["results"][0]["metrics"]["raw_path_length_m"], 4.0);
    let text = "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n...\r\n.@.\r\n";
    let body =
        json!({"grid": {"movingai": text}, "start": {"x": 0, "y": 1}, "goal": {"x": 2, "y": 1}})
            .to_string();
    let r = plan(&body).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_eq!(r.body["grid"]["height"], 2);
    assert_eq!(r.body["results"][0]["metrics"]["raw_path_length_m"], 4.0);
}

#[tokio::test]
async fn no_path_is_found_false_with_status_200() {
    let body = r#"{"grid": {"rows": [".@.", ".@.", ".@."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 2}}"#;
    let r = plan(body).await;
    assert_eq!(r.status, StatusCode::OK);
    for res in r.body["results"].as_array().unwrap() {
        assert_eq!(res["found"], false);
        assert_eq!(res["path"], json!([]));
        assert_eq!(res["raw_path"], json!([]));
        assert_eq!(res["metrics"]["expanded_nodes"], 0);
    }
}

#[tokio::test]
async fn malformed_json_is_400() {
    // Truncated: the pointer names where the document broke off.
    let r = plan(r#"{"grid": {"rows": [".."]}, "start": "#).await;
    assert_problem(
        &r,
        StatusCode::BAD_REQUEST,
        "malformed-json",
        Some("/start"),
    );
    let r = plan("not json").await;
    assert_problem(&r, StatusCode::BAD_REQUEST, "malformed-json", Some(""));
    let r = plan(&format!("{EXAMPLE} trailing")).await;
    assert_problem(&r, StatusCode::BAD_REQUEST, "malformed-json", Some(""));
}

#[tokio::test]
async fn invalid_content_is_422_with_a_pointer() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{"grid": {"rows": ["...", ".."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/rows/1",
        ),
        (
            r#"{"grid": {"rows": ["...", ".x."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/rows/1",
        ),
        (
            r#"{"grid": {"rows": []}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/rows",
        ),
        (
            r#"{"grid": {"rows": ["..."], "movingai": "x"}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 3, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-endpoint",
            "/start",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": -1, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-endpoint",
            "/start",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 0, "y": 1}}"#,
            "invalid-endpoint",
            "/goal",
        ),
        (
            r#"{"grid": {"rows": ["@.."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-endpoint",
            "/start",
        ),
        (
            r#"{"grid": {"rows": ["..@"]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}}"#,
            "invalid-endpoint",
            "/goal",
        ),
        (
            r#"{"grid": {"occupancy": {"width": 2, "height": 2, "data": [0, 0, 0]}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/occupancy/data",
        ),
        (
            r#"{"grid": {"occupancy": {"width": 2, "height": 1, "data": [0, 250]}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/occupancy/data/1",
        ),
        (
            r#"{"grid": {"movingai": "type octile\nheight 1\nwidth 2\nmap\n.\n"}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
            "invalid-grid",
            "/grid/movingai",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "planners": ["astar", "theta"]}"#,
            "invalid-body",
            "/planners/1",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "planners": []}"#,
            "invalid-option",
            "/planners",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "planners": ["astar", "astar"]}"#,
            "invalid-option",
            "/planners/1",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "resolution_m": 1e999}"#,
            "invalid-option",
            "/resolution_m",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "resolution_m": -2}"#,
            "invalid-option",
            "/resolution_m",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "options": {"heuristic_weight": -1}}"#,
            "invalid-option",
            "/options/heuristic_weight",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "options": {"clearance_m": 40}}"#,
            "invalid-option",
            "/options/clearance_m",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "options": {"min_obstacle_rate": 0}}"#,
            "invalid-option",
            "/options/min_obstacle_rate",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "options": {"heuristic": "manhattan"}}"#,
            "invalid-body",
            "/options/heuristic",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}, "options": {"smoothnig": true}}"#,
            "invalid-body",
            "/options/smoothnig",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": "1", "y": 0}}"#,
            "invalid-body",
            "/goal/x",
        ),
        (
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}}"#,
            "invalid-body",
            "",
        ),
        (r#"[1, 2]"#, "invalid-body", ""),
    ];
    for &(body, slug, pointer) in cases {
        let r = plan(body).await;
        assert_problem(&r, StatusCode::UNPROCESSABLE_ENTITY, slug, Some(pointer));
    }
}

#[tokio::test]
async fn limits_answer_413_and_422() {
    let config = Config {
        max_body_bytes: 64,
        ..test_config()
    };
    let r = call(
        config,
        Method::POST,
        "/api/v1/plan",
        Some(&format!("{EXAMPLE}{}", " ".repeat(64))),
    )
    .await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_problem(&r, StatusCode::PAYLOAD_TOO_LARGE, "body-too-large", None);

    let config = Config {
        max_grid_cells: 9,
        ..test_config()
    };
    let r = call(config, Method::POST, "/api/v1/plan", Some(EXAMPLE)).await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "grid-too-large",
        Some("/grid/rows"),
    );
}

#[tokio::test]
async fn a_plan_past_its_deadline_is_cancelled_with_503() {
    // Large enough that A* needs far more than 1 ms.
    let body = comb_request(600);
    let config = Config {
        plan_deadline_ms: 1,
        ..test_config()
    };
    let r = call(config, Method::POST, "/api/v1/plan", Some(&body)).await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_problem(
        &r,
        StatusCode::SERVICE_UNAVAILABLE,
        "deadline-exceeded",
        None,
    );
    assert!(
        r.body["detail"].as_str().unwrap().contains("1 ms"),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn wrong_media_type_route_and_method() {
    let app = auv_planner::api::router(auv_planner::api::AppState::new(test_config()));
    use http_body_util::BodyExt;
    use tower::ServiceExt;
    let req = axum::http::Request::post("/api/v1/plan")
        .header("content-type", "application/x-www-form-urlencoded")
        .body(axum::body::Body::from(EXAMPLE))
        .unwrap();
    let res = app.oneshot(req).await.unwrap();
    let status = res.status();
    let content_type = res.headers()["content-type"].to_str().unwrap().to_string();
    let body: Value =
        serde_json::from_slice(&res.into_body().collect().await.unwrap().to_bytes()).unwrap();
    let r = Reply {
        status,
        content_type,
        body,
    };
    assert_conforms("/api/v1/plan", "post", &r);
    assert_problem(
        &r,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "unsupported-media-type",
        None,
    );
    // No Content-Type at all is not taken as JSON either.
    let app = auv_planner::api::router(auv_planner::api::AppState::new(test_config()));
    let req = axum::http::Request::post("/api/v1/plan")
        .body(axum::body::Body::from(EXAMPLE))
        .unwrap();
    let res = app.oneshot(req).await.unwrap();
    assert_eq!(res.status(), StatusCode::UNSUPPORTED_MEDIA_TYPE);
    let body: Value =
        serde_json::from_slice(&res.into_body().collect().await.unwrap().to_bytes()).unwrap();
    assert!(
        body["detail"].as_str().unwrap().ends_with("(got none)"),
        "{body}"
    );

    let r = call(test_config(), Method::GET, "/api/v2/plan", None).await;
    assert_problem(&r, StatusCode::NOT_FOUND, "not-found", None);
    let r = call(test_config(), Method::GET, "/api/v1/plan", None).await;
    assert_problem(
        &r,
        StatusCode::METHOD_NOT_ALLOWED,
        "method-not-allowed",
        None,
    );
}

#[tokio::test]
async fn health_and_readiness() {
    let r = call(test_config(), Method::GET, "/healthz", None).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_conforms("/healthz", "get", &r);
    let r = call(
        Config {
            max_concurrent_plans: 3,
            ..test_config()
        },
        Method::GET,
        "/readyz",
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK);
    assert_conforms("/readyz", "get", &r);
    assert_eq!(r.body["compute_threads"], 3);
    assert_eq!(r.body["compute_queue_max"], 256);
    assert_eq!(r.body["compute_queued"], 0);
}

#[tokio::test]
async fn presets_list_fetch_and_plan() {
    let r = call(test_config(), Method::GET, "/api/v1/presets", None).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_conforms("/api/v1/presets", "get", &r);
    let names: Vec<&str> = r.body["presets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["paper-20x20", "paper-30x30"]);
    for name in names {
        let r = call(
            test_config(),
            Method::GET,
            &format!("/api/v1/presets/{name}"),
            None,
        )
        .await;
        assert_eq!(r.status, StatusCode::OK);
        assert_conforms("/api/v1/presets/{name}", "get", &r);
        let planned = plan(&r.body.to_string()).await;
        assert_eq!(planned.status, StatusCode::OK);
        for res in planned.body["results"].as_array().unwrap() {
            assert_eq!(res["found"], true, "{name}");
        }
    }
    let r = call(
        test_config(),
        Method::GET,
        "/api/v1/presets/paper-99x99",
        None,
    )
    .await;
    assert_conforms("/api/v1/presets/{name}", "get", &r);
    assert_problem(&r, StatusCode::NOT_FOUND, "not-found", None);
}

#[tokio::test]
async fn plans_over_a_real_socket() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(auv_planner::api::serve(
        listener,
        auv_planner::api::AppState::new(test_config()),
        async move {
            let _ = stop_rx.await;
        },
    ));
    let client = reqwest::Client::new();
    let res = client
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(EXAMPLE)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
    let body: Value = res.json().await.unwrap();
    assert_eq!(
        body["results"][1]["path"],
        json!([{"x": 0, "y": 0}, {"x": 4, "y": 1}])
    );
    let res = client
        .get(format!("http://{addr}/healthz"))
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
    stop_tx.send(()).unwrap();
    server.await.unwrap().unwrap();
}

#[tokio::test]
async fn work_past_the_queue_is_shed_with_503_and_retry_after() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let config = Config {
        max_concurrent_plans: 1,
        max_queued_plans: 1,
        ..test_config()
    };
    let server = tokio::spawn(auv_planner::api::serve(
        listener,
        auv_planner::api::AppState::new(config),
        async move {
            let _ = stop_rx.await;
        },
    ));
    let client = reqwest::Client::new();
    let url = format!("http://{addr}/api/v1/plan");
    // A plan that keeps the thread for a few hundred milliseconds, far
    // longer than the burst takes to arrive.
    let slow = comb_request(1200);
    // Twelve slow plans at once: one computes, one waits, the rest are shed.
    let replies = futures_util::future::join_all((0..12).map(|_| {
        client
            .post(&url)
            .header("content-type", "application/json")
            .body(slow.clone())
            .send()
    }))
    .await;
    let (mut ok, mut shed) = (0, 0);
    for reply in replies {
        let reply = reply.unwrap();
        match reply.status().as_u16() {
            200 => ok += 1,
            503 => {
                assert_eq!(reply.headers()["retry-after"], "1");
                assert_eq!(reply.headers()["content-type"], "application/problem+json");
                let body: Value = reply.json().await.unwrap();
                assert_eq!(
                    body["type"], "urn:auv-planner:problem:overloaded",
                    "{body:#}"
                );
                assert_schema("Problem", &body);
                shed += 1;
            }
            other => panic!("unexpected status {other}"),
        }
    }
    assert_eq!(
        (ok, shed),
        (2, 10),
        "one thread and a queue of one answer two of a burst of 12"
    );
    // After the burst the service answers at once.
    let res = client
        .post(&url)
        .header("content-type", "application/json")
        .body(EXAMPLE)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
    stop_tx.send(()).unwrap();
    server.await.unwrap().unwrap();
}

#[test]
fn the_contract_check_catches_drift() {
    // A field the spec does not know, a missing one, a wrong type: each must fail.
    let end = json!({"x": 0, "y": 0, "x_m": 0.5, "y_m": 0.5, "moved_m": 0.0});
    let good = json!({"grid": {"width": 1, "height": 1, "obstacle_rate": 0.0}, "start": end, "goal": end, "results": []});
    assert_schema("PlanResponse", &good);
    for bad in [
        json!({"grid": {"width": 1, "height": 1, "obstacle_rate": 0.0}, "start": end, "goal": end, "results": [], "extra": 1}),
        json!({"grid": {"width": 1, "height": 1}, "start": end, "goal": end, "results": []}),
        json!({"grid": {"width": "1", "height": 1, "obstacle_rate": 0.0}, "start": end, "goal": end, "results": []}),
        json!({"grid": {"width": 1, "height": 1, "obstacle_rate": 0.0}, "start": end, "results": []}),
    ] {
        let outcome = std::panic::catch_unwind(|| assert_schema("PlanResponse", &bad));
        assert!(outcome.is_err(), "{bad} passed the contract check");
    }
    let undocumented = Reply {
        status: StatusCode::IM_A_TEAPOT,
        content_type: "application/json".into(),
        body: json!({}),
    };
    assert!(
        std::panic::catch_unwind(|| assert_conforms("/api/v1/plan", "post", &undocumented))
            .is_err()
    );
}

#[tokio::test]
async fn expanded_cells_on_request() {
    let body = r#"{"grid": {"rows": ["........", "...@@...", "........"]}, "start": {"x": 0, "y": 1}, "goal": {"x": 7, "y": 1},
                   "options": {"return_expanded": true}}"#;
    let r = plan(body).await;
    assert_eq!(r.status, StatusCode::OK);
    for res in r.body["results"].as_array().unwrap() {
        let cells = res["expanded"].as_array().expect("expanded cells");
        if res["metrics"]["fallback_used"] == false {
            assert_eq!(
                cells.len() as u64,
                res["metrics"]["expanded_nodes"].as_u64().unwrap()
            );
        }
        assert!(
            cells.contains(&json!({"x": 0, "y": 1})),
            "the start is expanded"
        );
        assert!(
            !cells.contains(&json!({"x": 3, "y": 1})),
            "a blocked cell is never expanded"
        );
    }
    // Not asked: not sent.
    let r = plan(EXAMPLE).await;
    assert!(r.body["results"][0].get("expanded").is_none());
}

#[tokio::test]
async fn start_on_the_goal_is_a_path_of_length_zero() {
    let body = r#"{"grid": {"rows": ["....", "...."]}, "start": {"x": 1, "y": 1}, "goal": {"x": 1, "y": 1}}"#;
    let r = call(test_config(), Method::POST, "/api/v1/plan", Some(body)).await;
    assert_eq!(r.status, StatusCode::OK);
    for result in r.body["results"].as_array().unwrap() {
        assert_eq!(result["found"], true);
        for key in ["raw_path_length_m", "path_length_m"] {
            let v = result["metrics"][key].as_f64().unwrap();
            // Zero, not the -0.0 an empty float sum gives.
            assert!(v == 0.0 && v.is_sign_positive(), "{key}: {v}");
        }
    }
}

#[tokio::test]
async fn an_answer_over_the_response_bound_is_refused_with_the_reason() {
    // A serpentine of 1000 rows: walls on every other row, each with its gap
    // at the other end, so each planner's raw path visits about half a
    // million cells (more than 2 000 000 points in all with both planners' paths).
    let (w, h) = (2000usize, 1000usize);
    let rows: Vec<String> = (0..h)
        .map(|y| {
            if y % 2 == 0 {
                ".".repeat(w)
            } else if y % 4 == 1 {
                format!("{}.", "@".repeat(w - 1))
            } else {
                format!(".{}", "@".repeat(w - 1))
            }
        })
        .collect();
    let body = json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": 0, "y": h - 2},
        "options": {"return_expanded": true}});
    let config = Config {
        max_grid_cells: (w * h) as u64,
        plan_deadline_ms: 60_000,
        ..test_config()
    };
    let r = call(
        config.clone(),
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "response-too-large",
        Some("/options/return_expanded"),
    );
    let detail = r.body["detail"].as_str().unwrap();
    assert!(
        detail.contains("more than the limit of 2000000"),
        "{detail}"
    );
    assert!(
        detail.ends_with("plan without return_expanded, or with one planner"),
        "{detail}"
    );
    // One planner, no expanded cells: within the bound, planned.
    let body = json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": 0, "y": h - 2},
        "planners": ["improved_astar"]});
    let r = call(
        config,
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK);
    let raw = r.body["results"][0]["raw_path"].as_array().unwrap().len();
    assert!(raw > 999_000, "{raw}");
}

#[tokio::test]
async fn jump_point_search_on_request_matches_classic_astar() {
    // A 60×40 map with walls and gaps: every planner asked for, in order.
    let rows: Vec<String> = (0..40)
        .map(|y| {
            (0..60)
                .map(|x| {
                    let wall = (x % 12 == 6 && y % 15 != 3) || (y % 10 == 5 && x % 17 == 2);
                    if wall {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let body = json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": 59, "y": 39},
        "resolution_m": 2.0, "planners": ["jps", "astar"], "options": {"return_expanded": true}});
    let r = plan(&body.to_string()).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let (jps, astar) = (&r.body["results"][0], &r.body["results"][1]);
    assert_eq!(
        (jps["planner"].as_str(), astar["planner"].as_str()),
        (Some("jps"), Some("astar"))
    );
    assert_eq!(jps["found"], true);
    let length = |v: &Value| v["metrics"]["raw_path_length_m"].as_f64().unwrap();
    assert!(
        (length(jps) - length(astar)).abs() < 1e-9,
        "{} against {}",
        length(jps),
        length(astar)
    );
    // The raw path is every cell, start to goal; the expanded cells are the jump points.
    let raw = jps["raw_path"].as_array().unwrap();
    assert_eq!(
        (raw.first().unwrap(), raw.last().unwrap()),
        (&json!({"x": 0, "y": 0}), &json!({"x": 59, "y": 39}))
    );
    let expanded = jps["expanded"].as_array().unwrap().len() as u64;
    assert_eq!(jps["metrics"]["expanded_nodes"].as_u64(), Some(expanded));
    assert!(
        expanded * 4 < astar["metrics"]["expanded_nodes"].as_u64().unwrap(),
        "{expanded}"
    );
}

#[tokio::test]
async fn planners_refuse_options_they_cannot_honour_and_unknown_names() {
    for (option, value) in [
        ("vehicle_radius_m", json!(0.4)),
        ("safety_margin_m", json!(0.2)),
        ("clearance_weight", json!(1.0)),
    ] {
        let body = json!({"grid": {"rows": ["....", "....", "...."]}, "start": {"x": 1, "y": 1},
            "goal": {"x": 2, "y": 1}, "planners": ["astar", "jps"], "options": {option: value}});
        let r = plan(&body.to_string()).await;
        assert_problem(
            &r,
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            Some(&format!("/options/{option}")),
        );
        assert!(
            r.body["detail"].as_str().unwrap().starts_with("jps "),
            "{:#}",
            r.body
        );
    }
    let r = plan(r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "planners": ["dijkstra"]}"#).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-body",
        Some("/planners/0"),
    );
    assert!(
        r.body["detail"].as_str().unwrap().starts_with(
            r#"unknown planner "dijkstra"; planners are astar, improved_astar, jps, theta_star"#
        ),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn a_planner_s_own_option_needs_its_planner() {
    let grid = r#""grid": {"rows": ["....", "....", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 2}"#;
    for (planners, option, value, detail) in [
        (
            r#"["jps", "theta_star"]"#,
            "allow_corner_cutting",
            "true",
            "allow_corner_cutting is an option of astar, which this request does not run (it runs jps, theta_star)",
        ),
        (
            r#"["astar"]"#,
            "heuristic_weight",
            "2.0",
            "heuristic_weight is an option of improved_astar, which this request does not run (it runs astar)",
        ),
        (
            r#"["astar", "jps"]"#,
            "min_obstacle_rate",
            "0.2",
            "min_obstacle_rate is an option of improved_astar, which this request does not run (it runs astar, jps)",
        ),
    ] {
        let body = format!(r#"{{{grid}, "planners": {planners}, "options": {{"{option}": {value}}}}}"#);
        let r = plan(&body).await;
        assert_problem(
            &r,
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-option",
            Some(&format!("/options/{option}")),
        );
        assert_eq!(r.body["detail"], detail, "{body}");
    }
    // With its planner among the others, the option is that planner's alone:
    // classic A* cuts the corner, JPS beside it does not.
    let body = json!({"grid": {"rows": ["..", ".@"]}, "start": {"x": 1, "y": 0}, "goal": {"x": 0, "y": 1},
        "planners": ["astar", "jps"], "options": {"allow_corner_cutting": true}});
    let r = plan(&body.to_string()).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let lengths: Vec<f64> = r.body["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["metrics"]["raw_path_length_m"].as_f64().unwrap())
        .collect();
    assert_eq!(lengths, [2f64.sqrt(), 2.0]);
    // The list of planners says whose option is whose.
    let r = call(test_config(), Method::GET, "/api/v1/planners", None).await;
    assert_conforms("/api/v1/planners", "get", &r);
    let owners: Vec<(String, Vec<String>)> = r.body["planners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let options = p["options"].as_array().unwrap();
            (
                p["name"].as_str().unwrap().to_string(),
                options
                    .iter()
                    .map(|o| o.as_str().unwrap().to_string())
                    .collect(),
            )
        })
        .collect();
    let expected: Vec<(String, Vec<String>)> = [
        ("astar", vec!["allow_corner_cutting"]),
        (
            "improved_astar",
            vec![
                "heuristic_weight",
                "min_obstacle_rate",
                "whole_map_obstacle_rate",
            ],
        ),
        ("jps", vec![]),
        ("theta_star", vec![]),
    ]
    .into_iter()
    .map(|(n, o)| (n.to_string(), o.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(owners, expected);
}

#[tokio::test]
async fn the_served_contract_lists_every_registered_planner_and_its_options() {
    let r = call(test_config(), Method::GET, "/openapi.json", None).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_eq!(&r.body, common::openapi());
    let schemas = &r.body["components"]["schemas"];
    let documented: Vec<&str> = schemas["PlannerKind"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let registered: Vec<&str> = auv_planner::plan::PlannerKind::all()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(documented, registered);
    // Every option a planner owns is in the schema with its bounds, so a
    // conforming client can send it.
    for kind in auv_planner::plan::PlannerKind::all() {
        for option in kind.planner().own_options() {
            let schema = &schemas["Options"]["properties"][option.name];
            assert!(schema.is_object(), "{} is not documented", option.name);
        }
    }
    assert_eq!(
        schemas["Options"]["properties"]["heuristic_weight"]["maximum"],
        1000.0
    );
}

#[tokio::test]
async fn theta_star_keeps_the_hull_clear_and_cuts_the_grid_corners() {
    // Open water with two islands; a hull of 0.6 m and a 0.2 m margin on 1 m cells.
    let rows: Vec<String> = (0..30)
        .map(|y| {
            (0..40)
                .map(|x| {
                    let island = ((10..14).contains(&x) && (5..22).contains(&y))
                        || ((24..28).contains(&x) && (9..30).contains(&y));
                    if island {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let body = json!({"grid": {"rows": rows}, "start": {"x": 2, "y": 27}, "goal": {"x": 37, "y": 2},
        "planners": ["theta_star", "astar"],
        "options": {"vehicle_radius_m": 0.6, "safety_margin_m": 0.2}});
    let r = plan(&body.to_string()).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let (theta, astar) = (&r.body["results"][0], &r.body["results"][1]);
    assert_eq!(
        (theta["found"].as_bool(), astar["found"].as_bool()),
        (Some(true), Some(true))
    );
    let clearance = theta["metrics"]["min_clearance_m"].as_f64().unwrap();
    assert!(clearance >= 0.8 - 1e-9, "{clearance}");
    let (t, a) = (
        theta["metrics"]["path_length_m"].as_f64().unwrap(),
        astar["metrics"]["path_length_m"].as_f64().unwrap(),
    );
    assert!(t < a, "theta_star {t} against astar {a}");
    // Refused options name themselves.
    let body = json!({"grid": {"rows": ["....", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 1},
        "planners": ["theta_star"], "options": {"clearance_weight": 0.5}});
    let r = plan(&body.to_string()).await;
    assert_problem(
        &r,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-option",
        Some("/options/clearance_weight"),
    );
}

#[tokio::test]
async fn the_planner_list_names_every_planner_and_the_defaults() {
    let r = call(test_config(), Method::GET, "/api/v1/planners", None).await;
    assert_conforms("/api/v1/planners", "get", &r);
    assert_eq!(r.status, StatusCode::OK);
    let rows = r.body["planners"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["astar", "improved_astar", "jps", "theta_star"]);
    let flags: Vec<(bool, bool)> = rows
        .iter()
        .map(|p| {
            (
                p["default"].as_bool().unwrap(),
                p["optimal"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        flags,
        [(true, true), (true, false), (false, true), (false, false)]
    );
}

/// Each refusal the planner list states is the one a plan request that
/// sets that option for that planner gets, word for word; and a planner
/// that states none plans with each option.
#[tokio::test]
async fn the_planner_list_says_what_each_planner_refuses_as_a_request_would_be_refused() {
    let r = call(test_config(), Method::GET, "/api/v1/planners", None).await;
    assert_conforms("/api/v1/planners", "get", &r);
    let stated: Vec<(String, String, String)> = r.body["planners"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| {
            let name = p["name"].as_str().unwrap().to_string();
            p["refuses"].as_array().unwrap().iter().map(move |x| {
                (
                    name.clone(),
                    x["option"].as_str().unwrap().to_string(),
                    x["when"].as_str().unwrap().to_string(),
                )
            })
        })
        .collect();
    let want = |n: &str, o: &str, w: &str| (n.to_string(), o.to_string(), w.to_string());
    assert_eq!(
        stated,
        [
            want("jps", "vehicle_radius_m", "above 0"),
            want("jps", "safety_margin_m", "above 0"),
            want("jps", "clearance_weight", "above 0"),
            want("jps", "objective", "time, in a current"),
            want("theta_star", "clearance_weight", "above 0"),
        ]
    );
    let probes = [
        ("vehicle_radius_m", json!({"vehicle_radius_m": 1.0})),
        ("safety_margin_m", json!({"safety_margin_m": 1.0})),
        ("clearance_weight", json!({"clearance_weight": 1.0})),
        ("objective", json!({"objective": "time"})),
    ];
    for p in r.body["planners"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        for (option, options) in &probes {
            let body = json!({
                "grid": {"rows": vec!["......"; 6]}, "start": {"x": 0, "y": 0}, "goal": {"x": 5, "y": 5},
                "planners": [name], "options": options,
                "current": {"uniform": {"x": 0.2, "y": 0.0}},
            });
            let reply = call(
                test_config(),
                Method::POST,
                "/api/v1/plan",
                Some(&body.to_string()),
            )
            .await;
            let refusal = p["refuses"]
                .as_array()
                .unwrap()
                .iter()
                .find(|x| x["option"] == *option);
            match refusal {
                Some(x) => {
                    assert_eq!(
                        reply.status,
                        StatusCode::UNPROCESSABLE_ENTITY,
                        "{name} {option}"
                    );
                    let detail = reply.body["detail"].as_str().unwrap();
                    assert!(
                        detail.contains(x["detail"].as_str().unwrap()),
                        "{name} {option}: {detail}"
                    );
                }
                None => assert_eq!(
                    reply.status,
                    StatusCode::OK,
                    "{name} {option}: {:#}",
                    reply.body
                ),
            }
        }
    }
}

/// The limits are the configuration's and the API's own, and each is the
/// one a request just past it is refused by.
#[tokio::test]
async fn the_limits_are_the_ones_requests_are_held_to() {
    let config = Config {
        max_grid_cells: 400,
        max_obstacles: 3,
        max_sessions: 7,
        ..test_config()
    };
    let r = call(config.clone(), Method::GET, "/api/v1/limits", None).await;
    assert_conforms("/api/v1/limits", "get", &r);
    assert_eq!(r.status, StatusCode::OK);
    let l = &r.body;
    assert_eq!(l["max_grid_cells"], 400);
    assert_eq!(l["max_obstacles"], 3);
    assert_eq!(l["max_sessions"], 7);
    assert_eq!(l["max_body_bytes"], config.max_body_bytes);
    assert_eq!(l["max_clearance_cells"], 32.0);
    assert_eq!(l["max_mission_s"], 3600.0);
    assert_eq!(l["max_obstacle_speed_mps"], 10.0);
    assert_eq!(l["max_track_points"], 1000);
    assert_eq!(l["max_update_age_s"], 60.0);
    assert_eq!(l["max_pending_updates"], 1024);
    // Just inside and just past the hull's bound, on 0.5 m cells.
    let hull = |radius_m: f64| {
        json!({"grid": {"rows": vec![".".repeat(80); 80]}, "resolution_m": 0.5,
               "start": {"x": 40, "y": 40}, "goal": {"x": 41, "y": 40}, "planners": ["astar"],
               "options": {"vehicle_radius_m": radius_m}})
    };
    let max_m = 32.0 * 0.5;
    let inside = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&hull(max_m).to_string()),
    )
    .await;
    assert_eq!(inside.status, StatusCode::OK, "{:#}", inside.body);
    let past = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&hull(max_m + 0.01).to_string()),
    )
    .await;
    assert_eq!(past.status, StatusCode::UNPROCESSABLE_ENTITY);
    // A grid of 401 cells is refused, one of 400 is not.
    let grid = |w: usize| json!({"grid": {"rows": vec![".".repeat(w); 20]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}});
    assert_eq!(
        call(
            config.clone(),
            Method::POST,
            "/api/v1/plan",
            Some(&grid(20).to_string())
        )
        .await
        .status,
        StatusCode::OK
    );
    assert_eq!(
        call(
            config.clone(),
            Method::POST,
            "/api/v1/plan",
            Some(&grid(21).to_string())
        )
        .await
        .status,
        StatusCode::UNPROCESSABLE_ENTITY
    );
}

#[tokio::test]
async fn compute_threads_keep_every_planners_buffers_under_their_bound() {
    let server = common::start_server(Config {
        max_concurrent_plans: 1,
        ..test_config()
    })
    .await;
    let client = reqwest::Client::new();
    let open_jps = |n: usize| {
        json!({"grid": {"rows": vec![".".repeat(n); n]}, "start": {"x": 0, "y": 0},
               "goal": {"x": n - 1, "y": n - 1}, "planners": ["jps"]})
        .to_string()
    };
    let kept = || async {
        let ready: Value = client
            .get(format!("http://{}/readyz", server.addr))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_schema("Ready", &ready);
        ready["compute_workspace_bytes"].as_u64().unwrap()
    };
    let plan = |body: String| async {
        let res = client
            .post(format!("http://{}/api/v1/plan", server.addr))
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        assert_eq!(res.status().as_u16(), 200);
    };
    assert_eq!(kept().await, 0);
    // Jump Point Search on 512²: its own 16 bytes a cell are counted, and
    // kept (the workspace is under the 24 MiB a thread may keep).
    plan(open_jps(512)).await;
    let after_512 = kept().await;
    assert!(
        (16 * 512 * 512..=24 << 20).contains(&after_512),
        "{after_512} bytes kept after a 512² jps plan"
    );
    // On 2048², 64 MiB of them: freed after the request.
    plan(open_jps(2048)).await;
    assert_eq!(kept().await, 0, "a 2048² jps workspace is not kept");
    server.stop().await;
}
