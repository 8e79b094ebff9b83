//! Grids, cells and their summaries as clients give and get them.

use serde::{Deserialize, Serialize};

pub(crate) use super::endpoint::endpoint;
pub use super::endpoint::{
    CellInput, EndpointInput, EndpointSummary, Resolved, MAX_TOLERANCE_CELLS,
};
use super::error::{ErrorKind, Limits, RequestError};
pub use super::location::{GeoPoint, GeorefSummary, LocatedGrid, Location, PointM, PROJECTION};
use base64::Engine as _;

use crate::grid::bathymetry::{self, BathymetryError};
use crate::grid::esri::{EsriError, EsriGrid};
use crate::grid::frame::MapFrame;
use crate::grid::geo::{Georef, GeorefError, LatLon};
use crate::grid::ros::{RosMap, RosMapError};
use crate::grid::{Grid, GridError, OccupancyOptions};
use crate::plan::Budget;

/// Largest accepted `resolution_m`, metres.
pub const MAX_RESOLUTION_M: f64 = 1.0e6;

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
    /// A geographic elevation raster, resampled onto a metric grid.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub bathymetry: Option<BathymetryInput>,
    /// Where a `rows`, `occupancy`, `movingai` or `ros_map` grid lies on
    /// the Earth (a bathymetry carries its own).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub georef: Option<GeorefInput>,
}

/// A geographic elevation raster as a client sends it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BathymetryInput {
    /// The text of an Esri ASCII grid in degrees, elevation in metres
    /// (negative below sea level).
    pub esri_ascii: String,
    /// Cells shallower than this (at their centre or a corner) are blocked, m.
    pub min_depth_m: f64,
    /// Side of the metric grid's cells, m (default: the raster's own at its centre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
}

/// A georeference given with a grid: the position of its south-west corner.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeorefInput {
    #[serde(deserialize_with = "super::objects::one")]
    pub origin: GeoPoint,
    /// Cell side, m (a ROS map's must equal its YAML's).
    pub resolution_m: f64,
    /// The projection's central meridian (default: through about the
    /// map's centre); a decoded bathymetry's, to plan on its cells again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub central_meridian_deg: Option<f64>,
}

/// A ROS `map_server` map as a client sends it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RosMapInput {
    /// The YAML text (`image` names the image; its bytes come here instead).
    pub yaml: String,
    /// The PGM or PNG image, base64 (standard alphabet, padded).
    pub image_base64: String,
    /// The image's bytes themselves, for a map read from files (then
    /// `image_base64` is not read); never on the wire.
    #[serde(skip)]
    pub image: Option<Vec<u8>>,
    /// Occupancy values `>=` this are blocked (default 65).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupied_threshold: Option<i64>,
    /// Treat unknown (`-1`) cells as free (default false: blocked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown_is_free: Option<bool>,
}

/// The request's cell side: the map's own when its form carries one (a
/// different `resolution_m` is refused), else the request's (default 1 m).
pub(crate) fn resolution(
    given_m: Option<f64>,
    frame: Option<&MapFrame>,
) -> Result<f64, RequestError> {
    let given = given_m
        .map(|g| super::error::check_range(g, "/resolution_m", 0.0, MAX_RESOLUTION_M, false))
        .transpose()?;
    match (given, frame) {
        (Some(given), Some(f)) if given != f.resolution_m => Err(RequestError::new(
            ErrorKind::InvalidOption,
            "/resolution_m",
            format!(
                "the map gives its own resolution ({} m); resolution_m {given} disagrees: \
                 leave it out",
                f.resolution_m
            ),
        )),
        (_, Some(f)) => Ok(f.resolution_m),
        (given, None) => Ok(given.unwrap_or(1.0)),
    }
}

