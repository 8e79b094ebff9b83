//! Errors of the wire layer and the decoding of JSON documents: every error
//! has a kind and a JSON pointer (RFC 6901) to the offending field.

use crate::plan::{Budget, Stopped};

/// What went wrong with a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Not JSON (syntax error, truncated).
    Malformed,
    /// JSON of the wrong shape: missing or unknown field, wrong type, unknown planner.
    InvalidBody,
    /// The grid cannot be built (ragged rows, unknown characters...).
    InvalidGrid,
    /// The grid has more cells than the configured limit.
    GridTooLarge,
    /// Start or goal out of bounds or blocked.
    InvalidEndpoint,
    /// A number or option out of its range.
    InvalidOption,
    /// The planning deadline passed.
    DeadlineExceeded,
    /// The request was cancelled (the client went away, the server is stopping).
    Cancelled,
    /// The answer would be larger than the documented bound.
    ResponseTooLarge,
}

/// A request error: kind, a JSON pointer to the bad field, and what to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{detail}")]
pub struct RequestError {
    pub kind: ErrorKind,
    /// JSON pointer (RFC 6901) into the request; empty for the whole document.
    pub pointer: String,
    pub detail: String,
}

impl RequestError {
    pub fn new(kind: ErrorKind, pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        Self {
            kind,
            pointer: pointer.into(),
            detail: detail.into(),
        }
    }
}

impl RequestError {
    /// The request's budget ran out (or it was cancelled) while `stage`
    /// was under way: "decoding the grid", "burning the no-go zones".
    pub fn stopped_in(stage: &str, s: Stopped) -> Self {
        let (kind, detail) = match s {
            Stopped::DeadlineExceeded { deadline_ms, .. } => (
                ErrorKind::DeadlineExceeded,
                format!("the request's deadline of {deadline_ms} ms passed while {stage}"),
            ),
            Stopped::Cancelled { .. } => (
                ErrorKind::Cancelled,
                format!("the request was cancelled while {stage}"),
            ),
        };
        Self::new(kind, "", detail)
    }
}

impl From<crate::plan::Unsupported> for RequestError {
    /// An option the chosen planner refuses, pointed at.
    fn from(u: crate::plan::Unsupported) -> Self {
        Self::new(
            ErrorKind::InvalidOption,
            format!("/options/{}", u.option),
            u.detail,
        )
    }
}

impl From<crate::sim::SimStopped> for RequestError {
    fn from(s: crate::sim::SimStopped) -> Self {
        // The planner's kind of stop, told as the simulation's.
        Self {
            detail: s.to_string(),
            ..Self::from(s.stopped)
        }
    }
}

impl From<Stopped> for RequestError {
    fn from(s: Stopped) -> Self {
        let kind = match s {
            Stopped::DeadlineExceeded { .. } => ErrorKind::DeadlineExceeded,
            Stopped::Cancelled { .. } => ErrorKind::Cancelled,
        };
        Self::new(kind, "", s.to_string())
    }
}

/// Limits applied while validating and planning.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Largest grid accepted, in cells.
    pub max_cells: u64,
}

/// Encodes an answer as JSON, stopping when `budget` is spent: a plan's
/// answer may run to tens of megabytes.
pub fn encode_json<T: serde::Serialize + ?Sized>(
    value: &T,
    budget: &Budget,
) -> Result<Vec<u8>, RequestError> {
    let mut out = Budgeted {
        bytes: Vec::new(),
        budget,
        check_at: BYTES_PER_BUDGET_CHECK,
        stopped: None,
    };
    match serde_json::to_writer(&mut out, value) {
        Ok(()) => Ok(out.bytes),
        Err(e) => match out.stopped {
            Some(s) => Err(RequestError::stopped_in("writing the answer", s)),
            // The answers are plain data: maps with string keys, finite numbers.
            None => panic!("an answer failed to serialise: {e}"),
        },
    }
}

/// How many bytes of an answer are written between two looks at the budget.
const BYTES_PER_BUDGET_CHECK: usize = 1 << 20;

/// A byte buffer that refuses more once the budget is spent.
struct Budgeted<'a> {
    bytes: Vec<u8>,
    budget: &'a Budget,
    check_at: usize,
    stopped: Option<Stopped>,
}

