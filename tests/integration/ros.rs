//! ROS `map_server` maps (Nav2's depot and tb3_sandbox, in tests/data/ros):
//! chosen pixels against Nav2's rules worked out here, planning between
//! map-frame points over REST and the command line, and points that fall
//! on occupied cells.

use crate::common;

use std::path::PathBuf;
use std::process::Command;

use auv_planner::grid::ros::RosMap;
use axum::http::{Method, StatusCode};
use base64::Engine as _;
use common::{call, post_conforming, test_config};
use serde_json::{json, Value};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ros")
        .join(name)
}

/// A binary PGM read here, independently of the loader: (width, height, pixels).
fn read_pgm(name: &str) -> (usize, usize, Vec<u8>) {
    let bytes = std::fs::read(data(name)).unwrap();
    let mut fields = Vec::new();
    let mut at = 2;
    while fields.len() < 3 {
        while bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if bytes[at] == b'#' {
            // A comment runs to the end of its line.
            while bytes[at] != b'\n' {
                at += 1;
            }
            continue;
        }
        let start = at;
        while bytes[at].is_ascii_digit() {
            at += 1;
        }
        fields.push(
            std::str::from_utf8(&bytes[start..at])
                .unwrap()
                .parse::<usize>()
                .unwrap(),
        );
    }
    assert_eq!(fields[2], 255);
    let (w, h) = (fields[0], fields[1]);
    (w, h, bytes[at + 1..at + 1 + w * h].to_vec())
}

/// Nav2's trinary rule for a grey pixel, negate 0: p = 1 − v/255.
fn trinary(v: u8, occupied: f64, free: f64) -> i8 {
    let p = 1.0 - f64::from(v) / 255.0;
    if p > occupied {
        100
    } else if p < free {
        0
    } else {
        -1
    }
}

fn load(map: &str) -> RosMap {
    let yaml = std::fs::read_to_string(data(&format!("{map}.yaml"))).unwrap();
    let image = std::fs::read(data(&format!("{map}.pgm"))).unwrap();
    RosMap::load(&yaml, &image, u64::MAX).unwrap()
}

#[test]
fn chosen_pixels_of_both_maps_follow_nav2() {
    for (map, free_thresh, sizes) in [
        ("depot", 0.25, (604, 307)),
        ("tb3_sandbox", 0.196, (384, 384)),
    ] {
        let m = load(map);
        let (w, h, pixels) = read_pgm(&format!("{map}.pgm"));
        assert_eq!((m.width as usize, m.height as usize), (w, h));
        assert_eq!((w, h), sizes);
        // The first pixel of each of map_saver's three values, and the corners.
        let mut chosen: Vec<usize> = [0u8, 254, 205]
            .iter()
            .filter_map(|v| pixels.iter().position(|p| p == v))
            .collect();
        chosen.extend([0, w - 1, (h - 1) * w, w * h - 1]);
        assert!(chosen.len() >= 6, "{map}: {chosen:?}");
        for i in chosen {
            let v = pixels[i];
            assert_eq!(
                m.occupancy[i],
                trinary(v, 0.65, free_thresh),
                "{map}: pixel {} of row {} is {v}",
                i % w,
                i / w
            );
        }
        // 205, map_saver's unknown: p = 1 − 205/255 = 0.19608. Below depot's
        // 0.25 it is free; above the sandbox's 0.196 it stays unknown.
        let at = pixels.iter().position(|&p| p == 205).unwrap();
        assert_eq!(m.occupancy[at], if map == "depot" { 0 } else { -1 });
        // Every pixel, by the same rule.
        let wrong = pixels
            .iter()
            .zip(&m.occupancy)
            .filter(|(&v, &o)| trinary(v, 0.65, free_thresh) != o)
            .count();
        assert_eq!(wrong, 0, "{map}");
    }
}

