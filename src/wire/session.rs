//! The session protocol: JSON text frames tagged by `"type"`, decoded and
//! encoded here (no socket in sight) so the WebSocket handler only moves
//! frames. See docs/sessions.md for the message list and an example session.
//!
//! Long because every message type's decoding sits in one match, beside
//! the frames' tests.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::current::CurrentInput;
use super::error::check_range;
use super::error::{ErrorKind, RequestError};
use super::grid::{CellInput, GridSummary};
use super::location::{GeoPoint, Location, PointM};
use super::obstacles::{validate_obstacle, ObstacleInput, MAX_ID_BYTES, MAX_OBSTACLE_SPEED_MPS};
use super::simulate::{RunParameters, SimRequest};
use crate::grid::geo::LatLon;
use crate::plan::PlanOutcome;
use crate::sim::control::Mode;
use crate::sim::obstacles::MovingObstacle;
use crate::sim::obstacles::Xy;
use crate::sim::record::ObstacleStateView;
use crate::sim::TrackUpdate;
use crate::sim::{SimEvent, SimSummary, TrajectorySample};
use nalgebra::{Point2, Vector2};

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
    /// A track update of a contact (see [`UpdateInput`]).
    UpdateObstacle {
        update: UpdateInput,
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
    /// Replace the current (`None`: still water); checked against the
    /// mission's grid by the session.
    SetCurrent {
        current: Option<Box<CurrentInput>>,
    },
    Stop,
}

impl ClientMessage {
    /// The message's `type`.
    pub fn kind(&self) -> &'static str {
        match self {
            ClientMessage::Start { .. } => "start",
            ClientMessage::AddObstacle { .. } => "add_obstacle",
            ClientMessage::UpdateObstacle { .. } => "update_obstacle",
            ClientMessage::RemoveObstacle { .. } => "remove_obstacle",
            ClientMessage::AddStatic { .. } => "add_static",
            ClientMessage::Pause => "pause",
            ClientMessage::Resume => "resume",
            ClientMessage::SetTimeScale { .. } => "set_time_scale",
            ClientMessage::SetCurrent { .. } => "set_current",
            ClientMessage::Stop => "stop",
        }
    }
}

/// The fields a message carries beside its body: its `type`, and for
/// `start` the pacing.
#[derive(Debug, Default)]
struct Extras {
    time_scale: Option<f64>,
    state_every: Option<f64>,
    /// Whether the body names `appear_at_s` (an obstacle without it appears now).
    appear_at_given: bool,
}

/// Reads a message body `T` straight from the frame's object, taking the
/// message's own fields (`type`, and with `pacing` the pacing) out on the
/// way: one pass over the text, no intermediate JSON tree.
struct Body<'x, T> {
    extras: &'x mut Extras,
    pacing: bool,
    body: std::marker::PhantomData<T>,
}

impl<'de, T: Deserialize<'de>> serde::de::DeserializeSeed<'de> for Body<'_, T> {
    type Value = T;
    fn deserialize<D: serde::Deserializer<'de>>(self, de: D) -> Result<T, D::Error> {
        de.deserialize_map(self)
    }
}

impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for Body<'_, T> {
    type Value = T;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(serde::de::value::MapAccessDeserializer::new(Without {
            map,
            extras: self.extras,
            pacing: self.pacing,
        }))
    }
}

/// The frame's object as the body sees it: without the message's own fields.
struct Without<'x, A> {
    map: A,
    extras: &'x mut Extras,
    pacing: bool,
}

impl<'de, A: serde::de::MapAccess<'de>> serde::de::MapAccess<'de> for Without<'_, A> {
    type Error = A::Error;
    fn next_key_seed<K: serde::de::DeserializeSeed<'de>>(
        &mut self,
        mut seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        loop {
            let key = Key {
                seed,
                pacing: self.pacing,
            };
            // The body's own key is read inside the map's key, so an error
            // in it (an unknown field) points at that key.
            match self.map.next_key_seed(key)? {
                None => return Ok(None),
                Some(Keyed::Body(key, appear_at)) => {
                    self.extras.appear_at_given |= appear_at;
                    return Ok(Some(key));
                }
                Some(Keyed::Own(own, unused)) => {
                    match own {
                        Own::Type => {
                            self.map.next_value::<serde::de::IgnoredAny>()?;
                        }
                        Own::TimeScale => self.extras.time_scale = self.map.next_value()?,
                        Own::StateEvery => self.extras.state_every = self.map.next_value()?,
                    }
                    seed = unused;
                }
            }
        }
    }
    fn next_value_seed<V: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// A message's own field.
