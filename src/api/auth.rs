//! Optional bearer-token authentication for `/api/` routes and the
//! WebSocket, and the CORS policy.
//!
//! HTTP clients send `Authorization: Bearer <token>`. Browsers cannot set
//! headers on a WebSocket, so the session route also accepts the token as a
//! WebSocket subprotocol: the client offers `auv-planner` and
//! `auv-planner.bearer.<token>`, and the server answers with `auv-planner`
//! (a token to be used this way must consist of characters allowed in a
//! subprotocol name: letters, digits and `!#$%&'*+-.^_`|~`). Tokens are
//! compared in constant time.

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tower_http::cors::{AllowOrigin, CorsLayer};

use super::{AppState, Problem};

/// The subprotocol a browser session offers, and the server selects.
pub const SUBPROTOCOL: &str = "auv-planner";
/// Prefix of the subprotocol that carries the token.
pub const TOKEN_SUBPROTOCOL_PREFIX: &str = "auv-planner.bearer.";

/// Equal in time independent of where the inputs differ (`subtle`'s
/// comparison; unequal lengths are told apart at once, as a token's length
/// is no secret).
fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    bool::from(subtle::ConstantTimeEq::ct_eq(a, b))
}

/// Whether the request is a WebSocket handshake (the only place a token
/// may come as a subprotocol).
fn is_upgrade(headers: &HeaderMap) -> bool {
    headers
        .get(header::UPGRADE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.trim().eq_ignore_ascii_case("websocket"))
}

/// Whether the request carries `token`: as a bearer header, or as a session
/// subprotocol on a WebSocket handshake (on plain HTTP routes it is not
/// accepted: proxies redact `Authorization`, not that header).
fn presents(headers: &HeaderMap, token: &str) -> bool {
    let bearer = headers
        .get_all(header::AUTHORIZATION)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .filter_map(|v| {
            let (scheme, rest) = v.trim().split_once(' ')?;
            scheme.eq_ignore_ascii_case("bearer").then(|| rest.trim())
        })
        .any(|given| constant_time_eq(given.as_bytes(), token.as_bytes()));
    let subprotocol = is_upgrade(headers)
        && headers
            .get_all(header::SEC_WEBSOCKET_PROTOCOL)
            .iter()
            .filter_map(|v| v.to_str().ok())
            .flat_map(|v| v.split(','))
            .filter_map(|p| p.trim().strip_prefix(TOKEN_SUBPROTOCOL_PREFIX))
            .any(|given| constant_time_eq(given.as_bytes(), token.as_bytes()));
    bearer || subprotocol
}

/// What a request's token lets it do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Everything (the token, or no token configured).
    Full,
    /// List, read and watch (`--observer-token`): no planning, simulating,
    /// deleting or commanding.
    Observer,
}

/// Refuses `/api/` requests without the configured token (401), and those
/// with the observer token that would do more than read (403). Marks each
/// request with its [`Access`].
pub(super) async fn require_token(
    State(state): State<Arc<AppState>>,
    mut request: Request,
    next: Next,
) -> Response {
    let Some(token) = &state.config.token else {
        request.extensions_mut().insert(Access::Full);
        return next.run(request).await;
    };
    // CORS preflights carry no credentials by design.
    if request.method() == Method::OPTIONS || presents(request.headers(), &token.0) {
        request.extensions_mut().insert(Access::Full);
        return next.run(request).await;
    }
    if let Some(observer) = &state.config.observer_token {
        if presents(request.headers(), &observer.0) {
            // Reading only: a session opened with it may watch, not command.
            if matches!(*request.method(), Method::GET | Method::HEAD) {
                request.extensions_mut().insert(Access::Observer);
                return next.run(request).await;
            }
            return Problem::new(
                StatusCode::FORBIDDEN,
                "read-only-token",
                "Read-only token",
                format!(
                    "the observer token may list, read and watch, not {} {}; use the full token",
                    request.method(),
                    request.uri().path()
                ),
            )
            .into_response();
        }
    }
    let mut response = Problem::new(
        StatusCode::UNAUTHORIZED,
        "unauthorized",
        "Unauthorized",
        "this server requires a token: send `Authorization: Bearer <token>` \
         (or, for a browser session, the subprotocol `auv-planner.bearer.<token>`)",
    )
    .into_response();
    response.headers_mut().insert(
        header::WWW_AUTHENTICATE,
        HeaderValue::from_static("Bearer realm=\"auv-planner\""),
    );
    response
}