/// The map-frame point (m) of a grid cell of the sandbox (origin −10, −10,
/// 0.05 m, 384 rows), by hand.
fn sandbox_point(col: usize, row: usize) -> (f64, f64) {
    (
        -10.0 + (col as f64 + 0.5) * 0.05,
        -10.0 + ((383 - row) as f64 + 0.5) * 0.05,
    )
}

/// Two free cells of the sandbox far apart, each with free neighbours.
fn sandbox_endpoints() -> ((usize, usize), (usize, usize)) {
    let (w, h, pixels) = read_pgm("tb3_sandbox.pgm");
    let open = |c: usize, r: usize| {
        (r.saturating_sub(2)..=(r + 2).min(h - 1))
            .all(|y| (c.saturating_sub(2)..=(c + 2).min(w - 1)).all(|x| pixels[y * w + x] == 254))
    };
    let cells: Vec<(usize, usize)> = (0..h)
        .flat_map(|r| (0..w).map(move |c| (c, r)))
        .filter(|&(c, r)| open(c, r))
        .collect();
    let first = cells[cells.len() / 10];
    let last = cells[cells.len() * 9 / 10];
    (first, last)
}

fn ros_body(start: Value, goal: Value) -> Value {
    let yaml = std::fs::read_to_string(data("tb3_sandbox.yaml")).unwrap();
    let image = base64::engine::general_purpose::STANDARD
        .encode(std::fs::read(data("tb3_sandbox.pgm")).unwrap());
    json!({"grid": {"ros_map": {"yaml": yaml, "image_base64": image}}, "start": start, "goal": goal, "planners": ["astar"]})
}

#[tokio::test]
async fn plans_between_map_frame_points_over_rest() {
    let ((sc, sr), (gc, gr)) = sandbox_endpoints();
    let ((sx, sy), (gx, gy)) = (sandbox_point(sc, sr), sandbox_point(gc, gr));
    // A point a little off the centre falls in the same cell.
    let body = ros_body(
        json!({"x_m": sx + 0.01, "y_m": sy - 0.02}),
        json!({"x_m": gx, "y_m": gy}),
    );
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let result = &r.body["results"][0];
    assert_eq!(result["found"], true, "{:#}", result);
    assert_eq!(result["path"][0], json!({"x": sc, "y": sr}));
    let path = result["path"].as_array().unwrap();
    assert_eq!(path.last().unwrap(), &json!({"x": gc, "y": gr}));
    let path_m = result["path_m"].as_array().unwrap();
    assert_eq!(path_m.len(), path.len());
    let point = |v: &Value| (v["x_m"].as_f64().unwrap(), v["y_m"].as_f64().unwrap());
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    assert!(close(point(&path_m[0]), (sx, sy)), "{:?}", path_m[0]);
    assert!(close(point(path_m.last().unwrap()), (gx, gy)));
    // Every waypoint in metres is its cell's centre in the map frame.
    for (c, m) in path.iter().zip(path_m) {
        let cell = (
            c["x"].as_u64().unwrap() as usize,
            c["y"].as_u64().unwrap() as usize,
        );
        assert!(close(point(m), sandbox_point(cell.0, cell.1)), "{c} {m}");
    }
    // The resolution is the YAML's: metres are cells × 0.05.
    assert!(
        (result["metrics"]["raw_path_length_m"].as_f64().unwrap()
            - 0.05
                * auv_planner::plan::metrics::path_length_cells(
                    &path
                        .iter()
                        .map(|c| auv_planner::grid::Cell::new(
                            c["x"].as_u64().unwrap() as u32,
                            c["y"].as_u64().unwrap() as u32
                        ))
                        .collect::<Vec<_>>()
                ))
        .abs()
            < 1e-9
    );
}

