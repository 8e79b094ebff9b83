//! Optional bearer-token authentication and the CORS policy, over a real
//! socket: `/api/` and the WebSocket need the token when one is set, the
//! probes and the page never do; CORS is closed unless origins are listed.

use crate::common;

use auv_planner::api::config::Secret;
use auv_planner::api::Config;
use common::start_server as start;
use serde_json::Value;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;

const TOKEN: &str = "s3cret-Token_42";
const EXAMPLE: &str = r#"{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}"#;

fn with_token() -> Config {
    Config {
        token: Some(Secret(TOKEN.into())),
        ..Config::default()
    }
}

async fn plan(addr: std::net::SocketAddr, auth: Option<&str>) -> reqwest::Response {
    let mut req = reqwest::Client::new()
        .post(format!("http://{addr}/api/v1/plan"))
        .header("content-type", "application/json")
        .body(EXAMPLE);
    if let Some(a) = auth {
        req = req.header("authorization", a);
    }
    req.send().await.unwrap()
}

#[tokio::test]
async fn api_routes_need_the_token_and_probes_do_not() {
    let server = start(with_token()).await;
    let addr = server.addr;
    for auth in [
        None,
        Some("Bearer wrong"),
        Some("Basic czNjcmV0"),
        Some("Bearer s3cret-Token_4"),
    ] {
        let res = plan(addr, auth).await;
        assert_eq!(res.status().as_u16(), 401, "{auth:?}");
        assert_eq!(
            res.headers()["www-authenticate"],
            "Bearer realm=\"auv-planner\""
        );
        assert_eq!(res.headers()["content-type"], "application/problem+json");
        let body: Value = res.json().await.unwrap();
        assert_eq!(body["type"], "urn:auv-planner:problem:unauthorized");
        common::assert_schema("Problem", &body);
    }
    let res = plan(addr, Some(&format!("Bearer {TOKEN}"))).await;
    assert_eq!(res.status().as_u16(), 200);
    let res = reqwest::get(format!("http://{addr}/api/v1/presets"))
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 401);
    for open in ["/healthz", "/readyz", "/", "/static/app.js"] {
        let res = reqwest::get(format!("http://{addr}{open}")).await.unwrap();
        assert_eq!(res.status().as_u16(), 200, "{open}");
    }
    server.stop().await;
}

#[tokio::test]
async fn sessions_take_the_token_as_a_header_or_a_subprotocol() {
    let server = start(with_token()).await;
    let url = format!("ws://{}/api/v1/sessions", server.addr);
    // No token: the handshake is refused with 401.
    match tokio_tungstenite::connect_async(&url).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(res)) => {
            assert_eq!(res.status().as_u16(), 401)
        }
        other => panic!("expected 401, got {:?}", other.map(|(_, r)| r.status())),
    }
    // A wrong subprotocol token: refused too.
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "sec-websocket-protocol",
        HeaderValue::from_static("auv-planner, auv-planner.bearer.nope"),
    );
    assert!(tokio_tungstenite::connect_async(req).await.is_err());
    // The bearer header (scripts).
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "authorization",
        HeaderValue::from_str(&format!("Bearer {TOKEN}")).unwrap(),
    );
    let (ws, res) = tokio_tungstenite::connect_async(req).await.unwrap();
    assert_eq!(res.status().as_u16(), 101);
    drop(ws);
    // The subprotocol (browsers): the server answers with `auv-planner`.
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "sec-websocket-protocol",
        HeaderValue::from_str(&format!("auv-planner, auv-planner.bearer.{TOKEN}")).unwrap(),
    );
    let (ws, res) = tokio_tungstenite::connect_async(req).await.unwrap();
    assert_eq!(res.headers()["sec-websocket-protocol"], "auv-planner");
    drop(ws);
    // The subprotocol header is no token for plain HTTP routes.
    let res = reqwest::Client::new()
        .post(format!("http://{}/api/v1/plan", server.addr))
        .header("content-type", "application/json")
        .header(
            "sec-websocket-protocol",
            format!("auv-planner, auv-planner.bearer.{TOKEN}"),
        )
        .body(EXAMPLE)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 401);
    server.stop().await;
}

