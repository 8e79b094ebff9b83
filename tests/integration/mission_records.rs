//! Mission records over the real server on a loopback port: offline runs
//! and live sessions get ids and records that are listed, read, exported
//! as CSV and deleted; the store keeps the newest; a client that goes away
//! leaves an abandoned record. Every reply is checked against openapi.yaml.

use crate::common;
use crate::sessions::{connect, next, send, until};

use std::time::Duration;

use auv_planner::api::Config;
use axum::http::StatusCode;
use common::{LoopbackServer, Reply};
use serde_json::{json, Value};

/// Every wait in these tests is bounded by this.
const WAIT: Duration = Duration::from_secs(30);

async fn request(
    server: &LoopbackServer,
    method: reqwest::Method,
    path: &str,
    body: Option<&Value>,
) -> (Reply, String) {
    let client = reqwest::Client::new();
    let mut req = client.request(method, format!("http://{}{path}", server.addr));
    if let Some(b) = body {
        req = req
            .header("content-type", "application/json")
            .body(b.to_string());
    }
    let res = tokio::time::timeout(WAIT, req.send())
        .await
        .expect("an answer in time")
        .unwrap();
    let status = StatusCode::from_u16(res.status().as_u16()).unwrap();
    let content_type = res
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let text = res.text().await.unwrap();
    let body = if content_type.contains("json") && !text.is_empty() {
        serde_json::from_str(&text).unwrap()
    } else {
        Value::Null
    };
    (
        Reply {
            status,
            content_type,
            body,
        },
        text,
    )
}

/// A call checked against the response openapi.yaml documents for it.
async fn checked(
    server: &LoopbackServer,
    method: reqwest::Method,
    route: &str,
    path: &str,
    body: Option<&Value>,
) -> (Reply, String) {
    let (reply, text) = request(server, method.clone(), path, body).await;
    // A 204 has no body to check.
    if !reply.content_type.starts_with("text/csv") && reply.status != StatusCode::NO_CONTENT {
        common::assert_conforms(route, &method.as_str().to_lowercase(), &reply);
    }
    (reply, text)
}

