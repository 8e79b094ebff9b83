//! Helpers shared by the integration tests: the router in-process, and the
//! OpenAPI contract as a JSON Schema validator.

pub mod oracle;
pub mod reference_suite;

use auv_planner::api::{router, AppState, Config};
use axum::body::Body;
use axum::http::{header, Method, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::Value;
use tower::ServiceExt;

/// A response as a test sees it.
#[derive(Debug)]
pub struct Reply {
    pub status: StatusCode,
    pub content_type: String,
    pub body: Value,
}

/// Calls the router in-process (no socket).
pub async fn call(config: Config, method: Method, uri: &str, body: Option<&str>) -> Reply {
    let app = router(AppState::new(config));
    let mut req = Request::builder().method(method).uri(uri);
    if body.is_some() {
        req = req.header(header::CONTENT_TYPE, "application/json");
    }
    let req = req
        .body(body.map_or_else(Body::empty, |b| Body::from(b.to_string())))
        .unwrap();
    let res = app.oneshot(req).await.unwrap();
    let status = res.status();
    let content_type = res
        .headers()
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let bytes = res.into_body().collect().await.unwrap().to_bytes();
    let body = if bytes.is_empty() {
        Value::Null
    } else {
        serde_json::from_slice(&bytes).expect("JSON body")
    };
    Reply {
        status,
        content_type,
        body,
    }
}

/// Posts a JSON body to `route` on the router in-process, and checks the
/// reply against the response `openapi.yaml` documents for it.
pub async fn post_conforming(route: &str, body: &Value) -> Reply {
    let reply = call(test_config(), Method::POST, route, Some(&body.to_string())).await;
    assert_conforms(route, "post", &reply);
    reply
}

/// The API's document as the server serves it: `openapi.yaml` completed
/// from the planner registry.
pub fn openapi() -> &'static Value {
    auv_planner::wire::openapi::document()
}

/// Resolves a local `$ref` in the document.
fn resolve<'a>(doc: &'a Value, v: &'a Value) -> &'a Value {
    match v.get("$ref").and_then(Value::as_str) {
        Some(r) => doc
            .pointer(r.trim_start_matches('#'))
            .unwrap_or_else(|| panic!("dangling $ref {r}")),
        None => v,
    }
}

/// Validates a reply against the response `openapi.yaml` documents for this
/// route, method and status: the status must be documented, the media type
/// must match and the body must conform to the schema.
pub fn assert_conforms(route: &str, method: &str, reply: &Reply) {
    let doc = openapi();
    let op = doc
        .pointer(&format!(
            "/paths/{}/{method}",
            route.replace('~', "~0").replace('/', "~1")
        ))
        .unwrap_or_else(|| panic!("{method} {route} is not in openapi.yaml"));
    let status = reply.status.as_str();
    let response = op["responses"]
        .get(status)
        .unwrap_or_else(|| panic!("{method} {route}: status {status} is not documented"));
    let response = resolve(doc, response);
    let media = reply.content_type.split(';').next().unwrap().trim();
    let schema = response["content"].get(media).unwrap_or_else(|| {
        panic!("{method} {route} {status}: media type {media} is not documented")
    })["schema"]
        .clone();
    let mut root = doc.clone();
    root.as_object_mut()
        .unwrap()
        .insert("allOf".into(), Value::Array(vec![schema]));
    let validator = jsonschema::draft202012::new(&root).expect("schemas compile");
    let errors: Vec<String> = validator
        .iter_errors(&reply.body)
        .map(|e| format!("{e} at {}", e.instance_path()))
        .collect();
    assert!(
        errors.is_empty(),
        "{method} {route} {status} does not match openapi.yaml: {errors:#?}\n{:#}",
        reply.body
    );
}

