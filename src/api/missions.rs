//! `/api/v1/missions`: the mission records (offline runs and live
//! sessions), listed, read, exported as CSV and deleted. The handlers only
//! translate: the records are the store's ([`crate::missions`]).

use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::{header, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

use super::{AppState, Problem};
use crate::missions::{self, ListQuery, MissionInfo, MissionState, StoreError};

/// Records on one page unless `limit` says otherwise.
pub const DEFAULT_PAGE: usize = 50;
/// The most records on one page.
pub const MAX_PAGE: usize = 500;

/// One page of `GET /api/v1/missions`.
#[derive(Debug, Serialize)]
struct Listing {
    missions: Vec<MissionInfo>,
    /// Records that match the filter, over all pages.
    total: usize,
    offset: usize,
    limit: usize,
}

/// The query's parameters, each at most once and none unknown: a
/// misspelt one is an error, not silently ignored.
fn params<'a>(uri: &Uri, known: &'a [&'a str]) -> Result<Vec<(&'a str, String)>, Problem> {
    let axum::extract::Query(pairs) =
        axum::extract::Query::<Vec<(String, String)>>::try_from_uri(uri)
            .map_err(|e| Problem::bad_query(format!("the query string is not readable: {e}")))?;
    let mut out: Vec<(&str, String)> = Vec::new();
    for (key, value) in pairs {
        let Some(&name) = known.iter().find(|k| **k == key) else {
            let key: String = key.chars().take(40).collect();
            return Err(Problem::bad_query(format!(
                "unknown query parameter `{key}`; this route takes {}",
                known.join(", ")
            )));
        };
        if out.iter().any(|(k, _)| *k == name) {
            return Err(Problem::bad_query(format!(
                "`{name}` is given more than once; give it once"
            )));
        }
        out.push((name, value));
    }
    Ok(out)
}

fn count_param(name: &str, value: &str, max: usize) -> Result<usize, Problem> {
    value
        .parse::<usize>()
        .ok()
        .filter(|n| *n <= max)
        .ok_or_else(|| {
            Problem::bad_query(format!(
                "`{name}` must be a whole number within 0..={max}, got `{}`",
                value.chars().take(40).collect::<String>()
            ))
        })
}

/// Runs a store call on a blocking thread (a database store may block).
async fn on_store<T: Send + 'static>(
    state: &Arc<AppState>,
    call: impl FnOnce(&dyn missions::MissionStore) -> Result<T, StoreError> + Send + 'static,
) -> Result<T, Problem> {
    let store = state.missions.clone();
    tokio::task::spawn_blocking(move || call(store.as_ref()))
        .await
        .map_err(|_| Problem::internal("the mission store failed"))?
        .map_err(store_problem)
}

fn store_problem(e: StoreError) -> Problem {
    match e {
        StoreError::NotFound(id) => no_mission(&id),
        StoreError::Live(id) => Problem::new(
            StatusCode::CONFLICT,
            "mission-live",
            "Mission still running",
            format!("mission {id:?} is still running; stop it first, then delete its record"),
        ),
        e @ (StoreError::TooLarge { .. } | StoreError::Backend(_)) => Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "store-unavailable",
            "Mission store unavailable",
            e.to_string(),
        )
        .retry_after(5),
    }
}

/// The answer for a store call on mission `id`: `found` makes the
/// response from what it found; nothing found is a 404.
fn answer<T>(
    id: &str,
    result: Result<Option<T>, Problem>,
    found: impl FnOnce(T) -> Response,
) -> Response {
    match result {
        Ok(Some(t)) => found(t),
        Ok(None) => no_mission(id).into_response(),
        Err(p) => p.into_response(),
    }
}

fn no_mission(id: &str) -> Problem {
    let id: String = id.chars().take(80).collect();
    Problem::not_found(format!(
        "no mission {id:?} (it may have been deleted, or evicted as the oldest past --max-missions)"
    ))
}

/// `GET /api/v1/missions?state=running,finished&limit=50&offset=0`:
/// newest first.
pub(super) async fn list(State(state): State<Arc<AppState>>, uri: Uri) -> Response {
    let mut query = ListQuery {
        limit: DEFAULT_PAGE,
        ..ListQuery::default()
    };
    let parsed = params(&uri, &["state", "limit", "offset"]).and_then(|pairs| {
        for (name, value) in pairs {
            match name {
                "state" => {
                    for s in value.split(',').filter(|s| !s.is_empty()) {
                        let known = MissionState::parse(s).ok_or_else(|| {
                            let names: Vec<&str> =
                                MissionState::ALL.iter().map(|s| s.name()).collect();
                            Problem::bad_query(format!(
                                "unknown state `{}`; states are {}",
                                s.chars().take(40).collect::<String>(),
                                names.join(", ")
                            ))
                        })?;
                        query.states.push(known);
                    }
                }
                "limit" => query.limit = count_param(name, &value, MAX_PAGE)?,
                _ => query.offset = count_param(name, &value, usize::MAX)?,
            }
        }
        Ok(())
    });
    if let Err(p) = parsed {
        return p.into_response();
    }
    let (offset, limit) = (query.offset, query.limit);
    match on_store(&state, move |s| s.list(&query)).await {
        Ok(page) => Json(Listing {
            missions: page.missions,
            total: page.total,
            offset,
            limit,
        })
        .into_response(),
        Err(p) => p.into_response(),
    }
}

/// `GET /api/v1/missions/{id}?max_points=N`: the record, its trajectory
/// thinned to at most N samples when asked.
pub(super) async fn get(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    uri: Uri,
) -> Response {
    let max_points = match params(&uri, &["max_points"]) {
        Ok(pairs) => match pairs.first() {
            Some((name, value)) => match count_param(name, value, usize::MAX) {
                Ok(n) => Some(n),
                Err(p) => return p.into_response(),
            },
            None => None,
        },
        Err(p) => return p.into_response(),
    };
    let wanted = id.clone();
    let found = on_store(&state, move |s| s.get(&wanted)).await;
    answer(&id, found, |record| {
        let record = match max_points {
            Some(n) => record.downsampled(n),
            None => record,
        };
        Json(record).into_response()
    })
}

/// `GET /api/v1/missions/{id}/trajectory.csv`.
pub(super) async fn trajectory_csv(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    uri: Uri,
) -> Response {
    if let Err(p) = params(&uri, &[]) {
        return p.into_response();
    }
    let wanted = id.clone();
    let csv = on_store(&state, move |s| {
        Ok(s.get(&wanted)?
            .map(|r| missions::csv::trajectory_csv(&r.trajectory)))
    })
    .await;
    answer(&id, csv, |text| {
        let mut r = (StatusCode::OK, text).into_response();
        r.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        );
        if let Ok(v) = HeaderValue::from_str(&format!(
            "attachment; filename=\"{}-trajectory.csv\"",
            id.chars()
                .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect::<String>()
        )) {
            r.headers_mut().insert(header::CONTENT_DISPOSITION, v);
        }
        r
    })
}

/// `DELETE /api/v1/missions/{id}`: a record no longer live; 409 while it runs.
pub(super) async fn delete(
    State(state): State<Arc<AppState>>,
    Path(id): Path<String>,
    uri: Uri,
) -> Response {
    if let Err(p) = params(&uri, &[]) {
        return p.into_response();
    }
    let wanted = id.clone();
    let deleted = on_store(&state, move |s| Ok(s.delete(&wanted)?.then_some(()))).await;
    answer(&id, deleted, |()| StatusCode::NO_CONTENT.into_response())
}
