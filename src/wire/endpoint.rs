//! Starts and goals: the three ways a client names one (a cell, map-frame
//! metres, a position), their resolution to a free cell, and how a
//! response reports them.

use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, RequestError};
use super::location::Location;
use crate::grid::frame::MapFrame;
use crate::grid::geo::{self, GeorefError, LatLon};
use crate::grid::{Cell, Grid};

/// A cell as given by a client: signed, so that `-1` is "out of bounds", not a parse error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellInput {
    pub x: i64,
    pub y: i64,
}

impl From<Cell> for CellInput {
    fn from(c: Cell) -> Self {
        Self {
            x: i64::from(c.x),
            y: i64::from(c.y),
        }
    }
}

/// A start or goal as a client gives it: a cell `{x, y}`, map-frame
/// metres `{x_m, y_m}` (the ROS map frame for ROS maps, east/north from
/// the south-west corner otherwise), or `{lat, lon}` on georeferenced grids.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndpointInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
}

impl From<CellInput> for EndpointInput {
    fn from(c: CellInput) -> Self {
        Self {
            x: Some(c.x),
            y: Some(c.y),
            ..Self::default()
        }
    }
}

impl From<Cell> for EndpointInput {
    fn from(c: Cell) -> Self {
        CellInput::from(c).into()
    }
}

/// Largest `endpoint_tolerance_m`, in cells: it bounds the search for a
/// free cell near a blocked endpoint.
pub const MAX_TOLERANCE_CELLS: f64 = 64.0;

/// An endpoint resolved to a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub cell: Cell,
    /// How far the endpoint was moved to reach a free cell's centre (0 when
    /// it was on a free cell), m.
    pub moved_m: f64,
}

/// A start or goal as the planner used it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EndpointSummary {
    pub x: u32,
    pub y: u32,
    /// The cell's centre in map-frame metres.
    pub x_m: f64,
    pub y_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
    /// Distance from the point as given to this cell's centre when the
    /// point was on a blocked cell and `endpoint_tolerance_m` moved it, m.
    pub moved_m: f64,
}

impl EndpointSummary {
    pub fn of(r: Resolved, location: &Location) -> Self {
        let p = location.point_m(r.cell);
        let geo = location.geo_of(p);
        Self {
            x: r.cell.x,
            y: r.cell.y,
            x_m: p.x_m,
            y_m: p.y_m,
            lat: geo.map(|g| g.lat),
            lon: geo.map(|g| g.lon),
            moved_m: r.moved_m,
        }
    }
}

impl EndpointInput {
    /// The cell this endpoint names on `grid`. A point on a blocked cell
    /// moves to the nearest free cell centre within `tolerance_m`; out of
    /// bounds, a form that is none of the three, or a blocked point with
    /// no free cell near enough is an error at `pointer` that names the
    /// point and the cell.
    pub fn resolve(
        &self,
        grid: &Grid,
        location: &Location,
        pointer: &str,
        tolerance_m: f64,
    ) -> Result<Resolved, RequestError> {
        let which = &pointer[1..];
        let frame = &location.frame;
        let (x_m, y_m, named) = match *self {
            Self {
                x: Some(x),
                y: Some(y),
                x_m: None,
                y_m: None,
                lat: None,
                lon: None,
            } => {
                let cell = endpoint(grid, CellInput { x, y }, pointer)?;
                let (x_m, y_m) = frame.point_of(cell.x, cell.y);
                (x_m, y_m, format!("{cell}"))
            }
            Self {
                x: None,
                y: None,
                x_m: Some(x_m),
                y_m: Some(y_m),
                lat: None,
                lon: None,
            } => {
                for (name, v) in [("x_m", x_m), ("y_m", y_m)] {
                    super::error::check_range(
                        v,
                        &format!("{pointer}/{name}"),
                        -1.0e9,
                        1.0e9,
                        true,
                    )?;
                }
                (x_m, y_m, format!("({x_m} m, {y_m} m)"))
            }
            Self {
                x: None,
                y: None,
                x_m: None,
                y_m: None,
                lat: Some(lat),
                lon: Some(lon),
            } => {
                let Some(georef) = &location.georef else {
                    return Err(RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        pointer,
                        format!(
                            "{which} is given in lat/lon, but the grid has no georeference: \
                             give the grid a `georef`, or the {which} as a cell or in metres"
                        ),
                    ));
                };
                let p = LatLon::new(lat, lon);
                geo::check_position(p).map_err(|e| {
                    let field = if matches!(e, GeorefError::Longitude { .. }) {
                        "lon"
                    } else {
                        "lat"
                    };
                    RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        format!("{pointer}/{field}"),
                        e.to_string(),
                    )
                })?;
                let (x_m, y_m) = georef.to_map(p);
                (x_m, y_m, format!("{p}"))
            }
            _ => {
                return Err(RequestError::new(
                    ErrorKind::InvalidBody,
                    pointer,
                    format!(
                        "{which} must be a cell {{\"x\", \"y\"}}, map-frame metres \
                         {{\"x_m\", \"y_m\"}} or a position {{\"lat\", \"lon\"}}, not a mix"
                    ),
                ))
            }
        };
        let Some((col, row)) = frame
            .checked_cell_of(x_m, y_m)
            .filter(|&(col, row)| grid.contains(col, row))
        else {
            return Err(outside_frame(grid, frame, pointer, &named, (x_m, y_m)));
        };
        let cell = Cell::new(col as u32, row as u32);
        if grid.is_free(cell) {
            return Ok(Resolved { cell, moved_m: 0.0 });
        }
        nearest_free(grid, frame, (x_m, y_m), tolerance_m).ok_or_else(|| {
            let on = if named == format!("{cell}") {
                String::new()
            } else {
                format!(" falls on cell {cell}, which")
            };
            RequestError::new(
                ErrorKind::InvalidEndpoint,
                pointer,
                if tolerance_m > 0.0 {
                    format!(
                        "{which} {named}{on} is blocked, and no free cell's centre is within \
                         endpoint_tolerance_m ({tolerance_m} m)"
                    )
                } else if on.is_empty() {
                    format!("{which} {named} is on a blocked cell")
                } else {
                    format!("{which} {named}{on} is blocked")
                },
            )
        })
    }
}

