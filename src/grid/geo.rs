//! Georeference: where a grid's map frame lies on the Earth.
//!
//! The map frame (metres, x east, y north) is a WGS-84 transverse Mercator
//! projection (the Poder/Engsager "exact" algorithm, PROJ's `etmerc`)
//! on a central meridian through about the map's centre, with scale 1 on
//! that meridian, shifted so that the map frame's point of the grid's
//! south-west corner is where the frame puts it. Grid north is the
//! projection's north: true north on the central meridian, turned by the
//! meridian convergence (under a degree for the maps accepted) away from it.
//!
//! Transverse Mercator stretches distances by `k ≈ 1 + e²/(2R²)` at `e`
//! metres east or west of the central meridian: 0.12 % at 300 km, 0.5 % at
//! 640 km. A georeferenced map may therefore span at most
//! [`MAX_SPAN_M`] east to west, which keeps every distance within 0.5 % of
//! the geodesic one.

use std::fmt;
use std::sync::Arc;

use proj4rs::proj::Proj;
use proj4rs_geodesic::Geodesic;

/// Widest and tallest georeferenced map, m: 1200 km, so that no point is
/// more than 600 km from the central meridian.
pub const MAX_SPAN_M: f64 = 1.2e6;
/// Largest |latitude| a georeferenced map may reach, degrees (UTM's limit).
pub const MAX_LATITUDE_DEG: f64 = 84.0;

/// A WGS-84 position, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

impl LatLon {
    pub const fn new(lat_deg: f64, lon_deg: f64) -> Self {
        Self { lat_deg, lon_deg }
    }
}

impl fmt::Display for LatLon {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({:.6}°, {:.6}°)", self.lat_deg, self.lon_deg)
    }
}

/// Why a georeference cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeorefError {
    #[error("latitude {lat_deg} is not within ±{MAX_LATITUDE_DEG}°")]
    Latitude { lat_deg: f64 },
    #[error("longitude {lon_deg} is not within ±180°")]
    Longitude { lon_deg: f64 },
    #[error(
        "the map would span {span_m:.0} m {axis}, more than the {MAX_SPAN_M} m a \
         georeferenced map may span (its distances would be off by more than 0.5 %)"
    )]
    TooWide { span_m: f64, axis: &'static str },
    #[error("the map reaches latitude {lat_deg:.3}°, beyond ±{MAX_LATITUDE_DEG}°")]
    Reaches { lat_deg: f64 },
}

/// The transverse Mercator projection on one meridian.
#[derive(Clone)]
struct Projection {
    geographic: Proj,
    projected: Proj,
}

impl Projection {
    fn new(central_meridian_deg: f64, latitude_of_origin_deg: f64) -> Self {
        let projected = Proj::from_proj_string(&format!(
            "+proj=etmerc +lat_0={latitude_of_origin_deg} +lon_0={central_meridian_deg} \
             +k_0=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
        ))
        .expect("a transverse Mercator definition with checked numbers parses");
        let geographic = Proj::from_proj_string("+proj=longlat +ellps=WGS84 +no_defs")
            .expect("the geographic definition parses");
        Self {
            geographic,
            projected,
        }
    }

    fn forward(&self, p: LatLon) -> (f64, f64) {
        let mut point = (p.lon_deg.to_radians(), p.lat_deg.to_radians(), 0.0);
        match proj4rs::transform::transform(&self.geographic, &self.projected, &mut point) {
            Ok(()) => (point.0, point.1),
            Err(_) => (f64::NAN, f64::NAN),
        }
    }

    fn inverse(&self, x_m: f64, y_m: f64) -> LatLon {
        let mut point = (x_m, y_m, 0.0);
        match proj4rs::transform::transform(&self.projected, &self.geographic, &mut point) {
            Ok(()) => LatLon::new(point.1.to_degrees(), point.0.to_degrees()),
            Err(_) => LatLon::new(f64::NAN, f64::NAN),
        }
    }
}

/// Where a map frame lies on the Earth: map-frame metres are the
/// projection's plus a fixed offset.
#[derive(Clone)]
pub struct Georef {
    projection: Arc<Projection>,
    /// The projection's central meridian, degrees east.
    pub central_meridian_deg: f64,
    /// The projection's latitude of origin, degrees north.
    pub latitude_of_origin_deg: f64,
    /// Map frame = projected + offset, m.
    offset_x_m: f64,
    offset_y_m: f64,
}

impl fmt::Debug for Georef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Georef")
            .field("central_meridian_deg", &self.central_meridian_deg)
            .field("latitude_of_origin_deg", &self.latitude_of_origin_deg)
            .field("offset_x_m", &self.offset_x_m)
            .field("offset_y_m", &self.offset_y_m)
            .finish()
    }
}

