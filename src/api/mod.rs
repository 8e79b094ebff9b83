//! The HTTP side: the axum router, its handlers (which only translate
//! between HTTP and the core), problem documents and serving.

mod assets;
pub mod auth;
mod compute;
pub mod config;
mod listen;
mod missions;
pub mod observe;
pub mod problem;
pub mod process;
mod sessions;

use std::future::Future;
use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde_json::json;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;

pub use config::Config;
pub use problem::Problem;

use crate::missions::{MemoryStore, MissionStore};
use crate::pool::ComputePool;
use crate::presets::{self, Preset};
use crate::wire::{CellInput, PlanRequest};

/// State shared by all handlers.
#[derive(Debug)]
pub struct AppState {
    pub config: Config,
    /// Threads and queue for the CPU-bound work.
    pub compute: ComputePool,
    /// One permit per live WebSocket session.
    pub session_slots: Arc<Semaphore>,
    /// Sessions opened so far (for their ids).
    pub next_session: std::sync::atomic::AtomicU64,
    /// Turns `true` when the server begins to shut down.
    pub shutdown: tokio::sync::watch::Sender<bool>,
    /// What `/metrics` reports.
    pub metrics: observe::Metrics,
    /// Request body bytes that may be read at once (one permit a byte).
    pub body_bytes: Arc<Semaphore>,
    /// Request body bytes that may wait for a compute thread (one permit a byte).
    pub queued_body_bytes: Arc<Semaphore>,
    /// When a request last missed its deadline (ms since `started`, 0 for
    /// never): `/readyz` reads it.
    pub last_deadline_miss_ms: std::sync::atomic::AtomicU64,
    /// When the state was made: the clock `last_deadline_miss_ms` counts on.
    pub started: std::time::Instant,
    /// Memory the live missions may still reserve (one permit a KiB).
    pub session_memory: Arc<Semaphore>,
    /// Open connections (WebSocket sessions included).
    pub connections_open: Arc<std::sync::atomic::AtomicUsize>,
    /// Bytes the compute threads' planning workspaces keep between requests.
    pub retained_workspace_bytes: std::sync::atomic::AtomicUsize,
    /// Where mission records are kept.
    pub missions: Arc<dyn MissionStore>,
    /// This server's name in mission records.
    pub replica: String,
}

impl AppState {
    pub fn new(config: Config) -> Arc<Self> {
        let sessions = config.max_sessions;
        let body_bytes = config
            .max_inflight_body_bytes
            .clamp(1, Semaphore::MAX_PERMITS);
        let session_memory_kib = (config.session_memory_bytes / 1024).min(Semaphore::MAX_PERMITS);
        let queued_body_bytes = config
            .max_queued_body_bytes
            .clamp(1, Semaphore::MAX_PERMITS);
        let missions: Arc<dyn MissionStore> = Arc::new(MemoryStore::new(
            config.max_missions,
            config.max_mission_bytes,
        ));
        Arc::new(Self {
            replica: config.replica_name(),
            missions,
            compute: ComputePool::new(config.compute_threads(), config.max_queued_plans),
            config,
            session_slots: Arc::new(Semaphore::new(sessions)),
            next_session: std::sync::atomic::AtomicU64::new(0),
            shutdown: tokio::sync::watch::Sender::new(false),
            metrics: observe::Metrics::default(),
            body_bytes: Arc::new(Semaphore::new(body_bytes)),
            queued_body_bytes: Arc::new(Semaphore::new(queued_body_bytes)),
            last_deadline_miss_ms: std::sync::atomic::AtomicU64::new(0),
            started: std::time::Instant::now(),
            session_memory: Arc::new(Semaphore::new(session_memory_kib)),
            connections_open: Arc::default(),
            retained_workspace_bytes: Default::default(),
        })
    }

    /// Live WebSocket sessions.
    pub fn sessions_active(&self) -> usize {
        self.config.max_sessions - self.session_slots.available_permits()
    }

    /// Notes that a request missed its deadline now.
    pub fn record_deadline_miss(&self) {
        let ms = self.started.elapsed().as_millis() as u64;
        self.last_deadline_miss_ms
            .store(ms.max(1), std::sync::atomic::Ordering::Relaxed);
    }

    /// Whether compute is saturated past the deadlines: every compute
    /// thread busy, and a request missed its deadline within the last
    /// [`SATURATION_WINDOW`]. A load balancer should send work elsewhere.
    pub fn saturated(&self) -> bool {
        let last = self
            .last_deadline_miss_ms
            .load(std::sync::atomic::Ordering::Relaxed);
        let now = self.started.elapsed().as_millis() as u64;
        self.compute.running() >= self.compute.workers()
            && last > 0
            && now.saturating_sub(last) < SATURATION_WINDOW.as_millis() as u64
    }

