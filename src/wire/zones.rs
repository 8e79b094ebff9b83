//! No-go zones as clients give them: a GeoJSON (RFC 7946) Polygon or
//! MultiPolygon, or a FeatureCollection of them, with holes. Coordinates
//! are `[lon, lat]` (WGS-84 degrees) on georeferenced grids, as RFC 7946
//! has them, with edges straight in lon/lat; map-frame metres `[x, y]`
//! otherwise (the ROS map frame for a ROS map, east/north of the
//! south-west corner otherwise), with edges straight in the map frame.
//!
//! Positions are counted as they are read, straight into numbers (no JSON
//! tree is built), and the document is refused at the first position past
//! [`MAX_ZONE_POSITIONS`].

use std::cell::Cell;

use nalgebra::Point2;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use super::error::{ErrorKind, RequestError};
use super::location::Location;
use crate::grid::geo::{self, LatLon};
use crate::grid::lonlat::{self, LonLat, LonLatError, Window};
use crate::grid::rings::{self, RingError};
use crate::grid::zones::Zone;
use crate::plan::Budget;

/// Most positions all zones of a request may hold.
pub const MAX_ZONE_POSITIONS: usize = 100_000;

/// How far a projected zone edge may stray from its lon/lat line, cells.
pub const EDGE_TOLERANCE_CELLS: f64 = 0.1;

/// A GeoJSON `type`, from a string only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum GeoKind {
    Polygon,
    MultiPolygon,
    FeatureCollection,
    Feature,
}

impl<'de> Deserialize<'de> for GeoKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Kind;
        impl Visitor<'_> for Kind {
            type Value = GeoKind;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a GeoJSON type: \"Polygon\", \"MultiPolygon\", \"Feature\" or \
                     \"FeatureCollection\"",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<GeoKind, E> {
                match v {
                    "Polygon" => Ok(GeoKind::Polygon),
                    "MultiPolygon" => Ok(GeoKind::MultiPolygon),
                    "FeatureCollection" => Ok(GeoKind::FeatureCollection),
                    "Feature" => Ok(GeoKind::Feature),
                    other => Err(E::custom(format!(
                        "type {:?} is not a Polygon, MultiPolygon, Feature or FeatureCollection",
                        other.chars().take(40).collect::<String>()
                    ))),
                }
            }
        }
        d.deserialize_str(Kind)
    }
}

/// A geometry's `coordinates`: nested arrays down to positions.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Coordinates {
    /// `[x, y]` (a third number, an altitude, is read and dropped).
    Position([f64; 2]),
    List(Vec<Coordinates>),
}

thread_local! {
    /// Positions read so far in the `no_go` being decoded on this thread.
    static POSITIONS: Cell<usize> = const { Cell::new(0) };
}

/// Deepest nesting of `coordinates` (a MultiPolygon's: polygons, rings,
/// positions, numbers).
const MAX_COORDINATE_DEPTH: usize = 4;

struct CoordinatesAt {
    depth: usize,
}

impl<'de> de::DeserializeSeed<'de> for CoordinatesAt {
    type Value = Coordinates;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Coordinates, D::Error> {
        d.deserialize_seq(self)
    }
}

/// One item of an array in `coordinates`: a number or a deeper array.
enum Item {
    Number(f64),
    Nested(Coordinates),
}

struct ItemAt {
    depth: usize,
}

