//! Real charts: ETOPO5 bathymetry (tests/data/bathymetry) resampled onto
//! metric grids, routes between lat/lon points checked against the raster
//! read here, the projection against WGS-84 geodesics (geographiclib), and
//! georeferences on plain grids.

use crate::common;

use auv_planner::grid::bathymetry;
use auv_planner::grid::esri::EsriGrid;
use axum::http::{Method, StatusCode};
use common::{assert_conforms, call, post_conforming, test_config};
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::{json, Value};

fn asc(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/data/bathymetry/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// The raster as this test reads it: header, then rows north first.
struct Raster {
    ncols: usize,
    nrows: usize,
    lon0: f64,
    lat0: f64,
    step: f64,
    values: Vec<f64>,
}

impl Raster {
    fn read(name: &str) -> Self {
        let text = asc(name);
        let mut header = std::collections::HashMap::new();
        let mut values = Vec::new();
        for line in text.lines() {
            let words: Vec<&str> = line.split_whitespace().collect();
            match words.first() {
                Some(w) if w.chars().next().unwrap().is_alphabetic() => {
                    header.insert(w.to_lowercase(), words[1].parse::<f64>().unwrap());
                }
                _ => values.extend(words.iter().map(|w| w.parse::<f64>().unwrap())),
            }
        }
        Self {
            ncols: header["ncols"] as usize,
            nrows: header["nrows"] as usize,
            lon0: header["xllcenter"],
            lat0: header["yllcenter"],
            step: header["cellsize"],
            values,
        }
    }

    /// Elevation at (lat, lon), bilinear between the four nodes around it.
    fn elevation(&self, lat: f64, lon: f64) -> f64 {
        let fx = (lon - self.lon0) / self.step;
        let fy = (lat - self.lat0) / self.step;
        assert!(fx >= 0.0 && fy >= 0.0, "({lat}, {lon}) is off the raster");
        let (c, u) = (fx.floor() as usize, fy.floor() as usize);
        assert!(c + 1 < self.ncols && u + 1 < self.nrows);
        let (tx, ty) = (fx - c as f64, fy - u as f64);
        let at = |c: usize, u: usize| self.values[(self.nrows - 1 - u) * self.ncols + c];
        at(c, u) * (1.0 - tx) * (1.0 - ty)
            + at(c + 1, u) * tx * (1.0 - ty)
            + at(c, u + 1) * (1.0 - tx) * ty
            + at(c + 1, u + 1) * tx * ty
    }
}

fn geodesic(a: (f64, f64), b: (f64, f64)) -> f64 {
    let d: f64 = Geodesic::wgs84().inverse(a.0, a.1, b.0, b.1);
    d
}

fn latlon(v: &Value) -> (f64, f64) {
    (v["lat"].as_f64().unwrap(), v["lon"].as_f64().unwrap())
}

/// Every point of a lat/lon polyline, every `step_m` along each leg's
/// geodesic (and the vertices).
fn samples(path: &[(f64, f64)], step_m: f64) -> Vec<(f64, f64)> {
    let g = Geodesic::wgs84();
    let mut out = vec![path[0]];
    for w in path.windows(2) {
        let (s12, azi1, _, _): (f64, f64, f64, f64) = g.inverse(w[0].0, w[0].1, w[1].0, w[1].1);
        let n = (s12 / step_m).ceil() as usize;
        for k in 1..=n {
            let (lat, lon): (f64, f64) = g.direct(w[0].0, w[0].1, azi1, s12 * k as f64 / n as f64);
            out.push((lat, lon));
        }
    }
    out
}

async fn plan(body: Value) -> Value {
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    r.body
}

/// Plans a bathymetry route and checks it against the raster: every
/// planner finds one, every point every 1 km is at least `min_depth_m`
/// deep, and its reported lengths are the geodesic ones.
async fn check_route(
    name: &str,
    min_depth_m: f64,
    resolution_m: Option<f64>,
    from: (f64, f64),
    to: (f64, f64),
    tolerance_m: f64,
) -> Vec<(String, f64, f64)> {
    let mut bathymetry = json!({"esri_ascii": asc(name), "min_depth_m": min_depth_m});
    if let Some(r) = resolution_m {
        bathymetry["resolution_m"] = json!(r);
    }
    let body = plan(json!({
        "grid": {"bathymetry": bathymetry},
        "start": {"lat": from.0, "lon": from.1},
        "goal": {"lat": to.0, "lon": to.1},
        "planners": ["astar", "improved_astar", "theta_star"],
        "options": {"endpoint_tolerance_m": tolerance_m},
    }))
    .await;
    let raster = Raster::read(name);
    let georef = &body["grid"]["georef"];
    assert_eq!(georef["projection"], "transverse_mercator");
    // An endpoint on a free cell plans from its cell's centre (at most half
    // a cell's diagonal away); one on a blocked cell moved at most the
    // tolerance, and says how far, both measured on the ellipsoid.
    let half_diagonal_m = georef["resolution_m"].as_f64().unwrap() / 2f64.sqrt();
    for (given, used) in [(from, &body["start"]), (to, &body["goal"])] {
        let moved = geodesic(given, latlon(used));
        let reported = used["moved_m"].as_f64().unwrap();
        if reported == 0.0 {
            assert!(
                moved <= half_diagonal_m * 1.005,
                "{given:?} → {used}: {moved} m"
            );
        } else {
            assert!(
                moved <= tolerance_m * 1.005,
                "{given:?} → {used}: {moved} m"
            );
            assert!((moved - reported).abs() <= 0.005 * moved, "{used}: {moved}");
        }
    }
    let start = latlon(&body["start"]);
    let goal = latlon(&body["goal"]);
    let great_circle = geodesic(start, goal);
    let mut lengths = Vec::new();
    for result in body["results"].as_array().unwrap() {
        let planner = result["planner"].as_str().unwrap().to_string();
        assert_eq!(result["found"], true, "{planner}: {result:#}");
        let path: Vec<(f64, f64)> = result["path_geo"]
            .as_array()
            .unwrap()
            .iter()
            .map(latlon)
            .collect();
        assert_eq!(path.len(), result["path"].as_array().unwrap().len());
        assert!(geodesic(path[0], start) < 1e-3 && geodesic(*path.last().unwrap(), goal) < 1e-3);
        let points = samples(&path, 1000.0);
        for &(lat, lon) in &points {
            let depth = -raster.elevation(lat, lon);
            assert!(
                depth >= min_depth_m,
                "{planner}: ({lat:.5}, {lon:.5}) is {depth:.1} m deep, under {min_depth_m} m"
            );
        }
        let length: f64 = path.windows(2).map(|w| geodesic(w[0], w[1])).sum();
        let reported = result["geodesic_length_m"].as_f64().unwrap();
        assert!(
            (reported - length).abs() < 1e-6 * length,
            "{reported} vs {length}"
        );
        let gc = result["great_circle_m"].as_f64().unwrap();
        assert!((gc - great_circle).abs() < 1e-6 * great_circle);
        assert!(length >= great_circle - 1e-6);
        // The planar length in the projection is within 0.5 % of the geodesic one.
        let planar = result["metrics"]["path_length_m"].as_f64().unwrap();
        assert!(
            (planar / length - 1.0).abs() < 0.005,
            "{planar} vs {length}"
        );
        eprintln!(
            "{name} {planner}: geodesic {:.1} km, great circle {:.1} km, {} waypoints, {} samples",
            length / 1000.0,
            great_circle / 1000.0,
            path.len(),
            points.len()
        );
        lengths.push((planner, length, great_circle));
    }
    lengths
}

#[tokio::test]
async fn aegean_saronic_gulf_to_heraklion_at_50_m() {
    // The Saronic Gulf point is 5 m deep on this 9 km raster: the start
    // moves to the nearest cell of 50 m, 5.4 km away.
    let lengths = check_route(
        "aegean_etopo5.asc",
        50.0,
        Some(2000.0),
        (37.75, 23.55),
        (35.45, 25.15),
        10_000.0,
    )
    .await;
    assert_eq!(lengths.len(), 3);
}

#[tokio::test]
async fn hawaii_oahu_to_the_big_island_at_200_m() {
    // Off Honolulu to off Kawaihae, at the raster's own cell size.
    check_route(
        "hawaii_etopo5.asc",
        200.0,
        None,
        (21.2, -157.9),
        (19.9, -156.0),
        15_000.0,
    )
    .await;
}

/// A deterministic stream of numbers in [0, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn metric_distances_are_within_half_a_percent_of_geodesics_anywhere() {
    for name in [
        "aegean_etopo5.asc",
        "hawaii_etopo5.asc",
        "monterey_etopo5.asc",
    ] {
        let raster = EsriGrid::parse(&asc(name), 1 << 20).unwrap();
        let b = bathymetry::resample(
            &raster,
            0.0,
            Some(2000.0),
            1 << 22,
            &auv_planner::plan::Budget::unlimited(),
        )
        .unwrap();
        let (w_m, h_m) = (
            f64::from(b.grid.width()) * 2000.0,
            f64::from(b.grid.height()) * 2000.0,
        );
        let mut seed = 7;
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            let a = (lcg(&mut seed) * w_m, lcg(&mut seed) * h_m);
            // Half the pairs short (up to 20 km), half across the map.
            let reach = if i % 2 == 0 { 20_000.0 } else { w_m.max(h_m) };
            let c = (
                (a.0 + (lcg(&mut seed) - 0.5) * reach).clamp(0.0, w_m),
                (a.1 + (lcg(&mut seed) - 0.5) * reach).clamp(0.0, h_m),
            );
            let planar = (a.0 - c.0).hypot(a.1 - c.1);
            if planar < 100.0 {
                continue;
            }
            let pa = b.georef.to_geo(a.0, a.1);
            let pc = b.georef.to_geo(c.0, c.1);
            let d = geodesic((pa.lat_deg, pa.lon_deg), (pc.lat_deg, pc.lon_deg));
            worst = worst.max((planar / d - 1.0).abs());
        }
        eprintln!("{name}: worst distance error {:.3} %", worst * 100.0);
        assert!(worst < 0.005, "{name}: {worst}");
    }
}

