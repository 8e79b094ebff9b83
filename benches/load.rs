//! End-to-end load on the real server over loopback: `POST /api/v1/plan`
//! throughput and latency at 1, 8 and 64 keep-alive connections, and live
//! WebSocket sessions in real time (time scale 1, a state every 100 ms).
//!
//! By default it starts the release binary on a free loopback port
//! (`--max-sessions 4096 --max-connections 8192 --session-memory-bytes
//! 4294967296`) and stops it at the end; `--addr HOST:PORT` loads
//! a server that is already running instead (then no memory figure). Every
//! run is bounded: at most `--max-requests` requests or `--duration-s`
//! seconds per measurement, and `--session-window-s` seconds per session
//! level.
//!
//! ```text
//! cargo bench --bench load                          # plans, then sessions
//! cargo bench --bench load -- plans --connections 64
//! cargo bench --bench load -- sessions --sessions 500,750
//! ```
//!
//! Targets on a 2-core machine: 5000 plans/s on the 64×64 grid with p99
//! under 10 ms at 64 connections; 500 sessions with state lag p99 under
//! 20 ms and no session dropped.

mod common;

use common::figures::{count, num, text, Figures};

use std::net::SocketAddr;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use auv_planner::grid::{Cell, Grid};
use clap::{Parser, ValueEnum};
use futures_util::{SinkExt, StreamExt};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Load {
    All,
    Plans,
    Sessions,
}

#[derive(Debug, Parser)]
#[command(about = "Load generator for auv-planner (loopback only)")]
struct Args {
    /// Which load to run.
    #[arg(value_enum, default_value_t = Load::All)]
    load: Load,
    /// A running server (`127.0.0.1:8080`); default: start one.
    #[arg(long)]
    addr: Option<SocketAddr>,
    /// Concurrent keep-alive connections for the plan load.
    #[arg(long, value_delimiter = ',', default_values_t = [1, 8, 64])]
    connections: Vec<usize>,
    /// Most requests per plan measurement.
    #[arg(long, default_value_t = 30_000)]
    max_requests: usize,
    /// Longest plan measurement, in seconds.
    #[arg(long, default_value_t = 5.0)]
    duration_s: f64,
    /// Session counts to try, in order.
    #[arg(long, value_delimiter = ',', default_values_t = [250, 500, 1000])]
    sessions: Vec<usize>,
    /// How long each session level is measured, in seconds.
    #[arg(long, default_value_t = 15.0)]
    session_window_s: f64,
    /// Passed by `cargo bench`.
    #[arg(long, hide = true)]
    bench: bool,
}

/// The server binary, started on a free loopback port and killed on drop.
struct Server {
    child: Child,
    addr: SocketAddr,
}

