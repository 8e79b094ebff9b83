//! The deployment files agree with the binary and with each other: every
//! environment variable they set is one the server reads (per `serve
//! --help`, and documented in docs/limits.md or docs/deploying.md), the probes are the real probe
//! routes, the ports match, and the grace period outlasts the drain.

use std::process::Command;

use serde_json::Value;

fn root(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// The environment variables `serve` reads.
fn server_env() -> Vec<String> {
    let help = Command::new(env!("CARGO_BIN_EXE_auv-planner"))
        .args(["serve", "--help"])
        .output()
        .unwrap();
    let text = String::from_utf8(help.stdout).unwrap();
    text.split("env: ")
        .skip(1)
        .map(|s| {
            s.chars()
                .take_while(|c| c.is_ascii_uppercase() || *c == '_')
                .collect()
        })
        .collect()
}

#[test]
fn every_variable_is_read_by_the_server_and_documented() {
    let known = server_env();
    assert!(known.len() >= 15, "{known:?}");
    // The reference for operators: the limits and the deployment chapters.
    let reference = root("docs/limits.md") + &root("docs/deploying.md");
    for name in &known {
        assert!(
            reference.contains(name.as_str()),
            "docs/limits.md and docs/deploying.md do not document {name}"
        );
    }
    let docs: Vec<Value> = serde_norway::Deserializer::from_str(&root("deploy/kubernetes.yaml"))
        .map(|d| serde::Deserialize::deserialize(d).unwrap())
        .collect();
    let deployment = docs.iter().find(|d| d["kind"] == "Deployment").unwrap();
    let pod = &deployment["spec"]["template"]["spec"];
    let container = &pod["containers"][0];
    let env: Vec<(&str, &Value)> = container["env"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["name"].as_str().unwrap(), e))
        .collect();
    for (name, _) in &env {
        assert!(
            known.iter().any(|k| k == name),
            "{name} is not read by the server"
        );
    }
    // The probes are the real routes, on the container's port.
    assert_eq!(container["livenessProbe"]["httpGet"]["path"], "/healthz");
    assert_eq!(container["readinessProbe"]["httpGet"]["path"], "/readyz");
    assert_eq!(container["ports"][0]["containerPort"], 8080);
    let addr = env
        .iter()
        .find(|(n, _)| *n == "AUV_PLANNER_ADDR")
        .unwrap()
        .1;
    assert_eq!(addr["value"], "0.0.0.0:8080");
    // What the sessions may hold together leaves half the pod's memory to
    // the plans, the answers and the bodies (docs/limits.md).
    let limit = container["resources"]["limits"]["memory"].as_str().unwrap();
    let limit_bytes: u64 = limit.strip_suffix("Gi").unwrap().parse::<u64>().unwrap() << 30;
    let sessions_bytes: u64 = env
        .iter()
        .find(|(n, _)| *n == "AUV_PLANNER_SESSION_MEMORY_BYTES")
        .unwrap()
        .1["value"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        sessions_bytes <= limit_bytes / 2,
        "{sessions_bytes} of {limit}"
    );
    // SIGTERM's drain finishes before the kubelet's SIGKILL.
    let drain_ms: u64 = env
        .iter()
        .find(|(n, _)| *n == "AUV_PLANNER_DRAIN_TIMEOUT_MS")
        .unwrap()
        .1["value"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(pod["terminationGracePeriodSeconds"].as_u64().unwrap() * 1000 > drain_ms);
    assert_eq!(container["securityContext"]["readOnlyRootFilesystem"], true);
}

#[test]
fn the_dockerfile_listens_where_it_says_and_runs_unprivileged() {
    let dockerfile = root("Dockerfile");
    let has = |line: &str| {
        assert!(
            dockerfile.lines().any(|l| l.trim() == line),
            "Dockerfile lacks {line:?}"
        );
    };
    has("FROM scratch AS runtime");
    has("ENV AUV_PLANNER_ADDR=0.0.0.0:8080");
    has("EXPOSE 8080");
    has("USER 65532:65532");
    has("STOPSIGNAL SIGTERM");
    has(r#"CMD ["/auv-planner", "probe"]"#);
    assert!(
        dockerfile.contains("cargo build --release --locked --target x86_64-unknown-linux-musl")
    );
    // What the build stage copies exists, and nothing else is needed.
    for dir in ["src", "static", "benches"] {
        assert!(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(dir)
            .is_dir());
    }
    let ignore = root(".dockerignore");
    for kept in [
        "!Cargo.toml",
        "!Cargo.lock",
        "!src/",
        "!static/",
        "!benches/",
    ] {
        assert!(
            ignore.lines().any(|l| l == kept),
            ".dockerignore must keep {kept}"
        );
    }
}