impl<'de> de::DeserializeSeed<'de> for ItemAt {
    type Value = Item;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Item, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for ItemAt {
    type Value = Item;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number or an array of positions")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Item, E> {
        Ok(Item::Number(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Item, E> {
        Ok(Item::Number(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Item, E> {
        Ok(Item::Number(v as f64))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Item, A::Error> {
        CoordinatesAt { depth: self.depth }
            .visit_seq(seq)
            .map(Item::Nested)
    }
}

impl<'de> Visitor<'de> for CoordinatesAt {
    type Value = Coordinates;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an array of positions [x, y], rings or polygons")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coordinates, A::Error> {
        if self.depth >= MAX_COORDINATE_DEPTH {
            return Err(de::Error::custom(
                "coordinates nest deeper than a MultiPolygon's (polygons of rings of positions)",
            ));
        }
        let (mut numbers, mut nested) = (Vec::<f64>::new(), Vec::new());
        while let Some(item) = seq.next_element_seed(ItemAt {
            depth: self.depth + 1,
        })? {
            match item {
                Item::Number(v) if nested.is_empty() && numbers.len() < 3 => numbers.push(v),
                Item::Nested(c) if numbers.is_empty() => nested.push(c),
                _ => {
                    return Err(de::Error::custom(
                        "a position is [x, y] (or [x, y, altitude]): two or three numbers",
                    ))
                }
            }
        }
        if numbers.is_empty() {
            return Ok(Coordinates::List(nested));
        }
        if numbers.len() < 2 {
            return Err(de::Error::custom(
                "a position is [x, y] (or [x, y, altitude]): two or three numbers",
            ));
        }
        let seen = POSITIONS.with(|n| {
            n.set(n.get() + 1);
            n.get()
        });
        if seen > MAX_ZONE_POSITIONS {
            return Err(de::Error::custom(format!(
                "the zones have more than the limit of {MAX_ZONE_POSITIONS} positions"
            )));
        }
        Ok(Coordinates::Position([numbers[0], numbers[1]]))
    }
}

impl<'de> Deserialize<'de> for Coordinates {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        de::DeserializeSeed::deserialize(CoordinatesAt { depth: 0 }, d)
    }
}

/// The zones: a Polygon or MultiPolygon (`coordinates`), or a
/// FeatureCollection of them (`features`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoGoInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<Coordinates>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub features: Option<Vec<FeatureInput>>,
}

/// [`NoGoInput`] as the document has it; decoding it counts its positions
/// from zero.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoGoDocument {
    #[serde(rename = "type")]
    kind: GeoKind,
    #[serde(default)]
    coordinates: Option<Coordinates>,
    #[serde(default)]
    features: Option<Vec<FeatureInput>>,
}

impl<'de> Deserialize<'de> for NoGoInput {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        POSITIONS.with(|n| n.set(0));
        let doc = NoGoDocument::deserialize(d);
        POSITIONS.with(|n| n.set(0));
        let doc = doc?;
        Ok(Self {
            kind: doc.kind,
            coordinates: doc.coordinates,
            features: doc.features,
        })
    }
}

/// A Feature of a FeatureCollection: its geometry is a zone; its
/// properties are the client's and are not read here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    pub geometry: GeometryInput,
    /// Read past without being kept.
    #[serde(default, skip_serializing)]
    pub properties: Option<serde::de::IgnoredAny>,
}

/// A Feature's geometry: a Polygon or a MultiPolygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryInput {
    #[serde(rename = "type")]
    pub kind: GeoKind,
    pub coordinates: Coordinates,
}

fn bad(pointer: String, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

/// A polygon's rings, with the JSON pointer of its `coordinates`.
type Polygon = (String, Vec<Vec<[f64; 2]>>);

/// `c` as a list at `at`, or the error `what`.
fn list<'c>(c: &'c Coordinates, at: &str, what: &str) -> Result<&'c [Coordinates], RequestError> {
    match c {
        Coordinates::List(items) => Ok(items),
        Coordinates::Position(_) => Err(bad(at.to_string(), what.to_string())),
    }
}

/// A ring's positions.
fn ring_of(c: &Coordinates, at: &str) -> Result<Vec<[f64; 2]>, RequestError> {
    list(c, at, "a ring is an array of positions")?
        .iter()
        .enumerate()
        .map(|(j, p)| match p {
            Coordinates::Position(p) => Ok(*p),
            Coordinates::List(_) => Err(bad(format!("{at}/{j}"), "a position is [x, y]")),
        })
        .collect()
}

/// A polygon's rings.
fn rings_of(c: &Coordinates, at: &str) -> Result<Vec<Vec<[f64; 2]>>, RequestError> {
    list(c, at, "a polygon is an array of rings")?
        .iter()
        .enumerate()
        .map(|(i, r)| ring_of(r, &format!("{at}/{i}")))
        .collect()
}

/// The polygons of a geometry of `kind` with these `coordinates` at `at`.
fn polygons_of(
    kind: GeoKind,
    coordinates: &Coordinates,
    at: &str,
) -> Result<Vec<Polygon>, RequestError> {
    let at_c = format!("{at}/coordinates");
    match kind {
        GeoKind::Polygon => Ok(vec![(at_c.clone(), rings_of(coordinates, &at_c)?)]),
        GeoKind::MultiPolygon => {
            list(coordinates, &at_c, "a MultiPolygon is an array of polygons")?
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let at = format!("{at_c}/{i}");
                    Ok((at.clone(), rings_of(p, &at)?))
                })
                .collect()
        }
        other => Err(bad(
            format!("{at}/type"),
            format!("{other:?} is not a Polygon or MultiPolygon here"),
        )),
    }
}

impl NoGoInput {
    /// Every polygon with the JSON pointer of its `coordinates`.
    /// Each polygon's outer ring, as given (`[lon, lat]` on georeferenced
    /// grids, map-frame metres otherwise).
    pub fn outer_rings(&self) -> Result<Vec<Vec<[f64; 2]>>, RequestError> {
        Ok(self
            .polygons()?
            .into_iter()
            .filter_map(|(_, rings)| rings.into_iter().next())
            .collect())
    }

