//! Grids, cells and their summaries as clients give and get them.

use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, Limits, RequestError};
use crate::grid::{Cell, Grid, GridError, OccupancyOptions};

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

/// Exactly one of the three grid forms.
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
        match (&self.rows, &self.occupancy, &self.movingai) {
            (Some(rows), None, None) => Grid::from_rows(rows, limits.max_cells).map_err(grid_err),
            (None, Some(o), None) => {
                let options = OccupancyOptions {
                    occupied_threshold: o
                        .occupied_threshold
                        .unwrap_or(crate::grid::DEFAULT_OCCUPIED_THRESHOLD),
                    unknown_is_free: o.unknown_is_free.unwrap_or(false),
                };
                Grid::from_occupancy(o.width, o.height, &o.data, options, limits.max_cells)
                    .map_err(grid_err)
            }
            (None, None, Some(text)) => {
                Grid::from_movingai(text, limits.max_cells).map_err(grid_err)
            }
            _ => Err(RequestError::new(
                ErrorKind::InvalidGrid,
                "/grid",
                "give exactly one of `rows`, `occupancy` or `movingai`",
            )),
        }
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
