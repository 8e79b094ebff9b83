//! Moving obstacles and static cells as clients give them, and their checks.

use serde::{Deserialize, Serialize};

use super::error::{check_range, ErrorKind, RequestError};
use super::grid::CellInput;
use crate::sim::estimate::Sensing;
use crate::sim::obstacles::{MovingObstacle, TrackPoint, Xy};

/// Longest obstacle id, bytes.
pub const MAX_ID_BYTES: usize = 64;
/// Fastest moving obstacle accepted, m/s: well above anything that shares
/// the water with an AUV (fish, other vehicles, a ship's drift).
pub const MAX_OBSTACLE_SPEED_MPS: f64 = 10.0;

/// Cells blocked at a time, as a client gives them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticEventInput {
    pub at_s: f64,
    #[serde(deserialize_with = "super::objects::list")]
    pub cells: Vec<CellInput>,
}

/// Most points of an obstacle's track.
pub const MAX_TRACK_POINTS: usize = 1000;

/// A moving obstacle as a client gives it: a circle moving at constant
/// velocity from `position_m`, its position at `appear_at_s`; or one that
/// follows a `track` of timed waypoints. Either may carry `sensing`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleInput {
    pub id: String,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub position_m: Option<Xy>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub velocity_mps: Option<Xy>,
    pub radius_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub appear_at_s: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional_list"
    )]
    pub track: Option<Vec<TrackPoint>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_at_end: Option<bool>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub sensing: Option<Sensing>,
}

impl From<MovingObstacle> for ObstacleInput {
    fn from(o: MovingObstacle) -> Self {
        let tracked = !o.track.is_empty();
        Self {
            id: o.id,
            position_m: (!tracked).then_some(o.position_m),
            velocity_mps: (!tracked).then_some(o.velocity_mps),
            radius_m: o.radius_m,
            appear_at_s: (!tracked && o.appear_at_s != 0.0).then_some(o.appear_at_s),
            track: tracked.then_some(o.track),
            hold_at_end: o.hold_at_end.then_some(true),
            sensing: o.sensing,
        }
    }
}

impl From<ObstacleInput> for MovingObstacle {
    /// A checked input (see [`validate_obstacle`]).
    fn from(o: ObstacleInput) -> Self {
        let track = o.track.unwrap_or_default();
        Self {
            id: o.id,
            position_m: o
                .position_m
                .or(track.first().map(|p| p.position_m))
                .unwrap_or_default(),
            velocity_mps: o.velocity_mps.unwrap_or_default(),
            radius_m: o.radius_m,
            appear_at_s: track
                .first()
                .map_or(o.appear_at_s.unwrap_or(0.0), |p| p.t_s),
            track,
            hold_at_end: o.hold_at_end.unwrap_or(false),
            sensing: o.sensing,
        }
    }
}