#[test]
fn lat_lon_to_cell_and_back_is_within_half_a_cell() {
    let raster = EsriGrid::parse(&asc("aegean_etopo5.asc"), 1 << 20).unwrap();
    let b = bathymetry::resample(
        &raster,
        0.0,
        Some(2000.0),
        1 << 22,
        &auv_planner::plan::Budget::unlimited(),
    )
    .unwrap();
    let mut seed = 11;
    for _ in 0..1000 {
        let lat = 35.1 + lcg(&mut seed) * 5.8;
        let lon = 22.1 + lcg(&mut seed) * 6.3;
        let (x, y) = b
            .georef
            .to_map(auv_planner::grid::geo::LatLon::new(lat, lon));
        let (col, row) = b.frame.cell_of(x, y);
        assert!(b.grid.contains(col, row), "({lat}, {lon})");
        let (cx, cy) = b.frame.point_of(col as u32, row as u32);
        let back = b.georef.to_geo(cx, cy);
        // Half a cell in each axis: at most half the diagonal, on the
        // ellipsoid (the projection's scale error is under 0.5 %).
        let d = geodesic((lat, lon), (back.lat_deg, back.lon_deg));
        assert!(d <= 1000.0 * 2f64.sqrt() * 1.005, "({lat}, {lon}): {d} m");
        // And the position of the centre maps to the same cell.
        let (x2, y2) = b.georef.to_map(back);
        assert_eq!(b.frame.cell_of(x2, y2), (col, row));
    }
}