async fn list(server: &LoopbackServer, query: &str) -> Value {
    let (r, _) = checked(
        server,
        reqwest::Method::GET,
        "/api/v1/missions",
        &format!("/api/v1/missions{query}"),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    r.body
}

/// A small open map: a run of a few seconds.
fn small_run(goal_x: u32) -> Value {
    let rows = vec![".".repeat(24); 5];
    json!({
        "grid": {"rows": rows},
        "start": {"x": 1, "y": 2},
        "goal": {"x": goal_x, "y": 2},
        "max_time_s": 120
    })
}

#[tokio::test]
async fn an_offline_run_is_recorded_then_listed_read_exported_and_deleted() {
    let server = common::start_server(Config::default()).await;
    let (r, _) = checked(
        &server,
        reqwest::Method::POST,
        "/api/v1/simulate",
        "/api/v1/simulate",
        Some(&json!({"scenario": "paper-30x30-lateral"})),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let run = r.body;
    let id = run["mission_id"]
        .as_str()
        .expect("a mission id")
        .to_string();

    let listing = list(&server, "").await;
    assert_eq!(listing["total"], 1);
    let info = &listing["missions"][0];
    assert_eq!(info["id"], id.as_str());
    assert_eq!(info["kind"], "offline");
    assert_eq!(info["state"], "finished");
    assert_eq!(info["outcome"], "goal_reached");
    assert_eq!(info["map"]["scenario"], "paper-30x30-lateral");
    assert_eq!(info["events"], run["events"].as_array().unwrap().len());
    assert_eq!(info["sim_t_s"], run["summary"]["total_time_s"]);

    let path = format!("/api/v1/missions/{id}");
    let (r, _) = checked(
        &server,
        reqwest::Method::GET,
        "/api/v1/missions/{id}",
        &path,
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let record = r.body;
    // The record is the run: the same events, summary and trajectory.
    assert_eq!(record["event_log"], run["events"]);
    assert_eq!(record["summary"], run["summary"]);
    assert_eq!(record["trajectory"], run["trajectory"]);
    assert_eq!(record["parameters"], run["parameters"]);
    // The scenario resolved into the request: a full setup.
    assert!(
        record["request"]["grid"].is_object(),
        "{:#}",
        record["request"]
    );
    let seqs: Vec<u64> = record["event_log"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["seq"].as_u64().unwrap())
        .collect();
    assert_eq!(seqs, (1..=seqs.len() as u64).collect::<Vec<_>>());

    // Thinned: 10 samples, the first and the last kept.
    let full = run["trajectory"].as_array().unwrap();
    let (r, _) = checked(
        &server,
        reqwest::Method::GET,
        "/api/v1/missions/{id}",
        &format!("{path}?max_points=10"),
        None,
    )
    .await;
    let thin = r.body["trajectory"].as_array().unwrap().clone();
    assert_eq!(thin.len(), 10);
    assert_eq!(thin[0], full[0]);
    assert_eq!(thin[9], full[full.len() - 1]);

    // CSV: a header and one row a sample, 13 columns.
    let (r, text) = checked(
        &server,
        reqwest::Method::GET,
        "/api/v1/missions/{id}/trajectory.csv",
        &format!("{path}/trajectory.csv"),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK);
    assert!(r.content_type.starts_with("text/csv"), "{}", r.content_type);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + full.len());
    assert!(
        lines[0].starts_with("t_s,x_m,y_m,heading_rad,"),
        "{}",
        lines[0]
    );
    for line in &lines {
        assert_eq!(line.split(',').count(), 13, "{line}");
    }
    let last: Vec<&str> = lines[full.len()].split(',').collect();
    let t_last: f64 = last[0].parse().unwrap();
    let x_last: f64 = last[1].parse().unwrap();
    assert_eq!(t_last, full[full.len() - 1]["t_s"].as_f64().unwrap());
    assert_eq!(x_last, full[full.len() - 1]["x_m"].as_f64().unwrap());

    // Deleted: gone, and a second delete finds nothing.
    let (r, _) = checked(
        &server,
        reqwest::Method::DELETE,
        "/api/v1/missions/{id}",
        &path,
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    let (r, _) = checked(
        &server,
        reqwest::Method::GET,
        "/api/v1/missions/{id}",
        &path,
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::NOT_FOUND);
    assert_eq!(r.content_type, "application/problem+json");
    let (r, _) = checked(
        &server,
        reqwest::Method::DELETE,
        "/api/v1/missions/{id}",
        &path,
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::NOT_FOUND);
    assert_eq!(list(&server, "").await["total"], 0);
    server.stop().await;
}

#[tokio::test]
async fn a_bad_listing_query_is_a_clear_400() {
    let server = common::start_server(Config::default()).await;
    for (query, words) in [
        ("?state=done", "unknown state `done`"),
        (
            "?limit=501",
            "`limit` must be a whole number within 0..=500",
        ),
        ("?limit=-1", "`limit` must be a whole number"),
        ("?offset=x", "`offset` must be a whole number"),
        ("?colour=red", "unknown query parameter `colour`"),
        ("?limit=1&limit=2", "`limit` is given more than once"),
    ] {
        let (r, _) = checked(
            &server,
            reqwest::Method::GET,
            "/api/v1/missions",
            &format!("/api/v1/missions{query}"),
            None,
        )
        .await;
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{query}");
        assert_eq!(
            r.body["type"], "urn:auv-planner:problem:bad-query",
            "{query}"
        );
        let detail = r.body["detail"].as_str().unwrap();
        assert!(detail.contains(words), "{query}: {detail}");
    }
    server.stop().await;
}

#[tokio::test]
async fn the_store_keeps_the_newest_missions_and_pages_them() {
    let config = Config {
        max_missions: 3,
        ..Config::default()
    };
    let server = common::start_server(config).await;
    let mut ids = Vec::new();
    for k in 0..5 {
        let (r, _) = request(
            &server,
            reqwest::Method::POST,
            "/api/v1/simulate",
            Some(&small_run(10 + k)),
        )
        .await;
        assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
        ids.push(r.body["mission_id"].as_str().unwrap().to_string());
    }
    let listing = list(&server, "").await;
    assert_eq!(listing["total"], 3);
    let listed: Vec<&str> = listing["missions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    // Newest first; the two oldest evicted.
    assert_eq!(listed, vec![ids[4].as_str(), &ids[3], &ids[2]]);
    let (r, _) = request(
        &server,
        reqwest::Method::GET,
        &format!("/api/v1/missions/{}", ids[0]),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::NOT_FOUND);
    // Pages: two, then one.
    let page = list(&server, "?limit=2").await;
    assert_eq!(page["missions"].as_array().unwrap().len(), 2);
    assert_eq!(page["total"], 3);
    let page = list(&server, "?limit=2&offset=2").await;
    let rest: Vec<&str> = page["missions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    assert_eq!(rest, vec![ids[2].as_str()]);
    // Filtered: none is running.
    assert_eq!(list(&server, "?state=running,paused").await["total"], 0);
    assert_eq!(list(&server, "?state=finished").await["total"], 3);
    server.stop().await;
}

/// A `start` of the small run in real time.
fn start_message() -> Value {
    let mut m = small_run(22);
    m["type"] = json!("start");
    m["time_scale"] = json!(1.0);
    m["state_every"] = json!(10);
    m
}

/// A server with the small run started in real time on a session, and
/// its mission listed as running.
async fn a_running_mission() -> (LoopbackServer, crate::sessions::Ws, String) {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(&mut ws, start_message()).await;
    let id = next(&mut ws).await["mission_id"]
        .as_str()
        .unwrap()
        .to_string();
    wait_for_state(&server, &id, "running").await;
    (server, ws, id)
}

/// Polls the listing until the mission is in `state` (bounded).
async fn wait_for_state(server: &LoopbackServer, id: &str, state: &str) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let listing = list(server, "").await;
        if let Some(m) = listing["missions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["id"] == id)
        {
            if m["state"] == state {
                return m.clone();
            }
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "mission {id} never reached {state}: {listing:#}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test]
async fn a_live_session_is_listed_while_it_runs_and_its_record_kept_when_it_ends() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(&mut ws, start_message()).await;
    let session = next(&mut ws).await;
    assert_eq!(session["type"], "session", "{session:#}");
    let id = session["mission_id"].as_str().unwrap().to_string();
    let running = wait_for_state(&server, &id, "running").await;
    assert_eq!(running["kind"], "live");
    assert!(running.get("outcome").is_none(), "{running:#}");
    // Paused, it is listed paused.
    send(&mut ws, json!({"type": "pause"})).await;
    let paused = wait_for_state(&server, &id, "paused").await;
    send(&mut ws, json!({"type": "resume"})).await;
    wait_for_state(&server, &id, "running").await;
    assert!(paused["sim_t_s"].as_f64().unwrap() >= 0.0);
    send(&mut ws, json!({"type": "stop"})).await;
    let (summary, before) = until(&mut ws, "summary").await;
    let events: Vec<Value> = before
        .iter()
        .filter(|m| m["type"] == "event")
        .map(|m| m["event"].clone())
        .collect();
    let finished = wait_for_state(&server, &id, "finished").await;
    assert_eq!(finished["outcome"], "stopped");
    let (r, _) = checked(
        &server,
        reqwest::Method::GET,
        "/api/v1/missions/{id}",
        &format!("/api/v1/missions/{id}"),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::OK);
    // The record's events are those the client was sent, in order.
    assert_eq!(r.body["event_log"], Value::Array(events.clone()));
    assert_eq!(r.body["summary"], summary["summary"]);
    let samples = r.body["trajectory"].as_array().unwrap().len();
    let ticks = (summary["summary"]["total_time_s"].as_f64().unwrap() / 0.1).round() as usize;
    // One sample a tick, the start's included.
    assert_eq!(samples, ticks + 1, "{:#}", summary["summary"]);
    server.stop().await;
}

#[tokio::test]
async fn a_client_that_goes_away_leaves_an_abandoned_record() {
    let (server, ws, id) = a_running_mission().await;
    drop(ws);
    let gone = wait_for_state(&server, &id, "abandoned").await;
    assert!(gone.get("outcome").is_none(), "{gone:#}");
    assert!(gone["ended_unix_ms"].as_u64().unwrap() >= gone["started_unix_ms"].as_u64().unwrap());
    // Not running any more: its record may be deleted.
    let (r, _) = request(
        &server,
        reqwest::Method::DELETE,
        &format!("/api/v1/missions/{id}"),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::NO_CONTENT);
    server.stop().await;
}

#[tokio::test]
async fn a_running_missions_record_is_not_deleted() {
    let (server, mut ws, id) = a_running_mission().await;
    let (r, _) = checked(
        &server,
        reqwest::Method::DELETE,
        "/api/v1/missions/{id}",
        &format!("/api/v1/missions/{id}"),
        None,
    )
    .await;
    assert_eq!(r.status, StatusCode::CONFLICT);
    assert_eq!(r.body["type"], "urn:auv-planner:problem:mission-live");
    send(&mut ws, json!({"type": "stop"})).await;
    until(&mut ws, "summary").await;
    server.stop().await;
}
