//! The session protocol: JSON text frames tagged by `"type"`, decoded and
//! encoded here (no socket in sight) so the WebSocket handler only moves
//! frames. See the README for the message list and an example session.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::dwa::Mode;
use super::obstacles::{MovingObstacle, ObstacleStateView};
use super::setup::{validate_obstacle, RunParameters, SimRequest};
use super::{SimEvent, SimSummary, TrajectorySample};
use crate::plan::PlanOutcome;
use crate::request::{CellInput, ErrorKind, GridSummary, RequestError};

/// Largest accepted `time_scale` (simulated seconds per wall second).
pub const MAX_TIME_SCALE: f64 = 1000.0;

/// A message from the client.
#[derive(Debug, Clone)]
pub enum ClientMessage {
    /// Start a mission: the `/api/v1/simulate` body plus pacing.
    Start {
        request: Box<SimRequest>,
        time_scale: f64,
        state_every: u32,
    },
    /// Add a moving obstacle; without `appear_at_s` it appears now, at `position_m`.
    AddObstacle {
        obstacle: MovingObstacle,
        appear_now: bool,
    },
    RemoveObstacle {
        id: String,
    },
    AddStatic {
        cells: Vec<CellInput>,
    },
    Pause,
    Resume,
    SetTimeScale {
        time_scale: f64,
    },
    Stop,
}

fn bad(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidBody, pointer, detail)
}

fn take_f64(obj: &mut Map<String, Value>, key: &str, default: f64) -> Result<f64, RequestError> {
    match obj.remove(key) {
        None | Some(Value::Null) => Ok(default),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| bad(format!("/{key}"), format!("{key} must be a number"))),
    }
}

/// Decodes the rest of a message (its `type` removed) into a typed body.
fn decode<T: serde::de::DeserializeOwned>(v: Value) -> Result<T, RequestError> {
    let text = serde_json::to_vec(&v).expect("a JSON value serialises");
    crate::request::decode_json(&text)
}

fn time_scale(value: f64, pointer: &str) -> Result<f64, RequestError> {
    crate::request::check_range(value, pointer, 0.0, MAX_TIME_SCALE, true)
}

/// Decodes one text frame.
pub fn decode_client(text: &str) -> Result<ClientMessage, RequestError> {
    let value: Value = crate::request::decode_json(text.as_bytes())?;
    let Value::Object(mut obj) = value else {
        return Err(bad("", "a message is a JSON object with a \"type\""));
    };
    let kind = match obj.remove("type") {
        Some(Value::String(s)) => s,
        _ => return Err(bad("/type", "a message needs a string \"type\"")),
    };
    let rest = |obj: Map<String, Value>| Value::Object(obj);
    let no_fields = |obj: &Map<String, Value>, kind: &str| match obj.keys().next() {
        Some(k) => Err(bad(
            format!("/{k}"),
            format!("`{kind}` takes no field `{k}`"),
        )),
        None => Ok(()),
    };
    Ok(match kind.as_str() {
        "start" => {
            let ts = time_scale(take_f64(&mut obj, "time_scale", 1.0)?, "/time_scale")?;
            let every = take_f64(&mut obj, "state_every", 1.0)?;
            if !((1.0..=10_000.0).contains(&every) && every.fract() == 0.0) {
                return Err(RequestError::new(ErrorKind::InvalidOption, "/state_every", "state_every must be an integer in 1..=10000"));
            }
            ClientMessage::Start { request: Box::new(decode(rest(obj))?), time_scale: ts, state_every: every as u32 }
        }
        "add_obstacle" => {
            let appear_now = !obj.contains_key("appear_at_s");
            let obstacle: MovingObstacle = decode(rest(obj))?;
            validate_obstacle(&obstacle, "")?;
            ClientMessage::AddObstacle { obstacle, appear_now }
        }
        "remove_obstacle" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct Body {
                id: String,
            }
            let b: Body = decode(rest(obj))?;
            ClientMessage::RemoveObstacle { id: b.id }
        }
        "add_static" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct Body {
                cells: Vec<CellInput>,
            }
            let b: Body = decode(rest(obj))?;
            ClientMessage::AddStatic { cells: b.cells }
        }
        "set_time_scale" => {
            let ts = match obj.remove("time_scale") {
                Some(v) => v.as_f64().ok_or_else(|| bad("/time_scale", "time_scale must be a number"))?,
                None => return Err(bad("/time_scale", "missing field `time_scale`")),
            };
            no_fields(&obj, "set_time_scale")?;
            ClientMessage::SetTimeScale { time_scale: time_scale(ts, "/time_scale")? }
        }
        "pause" | "resume" | "stop" => {
            no_fields(&obj, &kind)?;
            match kind.as_str() {
                "pause" => ClientMessage::Pause,
                "resume" => ClientMessage::Resume,
                _ => ClientMessage::Stop,
            }
        }
        other => {
            return Err(bad(
                "/type",
                format!(
                    "unknown message type {other:?}; expected start, add_obstacle, remove_obstacle, add_static, pause, resume, set_time_scale or stop"
                ),
            ))
        }
    })
}

