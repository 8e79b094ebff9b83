//! Grids, cells and their summaries as clients give and get them.

use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, Limits, RequestError};
use base64::Engine as _;

use crate::grid::frame::MapFrame;
use crate::grid::ros::{RosMap, RosMapError};
use crate::grid::{Cell, Grid, GridError, OccupancyOptions};

/// Largest accepted `resolution_m`, metres.
pub const MAX_RESOLUTION_M: f64 = 1.0e6;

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

/// Exactly one of the grid forms.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridInput {
    /// Equal-length rows of MovingAI characters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<Vec<String>>,
    /// A ROS `nav_msgs/OccupancyGrid`-style grid.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub occupancy: Option<OccupancyInput>,
    /// The text of a MovingAI `.map` file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub movingai: Option<String>,
    /// A ROS `map_server` map: its YAML and its image.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub ros_map: Option<RosMapInput>,
}

/// A ROS `map_server` map as a client sends it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RosMapInput {
    /// The YAML text (`image` names the image; its bytes come here instead).
    pub yaml: String,
    /// The PGM or PNG image, base64 (standard alphabet, padded).
    pub image_base64: String,
    /// Occupancy values `>=` this are blocked (default 65).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupied_threshold: Option<i64>,
    /// Treat unknown (`-1`) cells as free (default false: blocked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown_is_free: Option<bool>,
}

/// A start or goal as a client gives it: a cell `{x, y}`, or map-frame
/// metres `{x_m, y_m}` (the ROS map frame for ROS maps, east/north from
/// the south-west corner otherwise).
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

/// The request's cell side: a ROS map's own (a different `resolution_m` is
/// refused), else the request's.
pub(crate) fn resolution(given_m: f64, frame: Option<&MapFrame>) -> Result<f64, RequestError> {
    let given = super::error::check_range(given_m, "/resolution_m", 0.0, MAX_RESOLUTION_M, false)?;
    match frame {
        Some(f) if given != 1.0 && given != f.resolution_m => Err(RequestError::new(
            ErrorKind::InvalidOption,
            "/resolution_m",
            format!(
                "the map's YAML gives its resolution ({} m); resolution_m {given} disagrees: \
                 leave it out",
                f.resolution_m
            ),
        )),
        Some(f) => Ok(f.resolution_m),
        None => Ok(given),
    }
}

/// A grid, and where it lies in its map frame.
#[derive(Debug, Clone)]
pub struct FramedGrid {
    pub grid: Grid,
    /// The map frame; `None` until the caller gives the resolution of a
    /// grid whose form does not carry one.
    pub frame: Option<MapFrame>,
}

impl EndpointInput {
    /// The cell this endpoint names on `grid`: out of bounds, a form that is
    /// neither a cell nor a point, or a point on a blocked cell is an error
    /// at `pointer` that names the point and the cell.
    pub fn resolve(
        &self,
        grid: &Grid,
        frame: &MapFrame,
        pointer: &str,
    ) -> Result<Cell, RequestError> {
        let which = &pointer[1..];
        match *self {
            Self {
                x: Some(x),
                y: Some(y),
                x_m: None,
                y_m: None,
            } => endpoint(grid, CellInput { x, y }, pointer),
            Self {
                x: None,
                y: None,
                x_m: Some(x_m),
                y_m: Some(y_m),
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
                let (col, row) = frame.cell_of(x_m, y_m);
                if !grid.contains(col, row) {
                    return Err(RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        pointer,
                        format!(
                            "{which} ({x_m} m, {y_m} m) is outside the map: it would be cell \
                             ({col}, {row}) of the {}×{} grid",
                            grid.width(),
                            grid.height()
                        ),
                    ));
                }
                let cell = Cell::new(col as u32, row as u32);
                if !grid.is_free(cell) {
                    return Err(RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        pointer,
                        format!(
                            "{which} ({x_m} m, {y_m} m) falls on cell {cell}, which is blocked"
                        ),
                    ));
                }
                Ok(cell)
            }
            _ => Err(RequestError::new(
                ErrorKind::InvalidBody,
                pointer,
                format!(
                    "{which} must be a cell {{\"x\", \"y\"}} or map-frame metres \
                     {{\"x_m\", \"y_m\"}}, not a mix"
                ),
            )),
        }
    }
}

/// ROS-style occupancy grid: row-major `data`, `-1` unknown, `0..=100` occupancy.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OccupancyInput {
    pub width: i64,
    pub height: i64,
    pub data: Vec<i64>,
    /// Values `>=` this are blocked (default 65).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupied_threshold: Option<i64>,
    /// Treat unknown (`-1`) as free (default false: blocked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown_is_free: Option<bool>,
}

/// Size and whole-map obstacle rate of the planned grid.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GridSummary {
    pub width: u32,
    pub height: u32,
    /// Blocked cells / all cells of the map.
    pub obstacle_rate: f64,
}

impl GridSummary {
    pub fn of(grid: &Grid) -> Self {
        Self {
            width: grid.width(),
            height: grid.height(),
            obstacle_rate: grid.obstacle_rate(),
        }
    }
}

