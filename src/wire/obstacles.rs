//! Moving obstacles and static cells as clients give them, and their checks.

use serde::{Deserialize, Serialize};

use super::error::{check_range, ErrorKind, RequestError};
use super::grid::CellInput;
use crate::sim::obstacles::{MovingObstacle, Xy};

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

/// A moving obstacle as a client gives it: a circle moving at constant
/// velocity from `position_m`, its position at `appear_at_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleInput {
    pub id: String,
    #[serde(deserialize_with = "super::objects::one")]
    pub position_m: Xy,
    #[serde(deserialize_with = "super::objects::one")]
    pub velocity_mps: Xy,
    pub radius_m: f64,
    #[serde(default)]
    pub appear_at_s: f64,
}

impl From<MovingObstacle> for ObstacleInput {
    fn from(o: MovingObstacle) -> Self {
        let MovingObstacle {
            id,
            position_m,
            velocity_mps,
            radius_m,
            appear_at_s,
        } = o;
        Self {
            id,
            position_m,
            velocity_mps,
            radius_m,
            appear_at_s,
        }
    }
}

impl From<ObstacleInput> for MovingObstacle {
    fn from(o: ObstacleInput) -> Self {
        let ObstacleInput {
            id,
            position_m,
            velocity_mps,
            radius_m,
            appear_at_s,
        } = o;
        Self {
            id,
            position_m,
            velocity_mps,
            radius_m,
            appear_at_s,
        }
    }
}

fn invalid(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

/// Checks one moving obstacle (at index `i` of `/obstacles`, or `pointer` itself).
pub fn validate_obstacle(o: &ObstacleInput, pointer: &str) -> Result<(), RequestError> {
    if o.id.is_empty() || o.id.len() > MAX_ID_BYTES {
        return Err(invalid(
            format!("{pointer}/id"),
            format!("id must be 1 to {MAX_ID_BYTES} bytes long"),
        ));
    }
    for (field, v) in [
        ("position_m/x", o.position_m.x),
        ("position_m/y", o.position_m.y),
        ("velocity_mps/x", o.velocity_mps.x),
        ("velocity_mps/y", o.velocity_mps.y),
    ] {
        check_range(v, &format!("{pointer}/{field}"), -1.0e6, 1.0e6, true)?;
    }
    let speed_mps = o.velocity_mps.x.hypot(o.velocity_mps.y);
    if speed_mps > MAX_OBSTACLE_SPEED_MPS {
        return Err(invalid(
            format!("{pointer}/velocity_mps"),
            format!(
                "the obstacle moves at {speed_mps:.2} m/s, faster than the limit of \
                 {MAX_OBSTACLE_SPEED_MPS} m/s"
            ),
        ));
    }
    check_range(
        o.radius_m,
        &format!("{pointer}/radius_m"),
        0.0,
        1.0e3,
        false,
    )?;
    check_range(
        o.appear_at_s,
        &format!("{pointer}/appear_at_s"),
        0.0,
        1.0e6,
        true,
    )?;
    Ok(())
}