#[tokio::test]
async fn sessions_open_to_the_server_s_own_page_and_listed_origins_only() {
    let config = Config {
        cors_origins: vec!["https://ops.example.org".into()],
        ..Config::default()
    };
    let server = start(config).await;
    let url = format!("ws://{}/api/v1/sessions", server.addr);
    let own = format!("http://{}", server.addr);
    for (origin, ok) in [
        (own.as_str(), true),
        ("https://ops.example.org", true),
        ("https://evil.example", false),
    ] {
        let mut req = url.as_str().into_client_request().unwrap();
        req.headers_mut()
            .insert("origin", HeaderValue::from_str(origin).unwrap());
        match tokio_tungstenite::connect_async(req).await {
            Ok((ws, res)) => {
                assert!(ok, "{origin} was let in");
                assert_eq!(res.status().as_u16(), 101);
                drop(ws);
            }
            Err(tokio_tungstenite::tungstenite::Error::Http(res)) => {
                assert!(!ok, "{origin} was refused");
                assert_eq!(res.status().as_u16(), 403);
                let body: Value = serde_json::from_slice(res.body().as_deref().unwrap()).unwrap();
                assert_eq!(body["type"], "urn:auv-planner:problem:forbidden-origin");
            }
            Err(e) => panic!("{origin}: {e}"),
        }
    }
    server.stop().await;
}

#[tokio::test]
async fn without_a_token_everything_is_open() {
    let server = start(Config::default()).await;
    assert_eq!(plan(server.addr, None).await.status().as_u16(), 200);
    server.stop().await;
}

