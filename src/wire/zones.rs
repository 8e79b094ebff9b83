//! No-go zones as clients give them: a GeoJSON (RFC 7946) Polygon or
//! MultiPolygon, or a FeatureCollection of them, with holes. Coordinates
//! are map-frame metres (`[x, y]`: the ROS map frame for a ROS map,
//! east/north of the south-west corner otherwise).

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, RequestError};
use crate::grid::frame::MapFrame;
use crate::grid::zones::Zone;

/// A ring's positions.
type Ring = Vec<[f64; 2]>;

/// The zones' geometry, tagged by `type` as GeoJSON is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", deny_unknown_fields)]
pub enum NoGoInput {
    Polygon { coordinates: Vec<Ring> },
    MultiPolygon { coordinates: Vec<Vec<Ring>> },
    FeatureCollection { features: Vec<FeatureInput> },
}

/// A Feature of a FeatureCollection: its geometry is a zone; its
/// properties are kept by the client and not read here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", deny_unknown_fields)]
pub enum FeatureInput {
    Feature {
        geometry: GeometryInput,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        properties: Option<serde_json::Value>,
    },
}

/// A Feature's geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", deny_unknown_fields)]
pub enum GeometryInput {
    Polygon { coordinates: Vec<Ring> },
    MultiPolygon { coordinates: Vec<Vec<Ring>> },
}

/// Most positions all zones of a request may hold.
pub const MAX_ZONE_POSITIONS: usize = 100_000;

impl NoGoInput {
    /// Every polygon with the JSON pointer of its `coordinates`.
    fn polygons(&self) -> Vec<(String, &Vec<Ring>)> {
        fn multi<'a>(at: &str, m: &'a [Vec<Ring>]) -> Vec<(String, &'a Vec<Ring>)> {
            m.iter()
                .enumerate()
                .map(|(i, p)| (format!("{at}/coordinates/{i}"), p))
                .collect()
        }
        match self {
            Self::Polygon { coordinates } => vec![("/no_go/coordinates".to_string(), coordinates)],
            Self::MultiPolygon { coordinates } => multi("/no_go", coordinates),
            Self::FeatureCollection { features } => features
                .iter()
                .enumerate()
                .flat_map(|(i, FeatureInput::Feature { geometry, .. })| {
                    let at = format!("/no_go/features/{i}/geometry");
                    match geometry {
                        GeometryInput::Polygon { coordinates } => {
                            vec![(format!("{at}/coordinates"), coordinates)]
                        }
                        GeometryInput::MultiPolygon { coordinates } => multi(&at, coordinates),
                    }
                })
                .collect(),
        }
    }

    /// The zones in the grid's cell units, each ring checked (four
    /// positions or more, closed, finite).
    pub fn zones(&self, frame: &MapFrame) -> Result<Vec<Zone>, RequestError> {
        let bad = |pointer: String, detail: String| {
            RequestError::new(ErrorKind::InvalidOption, pointer, detail)
        };
        let polygons = self.polygons();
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
                return Err(bad(at, "a polygon needs an outer ring".into()));
            }
            let mut cells = Vec::with_capacity(rings.len());
            for (i, ring) in rings.iter().enumerate() {
                let pointer = format!("{at}/{i}");
                if ring.len() < 4 || ring.first() != ring.last() {
                    return Err(bad(
                        pointer,
                        "a linear ring has four or more positions and ends where it starts".into(),
                    ));
                }
                if let Some(j) = ring.iter().position(|p| {
                    !(p[0].is_finite() && p[1].is_finite()) || p[0].abs() > 1e9 || p[1].abs() > 1e9
                }) {
                    return Err(bad(
                        format!("{pointer}/{j}"),
                        "positions are finite numbers of metres".into(),
                    ));
                }
                cells.push(
                    ring.iter()
                        .map(|p| {
                            let (x, y) = frame.to_cells(p[0], p[1]);
                            Point2::new(x, y)
                        })
                        .collect(),
                );
            }
            zones.push(Zone { rings: cells });
        }
        Ok(zones)
    }
}
