//! Live sessions over a real WebSocket (tokio-tungstenite against the real
//! server on a loopback port): the protocol, injected obstacles, errors that
//! leave the session running, disconnects and the session limit.

use crate::common;

use std::time::Duration;

use auv_planner::api::Config;
use common::LoopbackServer;
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::Message;

pub(crate) type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Every wait in these tests is bounded by this.
const WAIT: Duration = Duration::from_secs(30);

/// A session socket on the server.
pub(crate) async fn connect(server: &LoopbackServer) -> Ws {
    let (ws, _) = tokio_tungstenite::connect_async(format!("ws://{}/api/v1/sessions", server.addr))
        .await
        .unwrap();
    ws
}

pub(crate) async fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

/// The next text frame as JSON, every server message checked against the protocol schema.
pub(crate) async fn next(ws: &mut Ws) -> Value {
    loop {
        let m = tokio::time::timeout(WAIT, ws.next())
            .await
            .expect("a frame in time")
            .expect("open")
            .unwrap();
        if let Message::Text(t) = m {
            let v: Value = serde_json::from_str(&t).unwrap();
            common::assert_schema("ServerMessage", &v);
            return v;
        }
    }
}

/// Reads until the server's close frame, and returns it (it must carry a code).
async fn close_frame(ws: &mut Ws) -> tokio_tungstenite::tungstenite::protocol::CloseFrame {
    loop {
        match tokio::time::timeout(WAIT, ws.next())
            .await
            .expect("a frame in time")
        {
            Some(Ok(Message::Close(frame))) => return frame.expect("a close code"),
            Some(Ok(_)) => continue,
            other => panic!("expected a close frame, got {other:?}"),
        }
    }
}

/// Reads until a frame of `kind` (returning it and everything before it).
pub(crate) async fn until(ws: &mut Ws, kind: &str) -> (Value, Vec<Value>) {
    let mut seen = Vec::new();
    loop {
        let v = next(ws).await;
        if v["type"] == kind {
            return (v, seen);
        }
        seen.push(v);
    }
}

