//! The CPU-bound routes, `POST /api/v1/plan` and `POST /api/v1/simulate`:
//! read the body within its limit, then decode, validate, compute and encode
//! on the compute pool under a deadline; a full pool queue is answered at
//! once with 503 and `Retry-After`.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::sync::Semaphore;

use axum::body::{to_bytes, Body, Bytes};
use axum::extract::{Query, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};

use super::{AppState, Problem};
use crate::missions::{self, MissionRecord};
use crate::plan::{Budget, Workspace};
use crate::wire::{self, Limits};

/// Workspaces holding up to this many bytes (every buffer counted: A*'s
/// 12 bytes a cell, Jump Point Search's and Theta*'s 16) stay with their
/// thread between requests, enough for a 1024² map; larger ones are freed
/// after use.
pub const RETAINED_WORKSPACE_BYTES: usize = 24 << 20;

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::new());
    /// What this thread's workspace held after its last request, as
    /// counted in [`AppState::retained_workspace_bytes`].
    static RETAINED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Frees a workspace past [`RETAINED_WORKSPACE_BYTES`], and counts what the
/// thread keeps in the server's total.
fn keep_or_free(ws: &mut Workspace, state: &AppState) {
    if ws.retained_bytes() > RETAINED_WORKSPACE_BYTES {
        *ws = Workspace::new();
    }
    let now = ws.retained_bytes();
    let before = RETAINED.with(|r| r.replace(now));
    let total = &state.retained_workspace_bytes;
    total.fetch_add(now, std::sync::atomic::Ordering::Relaxed);
    total.fetch_sub(before, std::sync::atomic::Ordering::Relaxed);
}

/// A body waiting for a compute thread, with its share of the queue's byte budget.
type QueuedBody = Arc<Mutex<Option<(Bytes, tokio::sync::OwnedSemaphorePermit)>>>;

/// When the request is done with (answered, timed out, or its client gone):
/// sets the cancel flag, so that running work stops, and drops the body if
/// it is still waiting, so that queued work holds no memory.
struct Abandon {
    cancel: Arc<AtomicBool>,
    queued: QueuedBody,
}

impl Drop for Abandon {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        drop(self.queued.lock().unwrap_or_else(|e| e.into_inner()).take());
    }
}

/// What `POST /api/v1/plan` answers in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PlanFormat {
    Json,
    GeoJson,
    /// A QGroundControl mission at this altitude (negative: a depth), m.
    Qgc {
        altitude_m: f64,
    },
}

impl PlanFormat {
    /// The `format` query parameter (default `json`) and, for `qgc`, the
    /// waypoints' `depth_m`, percent-decoded. Every fault of the query is a
    /// 400 `bad-query`: an unknown parameter (so that a misspelt one is not
    /// silently ignored), a repeated one, a bad value, `depth_m` without
    /// `format=qgc`.
    fn of(uri: &Uri) -> Result<Self, Problem> {
        let clip = |v: &str| v.chars().take(40).collect::<String>();
        let Query(pairs) = Query::<Vec<(String, String)>>::try_from_uri(uri)
            .map_err(|e| Problem::bad_query(format!("the query string is not readable: {e}")))?;
        let (mut format, mut depth_m) = (None::<String>, None::<f64>);
        for (i, (key, value)) in pairs.iter().enumerate() {
            let value = value.clone();
            match key.as_str() {
                "format" | "depth_m" if pairs[..i].iter().any(|(k, _)| k == key) => {
                    return Err(Problem::bad_query(format!(
                        "`{key}` is given more than once; give it once"
                    )))
                }
                "format" => format = Some(value),
                "depth_m" => {
                    let depth = value
                        .parse::<f64>()
                        .ok()
                        .filter(|d| (0.0..=12_000.0).contains(d))
                        .ok_or_else(|| {
                            Problem::bad_query(format!(
                                "depth_m must be a number of metres within 0..=12000, got `{}`",
                                clip(&value)
                            ))
                        })?;
                    depth_m = Some(depth);
                }
                other => {
                    return Err(Problem::bad_query(format!(
                        "unknown query parameter `{}` (`format` and, with format=qgc, `depth_m`)",
                        clip(other)
                    )))
                }
            }
        }
        let chosen = match format.as_deref().unwrap_or("json") {
            "json" => Self::Json,
            "geojson" => Self::GeoJson,
            // 0 − depth: a depth of 0 is altitude 0, not −0.
            "qgc" => Self::Qgc {
                altitude_m: 0.0 - depth_m.unwrap_or(0.0),
            },
            other => {
                return Err(Problem::bad_query(format!(
                    "format must be `json`, `geojson` or `qgc`, got `{}`",
                    clip(other)
                )))
            }
        };
        if depth_m.is_some() && !matches!(chosen, Self::Qgc { .. }) {
            return Err(Problem::bad_query("depth_m is read with format=qgc only"));
        }
        Ok(chosen)
    }

