//! Request ids and `/metrics`: every response carries an `X-Request-Id`
//! (the client's own when it is plain), every problem document its
//! `request_id`, and the Prometheus text counts what happened.

use crate::common;

use std::sync::Arc;

use auv_planner::api::{router, AppState, Config};
use axum::body::Body;
use axum::http::{header, Method, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::Value;
use tower::ServiceExt;

const EXAMPLE: &str = r#"{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}"#;

async fn send(
    state: &Arc<AppState>,
    method: Method,
    uri: &str,
    body: Option<&str>,
    id: Option<&str>,
) -> (StatusCode, axum::http::HeaderMap, Vec<u8>) {
    let mut req = Request::builder().method(method).uri(uri);
    if body.is_some() {
        req = req.header(header::CONTENT_TYPE, "application/json");
    }
    if let Some(id) = id {
        req = req.header("x-request-id", id);
    }
    let req = req
        .body(body.map_or_else(Body::empty, |b| Body::from(b.to_string())))
        .unwrap();
    let res = router(state.clone()).oneshot(req).await.unwrap();
    let (parts, body) = res.into_parts();
    let bytes = body.collect().await.unwrap().to_bytes().to_vec();
    (parts.status, parts.headers, bytes)
}

#[tokio::test]
async fn every_response_has_a_request_id_and_problems_quote_it() {
    let state = AppState::new(Config::default());
    let (status, headers, _) = send(&state, Method::GET, "/healthz", None, None).await;
    assert_eq!(status, StatusCode::OK);
    let made = headers["x-request-id"].to_str().unwrap().to_string();
    assert!(!made.is_empty());
    let (_, again, _) = send(&state, Method::GET, "/healthz", None, None).await;
    assert_ne!(again["x-request-id"], made.as_str(), "ids are unique");

    // A client's plain id is kept, and the problem document carries it.
    let (status, headers, body) = send(
        &state,
        Method::POST,
        "/api/v1/plan",
        Some("{"),
        Some("mc-42.7"),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(headers["x-request-id"], "mc-42.7");
    let doc: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(doc["request_id"], "mc-42.7");
    common::assert_schema("Problem", &doc);
    // An unusable one is replaced.
    let (_, headers, body) = send(
        &state,
        Method::GET,
        "/nowhere",
        None,
        Some("no spaces allowed"),
    )
    .await;
    let id = headers["x-request-id"].to_str().unwrap();
    assert_ne!(id, "no spaces allowed");
    let doc: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(doc["request_id"], id);
}

#[tokio::test]
async fn metrics_count_requests_plans_and_sessions() {
    let state = AppState::new(Config::default());
    for _ in 0..3 {
        let (status, _, _) = send(&state, Method::POST, "/api/v1/plan", Some(EXAMPLE), None).await;
        assert_eq!(status, StatusCode::OK);
    }
    send(&state, Method::GET, "/nowhere", None, None).await;
    let (status, headers, body) = send(&state, Method::GET, "/metrics", None, None).await;
    assert_eq!(status, StatusCode::OK);
    assert!(headers[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .starts_with("application/openmetrics-text"));
    let text = String::from_utf8(body).unwrap();
    let has = |line: &str| {
        assert!(
            text.lines().any(|l| l == line),
            "no line {line:?} in:\n{text}"
        );
    };
    has(r#"auv_planner_http_requests_total{route="/api/v1/plan",method="POST",status="200"} 3"#);
    has(r#"auv_planner_http_requests_total{route="unmatched",method="GET",status="404"} 1"#);
    has(r#"auv_planner_plans_total{planner="astar",found="true"} 3"#);
    has(r#"auv_planner_plans_total{planner="improved_astar",found="true"} 3"#);
    has(r#"auv_planner_plan_expanded_nodes_count{planner="astar"} 3"#);
    has(r#"auv_planner_http_request_duration_seconds_count{route="/api/v1/plan"} 3"#);
    has("auv_planner_sessions_active 0");
    has("auv_planner_compute_queued 0");
    assert!(
        text.trim_end().ends_with("# EOF"),
        "OpenMetrics text ends with # EOF"
    );
}
