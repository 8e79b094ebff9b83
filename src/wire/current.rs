//! Current fields as clients give them, and their validation into a
//! [`CurrentField`]: exactly one of `uniform`, `grid` or `vortex`, in m/s
//! in the grid frame (`x` along the columns, `y` down the rows) or, on
//! georeferenced grids, as `east`/`north` (the oceanographers' u/v: grid
//! `x` is east and grid `y` is south, so `y = −north`; the projection's
//! grid north is within a degree of true north on the maps accepted).

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use super::error::{check_range, ErrorKind, RequestError};
use super::location::Location;
use crate::grid::current::{CurrentField, MAX_CURRENT_MPS};
use crate::grid::Grid;

/// Most samples a sampled current field may hold.
pub const MAX_CURRENT_SAMPLES: usize = 1 << 20;

/// A current as a client gives it: exactly one form.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentInput {
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub uniform: Option<VelocityInput>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub grid: Option<CurrentGridInput>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub vortex: Option<VortexInput>,
}

/// A velocity: `{x, y}` in the grid frame, or `{east, north}`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub east: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub north: Option<f64>,
}

/// A sampled field: cell-centred samples on a grid of its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentGridInput {
    pub width: i64,
    pub height: i64,
    pub resolution_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub east: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub north: Option<Vec<f64>>,
}

/// A point in metres, grid frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointInput {
    pub x: f64,
    pub y: f64,
}

/// A Rankine vortex.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VortexInput {
    pub center_m: PointInput,
    pub max_speed_mps: f64,
    pub core_radius_m: f64,
    /// Clockwise as drawn, row 0 at the top (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clockwise: Option<bool>,
}