    fn content_type(self) -> &'static str {
        match self {
            Self::Json => "application/json",
            Self::GeoJson => "application/geo+json",
            Self::Qgc { .. } => "application/vnd.qgroundcontrol.plan+json",
        }
    }

    /// The answer in this format, written within the budget.
    fn encode(
        self,
        response: &wire::PlanResponse,
        budget: &Budget,
    ) -> Result<Vec<u8>, wire::RequestError> {
        match self {
            Self::Json => wire::encode_json(response, budget),
            Self::GeoJson => wire::encode_json(&wire::export::geojson(response, budget)?, budget),
            Self::Qgc { altitude_m } => {
                wire::encode_json(&wire::export::qgc_plan(response, altitude_m)?, budget)
            }
        }
    }
}

pub(super) async fn plan(
    State(state): State<Arc<AppState>>,
    uri: Uri,
    headers: HeaderMap,
    body: Body,
) -> Response {
    let format = match PlanFormat::of(&uri) {
        Ok(f) => f,
        Err(p) => return p.into_response(),
    };
    let limits = Limits {
        max_cells: state.config.max_grid_cells,
    };
    let deadline = state.config.plan_deadline();
    let observed = state.clone();
    respond(
        compute(&state, &headers, body, deadline, move |bytes, budget| {
            WORKSPACE.with(|cell| {
                let mut ws = cell.borrow_mut();
                let result =
                    wire::plan_json(bytes, &limits, &mut ws, budget).and_then(|response| {
                        observed
                            .metrics
                            .record_plans(response.results.iter().map(|r| &r.outcome));
                        format.encode(&response, budget)
                    });
                keep_or_free(&mut ws, &observed);
                result
            })
        })
        .await,
        format.content_type(),
    )
}

/// `POST /api/v1/grid`: a grid form decoded (cells, georeference, depths).
pub(super) async fn decode_grid(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    body: Body,
) -> Response {
    let limits = Limits {
        max_cells: state.config.max_grid_cells,
    };
    let deadline = state.config.plan_deadline();
    respond(
        compute(&state, &headers, body, deadline, move |bytes, budget| {
            wire::decode::decode_json_grid(bytes, &limits, budget)
                .and_then(|g| wire::encode_json(&g, budget))
        })
        .await,
        "application/json",
    )
}

pub(super) async fn simulate(
    State(state): State<Arc<AppState>>,
    headers: HeaderMap,
    body: Body,
) -> Response {
    let limits = Limits {
        max_cells: state.config.max_grid_cells,
    };
    let max_obstacles = state.config.max_obstacles;
    let deadline = state.config.simulate_deadline();
    let (store, replica) = (state.missions.clone(), state.replica.clone());
    respond(
        compute(&state, &headers, body, deadline, move |bytes, budget| {
            let started = missions::unix_ms_now();
            let run =
                wire::simulate_run(wire::decode_json(bytes)?, &limits, max_obstacles, budget)?;
            let mut response = run.response;
            let id = missions::new_id(started);
            response.mission_id = Some(id.clone());
            let encoded = wire::encode_json(&response, budget)?;
            // Kept once answered: the record takes the response's parts.
            let ended = missions::unix_ms_now();
            let record =
                MissionRecord::offline(&replica, (started, ended), run.request, run.map, response);
            if let Err(e) = store.put(record) {
                tracing::warn!(mission = %id, error = %e, "mission record not kept");
            }
            Ok(encoded)
        })
        .await,
        "application/json",
    )
}