enum Own {
    Type,
    TimeScale,
    StateEvery,
}

/// A key: the message's own (with the body's key seed handed back), or the
/// body's (and whether it is `appear_at_s`).
enum Keyed<K, V> {
    Own(Own, K),
    Body(V, bool),
}

/// Reads a key, and hands it to the body's seed unless it is the message's own.
struct Key<K> {
    seed: K,
    pacing: bool,
}

impl<'de, K: serde::de::DeserializeSeed<'de>> serde::de::DeserializeSeed<'de> for Key<K> {
    type Value = Keyed<K, K::Value>;
    fn deserialize<D: serde::Deserializer<'de>>(self, de: D) -> Result<Self::Value, D::Error> {
        de.deserialize_str(self)
    }
}

impl<'de, K: serde::de::DeserializeSeed<'de>> serde::de::Visitor<'de> for Key<K> {
    type Value = Keyed<K, K::Value>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a field name")
    }
    fn visit_str<E: serde::de::Error>(self, key: &str) -> Result<Self::Value, E> {
        use serde::de::IntoDeserializer;
        let own = match key {
            "type" => Some(Own::Type),
            "time_scale" if self.pacing => Some(Own::TimeScale),
            "state_every" if self.pacing => Some(Own::StateEvery),
            _ => None,
        };
        match own {
            Some(own) => Ok(Keyed::Own(own, self.seed)),
            None => {
                let appear_at = key == "appear_at_s";
                let key = self.seed.deserialize(key.into_deserializer())?;
                Ok(Keyed::Body(key, appear_at))
            }
        }
    }
}

/// A message's `type`, read without building the rest.
#[derive(Deserialize)]
struct Tag {
    #[serde(rename = "type", default)]
    kind: Option<Value>,
}

fn bad(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidBody, pointer, detail)
}

/// Decodes one message's body, and its pacing for `start`.
fn body<T: serde::de::DeserializeOwned>(
    text: &str,
    pacing: bool,
) -> Result<(T, Extras), RequestError> {
    let mut extras = Extras::default();
    let seed = Body {
        extras: &mut extras,
        pacing,
        body: std::marker::PhantomData,
    };
    let body = super::error::decode_json_seed(text.as_bytes(), seed)?;
    Ok((body, extras))
}

fn time_scale(value: f64, pointer: &str) -> Result<f64, RequestError> {
    super::error::check_range(value, pointer, 0.0, MAX_TIME_SCALE, true)
}

/// A message that takes no fields.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Empty {}

/// Decodes one text frame: its `type` first (skimming the rest), then its
/// body in one pass, straight into the typed message.
pub fn decode_client(text: &str) -> Result<ClientMessage, RequestError> {
    let first = text.bytes().find(|b| !b.is_ascii_whitespace());
    if first != Some(b'{') {
        // Not JSON at all is a syntax error; other JSON, the wrong shape.
        serde_json::from_str::<serde::de::IgnoredAny>(text)
            .map_err(|e| RequestError::new(ErrorKind::Malformed, "", e.to_string()))?;
        return Err(bad("", "a message is a JSON object with a \"type\""));
    }
    let tag: Tag = super::error::decode_json(text.as_bytes())?;
    let Some(Value::String(kind)) = tag.kind else {
        return Err(bad("/type", "a message needs a string \"type\""));
    };
    Ok(match kind.as_str() {
        "start" => {
            let (request, extras) = body::<SimRequest>(text, true)?;
            let ts = time_scale(extras.time_scale.unwrap_or(1.0), "/time_scale")?;
            let every = extras.state_every.unwrap_or(1.0);
            if !((1.0..=10_000.0).contains(&every) && every.fract() == 0.0) {
                return Err(RequestError::new(
                    ErrorKind::InvalidOption,
                    "/state_every",
                    "state_every must be an integer in 1..=10000",
                ));
            }
            ClientMessage::Start {
                request: Box::new(request),
                time_scale: ts,
                state_every: every as u32,
            }
        }
        "add_obstacle" => {
            let (obstacle, extras) = body::<ObstacleInput>(text, false)?;
            validate_obstacle(&obstacle, "")?;
            ClientMessage::AddObstacle {
                obstacle: obstacle.into(),
                appear_now: !extras.appear_at_given,
            }
        }
        "update_obstacle" => {
            let (update, _) = body::<UpdateInput>(text, false)?;
            update.validate()?;
            ClientMessage::UpdateObstacle { update }
        }
        "remove_obstacle" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct Remove {
                id: String,
            }
            let (b, _) = body::<Remove>(text, false)?;
            ClientMessage::RemoveObstacle { id: b.id }
        }
        "add_static" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct AddStatic {
                cells: Vec<CellInput>,
            }
            let (b, _) = body::<AddStatic>(text, false)?;
            ClientMessage::AddStatic { cells: b.cells }
        }
        "set_time_scale" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct SetTimeScale {
                time_scale: Option<f64>,
            }
            let (b, _) = body::<SetTimeScale>(text, false)?;
            let value = b
                .time_scale
                .ok_or_else(|| bad("/time_scale", "missing field `time_scale`"))?;
            ClientMessage::SetTimeScale {
                time_scale: time_scale(value, "/time_scale")?,
            }
        }
        "set_current" => {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct SetCurrent {
                #[serde(default, deserialize_with = "super::objects::one_or_null")]
                current: Option<Option<CurrentInput>>,
            }
            let (b, _) = body::<SetCurrent>(text, false)?;
            let current = b
                .current
                .ok_or_else(|| bad("/current", "missing field `current` (null for still water)"))?;
            ClientMessage::SetCurrent {
                current: current.map(Box::new),
            }
        }
        "pause" | "resume" | "stop" => {
            body::<Empty>(text, false)?;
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
                    "unknown message type {other:?}; expected start, add_obstacle, update_obstacle, remove_obstacle, add_static, set_current, pause, resume, set_time_scale or stop"
                ),
            ))
        }
    })
}

