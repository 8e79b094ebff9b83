//! Bathymetry: a geographic elevation raster (degrees, metres of elevation,
//! negative below sea level) resampled onto a north-up metric grid.
//!
//! The metric grid is the transverse Mercator projection on the raster's
//! central meridian (see [`super::geo`]); it covers the projected raster's
//! bounding box, in cells of `resolution_m`. The elevation at any point is
//! interpolated bilinearly between the four raster values around it. A cell
//! is navigable when the water at its centre, at its four corners, and at
//! every raster value inside it is at least `min_depth_m` deep; land,
//! NODATA and points outside the raster are blocked. (The interpolated
//! surface is bilinear between raster values, so with the raster values
//! inside a cell counted, its shallowest point lies on the cell's outline:
//! at a corner, or within a fraction of a metre of one.)

use super::esri::EsriGrid;
use super::frame::MapFrame;
use super::geo::{self, Georef, GeorefError, LatLon};
use super::Grid;
use crate::budget::{Budget, Stopped};

/// Edge samples per side when projecting the raster's outline.
const OUTLINE_SAMPLES: usize = 64;

/// Why a raster cannot be resampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BathymetryError {
    #[error(
        "the raster is not in degrees: its cell centres span x {x_min}…{x_max} and y \
         {y_min}…{y_max}, beyond longitudes −360…360 and latitudes −90…90"
    )]
    NotGeographic {
        x_min: f64,
        x_max: f64,
        y_min: f64,
        y_max: f64,
    },
    #[error("the raster needs at least 2 × 2 cells to interpolate, it has {ncols} × {nrows}")]
    TooSmall { ncols: usize, nrows: usize },
    #[error(transparent)]
    Georef(#[from] GeorefError),
    #[error(
        "at {resolution_m} m the metric grid would have {width} × {height} = {cells} cells, \
         more than the limit of {max_cells}: use larger cells"
    )]
    TooLarge {
        resolution_m: f64,
        width: u64,
        height: u64,
        cells: u64,
        max_cells: u64,
    },
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// A raster resampled onto a metric grid.
#[derive(Debug, Clone)]
pub struct Bathymetry {
    /// Navigable (free) and blocked cells; row 0 is the northern edge.
    pub grid: Grid,
    pub frame: MapFrame,
    pub georef: Georef,
    /// Depth at each cell's centre, m, positive down (negative on land);
    /// row-major like the grid, NaN where there is no data.
    pub depth_m: Vec<f32>,
}

/// The raster's own cell size at its centre, m: the shorter of its
/// east–west and north–south sides there.
pub fn native_resolution_m(raster: &EsriGrid) -> f64 {
    let centre = centre_of(raster);
    let step = raster.cellsize;
    let east = geo::geodesic_m(
        LatLon::new(centre.lat_deg, centre.lon_deg - step / 2.0),
        LatLon::new(centre.lat_deg, centre.lon_deg + step / 2.0),
    );
    let north = geo::geodesic_m(
        LatLon::new(centre.lat_deg - step / 2.0, centre.lon_deg),
        LatLon::new(centre.lat_deg + step / 2.0, centre.lon_deg),
    );
    east.min(north).round().max(1.0)
}

fn centre_of(raster: &EsriGrid) -> LatLon {
    let (x0, x1) = raster.x_range();
    let (y0, y1) = raster.y_range();
    LatLon::new((y0 + y1) / 2.0, geo::wrap_lon((x0 + x1) / 2.0))
}