fn respond(result: Result<Vec<u8>, Problem>, content_type: &'static str) -> Response {
    match result {
        Ok(bytes) => {
            let mut r = (StatusCode::OK, bytes).into_response();
            r.headers_mut()
                .insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
            r
        }
        Err(p) => p.into_response(),
    }
}

/// Reads the body and queues `work` on the compute pool with a budget that
/// stops at the deadline (counted from arrival) or when the client goes away.
async fn compute<F>(
    state: &AppState,
    headers: &HeaderMap,
    body: Body,
    deadline: Duration,
    work: F,
) -> Result<Vec<u8>, Problem>
where
    F: FnOnce(&[u8], &Budget) -> Result<Vec<u8>, wire::RequestError> + Send + 'static,
{
    let arrived = Instant::now();
    check_content_type(headers)?;
    let bytes = read_body(state, headers, body).await?;
    // The body waits for a thread against the queue's byte budget.
    let total = state
        .config
        .max_queued_body_bytes
        .clamp(1, Semaphore::MAX_PERMITS);
    let permits = u32::try_from(bytes.len().clamp(1, total)).unwrap_or(u32::MAX);
    let Ok(waiting) = state
        .queued_body_bytes
        .clone()
        .try_acquire_many_owned(permits)
    else {
        state.metrics.record_shed(super::observe::Shed::Overloaded);
        return Err(Problem::overloaded(format!(
            "request bodies waiting for a compute thread already hold {} of {total} bytes \
             (--max-queued-body-bytes); try again shortly",
            total - state.queued_body_bytes.available_permits()
        )));
    };
    let cancel = Arc::new(AtomicBool::new(false));
    // The body and its permit, taken by the job when it starts, or dropped
    // by the guard when the request is done with first: a request that
    // expires in the queue frees its body at once, and its job ends at once.
    let queued: QueuedBody = Arc::new(Mutex::new(Some((bytes, waiting))));
    let _guard = Abandon {
        cancel: cancel.clone(),
        queued: queued.clone(),
    };
    let budget = Budget::unlimited()
        .with_deadline(arrived, deadline)
        .with_cancel_flag(cancel);
    let answer = state
        .compute
        .submit(move || {
            let taken = queued.lock().unwrap_or_else(|e| e.into_inner()).take();
            // The deadline may have passed, or the client gone, in the queue.
            budget.check(0)?;
            let Some((bytes, waiting)) = taken else {
                return Err(wire::RequestError::new(
                    wire::ErrorKind::Cancelled,
                    "",
                    "the request expired in the queue",
                ));
            };
            drop(waiting);
            work(&bytes, &budget)
        })
        .map_err(|full| {
            state.metrics.record_shed(super::observe::Shed::Overloaded);
            Problem::overloaded(format!("{full}; try again shortly"))
        })?;
    // The deadline holds from arrival whatever the pool is doing: when it
    // passes in the queue (or in work that does not stop in time) the answer
    // is 503 at once, and the dropped guard stops the work.
    let left = deadline.saturating_sub(arrived.elapsed());
    let outcome = tokio::time::timeout(left + DEADLINE_GRACE, answer).await;
    if matches!(
        outcome,
        Err(_)
            | Ok(Ok(Err(wire::RequestError {
                kind: wire::ErrorKind::DeadlineExceeded,
                ..
            })))
    ) {
        state.record_deadline_miss();
    }
    match outcome {
        Ok(Ok(result)) => result.map_err(Problem::from),
        Ok(Err(lost)) => {
            tracing::error!(error = %lost, "computation lost");
            Err(Problem::internal(lost.to_string()))
        }
        Err(_) => {
            state.metrics.record_shed(super::observe::Shed::Deadline);
            Err(Problem::from(wire::RequestError::new(
                wire::ErrorKind::DeadlineExceeded,
                "",
                format!(
                    "the request's deadline of {} ms passed before a compute thread finished it \
                     ({} ms waiting in the queue or running)",
                    deadline.as_millis(),
                    arrived.elapsed().as_millis()
                ),
            )))
        }
    }
}

