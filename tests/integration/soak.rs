//! Soak: about a minute of mixed load on the real binary, loopback only,
//! stopping by itself. 100 live sessions restart missions, inject and
//! remove obstacles and send malformed frames; eight connections post
//! plans; one sends oversized, malformed and invalid bodies. Passes when
//! there is no 5xx but deliberate 503 shedding, no session under the limit
//! is dropped, and resident memory at the end is within 10 % of its value
//! after the warm-up (the highs of the first and last 10 s are compared:
//! missions restarting every few seconds make it saw by a few MiB).
//!
//! Ignored by `cargo test` (it takes a minute); `.ci/run` runs it:
//!   AUV_PLANNER_BIN=target/release/auv-planner cargo test --release --test integration soak:: -- --ignored --nocapture

use crate::common;

use common::Binary;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::Message;

const SESSIONS: usize = 100;
const PLANNERS: usize = 8;
const WARM_UP: Duration = Duration::from_secs(10);
const MEASURE: Duration = Duration::from_secs(45);

fn start() -> Binary {
    let max_sessions = (SESSIONS + 20).to_string();
    // The mission records' store fills within the warm-up (a few hundred
    // missions a minute), so that what is measured after it is the steady
    // state: bounded, it must stay flat.
    Binary::start(&[
        "--max-sessions",
        &max_sessions,
        "--max-mission-bytes",
        &MISSION_BYTES.to_string(),
    ])
}

/// The store's bound in the soak.
const MISSION_BYTES: usize = 8 << 20;

#[derive(Default)]
struct Tally {
    ok: AtomicU64,
    client_errors: AtomicU64,
    shed_503: AtomicU64,
    server_errors: AtomicU64,
    transport_errors: AtomicU64,
    missions: AtomicU64,
    error_frames: AtomicU64,
    obstacles: AtomicU64,
}

impl Tally {
    fn status(&self, status: u16) {
        match status {
            200..=299 => &self.ok,
            503 => &self.shed_503,
            400..=499 => &self.client_errors,
            _ => &self.server_errors,
        }
        .fetch_add(1, Ordering::Relaxed);
    }
}

fn plan_body(seed: u64) -> String {
    let mut s = seed | 1;
    let rows: Vec<String> = (0..64)
        .map(|y| {
            (0..64)
                .map(|x| {
                    s = s
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    if (x, y) == (0, 0) || (x, y) == (63, 63) || (s >> 40) % 6 != 0 {
                        '.'
                    } else {
                        '@'
                    }
                })
                .collect()
        })
        .collect();
    json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": 63, "y": 63}})
        .to_string()
}

