//! Server configuration: every limit is a named value with a documented
//! default, settable by flag or environment variable.

use std::net::SocketAddr;
use std::time::Duration;

/// Default listen address.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8080";
/// Default largest request body: 8 MiB (a 2048×2048 `rows` grid is about 4.3 MB).
pub const DEFAULT_MAX_BODY_BYTES: usize = 8 * 1024 * 1024;
/// Default largest grid: 2048 × 2048 cells.
pub const DEFAULT_MAX_GRID_CELLS: u64 = 2048 * 2048;
/// Default planning deadline per request, from arrival to answer.
pub const DEFAULT_PLAN_DEADLINE_MS: u64 = 5_000;
/// Default deadline of an offline simulation (`POST /api/v1/simulate`).
pub const DEFAULT_SIMULATE_DEADLINE_MS: u64 = 30_000;
/// Default most WebSocket sessions at once.
pub const DEFAULT_MAX_SESSIONS: usize = 256;
/// Default most computations waiting for a compute thread.
pub const DEFAULT_MAX_QUEUED_PLANS: usize = 256;
/// Default most client messages per second per session.
pub const DEFAULT_MAX_MESSAGES_PER_S: u32 = 50;
/// Default frames queued for one session's client before states are dropped.
pub const DEFAULT_SESSION_QUEUE_FRAMES: usize = 256;
/// Default `--session-queue-bytes`.
pub const DEFAULT_SESSION_QUEUE_BYTES: usize = 4 * 1024 * 1024;
/// Default `--session-idle-timeout-ms`.
pub const DEFAULT_SESSION_IDLE_TIMEOUT_MS: u64 = 300_000;
/// Default `--body-read-timeout-ms`.
pub const DEFAULT_BODY_READ_TIMEOUT_MS: u64 = 30_000;
/// Default `--max-inflight-body-bytes`.
pub const DEFAULT_MAX_INFLIGHT_BODY_BYTES: usize = 64 * 1024 * 1024;
/// Default `--max-queued-body-bytes`: four of the largest bodies.
pub const DEFAULT_MAX_QUEUED_BODY_BYTES: usize = 32 * 1024 * 1024;
/// Default `--write-timeout-ms`.
pub const DEFAULT_WRITE_TIMEOUT_MS: u64 = 10_000;
/// Default `--max-connections`.
pub const DEFAULT_MAX_CONNECTIONS: usize = 1024;
/// Default `--header-read-timeout-ms`.
pub const DEFAULT_HEADER_READ_TIMEOUT_MS: u64 = 10_000;
/// Default `--keep-alive-timeout-ms`.
pub const DEFAULT_KEEP_ALIVE_TIMEOUT_MS: u64 = 60_000;
/// Default `--session-memory-bytes`: with the rest of the server's work
/// this stays within the shipped manifest's 1 GiB.
pub const DEFAULT_SESSION_MEMORY_BYTES: usize = 384 * 1024 * 1024;
/// Default time in-flight work and live sessions get to finish at shutdown.
pub const DEFAULT_DRAIN_TIMEOUT_MS: u64 = 10_000;
/// Default most moving obstacles in one simulation or session.
pub const DEFAULT_MAX_OBSTACLES: usize = 64;
/// Default `--max-missions`: mission records kept in memory.
pub const DEFAULT_MAX_MISSIONS: usize = 200;
/// Default `--max-mission-bytes`: their size (as JSON) in all.
pub const DEFAULT_MAX_MISSION_BYTES: usize = 128 * 1024 * 1024;
/// Default `--replica`, when the environment names no host.
pub const DEFAULT_REPLICA: &str = "local";

/// A value that never appears in logs or debug output.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct Secret(pub String);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secret(***)")
    }
}

impl std::str::FromStr for Secret {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(Self(s.to_string()))
    }
}

/// How the server writes its log lines (to stderr).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line, with the request span's fields (`id`,
    /// `method`, `route`), for log collectors.
    Json,
}

