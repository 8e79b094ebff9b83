//! Graceful shutdown of the real binary: SIGTERM while a plan is computing
//! and a mission is live. The plan is answered, the session gets its
//! summary and a close frame with code 1001, new connections are refused,
//! and the process exits with status 0.

use crate::common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
use tokio_tungstenite::tungstenite::Message;

const WAIT: Duration = Duration::from_secs(30);

#[tokio::test]
async fn sigterm_drains_plans_and_sessions_then_exits_zero() {
    let (mut child, addr) =
        common::spawn_server(&["--drain-timeout-ms", "20000"], "warn", Stdio::null());
    let started = Instant::now();

    // A live mission in real time (it would last a minute).
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/api/v1/sessions"))
        .await
        .unwrap();
    ws.send(Message::text(
        json!({"type": "start", "scenario": "paper-30x30-lateral", "time_scale": 1}).to_string(),
    ))
    .await
    .unwrap();
    loop {
        let m = tokio::time::timeout(WAIT, ws.next())
            .await
            .unwrap()
            .unwrap()
            .unwrap();
        if let Message::Text(t) = m {
            let v: Value = serde_json::from_str(&t).unwrap();
            if v["type"] == "state" {
                break;
            }
        }
    }

    // A plan in flight when the signal arrives.
    // A plan request on which the planners need most of a second.
    let body = common::comb_request(2000);
    let url = format!("http://{addr}/api/v1/plan");
    let plan = tokio::spawn(async move {
        reqwest::Client::new()
            .post(url)
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
    });
    // Signal only once the plan is computing.
    let ready = format!("http://{addr}/readyz");
    loop {
        let r: Value = reqwest::get(&ready).await.unwrap().json().await.unwrap();
        if r["compute_running"].as_u64() >= Some(1) {
            break;
        }
        assert!(started.elapsed() < WAIT, "the plan never started");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());

    // The session ends with its summary, then a close frame saying why.
    let mut summary = None;
    let close = loop {
        let m = tokio::time::timeout(WAIT, ws.next())
            .await
            .expect("a frame before the drain timeout")
            .expect("a close frame before the end of the stream")
            .unwrap();
        match m {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(&t).unwrap();
                if v["type"] == "summary" {
                    common::assert_schema("ServerMessage", &v);
                    summary = Some(v);
                }
            }
            Message::Close(frame) => break frame.expect("a close frame with a code"),
            _ => {}
        }
    };
    let summary = summary.expect("a summary before the close frame");
    assert_eq!(summary["summary"]["reached_goal"], false, "{summary:#}");
    assert_eq!(close.code, CloseCode::Away);
    assert!(close.reason.contains("shutting down"), "{}", close.reason);

    // The plan in flight is answered in full.
    let res = plan.await.unwrap().expect("the in-flight plan is answered");
    assert_eq!(res.status().as_u16(), 200);
    let answer: Value = res.json().await.unwrap();
    assert_eq!(answer["results"][0]["found"], true);

    // The process exits 0 and nothing listens any more.
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(started.elapsed() < 2 * WAIT, "the server did not exit");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "exit status {status}");
    assert!(std::net::TcpStream::connect(&addr).is_err());
}

#[tokio::test]
async fn json_logs_carry_the_request_id() {
    let (child, addr) = common::spawn_server(&["--log-format", "json"], "debug", Stdio::piped());
    let res = reqwest::Client::new()
        .get(format!("http://{addr}/api/v1/presets"))
        .header("x-request-id", "trace-me-7")
        .send()
        .await
        .unwrap();
    assert_eq!(res.headers()["x-request-id"], "trace-me-7");
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let lines: Vec<Value> = String::from_utf8(out.stderr)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    let request = lines
        .iter()
        .find(|l| l["span"]["id"] == "trace-me-7")
        .unwrap_or_else(|| panic!("no log line in the request span:\n{lines:#?}"));
    assert_eq!(request["span"]["route"], "/api/v1/presets");
    assert_eq!(request["fields"]["status"], 200);
    assert!(lines.iter().any(|l| l["fields"]["message"] == "stopped"));
}
