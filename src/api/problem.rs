//! RFC 9457 problem documents: the one place where errors become HTTP.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::wire::{ErrorKind, RequestError};

/// Media type of problem documents.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// A problem document (`type`, `title`, `status`, `detail`) with a JSON
/// pointer to the offending request field.
#[derive(Debug, Clone, Serialize)]
pub struct Problem {
    #[serde(rename = "type")]
    pub type_uri: String,
    pub title: &'static str,
    pub status: u16,
    pub detail: String,
    /// JSON pointer (RFC 6901) into the request body (`""`: the whole
    /// document); absent when the fault is not in the request.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pointer: Option<String>,
    /// Sent as `Retry-After` (seconds), not in the document.
    #[serde(skip)]
    pub retry_after_s: Option<u32>,
}

impl Problem {
    /// A problem of a named type (`urn:auv-planner:problem:<slug>`).
    pub fn new(
        status: StatusCode,
        slug: &str,
        title: &'static str,
        detail: impl Into<String>,
    ) -> Self {
        Self {
            type_uri: format!("urn:auv-planner:problem:{slug}"),
            title,
            status: status.as_u16(),
            detail: detail.into(),
            pointer: None,
            retry_after_s: None,
        }
    }

    /// Asks the client to retry after `seconds` (`Retry-After`).
    pub fn retry_after(mut self, seconds: u32) -> Self {
        self.retry_after_s = Some(seconds);
        self
    }

    /// 503 for work refused because the compute queue is full.
    pub fn overloaded(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "overloaded",
            "Server overloaded",
            detail,
        )
        .retry_after(1)
    }

    pub fn with_pointer(mut self, pointer: impl Into<String>) -> Self {
        self.pointer = Some(pointer.into());
        self
    }

    /// 400 for a query string the route does not take.
    pub fn bad_query(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::BAD_REQUEST,
            "bad-query",
            "Bad query parameter",
            detail,
        )
    }

    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not-found", "Not found", detail)
    }

    pub fn internal(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            detail,
        )
    }
}

impl From<RequestError> for Problem {
    fn from(e: RequestError) -> Self {
        let (status, slug, title) = match e.kind {
            ErrorKind::Malformed => (StatusCode::BAD_REQUEST, "malformed-json", "Malformed JSON"),
            ErrorKind::InvalidBody => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-body",
                "Invalid request body",
            ),
            ErrorKind::InvalidGrid => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-grid",
                "Invalid grid",
            ),
            ErrorKind::GridTooLarge => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "grid-too-large",
                "Grid too large",
            ),
            ErrorKind::InvalidEndpoint => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-endpoint",
                "Invalid start or goal",
            ),
            ErrorKind::InvalidOption => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-option",
                "Invalid option",
            ),
            ErrorKind::DeadlineExceeded => (
                StatusCode::SERVICE_UNAVAILABLE,
                "deadline-exceeded",
                "Deadline exceeded",
            ),
            ErrorKind::Cancelled => (
                StatusCode::SERVICE_UNAVAILABLE,
                "cancelled",
                "Request cancelled",
            ),
            ErrorKind::ResponseTooLarge => (
                StatusCode::UNPROCESSABLE_ENTITY,
                "response-too-large",
                "Response too large",
            ),
        };
        let problem = Problem::new(status, slug, title, e.detail);
        match e.kind {
            ErrorKind::DeadlineExceeded | ErrorKind::Cancelled => problem,
            _ => problem.with_pointer(e.pointer),
        }
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_vec(&self).unwrap_or_default();
        let mut response = (status, body).into_response();
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(s) = self.retry_after_s {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        response
    }
}