impl Server {
    fn start() -> Self {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port")
            .port();
        let addr = SocketAddr::from(([127, 0, 0, 1], port));
        let child = Command::new(env!("CARGO_BIN_EXE_auv-planner"))
            .args([
                "serve",
                "--addr",
                &addr.to_string(),
                "--max-sessions",
                "4096",
                // Every session is a connection, and its memory is reserved.
                "--max-connections",
                "8192",
                "--session-memory-bytes",
                "4294967296",
            ])
            .env("RUST_LOG", "warn")
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the server binary starts");
        let server = Self { child, addr };
        let t = Instant::now();
        while std::net::TcpStream::connect(addr).is_err() {
            assert!(
                t.elapsed() < Duration::from_secs(10),
                "the server did not listen within 10 s"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        server
    }

    /// Resident and peak resident memory, in bytes.
    fn memory(&self) -> Option<(u64, u64)> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).ok()?;
        let field = |name: &str| {
            status
                .lines()
                .find(|l| l.starts_with(name))?
                .split_whitespace()
                .nth(1)?
                .parse::<u64>()
                .ok()
                .map(|kb| kb * 1024)
        };
        Some((field("VmRSS:")?, field("VmHWM:")?))
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

// ---------------------------------------------------------------------------
// Plans

struct Body {
    name: &'static str,
    request: Vec<u8>,
}

/// A 64×64 grid with 20 % random obstacles (fixed seed), corner to corner.
fn grid_64() -> Body {
    let mut seed = 7u64;
    loop {
        let blocked: Vec<bool> = (0..64 * 64)
            .map(|i| {
                seed = seed
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                i != 0 && i != 64 * 64 - 1 && (seed >> 40) % 5 == 0
            })
            .collect();
        let grid = Grid::from_blocked(64, 64, &blocked);
        if !grid.connected(Cell::new(0, 0), Cell::new(63, 63)) {
            continue;
        }
        let body = serde_json::json!({
            "grid": {"rows": grid.to_rows()},
            "start": {"x": 0, "y": 0},
            "goal": {"x": 63, "y": 63},
        });
        return Body {
            name: "random 64×64",
            request: http_post("/api/v1/plan", &serde_json::to_vec(&body).unwrap()),
        };
    }
}

/// A 64×64 harbour: open water with six rectangular obstacles (piers,
/// hulls) across the diagonal, corner to corner.
fn blocks_64() -> Body {
    let rects = [
        (8, 4, 6, 30),
        (20, 20, 24, 5),
        (40, 30, 5, 28),
        (14, 44, 20, 6),
        (50, 6, 10, 12),
        (28, 52, 6, 12),
    ];
    let blocked: Vec<bool> = (0..64 * 64)
        .map(|i| {
            let (x, y) = (i % 64, i / 64);
            rects
                .iter()
                .any(|&(rx, ry, w, h)| x >= rx && x < rx + w && y >= ry && y < ry + h)
        })
        .collect();
    let grid = Grid::from_blocked(64, 64, &blocked);
    assert!(grid.connected(Cell::new(0, 0), Cell::new(63, 63)));
    let body = serde_json::json!({
        "grid": {"rows": grid.to_rows()},
        "start": {"x": 0, "y": 0},
        "goal": {"x": 63, "y": 63},
    });
    Body {
        name: "harbour 64×64",
        request: http_post("/api/v1/plan", &serde_json::to_vec(&body).unwrap()),
    }
}

/// `random512-20-0.map` sent as MovingAI text, with one of its long queries.
fn map_512() -> Body {
    let dir = common::data_dir();
    let text = std::fs::read_to_string(dir.join("random512-20-0.map")).unwrap();
    let (_, scenarios) = common::load("random512-20-0.map");
    // A query of about median length for the file.
    let mut by_length = scenarios.clone();
    by_length.sort_by(|a, b| a.optimal_length.total_cmp(&b.optimal_length));
    let s = &by_length[by_length.len() / 2];
    let body = serde_json::json!({
        "grid": {"movingai": text},
        "start": {"x": s.start.x, "y": s.start.y},
        "goal": {"x": s.goal.x, "y": s.goal.y},
    });
    Body {
        name: "MovingAI 512×512",
        request: http_post("/api/v1/plan", &serde_json::to_vec(&body).unwrap()),
    }
}

fn http_post(path: &str, body: &[u8]) -> Vec<u8> {
    let mut r = format!(
        "POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    )
    .into_bytes();
    r.extend_from_slice(body);
    r
}

/// Reads one response; returns its status. `buf` is reused.
async fn read_response(stream: &mut TcpStream, buf: &mut Vec<u8>) -> std::io::Result<u16> {
    buf.clear();
    let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_string());
    let (head_len, status, length) = loop {
        if let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = std::str::from_utf8(&buf[..end]).map_err(|_| bad("head not UTF-8"))?;
            let status: u16 = head
                .get(9..12)
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| bad("no status"))?;
            let length: usize = head
                .lines()
                .find_map(|l| {
                    let (k, v) = l.split_once(':')?;
                    k.eq_ignore_ascii_case("content-length")
                        .then(|| v.trim().parse().ok())?
                })
                .ok_or_else(|| bad("no content-length"))?;
            break (end + 4, status, length);
        }
        read_more(stream, buf).await?;
    };
    while buf.len() < head_len + length {
        read_more(stream, buf).await?;
    }
    Ok(status)
}