/// Validates any JSON value against a named component schema.
pub fn assert_schema(name: &str, value: &Value) {
    let mut root = openapi().clone();
    root.as_object_mut().unwrap().insert(
        "$ref".into(),
        Value::String(format!("#/components/schemas/{name}")),
    );
    let validator = jsonschema::draft202012::new(&root).expect("schemas compile");
    let errors: Vec<String> = validator
        .iter_errors(value)
        .map(|e| e.to_string())
        .collect();
    assert!(errors.is_empty(), "{name}: {errors:#?}");
}

/// A plan request on an `n`×`n` comb of walls, each with one gap: a maze-like
/// grid on which A* needs many milliseconds.
pub fn comb_request(n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|y| {
            (0..n)
                .map(|x| {
                    if y % 4 == 2 && (x + y / 4 * 7) % n != 0 {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect();
    serde_json::json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0}, "goal": {"x": n - 1, "y": n - 1}})
        .to_string()
}

/// Starts the real binary as `serve` on a free loopback port with `args`
/// and the `RUST_LOG` level, stdout discarded and stderr as given; returns
/// once it accepts connections.
pub fn spawn_server(
    args: &[&str],
    log: &str,
    stderr: std::process::Stdio,
) -> (std::process::Child, String) {
    spawn_server_limited(args, log, stderr, None)
}

/// [`spawn_server`], with at most `max_fds` open file descriptors when given
/// (through util-linux `prlimit`, which execs the server in place).
pub fn spawn_server_limited(
    args: &[&str],
    log: &str,
    stderr: std::process::Stdio,
    max_fds: Option<u64>,
) -> (std::process::Child, String) {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let bin = std::env::var("AUV_PLANNER_BIN")
        .unwrap_or_else(|_| env!("CARGO_BIN_EXE_auv-planner").to_string());
    let mut command = match max_fds {
        Some(n) => {
            let mut c = std::process::Command::new("prlimit");
            c.arg(format!("--nofile={n}:{n}")).arg("--").arg(bin);
            c
        }
        None => std::process::Command::new(bin),
    };
    let child = command
        .args(["serve", "--addr", &addr])
        .args(args)
        .env("RUST_LOG", log)
        .stdout(std::process::Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(30),
            "the server did not start"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    (child, addr)
}

/// The real binary serving on loopback (warnings to stderr), killed when
/// dropped.
pub struct Binary {
    pub child: std::process::Child,
    pub addr: String,
}

impl Binary {
    pub fn start(args: &[&str]) -> Self {
        Self::start_limited(args, None)
    }

    /// With at most `max_fds` open file descriptors when given.
    pub fn start_limited(args: &[&str], max_fds: Option<u64>) -> Self {
        let (child, addr) =
            spawn_server_limited(args, "warn", std::process::Stdio::inherit(), max_fds);
        Self { child, addr }
    }

    /// Resident memory now, in bytes.
    pub fn rss_bytes(&self) -> u64 {
        self.status_kib("VmRSS:") * 1024
    }

    /// The most resident memory the server has held, in bytes.
    pub fn peak_rss_bytes(&self) -> u64 {
        self.status_kib("VmHWM:") * 1024
    }

    fn status_kib(&self, key: &str) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap();
        status
            .lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap()
            .parse()
            .unwrap()
    }
}

impl Drop for Binary {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn test_config() -> Config {
    Config::default()
}

/// The real server on a free loopback port, in this process.
pub struct LoopbackServer {
    pub addr: std::net::SocketAddr,
    stop: tokio::sync::oneshot::Sender<()>,
    task: tokio::task::JoinHandle<std::io::Result<()>>,
}

/// Starts the server (on the runtime this is called on) until `stop`.
pub async fn start_server(config: Config) -> LoopbackServer {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (stop, rx) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(auv_planner::api::serve(
        listener,
        AppState::new(config),
        async move {
            let _ = rx.await;
        },
    ));
    LoopbackServer { addr, stop, task }
}

impl LoopbackServer {
    /// Shuts the server down and checks that it stopped cleanly.
    pub async fn stop(self) {
        let _ = self.stop.send(());
        self.task.await.unwrap().unwrap();
    }
}