/// Limits and addresses the server runs with.
#[derive(Debug, Clone, clap::Args)]
pub struct Config {
    /// Address to listen on.
    #[arg(long, env = "AUV_PLANNER_ADDR", default_value = DEFAULT_ADDR)]
    pub addr: SocketAddr,
    /// Bearer token every `/api/` route and the WebSocket require (unset:
    /// no authentication). Prefer the environment or --token-file to a flag,
    /// which other users of the machine can see.
    #[arg(long, env = "AUV_PLANNER_TOKEN", hide_env_values = true)]
    pub token: Option<Secret>,
    /// A file holding the bearer token (surrounding whitespace ignored).
    #[arg(long, env = "AUV_PLANNER_TOKEN_FILE", conflicts_with = "token")]
    pub token_file: Option<std::path::PathBuf>,
    /// Log format; the level comes from `RUST_LOG` (default `info`).
    #[arg(long, env = "AUV_PLANNER_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Origins allowed to call the API from a browser on another origin
    /// (CORS), comma-separated, e.g. `https://ops.example.org`. Empty: none.
    #[arg(long, env = "AUV_PLANNER_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,
    /// Largest accepted request body, in bytes (larger: 413).
    #[arg(long, env = "AUV_PLANNER_MAX_BODY_BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    pub max_body_bytes: usize,
    /// Largest accepted grid, in cells (larger: 422).
    #[arg(long, env = "AUV_PLANNER_MAX_GRID_CELLS", default_value_t = DEFAULT_MAX_GRID_CELLS)]
    pub max_grid_cells: u64,
    /// Planning deadline per request in milliseconds; past it the search is
    /// cancelled and the request answered with 503.
    #[arg(long, env = "AUV_PLANNER_PLAN_DEADLINE_MS", default_value_t = DEFAULT_PLAN_DEADLINE_MS)]
    pub plan_deadline_ms: u64,
    /// Deadline of an offline simulation in milliseconds; past it: 503.
    #[arg(long, env = "AUV_PLANNER_SIMULATE_DEADLINE_MS", default_value_t = DEFAULT_SIMULATE_DEADLINE_MS)]
    pub simulate_deadline_ms: u64,
    /// Most moving obstacles in one simulation or session (more: 422).
    #[arg(long, env = "AUV_PLANNER_MAX_OBSTACLES", default_value_t = DEFAULT_MAX_OBSTACLES)]
    pub max_obstacles: usize,
    /// Live WebSocket sessions at once; past it a new connection is refused with 503.
    #[arg(long, env = "AUV_PLANNER_MAX_SESSIONS", default_value_t = DEFAULT_MAX_SESSIONS)]
    pub max_sessions: usize,
    /// Compute threads: plans and simulations computed at once (CPU-bound,
    /// off the async executor). 0 = number of CPUs.
    #[arg(long, env = "AUV_PLANNER_MAX_CONCURRENT_PLANS", default_value_t = 0)]
    pub max_concurrent_plans: usize,
    /// Computations waiting for a compute thread; past it a request is
    /// refused at once with 503 and `Retry-After`.
    #[arg(long, env = "AUV_PLANNER_MAX_QUEUED_PLANS", default_value_t = DEFAULT_MAX_QUEUED_PLANS)]
    pub max_queued_plans: usize,
    /// Client messages per second per session (bursts up to as many); past
    /// it a message is ignored with an `error` frame, and a client that
    /// keeps flooding is disconnected (close code 1008).
    #[arg(long, env = "AUV_PLANNER_MAX_MESSAGES_PER_S", default_value_t = DEFAULT_MAX_MESSAGES_PER_S)]
    pub max_messages_per_s: u32,
    /// Frames queued for one session's client; past it states are dropped
    /// (the next one supersedes them), events and the summary wait.
    #[arg(long, env = "AUV_PLANNER_SESSION_QUEUE_FRAMES", default_value_t = DEFAULT_SESSION_QUEUE_FRAMES)]
    pub session_queue_frames: usize,
    /// Bytes queued for one session's client (a frame larger than this
    /// waits for an empty queue); past it states are dropped, events and the
    /// summary wait.
    #[arg(long, env = "AUV_PLANNER_SESSION_QUEUE_BYTES", default_value_t = DEFAULT_SESSION_QUEUE_BYTES)]
    pub session_queue_bytes: usize,
    /// A client that takes longer than this to accept one session frame, or
    /// any byte of a response, is disconnected, in milliseconds.
    #[arg(long, env = "AUV_PLANNER_WRITE_TIMEOUT_MS", default_value_t = DEFAULT_WRITE_TIMEOUT_MS)]
    pub write_timeout_ms: u64,
    /// A request body that takes longer than this to arrive is refused
    /// with 408, in milliseconds.
    #[arg(long, env = "AUV_PLANNER_BODY_READ_TIMEOUT_MS", default_value_t = DEFAULT_BODY_READ_TIMEOUT_MS)]
    pub body_read_timeout_ms: u64,
    /// Request body bytes being read at once, over all connections (each
    /// body reserves its Content-Length, or `--max-body-bytes` without
    /// one); past it a request is refused at once with 503.
    #[arg(long, env = "AUV_PLANNER_MAX_INFLIGHT_BODY_BYTES", default_value_t = DEFAULT_MAX_INFLIGHT_BODY_BYTES)]
    pub max_inflight_body_bytes: usize,
    /// Request body bytes held by computations waiting for a compute
    /// thread; past it a request is refused at once with 503 (a waiting
    /// request whose deadline passes frees its body at once).
    #[arg(long, env = "AUV_PLANNER_MAX_QUEUED_BODY_BYTES", default_value_t = DEFAULT_MAX_QUEUED_BODY_BYTES)]
    pub max_queued_body_bytes: usize,
    /// A session with no mission running (none, finished or paused) whose
    /// client sends nothing for this long is closed (code 1000), in
    /// milliseconds. Sessions are also pinged every 30 s, and one whose
    /// client has answered nothing for 60 s is closed (code 1001).
    #[arg(long, env = "AUV_PLANNER_SESSION_IDLE_TIMEOUT_MS", default_value_t = DEFAULT_SESSION_IDLE_TIMEOUT_MS)]
    pub session_idle_timeout_ms: u64,
    /// Memory all live sessions together may hold, in bytes. Each mission
    /// reserves its bound at `start` (40 bytes a grid cell, 160 MiB
    /// for a 2048 × 2048 map, plus its trajectory filled to the run's
    /// limits); one that does not fit gets an `error` frame.
    #[arg(long, env = "AUV_PLANNER_SESSION_MEMORY_BYTES", default_value_t = DEFAULT_SESSION_MEMORY_BYTES)]
    pub session_memory_bytes: usize,
    /// Connections open at once, WebSocket sessions included. At the cap
    /// the connection quiet the longest is closed to make room; if every one
    /// is busy a new connection gets 503 and is closed. Keep it under the
    /// process's file descriptor limit (`ulimit -n`).
    #[arg(long, env = "AUV_PLANNER_MAX_CONNECTIONS", default_value_t = DEFAULT_MAX_CONNECTIONS)]
    pub max_connections: usize,
    /// A request's headers must arrive within this long of their first byte
    /// (for a new connection: of its opening), or the connection is closed,
    /// in milliseconds.
    #[arg(long, env = "AUV_PLANNER_HEADER_READ_TIMEOUT_MS", default_value_t = DEFAULT_HEADER_READ_TIMEOUT_MS)]
    pub header_read_timeout_ms: u64,
    /// A kept-alive connection with no request for this long is closed, in
    /// milliseconds.
    #[arg(long, env = "AUV_PLANNER_KEEP_ALIVE_TIMEOUT_MS", default_value_t = DEFAULT_KEEP_ALIVE_TIMEOUT_MS)]
    pub keep_alive_timeout_ms: u64,
    /// On SIGTERM or Ctrl-C: how long in-flight requests and live sessions
    /// get to finish, in milliseconds.
    #[arg(long, env = "AUV_PLANNER_DRAIN_TIMEOUT_MS", default_value_t = DEFAULT_DRAIN_TIMEOUT_MS)]
    pub drain_timeout_ms: u64,
    /// Mission records (offline runs and live sessions) kept in memory;
    /// the oldest finished ones go first.
    #[arg(long, env = "AUV_PLANNER_MAX_MISSIONS", default_value_t = DEFAULT_MAX_MISSIONS)]
    pub max_missions: usize,
    /// ... and their size in all, as JSON, in bytes.
    #[arg(long, env = "AUV_PLANNER_MAX_MISSION_BYTES", default_value_t = DEFAULT_MAX_MISSION_BYTES)]
    pub max_mission_bytes: usize,
    /// This server's name in mission records (by default `$HOSTNAME`, the
    /// pod's name on Kubernetes, else `local`).
    #[arg(long, env = "AUV_PLANNER_REPLICA")]
    pub replica: Option<String>,
    /// A second, read-only token: it may list and read (every `GET` under
    /// `/api/`) and open a session that watches, but not plan, simulate,
    /// delete or command a mission (403). Needs --token.
    #[arg(long, env = "AUV_PLANNER_OBSERVER_TOKEN", hide_env_values = true)]
    pub observer_token: Option<Secret>,
    /// A file holding the observer token.
    #[arg(
        long,
        env = "AUV_PLANNER_OBSERVER_TOKEN_FILE",
        conflicts_with = "observer_token"
    )]
    pub observer_token_file: Option<std::path::PathBuf>,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            addr: DEFAULT_ADDR.parse().expect("valid default address"),
            token: None,
            token_file: None,
            cors_origins: Vec::new(),
            log_format: LogFormat::Text,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            max_grid_cells: DEFAULT_MAX_GRID_CELLS,
            plan_deadline_ms: DEFAULT_PLAN_DEADLINE_MS,
            simulate_deadline_ms: DEFAULT_SIMULATE_DEADLINE_MS,
            max_obstacles: DEFAULT_MAX_OBSTACLES,
            max_sessions: DEFAULT_MAX_SESSIONS,
            max_concurrent_plans: 0,
            max_queued_plans: DEFAULT_MAX_QUEUED_PLANS,
            max_messages_per_s: DEFAULT_MAX_MESSAGES_PER_S,
            session_queue_frames: DEFAULT_SESSION_QUEUE_FRAMES,
            session_queue_bytes: DEFAULT_SESSION_QUEUE_BYTES,
            write_timeout_ms: DEFAULT_WRITE_TIMEOUT_MS,
            body_read_timeout_ms: DEFAULT_BODY_READ_TIMEOUT_MS,
            max_inflight_body_bytes: DEFAULT_MAX_INFLIGHT_BODY_BYTES,
            max_queued_body_bytes: DEFAULT_MAX_QUEUED_BODY_BYTES,
            session_idle_timeout_ms: DEFAULT_SESSION_IDLE_TIMEOUT_MS,
            session_memory_bytes: DEFAULT_SESSION_MEMORY_BYTES,
            max_connections: DEFAULT_MAX_CONNECTIONS,
            header_read_timeout_ms: DEFAULT_HEADER_READ_TIMEOUT_MS,
            keep_alive_timeout_ms: DEFAULT_KEEP_ALIVE_TIMEOUT_MS,
            drain_timeout_ms: DEFAULT_DRAIN_TIMEOUT_MS,
            max_missions: DEFAULT_MAX_MISSIONS,
            max_mission_bytes: DEFAULT_MAX_MISSION_BYTES,
            replica: None,
            observer_token: None,
            observer_token_file: None,
        }
    }
}