/// A track update as a client gives it: a position in the grid frame or
/// as lat/lon (georeferenced grids), and optionally a velocity in the grid
/// frame or as course (degrees clockwise from north) and speed.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpdateInput {
    pub id: String,
    #[serde(default, deserialize_with = "super::objects::optional")]
    pub position_m: Option<Xy>,
    #[serde(default, deserialize_with = "super::objects::optional")]
    pub position: Option<GeoPoint>,
    #[serde(default, deserialize_with = "super::objects::optional")]
    pub velocity_mps: Option<Xy>,
    #[serde(default)]
    pub course_deg: Option<f64>,
    #[serde(default)]
    pub speed_mps: Option<f64>,
    #[serde(default)]
    pub at_s: Option<f64>,
}

impl UpdateInput {
    /// Checks the fields alone (the session checks them against its mission).
    pub fn validate(&self) -> Result<(), RequestError> {
        let option = |p: &str, d: String| RequestError::new(ErrorKind::InvalidOption, p, d);
        if self.id.is_empty() || self.id.len() > MAX_ID_BYTES {
            return Err(option(
                "/id",
                format!("id must be 1 to {MAX_ID_BYTES} bytes long"),
            ));
        }
        match (self.position_m, self.position) {
            (Some(p), None) => {
                check_range(p.x, "/position_m/x", -1.0e6, 1.0e6, true)?;
                check_range(p.y, "/position_m/y", -1.0e6, 1.0e6, true)?;
            }
            (None, Some(g)) => {
                check_range(g.lat, "/position/lat", -90.0, 90.0, true)?;
                check_range(g.lon, "/position/lon", -180.0, 180.0, true)?;
            }
            (Some(_), Some(_)) => {
                return Err(option(
                    "/position",
                    "give position_m or position (lat/lon), not both".into(),
                ))
            }
            (None, None) => {
                return Err(bad(
                    "/position_m",
                    "missing field `position_m` (or `position` as lat/lon)",
                ))
            }
        }
        let speed = match (self.velocity_mps, self.course_deg, self.speed_mps) {
            (Some(v), None, None) => {
                check_range(v.x, "/velocity_mps/x", -1.0e6, 1.0e6, true)?;
                check_range(v.y, "/velocity_mps/y", -1.0e6, 1.0e6, true)?;
                Some(("/velocity_mps", v.x.hypot(v.y)))
            }
            (None, Some(c), Some(u)) => {
                check_range(c, "/course_deg", 0.0, 360.0, true)?;
                check_range(u, "/speed_mps", 0.0, MAX_OBSTACLE_SPEED_MPS, true)?;
                None
            }
            (None, None, None) => None,
            (Some(_), _, _) => {
                return Err(option(
                    "/velocity_mps",
                    "give velocity_mps or course_deg and speed_mps, not both".into(),
                ))
            }
            (None, None, Some(_)) => return Err(bad("/course_deg", "speed_mps needs course_deg")),
            (None, Some(_), None) => return Err(bad("/speed_mps", "course_deg needs speed_mps")),
        };
        if let Some((pointer, speed)) = speed {
            if speed > MAX_OBSTACLE_SPEED_MPS {
                return Err(option(
                    pointer,
                    format!(
                        "the obstacle moves at {speed:.2} m/s, faster than the limit of \
                         {MAX_OBSTACLE_SPEED_MPS} m/s"
                    ),
                ));
            }
        }
        if let Some(t) = self.at_s {
            check_range(t, "/at_s", 0.0, 1.0e6, true)?;
        }
        Ok(())
    }