#[tokio::test]
async fn a_plain_grid_with_a_georef_answers_in_lat_lon() {
    // 40 × 20 cells of 100 m, the south-west corner off Monterey.
    let rows: Vec<String> = (0..20)
        .map(|y| {
            (0..40)
                .map(|x| if x == 20 && y < 15 { '@' } else { '.' })
                .collect()
        })
        .collect();
    let origin = (36.6, -122.2);
    // The start 150 m east and 1050 m north of the corner: cell (1, 9).
    let g = Geodesic::wgs84();
    let (lat1, lon1): (f64, f64) = g.direct(origin.0, origin.1, 0.0, 1050.0);
    let (lat1, lon1): (f64, f64) = g.direct(lat1, lon1, 90.0, 150.0);
    let body = plan(json!({
        "grid": {"rows": rows, "georef": {"origin": {"lat": origin.0, "lon": origin.1}, "resolution_m": 100.0}},
        "start": {"lat": lat1, "lon": lon1},
        "goal": {"x_m": 3950.0, "y_m": 1950.0},
        "planners": ["astar"],
    }))
    .await;
    assert_eq!(body["start"]["x"], 1);
    assert_eq!(body["start"]["y"], 9);
    assert_eq!(
        body["goal"],
        json!({"x": 39, "y": 0, "x_m": 3950.0, "y_m": 1950.0, "lat": body["goal"]["lat"], "lon": body["goal"]["lon"], "moved_m": 0.0})
    );
    let georef = &body["grid"]["georef"];
    assert!((georef["origin"]["lat"].as_f64().unwrap() - origin.0).abs() < 1e-9);
    assert!((georef["origin"]["lon"].as_f64().unwrap() - origin.1).abs() < 1e-9);
    assert_eq!(georef["resolution_m"], 100.0);
    let result = &body["results"][0];
    assert_eq!(result["found"], true);
    // The goal's centre, 3950 m east and 1950 m north, is where the
    // geodesic puts it (to the projection's scale, under 0.01 % here).
    let goal = latlon(result["path_geo"].as_array().unwrap().last().unwrap());
    let d_north = geodesic(origin, (goal.0, origin.1));
    assert!((d_north - 1950.0).abs() < 2.0, "{d_north}");
    let d = geodesic(origin, goal);
    assert!((d - 3950f64.hypot(1950.0)).abs() < 2.0, "{d}");
    // The path goes round the wall's southern end (rows 15..20).
    assert!(result["path"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c["x"] == 20 && c["y"].as_u64().unwrap() >= 15));
}