#[test]
fn the_token_can_come_from_a_file_and_must_not_be_empty() {
    let dir = std::env::temp_dir().join(format!("auv-planner-token-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("token");
    std::fs::write(&file, format!("  {TOKEN}\n")).unwrap();
    let config = Config {
        token_file: Some(file.clone()),
        ..Config::default()
    }
    .resolve_token()
    .unwrap();
    assert_eq!(config.token, Some(Secret(TOKEN.into())));
    assert!(
        !format!("{config:?}").contains(TOKEN),
        "the token never shows in debug output"
    );
    std::fs::write(&file, "\n").unwrap();
    let err = Config {
        token_file: Some(file.clone()),
        ..Config::default()
    }
    .resolve_token()
    .unwrap_err();
    assert!(err.contains("empty"), "{err}");
    let err = Config {
        token_file: Some(dir.join("missing")),
        ..Config::default()
    }
    .resolve_token()
    .unwrap_err();
    assert!(err.contains("cannot read the token file"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test]
async fn cors_is_closed_by_default_and_follows_the_allow_list() {
    let client = reqwest::Client::new();
    let preflight = |addr: std::net::SocketAddr, origin: &'static str| {
        client
            .request(
                reqwest::Method::OPTIONS,
                format!("http://{addr}/api/v1/plan"),
            )
            .header("origin", origin)
            .header("access-control-request-method", "POST")
            .header(
                "access-control-request-headers",
                "content-type, authorization",
            )
            .send()
    };
    let closed = start(Config::default()).await;
    let res = preflight(closed.addr, "https://ops.example.org")
        .await
        .unwrap();
    assert!(res.headers().get("access-control-allow-origin").is_none());
    closed.stop().await;

    let open = start(Config {
        cors_origins: vec!["https://ops.example.org".into()],
        ..with_token()
    })
    .await;
    let res = preflight(open.addr, "https://ops.example.org")
        .await
        .unwrap();
    assert_eq!(res.status().as_u16(), 200);
    assert_eq!(
        res.headers()["access-control-allow-origin"],
        "https://ops.example.org"
    );
    let allowed = res.headers()["access-control-allow-headers"]
        .to_str()
        .unwrap()
        .to_lowercase();
    assert!(allowed.contains("authorization"), "{allowed}");
    let res = preflight(open.addr, "https://elsewhere.example.com")
        .await
        .unwrap();
    assert!(res.headers().get("access-control-allow-origin").is_none());
    open.stop().await;
}

const OBSERVER: &str = "watch-only_7";

fn with_observer() -> Config {
    Config {
        observer_token: Some(Secret(OBSERVER.into())),
        ..with_token()
    }
}

async fn call(
    addr: std::net::SocketAddr,
    method: reqwest::Method,
    path: &str,
    token: &str,
    body: Option<&str>,
) -> (u16, Value) {
    let mut req = reqwest::Client::new()
        .request(method, format!("http://{addr}{path}"))
        .header("authorization", format!("Bearer {token}"));
    if let Some(b) = body {
        req = req
            .header("content-type", "application/json")
            .body(b.to_string());
    }
    let res = req.send().await.unwrap();
    let status = res.status().as_u16();
    let text = res.text().await.unwrap();
    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
}

#[tokio::test]
async fn the_observer_token_reads_but_never_plans_simulates_or_deletes() {
    let server = start(with_observer()).await;
    let addr = server.addr;
    // The full token runs a mission; the observer lists and reads it.
    let (status, run) = call(
        addr,
        reqwest::Method::POST,
        "/api/v1/simulate",
        TOKEN,
        Some(r#"{"scenario": "paper-30x30-lateral"}"#),
    )
    .await;
    assert_eq!(status, 200);
    let id = run["mission_id"].as_str().unwrap();
    let (status, listing) = call(
        addr,
        reqwest::Method::GET,
        "/api/v1/missions",
        OBSERVER,
        None,
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(listing["missions"][0]["id"], id);
    let record_path = format!("/api/v1/missions/{id}");
    let (status, record) = call(addr, reqwest::Method::GET, &record_path, OBSERVER, None).await;
    assert_eq!(status, 200);
    assert_eq!(record["event_log"], run["events"]);
    for path in ["/api/v1/planners", "/api/v1/scenarios", "/api/v1/limits"] {
        let (status, _) = call(addr, reqwest::Method::GET, path, OBSERVER, None).await;
        assert_eq!(status, 200, "{path}");
    }
    // Anything more is refused with 403, and nothing happens.
    for (method, path, body) in [
        (reqwest::Method::POST, "/api/v1/plan", Some(EXAMPLE)),
        (
            reqwest::Method::POST,
            "/api/v1/simulate",
            Some(r#"{"scenario": "paper-30x30-lateral"}"#),
        ),
        (reqwest::Method::DELETE, record_path.as_str(), None),
    ] {
        let (status, problem) = call(addr, method.clone(), path, OBSERVER, body).await;
        assert_eq!(status, 403, "{method} {path}");
        assert_eq!(problem["type"], "urn:auv-planner:problem:read-only-token");
        common::assert_schema("Problem", &problem);
    }
    let (_, listing) = call(addr, reqwest::Method::GET, "/api/v1/missions", TOKEN, None).await;
    assert_eq!(listing["total"], 1, "the refused simulate ran nothing");
    let (status, _) = call(addr, reqwest::Method::GET, &record_path, TOKEN, None).await;
    assert_eq!(status, 200, "the refused delete deleted nothing");
    // A wrong token is still a 401, not a read.
    let (status, _) = call(
        addr,
        reqwest::Method::GET,
        "/api/v1/missions",
        "watch-only_",
        None,
    )
    .await;
    assert_eq!(status, 401);
    server.stop().await;
}

#[tokio::test]
async fn a_session_opened_with_the_observer_token_cannot_command() {
    use futures_util::{SinkExt, StreamExt};
    use tokio_tungstenite::tungstenite::Message;
    let server = start(with_observer()).await;
    let url = format!("ws://{}/api/v1/sessions", server.addr);
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "sec-websocket-protocol",
        HeaderValue::from_str(&format!("auv-planner, auv-planner.bearer.{OBSERVER}")).unwrap(),
    );
    let (mut ws, _) = tokio_tungstenite::connect_async(req).await.unwrap();
    for command in [
        r#"{"type": "start", "scenario": "paper-30x30-lateral"}"#,
        r#"{"type": "stop"}"#,
    ] {
        ws.send(Message::Text(command.into())).await.unwrap();
        let frame = tokio::time::timeout(std::time::Duration::from_secs(30), ws.next())
            .await
            .expect("an answer in time")
            .unwrap()
            .unwrap();
        let v: Value = serde_json::from_str(frame.to_text().unwrap()).unwrap();
        common::assert_schema("ServerMessage", &v);
        assert_eq!(v["type"], "error", "{v:#}");
        let message = v["message"].as_str().unwrap();
        assert!(message.contains("observer token"), "{message}");
    }
    // No mission was started.
    let (_, listing) = call(
        server.addr,
        reqwest::Method::GET,
        "/api/v1/missions",
        TOKEN,
        None,
    )
    .await;
    assert_eq!(listing["total"], 0);
    drop(ws);
    server.stop().await;
}

#[test]
fn an_observer_token_needs_the_token_and_must_differ_from_it() {
    let alone = Config {
        observer_token: Some(Secret(OBSERVER.into())),
        ..Config::default()
    };
    assert!(alone.resolve_token().unwrap_err().contains("needs --token"));
    let same = Config {
        observer_token: Some(Secret(TOKEN.into())),
        ..with_token()
    };
    assert!(same.resolve_token().unwrap_err().contains("must differ"));
    let empty = Config {
        observer_token: Some(Secret("  ".into())),
        ..with_token()
    };
    assert!(empty.resolve_token().unwrap_err().contains("empty"));
    assert!(with_observer().resolve_token().is_ok());
}
