//! No-go zones in plan requests: a polygon across the direct route, a
//! MultiPolygon in a FeatureCollection, holes, and bad rings.

use crate::common;

use axum::http::StatusCode;
use common::{post_conforming, Reply};
use serde_json::{json, Value};

/// An open 40 × 20 map at 1 m, start (2, 10) and goal (37, 10): the direct
/// route is the row y_m = 9.5 (east/north of the south-west corner).
async fn plan_with(no_go: Value, planners: &[&str]) -> Reply {
    let rows: Vec<String> = (0..20).map(|_| ".".repeat(40)).collect();
    let body = json!({"grid": {"rows": rows}, "start": {"x": 2, "y": 10}, "goal": {"x": 37, "y": 10},
        "planners": planners, "no_go": no_go});
    let r = post_conforming("/api/v1/plan", &body).await;
    r
}

/// The map-frame rectangle of cell (c, r) on the 20-row map: [c, c+1] × [19 − r, 20 − r].
fn cell_box(c: f64, r: f64) -> (f64, f64, f64, f64) {
    (c, 19.0 - r, c + 1.0, 20.0 - r)
}

#[tokio::test]
async fn a_zone_across_the_route_is_gone_around() {
    // x 15..25 m, y 4..16 m: across the direct route (y 9.5).
    let zone = json!({"type": "Polygon", "coordinates": [[[15.0, 4.0], [25.0, 4.0], [25.0, 16.0], [15.0, 16.0], [15.0, 4.0]]]});
    let r = plan_with(zone, &["astar", "improved_astar", "theta_star"]).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    for result in r.body["results"].as_array().unwrap() {
        assert_eq!(result["found"], true, "{:#}", result);
        // No cell of the route touches the zone's closed rectangle.
        for c in result["raw_path"].as_array().unwrap() {
            let (x0, y0, x1, y1) = cell_box(c["x"].as_f64().unwrap(), c["y"].as_f64().unwrap());
            let touches = x1 >= 15.0 && x0 <= 25.0 && y1 >= 4.0 && y0 <= 16.0;
            assert!(!touches, "{}: cell {c} touches the zone", result["planner"]);
        }
        // No waypoint in metres inside it either, and the route is longer than the direct 35 m.
        for p in result["path_m"].as_array().unwrap() {
            let (x, y) = (p["x_m"].as_f64().unwrap(), p["y_m"].as_f64().unwrap());
            assert!(
                !(15.0..=25.0).contains(&x) || !(4.0..=16.0).contains(&y),
                "{p}"
            );
        }
        assert!(result["metrics"]["path_length_m"].as_f64().unwrap() > 36.0);
    }
}

#[tokio::test]
async fn holes_are_honoured_and_collections_read() {
    // A ring round the start with a hole holding it: nothing leaves the hole.
    let zone = json!({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "fence"},
    "geometry": {"type": "MultiPolygon", "coordinates": [[
        [[0.0, 5.0], [6.0, 5.0], [6.0, 14.0], [0.0, 14.0], [0.0, 5.0]],
        [[1.5, 6.5], [4.5, 6.5], [4.5, 12.5], [1.5, 12.5], [1.5, 6.5]]
    ]]}}]});
    let r = plan_with(zone, &["astar"]).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let result = &r.body["results"][0];
    assert_eq!(result["found"], false);
    assert_eq!(result["no_path"]["reason"], "unreachable");
    // The same ring without its hole covers the start: refused at /start.
    let zone = json!({"type": "Polygon", "coordinates": [[[0.0, 5.0], [6.0, 5.0], [6.0, 14.0], [0.0, 14.0], [0.0, 5.0]]]});
    let r = plan_with(zone, &["astar"]).await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start"))
    );
}