#[tokio::test]
async fn a_point_on_an_occupied_cell_is_refused_with_a_pointer() {
    let (w, _, pixels) = read_pgm("tb3_sandbox.pgm");
    let occupied = pixels.iter().position(|&p| p == 0).unwrap();
    let (col, row) = (occupied % w, occupied / w);
    let (x, y) = sandbox_point(col, row);
    let ((sc, sr), _) = sandbox_endpoints();
    let body = ros_body(json!({"x": sc, "y": sr}), json!({"x_m": x, "y_m": y}));
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{:#}", r.body);
    assert_eq!(r.body["pointer"], "/goal");
    assert_eq!(
        r.body["detail"],
        format!("goal ({x} m, {y} m) falls on cell ({col}, {row}), which is blocked")
    );
    // Outside the map, and a mix of the two forms.
    let body = ros_body(json!({"x_m": -50.0, "y_m": 0.0}), json!({"x": sc, "y": sr}));
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start"))
    );
    assert!(
        r.body["detail"].as_str().unwrap()
            == "start (-50 m, 0 m) is outside the map: it lies at (-50.000 m, 0.000 m) in the \
                map frame, and the 384×384 grid covers x_m -10.000…9.200 and y_m -10.000…9.200",
        "{:#}",
        r.body
    );
    let body = ros_body(json!({"x": 1, "y_m": 0.0}), json!({"x": sc, "y": sr}));
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start"))
    );
    // A resolution other than the YAML's.
    let mut body = ros_body(json!({"x": sc, "y": sr}), json!({"x": sc, "y": sr}));
    body["resolution_m"] = json!(0.1);
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/resolution_m"))
    );
    // A broken YAML and image are pointed at.
    let mut body = ros_body(json!({"x": sc, "y": sr}), json!({"x": sc, "y": sr}));
    body["grid"]["ros_map"]["yaml"] = json!("image: x.pgm\nresolution: 0.05\norigin: [0, 0, 1.57]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n");
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/grid/ros_map/yaml"))
    );
    assert!(r.body["detail"]
        .as_str()
        .unwrap()
        .contains("yaw 1.57 is not supported"));
    body["grid"]["ros_map"]["yaml"] =
        json!(std::fs::read_to_string(data("tb3_sandbox.yaml")).unwrap());
    body["grid"]["ros_map"]["image_base64"] = json!("not base64!");
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/plan",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("/grid/ros_map/image_base64")
        )
    );
}

#[test]
fn the_command_line_plans_a_ros_map_between_map_frame_points() {
    let ((sc, sr), (gc, gr)) = sandbox_endpoints();
    let ((sx, sy), (gx, gy)) = (sandbox_point(sc, sr), sandbox_point(gc, gr));
    let out = Command::new(env!("CARGO_BIN_EXE_auv-planner"))
        .arg("plan")
        .arg("--map")
        .arg(data("tb3_sandbox.yaml"))
        .arg(format!("--start-m={sx},{sy}"))
        .arg(format!("--goal-m={gx},{gy}"))
        .args(["--planners", "jps"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let result = &v["results"][0];
    assert_eq!(result["found"], true);
    assert_eq!(result["path"][0], json!({"x": sc, "y": sr}));
    assert_eq!(
        result["path"].as_array().unwrap().last().unwrap(),
        &json!({"x": gc, "y": gr})
    );
    assert_eq!(
        (v["grid"]["width"].as_u64(), v["grid"]["height"].as_u64()),
        (Some(384), Some(384))
    );
    // An occupied goal: the error names the point and the cell.
    let (w, _, pixels) = read_pgm("tb3_sandbox.pgm");
    let occupied = pixels.iter().position(|&p| p == 0).unwrap();
    let (x, y) = sandbox_point(occupied % w, occupied / w);
    let out = Command::new(env!("CARGO_BIN_EXE_auv-planner"))
        .arg("plan")
        .arg("--map")
        .arg(data("tb3_sandbox.yaml"))
        .arg(format!("--start-m={sx},{sy}"))
        .arg(format!("--goal-m={x},{y}"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("which is blocked (at /goal)"), "{err}");
}
