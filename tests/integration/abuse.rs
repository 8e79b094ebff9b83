//! Attacks on the real binary (default limits unless a test says
//! otherwise, loopback), each followed by the checks a pod's probes and its
//! neighbours care about: `/healthz` from another connection keeps a p99
//! under 100 ms while the attack runs, the attack gets its documented
//! answer, the server's peak resident memory stays under 512 MiB (the
//! shipped manifest allows 1 GiB), and the server answers normally right
//! after. The attacks run one at a time: each has the machine to itself.

use crate::common;

use std::time::{Duration, Instant};

use common::Binary;
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Every wait here is bounded by this.
const WAIT: Duration = Duration::from_secs(60);

/// The `/healthz` p99 every attack must leave.
const HEALTHZ_P99: Duration = Duration::from_millis(100);

/// The peak resident memory every attack must leave (docs/limits.md).
const RSS_BOUND_BYTES: u64 = 512 * 1024 * 1024;

/// One attack at a time.
async fn serial() -> tokio::sync::MutexGuard<'static, ()> {
    static SERIAL: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());
    SERIAL.lock().await
}

/// Checks the server's peak memory and that it still plans, then stops it.
async fn survived(server: Binary, attack: &str) {
    plans_normally(&server.addr).await;
    let peak = server.peak_rss_bytes();
    eprintln!("{attack}: peak RSS {} MiB", peak >> 20);
    assert!(
        peak < RSS_BOUND_BYTES,
        "{attack}: peak RSS {} MiB",
        peak >> 20
    );
}

/// `n` timed `/healthz` requests on one fresh keep-alive connection, 20 ms
/// apart (and on until `busy` turns false), and their p99.
async fn healthz_p99(addr: &str, n: usize) -> Duration {
    healthz_p99_while(addr, n, &std::sync::atomic::AtomicBool::new(false)).await
}