impl std::io::Write for Budgeted<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes.extend_from_slice(buf);
        if self.bytes.len() >= self.check_at {
            self.check_at = self.bytes.len() + BYTES_PER_BUDGET_CHECK;
            if let Err(s) = self.budget.check(0) {
                self.stopped = Some(s);
                return Err(std::io::Error::other(s));
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Decodes a JSON body into a type, classifying the error (syntax → malformed,
/// shape → invalid body) and pointing at the field serde stopped on.
pub fn decode_json<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, RequestError> {
    decode_json_seed(bytes, std::marker::PhantomData::<T>)
}

/// [`decode_json`] through a seed: for documents read in one pass by a
/// hand-written visitor (the session protocol's tagged messages).
pub fn decode_json_seed<'de, S>(bytes: &'de [u8], seed: S) -> Result<S::Value, RequestError>
where
    S: serde::de::DeserializeSeed<'de>,
{
    // A request is an object; serde would also take an array of its fields.
    let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
    if first == Some(&b'[') {
        return Err(RequestError::new(
            ErrorKind::InvalidBody,
            "",
            "the request must be a JSON object, not an array",
        ));
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let mut track = serde_path_to_error::Track::new();
    let result = seed.deserialize(serde_path_to_error::Deserializer::new(&mut de, &mut track));
    if let Ok(value) = result {
        // Trailing characters after the document are a syntax error.
        return match de.end() {
            Ok(()) => Ok(value),
            Err(e) => Err(RequestError::new(ErrorKind::Malformed, "", e.to_string())),
        };
    }
    result.map_err(|inner| {
        let pointer = path_to_pointer(&track.path());
        let message = in_contract_words(&inner.to_string());
        let kind = match inner.classify() {
            serde_json::error::Category::Data => ErrorKind::InvalidBody,
            // serde_json reports a number it cannot hold (1e999) as a syntax error;
            // it is well-formed JSON with a non-finite value.
            _ if message.starts_with("number out of range") => ErrorKind::InvalidOption,
            _ => ErrorKind::Malformed,
        };
        RequestError::new(kind, pointer, message)
    })
}

/// A decoding error in the contract's words: serde names the Rust type it
/// expected (`expected i64`, `integer ... as u128`); a client reads what
/// kind of number the field takes instead.
fn in_contract_words(message: &str) -> String {
    const TYPES: [(&str, &str); 10] = [
        ("i64", "a whole number"),
        ("i32", "a whole number"),
        ("u64", "a whole number of 0 or more"),
        ("usize", "a whole number of 0 or more"),
        ("u32", "a whole number from 0 to 4294967295"),
        ("u16", "a whole number from 0 to 65535"),
        ("u8", "a whole number from 0 to 255"),
        ("f64", "a number"),
        ("f32", "a number"),
        ("u128", "a whole number"),
    ];
    let mut out = message.replace("` as u128", "`").replace("` as i128", "`");
    for (rust, words) in TYPES {
        for end in [" ", ","] {
            out = out.replace(
                &format!("expected {rust}{end}"),
                &format!("expected {words}{end}"),
            );
        }
        if let Some(head) = out.strip_suffix(&format!("expected {rust}")) {
            out = format!("{head}expected {words}");
        }
    }
    out
}

fn escape_pointer(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

fn path_to_pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                out.push('/');
                out.push_str(&escape_pointer(key));
            }
            Segment::Unknown => {}
        }
    }
    out
}

/// `value` when it is finite and in range (`lo` inclusive or not, `hi`
/// inclusive), else an `invalid-option` error at `pointer`.
pub(crate) fn check_range(
    value: f64,
    pointer: &str,
    lo: f64,
    hi: f64,
    lo_inclusive: bool,
) -> Result<f64, RequestError> {
    let above_lo = if lo_inclusive {
        value >= lo
    } else {
        value > lo
    };
    if value.is_finite() && above_lo && value <= hi {
        return Ok(value);
    }
    let open = if lo_inclusive { '[' } else { '(' };
    Err(RequestError::new(
        ErrorKind::InvalidOption,
        pointer,
        format!(
            "{} must be a finite number in {open}{lo}, {hi}], got {value}",
            &pointer[pointer.rfind('/').map_or(0, |i| i + 1)..]
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    #[test]
    fn an_answer_is_written_whole_within_its_budget_and_stopped_past_it() {
        // About 3 MB of JSON: three looks at the budget.
        let answer: Vec<f64> = (0..300_000).map(|i| f64::from(i) * 0.5).collect();
        let whole = encode_json(&answer, &Budget::unlimited()).unwrap();
        assert_eq!(whole, serde_json::to_vec(&answer).unwrap());
        let spent = Budget::unlimited().with_cancel_flag(Arc::new(AtomicBool::new(true)));
        let e = encode_json(&answer, &spent).unwrap_err();
        assert_eq!(
            (e.kind, e.detail.as_str()),
            (
                ErrorKind::Cancelled,
                "the request was cancelled while writing the answer"
            )
        );
        // An answer under a megabyte is written without a look.
        assert_eq!(encode_json(&answer[..1000], &spent).unwrap().len(), {
            serde_json::to_vec(&answer[..1000]).unwrap().len()
        });
    }
}
