//! Where a request's grid lies: its map frame, and on the Earth when it
//! is georeferenced; points and positions as responses give them.

use serde::{Deserialize, Serialize};

use crate::grid::frame::MapFrame;
use crate::grid::geo::{Georef, LatLon};
use crate::grid::{Cell, Grid};

/// A WGS-84 position, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPoint {
    pub lat: f64,
    pub lon: f64,
}

impl From<LatLon> for GeoPoint {
    fn from(p: LatLon) -> Self {
        Self {
            lat: p.lat_deg,
            lon: p.lon_deg,
        }
    }
}

impl From<GeoPoint> for LatLon {
    fn from(p: GeoPoint) -> Self {
        LatLon::new(p.lat, p.lon)
    }
}

/// Where a request's grid lies: its map frame, and on the Earth when it is
/// georeferenced.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    pub frame: MapFrame,
    pub georef: Option<Georef>,
}

/// A grid with its location, ready for planning.
#[derive(Debug, Clone)]
pub struct LocatedGrid {
    pub grid: Grid,
    pub location: Location,
    pub resolution_m: f64,
    /// Depth at each cell's centre (bathymetry only), m.
    pub depth_m: Option<Vec<f32>>,
}

impl Location {
    /// The map-frame point of a cell's centre.
    pub fn point_m(&self, cell: Cell) -> PointM {
        let (x_m, y_m) = self.frame.point_of(cell.x, cell.y);
        PointM { x_m, y_m }
    }

    /// The position of a map-frame point, on georeferenced grids.
    pub fn geo_of(&self, p: PointM) -> Option<GeoPoint> {
        self.georef.as_ref().map(|g| g.to_geo(p.x_m, p.y_m).into())
    }

    /// The map-frame point of a simulation position (metres along the
    /// columns and down the rows from the grid's first corner).
    pub fn point_of_sim(&self, x_m: f64, y_m: f64) -> PointM {
        let f = &self.frame;
        PointM {
            x_m: f.origin_x_m + x_m,
            y_m: f.origin_y_m + f64::from(f.height) * f.resolution_m - y_m,
        }
    }

    /// The simulation position (metres along the columns and down the
    /// rows from the grid's first corner) of a map-frame point.
    pub fn sim_of(&self, p: PointM) -> (f64, f64) {
        let f = &self.frame;
        (
            p.x_m - f.origin_x_m,
            f.origin_y_m + f64::from(f.height) * f.resolution_m - p.y_m,
        )
    }

    /// The georeference as a response reports it.
    pub fn georef_summary(&self) -> Option<GeorefSummary> {
        self.georef.as_ref().map(|g| {
            let origin_m = PointM {
                x_m: self.frame.origin_x_m,
                y_m: self.frame.origin_y_m,
            };
            GeorefSummary {
                projection: PROJECTION.into(),
                central_meridian_deg: g.central_meridian_deg,
                latitude_of_origin_deg: g.latitude_of_origin_deg,
                origin: g.to_geo(origin_m.x_m, origin_m.y_m).into(),
                origin_m,
                resolution_m: self.frame.resolution_m,
            }
        })
    }
}

/// The projection every georeferenced grid uses.
pub const PROJECTION: &str = "transverse_mercator";

/// A grid's georeference as a response reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeorefSummary {
    /// Always `transverse_mercator`: WGS-84, scale 1 on the central meridian.
    pub projection: String,
    pub central_meridian_deg: f64,
    pub latitude_of_origin_deg: f64,
    /// The position of the grid's south-west corner.
    pub origin: GeoPoint,
    /// The map-frame point of that corner, m.
    pub origin_m: PointM,
    pub resolution_m: f64,
}

/// A point in map-frame metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointM {
    pub x_m: f64,
    pub y_m: f64,
}