/// A grid as its form gives it, before the request's resolution.
#[derive(Debug, Clone)]
pub struct FramedGrid {
    pub grid: Grid,
    /// The map frame; `None` when the form does not carry one and the
    /// request's `resolution_m` decides it.
    pub frame: Option<MapFrame>,
    pub georef: Option<Georef>,
    /// Depth at each cell's centre (bathymetry only), m.
    pub depth_m: Option<Vec<f32>>,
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
    /// Where the grid lies on the Earth, when it is georeferenced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub georef: Option<GeorefSummary>,
}

impl GridSummary {
    pub fn of(grid: &Grid) -> Self {
        Self {
            width: grid.width(),
            height: grid.height(),
            obstacle_rate: grid.obstacle_rate(),
            georef: None,
        }
    }

    /// The summary of a located grid, with its georeference.
    pub fn located(grid: &Grid, location: &Location) -> Self {
        Self {
            georef: location.georef_summary(),
            ..Self::of(grid)
        }
    }
}

impl GridInput {
    /// Builds the grid from whichever single form is present.
    pub fn build(&self, limits: &Limits) -> Result<Grid, RequestError> {
        self.build_framed(limits, &Budget::unlimited())
            .map(|g| g.grid)
    }

    /// [`GridInput::build`], with the map frame when the form carries one
    /// (a ROS map's YAML), within the request's budget.
    pub fn build_framed(
        &self,
        limits: &Limits,
        budget: &Budget,
    ) -> Result<FramedGrid, RequestError> {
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
            grid.map(|grid| FramedGrid {
                grid,
                frame: None,
                georef: None,
                depth_m: None,
            })
            .map_err(grid_err)
        };
        let built = match (
            &self.rows,
            &self.occupancy,
            &self.movingai,
            &self.ros_map,
            &self.bathymetry,
        ) {
            (Some(rows), None, None, None, None) => plain(Grid::from_rows(rows, limits.max_cells)),
            (None, Some(o), None, None, None) => {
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
            (None, None, Some(text), None, None) => {
                plain(Grid::from_movingai(text, limits.max_cells))
            }
            (None, None, None, Some(m), None) => m.build(limits, budget),
            (None, None, None, None, Some(b)) => {
                if self.georef.is_some() {
                    return Err(RequestError::new(
                        ErrorKind::InvalidGrid,
                        "/grid/georef",
                        "a bathymetry carries its own georeference: leave `georef` out",
                    ));
                }
                return b.build(limits, budget);
            }
            _ => Err(RequestError::new(
                ErrorKind::InvalidGrid,
                "/grid",
                "give exactly one of `rows`, `occupancy`, `movingai`, `ros_map` or `bathymetry`",
            )),
        }?;
        budget
            .check(0)
            .map_err(|s| RequestError::stopped_in(DECODING, s))?;
        match &self.georef {
            None => Ok(built),
            Some(g) => g.apply(built),
        }
    }

    /// Builds the grid and locates it: its map frame at the request's
    /// `resolution_m` (or the map's own), and its georeference.
    pub fn locate(
        &self,
        limits: &Limits,
        resolution_m: Option<f64>,
        budget: &Budget,
    ) -> Result<LocatedGrid, RequestError> {
        let built = self.build_framed(limits, budget)?;
        let resolution_m = resolution(resolution_m, built.frame.as_ref())?;
        let frame = built
            .frame
            .unwrap_or_else(|| MapFrame::south_west(resolution_m, built.grid.height()));
        Ok(LocatedGrid {
            grid: built.grid,
            location: Location {
                frame,
                georef: built.georef,
            },
            resolution_m,
            depth_m: built.depth_m,
        })
    }
}

