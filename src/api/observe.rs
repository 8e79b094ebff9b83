//! Observability: a request id on every request (taken from a well-formed
//! `X-Request-Id` or made here), carried by the request's log span, echoed
//! in the response header and added to every problem document; and the
//! Prometheus metrics served at `/metrics`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use axum::body::{to_bytes, Body};
use axum::extract::{MatchedPath, Request, State};
use axum::http::{header, HeaderName, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{exponential_buckets, Histogram};
use prometheus_client::registry::Registry;
use tracing::Instrument;

use super::problem::PROBLEM_JSON;
use super::AppState;
use crate::plan::PlanOutcome;

pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");
/// Problem documents are small; a larger one is passed through untouched.
const MAX_PROBLEM_BYTES: usize = 64 * 1024;

#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
struct RequestLabels {
    route: String,
    method: String,
    status: u16,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
struct RouteLabel {
    route: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
struct PlanLabels {
    planner: String,
    found: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
struct PlannerLabel {
    planner: String,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
struct ReasonLabel {
    reason: String,
}

/// Why work was refused on purpose.
#[derive(Debug, Clone, Copy)]
pub enum Shed {
    /// The compute queue was full (503 `overloaded`).
    Overloaded,
    /// `--max-sessions` reached (503 `too-many-sessions`).
    TooManySessions,
    /// A session client past `--max-messages-per-s`.
    RateLimited,
    /// A request's deadline passed before its work was done (503 `deadline-exceeded`).
    Deadline,
    /// `--max-connections` reached with every connection busy (503
    /// `too-many-connections`), or a quiet connection closed to make room.
    TooManyConnections,
    /// A connection closed for sending its headers too slowly.
    HeaderTimeout,
}

impl Shed {
    fn as_str(self) -> &'static str {
        match self {
            Shed::Overloaded => "overloaded",
            Shed::TooManySessions => "too_many_sessions",
            Shed::RateLimited => "rate_limited",
            Shed::Deadline => "deadline",
            Shed::TooManyConnections => "too_many_connections",
            Shed::HeaderTimeout => "header_timeout",
        }
    }
}

/// The service's metrics.
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    durations: Family<RouteLabel, Histogram>,
    plans: Family<PlanLabels, Counter>,
    expanded: Family<PlannerLabel, Histogram>,
    shed: Family<ReasonLabel, Counter>,
    sessions_active: Gauge,
    compute_running: Gauge,
    compute_queued: Gauge,
}

impl std::fmt::Debug for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Metrics")
    }
}

impl Default for Metrics {
    fn default() -> Self {
        let mut registry = Registry::with_prefix("auv_planner");
        let requests = Family::<RequestLabels, Counter>::default();
        registry.register(
            "http_requests",
            "HTTP requests by route, method and status",
            requests.clone(),
        );
        let durations = Family::<RouteLabel, Histogram>::new_with_constructor(|| {
            // 0.1 ms to about 13 s.
            Histogram::new(exponential_buckets(0.000_1, 2.0, 18))
        });
        registry.register(
            "http_request_duration_seconds",
            "Time from request to response head, by route",
            durations.clone(),
        );
        let plans = Family::<PlanLabels, Counter>::default();
        registry.register(
            "plans",
            "Plans computed, by planner and whether a path was found",
            plans.clone(),
        );
        let expanded = Family::<PlannerLabel, Histogram>::new_with_constructor(|| {
            // 1 to about 16 million nodes.
            Histogram::new(exponential_buckets(1.0, 4.0, 13))
        });
        registry.register(
            "plan_expanded_nodes",
            "Nodes expanded per plan, by planner",
            expanded.clone(),
        );
        let shed = Family::<ReasonLabel, Counter>::default();
        registry.register("shed", "Work refused on purpose, by reason", shed.clone());
        let sessions_active = Gauge::default();
        registry.register(
            "sessions_active",
            "Live WebSocket sessions",
            sessions_active.clone(),
        );
        let compute_running = Gauge::default();
        registry.register(
            "compute_running",
            "Computations running on the compute threads",
            compute_running.clone(),
        );
        let compute_queued = Gauge::default();
        registry.register(
            "compute_queued",
            "Computations waiting for a compute thread",
            compute_queued.clone(),
        );
        Self {
            registry,
            requests,
            durations,
            plans,
            expanded,
            shed,
            sessions_active,
            compute_running,
            compute_queued,
        }
    }
}

impl Metrics {
    pub fn record_plans<'a>(&self, outcomes: impl IntoIterator<Item = &'a PlanOutcome>) {
        for o in outcomes {
            let planner = o.planner.as_str().to_string();
            self.plans
                .get_or_create(&PlanLabels {
                    planner: planner.clone(),
                    found: o.found.to_string(),
                })
                .inc();
            self.expanded
                .get_or_create(&PlannerLabel { planner })
                .observe(o.metrics.expanded_nodes as f64);
        }
    }

    pub fn record_shed(&self, why: Shed) {
        self.shed
            .get_or_create(&ReasonLabel {
                reason: why.as_str().to_string(),
            })
            .inc();
    }

    fn record_request(&self, route: &str, method: &str, status: u16, seconds: f64) {
        self.requests
            .get_or_create(&RequestLabels {
                route: route.to_string(),
                method: method.to_string(),
                status,
            })
            .inc();
        self.durations
            .get_or_create(&RouteLabel {
                route: route.to_string(),
            })
            .observe(seconds);
    }

    /// The text exposition format, with the gauges read from `state` now.
    fn encode(&self, state: &AppState) -> String {
        self.sessions_active.set(state.sessions_active() as i64);
        self.compute_running.set(state.compute.running() as i64);
        self.compute_queued.set(state.compute.queued() as i64);
        let mut out = String::new();
        prometheus_client::encoding::text::encode(&mut out, &self.registry)
            .expect("writing to a String cannot fail");
        out
    }
}