impl GridInput {
    /// Builds the grid from whichever single form is present.
    pub fn build(&self, limits: &Limits) -> Result<Grid, RequestError> {
        self.build_framed(limits).map(|g| g.grid)
    }

    /// [`GridInput::build`], with the map frame when the form carries one
    /// (a ROS map's YAML).
    pub fn build_framed(&self, limits: &Limits) -> Result<FramedGrid, RequestError> {
        let grid_err = |e: GridError| {
            let kind = if matches!(e, GridError::TooLarge { .. }) {
                ErrorKind::GridTooLarge
            } else {
                ErrorKind::InvalidGrid
            };
            RequestError::new(
                kind,
                format!("/grid{}", grid_error_pointer(&e)),
                e.to_string(),
            )
        };
        let plain = |grid: Result<Grid, GridError>| {
            grid.map(|grid| FramedGrid { grid, frame: None })
                .map_err(grid_err)
        };
        match (&self.rows, &self.occupancy, &self.movingai, &self.ros_map) {
            (Some(rows), None, None, None) => plain(Grid::from_rows(rows, limits.max_cells)),
            (None, Some(o), None, None) => {
                let options = OccupancyOptions {
                    occupied_threshold: o
                        .occupied_threshold
                        .unwrap_or(crate::grid::DEFAULT_OCCUPIED_THRESHOLD),
                    unknown_is_free: o.unknown_is_free.unwrap_or(false),
                };
                plain(Grid::from_occupancy(
                    o.width,
                    o.height,
                    &o.data,
                    options,
                    limits.max_cells,
                ))
            }
            (None, None, Some(text), None) => plain(Grid::from_movingai(text, limits.max_cells)),
            (None, None, None, Some(m)) => m.build(limits),
            _ => Err(RequestError::new(
                ErrorKind::InvalidGrid,
                "/grid",
                "give exactly one of `rows`, `occupancy`, `movingai` or `ros_map`",
            )),
        }
    }
}

impl RosMapInput {
    fn build(&self, limits: &Limits) -> Result<FramedGrid, RequestError> {
        let at = |field: &str| format!("/grid/ros_map/{field}");
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(self.image_base64.trim())
            .map_err(|e| {
                RequestError::new(
                    ErrorKind::InvalidGrid,
                    at("image_base64"),
                    format!("image_base64 is not base64: {e}"),
                )
            })?;
        let map = RosMap::load(&self.yaml, &bytes, limits.max_cells).map_err(|e| {
            let (kind, field) = match e {
                RosMapError::Yaml(_) => (ErrorKind::InvalidGrid, "yaml"),
                RosMapError::Image(_) => (ErrorKind::InvalidGrid, "image_base64"),
                RosMapError::TooLarge { .. } => (ErrorKind::GridTooLarge, "image_base64"),
            };
            RequestError::new(kind, at(field), e.to_string())
        })?;
        let data: Vec<i64> = map.occupancy.iter().map(|&v| i64::from(v)).collect();
        let options = OccupancyOptions {
            occupied_threshold: self
                .occupied_threshold
                .unwrap_or(crate::grid::DEFAULT_OCCUPIED_THRESHOLD),
            unknown_is_free: self.unknown_is_free.unwrap_or(false),
        };
        let grid = Grid::from_occupancy(
            i64::from(map.width),
            i64::from(map.height),
            &data,
            options,
            limits.max_cells,
        )
        .map_err(|e| {
            let field = if matches!(e, GridError::Threshold { .. }) {
                "occupied_threshold"
            } else {
                "image_base64"
            };
            RequestError::new(ErrorKind::InvalidGrid, at(field), e.to_string())
        })?;
        Ok(FramedGrid {
            grid,
            frame: Some(map.frame()),
        })
    }
}

pub(crate) fn endpoint(grid: &Grid, input: CellInput, pointer: &str) -> Result<Cell, RequestError> {
    if !grid.contains(input.x, input.y) {
        return Err(RequestError::new(
            ErrorKind::InvalidEndpoint,
            pointer,
            format!(
                "{} ({}, {}) is outside the {}×{} grid (x in 0..{}, y in 0..{})",
                &pointer[1..],
                input.x,
                input.y,
                grid.width(),
                grid.height(),
                grid.width(),
                grid.height()
            ),
        ));
    }
    Ok(Cell::new(input.x as u32, input.y as u32))
}

/// A JSON pointer to the bad field of a grid error, relative to the
/// request's `grid` object.
pub fn grid_error_pointer(e: &GridError) -> String {
    match e {
        GridError::NoRows => "/rows".into(),
        GridError::EmptyRow { row }
        | GridError::RaggedRow { row, .. }
        | GridError::UnknownCharacter { row, .. } => {
            format!("/rows/{row}")
        }
        GridError::TooLarge { field, .. } => (*field).into(),
        GridError::NonPositiveSide { field, .. } => format!("/occupancy/{field}"),
        GridError::DataLength { .. } => "/occupancy/data".into(),
        GridError::OccupancyValue { index, .. } => format!("/occupancy/data/{index}"),
        GridError::Threshold { .. } => "/occupancy/occupied_threshold".into(),
        GridError::MovingAi { .. } => "/movingai".into(),
    }
}