#[tokio::test]
async fn bad_charts_get_clear_errors_with_pointers() {
    let problem = |body: Value| async move {
        let r = post_conforming("/api/v1/plan", &body).await;
        (
            r.status,
            r.body["pointer"].as_str().unwrap_or_default().to_string(),
            r.body["detail"].as_str().unwrap_or_default().to_string(),
        )
    };
    let aegean = asc("aegean_etopo5.asc");
    let unprocessable = StatusCode::UNPROCESSABLE_ENTITY;
    // lat/lon on a grid without a georeference.
    let (status, pointer, detail) = problem(json!({"grid": {"rows": ["..."]}, "start": {"lat": 1.0, "lon": 2.0}, "goal": {"x": 2, "y": 0}})).await;
    assert_eq!((status, pointer.as_str()), (unprocessable, "/start"));
    assert!(detail.contains("no georeference"), "{detail}");
    // A bathymetry brings its own georeference.
    let (status, pointer, _) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": 50}, "georef": {"origin": {"lat": 1.0, "lon": 2.0}, "resolution_m": 10.0}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!((status, pointer.as_str()), (unprocessable, "/grid/georef"));
    // A resolution_m that disagrees with the bathymetry's.
    let (status, pointer, _) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": 50, "resolution_m": 5000}}, "resolution_m": 2000, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!((status, pointer.as_str()), (unprocessable, "/resolution_m"));
    // A broken raster: the value and where it is.
    let broken = aegean.replacen("-", "x", 1);
    let (status, pointer, detail) = problem(json!({"grid": {"bathymetry": {"esri_ascii": broken, "min_depth_m": 50}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!(
        (status, pointer.as_str()),
        (unprocessable, "/grid/bathymetry/esri_ascii")
    );
    assert!(detail.contains("is not a number"), "{detail}");
    // Cells so small the grid would be huge.
    let (status, pointer, detail) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": 50, "resolution_m": 10}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!(
        (status, pointer.as_str()),
        (unprocessable, "/grid/bathymetry/resolution_m")
    );
    assert!(detail.contains("use larger cells"), "{detail}");
    // A negative depth limit.
    let (status, pointer, _) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": -1}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!(
        (status, pointer.as_str()),
        (unprocessable, "/grid/bathymetry/min_depth_m")
    );
    // Athens is on land: the 422 names the point and the cell.
    let (status, pointer, detail) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": 50}}, "start": {"lat": 37.98, "lon": 23.73}, "goal": {"lat": 35.45, "lon": 25.15}})).await;
    assert_eq!((status, pointer.as_str()), (unprocessable, "/start"));
    assert!(
        detail.starts_with("start (37.980000°, 23.730000°) falls on cell ("),
        "{detail}"
    );
    assert!(detail.ends_with("which is blocked"), "{detail}");
    // A latitude beyond the projection's reach.
    let (status, pointer, _) = problem(json!({"grid": {"rows": ["..."], "georef": {"origin": {"lat": 89.0, "lon": 0.0}, "resolution_m": 1.0}}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}})).await;
    assert_eq!(
        (status, pointer.as_str()),
        (unprocessable, "/grid/georef/origin/lat")
    );
    // A point off the map, in lat/lon.
    let (status, pointer, detail) = problem(json!({"grid": {"bathymetry": {"esri_ascii": aegean, "min_depth_m": 50}}, "start": {"lat": 30.0, "lon": 23.73}, "goal": {"lat": 35.45, "lon": 25.15}})).await;
    assert_eq!((status, pointer.as_str()), (unprocessable, "/start"));
    assert!(detail.contains("is outside the"), "{detail}");
}

fn aegean_request() -> Value {
    json!({
        "grid": {"bathymetry": {"esri_ascii": asc("aegean_etopo5.asc"), "min_depth_m": 50, "resolution_m": 4000}},
        "start": {"lat": 37.75, "lon": 23.55},
        "goal": {"lat": 35.45, "lon": 25.15},
        "planners": ["astar", "improved_astar"],
        "options": {"endpoint_tolerance_m": 10000},
    })
}

#[tokio::test]
async fn geojson_answers_parse_as_line_strings_in_lon_lat_order() {
    let body = aegean_request();
    let plain = plan(body.clone()).await;
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan?format=geojson",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.content_type, "application/geo+json");
    assert_conforms("/api/v1/plan", "post", &r);
    let parsed: geojson::GeoJson = r.body.to_string().parse().expect("valid GeoJSON");
    let geojson::GeoJson::FeatureCollection(fc) = parsed else {
        panic!("not a FeatureCollection");
    };
    assert_eq!(fc.features.len(), 2);
    for (feature, result) in fc.features.iter().zip(plain["results"].as_array().unwrap()) {
        let props = feature.properties.as_ref().unwrap();
        assert_eq!(props["planner"], result["planner"]);
        assert_eq!(
            props["metrics"]["path_length_m"],
            result["metrics"]["path_length_m"]
        );
        assert_eq!(props["geodesic_length_m"], result["geodesic_length_m"]);
        let Some(geojson::Geometry {
            value: geojson::GeometryValue::LineString { coordinates: line },
            ..
        }) = &feature.geometry
        else {
            panic!("not a LineString: {feature:?}");
        };
        let path_geo = result["path_geo"].as_array().unwrap();
        assert_eq!(line.len(), path_geo.len());
        for (position, p) in line.iter().zip(path_geo) {
            // [lon, lat]: here longitudes are 22–28.5 and latitudes 35–41.
            let position = position.as_slice();
            assert_eq!(position.len(), 2);
            assert_eq!(position[0], p["lon"].as_f64().unwrap());
            assert_eq!(position[1], p["lat"].as_f64().unwrap());
            assert!((22.0..28.5).contains(&position[0]) && (35.0..41.0).contains(&position[1]));
        }
    }
    // The same route as a QGroundControl mission over REST, at 25 m depth.
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan?format=qgc&depth_m=25",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.content_type, "application/vnd.qgroundcontrol.plan+json");
    assert_conforms("/api/v1/plan", "post", &r);
    let items = r.body["mission"]["items"].as_array().unwrap();
    let first = plain["results"][0]["path_geo"].as_array().unwrap();
    assert_eq!(items.len(), first.len());
    for (item, p) in items.iter().zip(first) {
        assert_eq!(
            (
                item["params"][4].clone(),
                item["params"][5].clone(),
                item["params"][6].clone()
            ),
            (p["lat"].clone(), p["lon"].clone(), json!(-25.0))
        );
    }
    // Without zones the fence is empty; with them, each zone's outer ring
    // is an exclusion polygon in [lat, lon], its holes fenced off with it.
    assert_eq!(r.body["geoFence"]["polygons"], json!([]));
    let mut fenced = body.clone();
    let outer = [
        [24.0, 36.8],
        [24.4, 36.8],
        [24.4, 37.1],
        [24.0, 37.1],
        [24.0, 36.8],
    ];
    let hole = [
        [24.1, 36.9],
        [24.2, 36.9],
        [24.2, 37.0],
        [24.1, 37.0],
        [24.1, 36.9],
    ];
    let islet = [[25.6, 36.2], [25.8, 36.2], [25.7, 36.4], [25.6, 36.2]];
    fenced["no_go"] = json!({"type": "MultiPolygon", "coordinates": [[outer, hole], [islet]]});
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan?format=qgc",
        Some(&fenced.to_string()),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let lat_lon = |ring: &[[f64; 2]]| -> Vec<[f64; 2]> {
        ring[..ring.len() - 1]
            .iter()
            .map(|[lon, lat]| [*lat, *lon])
            .collect()
    };
    assert_eq!(
        r.body["geoFence"]["polygons"],
        json!([
            {"inclusion": false, "polygon": lat_lon(&outer), "version": 1},
            {"inclusion": false, "polygon": lat_lon(&islet), "version": 1},
        ])
    );
    for (bad, status) in [
        ("format=geojson&depth_m=3", StatusCode::BAD_REQUEST),
        ("depth_m=0", StatusCode::BAD_REQUEST),
        ("format=qgc&depth_m=-1", StatusCode::BAD_REQUEST),
        ("formt=json", StatusCode::BAD_REQUEST),
    ] {
        let r = call(
            test_config(),
            Method::POST,
            &format!("/api/v1/plan?{bad}"),
            Some(&body.to_string()),
        )
        .await;
        assert_conforms("/api/v1/plan", "post", &r);
        assert_eq!(r.status, status, "{bad}");
    }
    // Formats that do not exist, and GeoJSON of a grid not on the Earth.
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan?format=kml",
        Some(&body.to_string()),
    )
    .await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_eq!(r.status, StatusCode::BAD_REQUEST);
    assert!(r.body["detail"].as_str().unwrap().contains("`kml`"));
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan?format=geojson",
        Some(r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}}"#),
    )
    .await;
    assert_conforms("/api/v1/plan", "post", &r);
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(r.body["pointer"], "/grid");
}

