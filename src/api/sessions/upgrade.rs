//! The session route's handshake: the checks before a WebSocket is
//! taken (origin, shutdown, a free slot), and the problem answered to a
//! request that is not a WebSocket handshake.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::WebSocketUpgrade;
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

use super::super::{AppState, Problem};
use super::run;

pub(in crate::api) async fn sessions(
    ws: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
    State(state): State<Arc<AppState>>,
    access: Option<axum::Extension<crate::api::auth::Access>>,
    headers: axum::http::HeaderMap,
) -> Response {
    let ws = match ws {
        Ok(ws) => ws,
        Err(rejection) => return not_a_websocket(&rejection),
    };
    // Any web page could otherwise drive a server on this machine.
    if !crate::api::auth::origin_allowed(&headers, &state.config.cors_origins) {
        return Problem::new(
            StatusCode::FORBIDDEN,
            "forbidden-origin",
            "Origin not allowed",
            format!(
                "WebSocket sessions are open to this server's own page and to --cors-origins; not to {:?}",
                headers
                    .get(header::ORIGIN)
                    .and_then(|v| v.to_str().ok())
                    .unwrap_or("?")
            ),
        )
        .into_response();
    }
    if *state.shutdown.borrow() {
        return Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "shutting-down",
            "Shutting down",
            "the server is shutting down and takes no new sessions",
        )
        .retry_after(5)
        .into_response();
    }
    let Ok(permit) = state.session_slots.clone().try_acquire_owned() else {
        state
            .metrics
            .record_shed(crate::api::observe::Shed::TooManySessions);
        let mut r = Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "too-many-sessions",
            "Too many sessions",
            format!(
                "all {} session slots are in use (--max-sessions); try again when one ends",
                state.config.max_sessions
            ),
        )
        .into_response();
        r.headers_mut()
            .insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
        return r;
    };
    let id = format!(
        "s-{}",
        state.next_session.fetch_add(1, Ordering::Relaxed) + 1
    );
    // A browser that sends its token as a subprotocol must get one back.
    // Messages and frames are limited like request bodies.
    let max_bytes = state.config.max_body_bytes;
    ws.protocols([crate::api::auth::SUBPROTOCOL])
        .max_message_size(max_bytes)
        .max_frame_size(max_bytes)
        .on_upgrade(move |socket| async move {
            tracing::info!(session = %id, "session opened");
            let read_only = access.is_some_and(|a| a.0 == crate::api::auth::Access::Observer);
            run(socket, state, id.clone(), read_only).await;
            drop(permit);
            tracing::info!(session = %id, "session closed");
        })
}

/// A request to the session route that is not a WebSocket handshake.
fn not_a_websocket(rejection: &WebSocketUpgradeRejection) -> Response {
    let status = rejection.status();
    let (status, slug, title) = if status == StatusCode::UPGRADE_REQUIRED
        || matches!(
            rejection,
            WebSocketUpgradeRejection::InvalidConnectionHeader(_)
                | WebSocketUpgradeRejection::InvalidUpgradeHeader(_)
        ) {
        (
            StatusCode::UPGRADE_REQUIRED,
            "upgrade-required",
            "WebSocket upgrade required",
        )
    } else {
        (
            StatusCode::BAD_REQUEST,
            "bad-handshake",
            "Bad WebSocket handshake",
        )
    };
    let mut r = Problem::new(
        status,
        slug,
        title,
        format!(
            "{}: this route is a WebSocket; open it with a WebSocket client (see docs/sessions.md)",
            rejection.body_text()
        ),
    )
    .into_response();
    if status == StatusCode::UPGRADE_REQUIRED {
        r.headers_mut()
            .insert(header::UPGRADE, HeaderValue::from_static("websocket"));
    }
    r
}
