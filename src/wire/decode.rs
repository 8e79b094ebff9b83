//! `POST /api/v1/grid`: a grid form decoded as the planners see it, for
//! clients that draw maps (the viewer): its cells, where it lies, and its
//! depths.

use serde::{Deserialize, Serialize};

use super::error::{decode_json, Limits, RequestError};
use super::grid::{GeorefSummary, GridInput, PointM};

/// A decode request: a grid, and the cell side of forms that have none.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecodeRequest {
    #[serde(deserialize_with = "super::objects::one")]
    pub grid: GridInput,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
}

/// Positions on a lattice of cell corners, every `step_cells` cells, for
/// interpolating a position anywhere on the map (bilinearly, to well under
/// a metre on the maps a georeference accepts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoLattice {
    pub step_cells: u32,
    /// Lattice columns and rows: corners `0, step, 2·step, …` and the far edge.
    pub columns: u32,
    pub rows: u32,
    /// Row-major from the north-west corner, degrees.
    pub lat: Vec<f64>,
    pub lon: Vec<f64>,
}

/// A decoded grid.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DecodedGrid {
    pub width: u32,
    pub height: u32,
    pub obstacle_rate: f64,
    /// The cells as rows of `.` (free) and `@` (blocked), the northern first.
    pub rows: Vec<String>,
    pub resolution_m: f64,
    /// The map-frame point of the grid's south-west corner, m.
    pub origin_m: PointM,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub georef: Option<GeorefSummary>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<GeoLattice>,
    /// A bathymetry's depth at each cell's centre (row-major, m, negative
    /// on land, null without data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<Vec<Option<f32>>>,
}

/// Most lattice points along a side.
const LATTICE_SIDE: u32 = 64;

/// Decodes a request body.
pub fn decode_json_grid(
    body: &[u8],
    limits: &Limits,
    budget: &crate::plan::Budget,
) -> Result<DecodedGrid, RequestError> {
    let request: DecodeRequest = decode_json(body)?;
    let located = request.grid.locate(limits, request.resolution_m, budget)?;
    let (grid, location) = (&located.grid, &located.location);
    let lattice = location.georef.as_ref().map(|georef| {
        let step = grid
            .width()
            .max(grid.height())
            .div_ceil(LATTICE_SIDE)
            .max(1);
        let stops = |n: u32| -> Vec<u32> {
            let mut v: Vec<u32> = (0..n).step_by(step as usize).collect();
            v.push(n);
            v
        };
        let (xs, ys) = (stops(grid.width()), stops(grid.height()));
        let f = &location.frame;
        let (mut lat, mut lon) = (Vec::new(), Vec::new());
        for &y in &ys {
            for &x in &xs {
                let p = georef.to_geo(
                    f.origin_x_m + f64::from(x) * f.resolution_m,
                    f.origin_y_m + f64::from(grid.height() - y) * f.resolution_m,
                );
                lat.push(p.lat_deg);
                lon.push(p.lon_deg);
            }
        }
        GeoLattice {
            step_cells: step,
            columns: xs.len() as u32,
            rows: ys.len() as u32,
            lat,
            lon,
        }
    });
    let rows = grid.to_rows();
    Ok(DecodedGrid {
        width: grid.width(),
        height: grid.height(),
        obstacle_rate: grid.obstacle_rate(),
        rows,
        resolution_m: located.resolution_m,
        origin_m: PointM {
            x_m: location.frame.origin_x_m,
            y_m: location.frame.origin_y_m,
        },
        georef: location.georef_summary(),
        lattice,
        depth_m: located
            .depth_m
            .as_ref()
            .map(|d| d.iter().map(|&v| v.is_finite().then_some(v)).collect()),
    })
}