    /// Memory the live missions have reserved, in bytes.
    pub fn session_memory_reserved(&self) -> usize {
        let total_kib = (self.config.session_memory_bytes / 1024).min(Semaphore::MAX_PERMITS);
        (total_kib - self.session_memory.available_permits()) * 1024
    }
}

/// The service's routes: `/api/` behind the token (when one is set), the
/// page, its assets and the probes open.
pub fn router(state: Arc<AppState>) -> Router {
    let api = Router::new()
        .route("/api/v1/plan", post(compute::plan))
        .route("/api/v1/simulate", post(compute::simulate))
        .route("/api/v1/grid", post(compute::decode_grid))
        .route("/api/v1/sessions", get(sessions::sessions))
        .route("/api/v1/missions", get(missions::list))
        .route(
            "/api/v1/missions/{id}",
            get(missions::get).delete(missions::delete),
        )
        .route(
            "/api/v1/missions/{id}/trajectory.csv",
            get(missions::trajectory_csv),
        )
        .route("/api/v1/scenarios", get(list_scenarios))
        .route("/api/v1/scenarios/{id}", get(get_scenario))
        .route("/api/v1/planners", get(list_planners))
        .route("/api/v1/limits", get(limits))
        .route("/api/v1/presets", get(list_presets))
        .route("/api/v1/presets/{name}", get(get_preset))
        .route_layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ));
    let cors = auth::cors(&state.config.cors_origins).unwrap_or_else(|e| {
        tracing::error!(error = %e, "CORS stays closed");
        None
    });
    let app = Router::new()
        .route("/", get(assets::index))
        .route("/static/{name}", get(assets::static_file))
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/openapi.json", get(openapi))
        .route("/metrics", get(observe::metrics))
        .merge(api)
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            observe::observe,
        ))
        .with_state(state);
    match cors {
        Some(layer) => app.layer(layer),
        None => app,
    }
}