async fn healthz_p99_while(addr: &str, n: usize, busy: &std::sync::atomic::AtomicBool) -> Duration {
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

async fn readyz(addr: &str) -> Value {
    reqwest::get(format!("http://{addr}/readyz"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

async fn connect(addr: &str) -> Ws {
    tokio_tungstenite::connect_async(format!("ws://{addr}/api/v1/sessions"))
        .await
        .unwrap()
        .0
}

async fn send(ws: &mut Ws, m: &Value) {
    ws.send(Message::Text(m.to_string().into())).await.unwrap();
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
async fn plans_normally(addr: &str) {
    let res = reqwest::Client::new()
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(r#"{"grid": {"rows": ["....", ".@@.", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 2}}"#)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heavy_sessions_at_full_speed_do_not_starve_healthz() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    let addr = server.addr.clone();
    // Four sessions with the heaviest controller the cost model lets in
    // (101 × 101 samples, 240 roll-out steps: 2.45 million a tick), at
    // full speed.
    let heavy = json!({"type": "start", "scenario": "crossing-port", "time_scale": 0,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60},
        "dt_s": 1.0, "obstacles": [], "state_every": 10});
    let sessions: Vec<_> = (0..4)
        .map(|_| {
            let (heavy, addr) = (heavy.clone(), addr.clone());
            tokio::spawn(async move {
                let mut ws = connect(&addr).await;
                send(&mut ws, &heavy).await;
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
                send(&mut ws, &json!({"type": "stop"})).await;
                until(&mut ws, "summary").await;
                states
            })
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(500)).await;
    let p99 = healthz_p99(&addr, 100).await;
    eprintln!("healthz p99 under four heavy sessions: {p99:?}");
    assert!(p99 < HEALTHZ_P99, "healthz p99 {p99:?}");
    for s in sessions {
        assert!(s.await.unwrap() > 0, "every heavy session made progress");
    }
    survived(server, "four heavy sessions").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn static_cells_dropped_into_big_paused_sessions_do_not_starve_healthz() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    let addr = server.addr.clone();
    // Two paused sessions on a free 2048 × 2048 grid, each sent 40
    // add_static messages (each rebuilds the distance field).
    let rows = vec![".".repeat(2048); 2048];
    let open = json!({"type": "start", "time_scale": 1, "grid": {"rows": rows},
        "start": {"x": 2, "y": 2}, "goal": {"x": 2040, "y": 2}});
    let started = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let busy = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let attackers: Vec<_> = (0..2)
        .map(|k| {
            let (open, started, addr) = (open.clone(), started.clone(), addr.clone());
            tokio::spawn(async move {
                let mut ws = connect(&addr).await;
                send(&mut ws, &open).await;
                until(&mut ws, "session").await;
                send(&mut ws, &json!({"type": "pause"})).await;
                started.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                for i in 0..40u32 {
                    let cell = json!({"x": 100 + i * 7 + k, "y": 1000});
                    send(&mut ws, &json!({"type": "add_static", "cells": [cell]})).await;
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
    let probing = {
        let (busy, addr) = (busy.clone(), addr.clone());
        tokio::spawn(async move {
            // From the moment both sessions run until their floods are done.
            while started.load(std::sync::atomic::Ordering::Relaxed) < 2 {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
            healthz_p99_while(&addr, 50, &busy).await
        })
    };
    for a in attackers {
        assert_eq!(a.await.unwrap(), 40);
    }
    busy.store(false, std::sync::atomic::Ordering::Relaxed);
    let p99 = probing.await.unwrap();
    eprintln!("healthz p99 under add_static floods on 2048² sessions: {p99:?}");
    assert!(p99 < HEALTHZ_P99, "healthz p99 {p99:?}");
    survived(server, "add_static floods on two 2048² sessions").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deadlines_hold_whatever_else_is_running() {
    let _serial = serial().await;
    // One compute thread, busy with a simulation that runs to its own
    // deadline (the default 30 s); a plan queued behind it is answered 503
    // by its own (the default 5 s), not when the thread frees up.
    let server = Binary::start(&["--max-concurrent-plans", "1"]);
    let addr = server.addr.clone();
    // The heaviest controller allowed (about 10 ms a tick) over 1 km of open water.
    let long = json!({"grid": {"occupancy": {"width": 1024, "height": 1024, "data": vec![0; 1024 * 1024]}},
        "start": {"x": 1, "y": 1}, "goal": {"x": 1020, "y": 1020}, "max_time_s": 3600, "dt_s": 1.0,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60}});
    let sim = {
        let addr = addr.clone();
        tokio::spawn(async move {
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
        })
    };
    tokio::time::sleep(Duration::from_millis(500)).await;
    let t = Instant::now();
    let res = reqwest::Client::new()
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(
            r#"{"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}}"#,
        )
        .send()
        .await
        .unwrap();
    let waited = t.elapsed();
    assert_eq!(res.status().as_u16(), 503);
    let body: Value = res.json().await.unwrap();
    assert_eq!(body["type"], "urn:auv-planner:problem:deadline-exceeded");
    eprintln!("queued plan answered after {waited:?}: {}", body["detail"]);
    // Its 5 s deadline counts from arrival, queue time included.
    assert!(waited < Duration::from_millis(5_500), "{waited:?}");
    let (status, body, took) = sim.await.unwrap();
    assert_eq!(status, 503, "{body}");
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .starts_with("the simulation exceeded its deadline of 30000 ms"),
        "{body}"
    );
    eprintln!("simulation with a 30 s deadline answered after {took:?}");
    assert!(took < Duration::from_millis(31_000), "{took:?}");
    survived(server, "a plan queued behind a 30 s simulation").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_reads_is_closed_after_the_write_timeout() {
    let _serial = serial().await;
    let server = Binary::start(&[
        "--write-timeout-ms",
        "500",
        "--session-queue-bytes",
        "65536",
    ]);
    let addr = server.addr.clone();
    // A tiny receive window, and nothing read after the handshake.
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    let stream = socket.connect(addr.parse().unwrap()).await.unwrap();
    let (mut ws, _) =
        tokio_tungstenite::client_async(format!("ws://{addr}/api/v1/sessions"), stream)
            .await
            .unwrap();
    // A long mission at full speed, a state every tick: far more than
    // the queue and the socket buffers hold.
    let rows = vec![".".repeat(1200); 5];
    // Thirty far-off buoys make every state frame a few kilobytes.
    let buoys: Vec<Value> = (0..30)
        .map(|i| {
            json!({"id": format!("buoy-{i}"), "position_m": {"x": 40.0 * f64::from(i), "y": 500.0},
            "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 0.5})
        })
        .collect();
    let start = json!({"type": "start", "time_scale": 0, "grid": {"rows": rows},
        "start": {"x": 2, "y": 2}, "goal": {"x": 1190, "y": 2}, "obstacles": buoys});
    ws.send(Message::Text(start.to_string().into()))
        .await
        .unwrap();
    let opened = Instant::now();
    while readyz(&addr).await["sessions_active"] == 0 && opened.elapsed() < WAIT {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // The server lets it go: the session ends without the client reading
    // (in about a second alone; the bound leaves room for a loaded machine).
    let t = Instant::now();
    while readyz(&addr).await["sessions_active"] != 0 {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the session is still open"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    eprintln!(
        "a client that never reads was let go after {:?}",
        t.elapsed()
    );
    assert!(healthz_p99(&addr, 10).await < HEALTHZ_P99);
    drop(ws);
    survived(server, "a session client that never reads").await;
}

/// The HTTP status of the first answer on `s`, if one comes within `wait`.
async fn status_of(s: &mut tokio::net::TcpStream, wait: Duration) -> Option<String> {
    let mut buf = vec![0u8; 4096];
    let n = tokio::time::timeout(wait, s.read(&mut buf))
        .await
        .ok()?
        .ok()?;
    let text = String::from_utf8_lossy(&buf[..n]).to_string();
    text.split(' ').nth(1).map(str::to_string)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_bodies_cannot_pile_up_memory_and_time_out() {
    let _serial = serial().await;
    let server = Binary::start(&[
        "--max-inflight-body-bytes",
        "4194304",
        "--body-read-timeout-ms",
        "1000",
    ]);
    let addr = server.addr.clone();
    // Forty uploads that each announce a 1 MiB body and send 10 bytes.
    let mut slow = Vec::new();
    for _ in 0..40 {
        let mut s = tokio::net::TcpStream::connect(&addr).await.unwrap();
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
        statuses.push(
            status_of(s, Duration::from_secs(10))
                .await
                .unwrap_or_default(),
        );
    }
    let count = |code: &str| statuses.iter().filter(|s| *s == code).count();
    eprintln!(
        "40 slow bodies: {} answered 503 at once, {} timed out with 408",
        count("503"),
        count("408")
    );
    assert_eq!(count("503"), 36, "{statuses:?}");
    // The four admitted ones were cut off by the body timeout.
    assert_eq!(count("408"), 4, "{statuses:?}");
    assert!(healthz_p99(&addr, 20).await < HEALTHZ_P99);
    drop(slow);
    survived(server, "forty slow bodies").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn huge_and_fragmented_messages_are_decoded_in_bounded_memory() {
    use tokio_tungstenite::tungstenite::protocol::frame::coding::{Data, OpCode};
    use tokio_tungstenite::tungstenite::protocol::frame::Frame;
    let _serial = serial().await;
    let server = Binary::start(&[]);
    let addr = server.addr.clone();
    // A start frame just under the 8 MiB limit: a 1024² map and 380 000
    // static cells to drop in later (before, one such frame took 57 times
    // its size).
    let rows = vec![".".repeat(1024); 1024];
    let events: Vec<Value> = (0..380)
        .map(|e| {
            let cells: Vec<Value> = (0..1000)
                .map(|i| json!({"x": 10 + i % 1000, "y": 10 + e}))
                .collect();
            json!({"at_s": 3000, "cells": cells})
        })
        .collect();
    let start = json!({"type": "start", "time_scale": 1, "grid": {"rows": rows},
        "start": {"x": 2, "y": 2}, "goal": {"x": 1000, "y": 2}, "max_time_s": 3600,
        "static_events": events});
    let text = start.to_string();
    assert!(
        text.len() > 7_500_000 && text.len() < 8 * 1024 * 1024,
        "{}",
        text.len()
    );
    let mut ws = connect(&addr).await;
    ws.send(Message::Text(text.into())).await.unwrap();
    let session = until(&mut ws, "session").await;
    assert_eq!(session["plan"]["found"], true);
    send(&mut ws, &json!({"type": "stop"})).await;
    until(&mut ws, "summary").await;
    // A 60 MB message in 1 MiB fragments: cut off at the 8 MiB limit.
    let mut ws = connect(&addr).await;
    let chunk = "a".repeat(1 << 20);
    let mut sent = 0;
    for k in 0..60 {
        let (opcode, payload) = if k == 0 {
            (
                OpCode::Data(Data::Text),
                format!("{{\"type\": \"start\", \"pad\": \"{chunk}"),
            )
        } else {
            (OpCode::Data(Data::Continue), chunk.clone())
        };
        let frame = Frame::message(payload.into_bytes(), opcode, k == 59);
        if ws.send(Message::Frame(frame)).await.is_err() {
            break;
        }
        sent += 1;
    }
    let close = loop {
        match tokio::time::timeout(WAIT, ws.next())
            .await
            .expect("an answer")
        {
            Some(Ok(Message::Close(Some(frame)))) => break Some(frame),
            Some(Ok(_)) => continue,
            _ => break None,
        }
    };
    eprintln!("a 60 MB fragmented message: {sent} MiB sent before the close {close:?}");
    let close = close.expect("a close frame");
    assert_eq!(u16::from(close.code), 1009);
    assert!(sent < 60, "the server read all of it");
    assert!(healthz_p99(&addr, 10).await < HEALTHZ_P99);
    survived(
        server,
        "an 8 MiB start frame and a 60 MB fragmented message",
    )
    .await;
}

/// A plan request on a 2048-wide serpentine, `corridors` corridors long:
/// every planner's path runs the whole length.
fn serpentine(corridors: usize) -> String {
    let width = 2048;
    let rows: Vec<String> = (0..corridors * 2 - 1)
        .map(|y| {
            if y % 2 == 0 {
                ".".repeat(width)
            } else {
                let gap = if y % 4 == 1 { width - 1 } else { 0 };
                (0..width)
                    .map(|x| if x == gap { '.' } else { '@' })
                    .collect()
            }
        })
        .collect();
    let goal_x = if corridors % 2 == 1 { width - 1 } else { 0 };
    json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0},
        "goal": {"x": goal_x, "y": corridors * 2 - 2}})
    .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_largest_answers_to_clients_that_never_read_are_let_go() {
    let _serial = serial().await;
    // A deadline no load can reach: every answer is the largest one (a 503
    // past a 5 s deadline on a busy machine would be a small answer, sent
    // whole, and its connection kept alive for the next request).
    let server = Binary::start(&["--write-timeout-ms", "2000", "--plan-deadline-ms", "60000"]);
    let addr = server.addr.clone();
    // Past the answer limit: refused with the reason, before any is built.
    let too_big = reqwest::Client::new()
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(serpentine(SERPENTINE_CORRIDORS + 40))
        .send()
        .await
        .unwrap();
    assert_eq!(too_big.status().as_u16(), 422);
    let problem: Value = too_big.json().await.unwrap();
    assert_eq!(
        problem["type"],
        "urn:auv-planner:problem:response-too-large"
    );
    // Just under it, four times over, from sockets that never read.
    let body = serpentine(SERPENTINE_CORRIDORS);
    let mut sockets = Vec::new();
    for _ in 0..4 {
        let socket = tokio::net::TcpSocket::new_v4().unwrap();
        socket.set_recv_buffer_size(4096).unwrap();
        let mut s = socket.connect(addr.parse().unwrap()).await.unwrap();
        let head = format!(
            "POST /api/v1/plan HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n",
            body.len()
        );
        s.write_all(head.as_bytes()).await.unwrap();
        s.write_all(body.as_bytes()).await.unwrap();
        sockets.push(s);
    }
    let baseline = 1; // the probe's own connection
    let t = Instant::now();
    // Each answer is built, stalls in the socket, and is dropped.
    let mut seen_busy = false;
    loop {
        let open = readyz(&addr).await["connections_open"].as_u64().unwrap();
        seen_busy |= open > baseline;
        if seen_busy && open == baseline {
            break;
        }
        assert!(t.elapsed() < WAIT, "{open} connections still open");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    eprintln!(
        "four unread answers of the largest size let go after {:?}",
        t.elapsed()
    );
    assert!(healthz_p99(&addr, 10).await < HEALTHZ_P99);
    drop(sockets);
    survived(server, "four unread answers of the largest size").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn placing_and_writing_a_large_answer_stop_at_the_deadline() {
    let _serial = serial().await;
    // A deadline that the decoding and the search meet (a tenth of the
    // work) and the answer does not: classic A*'s path along a
    // georeferenced serpentine, 492 000 points, takes most of the work to
    // place on the Earth and to write. The work is measured first, with the
    // default deadline (the answer's headers come once it is written), so
    // that the deadline falls after the search on any machine.
    let mut body: Value = serde_json::from_str(&serpentine(SERPENTINE_CORRIDORS)).unwrap();
    body["grid"]["georef"] = json!({"origin": {"lat": 36.6, "lon": -122.2}, "resolution_m": 10});
    body["planners"] = json!(["astar"]);
    let whole = {
        let server = Binary::start(&[]);
        let t = Instant::now();
        let res = reqwest::Client::new()
            .post(format!("http://{}/api/v1/plan", server.addr))
            .header("content-type", "application/json")
            .body(body.to_string())
            .send()
            .await
            .unwrap();
        assert_eq!(res.status().as_u16(), 200);
        t.elapsed()
    };
    let deadline = (whole * 2 / 5).max(Duration::from_millis(150));
    eprintln!("the whole answer takes {whole:?}; the deadline: {deadline:?}");
    let server = Binary::start(&["--plan-deadline-ms", &deadline.as_millis().to_string()]);
    let t = Instant::now();
    let res = reqwest::Client::new()
        .post(format!("http://{}/api/v1/plan", server.addr))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = res.status().as_u16();
    let problem: Value = res.json().await.unwrap();
    let took = t.elapsed();
    let freed = threads_free(&server.addr).await;
    let detail = problem["detail"].as_str().unwrap_or_default();
    eprintln!("a large answer: {status} after {took:?}, threads free {freed:?} later: {detail}");
    assert_eq!((status, problem["type"].as_str()), (503, Some(DEADLINE)));
    assert!(
        detail.ends_with("while putting the paths in map and Earth coordinates")
            || detail.ends_with("while writing the answer"),
        "stopped after the search: {detail}"
    );
    assert!(took <= deadline + deadline / 10, "answered after {took:?}");
    assert!(
        freed <= FREED_WITHIN,
        "threads busy {freed:?} after the answer"
    );
    survived(server, "a large answer past its deadline").await;
}

/// Corridors of the largest serpentine whose answer fits the limit: classic
/// A*'s path of about 492 000 cells listed as cells, in metres and raw,
/// and improved A*'s raw path, 1.97 M points of 2 M.
const SERPENTINE_CORRIDORS: usize = 240;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn made_up_methods_share_one_metrics_label() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    let addr = server.addr.clone();
    let metrics = || async {
        reqwest::get(format!("http://{}/metrics", addr))
            .await
            .unwrap()
            .text()
            .await
            .unwrap()
    };
    let before = metrics().await.len();
    // 300 requests, each with its own 2000-letter method.
    for i in 0..300u32 {
        let method: String = (0..2000)
            .map(|k| char::from(b'A' + ((i * 7 + k * 13) % 26) as u8))
            .collect();
        let mut s = tokio::net::TcpStream::connect(&addr).await.unwrap();
        s.write_all(
            format!("{method} /healthz HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n")
                .as_bytes(),
        )
        .await
        .unwrap();
        let status = status_of(&mut s, WAIT).await;
        assert!(status.is_some(), "no answer to a made-up method");
    }
    let text = metrics().await;
    let other = text
        .lines()
        .find(|l| {
            l.starts_with("auv_planner_http_requests_total{") && l.contains("method=\"other\"")
        })
        .expect("one line for the unknown methods");
    eprintln!(
        "/metrics grew from {before} to {} bytes: {other}",
        text.len()
    );
    assert!(other.ends_with(" 300"), "{other}");
    assert!(healthz_p99(&addr, 10).await < HEALTHZ_P99);
    assert!(
        text.len() < before + 4096,
        "/metrics grew to {} bytes",
        text.len()
    );
    survived(server, "300 made-up methods").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idle_connections_cannot_exhaust_descriptors_or_the_cap() {
    let _serial = serial().await;
    // 256 descriptors, and 300 connections that send nothing.
    let server = Binary::start_limited(&[], Some(256));
    let addr = server.addr.clone();
    let mut idle = Vec::new();
    for _ in 0..300 {
        idle.push(tokio::net::TcpStream::connect(&addr).await.unwrap());
    }
    let p99 = healthz_p99(&addr, 50).await;
    eprintln!("healthz p99 beside 300 idle connections under ulimit -n 256: {p99:?}");
    assert!(p99 < HEALTHZ_P99, "healthz p99 {p99:?}");
    // The oldest quiet ones were closed to make room.
    let mut closed = 0;
    for s in &mut idle {
        let mut buf = [0u8; 1];
        if let Ok(Ok(0) | Err(_)) =
            tokio::time::timeout(Duration::from_millis(5), s.read(&mut buf)).await
        {
            closed += 1;
        }
    }
    eprintln!("{closed} of the 300 idle connections were closed to make room");
    assert!(closed > 0);
    drop(idle);
    survived(server, "300 idle connections under ulimit -n 256").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_headers_and_quiet_keep_alives_are_closed_and_busy_caps_answer_503() {
    let _serial = serial().await;
    let server = Binary::start(&[
        "--max-connections",
        "8",
        "--header-read-timeout-ms",
        "1000",
        "--keep-alive-timeout-ms",
        "1500",
    ]);
    let addr = server.addr.clone();
    // Eight connections trickling a request's headers: busy, so none can
    // be closed to make room.
    let mut slow = Vec::new();
    for _ in 0..8 {
        let mut s = tokio::net::TcpStream::connect(&addr).await.unwrap();
        s.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n")
            .await
            .unwrap();
        slow.push(s);
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    // A ninth is refused at once.
    let mut ninth = tokio::net::TcpStream::connect(&addr).await.unwrap();
    assert_eq!(
        status_of(&mut ninth, Duration::from_secs(2))
            .await
            .as_deref(),
        Some("503")
    );
    // The slow ones are cut off by the header timeout.
    let t = Instant::now();
    for s in &mut slow {
        let mut buf = [0u8; 256];
        let read = tokio::time::timeout(Duration::from_secs(5), s.read(&mut buf))
            .await
            .expect("closed within the header timeout");
        assert!(matches!(read, Ok(0) | Err(_)), "{read:?}");
    }
    let cut = t.elapsed();
    eprintln!("slow headers cut off {cut:?} after the refusal");
    assert!(cut < Duration::from_millis(1500), "{cut:?}");
    // A kept-alive connection that goes quiet is closed after 1.5 s.
    let mut kept = tokio::net::TcpStream::connect(&addr).await.unwrap();
    kept.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await
        .unwrap();
    assert_eq!(
        status_of(&mut kept, Duration::from_secs(2))
            .await
            .as_deref(),
        Some("200")
    );
    let t = Instant::now();
    let mut buf = [0u8; 256];
    let read = tokio::time::timeout(Duration::from_secs(5), kept.read(&mut buf))
        .await
        .expect("closed within the keep-alive timeout");
    assert!(matches!(read, Ok(0) | Err(_)), "{read:?}");
    let quiet = t.elapsed();
    eprintln!("a quiet keep-alive connection closed after {quiet:?}");
    assert!(
        quiet > Duration::from_millis(1400) && quiet < Duration::from_millis(2500),
        "{quiet:?}"
    );
    assert!(healthz_p99(&addr, 10).await < HEALTHZ_P99);
    survived(server, "slow headers at the connection cap").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sessions_hold_no_more_memory_than_they_reserve() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    let addr = server.addr.clone();
    // Paused missions on 2048 × 2048 maze-like maps until the sessions'
    // 384 MiB are spoken for: each reserves its bound, and the server's
    // memory grows by no more than that.
    let comb: Value = serde_json::from_str(&common::comb_request(2048)).unwrap();
    let start = json!({"type": "start", "time_scale": 1, "grid": comb["grid"],
        "start": comb["start"], "goal": comb["goal"]});
    let before = server.rss_bytes();
    let mut live = Vec::new();
    let refused = loop {
        let mut ws = connect(&addr).await;
        send(&mut ws, &start).await;
        let first = loop {
            let v = next_text(&mut ws).await;
            if v["type"] == "session" || v["type"] == "error" {
                break v;
            }
        };
        if first["type"] == "error" {
            break first["message"].as_str().unwrap().to_string();
        }
        send(&mut ws, &json!({"type": "pause"})).await;
        live.push(ws);
        assert!(live.len() < 10, "the memory budget never filled");
    };
    let ready = readyz(&addr).await;
    let reserved = ready["session_memory_reserved_bytes"].as_u64().unwrap();
    let grown = server.rss_bytes().saturating_sub(before);
    eprintln!(
        "{} missions on 2048² mazes reserved {} MiB; resident memory grew {} MiB; the next: {refused}",
        live.len(),
        reserved >> 20,
        grown >> 20
    );
    assert_eq!(live.len(), 2);
    assert!(refused.contains("more than the"), "{refused}");
    assert!(grown <= reserved, "grew {grown} bytes, reserved {reserved}");
    let p99 = healthz_p99(&addr, 20).await;
    assert!(
        p99 < HEALTHZ_P99,
        "healthz p99 {p99:?} beside the big missions"
    );
    // Their reservations come back as they end.
    drop(live);
    let t = Instant::now();
    while readyz(&addr).await["session_memory_reserved_bytes"] != 0 {
        assert!(t.elapsed() < WAIT);
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    survived(server, "missions up to the sessions' memory").await;
}

/// The plan deadline with default flags (an answer may take 10 % past it).
const PLAN_DEADLINE: Duration = Duration::from_millis(5_000);
/// The plan deadline of the tests whose heavy requests must outlast it:
/// short enough that they do on a fast machine too (24 999 slivers across
/// every row take 1.5 s there, the short ones 0.4 s).
const HEAVY_DEADLINE: Duration = Duration::from_millis(800);
const HEAVY_DEADLINE_FLAG: &str = "800";
/// A request that burns in under [`HEAVY_DEADLINE`] on a fast machine may
/// reach it on a slow day: answered, or stopped there.
const BURNED_IN_OR_STOPPED: &[(u16, &str)] = &[(200, ""), (503, DEADLINE)];

/// The compute threads' work a stopped request may leave after its answer.
const FREED_WITHIN: Duration = Duration::from_millis(100);

/// POSTs `body` to `/api/v1/plan`: the status, the problem type, and how long.
async fn post_plan(addr: &str, body: String) -> (u16, String, Duration) {
    let t = Instant::now();
    let res = tokio::time::timeout(
        WAIT,
        reqwest::Client::new()
            .post(format!("http://{addr}/api/v1/plan"))
            .header("content-type", "application/json")
            .body(body)
            .send(),
    )
    .await
    .expect("an answer in time")
    .unwrap();
    let status = res.status().as_u16();
    let kind = res
        .json::<Value>()
        .await
        .ok()
        .and_then(|v| v["type"].as_str().map(str::to_string))
        .unwrap_or_default();
    (status, kind, t.elapsed())
}

/// Waits until no compute thread runs; how long that took.
async fn threads_free(addr: &str) -> Duration {
    let t = Instant::now();
    while readyz(addr).await["compute_running"] != 0 {
        assert!(t.elapsed() < WAIT, "the compute threads never came free");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    t.elapsed()
}

/// One attack on the plan route, `copies` at once, and what it must leave:
/// each answer `status` with problem type `kind` (empty for a 200) within
/// the deadline plus 10 %; the compute threads free within 100 ms of the
/// last answer; a small plan from another client, sent while the attack
/// runs, answered 200 before its own deadline; and the server's peak
/// memory under `rss_bound` over what it held before.
async fn stage_attack(
    server: &Binary,
    name: &str,
    body: &str,
    copies: usize,
    status: u16,
    kind: &str,
    rss_bound: u64,
) -> Duration {
    stage_attack_within(
        server,
        name,
        body,
        copies,
        &[(status, kind)],
        rss_bound,
        PLAN_DEADLINE,
    )
    .await
}

/// [`stage_attack`] on a server started with `deadline` as its plan
/// deadline, each answer one of `answers` (status, problem type).
async fn stage_attack_within(
    server: &Binary,
    name: &str,
    body: &str,
    copies: usize,
    answers: &[(u16, &str)],
    rss_bound: u64,
    deadline: Duration,
) -> Duration {
    let addr = server.addr.clone();
    let before = server.rss_bytes();
    let attacks: Vec<_> = (0..copies)
        .map(|_| tokio::spawn(post_plan_owned(addr.clone(), body.to_string())))
        .collect();
    tokio::time::sleep(Duration::from_millis(200)).await;
    let small = post_plan(
        &addr,
        r#"{"grid": {"rows": ["....", ".@@.", "...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 2}}"#
            .to_string(),
    )
    .await;
    let mut slowest = Duration::ZERO;
    let mut got = Vec::new();
    for a in attacks {
        let (s, k, took) = a.await.unwrap();
        assert!(
            answers.contains(&(s, k.as_str())),
            "{name}: {s} {k}, not one of {answers:?}"
        );
        got.push(s);
        assert!(
            took <= deadline + deadline / 10,
            "{name}: answered after {took:?}"
        );
        slowest = slowest.max(took);
    }
    let freed = threads_free(&addr).await;
    eprintln!(
        "{name}: {copies} answered {got:?} within {slowest:?}, threads free {freed:?} later; \
         a small plan beside it: {} after {:?}",
        small.0, small.2
    );
    assert!(
        freed <= FREED_WITHIN,
        "{name}: threads busy {freed:?} after the answers"
    );
    assert_eq!(small.0, 200, "{name}: the small plan got {}", small.0);
    assert!(
        small.2 < deadline,
        "{name}: the small plan took {:?}",
        small.2
    );
    let grown = server.peak_rss_bytes().saturating_sub(before);
    eprintln!(
        "{name}: peak memory {} MiB over the {} MiB before",
        grown >> 20,
        before >> 20
    );
    assert!(
        grown < rss_bound,
        "{name}: peak memory grew {} MiB",
        grown >> 20
    );
    slowest
}

async fn post_plan_owned(addr: String, body: String) -> (u16, String, Duration) {
    post_plan(&addr, body).await
}

const INVALID_GRID: &str = "urn:auv-planner:problem:invalid-grid";
const INVALID_BODY: &str = "urn:auv-planner:problem:invalid-body";
const DEADLINE: &str = "urn:auv-planner:problem:deadline-exceeded";
const MIB: u64 = 1 << 20;

/// What `copies` plans of `body` at once may add to the server's memory:
/// each at most twice its body and its grid's documented bound (100 MiB
/// for a 2048² map; docs/limits.md).
fn request_bound(body: &str, copies: u64) -> u64 {
    copies * (2 * body.len() as u64 + 100 * MIB)
}

/// A ROS map of 8 × 8 free pixels with `extra` appended to its YAML.
fn ros_plan(extra: &str) -> String {
    use base64::Engine as _;
    let mut png_bytes = Vec::new();
    {
        let mut e = png::Encoder::new(&mut png_bytes, 8, 8);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Eight);
        e.write_header()
            .unwrap()
            .write_image_data(&[254; 64])
            .unwrap();
    }
    let yaml = format!(
        "image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n{extra}"
    );
    json!({"grid": {"ros_map": {"yaml": yaml,
        "image_base64": base64::engine::general_purpose::STANDARD.encode(&png_bytes)}},
        "start": {"x": 0, "y": 0}, "goal": {"x": 7, "y": 7}})
    .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn nested_and_oversized_yaml_is_refused_before_parsing() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    // 80 000 levels of flow nesting (before: 11.7 s of a compute thread
    // each), two at once; then a YAML of 20 000 bytes of comments.
    let nested = ros_plan(&format!(
        "x: {}{}\n",
        "[".repeat(80_000),
        "]".repeat(80_000)
    ));
    let took = stage_attack(
        &server,
        "deeply nested YAML",
        &nested,
        2,
        422,
        INVALID_GRID,
        32 * MIB,
    )
    .await;
    assert!(took < Duration::from_millis(500), "{took:?}");
    let long = ros_plan(&"# a comment line of padding\n".repeat(800));
    stage_attack(
        &server,
        "oversized YAML",
        &long,
        2,
        422,
        INVALID_GRID,
        32 * MIB,
    )
    .await;
    survived(server, "nested and oversized YAML").await;
}

/// A 2048 × 2048 open map whose plan crosses it, with `no_go` zones.
fn open_map_with(no_go: Value) -> String {
    let rows = vec![".".repeat(2048); 2048];
    json!({"grid": {"rows": rows}, "start": {"x": 2, "y": 2}, "goal": {"x": 2045, "y": 2045},
        "planners": ["astar"], "no_go": no_go})
    .to_string()
}

/// A closed ring of `n` positions round (`cx`, `cy`), radius `r` ± 10 %.
fn ring_round(cx: f64, cy: f64, r: f64, n: usize) -> Vec<[f64; 2]> {
    let mut ring: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let rho = r * (1.0 + 0.1 * (k % 7) as f64 / 7.0);
            [cx + rho * a.cos(), cy + rho * a.sin()]
        })
        .collect();
    ring.push(ring[0]);
    ring
}

/// A plan across the open 2048² map with a zigzag zone of 99 993 edges,
/// each across every row: more burning than the deadline allows.
fn zigzag_plan() -> String {
    let mut zigzag: Vec<[f64; 2]> = (0..99_990)
        .map(|i| [0.02 * f64::from(i), if i % 2 == 0 { -1.0 } else { 2049.0 }])
        .collect();
    // Closed round the outside, so that it crosses nothing.
    let last = zigzag[zigzag.len() - 1][0];
    zigzag.extend([[last, 2100.0], [-1.0, 2100.0], [-1.0, -1.0], zigzag[0]]);
    open_map_with(json!({"type": "Polygon", "coordinates": [zigzag]}))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heavy_zones_burn_in_time_or_stop_at_the_deadline() {
    let _serial = serial().await;
    let server = Binary::start(&["--plan-deadline-ms", HEAVY_DEADLINE_FLAG]);
    // A 20 000-vertex ring 300 cells across (before: 25 s of a thread),
    // and 99 999 vertices 1800 cells across: burned in well under a second.
    // On a slow day a ring may reach the deadline: then it is stopped there.
    for (n, r) in [(20_000, 150.0), (99_999, 900.0)] {
        let zone = json!({"type": "Polygon", "coordinates": [ring_round(1024.0, 1024.0, r, n)]});
        let body = open_map_with(zone);
        stage_attack_within(
            &server,
            &format!("a {n}-vertex ring"),
            &body,
            1,
            BURNED_IN_OR_STOPPED,
            request_bound(&body, 1),
            HEAVY_DEADLINE,
        )
        .await;
    }
    // 24 999 thin slivers (4 positions each), 200 rows tall: burned in time.
    let slivers = |tall: f64| {
        let polygons: Vec<Value> = (0..24_999)
            .map(|i| {
                let x = 0.08 * f64::from(i);
                json!([[
                    [x, 100.0],
                    [x + 0.02, 100.0],
                    [x + 30.0, 100.0 + tall],
                    [x, 100.0]
                ]])
            })
            .collect();
        open_map_with(json!({"type": "MultiPolygon", "coordinates": polygons}))
    };
    let short = slivers(200.0);
    stage_attack_within(
        &server,
        "24 999 short slivers",
        &short,
        1,
        BURNED_IN_OR_STOPPED,
        request_bound(&short, 1),
        HEAVY_DEADLINE,
    )
    .await;
    // The same across every row (before: about 45 minutes of a thread):
    // more than the deadline allows, stopped at it, two at once.
    let tall = slivers(1900.0);
    stage_attack_within(
        &server,
        "24 999 slivers across every row",
        &tall,
        2,
        &[(503, DEADLINE)],
        request_bound(&tall, 2),
        HEAVY_DEADLINE,
    )
    .await;
    // A zigzag of 99 993 edges, each across every row: more work than the
    // deadline allows, stopped at it, two at once.
    let zigzag = zigzag_plan();
    stage_attack_within(
        &server,
        "a zigzag across every row",
        &zigzag,
        2,
        &[(503, DEADLINE)],
        request_bound(&zigzag, 2),
        HEAVY_DEADLINE,
    )
    .await;
    survived(server, "heavy zones on 2048²").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_million_positions_are_refused_while_they_stream() {
    let _serial = serial().await;
    let server = Binary::start(&[]);
    // 1.3 million positions, 7.8 MB (before: a 252 MiB peak for one).
    let ring: Vec<[u8; 2]> = vec![[1, 1]; 1_300_000];
    let body = json!({"grid": {"rows": ["....", "....", "...."]}, "start": {"x": 0, "y": 0},
        "goal": {"x": 3, "y": 2}, "no_go": {"type": "Polygon", "coordinates": [ring]}})
    .to_string();
    assert!(
        body.len() > 7_500_000 && body.len() < 8 << 20,
        "{}",
        body.len()
    );
    // Twice the body, for the two at once, and a little for the allocator.
    let bound = 2 * 2 * body.len() as u64 + 16 * MIB;
    stage_attack(
        &server,
        "a million positions",
        &body,
        2,
        422,
        INVALID_BODY,
        bound,
    )
    .await;
    survived(server, "a million positions").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flood_behind_busy_threads_is_bounded_in_bytes_and_expires() {
    let _serial = serial().await;
    let server = Binary::start(&["--plan-deadline-ms", HEAVY_DEADLINE_FLAG]);
    let addr = server.addr.clone();
    // Both threads busy to the deadline.
    let heavy = zigzag_plan();
    let busy: Vec<_> = (0..2)
        .map(|_| tokio::spawn(post_plan_owned(addr.clone(), heavy.clone())))
        .collect();
    while readyz(&addr).await["compute_running"] != 2 {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let before = server.rss_bytes();
    tokio::time::sleep(Duration::from_millis(300)).await;
    // A small plan queued first; then 60 bodies of 7.8 MB, 6 at a time
    // (before: 526 MiB held after the last answer).
    let small = tokio::spawn(post_plan_owned(
        addr.clone(),
        r#"{"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}}"#
            .to_string(),
    ));
    let rows = vec![".".repeat(1900); 4100];
    let flood =
        json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": 5, "y": 5}})
            .to_string();
    assert!(
        flood.len() > 7_500_000 && flood.len() < 8 << 20,
        "{}",
        flood.len()
    );
    let mut statuses = Vec::new();
    let mut most_queued = 0u64;
    for _ in 0..10 {
        let wave: Vec<_> = (0..6)
            .map(|_| tokio::spawn(post_plan_owned(addr.clone(), flood.clone())))
            .collect();
        most_queued = most_queued.max(readyz(&addr).await["queued_body_bytes"].as_u64().unwrap());
        for w in wave {
            let (s, kind, took) = w.await.unwrap();
            assert!(took <= HEAVY_DEADLINE + HEAVY_DEADLINE / 10, "{took:?}");
            statuses.push((s, kind));
        }
    }
    let overloaded = statuses
        .iter()
        .filter(|(s, k)| *s == 503 && k.ends_with(":overloaded"))
        .count();
    eprintln!(
        "60 bodies of 7.8 MB behind busy threads: {overloaded} refused at once, {} queued bytes at most",
        most_queued
    );
    assert!(most_queued <= 32 * MIB, "{most_queued}");
    // The first wave came while the threads were busy: of its six, only
    // as many as the 32 MiB budget holds could wait; the rest were refused.
    let fit = (32 * MIB / flood.len() as u64) as usize;
    assert!(overloaded >= 6 - fit, "{overloaded} refused, {fit} fit");
    for b in busy {
        let (s, kind, _) = b.await.unwrap();
        assert_eq!((s, kind.as_str()), (503, DEADLINE));
    }
    let (s, _, took) = small.await.unwrap();
    assert_eq!(s, 200, "the small plan queued behind the busy threads");
    assert!(took < HEAVY_DEADLINE + HEAVY_DEADLINE / 10, "{took:?}");
    assert!(threads_free(&addr).await <= Duration::from_secs(1));
    let grown = server.peak_rss_bytes().saturating_sub(before);
    eprintln!("peak memory grew {} MiB under the flood", grown >> 20);
    // The queued bodies' budget, the bodies being read (6 at once), and
    // the two threads' work on them.
    assert!(
        grown < 32 * MIB + 6 * 8 * MIB + 2 * 100 * MIB,
        "{} MiB",
        grown >> 20
    );
    survived(server, "a flood of large bodies behind busy threads").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn readyz_says_saturated_while_requests_miss_their_deadlines() {
    let _serial = serial().await;
    // One compute thread, held by a simulation for 6 s; plans have 1 s.
    let server = Binary::start(&[
        "--max-concurrent-plans",
        "1",
        "--plan-deadline-ms",
        "1000",
        "--simulate-deadline-ms",
        "6000",
    ]);
    let addr = server.addr.clone();
    let status = |addr: String| async move {
        let res = reqwest::get(format!("http://{addr}/readyz")).await.unwrap();
        let code = res.status().as_u16();
        (code, res.json::<Value>().await.unwrap())
    };
    assert_eq!(status(addr.clone()).await.0, 200);
    let long = json!({"grid": {"occupancy": {"width": 1024, "height": 1024, "data": vec![0; 1024 * 1024]}},
        "start": {"x": 1, "y": 1}, "goal": {"x": 1020, "y": 1020}, "max_time_s": 3600, "dt_s": 1.0,
        "dwa": {"surge_samples": 101, "yaw_rate_samples": 101, "horizon_s": 60}});
    let sim = {
        let addr = addr.clone();
        tokio::spawn(async move {
            reqwest::Client::new()
                .post(format!("http://{addr}/api/v1/simulate"))
                .header("content-type", "application/json")
                .body(long.to_string())
                .send()
                .await
                .unwrap()
                .status()
                .as_u16()
        })
    };
    while readyz(&addr).await["compute_running"] != 1 {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    // Ready while busy: nothing has missed its deadline yet.
    assert_eq!(status(addr.clone()).await.0, 200);
    // A plan queued behind it misses its deadline.
    let (s, kind, _) = post_plan(
        &addr,
        r#"{"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}}"#
            .to_string(),
    )
    .await;
    assert_eq!((s, kind.as_str()), (503, DEADLINE));
    let missed = Instant::now();
    let (code, body) = status(addr.clone()).await;
    assert_eq!(
        (code, body["status"].as_str()),
        (503, Some("saturated")),
        "{body}"
    );
    // Ready again once no request has missed its deadline for 2 s, the
    // simulation still running.
    let mut ready_after = None;
    while missed.elapsed() < Duration::from_millis(3500) {
        let (code, body) = status(addr.clone()).await;
        if code == 200 {
            assert_eq!(body["compute_running"], 1, "{body}");
            ready_after = Some(missed.elapsed());
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let ready_after = ready_after.expect("ready again within 3.5 s of the last miss");
    eprintln!("/readyz: saturated after a missed deadline, ready again {ready_after:?} later");
    assert!(
        ready_after >= Duration::from_millis(1900),
        "{ready_after:?}"
    );
    assert_eq!(sim.await.unwrap(), 503);
    survived(server, "a missed deadline behind a busy thread").await;
}