impl PartialEq for Georef {
    fn eq(&self, other: &Self) -> bool {
        (
            self.central_meridian_deg,
            self.latitude_of_origin_deg,
            self.offset_x_m,
            self.offset_y_m,
        ) == (
            other.central_meridian_deg,
            other.latitude_of_origin_deg,
            other.offset_x_m,
            other.offset_y_m,
        )
    }
}

/// Checks one position's numbers.
pub fn check_position(p: LatLon) -> Result<(), GeorefError> {
    if p.lat_deg.abs().is_nan() || p.lat_deg.abs() > MAX_LATITUDE_DEG {
        return Err(GeorefError::Latitude { lat_deg: p.lat_deg });
    }
    if p.lon_deg.abs().is_nan() || p.lon_deg.abs() > 180.0 {
        return Err(GeorefError::Longitude { lon_deg: p.lon_deg });
    }
    Ok(())
}

impl Georef {
    /// A projection on `central_meridian_deg`, its origin at
    /// `latitude_of_origin_deg`, with map frame = projected + `offset`.
    fn with(central_meridian_deg: f64, latitude_of_origin_deg: f64, offset: (f64, f64)) -> Self {
        Self {
            projection: Arc::new(Projection::new(
                central_meridian_deg,
                latitude_of_origin_deg,
            )),
            central_meridian_deg,
            latitude_of_origin_deg,
            offset_x_m: offset.0,
            offset_y_m: offset.1,
        }
    }

    /// The georeference of a map `width_m` × `height_m` whose south-west
    /// corner is at `south_west` and at map-frame point `corner_m`. The
    /// central meridian runs through about the map's centre, unless
    /// `meridian_deg` names it (within the map's span of the centre).
    pub fn from_south_west(
        south_west: LatLon,
        corner_m: (f64, f64),
        width_m: f64,
        height_m: f64,
        meridian_deg: Option<f64>,
    ) -> Result<Self, GeorefError> {
        check_position(south_west)?;
        for (span_m, axis) in [(width_m, "east to west"), (height_m, "north to south")] {
            if span_m.is_nan() || span_m > MAX_SPAN_M {
                return Err(GeorefError::TooWide { span_m, axis });
            }
        }
        // A first guess of the centre's longitude, on the sphere; it only
        // chooses the meridian, which any nearby one would serve.
        let lat_mid = south_west.lat_deg + height_m / 2.0 / 111_320.0;
        if lat_mid.abs() > MAX_LATITUDE_DEG {
            return Err(GeorefError::Reaches { lat_deg: lat_mid });
        }
        let lon_mid = south_west.lon_deg + width_m / 2.0 / (111_320.0 * lat_mid.to_radians().cos());
        let central_meridian_deg = wrap_lon(lon_mid);
        let central_meridian_deg = match meridian_deg {
            // A meridian off the map's middle stretches its distances: keep
            // it within a span of the middle.
            Some(m)
                if (wrap_lon(m - central_meridian_deg)).abs()
                    * 111_320.0
                    * lat_mid.to_radians().cos()
                    > MAX_SPAN_M / 2.0 =>
            {
                return Err(GeorefError::TooWide {
                    span_m: (wrap_lon(m - central_meridian_deg)).abs()
                        * 111_320.0
                        * lat_mid.to_radians().cos()
                        * 2.0,
                    axis: "from the central meridian",
                });
            }
            Some(m) => m,
            None => central_meridian_deg,
        };
        let probe = Self::with(central_meridian_deg, south_west.lat_deg, (0.0, 0.0));
        let (x, y) = probe.projection.forward(south_west);
        let georef = Self::with(
            central_meridian_deg,
            south_west.lat_deg,
            (corner_m.0 - x, corner_m.1 - y),
        );
        let north = georef.to_geo(corner_m.0, corner_m.1 + height_m).lat_deg;
        if north.abs().is_nan() || north.abs() > MAX_LATITUDE_DEG {
            return Err(GeorefError::Reaches { lat_deg: north });
        }
        Ok(georef)
    }

    /// The projection centred on `centre`: map frame = projected, until
    /// [`Georef::with_origin_at`] moves it.
    pub fn centred(centre: LatLon) -> Self {
        Self::with(centre.lon_deg, centre.lat_deg, (0.0, 0.0))
    }

    /// This georeference with its map frame moved so that the projected
    /// point `origin_m` becomes the map frame's (0, 0).
    pub fn with_origin_at(&self, origin_m: (f64, f64)) -> Self {
        Self {
            offset_x_m: self.offset_x_m - origin_m.0,
            offset_y_m: self.offset_y_m - origin_m.1,
            ..self.clone()
        }
    }