fn invalid(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

fn speed_check(speed_mps: f64, pointer: String) -> Result<(), RequestError> {
    if speed_mps > MAX_OBSTACLE_SPEED_MPS {
        return Err(invalid(
            pointer,
            format!(
                "the obstacle moves at {speed_mps:.2} m/s, faster than the limit of \
                 {MAX_OBSTACLE_SPEED_MPS} m/s"
            ),
        ));
    }
    Ok(())
}

fn check_xy(v: Xy, pointer: &str) -> Result<(), RequestError> {
    check_range(v.x, &format!("{pointer}/x"), -1.0e6, 1.0e6, true)?;
    check_range(v.y, &format!("{pointer}/y"), -1.0e6, 1.0e6, true)?;
    Ok(())
}

/// Checks a sensing block at `pointer`.
pub fn validate_sensing(s: &Sensing, pointer: &str) -> Result<(), RequestError> {
    s.validate().map_err(|(field, v)| {
        invalid(
            format!("{pointer}/{field}"),
            format!("{field} is out of range: {v}"),
        )
    })
}

/// Checks a track: 1 to [`MAX_TRACK_POINTS`] points in increasing time,
/// none faster than [`MAX_OBSTACLE_SPEED_MPS`] from the one before; a
/// single point must be held.
fn validate_track(track: &[TrackPoint], hold: bool, pointer: &str) -> Result<(), RequestError> {
    if track.is_empty() || track.len() > MAX_TRACK_POINTS {
        return Err(invalid(
            pointer,
            format!(
                "a track has 1 to {MAX_TRACK_POINTS} points, not {}",
                track.len()
            ),
        ));
    }
    if track.len() == 1 && !hold {
        return Err(invalid(
            pointer,
            "a track of one point is gone at once: give hold_at_end true, or more points",
        ));
    }
    for (i, p) in track.iter().enumerate() {
        let at = format!("{pointer}/{i}");
        check_range(p.t_s, &format!("{at}/t_s"), 0.0, 1.0e6, true)?;
        check_xy(p.position_m, &format!("{at}/position_m"))?;
        if let Some(before) = i.checked_sub(1).map(|j| track[j]) {
            let span = p.t_s - before.t_s;
            if span <= 0.0 {
                return Err(invalid(
                    format!("{at}/t_s"),
                    format!(
                        "track points must be in increasing time: {} after {}",
                        p.t_s, before.t_s
                    ),
                ));
            }
            let d =
                (p.position_m.x - before.position_m.x).hypot(p.position_m.y - before.position_m.y);
            speed_check(d / span, format!("{at}/position_m"))?;
        }
    }
    Ok(())
}

/// Checks one moving obstacle (at index `i` of `/obstacles`, or `pointer` itself).
pub fn validate_obstacle(o: &ObstacleInput, pointer: &str) -> Result<(), RequestError> {
    if o.id.is_empty() || o.id.len() > MAX_ID_BYTES {
        return Err(invalid(
            format!("{pointer}/id"),
            format!("id must be 1 to {MAX_ID_BYTES} bytes long"),
        ));
    }
    match (&o.track, o.position_m, o.velocity_mps) {
        (Some(track), None, None) => {
            if o.appear_at_s.is_some() {
                return Err(invalid(
                    format!("{pointer}/appear_at_s"),
                    "a tracked obstacle appears at its first point's t_s: give no appear_at_s",
                ));
            }
            validate_track(
                track,
                o.hold_at_end.unwrap_or(false),
                &format!("{pointer}/track"),
            )?;
        }
        (Some(_), _, _) => {
            let field = if o.position_m.is_some() {
                "position_m"
            } else {
                "velocity_mps"
            };
            return Err(invalid(
                format!("{pointer}/{field}"),
                "an obstacle has either a track or position_m and velocity_mps, not both",
            ));
        }
        (None, Some(p), Some(v)) => {
            if o.hold_at_end.is_some() {
                return Err(invalid(
                    format!("{pointer}/hold_at_end"),
                    "hold_at_end is for tracked obstacles",
                ));
            }
            check_xy(p, &format!("{pointer}/position_m"))?;
            check_xy(v, &format!("{pointer}/velocity_mps"))?;
            speed_check(v.x.hypot(v.y), format!("{pointer}/velocity_mps"))?;
            check_range(
                o.appear_at_s.unwrap_or(0.0),
                &format!("{pointer}/appear_at_s"),
                0.0,
                1.0e6,
                true,
            )?;
        }
        (None, p, _) => {
            let missing = if p.is_none() {
                "position_m"
            } else {
                "velocity_mps"
            };
            return Err(invalid(
                format!("{pointer}/{missing}"),
                format!(
                    "missing field `{missing}`: an obstacle has position_m and velocity_mps, \
                     or a track"
                ),
            ));
        }
    }
    check_range(
        o.radius_m,
        &format!("{pointer}/radius_m"),
        0.0,
        1.0e3,
        false,
    )?;
    if let Some(s) = &o.sensing {
        validate_sensing(s, &format!("{pointer}/sensing"))?;
    }
    Ok(())
}