async fn read_more(stream: &mut TcpStream, buf: &mut Vec<u8>) -> std::io::Result<()> {
    let len = buf.len();
    buf.resize(len + 64 * 1024, 0);
    let n = stream.read(&mut buf[len..]).await?;
    buf.truncate(len + n);
    if n == 0 {
        return Err(std::io::ErrorKind::UnexpectedEof.into());
    }
    Ok(())
}

struct PlanRun {
    requests: usize,
    errors: usize,
    elapsed: Duration,
    latencies_us: Vec<u32>,
}

async fn plan_load(
    addr: SocketAddr,
    request: Arc<Vec<u8>>,
    connections: usize,
    budget: usize,
    duration: Duration,
) -> PlanRun {
    let remaining = Arc::new(AtomicUsize::new(budget));
    let started = Instant::now();
    let deadline = started + duration;
    let tasks: Vec<_> = (0..connections)
        .map(|_| {
            let (request, remaining) = (request.clone(), remaining.clone());
            tokio::spawn(async move {
                let mut latencies = Vec::new();
                let mut errors = 0usize;
                let Ok(mut stream) = TcpStream::connect(addr).await else {
                    return (latencies, 1);
                };
                let _ = stream.set_nodelay(true);
                let mut buf = Vec::with_capacity(128 * 1024);
                while Instant::now() < deadline
                    && remaining
                        .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1))
                        .is_ok()
                {
                    let t = Instant::now();
                    let status = match stream.write_all(&request).await {
                        Ok(()) => read_response(&mut stream, &mut buf).await,
                        Err(e) => Err(e),
                    };
                    match status {
                        Ok(200) => latencies.push(t.elapsed().as_micros() as u32),
                        Ok(_) => errors += 1,
                        Err(_) => {
                            errors += 1;
                            break;
                        }
                    }
                }
                (latencies, errors)
            })
        })
        .collect();
    let mut run = PlanRun {
        requests: 0,
        errors: 0,
        elapsed: Duration::ZERO,
        latencies_us: Vec::new(),
    };
    for t in tasks {
        let (latencies, errors) = t.await.expect("a connection task");
        run.errors += errors;
        run.latencies_us.extend(latencies);
    }
    run.elapsed = started.elapsed();
    run.requests = run.latencies_us.len() + run.errors;
    run.latencies_us.sort_unstable();
    run
}

fn percentile_ms(sorted_us: &[u32], p: f64) -> f64 {
    if sorted_us.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted_us.len() as f64 * p).ceil() as usize).clamp(1, sorted_us.len()) - 1;
    f64::from(sorted_us[i]) / 1e3
}

async fn plans(addr: SocketAddr, args: &Args, figures: &mut Figures) -> bool {
    let mut met = true;
    let mut verdicts = Vec::new();
    let table = figures.table(
        "plans",
        "POST /api/v1/plan, both planners, keep-alive connections on loopback",
        &[
            "body",
            "connections",
            "requests",
            "errors",
            "seconds",
            "plans/s",
            "p50 ms",
            "p99 ms",
            "max ms",
        ],
    );
    for body in [grid_64(), blocks_64(), map_512()] {
        let request = Arc::new(body.request);
        // Warm-up: connections, workspaces, caches.
        plan_load(addr, request.clone(), 4, 200, Duration::from_secs(2)).await;
        for &c in &args.connections {
            let run = plan_load(
                addr,
                request.clone(),
                c,
                args.max_requests,
                Duration::from_secs_f64(args.duration_s),
            )
            .await;
            let rate = run.latencies_us.len() as f64 / run.elapsed.as_secs_f64();
            let p99 = percentile_ms(&run.latencies_us, 0.99);
            table.row(vec![
                text(body.name),
                count(c as u64),
                count(run.requests as u64),
                count(run.errors as u64),
                num(run.elapsed.as_secs_f64(), 2, ""),
                num(rate, 0, ""),
                num(percentile_ms(&run.latencies_us, 0.5), 2, ""),
                num(p99, 2, ""),
                num(*run.latencies_us.last().unwrap_or(&0) as f64 / 1e3, 2, ""),
            ]);
            if body.name.contains("64×64") && c == 64 {
                let ok = rate >= 5000.0 && p99 < 10.0 && run.errors == 0;
                verdicts.push(format!(
                    "{}: {}",
                    body.name,
                    if ok { "met" } else { "NOT met" }
                ));
                met &= ok;
            }
        }
    }
    println!();
    println!(
        "64×64 at 64 connections, at least 5000 plans/s with p99 under 10 ms: {}",
        verdicts.join("; ")
    );
    println!();
    met
}