/// `GET /metrics`.
pub(super) async fn metrics(State(state): State<Arc<AppState>>) -> Response {
    let body = state.metrics.encode(&state);
    (
        [(
            header::CONTENT_TYPE,
            "application/openmetrics-text; version=1.0.0; charset=utf-8",
        )],
        body,
    )
        .into_response()
}

/// The method as a metrics label, from a closed set: any other method a
/// client invents counts as `other`, so that labels cannot grow without end.
fn method_label(method: &axum::http::Method) -> &'static str {
    use axum::http::Method;
    match *method {
        Method::GET => "GET",
        Method::POST => "POST",
        Method::HEAD => "HEAD",
        Method::OPTIONS => "OPTIONS",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::PATCH => "PATCH",
        _ => "other",
    }
}

/// A client's id is kept when it is short and plain; otherwise one is made.
fn client_id(value: &HeaderValue) -> Option<String> {
    let s = value.to_str().ok()?;
    let plain = !s.is_empty()
        && s.len() <= 64
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.:".contains(&b));
    plain.then(|| s.to_string())
}

/// A process-unique id: a start-time prefix and a counter.
pub(super) fn new_id() -> String {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    static PREFIX: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    let prefix = PREFIX.get_or_init(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        (t.as_nanos() as u32) ^ std::process::id().rotate_left(16)
    });
    format!("{prefix:08x}-{:06x}", NEXT.fetch_add(1, Ordering::Relaxed))
}

/// Request id, log span, metrics, and the id in problem documents.
pub(super) async fn observe(
    State(state): State<Arc<AppState>>,
    mut request: Request,
    next: Next,
) -> Response {
    let started = Instant::now();
    let id = request
        .headers()
        .get(&REQUEST_ID)
        .and_then(client_id)
        .unwrap_or_else(new_id);
    let route = request
        .extensions()
        .get::<MatchedPath>()
        .map_or("unmatched", |m| m.as_str())
        .to_string();
    let method = method_label(request.method()).to_string();
    let value = HeaderValue::from_str(&id).expect("ids are plain ASCII");
    request.headers_mut().insert(REQUEST_ID, value.clone());
    let span = tracing::info_span!("request", id = %id, method = %method, route = %route);
    let mut response = next.run(request).instrument(span.clone()).await;
    let status = response.status();
    response.headers_mut().insert(REQUEST_ID, value);
    let is_problem = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes() == PROBLEM_JSON.as_bytes());
    if is_problem {
        response = with_request_id(response, &id).await;
    }
    let seconds = started.elapsed().as_secs_f64();
    state
        .metrics
        .record_request(&route, &method, status.as_u16(), seconds);
    span.in_scope(|| {
        if status.is_server_error() && status != StatusCode::SERVICE_UNAVAILABLE {
            tracing::error!(
                status = status.as_u16(),
                ms = seconds * 1e3,
                "request failed"
            );
        } else {
            tracing::debug!(status = status.as_u16(), ms = seconds * 1e3, "request");
        }
    });
    response
}

/// Adds `request_id` to a problem document.
async fn with_request_id(response: Response, id: &str) -> Response {
    let (mut parts, body) = response.into_parts();
    let Ok(bytes) = to_bytes(body, MAX_PROBLEM_BYTES).await else {
        return Response::from_parts(parts, Body::empty());
    };
    let patched = match serde_json::from_slice::<serde_json::Value>(&bytes) {
        Ok(serde_json::Value::Object(mut doc)) => {
            doc.insert("request_id".into(), id.into());
            serde_json::to_vec(&doc).unwrap_or_else(|_| bytes.to_vec())
        }
        _ => bytes.to_vec(),
    };
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(patched))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_outside_the_standard_set_share_one_label() {
        use axum::http::Method;
        assert_eq!(method_label(&Method::POST), "POST");
        for odd in ["BREW", "X".repeat(2000).as_str(), "get"] {
            assert_eq!(
                method_label(&Method::from_bytes(odd.as_bytes()).unwrap()),
                "other"
            );
        }
    }

    #[test]
    fn ids_from_clients_are_kept_only_when_plain() {
        assert_eq!(
            client_id(&HeaderValue::from_static("abc-123_x.y:z")).as_deref(),
            Some("abc-123_x.y:z")
        );
        assert_eq!(client_id(&HeaderValue::from_static("")), None);
        assert_eq!(client_id(&HeaderValue::from_static("has space")), None);
        assert_eq!(
            client_id(&HeaderValue::from_str(&"x".repeat(65)).unwrap()),
            None
        );
        let (a, b) = (new_id(), new_id());
        assert_ne!(a, b);
        assert!(client_id(&HeaderValue::from_str(&a).unwrap()).is_some());
    }
}