#[tokio::test]
async fn a_live_mission_with_an_injected_obstacle() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    // Open water, straight path along y = 10.5; fast but not instant, so
    // the obstacle is injected while the vehicle is still near the start.
    send(
        &mut ws,
        json!({"type": "start", "scenario": "crossing-port", "obstacles": [], "time_scale": 20}),
    )
    .await;
    let session = next(&mut ws).await;
    assert_eq!(session["type"], "session");
    assert!(session["id"].as_str().unwrap().starts_with("s-"));
    assert_eq!(session["plan"]["found"], true);
    // Wait for a couple of states, then put an obstacle on the path ahead,
    // coming straight at the vehicle.
    let first = next(&mut ws).await;
    assert_eq!(first["type"], "state");
    let x = first["vehicle"]["x_m"].as_f64().unwrap();
    send(
        &mut ws,
        json!({"type": "add_obstacle", "id": "fish-9", "position_m": {"x": x + 12.0, "y": 10.5},
               "velocity_mps": {"x": -0.3, "y": 0.0}, "radius_m": 0.5}),
    )
    .await;
    let (summary, seen) = until(&mut ws, "summary").await;
    let states: Vec<&Value> = seen.iter().filter(|v| v["type"] == "state").collect();
    assert!(states.len() > 20, "{} states", states.len());
    let times: Vec<f64> = states.iter().map(|s| s["t_s"].as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]), "states in order");
    assert!(states.iter().any(|s| s["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .any(|o| o["id"] == "fish-9")));
    let events: Vec<&Value> = seen
        .iter()
        .filter(|v| v["type"] == "event")
        .map(|v| &v["event"])
        .collect();
    let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    assert!(kinds.contains(&"obstacle_added"), "{kinds:?}");
    let encounter = events
        .iter()
        .find(|e| e["kind"] == "encounter")
        .expect("an encounter");
    assert_eq!(encounter["obstacle_id"], "fish-9");
    assert_eq!(encounter["encounter"]["kind"], "head_on");
    assert_eq!(kinds.last(), Some(&"goal_reached"));
    assert_eq!(summary["summary"]["reached_goal"], true);
    assert_eq!(summary["summary"]["collided"], false);
    ws.close(None).await.unwrap();
    server.stop().await;
}

#[tokio::test]
async fn bad_frames_get_errors_and_the_session_goes_on() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    for (frame, needle) in [
        ("this is not json".to_string(), "expected"),
        (json!({"type": "fly"}).to_string(), "unknown message type"),
        (
            json!({"type": "pause"}).to_string(),
            "no mission is running",
        ),
        (
            json!({"type": "start", "scenario": "atlantis"}).to_string(),
            "no scenario named",
        ),
    ] {
        ws.send(Message::Text(frame.clone().into())).await.unwrap();
        let e = next(&mut ws).await;
        assert_eq!(e["type"], "error", "{frame}");
        assert!(
            e["message"].as_str().unwrap().contains(needle),
            "{frame}: {e}"
        );
    }
    ws.send(Message::Binary(vec![1, 2, 3].into()))
        .await
        .unwrap();
    assert_eq!(next(&mut ws).await["type"], "error");
    // Still usable: a real start works, and mid-run errors leave it running.
    send(
        &mut ws,
        json!({"type": "start", "scenario": "paper-20x20", "time_scale": 0, "state_every": 10}),
    )
    .await;
    assert_eq!(next(&mut ws).await["type"], "session");
    send(&mut ws, json!({"type": "start", "scenario": "paper-20x20"})).await;
    send(
        &mut ws,
        json!({"type": "add_static", "cells": [{"x": 99, "y": 0}]}),
    )
    .await;
    let (err, _) = until(&mut ws, "error").await;
    assert!(
        err["message"].as_str().unwrap().contains("already running"),
        "{err}"
    );
    let (err, _) = until(&mut ws, "error").await;
    assert_eq!(err["pointer"], "/cells/0");
    let (summary, _) = until(&mut ws, "summary").await;
    assert_eq!(summary["summary"]["reached_goal"], true);
    server.stop().await;
}

#[tokio::test]
async fn pause_resume_time_scale_and_stop() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(
        &mut ws,
        json!({"type": "start", "scenario": "paper-30x30", "time_scale": 10}),
    )
    .await;
    assert_eq!(next(&mut ws).await["type"], "session");
    let (first, _) = until(&mut ws, "state").await;
    assert_eq!(first["tick"], 0);
    // The server handles a socket's messages in order: the error answering
    // a bad message sent after `pause` comes once the pause holds, after
    // every state sent before it.
    let probe = json!({"type": "set_time_scale", "time_scale": -1});
    send(&mut ws, json!({"type": "pause"})).await;
    send(&mut ws, probe.clone()).await;
    let (ack, before) = until(&mut ws, "error").await;
    assert_eq!(ack["pointer"], "/time_scale");
    let last_tick = before
        .iter()
        .filter(|v| v["type"] == "state")
        .map(|v| v["tick"].as_u64().unwrap())
        .max()
        .unwrap_or(0);
    assert!(
        before.iter().all(|v| v["type"] == "state"),
        "only states before the pause: {before:?}"
    );
    // Paused, for three tenths of a second (30 ticks at this time scale):
    // the next frame is the second probe's answer, not a state.
    tokio::time::sleep(Duration::from_millis(300)).await;
    send(&mut ws, probe).await;
    let answer = next(&mut ws).await;
    assert_eq!(
        (answer["type"].as_str(), answer["pointer"].as_str()),
        (Some("error"), Some("/time_scale")),
        "a paused session sends nothing: {answer}"
    );
    // Resumed, the mission goes on from the tick after the last one.
    send(&mut ws, json!({"type": "resume"})).await;
    let resumed = next(&mut ws).await;
    assert_eq!(resumed["type"], "state");
    assert_eq!(resumed["tick"].as_u64(), Some(last_tick + 1));
    // At this pace the mission takes about 4 s: a stop now ends it so.
    send(&mut ws, json!({"type": "stop"})).await;
    let (summary, seen) = until(&mut ws, "summary").await;
    let events: Vec<&str> = seen
        .iter()
        .filter(|v| v["type"] == "event")
        .map(|v| v["event"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(events, ["stopped"]);
    assert_eq!(summary["summary"]["end_reason"], "stopped");
    assert_eq!(summary["summary"]["reached_goal"], false);
    server.stop().await;
}

#[tokio::test]
async fn the_session_limit_is_enforced_and_disconnects_free_slots() {
    let server = common::start_server(Config {
        max_sessions: 1,
        ..Config::default()
    })
    .await;
    let first = connect(&server).await;
    let url = format!("ws://{}/api/v1/sessions", server.addr);
    match tokio_tungstenite::connect_async(&url).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            assert_eq!(response.status().as_u16(), 503);
            let body = String::from_utf8(response.body().clone().unwrap_or_default()).unwrap();
            assert!(body.contains("session slots are in use"), "{body}");
        }
        other => panic!("a second session must be refused, got {other:?}"),
    }
    drop(first);
    // The slot is freed once the server sees the disconnect.
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        match tokio_tungstenite::connect_async(&url).await {
            Ok((mut ws, _)) => {
                send(&mut ws, json!({"type": "fly"})).await;
                assert_eq!(next(&mut ws).await["type"], "error");
                break;
            }
            Err(_) if tokio::time::Instant::now() < deadline => {
                tokio::time::sleep(Duration::from_millis(20)).await
            }
            Err(e) => panic!("the slot was never freed: {e}"),
        }
    }
    server.stop().await;
}