// ---------------------------------------------------------------------------
// Sessions

#[derive(Debug, Default)]
struct SessionRun {
    opened: bool,
    summary: bool,
    errors: usize,
    states: usize,
    missing_states: u64,
    /// Arrival minus simulated time, per state after the warm-up, in µs.
    offsets_us: Vec<i64>,
}

#[derive(serde::Deserialize)]
struct Frame {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    tick: u64,
    #[serde(default)]
    t_s: f64,
}

const SCENARIO: &str = "paper-30x30-lateral";
const WARM_UP: Duration = Duration::from_secs(2);

async fn session(addr: SocketAddr, delay: Duration, window: Duration) -> SessionRun {
    tokio::time::sleep(delay).await;
    let mut run = SessionRun::default();
    let url = format!("ws://{addr}/api/v1/sessions");
    let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
        run.errors += 1;
        return run;
    };
    let start = format!(r#"{{"type": "start", "scenario": "{SCENARIO}", "time_scale": 1}}"#);
    if ws.send(Message::text(start)).await.is_err() {
        run.errors += 1;
        return run;
    }
    let began = Instant::now();
    let mut stop_sent = false;
    let mut last_tick: Option<u64> = None;
    loop {
        let now = Instant::now();
        if !stop_sent && now >= began + window {
            stop_sent = true;
            if ws.send(Message::text(r#"{"type": "stop"}"#)).await.is_err() {
                break;
            }
        }
        let until = if stop_sent {
            began + window + Duration::from_secs(5)
        } else {
            began + window
        };
        let frame = match tokio::time::timeout_at(until.into(), ws.next()).await {
            Err(_) if stop_sent => break, // no summary within 5 s of stop
            Err(_) => continue,
            Ok(None | Some(Err(_))) => break,
            Ok(Some(Ok(Message::Text(t)))) => t,
            Ok(Some(Ok(_))) => continue,
        };
        let arrived = Instant::now();
        let Ok(f) = serde_json::from_str::<Frame>(frame.as_str()) else {
            run.errors += 1;
            continue;
        };
        match f.kind.as_str() {
            "session" => run.opened = true,
            "state" => {
                run.states += 1;
                if let Some(prev) = last_tick {
                    run.missing_states += f.tick.saturating_sub(prev + 1);
                }
                last_tick = Some(f.tick);
                let since = arrived - began;
                if since >= WARM_UP && !stop_sent {
                    run.offsets_us
                        .push(since.as_micros() as i64 - (f.t_s * 1e6) as i64);
                }
            }
            "summary" => {
                run.summary = true;
                break;
            }
            "error" => run.errors += 1,
            _ => {}
        }
    }
    let _ = ws.close(None).await;
    run
}

async fn sessions(
    addr: SocketAddr,
    server: Option<&Server>,
    args: &Args,
    figures: &mut Figures,
) -> bool {
    let window = Duration::from_secs_f64(args.session_window_s);
    let table = figures.table(
        "sessions",
        &format!(
            "live sessions, `{SCENARIO}` at time scale 1 (a state every 100 ms), {:.0} s each; \
             lag = a state's arrival after its due time",
            window.as_secs_f64()
        ),
        &[
            "sessions",
            "opened",
            "summaries",
            "errors",
            "states",
            "missing states",
            "lag p50 ms",
            "lag p99 ms",
            "lag max ms",
            "server RSS",
            "per session",
            "target",
        ],
    );
    let mut best_met = 0;
    // Resident memory before any session; levels run in ascending order, so
    // memory freed by one level is reused by the next.
    let idle = server.and_then(Server::memory).map(|(rss, _)| rss);
    for &n in &args.sessions {
        // Starts spread over one second, as missions would be.
        let tasks: Vec<_> = (0..n)
            .map(|i| {
                let delay = Duration::from_secs_f64(i as f64 / n as f64);
                tokio::spawn(session(addr, delay, window))
            })
            .collect();
        // Memory in the middle of the window, with every session live.
        tokio::time::sleep(Duration::from_secs(1) + window / 2).await;
        let busy = server.and_then(Server::memory).map(|(rss, _)| rss);
        let mut runs = Vec::with_capacity(n);
        for t in tasks {
            runs.push(t.await.expect("a session task"));
        }
        let opened = runs.iter().filter(|r| r.opened).count();
        let summaries = runs.iter().filter(|r| r.summary).count();
        let errors: usize = runs.iter().map(|r| r.errors).sum();
        let states: usize = runs.iter().map(|r| r.states).sum();
        let missing: u64 = runs.iter().map(|r| r.missing_states).sum();
        // Lag of each state against the session's best arrival.
        let mut lags_us: Vec<u32> = runs
            .iter()
            .flat_map(|r| {
                let best = r.offsets_us.iter().copied().min().unwrap_or(0);
                r.offsets_us.iter().map(move |&o| (o - best) as u32)
            })
            .collect();
        lags_us.sort_unstable();
        let p99 = percentile_ms(&lags_us, 0.99);
        let met = opened == n && summaries == n && errors == 0 && p99 < 20.0;
        if met {
            best_met = best_met.max(n);
        }
        let (rss, per) = match (idle, busy) {
            (Some(i), Some(b)) => (
                num(b as f64 / (1 << 20) as f64, 0, "MiB"),
                num(b.saturating_sub(i) as f64 / 1024.0 / n as f64, 0, "KiB"),
            ),
            _ => (text("—"), text("—")),
        };
        table.row(vec![
            count(n as u64),
            count(opened as u64),
            count(summaries as u64),
            count(errors as u64),
            count(states as u64),
            count(missing),
            num(percentile_ms(&lags_us, 0.5), 2, ""),
            num(p99, 2, ""),
            num(*lags_us.last().unwrap_or(&0) as f64 / 1e3, 2, ""),
            rss,
            per,
            text(if met { "met" } else { "not met" }),
        ]);
        // Let the server close the sockets before the next level.
        tokio::time::sleep(Duration::from_secs(2)).await;
    }
    println!();
    println!(
        "largest session count tried with lag p99 under 20 ms and no session dropped: {best_met} (target >= 500: {})",
        if best_met >= 500 { "met" } else { "NOT met" }
    );
    println!();
    best_met >= 500
}

fn main() {
    let args = Args::parse();
    let server = args.addr.is_none().then(Server::start);
    let addr = args
        .addr
        .unwrap_or_else(|| server.as_ref().expect("started").addr);
    // The load generator takes one core; the server has the rest.
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    // Each load writes its own file, so that a run of one keeps the other's.
    rt.block_on(async {
        if matches!(args.load, Load::All | Load::Plans) {
            let mut figures = Figures::new("load_plans");
            plans(addr, &args, &mut figures).await;
            figures.write();
        }
        if matches!(args.load, Load::All | Load::Sessions) {
            let mut figures = Figures::new("load_sessions");
            sessions(addr, server.as_ref(), &args, &mut figures).await;
            figures.write();
        }
    });
    if let Some((rss, peak)) = server.as_ref().and_then(Server::memory) {
        println!(
            "server memory at the end: resident {:.1} MiB, peak resident {:.1} MiB",
            rss as f64 / (1 << 20) as f64,
            peak as f64 / (1 << 20) as f64
        );
    }
}