impl GeorefInput {
    /// Puts a grid on the Earth: its south-west corner at `origin`.
    fn apply(&self, built: FramedGrid) -> Result<FramedGrid, RequestError> {
        let at = |field: &str| format!("/grid/georef/{field}");
        let r = super::error::check_range(
            self.resolution_m,
            &at("resolution_m"),
            0.0,
            MAX_RESOLUTION_M,
            false,
        )?;
        let frame = match built.frame {
            Some(f) if f.resolution_m != r => {
                return Err(RequestError::new(
                    ErrorKind::InvalidGrid,
                    at("resolution_m"),
                    format!(
                        "the map's YAML gives its resolution ({} m); the georef's {r} m \
                         disagrees",
                        f.resolution_m
                    ),
                ))
            }
            Some(f) => f,
            None => MapFrame::south_west(r, built.grid.height()),
        };
        let origin = LatLon::from(self.origin);
        let meridian = self
            .central_meridian_deg
            .map(|m| super::error::check_range(m, &at("central_meridian_deg"), -180.0, 180.0, true))
            .transpose()?;
        let georef = Georef::from_south_west(
            origin,
            (frame.origin_x_m, frame.origin_y_m),
            f64::from(built.grid.width()) * r,
            f64::from(built.grid.height()) * r,
            meridian,
        )
        .map_err(|e| {
            let field = match e {
                GeorefError::Latitude { .. } => "origin/lat",
                GeorefError::Longitude { .. } => "origin/lon",
                GeorefError::TooWide { .. } | GeorefError::Reaches { .. } => "resolution_m",
            };
            RequestError::new(ErrorKind::InvalidGrid, at(field), e.to_string())
        })?;
        Ok(FramedGrid {
            frame: Some(frame),
            georef: Some(georef),
            ..built
        })
    }
}

/// The stage the budget names when it runs out while a grid is read.
const DECODING: &str = "decoding the grid";

impl BathymetryInput {
    fn build(&self, limits: &Limits, budget: &Budget) -> Result<FramedGrid, RequestError> {
        let at = |field: &str| format!("/grid/bathymetry/{field}");
        let min_depth_m =
            super::error::check_range(self.min_depth_m, &at("min_depth_m"), 0.0, 12_000.0, true)?;
        let resolution_m = self
            .resolution_m
            .map(|r| {
                super::error::check_range(r, &at("resolution_m"), 0.0, MAX_RESOLUTION_M, false)
            })
            .transpose()?;
        let raster = EsriGrid::parse(&self.esri_ascii, limits.max_cells).map_err(|e| {
            let kind = if matches!(e, EsriError::TooLarge { .. }) {
                ErrorKind::GridTooLarge
            } else {
                ErrorKind::InvalidGrid
            };
            RequestError::new(kind, at("esri_ascii"), e.to_string())
        })?;
        budget
            .check(0)
            .map_err(|s| RequestError::stopped_in(DECODING, s))?;
        let b = bathymetry::resample(&raster, min_depth_m, resolution_m, limits.max_cells, budget)
            .map_err(|e| {
                let (kind, field) = match e {
                    BathymetryError::Stopped(s) => {
                        return RequestError::stopped_in("resampling the bathymetry", s)
                    }
                    BathymetryError::TooLarge { .. } => (ErrorKind::GridTooLarge, "resolution_m"),
                    _ => (ErrorKind::InvalidGrid, "esri_ascii"),
                };
                RequestError::new(kind, at(field), e.to_string())
            })?;
        Ok(FramedGrid {
            grid: b.grid,
            frame: Some(b.frame),
            georef: Some(b.georef),
            depth_m: Some(b.depth_m),
        })
    }
}

impl RosMapInput {
    fn build(&self, limits: &Limits, budget: &Budget) -> Result<FramedGrid, RequestError> {
        let at = |field: &str| format!("/grid/ros_map/{field}");
        let decoded;
        let bytes = match &self.image {
            Some(bytes) => bytes,
            None => {
                decoded = base64::engine::general_purpose::STANDARD
                    .decode(self.image_base64.trim())
                    .map_err(|e| {
                        RequestError::new(
                            ErrorKind::InvalidGrid,
                            at("image_base64"),
                            format!("image_base64 is not base64: {e}"),
                        )
                    })?;
                &decoded
            }
        };
        budget
            .check(0)
            .map_err(|s| RequestError::stopped_in(DECODING, s))?;
        let map = RosMap::load(&self.yaml, bytes, limits.max_cells).map_err(|e| {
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
            georef: None,
            depth_m: None,
        })
    }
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