/// A message to the client.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// The mission started: its id, plan and parameters.
    Session {
        id: String,
        grid: GridSummary,
        plan: Box<PlanOutcome>,
        parameters: RunParameters,
        time_scale: f64,
        state_every: u32,
    },
    /// The vehicle and the moving obstacles at one tick.
    State {
        tick: u64,
        t_s: f64,
        vehicle: TrajectorySample,
        mode: Mode,
        obstacles: Vec<ObstacleStateView>,
    },
    Event {
        event: SimEvent,
    },
    /// The mission ended.
    Summary {
        summary: SimSummary,
    },
    Error {
        /// What went wrong and what to do.
        message: String,
        /// JSON pointer into the offending message, when it was one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pointer: Option<String>,
    },
}

impl ServerMessage {
    pub fn error(e: &RequestError) -> Self {
        Self::Error {
            message: e.detail.clone(),
            pointer: Some(e.pointer.clone()),
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("server messages serialise")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_every_client_message() {
        match decode_client(
            r#"{"type": "start", "scenario": "overtaking", "time_scale": 0, "state_every": 5}"#,
        )
        .unwrap()
        {
            ClientMessage::Start {
                request,
                time_scale,
                state_every,
            } => {
                assert_eq!(request.scenario.as_deref(), Some("overtaking"));
                assert_eq!((time_scale, state_every), (0.0, 5));
            }
            m => panic!("{m:?}"),
        }
        let m = decode_client(
            r#"{"type": "add_obstacle", "id": "f", "position_m": {"x": 1, "y": 2}, "velocity_mps": {"x": 0, "y": 0.5}, "radius_m": 0.4}"#,
        )
        .unwrap();
        assert!(matches!(
            m,
            ClientMessage::AddObstacle {
                appear_now: true,
                ..
            }
        ));
        assert!(matches!(
            decode_client(r#"{"type": "remove_obstacle", "id": "f"}"#).unwrap(),
            ClientMessage::RemoveObstacle { .. }
        ));
        assert!(matches!(
            decode_client(r#"{"type": "add_static", "cells": [{"x": 1, "y": 1}]}"#).unwrap(),
            ClientMessage::AddStatic { .. }
        ));
        assert!(matches!(
            decode_client(r#"{"type": "pause"}"#).unwrap(),
            ClientMessage::Pause
        ));
        assert!(matches!(
            decode_client(r#"{"type": "resume"}"#).unwrap(),
            ClientMessage::Resume
        ));
        assert!(matches!(
            decode_client(r#"{"type": "stop"}"#).unwrap(),
            ClientMessage::Stop
        ));
        assert!(matches!(
            decode_client(r#"{"type": "set_time_scale", "time_scale": 4}"#).unwrap(),
            ClientMessage::SetTimeScale { time_scale: 4.0 }
        ));
    }

    #[test]
    fn bad_messages_say_what_is_wrong() {
        for (text, pointer) in [
            ("garbage", ""),
            ("[1]", ""),
            (r#"{"kind": "start"}"#, "/type"),
            (r#"{"type": "fly"}"#, "/type"),
            (r#"{"type": "pause", "now": true}"#, "/now"),
            (
                r#"{"type": "set_time_scale", "time_scale": -1}"#,
                "/time_scale",
            ),
            (r#"{"type": "set_time_scale"}"#, "/time_scale"),
            (r#"{"type": "start", "state_every": 0}"#, "/state_every"),
            (r#"{"type": "start", "grid": 3}"#, "/grid"),
            (
                r#"{"type": "add_obstacle", "id": "", "position_m": {"x": 1, "y": 2}, "velocity_mps": {"x": 0, "y": 0}, "radius_m": 0.4}"#,
                "/id",
            ),
            (r#"{"type": "add_obstacle", "id": "a"}"#, ""),
            (r#"{"type": "remove_obstacle", "id": 3}"#, "/id"),
        ] {
            let e = decode_client(text).unwrap_err();
            assert_eq!(e.pointer, pointer, "{text}: {e:?}");
            assert!(!e.detail.is_empty());
        }
    }
}
