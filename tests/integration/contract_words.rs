//! Bad input answered in the contract's words: frames within bounds, query
//! strings read as URLs are, one status for one parameter, no Rust type
//! names in a detail, no `-0.0` in a mission, no speed that makes times
//! meaningless.

use crate::common;

use axum::http::{Method, StatusCode};
use common::{call, post_conforming, test_config};
use serde_json::{json, Value};

/// A 4 × 4 ROS map of free pixels with this YAML origin and resolution.
fn ros_map(origin: &str, resolution: &str) -> Value {
    use base64::Engine as _;
    let mut png_bytes = Vec::new();
    {
        let mut e = png::Encoder::new(&mut png_bytes, 4, 4);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Eight);
        e.write_header()
            .unwrap()
            .write_image_data(&[254; 16])
            .unwrap();
    }
    let yaml = format!(
        "image: m.png\nresolution: {resolution}\norigin: {origin}\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
    );
    json!({"yaml": yaml, "image_base64": base64::engine::general_purpose::STANDARD.encode(&png_bytes)})
}

/// Words a detail must not hold: Rust's own names for its types.
const RUST_WORDS: [&str; 12] = [
    "i64", "u64", "u32", "i32", "u8", "u16", "u128", "f64", "usize", "untagged", "enum ", "struct ",
];

fn assert_plain(detail: &str) {
    for word in RUST_WORDS {
        assert!(!detail.contains(word), "`{word}` in {detail:?}");
    }
}

