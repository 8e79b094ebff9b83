//! No-go zones in plan requests: a polygon across the direct route, a
//! MultiPolygon in a FeatureCollection, holes, and bad rings.

mod common;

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