/// Resamples `raster` at `resolution_m` (default: its own, see
/// [`native_resolution_m`]); cells shallower than `min_depth_m` are blocked.
/// Every row of corners, raster values and cells checks `budget` (a row
/// of a 2048-wide grid projects about 4000 points: a few milliseconds).
pub fn resample(
    raster: &EsriGrid,
    min_depth_m: f64,
    resolution_m: Option<f64>,
    max_cells: u64,
    budget: &Budget,
) -> Result<Bathymetry, BathymetryError> {
    let (x_min, x_max) = raster.x_range();
    let (y_min, y_max) = raster.y_range();
    if !(x_min >= -360.0 && x_max <= 360.0 && y_min >= -90.0 && y_max <= 90.0) {
        return Err(BathymetryError::NotGeographic {
            x_min,
            x_max,
            y_min,
            y_max,
        });
    }
    if raster.ncols < 2 || raster.nrows < 2 {
        return Err(BathymetryError::TooSmall {
            ncols: raster.ncols,
            nrows: raster.nrows,
        });
    }
    for lat_deg in [y_min, y_max] {
        if lat_deg.abs() > geo::MAX_LATITUDE_DEG {
            return Err(GeorefError::Reaches { lat_deg }.into());
        }
    }
    if x_max - x_min > 60.0 {
        return Err(GeorefError::TooWide {
            span_m: geo::geodesic_m(
                LatLon::new(0.0, 0.0),
                LatLon::new(0.0, (x_max - x_min).min(179.0)),
            ),
            axis: "east to west",
        }
        .into());
    }
    let centre = centre_of(raster);
    let projected = Georef::centred(centre);
    // The projected outline's bounding box.
    let (mut lo_x, mut hi_x, mut lo_y, mut hi_y) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for k in 0..=OUTLINE_SAMPLES {
        let t = k as f64 / OUTLINE_SAMPLES as f64;
        let lon = x_min + (x_max - x_min) * t;
        let lat = y_min + (y_max - y_min) * t;
        for p in [
            LatLon::new(y_min, lon),
            LatLon::new(y_max, lon),
            LatLon::new(lat, x_min),
            LatLon::new(lat, x_max),
        ] {
            let (x, y) = projected.to_map(LatLon::new(p.lat_deg, geo::wrap_lon(p.lon_deg)));
            lo_x = lo_x.min(x);
            hi_x = hi_x.max(x);
            lo_y = lo_y.min(y);
            hi_y = hi_y.max(y);
        }
    }
    for (span_m, axis) in [
        (hi_x - lo_x, "east to west"),
        (hi_y - lo_y, "north to south"),
    ] {
        if span_m.is_nan() || span_m > geo::MAX_SPAN_M {
            return Err(GeorefError::TooWide { span_m, axis }.into());
        }
    }
    let resolution_m = resolution_m.unwrap_or_else(|| native_resolution_m(raster));
    let width = ((hi_x - lo_x) / resolution_m).ceil().max(1.0) as u64;
    let height = ((hi_y - lo_y) / resolution_m).ceil().max(1.0) as u64;
    let cells = width.saturating_mul(height);
    if cells > max_cells || width > u64::from(u32::MAX) || height > u64::from(u32::MAX) {
        return Err(BathymetryError::TooLarge {
            resolution_m,
            width,
            height,
            cells,
            max_cells,
        });
    }
    let (width, height) = (width as usize, height as usize);
    let georef = projected.with_origin_at((lo_x, lo_y));
    let frame = MapFrame::south_west(resolution_m, height as u32);
    let centre_lon_x = (x_min + x_max) / 2.0;
    let elevation = |x_m: f64, y_m: f64| {
        let p = georef.to_geo(x_m, y_m);
        // The raster's own longitudes may run 0…360 or past ±180.
        let lon = centre_lon_x + geo::wrap_lon(p.lon_deg - centre_lon_x);
        raster.interpolate(lon, p.lat_deg)
    };
    // Corners (width + 1) × (height + 1), counted up from the south-west.
    let mut corners = Vec::with_capacity((width + 1) * (height + 1));
    for up in 0..=height {
        budget.check(0)?;
        for col in 0..=width {
            corners.push(elevation(
                col as f64 * resolution_m,
                up as f64 * resolution_m,
            ));
        }
    }
    let deep = |e: Option<f64>| matches!(e, Some(e) if e < 0.0 && -e >= min_depth_m);
    // Raster values inside a cell, which the corners may miss.
    let mut shallow_inside = vec![false; width * height];
    for r in 0..raster.nrows {
        budget.check(0)?;
        for c in 0..raster.ncols {
            let lat = raster.y_center + (raster.nrows - 1 - r) as f64 * raster.cellsize;
            let lon = geo::wrap_lon(raster.x_center + c as f64 * raster.cellsize);
            let (x, y) = georef.to_map(LatLon::new(lat, lon));
            let (col, row) = frame.cell_of(x, y);
            let inside = col >= 0 && row >= 0 && (col as usize) < width && (row as usize) < height;
            if inside && !deep(raster.value(c, r)) {
                shallow_inside[row as usize * width + col as usize] = true;
            }
        }
    }
    let mut blocked = vec![true; width * height];
    let mut depth_m = vec![f32::NAN; width * height];
    for row in 0..height {
        budget.check(0)?;
        let up = height - 1 - row;
        for col in 0..width {
            let centre = elevation(
                (col as f64 + 0.5) * resolution_m,
                (up as f64 + 0.5) * resolution_m,
            );
            let i = row * width + col;
            if let Some(e) = centre {
                depth_m[i] = -e as f32;
            }
            let corner = |c: usize, u: usize| corners[u * (width + 1) + c];
            blocked[i] = shallow_inside[i]
                || !(deep(centre)
                    && deep(corner(col, up))
                    && deep(corner(col + 1, up))
                    && deep(corner(col, up + 1))
                    && deep(corner(col + 1, up + 1)));
        }
    }
    Ok(Bathymetry {
        grid: Grid::from_blocked(width as u32, height as u32, &blocked),
        frame,
        georef,
        depth_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1° × 1° basin at the equator: a 3 × 3 raster, deep in the middle.
    fn basin() -> EsriGrid {
        let text = "ncols 3\nnrows 3\nxllcenter 10\nyllcenter -0.5\ncellsize 0.5\n\
                    NODATA_value -99999\n10 10 10\n10 -1000 10\n10 10 -99999\n";
        EsriGrid::parse(text, 100).unwrap()
    }

    #[test]
    fn only_cells_deep_at_centre_and_corners_are_free() {
        let b = resample(
            &basin(),
            100.0,
            Some(10_000.0),
            1 << 20,
            &Budget::unlimited(),
        )
        .unwrap();
        // About 111 km square at 10 km cells: 12 × 12 (the outline bulges a little).
        assert_eq!((b.grid.width(), b.grid.height()), (12, 12));
        let free: Vec<(u32, u32)> = (0..12)
            .flat_map(|y| (0..12).map(move |x| (x, y)))
            .filter(|&(x, y)| b.grid.is_free(crate::grid::Cell::new(x, y)))
            .collect();
        assert!(!free.is_empty());
        for &(x, y) in &free {
            // Every free cell's centre and corners lie where the elevation,
            // a bilinear bowl falling to −1000 at (10.5°, 0°), is ≤ −100.
            let (cx, cy) = b.frame.point_of(x, y);
            let r = b.frame.resolution_m / 2.0;
            for (dx, dy) in [(0.0, 0.0), (-r, -r), (r, -r), (-r, r), (r, r)] {
                let p = b.georef.to_geo(cx + dx, cy + dy);
                let e = basin().interpolate(p.lon_deg, p.lat_deg).unwrap();
                assert!(e <= -100.0, "cell ({x}, {y}) at {p}: {e}");
            }
        }
        // The deepest point's cell holds about 1000 m.
        let deepest = b.depth_m.iter().cloned().fold(f32::MIN, f32::max);
        assert!((deepest - 1000.0).abs() < 200.0, "{deepest}");
        // The south-east quarter touches NODATA: no free cell there.
        assert!(free.iter().all(|&(x, y)| !(x >= 6 && y >= 6)));
    }

    #[test]
    fn the_default_cell_is_the_rasters_own() {
        // 0.5° at the equator: 55.3 km east–west and north–south.
        let r = native_resolution_m(&basin());
        assert!((r - 55_300.0).abs() < 100.0, "{r}");
    }

    #[test]
    fn too_many_cells_and_other_units_are_refused() {
        assert!(matches!(
            resample(&basin(), 50.0, Some(10.0), 1 << 20, &Budget::unlimited()),
            Err(BathymetryError::TooLarge { .. })
        ));
        let metres = EsriGrid::parse(
            "ncols 2\nnrows 2\nxllcenter 500000\nyllcenter 4000000\ncellsize 100\n1 2\n3 4\n",
            100,
        )
        .unwrap();
        assert!(matches!(
            resample(&metres, 50.0, None, 1 << 20, &Budget::unlimited()),
            Err(BathymetryError::NotGeographic { .. })
        ));
    }
}