/// The free cell whose centre is nearest `(x_m, y_m)`, within `radius_m`.
fn nearest_free(
    grid: &Grid,
    frame: &MapFrame,
    (x_m, y_m): (f64, f64),
    radius_m: f64,
) -> Option<Resolved> {
    if radius_m.is_nan() || radius_m <= 0.0 {
        return None;
    }
    let reach = (radius_m / frame.resolution_m).ceil() as i64 + 1;
    let (col, row) = frame.cell_of(x_m, y_m);
    let mut best: Option<Resolved> = None;
    for y in (row - reach).max(0)..=(row + reach).min(i64::from(grid.height()) - 1) {
        for x in (col - reach).max(0)..=(col + reach).min(i64::from(grid.width()) - 1) {
            let cell = Cell::new(x as u32, y as u32);
            if !grid.is_free(cell) {
                continue;
            }
            let (cx, cy) = frame.point_of(cell.x, cell.y);
            let d = (cx - x_m).hypot(cy - y_m);
            if d <= radius_m && best.is_none_or(|b| d < b.moved_m) {
                best = Some(Resolved { cell, moved_m: d });
            }
        }
    }
    best
}

/// The error for a cell off the grid; `named` is the endpoint as given.
fn outside(grid: &Grid, pointer: &str, named: &str) -> RequestError {
    RequestError::new(
        ErrorKind::InvalidEndpoint,
        pointer,
        format!(
            "{} {named} is outside the {}×{} grid (x in 0..{}, y in 0..{})",
            &pointer[1..],
            grid.width(),
            grid.height(),
            grid.width(),
            grid.height(),
        ),
    )
}

/// The error for a point off the map, named in the map frame's metres.
fn outside_frame(
    grid: &Grid,
    frame: &MapFrame,
    pointer: &str,
    named: &str,
    (x_m, y_m): (f64, f64),
) -> RequestError {
    let which = &pointer[1..];
    let (x0, x1, y0, y1) = frame.extent_m(grid.width());
    let detail = if x_m.is_finite() && y_m.is_finite() {
        format!(
            "{which} {named} is outside the map: it lies at ({x_m:.3} m, {y_m:.3} m) in the map \
             frame, and the {}×{} grid covers x_m {x0:.3}…{x1:.3} and y_m {y0:.3}…{y1:.3}",
            grid.width(),
            grid.height()
        )
    } else {
        format!(
            "{which} {named} is too far from the map to place in its frame (the {}×{} grid \
             covers x_m {x0:.3}…{x1:.3} and y_m {y0:.3}…{y1:.3})",
            grid.width(),
            grid.height()
        )
    };
    RequestError::new(ErrorKind::InvalidEndpoint, pointer, detail)
}

pub(crate) fn endpoint(grid: &Grid, input: CellInput, pointer: &str) -> Result<Cell, RequestError> {
    if !grid.contains(input.x, input.y) {
        let named = format!("({}, {})", input.x, input.y);
        return Err(outside(grid, pointer, &named));
    }
    Ok(Cell::new(input.x as u32, input.y as u32))
}