async fn planner(addr: String, stop: Arc<AtomicBool>, tally: Arc<Tally>, seed: u64) {
    let client = reqwest::Client::new();
    let url = format!("http://{addr}/api/v1/plan");
    let mut n = seed;
    while !stop.load(Ordering::Relaxed) {
        n += 1;
        match client
            .post(&url)
            .header("content-type", "application/json")
            .body(plan_body(n % 16))
            .send()
            .await
        {
            Ok(r) => tally.status(r.status().as_u16()),
            Err(_) => {
                tally.transport_errors.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// Oversized (413), malformed (400) and invalid (422) bodies, in turn.
async fn abuser(addr: String, stop: Arc<AtomicBool>, tally: Arc<Tally>) {
    let client = reqwest::Client::new();
    let url = format!("http://{addr}/api/v1/plan");
    let oversized = "x".repeat(9 * 1024 * 1024);
    let mut k = 0u32;
    while !stop.load(Ordering::Relaxed) {
        k += 1;
        let (body, expected) = match k % 3 {
            0 => (oversized.clone(), 413),
            1 => ("{\"grid\": {\"rows\": ".to_string(), 400),
            _ => (r#"{"grid": {"rows": ["..", "..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}"#.to_string(), 422),
        };
        // The server may close the connection on an oversized body it
        // refused, so a transport error is no fault here.
        if let Ok(r) = client
            .post(&url)
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
        {
            let status = r.status().as_u16();
            tally.status(status);
            assert!(
                status == expected || status == 503,
                "expected {expected}, got {status}"
            );
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// One session: missions back to back at ten times real time, obstacles
/// put in its way and taken out, a malformed frame now and then.
async fn session(
    addr: String,
    stop: Arc<AtomicBool>,
    tally: Arc<Tally>,
    i: usize,
) -> Result<(), String> {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/api/v1/sessions"))
        .await
        .map_err(|e| format!("session {i}: connect: {e}"))?;
    let start = json!({"type": "start", "scenario": "paper-30x30-lateral", "time_scale": 10, "state_every": 10}).to_string();
    ws.send(Message::text(start.clone()))
        .await
        .map_err(|e| e.to_string())?;
    let mut tick = Instant::now();
    let mut k = 0u64;
    let mut stopping = false;
    loop {
        if stop.load(Ordering::Relaxed) && !stopping {
            stopping = true;
            ws.send(Message::text(r#"{"type": "stop"}"#))
                .await
                .map_err(|e| e.to_string())?;
        }
        if !stopping && tick.elapsed() > Duration::from_millis(700) {
            tick = Instant::now();
            k += 1;
            let frame = match k % 4 {
                0 => "{not json".to_string(),
                1 | 2 => {
                    tally.obstacles.fetch_add(1, Ordering::Relaxed);
                    json!({"type": "add_obstacle", "id": format!("o{k}"), "appear_now": true,
                           "position_m": {"x": 20.0, "y": 15.0}, "velocity_mps": {"x": -0.3, "y": 0.0}, "radius_m": 0.4}).to_string()
                }
                _ => json!({"type": "remove_obstacle", "id": format!("o{}", k - 1)}).to_string(),
            };
            ws.send(Message::text(frame))
                .await
                .map_err(|e| format!("session {i}: send: {e}"))?;
        }
        let next = tokio::time::timeout(Duration::from_secs(15), ws.next())
            .await
            .map_err(|_| format!("session {i}: silent for 15 s"))?;
        let text = match next {
            Some(Ok(Message::Text(t))) => t,
            Some(Ok(Message::Close(c))) => {
                return Err(format!("session {i}: closed by the server: {c:?}"))
            }
            Some(Ok(_)) => continue,
            Some(Err(e)) => return Err(format!("session {i}: {e}")),
            None => return Err(format!("session {i}: the stream ended")),
        };
        let v: Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
        match v["type"].as_str() {
            Some("summary") => {
                tally.missions.fetch_add(1, Ordering::Relaxed);
                if stopping {
                    return Ok(());
                }
                ws.send(Message::text(start.clone()))
                    .await
                    .map_err(|e| e.to_string())?;
            }
            Some("error") => {
                tally.error_frames.fetch_add(1, Ordering::Relaxed);
            }
            _ => {}
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "a minute long; .ci/run runs it"]
async fn a_minute_of_mixed_load() {
    let server = start();
    let stop = Arc::new(AtomicBool::new(false));
    let tally = Arc::new(Tally::default());
    let mut sessions = Vec::new();
    for i in 0..SESSIONS {
        sessions.push(tokio::spawn(session(
            server.addr.clone(),
            stop.clone(),
            tally.clone(),
            i,
        )));
    }
    let mut load = Vec::new();
    for p in 0..PLANNERS {
        load.push(tokio::spawn(planner(
            server.addr.clone(),
            stop.clone(),
            tally.clone(),
            p as u64 * 1000,
        )));
    }
    load.push(tokio::spawn(abuser(
        server.addr.clone(),
        stop.clone(),
        tally.clone(),
    )));

    tokio::time::sleep(WARM_UP).await;
    let warm = server.rss_bytes();
    let mut peak = warm;
    let t = Instant::now();
    let mut samples = Vec::new();
    while t.elapsed() < MEASURE {
        tokio::time::sleep(Duration::from_secs(1)).await;
        let now = server.rss_bytes();
        samples.push(now / 1024);
        peak = peak.max(now);
    }
    println!("soak: resident KiB each second after the warm-up: {samples:?}");
    // Missions restart every 7 s or so, so resident memory saws up and down
    // by a few MiB; compare the highs of the first and the last 10 s.
    let window = 10.min(samples.len());
    let warm_high = *samples[..window].iter().max().unwrap() * 1024;
    let end_high = *samples[samples.len() - window..].iter().max().unwrap() * 1024;
    stop.store(true, Ordering::Relaxed);
    for l in load {
        l.await.unwrap();
    }
    let mut dropped = Vec::new();
    for s in sessions {
        if let Err(e) = s.await.unwrap() {
            dropped.push(e);
        }
    }
    let get = |c: &AtomicU64| c.load(Ordering::Relaxed);
    println!(
        "soak: {} plans answered, {} client errors (413/400/422 as sent), {} shed with 503, {} server errors, {} transport errors; \
         {} missions completed, {} obstacles injected, {} error frames; resident memory: {:.1} MiB at the warm-up's end, \
         high of the first 10 s {:.1} MiB, of the last 10 s {:.1} MiB ({:+.1} %), peak {:.1} MiB",
        get(&tally.ok),
        get(&tally.client_errors),
        get(&tally.shed_503),
        get(&tally.server_errors),
        get(&tally.transport_errors),
        get(&tally.missions),
        get(&tally.obstacles),
        get(&tally.error_frames),
        warm as f64 / 1048576.0,
        warm_high as f64 / 1048576.0,
        end_high as f64 / 1048576.0,
        (end_high as f64 / warm_high as f64 - 1.0) * 100.0,
        peak as f64 / 1048576.0,
    );
    assert_eq!(get(&tally.server_errors), 0, "5xx other than 503");
    assert_eq!(get(&tally.transport_errors), 0, "plan connections failed");
    assert!(
        dropped.is_empty(),
        "{} sessions dropped: {:?}",
        dropped.len(),
        &dropped[..dropped.len().min(5)]
    );
    assert!(
        get(&tally.ok) > 100 && get(&tally.missions) > SESSIONS as u64,
        "the load ran"
    );
    assert!(
        get(&tally.error_frames) > 0,
        "malformed frames were answered"
    );
    assert!(
        (end_high as f64) <= warm_high as f64 * 1.10,
        "resident memory grew from {warm_high} to {end_high} bytes"
    );
}