/// Serves the router on `listener` until `shutdown` completes. Then it stops
/// accepting connections, lets in-flight requests finish and tells every
/// live session to end (each sends its summary and a close frame, code
/// 1001), all within `--drain-timeout-ms`; work still running past it is
/// abandoned with a warning.
pub async fn serve(
    listener: TcpListener,
    state: Arc<AppState>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let signal_state = state.clone();
    let server = listen::run(
        listener,
        router(state.clone()),
        state.config.connection_limits(),
        state.clone(),
        async move {
            shutdown.await;
            tracing::info!("shutting down: no new connections; draining");
            signal_state.shutdown.send_replace(true);
        },
    );
    let mut stopping = state.shutdown.subscribe();
    tokio::pin!(server);
    // Until the signal the server runs unbounded; after it, within the drain time.
    let deadline = tokio::select! {
        () = &mut server => tokio::time::Instant::now() + state.config.drain_timeout(),
        () = until_shutdown(&mut stopping) => {
            let deadline = tokio::time::Instant::now() + state.config.drain_timeout();
            if tokio::time::timeout_at(deadline, &mut server).await.is_err() {
                tracing::warn!("drain timeout: abandoning in-flight requests");
            }
            deadline
        }
    };
    // Upgraded WebSocket connections outlive the HTTP server; wait for them.
    while state.sessions_active() > 0 {
        if tokio::time::Instant::now() >= deadline {
            tracing::warn!(
                sessions = state.sessions_active(),
                "drain timeout: abandoning live sessions"
            );
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    tracing::info!("stopped");
    Ok(())
}

/// Completes once the server begins to shut down.
pub(crate) async fn until_shutdown(shutdown: &mut tokio::sync::watch::Receiver<bool>) {
    // An error means the sender is gone, i.e. the server too.
    let _ = shutdown.wait_for(|stopping| *stopping).await;
}

/// `GET /openapi.json`: the API's document, completed from the registry.
async fn openapi() -> impl axum::response::IntoResponse {
    (
        [(axum::http::header::CONTENT_TYPE, "application/json")],
        crate::wire::openapi::document_json(),
    )
}

async fn healthz() -> Json<serde_json::Value> {
    Json(json!({"status": "ok"}))
}

/// How recent a missed deadline keeps a busy server not ready.
pub const SATURATION_WINDOW: std::time::Duration = std::time::Duration::from_secs(2);

/// `GET /readyz`: 200 with the counts while the server takes work; 503
/// (`"status": "saturated"`) while every compute thread is busy and
/// requests are missing their deadlines, so that a load balancer sends
/// work elsewhere until it clears.
async fn readyz(State(state): State<Arc<AppState>>) -> Response {
    let saturated = state.saturated();
    let status = if saturated {
        StatusCode::SERVICE_UNAVAILABLE
    } else {
        StatusCode::OK
    };
    let body = Json(json!({
        "status": if saturated { "saturated" } else { "ready" },
        "compute_threads": state.compute.workers(),
        "compute_running": state.compute.running(),
        "compute_queued": state.compute.queued(),
        "compute_queue_max": state.compute.capacity(),
        "sessions_active": state.sessions_active(),
        "sessions_max": state.config.max_sessions,
        "session_memory_reserved_bytes": state.session_memory_reserved(),
        "session_memory_bytes": state.config.session_memory_bytes,
        "connections_open": state.connections_open.load(std::sync::atomic::Ordering::Relaxed),
        "connections_max": state.config.max_connections,
        "queued_body_bytes": state.config.max_queued_body_bytes.clamp(1, Semaphore::MAX_PERMITS)
            - state.queued_body_bytes.available_permits(),
        "queued_body_bytes_max": state.config.max_queued_body_bytes,
        "compute_workspace_bytes": state
            .retained_workspace_bytes
            .load(std::sync::atomic::Ordering::Relaxed),
        "compute_workspace_bytes_max": state.compute.workers() * compute::RETAINED_WORKSPACE_BYTES,
    }));
    (status, body).into_response()
}

fn preset_summary(p: &Preset) -> serde_json::Value {
    json!({
        "name": p.name,
        "description": p.description,
        "width": p.rows[0].len(),
        "height": p.rows.len(),
        "start": CellInput::from(p.start),
        "goal": CellInput::from(p.goal),
        "resolution_m": p.resolution_m,
    })
}

/// The registered planners, in registry order: what `planners` may name.
async fn list_planners() -> Json<crate::wire::planners::PlannerList> {
    Json(crate::wire::planners::PlannerList::registered())
}

/// The bounds this server holds requests and sessions to.
async fn limits(State(state): State<Arc<AppState>>) -> Json<crate::wire::limits::Limits> {
    let c = &state.config;
    Json(crate::wire::limits::Limits::of(
        crate::wire::limits::Configured {
            max_grid_cells: c.max_grid_cells,
            max_body_bytes: c.max_body_bytes,
            max_obstacles: c.max_obstacles,
            max_sessions: c.max_sessions,
            max_messages_per_s: c.max_messages_per_s,
            plan_deadline_ms: c.plan_deadline_ms,
            simulate_deadline_ms: c.simulate_deadline_ms,
        },
    ))
}

async fn list_presets() -> Json<serde_json::Value> {
    Json(json!({"presets": presets::PRESETS.iter().map(preset_summary).collect::<Vec<_>>()}))
}

/// A preset as a ready-to-send plan request body.
async fn get_preset(Path(name): Path<String>) -> Result<Json<PlanRequest>, Problem> {
    let p = presets::find(&name).ok_or_else(|| {
        let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
        Problem::not_found(format!(
            "no preset named {name:?}; presets are {}",
            names.join(", ")
        ))
    })?;
    Ok(Json(PlanRequest::of_preset(p)))
}

async fn list_scenarios() -> Json<serde_json::Value> {
    Json(json!({"scenarios": crate::wire::scenarios::list()}))
}

/// A scenario as a ready-to-send simulation request body.
async fn get_scenario(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
) -> Result<Json<crate::wire::simulate::SimRequest>, Problem> {
    // The first request for a scenario builds it (one obstacle-free run):
    // CPU work, kept off the async executor.
    let lookup = id.clone();
    let found = state
        .compute
        .submit(move || crate::wire::scenarios::request(&lookup))
        .map_err(|full| {
            state.metrics.record_shed(observe::Shed::Overloaded);
            Problem::overloaded(format!("{full}; try again shortly"))
        })?
        .await
        .map_err(|_| Problem::internal("building the scenario failed"))?;
    found.map(Json).ok_or_else(|| {
        Problem::not_found(format!(
            "no scenario named {id:?}; scenarios are {}",
            crate::wire::scenarios::names().join(", ")
        ))
    })
}

async fn not_found(uri: axum::http::Uri) -> Problem {
    Problem::not_found(format!("no route for {}", uri.path()))
}

async fn method_not_allowed() -> Response {
    Problem::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method-not-allowed",
        "Method not allowed",
        "this route does not accept that method",
    )
    .into_response()
}