/// How long past its deadline a request may wait for work that checks the
/// deadline itself, before it is answered without it.
const DEADLINE_GRACE: Duration = Duration::from_millis(100);

/// JSON only, and said so: `Content-Type: application/json` (or a `+json`
/// type) is required, and anything else, a missing one included, is a 415.
fn check_content_type(headers: &HeaderMap) -> Result<(), Problem> {
    let value = headers.get(header::CONTENT_TYPE);
    let ok = value
        .map(|v| v.to_str())
        .transpose()
        .map(|v| {
            v.is_some_and(|v| {
                let essence = v
                    .split(';')
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_ascii_lowercase();
                essence == "application/json" || essence.ends_with("+json")
            })
        })
        .unwrap_or(false);
    if ok {
        Ok(())
    } else {
        let got = match value {
            None => "none".to_string(),
            Some(v) => format!("{:?}", v.to_str().unwrap_or("?")),
        };
        Err(Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "Unsupported media type",
            format!("send the request as JSON with `Content-Type: application/json` (got {got})"),
        ))
    }
}

fn too_large(limit: usize) -> Problem {
    Problem::new(
        StatusCode::PAYLOAD_TOO_LARGE,
        "body-too-large",
        "Request body too large",
        format!("the request body exceeds the limit of {limit} bytes"),
    )
}

/// Reads the body, refusing more than `--max-body-bytes` (before reading,
/// when Content-Length already says so), a body that takes longer than
/// `--body-read-timeout-ms` (408), and any body while the bodies being read
/// already hold `--max-inflight-body-bytes` (503 at once: slow uploads
/// cannot pile up memory).
async fn read_body(state: &AppState, headers: &HeaderMap, body: Body) -> Result<Bytes, Problem> {
    let limit = state.config.max_body_bytes;
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limit as u64) {
        return Err(too_large(limit));
    }
    let reserve = declared.map_or(limit, |n| n as usize).max(1);
    let budget = state.config.max_inflight_body_bytes.max(1);
    let permits = u32::try_from(reserve.min(budget)).unwrap_or(u32::MAX);
    let Ok(_reserved) = state.body_bytes.clone().try_acquire_many_owned(permits) else {
        state.metrics.record_shed(super::observe::Shed::Overloaded);
        return Err(Problem::overloaded(format!(
            "request bodies being read already hold {budget} bytes (--max-inflight-body-bytes); \
             try again shortly"
        )));
    };
    let timeout = Duration::from_millis(state.config.body_read_timeout_ms.max(1));
    let Ok(read) = tokio::time::timeout(timeout, to_bytes(body, limit)).await else {
        return Err(Problem::new(
            StatusCode::REQUEST_TIMEOUT,
            "body-timeout",
            "Request body too slow",
            format!(
                "the request body did not arrive within {} ms (--body-read-timeout-ms)",
                timeout.as_millis()
            ),
        ));
    };
    read.map_err(|e| {
        // The only error a size-limited read reports besides I/O is the limit.
        if std::error::Error::source(&e).is_some_and(|s| s.is::<http_body_util::LengthLimitError>())
        {
            too_large(limit)
        } else {
            Problem::new(
                StatusCode::BAD_REQUEST,
                "unreadable-body",
                "Unreadable request body",
                e.to_string(),
            )
        }
    })
}