/// A session socket whose receive buffer is a few kilobytes: the server's
/// messages back up on it as soon as the client stops reading.
async fn connect_narrow(server: &LoopbackServer) -> Ws {
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    let stream = socket.connect(server.addr).await.unwrap();
    let (ws, _) = tokio_tungstenite::client_async(
        format!("ws://{}/api/v1/sessions", server.addr),
        tokio_tungstenite::MaybeTlsStream::Plain(stream),
    )
    .await
    .unwrap();
    ws
}

#[tokio::test]
async fn a_slow_client_loses_states_but_no_event_and_the_summary() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect_narrow(&server).await;
    // A slow vehicle that cannot arrive (and, with a long stall time, is
    // not declared stalled): 6000 ticks, each state listing 32 obstacles
    // (about 4 kB, 24 MB in all), far more than the server's queue and
    // its socket's send buffer hold while the client reads nothing.
    let obstacles: Vec<Value> = (0..32)
        .map(|i| json!({"id": format!("far-{i}"), "position_m": {"x": 1000.0 + f64::from(i), "y": 1000.0},
                        "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 0.5}))
        .collect();
    send(
        &mut ws,
        json!({"type": "start", "scenario": "paper-30x30", "vehicle": {"max_surge_mps": 0.001, "radius_m": 0.25},
               "obstacles": obstacles, "max_time_s": 600, "stall_time_s": 1000, "time_scale": 0}),
    )
    .await;
    // Read nothing for a while: the server must neither stall forever nor buffer it all.
    tokio::time::sleep(Duration::from_secs(3)).await;
    let (summary, seen) = until(&mut ws, "summary").await;
    let states = seen.iter().filter(|v| v["type"] == "state").count();
    assert!(states < 6000, "{states} states: none was dropped");
    let kinds: Vec<&str> = seen
        .iter()
        .filter(|v| v["type"] == "event")
        .map(|v| v["event"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["timeout"], "every event arrives");
    assert_eq!(summary["summary"]["end_reason"], "timeout");
    server.stop().await;
}

#[tokio::test]
async fn a_flooding_client_is_warned_then_disconnected() {
    let server = common::start_server(Config {
        max_messages_per_s: 5,
        ..Config::default()
    })
    .await;
    let mut ws = connect(&server).await;
    // Twenty messages at once: the burst of five is handled (each answered:
    // no mission yet), the sixth gets one warning, the rest are ignored.
    for _ in 0..20 {
        send(&mut ws, json!({"type": "pause"})).await;
    }
    let mut errors = Vec::new();
    for _ in 0..6 {
        let v = next(&mut ws).await;
        assert_eq!(v["type"], "error");
        errors.push(v["message"].as_str().unwrap().to_string());
    }
    assert!(
        errors[..5].iter().all(|m| m.contains("no mission")),
        "{errors:?}"
    );
    assert!(errors[5].contains("at most 5 per second"), "{errors:?}");
    // Once the rate drops the session works as before.
    tokio::time::sleep(Duration::from_millis(1200)).await;
    send(
        &mut ws,
        json!({"type": "start", "scenario": "overtaking", "time_scale": 0, "state_every": 50}),
    )
    .await;
    assert_eq!(next(&mut ws).await["type"], "session");
    let (summary, _) = until(&mut ws, "summary").await;
    assert_eq!(summary["summary"]["reached_goal"], true);
    // A flood of ten seconds' worth is cut off with close code 1008.
    for _ in 0..80 {
        if ws
            .send(Message::Text(r#"{"type": "pause"}"#.into()))
            .await
            .is_err()
        {
            break;
        }
    }
    let close = close_frame(&mut ws).await;
    assert_eq!(u16::from(close.code), 1008);
    assert!(close.reason.contains("rate"), "{}", close.reason);
    server.stop().await;
}

#[tokio::test]
async fn a_message_over_the_body_limit_closes_the_session_with_1009() {
    let server = common::start_server(Config {
        max_body_bytes: 64 * 1024,
        ..Config::default()
    })
    .await;
    let mut ws = connect(&server).await;
    // 100 KiB of text in one message.
    let big = format!(
        "{{\"type\": \"start\", \"pad\": \"{}\"}}",
        "x".repeat(100 * 1024)
    );
    let _ = ws.send(Message::Text(big.into())).await;
    let frame = close_frame(&mut ws).await;
    assert_eq!(u16::from(frame.code), 1009, "{frame:?}");
    assert_eq!(frame.reason.as_str(), "message larger than 65536 bytes");
    // The server goes on: a new session starts normally.
    let mut ws = connect(&server).await;
    send(
        &mut ws,
        json!({"type": "start", "scenario": "crossing-port", "time_scale": 0}),
    )
    .await;
    let (session, _) = until(&mut ws, "session").await;
    assert_eq!(session["plan"]["found"], true);
    server.stop().await;
}

#[tokio::test]
async fn an_idle_session_is_closed_and_its_slot_comes_back() {
    let server = common::start_server(Config {
        session_idle_timeout_ms: 300,
        max_sessions: 1,
        ..Config::default()
    })
    .await;
    let mut ws = connect(&server).await;
    send(
        &mut ws,
        json!({"type": "start", "scenario": "crossing-port", "time_scale": 1}),
    )
    .await;
    until(&mut ws, "session").await;
    send(&mut ws, json!({"type": "pause"})).await;
    // Paused and silent: closed with code 1000 after the idle timeout.
    let started = std::time::Instant::now();
    let frame = close_frame(&mut ws).await;
    assert_eq!(u16::from(frame.code), 1000);
    assert_eq!(
        frame.reason.as_str(),
        "idle for 0.3 s with no mission running"
    );
    assert!(started.elapsed() >= Duration::from_millis(250));
    // The one slot is free again.
    let mut ws = connect(&server).await;
    send(
        &mut ws,
        json!({"type": "start", "scenario": "crossing-port", "time_scale": 0}),
    )
    .await;
    let (summary, _) = until(&mut ws, "summary").await;
    assert_eq!(summary["summary"]["reached_goal"], true);
    server.stop().await;
}

#[tokio::test]
async fn set_current_checks_the_field_and_replans_a_mission_planned_for_time() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    let rows: Vec<String> = (0..40).map(|_| ".".repeat(80)).collect();
    send(
        &mut ws,
        json!({"type": "start", "grid": {"rows": rows}, "start": {"x": 3, "y": 20},
               "goal": {"x": 76, "y": 20}, "options": {"objective": "time"}, "time_scale": 10}),
    )
    .await;
    let session = next(&mut ws).await;
    assert_eq!(session["type"], "session", "{session:#}");
    // A field too fast, and one that misses most of the map: error frames
    // with the pointers, and the mission goes on.
    send(
        &mut ws,
        json!({"type": "set_current", "current": {"uniform": {"x": 7.0, "y": 0.0}}}),
    )
    .await;
    let (error, _) = until(&mut ws, "error").await;
    assert_eq!(error["pointer"], "/current/uniform/x", "{error:#}");
    send(
        &mut ws,
        json!({"type": "set_current", "current": {"grid": {"width": 1, "height": 1, "resolution_m": 5.0, "x": [0.1], "y": [0.0]}}}),
    )
    .await;
    let (error, _) = until(&mut ws, "error").await;
    assert_eq!(error["pointer"], "/current/grid", "{error:#}");
    send(&mut ws, json!({"type": "set_current"})).await;
    let (error, _) = until(&mut ws, "error").await;
    assert_eq!(error["pointer"], "/current", "{error:#}");
    // A vortex on the route: the event, then a new plan for time.
    send(
        &mut ws,
        json!({"type": "set_current", "current": {"vortex": {"center_m": {"x": 40.0, "y": 20.5}, "max_speed_mps": 0.5, "core_radius_m": 8.0}}}),
    )
    .await;
    let (summary, seen) = until(&mut ws, "summary").await;
    let kinds: Vec<&str> = seen
        .iter()
        .filter(|v| v["type"] == "event")
        .map(|v| v["event"]["kind"].as_str().unwrap())
        .collect();
    let changed = kinds
        .iter()
        .position(|k| *k == "current_changed")
        .expect("current_changed");
    assert_eq!(kinds.get(changed + 1), Some(&"replanned"), "{kinds:?}");
    assert_eq!(summary["summary"]["reached_goal"], true, "{summary:#}");
    assert!(summary["summary"]["energy_used_kj"].as_f64().unwrap() > 0.0);
    ws.close(None).await.unwrap();
    server.stop().await;
}

/// The session memory the server has reserved for missions now, bytes.
async fn reserved_bytes(server: &LoopbackServer) -> u64 {
    let ready: Value = reqwest::get(format!("http://{}/readyz", server.addr))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    ready["session_memory_reserved_bytes"].as_u64().unwrap()
}

#[tokio::test]
async fn a_larger_current_reserves_its_samples_or_is_refused() {
    let rows: Vec<String> = (0..40).map(|_| ".".repeat(80)).collect();
    let start = json!({"type": "start", "grid": {"rows": rows}, "start": {"x": 3, "y": 20},
        "goal": {"x": 76, "y": 20}, "time_scale": 1});
    let field = |n: usize, resolution_m: f64| {
        json!({"type": "set_current", "current": {"grid": {"width": n, "height": n,
            "resolution_m": resolution_m, "x": vec![0.1; n * n], "y": vec![0.0; n * n]}}})
    };
    // What the mission reserves, on a server with room to spare.
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(&mut ws, start.clone()).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    let mission = reserved_bytes(&server).await;
    ws.close(None).await.unwrap();
    server.stop().await;
    // A server with 64 KiB more than that: 10 000 samples (156 KiB) do not
    // fit and are refused, the mission going on; 400 (6 KiB) fit and are
    // reserved.
    let config = Config {
        session_memory_bytes: mission as usize + (64 << 10),
        ..Config::default()
    };
    let server = common::start_server(config).await;
    let mut ws = connect(&server).await;
    send(&mut ws, start).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    send(&mut ws, field(100, 0.8)).await;
    let (error, _) = until(&mut ws, "error").await;
    let message = error["message"].as_str().unwrap();
    assert!(message.contains("10000 samples"), "{message}");
    assert_eq!(reserved_bytes(&server).await, mission);
    send(&mut ws, field(20, 4.0)).await;
    loop {
        let (event, _) = until(&mut ws, "event").await;
        if event["event"]["kind"] == "current_changed" {
            break;
        }
    }
    assert_eq!(reserved_bytes(&server).await, mission + 7 * 1024);
    send(&mut ws, json!({"type": "stop"})).await;
    until(&mut ws, "summary").await;
    ws.close(None).await.unwrap();
    server.stop().await;
}
