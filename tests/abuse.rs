//! Attacks on the real server (in this process, default limits, loopback),
//! each followed by the checks a pod's probes and its neighbours care
//! about: `/healthz` from another connection keeps a p99 under 100 ms while
//! the attack runs, the attack gets its documented answer, and the server
//! answers normally right after.

mod common;

use std::time::{Duration, Instant};

use auv_planner::api::Config;
use common::start_server as start;
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::Message;

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Every wait here is bounded by this.
const WAIT: Duration = Duration::from_secs(60);

/// The `/healthz` p99 every attack must leave.
const HEALTHZ_P99: Duration = Duration::from_millis(100);

/// The server keeps its own runtime threads, like the binary: the probes
/// here run on the test's runtime, the attack's work on the server's.
fn server_runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

/// `n` timed `/healthz` requests on one fresh keep-alive connection, 20 ms
/// apart (and on until `busy` turns false), and their p99.
async fn healthz_p99(addr: std::net::SocketAddr, n: usize) -> Duration {
    healthz_p99_while(addr, n, &std::sync::atomic::AtomicBool::new(false)).await
}

async fn healthz_p99_while(
    addr: std::net::SocketAddr,
    n: usize,
    busy: &std::sync::atomic::AtomicBool,
) -> Duration {
    let client = reqwest::Client::new();
    let mut times = Vec::with_capacity(n);
    while times.len() < n || busy.load(std::sync::atomic::Ordering::Relaxed) {
        let t = Instant::now();
        let res = tokio::time::timeout(WAIT, client.get(format!("http://{addr}/healthz")).send())
            .await
            .expect("healthz answers in time")
            .unwrap();
        assert_eq!(res.status().as_u16(), 200);
        times.push(t.elapsed());
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    times.sort();
    times[(times.len() * 99).div_ceil(100) - 1]
}

async fn next_text(ws: &mut Ws) -> Value {
    loop {
        match tokio::time::timeout(WAIT, ws.next())
            .await
            .expect("a frame in time")
        {
            Some(Ok(Message::Text(t))) => return serde_json::from_str(&t).unwrap(),
            Some(Ok(_)) => continue,
            other => panic!("the session ended: {other:?}"),
        }
    }
}

async fn until(ws: &mut Ws, kind: &str) -> Value {
    loop {
        let v = next_text(ws).await;
        if v["type"] == kind {
            return v;
        }
    }
}

/// A plan request that the server answers normally.
async fn plans_normally(addr: std::net::SocketAddr) {
    let res = reqwest::Client::new()
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(r#"{"grid": {"rows": ["....", ".@@.", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 2}}"#)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
}

#[test]
fn heavy_sessions_at_full_speed_do_not_starve_healthz() {
    let rt = server_runtime();
    let server = rt.block_on(start(Config::default()));
    let addr = server.addr;
    // Four sessions with the heaviest controller the cost model lets in
    // (101 × 101 samples, 240 roll-out steps: 2.45 million a tick), at
    // full speed, on the server's runtime.
    let heavy = json!({"type": "start", "scenario": "crossing-port", "time_scale": 0,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60},
        "dt_s": 1.0, "obstacles": [], "state_every": 10});
    let sessions: Vec<_> = (0..4)
        .map(|_| {
            let heavy = heavy.clone();
            let server_addr = addr;
            rt.spawn(async move {
                let (mut ws, _) =
                    tokio_tungstenite::connect_async(format!("ws://{server_addr}/api/v1/sessions"))
                        .await
                        .unwrap();
                ws.send(Message::Text(heavy.to_string().into()))
                    .await
                    .unwrap();
                let session = until(&mut ws, "session").await;
                assert_eq!(session["plan"]["found"], true);
                // Keep reading states for a few seconds, then stop.
                let until_t = Instant::now() + Duration::from_secs(4);
                let mut states = 0;
                while Instant::now() < until_t {
                    if next_text(&mut ws).await["type"] == "state" {
                        states += 1;
                    }
                }
                ws.send(Message::Text(json!({"type": "stop"}).to_string().into()))
                    .await
                    .unwrap();
                until(&mut ws, "summary").await;
                states
            })
        })
        .collect();
    let probe = tokio::runtime::Runtime::new().unwrap();
    probe.block_on(async {
        tokio::time::sleep(Duration::from_millis(500)).await;
        let p99 = healthz_p99(addr, 100).await;
        eprintln!("healthz p99 under four heavy sessions: {p99:?}");
        assert!(p99 < HEALTHZ_P99, "healthz p99 {p99:?}");
    });
    for s in sessions {
        let states = rt.block_on(s).unwrap();
        assert!(states > 0, "every heavy session made progress");
    }
    probe.block_on(plans_normally(addr));
    rt.block_on(server.stop());
}

#[test]
fn static_cells_dropped_into_big_paused_sessions_do_not_starve_healthz() {
    let rt = server_runtime();
    let server = rt.block_on(start(Config::default()));
    let addr = server.addr;
    // Two paused sessions on a free 2048 × 2048 grid, each sent 40
    // add_static messages (each rebuilds the distance field).
    let rows = vec![".".repeat(2048); 2048];
    let open = json!({"type": "start", "time_scale": 1, "grid": {"rows": rows},
        "start": {"x": 2, "y": 2}, "goal": {"x": 2040, "y": 2}});
    let started = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let busy = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let attackers: Vec<_> = (0..2)
        .map(|k| {
            let open = open.clone();
            let started = started.clone();
            rt.spawn(async move {
                let (mut ws, _) =
                    tokio_tungstenite::connect_async(format!("ws://{addr}/api/v1/sessions"))
                        .await
                        .unwrap();
                ws.send(Message::Text(open.to_string().into()))
                    .await
                    .unwrap();
                until(&mut ws, "session").await;
                ws.send(Message::Text(json!({"type": "pause"}).to_string().into()))
                    .await
                    .unwrap();
                started.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                for i in 0..40u32 {
                    let cell = json!({"x": 100 + i * 7 + k, "y": 1000});
                    let m = json!({"type": "add_static", "cells": [cell]});
                    ws.send(Message::Text(m.to_string().into())).await.unwrap();
                    // Within the rate limit (50 a second).
                    tokio::time::sleep(Duration::from_millis(25)).await;
                }
                // Every cell was taken: 40 static_added events.
                let mut added = 0;
                while added < 40 {
                    let v = next_text(&mut ws).await;
                    if v["type"] == "event" && v["event"]["kind"] == "static_added" {
                        added += 1;
                    }
                }
                added
            })
        })
        .collect();
    let probe = tokio::runtime::Runtime::new().unwrap();
    let probing = {
        let busy = busy.clone();
        probe.spawn(async move {
            // From the moment both sessions run until their floods are done.
            while started.load(std::sync::atomic::Ordering::Relaxed) < 2 {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
            healthz_p99_while(addr, 50, &busy).await
        })
    };
    for a in attackers {
        assert_eq!(rt.block_on(a).unwrap(), 40);
    }
    busy.store(false, std::sync::atomic::Ordering::Relaxed);
    let p99 = probe.block_on(probing).unwrap();
    eprintln!("healthz p99 under add_static floods on 2048² sessions: {p99:?}");
    assert!(p99 < HEALTHZ_P99, "healthz p99 {p99:?}");
    probe.block_on(plans_normally(addr));
    rt.block_on(server.stop());
}

#[test]
fn a_plan_waiting_behind_long_work_is_answered_by_its_deadline() {
    let rt = server_runtime();
    // One compute thread, busy with a simulation that runs to its own
    // deadline (10 s); a plan with a 2 s deadline queued behind it is
    // answered 503 by then, not when the thread frees up.
    let server = rt.block_on(start(Config {
        max_concurrent_plans: 1,
        plan_deadline_ms: 2_000,
        simulate_deadline_ms: 10_000,
        ..Config::default()
    }));
    let addr = server.addr;
    // The heaviest controller allowed (about 10 ms a tick) over 1 km of open water.
    let long = json!({"grid": {"occupancy": {"width": 1024, "height": 1024, "data": vec![0; 1024 * 1024]}},
        "start": {"x": 1, "y": 1}, "goal": {"x": 1020, "y": 1020}, "max_time_s": 3600, "dt_s": 1.0,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60}});
    let sim = rt.spawn(async move {
        let t = Instant::now();
        let res = reqwest::Client::new()
            .post(format!("http://{addr}/api/v1/simulate"))
            .header("content-type", "application/json")
            .body(long.to_string())
            .send()
            .await
            .unwrap();
        (
            res.status().as_u16(),
            res.json::<Value>().await.unwrap(),
            t.elapsed(),
        )
    });
    let probe = tokio::runtime::Runtime::new().unwrap();
    probe.block_on(async {
        tokio::time::sleep(Duration::from_millis(500)).await;
        let t = Instant::now();
        let res = reqwest::Client::new()
            .post(format!("http://{addr}/api/v1/plan"))
            .header("content-type", "application/json")
            .body(r#"{"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}}"#)
            .send()
            .await
            .unwrap();
        let waited = t.elapsed();
        assert_eq!(res.status().as_u16(), 503);
        let body: Value = res.json().await.unwrap();
        assert_eq!(body["type"], "urn:auv-planner:problem:deadline-exceeded");
        eprintln!("queued plan answered after {waited:?}: {}", body["detail"]);
        // Its 2 s deadline counts from arrival, queue time included.
        assert!(waited < Duration::from_millis(2_500), "{waited:?}");
    });
    let (status, body, took) = rt.block_on(sim).unwrap();
    assert_eq!(status, 503, "{body}");
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("the simulation exceeded its deadline of 10000 ms"),
        "{body}"
    );
    assert!(took < Duration::from_millis(11_000), "{took:?}");
    probe.block_on(plans_normally(addr));
    rt.block_on(server.stop());
}

#[test]
fn a_client_that_never_reads_is_closed_after_the_write_timeout() {
    let rt = server_runtime();
    let server = rt.block_on(start(Config {
        write_timeout_ms: 500,
        session_queue_bytes: 64 * 1024,
        ..Config::default()
    }));
    let addr = server.addr;
    let probe = tokio::runtime::Runtime::new().unwrap();
    probe.block_on(async {
        // A tiny receive window, and nothing read after the handshake.
        let socket = tokio::net::TcpSocket::new_v4().unwrap();
        socket.set_recv_buffer_size(4096).unwrap();
        let stream = socket.connect(addr).await.unwrap();
        let (mut ws, _) =
            tokio_tungstenite::client_async(format!("ws://{addr}/api/v1/sessions"), stream)
                .await
                .unwrap();
        // A long mission at full speed, a state every tick: far more than
        // the queue and the socket buffers hold.
        let rows = vec![".".repeat(1200); 5];
        // Thirty far-off buoys make every state frame a few kilobytes.
        let buoys: Vec<Value> = (0..30)
            .map(|i| json!({"id": format!("buoy-{i}"), "position_m": {"x": 40.0 * f64::from(i), "y": 500.0},
                "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 0.5}))
            .collect();
        let start = json!({"type": "start", "time_scale": 0, "grid": {"rows": rows},
            "start": {"x": 2, "y": 2}, "goal": {"x": 1190, "y": 2}, "obstacles": buoys});
        ws.send(Message::Text(start.to_string().into())).await.unwrap();
        let readyz = || async {
            let v: Value = reqwest::get(format!("http://{addr}/readyz"))
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            v["sessions_active"].as_u64().unwrap()
        };
        let opened = Instant::now();
        while readyz().await == 0 && opened.elapsed() < WAIT {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        // The server lets it go: the session ends without the client reading.
        let t = Instant::now();
        while readyz().await > 0 {
            assert!(t.elapsed() < Duration::from_secs(20), "the session is still open");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        eprintln!("a client that never reads was let go after {:?}", t.elapsed());
        assert!(healthz_p99(addr, 10).await < HEALTHZ_P99);
        drop(ws);
    });
    probe.block_on(plans_normally(addr));
    rt.block_on(server.stop());
}

#[test]
fn slow_bodies_cannot_pile_up_memory_and_time_out() {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let rt = server_runtime();
    let server = rt.block_on(start(Config {
        max_inflight_body_bytes: 4 * 1024 * 1024,
        body_read_timeout_ms: 1_000,
        ..Config::default()
    }));
    let addr = server.addr;
    let probe = tokio::runtime::Runtime::new().unwrap();
    probe.block_on(async {
        // Forty uploads that each announce a 1 MiB body and send 10 bytes.
        let mut slow = Vec::new();
        for _ in 0..40 {
            let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
            let head = format!(
                "POST /api/v1/plan HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n{{\"grid\": ",
                1024 * 1024
            );
            s.write_all(head.as_bytes()).await.unwrap();
            slow.push(s);
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        // Four fit the 4 MiB of bodies in flight; the others are answered
        // 503 at once, without waiting for their bodies.
        let mut statuses = Vec::new();
        for s in &mut slow {
            let mut buf = vec![0u8; 4096];
            let n = tokio::time::timeout(Duration::from_secs(10), s.read(&mut buf))
                .await
                .expect("an answer")
                .unwrap();
            let text = String::from_utf8_lossy(&buf[..n]).to_string();
            statuses.push(text.split(' ').nth(1).unwrap_or("").to_string());
        }
        let count = |code: &str| statuses.iter().filter(|s| *s == code).count();
        eprintln!("40 slow bodies: {} answered 503 at once, {} timed out with 408", count("503"), count("408"));
        assert_eq!(count("503"), 36, "{statuses:?}");
        // The four admitted ones were cut off by the body timeout.
        assert_eq!(count("408"), 4, "{statuses:?}");
        assert!(healthz_p99(addr, 20).await < HEALTHZ_P99);
        drop(slow);
    });
    probe.block_on(plans_normally(addr));
    rt.block_on(server.stop());
}