/// Whether a WebSocket handshake may go on: a browser's `Origin` must be
/// the server's own (the page it serves) or one of `--cors-origins`; a
/// client that sends none (not a browser) is not checked.
pub(super) fn origin_allowed(headers: &HeaderMap, listed: &[String]) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else {
        return true;
    };
    let Ok(origin) = origin.to_str() else {
        return false;
    };
    let origin = origin.trim();
    if listed.iter().any(|o| o.trim().eq_ignore_ascii_case(origin)) {
        return true;
    }
    let host = headers
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .map(str::trim);
    let authority = origin
        .strip_prefix("http://")
        .or_else(|| origin.strip_prefix("https://"));
    matches!((authority, host), (Some(a), Some(h)) if a.eq_ignore_ascii_case(h))
}

/// The CORS layer for the configured origins; `None` keeps CORS closed.
pub fn cors(origins: &[String]) -> Result<Option<CorsLayer>, String> {
    let origins: Vec<HeaderValue> = origins
        .iter()
        .map(|o| o.trim())
        .filter(|o| !o.is_empty())
        .map(|o| HeaderValue::from_str(o).map_err(|_| format!("not a valid CORS origin: {o:?}")))
        .collect::<Result<_, _>>()?;
    if origins.is_empty() {
        return Ok(None);
    }
    Ok(Some(
        CorsLayer::new()
            .allow_origin(AllowOrigin::list(origins))
            .allow_methods([Method::GET, Method::POST])
            .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION])
            .expose_headers([
                header::RETRY_AFTER,
                header::HeaderName::from_static("x-request-id"),
            ]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_compare_exactly() {
        assert!(constant_time_eq(b"s3cret", b"s3cret"));
        assert!(!constant_time_eq(b"s3cret", b"s3creT"));
        assert!(!constant_time_eq(b"s3cret", b"s3cre"));
        assert!(!constant_time_eq(b"", b"x"));
    }

    #[test]
    fn a_token_comes_as_a_bearer_header_or_a_subprotocol() {
        let mut h = HeaderMap::new();
        assert!(!presents(&h, "tok"));
        h.insert(
            header::AUTHORIZATION,
            HeaderValue::from_static("Bearer tok"),
        );
        assert!(presents(&h, "tok"));
        h.insert(
            header::AUTHORIZATION,
            HeaderValue::from_static("bearer  tok "),
        );
        assert!(presents(&h, "tok"));
        h.insert(header::AUTHORIZATION, HeaderValue::from_static("Basic tok"));
        assert!(!presents(&h, "tok"));
        h.insert(
            header::SEC_WEBSOCKET_PROTOCOL,
            HeaderValue::from_static("auv-planner, auv-planner.bearer.tok"),
        );
        // Only on a WebSocket handshake.
        assert!(!presents(&h, "tok"));
        h.insert(header::UPGRADE, HeaderValue::from_static("websocket"));
        assert!(presents(&h, "tok"));
        assert!(!presents(&h, "to"));
    }

    #[test]
    fn websocket_origins_are_the_page_s_own_or_listed() {
        let mut h = HeaderMap::new();
        h.insert(header::HOST, HeaderValue::from_static("127.0.0.1:8080"));
        let listed = ["https://ops.example.org".to_string()];
        // No Origin: not a browser, nothing to check.
        assert!(origin_allowed(&h, &listed));
        for (origin, ok) in [
            ("http://127.0.0.1:8080", true),
            ("https://127.0.0.1:8080", true),
            ("https://ops.example.org", true),
            ("https://evil.example", false),
            ("http://127.0.0.1:8081", false),
            ("null", false),
        ] {
            h.insert(header::ORIGIN, HeaderValue::from_static(origin));
            assert_eq!(origin_allowed(&h, &listed), ok, "{origin}");
        }
    }

    #[test]
    fn cors_is_closed_unless_origins_are_listed() {
        assert!(cors(&[]).unwrap().is_none());
        assert!(cors(&[" ".into()]).unwrap().is_none());
        assert!(cors(&["https://ops.example.org".into()]).unwrap().is_some());
        assert!(cors(&["bad\norigin".into()]).is_err());
    }
}