#[tokio::test]
async fn bad_rings_are_pointed_at() {
    for (zone, pointer) in [
        (
            json!({"type": "Polygon", "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]]}),
            "/no_go/coordinates/0",
        ),
        (
            json!({"type": "Polygon", "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]]}),
            "/no_go/coordinates/0",
        ),
        (
            json!({"type": "MultiPolygon", "coordinates": [[[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]], []]}),
            "/no_go/coordinates/1",
        ),
    ] {
        let r = plan_with(zone, &["astar"]).await;
        assert_eq!(
            (r.status, r.body["pointer"].as_str()),
            (StatusCode::UNPROCESSABLE_ENTITY, Some(pointer)),
            "{:#}",
            r.body
        );
    }
    // Other geometries, and a `type` that is not a string (serde would take
    // a variant's index), are refused at the zone.
    for zone in [
        json!({"type": "Point", "coordinates": [1.0, 1.0]}),
        json!({"type": 0, "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]}),
        json!({"type": "FeatureCollection", "features": [{"type": "Feature", "geometry":
            {"type": 0, "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]}}]}),
    ] {
        let r = plan_with(zone.clone(), &["astar"]).await;
        assert!(
            [StatusCode::BAD_REQUEST, StatusCode::UNPROCESSABLE_ENTITY].contains(&r.status),
            "{zone}: {:#}",
            r.body
        );
        assert!(
            r.body["pointer"].as_str().unwrap().starts_with("/no_go"),
            "{:#}",
            r.body
        );
    }
}

#[tokio::test]
async fn a_simulated_vehicle_keeps_its_hull_out_of_a_zone() {
    // The same open map and zone as above, x 15..25 m, y 4..16 m (map
    // frame, y north: rows 4..16 from the top of the 20-row map).
    let rows: Vec<String> = (0..20).map(|_| ".".repeat(40)).collect();
    let zone = json!({"type": "Polygon", "coordinates": [[[15.0, 4.0], [25.0, 4.0], [25.0, 16.0], [15.0, 16.0], [15.0, 4.0]]]});
    let body = json!({"grid": {"rows": rows}, "start": {"x": 2, "y": 10}, "goal": {"x": 37, "y": 10},
        "no_go": zone, "max_time_s": 300});
    let r = post_conforming("/api/v1/simulate", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.body["reached_goal"], true);
    let radius_m = r.body["parameters"]["vehicle"]["radius_m"]
        .as_f64()
        .unwrap();
    // Simulation positions run down the rows: map y = 20 − y_m.
    for s in r.body["trajectory"].as_array().unwrap() {
        let (x, y) = (
            s["x_m"].as_f64().unwrap(),
            20.0 - s["y_m"].as_f64().unwrap(),
        );
        let dx = (15.0 - x).max(x - 25.0).max(0.0);
        let dy = (4.0 - y).max(y - 16.0).max(0.0);
        assert!(
            dx.hypot(dy) >= radius_m,
            "the hull at ({x:.2}, {y:.2}) reaches into the zone"
        );
    }
}

/// A 200 × 100 map of 200 m cells whose south-west corner is at
/// (36.40°, −0.22°): 40 km east to west, 20 km south to north.
fn georeferenced(no_go: Value, start: Value, goal: Value) -> Value {
    let rows: Vec<String> = (0..100).map(|_| ".".repeat(200)).collect();
    json!({"grid": {"rows": rows, "georef": {"origin": {"lat": 36.40, "lon": -0.22}, "resolution_m": 200}},
        "start": start, "goal": goal, "planners": ["astar"], "no_go": no_go})
}

#[tokio::test]
async fn a_strip_ten_degrees_wide_is_drawn_straight_in_lon_lat() {
    use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
    // Latitudes 36.5…36.7 from 5° W to 5° E. Drawn straight in the map's
    // projection, its edges' chords lie 11 km north of their parallels and
    // the strip misses the map; straight in lon/lat (RFC 7946) it covers
    // the map's rows north of 36.5°.
    let strip = json!({"type": "Polygon", "coordinates": [[[-5.0, 36.5], [5.0, 36.5], [5.0, 36.7], [-5.0, 36.7], [-5.0, 36.5]]]});
    let south = json!({"lat": 36.45, "lon": -0.15});
    let r = post_conforming(
        "/api/v1/plan",
        &georeferenced(
            strip.clone(),
            south.clone(),
            json!({"lat": 36.45, "lon": 0.15}),
        ),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    // The share of the map north of 36.5°, by geodesics on the central
    // meridian: from the south edge 20 km north, and from 36.5° to there.
    let g = Geodesic::wgs84();
    let meridian = r.body["grid"]["georef"]["central_meridian_deg"]
        .as_f64()
        .unwrap();
    let (north_lat, _) = g.direct(36.40, meridian, 0.0, 20_000.0);
    let north_of_strip_m: f64 = g.inverse(36.5, meridian, north_lat, meridian);
    let expected = north_of_strip_m / 20_000.0;
    let rate = r.body["grid"]["obstacle_rate"].as_f64().unwrap();
    eprintln!("obstacle rate {rate:.4}, expected {expected:.4} (one row is 0.01)");
    // Within a row and a half: the row the 36.5° line crosses is touched.
    assert!(
        (rate - expected).abs() <= 0.015,
        "{rate} against {expected}"
    );
    // The route south of the strip stays south of 36.5°.
    for p in r.body["results"][0]["path_geo"].as_array().unwrap() {
        assert!(p["lat"].as_f64().unwrap() < 36.5, "{p}");
    }
    // A start inside the strip is on a blocked cell.
    let r = post_conforming(
        "/api/v1/plan",
        &georeferenced(strip, json!({"lat": 36.52, "lon": -0.15}), south),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start")),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn a_zone_round_the_world_blocks_the_whole_map() {
    let world = json!({"type": "Polygon", "coordinates": [[[-180.0, -80.0], [180.0, -80.0], [180.0, 80.0], [-180.0, 80.0], [-180.0, -80.0]]]});
    let r = post_conforming(
        "/api/v1/plan",
        &georeferenced(world, json!({"x": 5, "y": 5}), json!({"x": 190, "y": 90})),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start")),
        "{:#}",
        r.body
    );
    assert!(
        r.body["detail"].as_str().unwrap().contains("blocked"),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn rings_that_are_not_polygons_are_pointed_at() {
    let square = [
        [0.0, 0.0],
        [10.0, 0.0],
        [10.0, 10.0],
        [0.0, 10.0],
        [0.0, 0.0],
    ];
    for (zone, pointer, says) in [
        // A hole outside its shell.
        (
            json!({"type": "Polygon", "coordinates": [square, [[20.0, 2.0], [22.0, 2.0], [22.0, 4.0], [20.0, 2.0]]]}),
            "/no_go/coordinates/1",
            "hole 1 lies outside the outer ring",
        ),
        // A shell that crosses itself (a bow tie): edges 0 and 2.
        (
            json!({"type": "Polygon", "coordinates": [[[0.0, 0.0], [8.0, 8.0], [8.0, 0.0], [0.0, 8.0], [0.0, 0.0]]]}),
            "/no_go/coordinates/0/0",
            "ring 0 crosses itself (edges 0 and 2)",
        ),
        // A hole across its shell, in a MultiPolygon's second polygon.
        (
            json!({"type": "MultiPolygon", "coordinates": [[square], [square, [[8.0, 4.0], [12.0, 4.0], [12.0, 6.0], [8.0, 6.0], [8.0, 4.0]]]]}),
            "/no_go/coordinates/1/0/1",
            "ring 0 crosses ring 1",
        ),
    ] {
        let r = plan_with(zone, &["astar"]).await;
        assert_eq!(
            (r.status, r.body["pointer"].as_str()),
            (StatusCode::UNPROCESSABLE_ENTITY, Some(pointer)),
            "{:#}",
            r.body
        );
        assert!(
            r.body["detail"].as_str().unwrap().contains(says),
            "{:#}",
            r.body
        );
    }
}

#[tokio::test]
async fn an_edge_across_the_antimeridian_is_refused_and_a_map_across_it_sees_both_sides() {
    // 179° E to 179° W: straight in lon/lat that runs the long way round.
    let across = json!({"type": "Polygon", "coordinates": [[[179.0, 36.0], [-179.0, 36.0], [-179.0, 37.0], [179.0, 37.0], [179.0, 36.0]]]});
    let r = post_conforming(
        "/api/v1/plan",
        &georeferenced(across, json!({"x": 5, "y": 5}), json!({"x": 190, "y": 90})),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("/no_go/coordinates/0/1")
        ),
        "{:#}",
        r.body
    );
    assert!(
        r.body["detail"].as_str().unwrap().contains("antimeridian"),
        "{:#}",
        r.body
    );
    // A map from 179.9° E across the antimeridian, and a zone just east of
    // it given in western longitudes: its cells east of 180° are blocked.
    let rows: Vec<String> = (0..20).map(|_| ".".repeat(100)).collect();
    let east = json!({"type": "Polygon", "coordinates": [[[-179.98, 36.0], [-179.9, 36.0], [-179.9, 37.0], [-179.98, 37.0], [-179.98, 36.0]]]});
    let body = json!({"grid": {"rows": rows, "georef": {"origin": {"lat": 36.5, "lon": 179.9}, "resolution_m": 200}},
        "start": {"x": 2, "y": 10}, "goal": {"x": 30, "y": 10}, "planners": ["astar"], "no_go": east});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    // 100 cells of 200 m span 0.224° of longitude at 36.5°: 179.9°…180.124°
    // (−179.876°). The zone covers −179.98°…−179.9° (180.02°…180.1°): about
    // 7.2 km of the 20 km, every row.
    let rate = r.body["grid"]["obstacle_rate"].as_f64().unwrap();
    assert!((0.34..0.40).contains(&rate), "{rate}");
}