    /// The update in the simulation's grid frame, on a mission at `location`.
    pub fn to_sim(&self, location: &Location) -> Result<TrackUpdate, RequestError> {
        let geo_needed = |pointer: &str| {
            RequestError::new(
                ErrorKind::InvalidOption,
                pointer,
                "lat/lon and course need a georeferenced grid; give position_m and velocity_mps \
                 in the grid frame",
            )
        };
        let position_m = match (self.position_m, self.position) {
            (Some(p), _) => Point2::new(p.x, p.y),
            (None, Some(g)) => {
                let Some(georef) = &location.georef else {
                    return Err(geo_needed("/position"));
                };
                let (x, y) = georef.to_map(g.into());
                let (sx, sy) = location.sim_of(PointM { x_m: x, y_m: y });
                Point2::new(sx, sy)
            }
            (None, None) => unreachable!("validated"),
        };
        let velocity_mps = match (self.velocity_mps, self.course_deg, self.speed_mps) {
            (Some(v), _, _) => Some(Vector2::new(v.x, v.y)),
            (None, Some(course), Some(speed)) => {
                let Some(georef) = &location.georef else {
                    return Err(geo_needed("/course_deg"));
                };
                // The course's direction on the grid: where a point a little
                // way along it lands (meridians converge off the central one).
                let here = self.position.map(LatLon::from).unwrap_or_else(|| {
                    let p = location.point_of_sim(position_m.x, position_m.y);
                    georef.to_geo(p.x_m, p.y_m)
                });
                let ahead = crate::grid::geo::destination(here, course, 10.0);
                let (a, b) = (georef.to_map(here), georef.to_map(ahead));
                let (dx, dy) = (b.0 - a.0, -(b.1 - a.1));
                let n = dx.hypot(dy);
                Some(Vector2::new(dx, dy) / n * speed)
            }
            _ => None,
        };
        Ok(TrackUpdate {
            id: self.id.clone(),
            position_m,
            velocity_mps,
            at_s: self.at_s,
        })
    }
}

/// A message to the client.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// The mission started: its id, plan and parameters.
    Session {
        id: String,
        /// The mission's record: `GET /api/v1/missions/{mission_id}`.
        mission_id: String,
        grid: GridSummary,
        plan: Box<PlanOutcome>,
        parameters: Box<RunParameters>,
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
        // The tag may come anywhere; the body is read in the same pass as the pacing.
        match decode_client(r#"{"state_every": 2, "scenario": "head-on", "type": "start"}"#)
            .unwrap()
        {
            ClientMessage::Start {
                request,
                time_scale,
                state_every,
            } => {
                assert_eq!(request.scenario.as_deref(), Some("head-on"));
                assert_eq!((time_scale, state_every), (1.0, 2));
            }
            m => panic!("{m:?}"),
        }
        let later = decode_client(
            r#"{"type": "add_obstacle", "id": "g", "position_m": {"x": 1, "y": 2}, "velocity_mps": {"x": 0, "y": 0.5}, "radius_m": 0.4, "appear_at_s": 7}"#,
        )
        .unwrap();
        match later {
            ClientMessage::AddObstacle {
                obstacle,
                appear_now,
            } => {
                assert!(!appear_now);
                assert_eq!(obstacle.appear_at_s, 7.0);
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
            (
                r#"{"scenario": "overtaking", "bogus": 1, "type": "start"}"#,
                "/bogus",
            ),
            (r#"{"type": "start", "time_scale": "fast"}"#, "/time_scale"),
            (r#"{"type": "start", "time_scale": 2000}"#, "/time_scale"),
            (
                r#"{"type": "add_static", "time_scale": 1, "cells": []}"#,
                "/time_scale",
            ),
            (
                r#"{"type": "start", "vehicle": {"max_surge_mps": "x"}}"#,
                "/vehicle/max_surge_mps",
            ),
        ] {
            let e = decode_client(text).unwrap_err();
            assert_eq!(e.pointer, pointer, "{text}: {e:?}");
            assert!(!e.detail.is_empty());
        }
    }
}