#[tokio::test]
async fn far_and_huge_frames_are_refused_at_the_yaml() {
    for (origin, resolution, says) in [
        ("[1e15, 1e15, 0]", "0.05", "x and y within ±10000000 m"),
        (
            "[1.7e308, 1.7e308, 0]",
            "0.05",
            "x and y within ±10000000 m",
        ),
        ("[.inf, 0, 0]", "0.05", "finite numbers"),
        (
            "[0, 0, 0]",
            "1e307",
            "resolution must be a number of metres within 0.001..=10000",
        ),
        (
            "[0, 0, 0]",
            "1e-9",
            "resolution must be a number of metres within 0.001..=10000",
        ),
    ] {
        let body = json!({"grid": {"ros_map": ros_map(origin, resolution)},
            "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 3}});
        let r = post_conforming("/api/v1/plan", &body).await;
        assert_eq!(
            (r.status, r.body["pointer"].as_str()),
            (StatusCode::UNPROCESSABLE_ENTITY, Some("/grid/ros_map/yaml")),
            "{origin} {resolution}: {:#}",
            r.body
        );
        let detail = r.body["detail"].as_str().unwrap();
        assert!(detail.contains(says), "{detail}");
        assert_plain(detail);
    }
    // A map wider than 1200 km: 4 pixels of 10 km are fine, and the
    // pixel count of a wider one is named with the span.
    let body = json!({"grid": {"ros_map": ros_map("[0, 0, 0]", "10000")},
        "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 3}});
    assert_eq!(
        post_conforming("/api/v1/plan", &body).await.status,
        StatusCode::OK
    );
}

#[tokio::test]
async fn a_point_off_the_map_is_named_in_the_maps_metres() {
    // A ROS map at origin (1000, -2000), 4 cells of 0.5 m: x_m 1000…1002.
    let grid = json!({"ros_map": ros_map("[1000, -2000, 0]", "0.5")});
    let body =
        json!({"grid": grid, "start": {"x_m": 5000.25, "y_m": -1999.0}, "goal": {"x": 3, "y": 3}});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start")),
        "{:#}",
        r.body
    );
    assert_eq!(
        r.body["detail"],
        "start (5000.25 m, -1999 m) is outside the map: it lies at (5000.250 m, -1999.000 m) in \
         the map frame, and the 4×4 grid covers x_m 1000.000…1002.000 and y_m -2000.000…-1998.000"
    );
    // A position on the far side of the Earth from a georeferenced map.
    let rows = vec!["....", "....", "...."];
    let body = json!({"grid": {"rows": rows, "georef": {"origin": {"lat": 36.6, "lon": 0.0}, "resolution_m": 10}},
        "start": {"lat": -36.6, "lon": 180.0}, "goal": {"x": 3, "y": 2}});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(
        (r.status, r.body["pointer"].as_str()),
        (StatusCode::UNPROCESSABLE_ENTITY, Some("/start")),
        "{:#}",
        r.body
    );
    let detail = r.body["detail"].as_str().unwrap();
    assert!(
        detail.contains("outside the map") || detail.contains("too far from the map"),
        "{detail}"
    );
}

#[tokio::test]
async fn query_strings_are_decoded_and_a_repeated_parameter_is_refused() {
    let body = json!({"grid": {"rows": ["....", "....", "...."], "georef": {"origin": {"lat": 36.6, "lon": 0.0}, "resolution_m": 10}},
        "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 2}})
    .to_string();
    let post = |query: &'static str| {
        let body = body.clone();
        async move {
            call(
                test_config(),
                Method::POST,
                &format!("/api/v1/plan?{query}"),
                Some(&body),
            )
            .await
        }
    };
    // Percent-encoded names and values read as their letters.
    let r = post("%66ormat=qg%63&depth_m=2%2E5").await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.body["mission"]["items"][0]["params"][6], json!(-2.5));
    for (query, says) in [
        ("format=json&format=qgc", "`format` is given more than once"),
        (
            "format=qgc&depth_m=1&depth_m=2",
            "`depth_m` is given more than once",
        ),
        (
            "format=qgc&depth_m=-5",
            "depth_m must be a number of metres within 0..=12000",
        ),
        (
            "depth_m=-5",
            "depth_m must be a number of metres within 0..=12000",
        ),
        ("depth_m=5", "depth_m is read with format=qgc only"),
    ] {
        let r = post(query).await;
        assert_eq!(r.status, StatusCode::BAD_REQUEST, "{query}: {:#}", r.body);
        assert_eq!(r.body["type"], "urn:auv-planner:problem:bad-query");
        assert!(
            r.body["detail"].as_str().unwrap().contains(says),
            "{query}: {:#}",
            r.body
        );
    }
    // At depth 0 the altitude is 0, never -0.
    let raw = {
        let app = auv_planner::api::router(auv_planner::api::AppState::new(test_config()));
        let req = axum::http::Request::builder()
            .method(Method::POST)
            .uri("/api/v1/plan?format=qgc")
            .header("content-type", "application/json")
            .body(axum::body::Body::from(body.clone()))
            .unwrap();
        let res = tower::ServiceExt::oneshot(app, req).await.unwrap();
        let bytes = http_body_util::BodyExt::collect(res.into_body())
            .await
            .unwrap()
            .to_bytes();
        String::from_utf8(bytes.to_vec()).unwrap()
    };
    assert!(!raw.contains("-0.0"), "{raw}");
    assert!(raw.contains("\"Altitude\":0.0"), "{raw}");
}

#[tokio::test]
async fn details_speak_the_contracts_words() {
    for (body, pointer) in [
        // Cell numbers too large for a cell, and a side that is not whole.
        (
            r#"{"grid": {"rows": ["...."]}, "start": {"x": 1e20, "y": 0}, "goal": {"x": 3, "y": 0}}"#,
            "/start/x",
        ),
        (
            r#"{"grid": {"rows": ["...."]}, "start": {"x": 18446744073709551616, "y": 0}, "goal": {"x": 3, "y": 0}}"#,
            "/start/x",
        ),
        (
            r#"{"grid": {"occupancy": {"width": 1, "height": 1.5, "data": [0]}}, "start": {"x": 0, "y": 0}, "goal": {"x": 0, "y": 0}}"#,
            "/grid/occupancy/height",
        ),
        (
            r#"{"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0}, "options": {"smoothing": 3}}"#,
            "/options/smoothing",
        ),
    ] {
        let r = call(test_config(), Method::POST, "/api/v1/plan", Some(body)).await;
        assert_eq!(
            r.status,
            StatusCode::UNPROCESSABLE_ENTITY,
            "{body}: {:#}",
            r.body
        );
        assert_eq!(r.body["pointer"], pointer, "{:#}", r.body);
        eprintln!("{}", r.body["detail"]);
        assert_plain(r.body["detail"].as_str().unwrap());
    }
    // A YAML flag that is not one.
    let mut map = ros_map("[0, 0, 0]", "0.05");
    map["yaml"] = json!(map["yaml"]
        .as_str()
        .unwrap()
        .replace("negate: 0", "negate: maybe"));
    let body =
        json!({"grid": {"ros_map": map}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 3}});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::UNPROCESSABLE_ENTITY, "{:#}", r.body);
    let detail = r.body["detail"].as_str().unwrap();
    assert!(
        detail.contains("negate must be 0, 1, true or false, got `maybe`"),
        "{detail}"
    );
    assert_plain(detail);
    // A zone's `type` that is not a string is a wrong shape, not bad JSON.
    let body = json!({"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0},
        "no_go": {"type": 0, "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]}});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(
        (
            r.status,
            r.body["type"].as_str(),
            r.body["pointer"].as_str()
        ),
        (
            StatusCode::UNPROCESSABLE_ENTITY,
            Some("urn:auv-planner:problem:invalid-body"),
            Some("/no_go/type")
        ),
        "{:#}",
        r.body
    );
}

#[tokio::test]
async fn a_speed_that_makes_times_meaningless_is_refused_at_the_option() {
    for speed in [1e-300, 0.009, 0.0] {
        let body = json!({"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0},
            "options": {"cruise_speed_mps": speed}});
        let r = post_conforming("/api/v1/plan", &body).await;
        assert_eq!(
            (r.status, r.body["pointer"].as_str()),
            (
                StatusCode::UNPROCESSABLE_ENTITY,
                Some("/options/cruise_speed_mps")
            ),
            "{speed}: {:#}",
            r.body
        );
    }
    // The slowest allowed gives a finite time: 3 m at 1 cm/s.
    let body = json!({"grid": {"rows": ["...."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 3, "y": 0},
        "planners": ["astar"], "options": {"cruise_speed_mps": 0.01}});
    let r = post_conforming("/api/v1/plan", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let t = r.body["results"][0]["metrics"]["travel_time_s"]
        .as_f64()
        .unwrap();
    assert!((t - 300.0).abs() < 1e-9, "{t}");
}

/// Sends `request` on a fresh connection and reads the whole answer.
async fn raw_exchange(addr: std::net::SocketAddr, request: &[u8]) -> String {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    // The server may answer and close before it has read all of it.
    let _ = s.write_all(request).await;
    let mut out = Vec::new();
    let _ = tokio::time::timeout(std::time::Duration::from_secs(10), s.read_to_end(&mut out)).await;
    String::from_utf8_lossy(&out).to_string()
}

#[tokio::test]
async fn requests_the_http_layer_cannot_read_get_problem_documents() {
    let server = common::start_server(test_config()).await;
    for (request, status, kind) in [
        (
            format!(
                "GET /healthz?{} HTTP/1.1\r\nhost: x\r\n\r\n",
                "a".repeat(100_000)
            ),
            414,
            "uri-too-long",
        ),
        ("NOT HTTP AT ALL\r\n\r\n".to_string(), 400, "bad-request"),
    ] {
        let answer = raw_exchange(server.addr, request.as_bytes()).await;
        let (head, body) = answer.split_once("\r\n\r\n").expect("a head and a body");
        assert!(head.starts_with(&format!("HTTP/1.1 {status} ")), "{head}");
        assert!(
            head.contains("content-type: application/problem+json"),
            "{head}"
        );
        let problem: Value = serde_json::from_str(body).unwrap();
        assert_eq!(problem["type"], format!("urn:auv-planner:problem:{kind}"));
        assert_eq!(problem["status"], status);
        assert!(problem["request_id"]
            .as_str()
            .is_some_and(|id| !id.is_empty()));
        common::assert_schema("Problem", &problem);
    }
    // The router's own answers pass untouched.
    let answer = raw_exchange(
        server.addr,
        b"GET /healthz HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n",
    )
    .await;
    assert!(answer.starts_with("HTTP/1.1 200 OK"), "{answer}");
    server.stop().await;
}