    /// The map-frame point of a position, m.
    pub fn to_map(&self, p: LatLon) -> (f64, f64) {
        let (x, y) = self.projection.forward(p);
        (x + self.offset_x_m, y + self.offset_y_m)
    }

    /// The position of a map-frame point.
    pub fn to_geo(&self, x_m: f64, y_m: f64) -> LatLon {
        self.projection
            .inverse(x_m - self.offset_x_m, y_m - self.offset_y_m)
    }
}

/// A longitude brought into −180…180.
pub fn wrap_lon(lon_deg: f64) -> f64 {
    let l = (lon_deg + 180.0).rem_euclid(360.0) - 180.0;
    if l == -180.0 && lon_deg > 0.0 {
        180.0
    } else {
        l
    }
}

/// The WGS-84 geodesic distance between two positions, m.
pub fn geodesic_m(a: LatLon, b: LatLon) -> f64 {
    Geodesic::wgs84()
        .inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg)
        .0
}

/// Where the geodesic from `from` on initial bearing `bearing_deg`
/// (clockwise from north) is after `distance_m` (WGS-84).
pub fn destination(from: LatLon, bearing_deg: f64, distance_m: f64) -> LatLon {
    let (lat, lon, _) =
        Geodesic::wgs84().direct(from.lat_deg, from.lon_deg, bearing_deg, distance_m);
    LatLon::new(lat, lon)
}

/// The geodesic length of a polyline, m: the sum of its legs' geodesics.
pub fn geodesic_length_m(points: &[LatLon]) -> f64 {
    let g = Geodesic::wgs84();
    points
        .windows(2)
        .map(|w| {
            g.inverse(w[0].lat_deg, w[0].lon_deg, w[1].lat_deg, w[1].lon_deg)
                .0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_south_west_corner_lands_where_the_frame_puts_it() {
        let sw = LatLon::new(36.5, 24.25);
        let g = Georef::from_south_west(sw, (10.0, -20.0), 50_000.0, 30_000.0, None).unwrap();
        let (x, y) = g.to_map(sw);
        assert!(
            (x - 10.0).abs() < 1e-6 && (y + 20.0).abs() < 1e-6,
            "{x} {y}"
        );
        let back = g.to_geo(x, y);
        assert!((back.lat_deg - sw.lat_deg).abs() < 1e-9);
        assert!((back.lon_deg - sw.lon_deg).abs() < 1e-9);
        // The meridian runs through about the centre: 25 km east.
        let east_km = (g.central_meridian_deg - sw.lon_deg) * 111.32 * 36.6f64.to_radians().cos();
        assert!((east_km - 25.0).abs() < 0.5, "{east_km}");
    }

    #[test]
    fn bad_positions_and_spans_are_refused() {
        let at = |lat, lon| LatLon::new(lat, lon);
        assert_eq!(
            Georef::from_south_west(at(85.0, 0.0), (0.0, 0.0), 1.0, 1.0, None).unwrap_err(),
            GeorefError::Latitude { lat_deg: 85.0 }
        );
        assert!(matches!(
            Georef::from_south_west(at(0.0, 181.0), (0.0, 0.0), 1.0, 1.0, None),
            Err(GeorefError::Longitude { .. })
        ));
        assert!(matches!(
            Georef::from_south_west(at(0.0, f64::NAN), (0.0, 0.0), 1.0, 1.0, None),
            Err(GeorefError::Longitude { .. })
        ));
        assert!(matches!(
            Georef::from_south_west(at(0.0, 0.0), (0.0, 0.0), 2.0e6, 1.0, None),
            Err(GeorefError::TooWide { .. })
        ));
        assert!(matches!(
            Georef::from_south_west(at(83.0, 0.0), (0.0, 0.0), 1.0, 2.0e5, None),
            Err(GeorefError::Reaches { .. })
        ));
    }

    #[test]
    fn longitudes_wrap() {
        assert_eq!(wrap_lon(190.0), -170.0);
        assert_eq!(wrap_lon(-190.0), 170.0);
        assert_eq!(wrap_lon(180.0), 180.0);
        assert_eq!(wrap_lon(-180.0), -180.0);
        assert_eq!(wrap_lon(12.5), 12.5);
    }

    #[test]
    fn a_degree_of_latitude_is_its_geodesic_length() {
        // At the equator a degree of latitude is 110 574 m on WGS-84.
        let d = geodesic_m(LatLon::new(0.0, 0.0), LatLon::new(1.0, 0.0));
        assert!((d - 110_574.4).abs() < 1.0, "{d}");
        let legs = [
            LatLon::new(0.0, 0.0),
            LatLon::new(0.5, 0.0),
            LatLon::new(1.0, 0.0),
        ];
        assert!((geodesic_length_m(&legs) - d).abs() < 1e-6);
    }
}