impl Config {
    /// Reads `--token-file` into `token`; an empty token is an error (it
    /// would let anyone in while looking configured).
    pub fn resolve_token(mut self) -> Result<Self, String> {
        if let Some(path) = &self.token_file {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("cannot read the token file {}: {e}", path.display()))?;
            self.token = Some(Secret(text.trim().to_string()));
        }
        if self.token.as_ref().is_some_and(|t| t.0.trim().is_empty()) {
            return Err("the token is empty; unset it to run without authentication".into());
        }
        if let Some(path) = &self.observer_token_file {
            let text = std::fs::read_to_string(path).map_err(|e| {
                format!(
                    "cannot read the observer token file {}: {e}",
                    path.display()
                )
            })?;
            self.observer_token = Some(Secret(text.trim().to_string()));
        }
        if let Some(observer) = &self.observer_token {
            if observer.0.trim().is_empty() {
                return Err("the observer token is empty; unset it to have none".into());
            }
            match &self.token {
                None => {
                    return Err(
                        "an observer token needs --token (or --token-file): without \
                                one, every client has full access anyway"
                            .into(),
                    )
                }
                Some(t) if t.0 == observer.0 => {
                    return Err("the observer token must differ from the token".into())
                }
                Some(_) => {}
            }
        }
        Ok(self)
    }

    pub fn plan_deadline(&self) -> Duration {
        Duration::from_millis(self.plan_deadline_ms)
    }

    /// The connection bounds.
    pub fn connection_limits(&self) -> super::listen::Limits {
        super::listen::Limits {
            max_connections: self.max_connections.max(1),
            header_read_timeout: Duration::from_millis(self.header_read_timeout_ms),
            keep_alive_timeout: Duration::from_millis(self.keep_alive_timeout_ms),
            write_timeout: Duration::from_millis(self.write_timeout_ms),
        }
    }

    /// This server's name in mission records.
    pub fn replica_name(&self) -> String {
        self.replica
            .clone()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .filter(|n| !n.trim().is_empty())
            .unwrap_or_else(|| DEFAULT_REPLICA.to_string())
    }

    pub fn drain_timeout(&self) -> Duration {
        Duration::from_millis(self.drain_timeout_ms)
    }

    pub fn simulate_deadline(&self) -> Duration {
        Duration::from_millis(self.simulate_deadline_ms)
    }

    /// The number of compute threads, resolving 0 to the number of CPUs.
    pub fn compute_threads(&self) -> usize {
        if self.max_concurrent_plans > 0 {
            self.max_concurrent_plans
        } else {
            std::thread::available_parallelism().map_or(2, |n| n.get())
        }
    }
}