    fn polygons(&self) -> Result<Vec<Polygon>, RequestError> {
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

    /// The zones in the grid's cell units. Each ring is checked (four
    /// positions or more, closed, finite; on georeferenced grids positions
    /// on the Earth and no edge across the antimeridian), and so is each
    /// polygon (no ring crossing itself or another, holes inside the outer
    /// ring). On georeferenced grids the rings are clipped to the map's
    /// surroundings and their lon/lat-straight edges followed within
    /// [`EDGE_TOLERANCE_CELLS`].
    pub fn zones(
        &self,
        location: &Location,
        width: u32,
        budget: &Budget,
    ) -> Result<Vec<Zone>, RequestError> {
        let frame = &location.frame;
        let stopped = |s| RequestError::stopped_in("checking the no-go zones", s);
        let mut zones = Vec::new();
        let mut projected_points = 0usize;
        for (at, rings) in self.polygons()? {
            if rings.is_empty() {
                return Err(bad(at, "a polygon needs an outer ring"));
            }
            for (i, ring) in rings.iter().enumerate() {
                check_ring(ring, &format!("{at}/{i}"), location.georef.is_some())?;
            }
            let points: Vec<Vec<Point2<f64>>> = rings
                .iter()
                .map(|r| r.iter().map(|p| Point2::new(p[0], p[1])).collect())
                .collect();
            rings::check(&points, budget).map_err(|e| match e {
                RingError::Stopped(s) => stopped(s),
                RingError::SelfCrossing { ring, edge, .. }
                | RingError::Crossing { ring, edge, .. } => bad(
                    format!("{at}/{ring}/{edge}"),
                    format!("{e}: a ring must not cross itself or another"),
                ),
                RingError::HoleOutside { ring } => bad(format!("{at}/{ring}"), e.to_string()),
            })?;
            let to_cells = |(x_m, y_m): (f64, f64)| {
                let (x, y) = frame.to_cells(x_m, y_m);
                Point2::new(x, y)
            };
            match &location.georef {
                None => zones.push(Zone {
                    rings: points
                        .iter()
                        .map(|r| r.iter().map(|p| to_cells((p.x, p.y))).collect())
                        .collect(),
                }),
                Some(georef) => {
                    let r = frame.resolution_m;
                    let height = f64::from(frame.height);
                    let width_m = f64::from(width) * r;
                    let window = Window::around_map(
                        georef,
                        (frame.origin_x_m, frame.origin_y_m),
                        (width_m, height * r),
                        8.0 * r,
                    );
                    let tolerance_m = EDGE_TOLERANCE_CELLS * r;
                    for copy in lonlat::near_map(&rings, &window) {
                        let mut cells = Vec::with_capacity(copy.len());
                        for ring in &copy {
                            let metres = lonlat::project_ring(
                                ring,
                                georef,
                                tolerance_m,
                                &mut projected_points,
                                budget,
                            )
                            .map_err(|e| match e {
                                LonLatError::Stopped(s) => stopped(s),
                                other => bad(at.clone(), other.to_string()),
                            })?;
                            cells.push(metres.into_iter().map(to_cells).collect());
                        }
                        zones.push(Zone { rings: cells });
                    }
                }
            }
        }
        Ok(zones)
    }
}

/// Checks one ring's positions at `pointer`.
fn check_ring(ring: &[LonLat], pointer: &str, on_earth: bool) -> Result<(), RequestError> {
    if ring.len() < 4 || ring.first() != ring.last() {
        return Err(bad(
            pointer.to_string(),
            "a linear ring has four or more positions and ends where it starts",
        ));
    }
    for (j, p) in ring.iter().enumerate() {
        let at = || format!("{pointer}/{j}");
        if on_earth {
            geo::check_position(LatLon::new(p[1], p[0]))
                .map_err(|e| bad(at(), format!("a position is [lon, lat] here: {e}")))?;
            // An edge of more than 180° is ambiguous: RFC 7946 runs it the
            // long way, many writers mean the short way across the
            // antimeridian. (Exactly 360°, from −180° to 180°, can only
            // mean round the world.)
            let span = j.checked_sub(1).map_or(0.0, |i| (p[0] - ring[i][0]).abs());
            if span > 180.0 && span < 360.0 {
                return Err(bad(
                    at(),
                    format!(
                        "the edge from longitude {} to {} spans more than 180°, so it is not clear \
                         whether it runs the long way round (straight in lon/lat, as RFC 7946 \
                         draws it) or crosses the antimeridian: to cross it, split the polygon \
                         at ±180° (RFC 7946 §3.1.9); to go the long way, add a position between",
                        ring[j - 1][0], p[0]
                    ),
                ));
            }
        } else if !(p[0].is_finite() && p[1].is_finite()) || p[0].abs() > 1e9 || p[1].abs() > 1e9 {
            return Err(bad(
                at(),
                "positions are finite numbers of metres within ±1e9",
            ));
        }
    }
    Ok(())
}

/// Burns the zones of `no_go` into `grid`, within the request's budget.
pub fn burn_into(
    grid: &mut crate::grid::Grid,
    no_go: &NoGoInput,
    location: &Location,
    budget: &Budget,
) -> Result<usize, RequestError> {
    let zones = no_go.zones(location, grid.width(), budget)?;
    crate::grid::zones::burn(grid, &zones, budget)
        .map_err(|s| RequestError::stopped_in("burning the no-go zones", s))
}
