//! Plans as mission systems read them: a GeoJSON FeatureCollection
//! (RFC 7946, `[lon, lat]`) and a QGroundControl `.plan` mission.
//! Both need a georeferenced grid.

use serde_json::{json, Value};

use super::error::{ErrorKind, RequestError};
use super::plan::{PlanResponse, PlanResult};
use crate::plan::Budget;

/// MAVLink `MAV_CMD_NAV_WAYPOINT`.
const NAV_WAYPOINT: u32 = 16;
/// MAVLink `MAV_FRAME_GLOBAL_RELATIVE_ALT`.
const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// MAVLink `MAV_AUTOPILOT_ARDUPILOTMEGA` (ArduSub is ArduPilot).
const AUTOPILOT_ARDUPILOT: u32 = 3;
/// MAVLink `MAV_TYPE_SUBMARINE`.
const VEHICLE_SUBMARINE: u32 = 12;

/// Rings `[lon, lat]` as QGroundControl exclusion polygons: `[lat, lon]`
/// vertices, the closing one left out.
fn fence(rings: &[Vec<[f64; 2]>]) -> Vec<Value> {
    rings
        .iter()
        .map(|ring| {
            let open = match ring.split_last() {
                Some((last, rest)) if rest.first() == Some(last) => rest,
                _ => &ring[..],
            };
            json!({
                "inclusion": false,
                "polygon": open.iter().map(|[lon, lat]| [*lat, *lon]).collect::<Vec<_>>(),
                "version": 1,
            })
        })
        .collect()
}

fn not_georeferenced(what: &str) -> RequestError {
    RequestError::new(
        ErrorKind::InvalidOption,
        "/grid",
        format!(
            "{what} needs positions on the Earth, and the grid has no georeference: give it a \
             `georef`, or plan on a bathymetry"
        ),
    )
}

/// The metrics and lengths of a result, as GeoJSON properties.
fn properties(r: &PlanResult) -> Value {
    let mut p = json!({
        "planner": r.planner,
        "found": r.found,
        "metrics": r.metrics,
    });
    if let Some(geo) = &r.geo {
        p["geodesic_length_m"] = json!(geo.geodesic_length_m);
        p["great_circle_m"] = json!(geo.great_circle_m);
    }
    if let Some(no_path) = &r.no_path {
        p["no_path"] = json!(no_path);
    }
    p
}

/// A FeatureCollection with one Feature per planner: a LineString of its
/// path in `[lon, lat]` (a `null` geometry when it found none), its
/// metrics in the properties.
/// Stops when `budget` is spent (each feature may hold a million points).
pub fn geojson(response: &PlanResponse, budget: &Budget) -> Result<Value, RequestError> {
    if response.grid.georef.is_none() {
        return Err(not_georeferenced("GeoJSON"));
    }
    let features: Vec<Value> = response
        .results
        .iter()
        .map(|r| {
            budget
                .check(0)
                .map_err(|s| RequestError::stopped_in("writing the answer", s))?;
            let path = r.geo.as_ref().map(|g| &g.path_geo[..]).unwrap_or_default();
            let geometry = if path.len() >= 2 {
                json!({
                    "type": "LineString",
                    "coordinates": path.iter().map(|p| [p.lon, p.lat]).collect::<Vec<_>>(),
                })
            } else if let [p] = path {
                // Start and goal in one cell: a single position.
                json!({"type": "Point", "coordinates": [p.lon, p.lat]})
            } else {
                Value::Null
            };
            Ok(json!({"type": "Feature", "geometry": geometry, "properties": properties(r)}))
        })
        .collect::<Result<_, RequestError>>()?;
    Ok(json!({"type": "FeatureCollection", "features": features}))
}

/// A QGroundControl `.plan` mission flying the path of the first planner
/// that found one: one NAV_WAYPOINT (frame 3, altitude relative to home)
/// per waypoint, at `altitude_m` (negative: a depth), home at the first.
/// The no-go zones are its geofence's exclusion polygons, `[lat, lon]`
/// (a fence has no holes: a zone's holes are fenced off with it, so the
/// fence keeps the vehicle out of more than the zones, never less).
pub fn qgc_plan(response: &PlanResponse, altitude_m: f64) -> Result<Value, RequestError> {
    // A depth of 0 comes in as −0: adding +0 makes it the altitude 0.
    let altitude_m = altitude_m + 0.0;
    if response.grid.georef.is_none() {
        return Err(not_georeferenced("A QGroundControl plan"));
    }
    let result = response.results.iter().find(|r| r.found).ok_or_else(|| {
        RequestError::new(
            ErrorKind::InvalidOption,
            "/planners",
            "no planner found a path: there is no mission to write",
        )
    })?;
    let path = result
        .geo
        .as_ref()
        .map(|g| &g.path_geo[..])
        .unwrap_or_default();
    let items: Vec<Value> = path
        .iter()
        .enumerate()
        .map(|(i, p)| {
            json!({
                "type": "SimpleItem",
                "autoContinue": true,
                "command": NAV_WAYPOINT,
                "doJumpId": i + 1,
                "frame": FRAME_GLOBAL_RELATIVE_ALT,
                "params": [0, 0, 0, null, p.lat, p.lon, altitude_m],
                "Altitude": altitude_m,
                "AltitudeMode": 1,
                "AMSLAltAboveTerrain": null,
            })
        })
        .collect();
    Ok(json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "geoFence": {"circles": [], "polygons": fence(&response.fence), "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "version": 2,
            "firmwareType": AUTOPILOT_ARDUPILOT,
            "vehicleType": VEHICLE_SUBMARINE,
            "cruiseSpeed": 1,
            "hoverSpeed": 1,
            "plannedHomePosition": [path[0].lat, path[0].lon, 0],
            "items": items,
        },
    }))
}