fn bad(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

/// A component's value, finite and within the bound.
fn component(v: f64, pointer: &str) -> Result<f64, RequestError> {
    check_range(v, pointer, -MAX_CURRENT_MPS, MAX_CURRENT_MPS, true)
}

/// Whether `east`/`north` may be used here, or the error saying why not.
fn geographic(location: &Location, pointer: &str) -> Result<(), RequestError> {
    if location.georef.is_none() {
        return Err(bad(
            pointer,
            "east/north components need a georeferenced grid: give x/y (x along the columns, \
             y down the rows)",
        ));
    }
    Ok(())
}

impl VelocityInput {
    fn to_vector(self, location: &Location, at: &str) -> Result<Vector2<f64>, RequestError> {
        match self {
            Self {
                x: Some(x),
                y: Some(y),
                east: None,
                north: None,
            } => Ok(Vector2::new(
                component(x, &format!("{at}/x"))?,
                component(y, &format!("{at}/y"))?,
            )),
            Self {
                x: None,
                y: None,
                east: Some(e),
                north: Some(n),
            } => {
                geographic(location, at)?;
                Ok(Vector2::new(
                    component(e, &format!("{at}/east"))?,
                    -component(n, &format!("{at}/north"))?,
                ))
            }
            _ => Err(bad(
                at,
                "a velocity is {\"x\", \"y\"} (grid frame) or {\"east\", \"north\"}, m/s",
            )),
        }
    }
}

/// Checks a field's fastest speed against the bound.
fn within_bound(v: Vector2<f64>, pointer: String) -> Result<(), RequestError> {
    let speed = v.norm();
    if speed > MAX_CURRENT_MPS {
        return Err(bad(
            pointer,
            format!("a current of {speed:.3} m/s is faster than the {MAX_CURRENT_MPS} m/s allowed"),
        ));
    }
    Ok(())
}

/// A request's `current`: the field it gives, or still water.
pub fn field_of(
    input: &Option<CurrentInput>,
    grid: &Grid,
    resolution_m: f64,
    location: &Location,
) -> Result<CurrentField, RequestError> {
    input
        .as_ref()
        .map(|c| c.field(grid, resolution_m, location, "/current"))
        .transpose()
        .map(|f| f.unwrap_or_else(CurrentField::none))
}

impl CurrentInput {
    /// The field, checked against the grid it must cover.
    pub fn field(
        &self,
        grid: &Grid,
        resolution_m: f64,
        location: &Location,
        at: &str,
    ) -> Result<CurrentField, RequestError> {
        match (&self.uniform, &self.grid, &self.vortex) {
            (Some(u), None, None) => {
                let at = format!("{at}/uniform");
                let v = u.to_vector(location, &at)?;
                within_bound(v, at)?;
                Ok(CurrentField::Uniform(v))
            }
            (None, Some(g), None) => g.field(grid, resolution_m, location, &format!("{at}/grid")),
            (None, None, Some(v)) => {
                let at = format!("{at}/vortex");
                let x = check_range(v.center_m.x, &format!("{at}/center_m/x"), -1e9, 1e9, true)?;
                let y = check_range(v.center_m.y, &format!("{at}/center_m/y"), -1e9, 1e9, true)?;
                let max_speed_mps = check_range(
                    v.max_speed_mps,
                    &format!("{at}/max_speed_mps"),
                    0.0,
                    MAX_CURRENT_MPS,
                    true,
                )?;
                let core_radius_m = check_range(
                    v.core_radius_m,
                    &format!("{at}/core_radius_m"),
                    0.0,
                    1e9,
                    false,
                )?;
                Ok(CurrentField::Vortex {
                    center_m: Point2::new(x, y),
                    max_speed_mps,
                    core_radius_m,
                    clockwise: v.clockwise.unwrap_or(true),
                })
            }
            _ => Err(bad(at, "give exactly one of `uniform`, `grid` or `vortex`")),
        }
    }
}

impl CurrentGridInput {
    fn field(
        &self,
        grid: &Grid,
        map_resolution_m: f64,
        location: &Location,
        at: &str,
    ) -> Result<CurrentField, RequestError> {
        let side = |v: i64, name: &str| {
            if v >= 1 && v <= MAX_CURRENT_SAMPLES as i64 {
                Ok(v as usize)
            } else {
                Err(bad(
                    format!("{at}/{name}"),
                    format!("{name} must be within 1..={MAX_CURRENT_SAMPLES}, got {v}"),
                ))
            }
        };
        let (width, height) = (side(self.width, "width")?, side(self.height, "height")?);
        if width * height > MAX_CURRENT_SAMPLES {
            return Err(bad(
                at,
                format!("{width} × {height} samples, more than the limit of {MAX_CURRENT_SAMPLES}"),
            ));
        }
        let resolution_m = check_range(
            self.resolution_m,
            &format!("{at}/resolution_m"),
            0.0,
            1e6,
            false,
        )?;
        let (first, second, geographic_form) = match (&self.x, &self.y, &self.east, &self.north) {
            (Some(x), Some(y), None, None) => (("x", x), ("y", y), false),
            (None, None, Some(e), Some(n)) => {
                geographic(location, at)?;
                (("east", e), ("north", n), true)
            }
            _ => {
                return Err(bad(
                    at,
                    "a sampled current has `x` and `y` (grid frame) or `east` and `north`",
                ))
            }
        };
        let mut components = Vec::with_capacity(2);
        for (name, values) in [first, second] {
            if values.len() != width * height {
                return Err(bad(
                    format!("{at}/{name}"),
                    format!(
                        "{name} has {} values; width × height is {}",
                        values.len(),
                        width * height
                    ),
                ));
            }
            let mut checked = Vec::with_capacity(values.len());
            for (i, &v) in values.iter().enumerate() {
                checked.push(component(v, &format!("{at}/{name}/{i}"))?);
            }
            components.push(checked);
        }
        let mut y = components.pop().expect("two components");
        let x = components.pop().expect("two components");
        if geographic_form {
            y.iter_mut().for_each(|v| *v = -*v);
        }
        for (i, (a, b)) in x.iter().zip(&y).enumerate() {
            within_bound(Vector2::new(*a, *b), format!("{at}/{}/{i}", first.0))?;
        }
        // The samples' cells must cover the map.
        let (map_w, map_h) = (
            f64::from(grid.width()) * map_resolution_m,
            f64::from(grid.height()) * map_resolution_m,
        );
        let (field_w, field_h) = (width as f64 * resolution_m, height as f64 * resolution_m);
        if field_w + 1e-9 < map_w || field_h + 1e-9 < map_h {
            return Err(bad(
                at,
                format!(
                    "the field covers {field_w} m × {field_h} m from the map's first corner, \
                     but the map is {map_w} m × {map_h} m: it misses {}",
                    match (field_w + 1e-9 < map_w, field_h + 1e-9 < map_h) {
                        (true, true) => format!(
                            "the columns beyond x = {field_w} m and the rows beyond y = {field_h} m"
                        ),
                        (true, false) => format!("the columns beyond x = {field_w} m"),
                        _ => format!("the rows beyond y = {field_h} m"),
                    }
                ),
            ));
        }
        Ok(CurrentField::Sampled {
            width,
            height,
            resolution_m,
            x,
            y,
        })
    }
}
