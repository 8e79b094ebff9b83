//! No-go zones as clients give them: a GeoJSON (RFC 7946) Polygon or
//! MultiPolygon, or a FeatureCollection of them, with holes. Coordinates
//! are `[lon, lat]` (WGS-84 degrees) on georeferenced grids, as RFC 7946
//! has them, and map-frame metres `[x, y]` otherwise (the ROS map frame
//! for a ROS map, east/north of the south-west corner otherwise).

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, RequestError};
use super::location::Location;
use crate::grid::geo::{self, LatLon};
use crate::grid::zones::Zone;

/// A ring's positions.
type Ring = Vec<[f64; 2]>;

/// A GeoJSON `type`: a string only (serde's tagged enums would also take a
/// variant's index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GeoKind {
    Polygon,
    MultiPolygon,
    FeatureCollection,
    Feature,
}

/// The zones: a Polygon or MultiPolygon (`coordinates`), or a
/// FeatureCollection of them (`features`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoGoInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<Vec<Vec<serde_json::Value>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub features: Option<Vec<FeatureInput>>,
}

/// A Feature of a FeatureCollection: its geometry is a zone; its
/// properties are the client's and are not read here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    pub geometry: GeometryInput,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub properties: Option<serde_json::Value>,
}

/// A Feature's geometry: a Polygon or a MultiPolygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    pub coordinates: Vec<Vec<serde_json::Value>>,
}

fn bad(pointer: String, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

/// The polygons of a geometry of `kind` with these `coordinates` at `at`.
/// A Polygon's coordinates are rings of positions; a MultiPolygon's are
/// polygons of rings.
fn polygons_of(
    kind: GeoKind,
    coordinates: &[Vec<serde_json::Value>],
    at: &str,
) -> Result<Vec<(String, Vec<Ring>)>, RequestError> {
    fn parse<T: serde::de::DeserializeOwned>(
        v: &serde_json::Value,
        pointer: String,
        what: &str,
    ) -> Result<T, RequestError> {
        serde_json::from_value(v.clone()).map_err(|_| {
            bad(
                pointer,
                format!("{what} ([lon, lat], or metres on a grid not on the Earth)"),
            )
        })
    }
    match kind {
        GeoKind::Polygon => {
            let at = format!("{at}/coordinates");
            let rings = coordinates
                .iter()
                .enumerate()
                .map(|(i, ring)| {
                    ring.iter()
                        .enumerate()
                        .map(|(j, p)| parse(p, format!("{at}/{i}/{j}"), "a position is [x, y]"))
                        .collect::<Result<Ring, _>>()
                })
                .collect::<Result<Vec<Ring>, _>>()?;
            Ok(vec![(at, rings)])
        }
        GeoKind::MultiPolygon => coordinates
            .iter()
            .enumerate()
            .map(|(i, polygon)| {
                let at = format!("{at}/coordinates/{i}");
                let rings = polygon
                    .iter()
                    .enumerate()
                    .map(|(k, r)| {
                        parse(
                            r,
                            format!("{at}/{k}"),
                            "a ring is an array of [x, y] positions",
                        )
                    })
                    .collect::<Result<Vec<Ring>, _>>()?;
                Ok((at, rings))
            })
            .collect(),
        other => Err(bad(
            format!("{at}/type"),
            format!("{other:?} is not a Polygon or MultiPolygon here"),
        )),
    }
}

/// Most positions all zones of a request may hold.
pub const MAX_ZONE_POSITIONS: usize = 100_000;

impl NoGoInput {
    /// Every polygon with the JSON pointer of its `coordinates`.
    fn polygons(&self) -> Result<Vec<(String, Vec<Ring>)>, RequestError> {
        match (self.kind, &self.coordinates, &self.features) {
            (GeoKind::FeatureCollection, None, Some(features)) => {
                let mut out = Vec::new();
                for (i, f) in features.iter().enumerate() {
                    let at = format!("/no_go/features/{i}");
                    if f.kind != GeoKind::Feature {
                        return Err(bad(format!("{at}/type"), "a FeatureCollection holds Features"));
                    }
                    let g = &f.geometry;
                    out.extend(polygons_of(g.kind, &g.coordinates, &format!("{at}/geometry"))?);
                }
                Ok(out)
            }
            (GeoKind::Polygon | GeoKind::MultiPolygon, Some(c), None) => {
                polygons_of(self.kind, c, "/no_go")
            }
            _ => Err(bad(
                "/no_go".into(),
                "give a Polygon or MultiPolygon with `coordinates`, or a FeatureCollection with `features`",
            )),
        }
    }

    /// The zones in the grid's cell units, each ring checked (four
    /// positions or more, closed, finite; positions on the Earth on
    /// georeferenced grids).
    pub fn zones(&self, location: &Location) -> Result<Vec<Zone>, RequestError> {
        let frame = &location.frame;
        let polygons = self.polygons()?;
        let positions: usize = polygons
            .iter()
            .flat_map(|(_, p)| p.iter())
            .map(Vec::len)
            .sum();
        if positions > MAX_ZONE_POSITIONS {
            return Err(bad(
                "/no_go".into(),
                format!("the zones have {positions} positions, more than the limit of {MAX_ZONE_POSITIONS}"),
            ));
        }
        let mut zones = Vec::with_capacity(polygons.len());
        for (at, rings) in polygons {
            if rings.is_empty() {
                return Err(bad(at, "a polygon needs an outer ring"));
            }
            let mut cells = Vec::with_capacity(rings.len());
            for (i, ring) in rings.iter().enumerate() {
                let pointer = format!("{at}/{i}");
                if ring.len() < 4 || ring.first() != ring.last() {
                    return Err(bad(
                        pointer,
                        "a linear ring has four or more positions and ends where it starts",
                    ));
                }
                let mut points = Vec::with_capacity(ring.len());
                for (j, p) in ring.iter().enumerate() {
                    let at = || format!("{pointer}/{j}");
                    let (x_m, y_m) = match &location.georef {
                        Some(georef) => {
                            let position = LatLon::new(p[1], p[0]);
                            geo::check_position(position).map_err(|e| {
                                bad(at(), format!("a position is [lon, lat] here: {e}"))
                            })?;
                            georef.to_map(position)
                        }
                        None => {
                            if !(p[0].is_finite() && p[1].is_finite())
                                || p[0].abs() > 1e9
                                || p[1].abs() > 1e9
                            {
                                return Err(bad(at(), "positions are finite numbers of metres"));
                            }
                            (p[0], p[1])
                        }
                    };
                    let (x, y) = frame.to_cells(x_m, y_m);
                    points.push(Point2::new(x, y));
                }
                cells.push(points);
            }
            zones.push(Zone { rings: cells });
        }
        Ok(zones)
    }
}
