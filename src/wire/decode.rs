//! `POST /api/v1/grid`: a grid form decoded as the planners see it, for
//! clients that draw maps (the viewer): its cells, where it lies, its
//! depths, and, for a hull, where its centre may not go.

use serde::{Deserialize, Serialize};

use super::error::{check_range, decode_json, Limits, RequestError};
use super::grid::{GeorefSummary, GridInput, PointM};

/// A decode request: a grid, and the cell side of forms that have none.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecodeRequest {
    #[serde(deserialize_with = "super::objects::one")]
    pub grid: GridInput,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
    /// The clearance a hull keeps (its radius plus margin), m: when given,
    /// the answer samples where the hull's centre may not go
    /// ([`HullBand`]; at most 32 cells).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_m: Option<f64>,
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
    /// With `clearance_m`: where the hull's centre may not go.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull_band: Option<HullBand>,
}

/// Where a hull's centre may not go: the points of free cells nearer than
/// its clearance to a blocked cell or to the map's edge (the configuration
/// space's obstacles), sampled at the centres of `samples_per_cell`² points
/// a cell. The planners' cells are those whose centre lies outside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HullBand {
    pub clearance_m: f64,
    pub samples_per_cell: u32,
    /// `height × samples_per_cell` rows of `width × samples_per_cell`
    /// samples, the northern first: `o` in the band, `@` in a blocked
    /// cell, `.` clear.
    pub rows: Vec<String>,
}

/// Most samples of a band: up to 8 a cell side, and about a million in all.
const BAND_SAMPLES: f64 = 1.0e6;

/// The band of a hull keeping `clearance_m` on `grid`, measured exactly
/// (the distance field's point distances) at every sample.
fn hull_band(
    grid: &crate::grid::Grid,
    resolution_m: f64,
    clearance_m: f64,
    budget: &crate::plan::Budget,
) -> Result<HullBand, RequestError> {
    let max_m = super::options::MAX_CLEARANCE_CELLS * resolution_m;
    let clearance_m = check_range(clearance_m, "/clearance_m", 0.0, max_m, true)?;
    let cells = f64::from(grid.width()) * f64::from(grid.height());
    let ppc = (BAND_SAMPLES / cells).sqrt().floor().clamp(1.0, 8.0) as u32;
    let field = crate::grid::field::DistanceField::new(grid, resolution_m);
    let step_m = resolution_m / f64::from(ppc);
    let mut rows = Vec::with_capacity((grid.height() * ppc) as usize);
    for py in 0..grid.height() * ppc {
        budget
            .check(0)
            .map_err(|s| RequestError::stopped_in("sampling the hull's band", s))?;
        let row = (0..grid.width() * ppc)
            .map(|px| {
                let cell = crate::grid::Cell::new(px / ppc, py / ppc);
                let p = nalgebra::Point2::new(
                    (f64::from(px) + 0.5) * step_m,
                    (f64::from(py) + 0.5) * step_m,
                );
                if !grid.is_free(cell) {
                    '@'
                } else if field.clearance_m(p) < clearance_m {
                    'o'
                } else {
                    '.'
                }
            })
            .collect();
        rows.push(row);
    }
    Ok(HullBand {
        clearance_m,
        samples_per_cell: ppc,
        rows,
    })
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
    let hull_band = request
        .clearance_m
        .map(|c| hull_band(grid, located.resolution_m, c, budget))
        .transpose()?;
    Ok(DecodedGrid {
        hull_band,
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