#[test]
fn the_command_line_exports_qgc_missions_and_geojson() {
    let map = format!(
        "{}/tests/data/bathymetry/aegean_etopo5.asc",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = |export: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_auv-planner"))
            .args([
                "plan",
                "--map",
                &map,
                "--min-depth-m",
                "50",
                "--resolution-m",
                "4000",
                "--endpoint-tolerance-m",
                "10000",
                "--start-geo=37.75,23.55",
                "--goal-geo=35.45,25.15",
                "--planners",
                "improved_astar",
                "--depth-m",
                "30",
                "--export",
                export,
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<Value>(&out.stdout).unwrap()
    };
    let fc = run("geojson");
    let line = fc["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .clone();
    let plan = run("qgc");
    assert_eq!(plan["fileType"], "Plan");
    let items = plan["mission"]["items"].as_array().unwrap();
    assert_eq!(items.len(), line.len());
    for (i, (item, position)) in items.iter().zip(&line).enumerate() {
        assert_eq!(item["command"], 16, "NAV_WAYPOINT");
        assert_eq!(item["frame"], 3, "global, relative altitude");
        assert_eq!(item["doJumpId"], i + 1);
        // params: hold, acceptance, pass, yaw, lat, lon, altitude.
        assert_eq!(item["params"][4], position[1]);
        assert_eq!(item["params"][5], position[0]);
        assert_eq!(item["params"][6], -30.0);
    }
    assert_eq!(plan["mission"]["plannedHomePosition"][0], line[0][1]);
    // A map with no georeference cannot be exported.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_auv-planner"))
        .args(["plan", "--preset", "paper-20x20", "--export", "qgc"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("no georeference"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[tokio::test]
async fn simulated_trajectories_carry_lat_lon_on_georeferenced_grids() {
    let rows: Vec<String> = (0..30)
        .map(|y| {
            (0..30)
                .map(|x| {
                    if x == 15 && (5..25).contains(&y) {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    let origin = (-33.9, 151.3);
    let body = json!({
        "grid": {"rows": rows, "georef": {"origin": {"lat": origin.0, "lon": origin.1}, "resolution_m": 10.0}},
        "start": {"x": 2, "y": 15},
        "goal": {"x": 27, "y": 15},
        "max_time_s": 600,
    });
    let r = post_conforming("/api/v1/simulate", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.body["reached_goal"], true);
    assert!(r.body["plan"]["path_geo"].is_array());
    let trajectory = r.body["trajectory"].as_array().unwrap();
    assert!(trajectory.len() > 10);
    // Each sample's position, measured from the south-west corner on the
    // ellipsoid, is its simulation position: x east, y down from the
    // northern edge 300 m up.
    for s in trajectory {
        let (x, y) = (s["x_m"].as_f64().unwrap(), s["y_m"].as_f64().unwrap());
        let p = latlon(s);
        let north = geodesic(origin, (p.0, origin.1)) * (p.0 - origin.0).signum();
        let d = geodesic(origin, p);
        assert!((north - (300.0 - y)).abs() < 0.05, "{s}: {north}");
        assert!((d - x.hypot(300.0 - y)).abs() < 0.05, "{s}: {d}");
    }
}

/// Even-odd point-in-polygon, in [lon, lat].
fn inside(ring: &[[f64; 2]], lon: f64, lat: f64) -> bool {
    let mut inside = false;
    for w in ring.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a[1] > lat) != (b[1] > lat) && lon < a[0] + (lat - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            inside = !inside;
        }
    }
    inside
}

#[tokio::test]
async fn a_no_go_zone_across_the_aegean_route_is_gone_around() {
    let direct = plan(aegean_request()).await;
    // A box 0.6° wide astride the direct route's middle, in [lon, lat].
    let ring = [
        [24.0, 36.3],
        [24.7, 36.3],
        [24.7, 36.9],
        [24.0, 36.9],
        [24.0, 36.3],
    ];
    let mut body = aegean_request();
    body["no_go"] = json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "exercise area"},
         "geometry": {"type": "Polygon", "coordinates": [ring]}}]});
    let around = plan(body).await;
    for (before, after) in direct["results"]
        .as_array()
        .unwrap()
        .iter()
        .zip(around["results"].as_array().unwrap())
    {
        let path = |r: &Value| -> Vec<(f64, f64)> {
            r["path_geo"]
                .as_array()
                .unwrap()
                .iter()
                .map(latlon)
                .collect()
        };
        // The direct route crosses the box; the new one never enters it,
        // at its waypoints or anywhere along its legs.
        assert!(samples(&path(before), 1000.0)
            .iter()
            .any(|&(lat, lon)| inside(&ring, lon, lat)));
        for (lat, lon) in samples(&path(after), 1000.0) {
            assert!(
                !inside(&ring, lon, lat),
                "{}: ({lat}, {lon})",
                after["planner"]
            );
        }
        let length = |r: &Value| r["geodesic_length_m"].as_f64().unwrap();
        assert!(length(after) > length(before));
        eprintln!(
            "{}: {:.1} km direct, {:.1} km around the zone",
            after["planner"],
            length(before) / 1000.0,
            length(after) / 1000.0
        );
    }
}

#[tokio::test]
async fn a_decoded_bathymetry_plans_on_the_same_cells_as_its_rows() {
    let bathymetry =
        json!({"esri_ascii": asc("aegean_etopo5.asc"), "min_depth_m": 50, "resolution_m": 4000});
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/grid",
        Some(&json!({"grid": {"bathymetry": bathymetry}}).to_string()),
    )
    .await;
    assert_conforms("/api/v1/grid", "post", &r);
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let decoded = &r.body;
    let (w, h) = (
        decoded["width"].as_u64().unwrap() as usize,
        decoded["height"].as_u64().unwrap() as usize,
    );
    let rows = decoded["rows"].as_array().unwrap();
    assert_eq!(rows.len(), h);
    let depth = decoded["depth_m"].as_array().unwrap();
    assert_eq!(depth.len(), w * h);
    // A free cell's centre is at least 50 m deep; land reads negative.
    for (i, d) in depth.iter().enumerate() {
        let free = rows[i / w].as_str().unwrap().as_bytes()[i % w] == b'.';
        if free {
            assert!(d.as_f64().unwrap() >= 50.0, "cell {i}: {d}");
        }
    }
    // The lattice's last row starts at the grid's south-west corner, the
    // georeference's origin.
    let lattice = &decoded["lattice"];
    let (columns, lattice_rows) = (
        lattice["columns"].as_u64().unwrap() as usize,
        lattice["rows"].as_u64().unwrap() as usize,
    );
    assert_eq!(
        lattice["lat"].as_array().unwrap().len(),
        columns * lattice_rows
    );
    let sw = columns * (lattice_rows - 1);
    assert_eq!(lattice["lat"][sw], decoded["georef"]["origin"]["lat"]);
    assert_eq!(lattice["lon"][sw], decoded["georef"]["origin"]["lon"]);
    // Planning on the decoded rows with the reported georeference gives
    // the cells of planning on the bathymetry itself.
    let georef = &decoded["georef"];
    let ends = json!({"start": {"lat": 37.4, "lon": 24.4}, "goal": {"lat": 35.6, "lon": 26.0}, "planners": ["astar"]});
    let mut direct = ends.clone();
    direct["grid"] = json!({"bathymetry": bathymetry});
    let mut again = ends.clone();
    again["grid"] = json!({"rows": rows, "georef": {"origin": georef["origin"], "resolution_m": georef["resolution_m"], "central_meridian_deg": georef["central_meridian_deg"]}});
    let (a, b) = (plan(direct).await, plan(again).await);
    assert_eq!(a["start"]["x"], b["start"]["x"]);
    assert_eq!(a["start"]["y"], b["start"]["y"]);
    assert_eq!(a["results"][0]["path"], b["results"][0]["path"]);
    let (pa, pb) = (
        latlon(&a["results"][0]["path_geo"][3]),
        latlon(&b["results"][0]["path_geo"][3]),
    );
    assert!(geodesic(pa, pb) < 0.01, "{pa:?} {pb:?}");
}
