//! The `auv-planner` binary's planning subcommands, run as a user would.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::common::oracle;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_auv-planner"))
}

/// `auv-planner plan -` with this request on standard input.
fn plan_stdin(request: &[u8]) -> std::process::Output {
    let mut child = bin()
        .args(["plan", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(request).unwrap();
    child.wait_with_output().unwrap()
}

fn data(name: &str) -> String {
    format!("{}/tests/data/movingai/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn plan_from_a_movingai_map() {
    let out = bin()
        .args([
            "plan",
            "--map",
            &data("den520d.map"),
            "--start",
            "10,139",
            "--goal",
            "10,141",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["grid"]["width"], 256);
    assert_eq!(v["grid"]["height"], 257);
    // The scenario file's first query: optimal length 2.
    assert_eq!(v["results"][0]["metrics"]["raw_path_length_m"], 2.0);
}

#[test]
fn plan_from_standard_input_matches_the_api_shape() {
    let out = plan_stdin(br#"{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}"#);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["results"].as_array().unwrap().len(), 2);
    assert_eq!(v["results"][1]["path"].as_array().unwrap().len(), 2);
}

#[test]
fn plan_reports_bad_input_with_its_pointer() {
    let out = plan_stdin(
        br#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 9, "y": 0}}"#,
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("outside the 3×1 grid") && err.contains("/goal"),
        "{err}"
    );
}

#[test]
fn scen_reports_every_length_optimal() {
    let out = bin()
        .args([
            "scen",
            &data("Berlin_0_256.map"),
            &data("Berlin_0_256.map.scen"),
            "--every",
            "10",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["scenarios"], 93);
    assert_eq!(v["astar_optimal"], 93);
    assert_eq!(v["improved_found"], 93);
    assert!(v["expansion_ratio"].as_f64().unwrap() < 0.65);
}

#[test]
fn scen_runs_the_planners_asked_for_and_counts_the_optimal_ones() {
    let out = bin()
        .args([
            "scen",
            &data("den520d.map"),
            &data("den520d.map.scen"),
            "--every",
            "20",
            "--planners",
            "jps,improved_astar",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["scenarios"], 45);
    let rows = v["planners"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(
        (rows[0]["planner"].as_str(), rows[1]["planner"].as_str()),
        (Some("jps"), Some("improved_astar"))
    );
    // JPS is optimal on every query; improved A* is not an optimal planner.
    assert_eq!(
        (rows[0]["found"].as_u64(), rows[0]["optimal"].as_u64()),
        (Some(45), Some(45))
    );
    assert_eq!(
        rows[0]["mean_raw_length_ratio"]
            .as_f64()
            .map(|r| (r - 1.0).abs() < 1e-4),
        Some(true)
    );
    assert!(rows[1]["optimal"].is_null());
    assert_eq!(rows[1]["found"], 45);
    // An unknown name is refused with the list.
    let out = bin()
        .args([
            "scen",
            &data("den520d.map"),
            &data("den520d.map.scen"),
            "--planners",
            "bfs",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("planners are astar, improved_astar, jps"),
        "{err}"
    );
}

#[test]
fn scen_rejects_a_scenario_file_for_another_map() {
    let out = bin()
        .args(["scen", &data("den520d.map"), &data("Berlin_0_256.map.scen")])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("256×256 map, the map is 256×257"));
}

#[test]
fn paper_prints_both_tables() {
    let out = bin().arg("paper").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    // The tables are deterministic: every number, as docs/simulation.md shows them.
    assert_eq!(text, PAPER_TABLES);
    // And the numbers a reader can work out are worked out here: the
    // obstacle rate of the start–goal rectangle, its weight, and classic
    // A*'s optimal lengths with and without cutting corners.
    for (name, (astar_m, cutting_m), (p, w)) in [
        ("paper-20x20", (25.80, 24.63), (0.250, 2.386)),
        ("paper-30x30", (42.87, 39.94), (0.255, 2.366)),
    ] {
        let preset = auv_planner::presets::find(name).unwrap();
        let g = preset.grid();
        let (s, t) = (preset.start, preset.goal);
        let least = |cutting| {
            oracle::least_cost(oracle::xy(s), oracle::xy(t), oracle::grid_step(&g, cutting))
                .unwrap()
                * preset.resolution_m
        };
        assert!(
            (least(false) - astar_m).abs() < 0.005,
            "{name}: {}",
            least(false)
        );
        assert!(
            (least(true) - cutting_m).abs() < 0.005,
            "{name}: {}",
            least(true)
        );
        let rate = oracle::obstacle_rate(&g, s, t);
        assert!((rate - p).abs() < 0.0005, "{name}: P = {rate}");
        assert!((1.0 - rate.ln() - w).abs() < 0.0005, "{name}: w");
    }
}

/// What `auv-planner paper` prints.
const PAPER_TABLES: &str = "\
paper-20x20  start (1, 1) goal (18, 18)  P = 0.250  w = 1 - ln P = 2.386
|                      |        A* | A* (cuts corners) | Improved A* | improved vs A* |
| Traversed nodes      |        85 |                36 |          21 |         -75.3% |
| Path length (m)      |     25.80 |             24.63 |       25.02 |          -3.0% |
| Turning points       |         5 |                 4 |           2 |         -60.0% |
| Turning angle (deg)  |    225.00 |            180.00 |      101.53 |         -54.9% |

paper-30x30  start (1, 1) goal (28, 28)  P = 0.255  w = 1 - ln P = 2.366
|                      |        A* | A* (cuts corners) | Improved A* | improved vs A* |
| Traversed nodes      |       229 |               128 |          36 |         -84.3% |
| Path length (m)      |     42.87 |             39.94 |       40.99 |          -4.4% |
| Turning points       |        15 |                 9 |           6 |         -60.0% |
| Turning angle (deg)  |    765.00 |            405.00 |      311.77 |         -59.2% |

";

#[test]
fn a_closed_output_pipe_ends_quietly() {
    // `auv-planner scen ... | head -1`: the reader goes away mid-output.
    let mut child = bin()
        .args(["paper"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn evaluate_traffic_reports_its_rates_and_dumps_every_case_as_a_request() {
    let dir = std::env::temp_dir().join(format!("auv-traffic-dump-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args([
            "evaluate",
            "traffic",
            "--seed",
            "3",
            "--count",
            "7",
            "--threads",
            "2",
            "--json",
        ])
        .arg("--dump")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!((v["cases"].as_u64(), results.len()), (Some(7), 7));
    // Every encounter is counted under its role, once: judged, or not.
    let all: Vec<&Value> = results
        .iter()
        .flat_map(|r| r["encounters"].as_array().unwrap())
        .collect();
    let count = |field: &str| -> u64 {
        v["compliance"]
            .as_object()
            .unwrap()
            .values()
            .map(|r| r[field].as_u64().unwrap())
            .sum()
    };
    let unjudged = all.iter().filter(|e| e["not_judged"].is_string()).count();
    assert_eq!(count("not_judged") as usize, unjudged);
    assert_eq!(
        (count("encounters") + count("not_judged")) as usize,
        all.len()
    );
    let collided = results.iter().filter(|r| r["collided"] == true).count();
    assert_eq!(v["collisions"], collided);
    // Four open-water maps, then the three built-in ones, in turn.
    assert_eq!(v["open_water_cases"], 4);
    // Each dump is a /simulate body that runs as the case did.
    let mut dumped: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dumped.sort();
    assert_eq!(dumped.len(), 7);
    assert!(dumped[0].ends_with("case-0001.json"), "{dumped:?}");
    let replay = bin()
        .args(["simulate", "--json"])
        .arg(&dumped[0])
        .output()
        .unwrap();
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    let replayed: Value = serde_json::from_slice(&replay.stdout).unwrap();
    assert_eq!(
        replayed["summary"]["end_reason"], results[0]["end_reason"],
        "the dump replays as the case ran"
    );
    assert_eq!(
        replayed["summary"]["min_obstacle_clearance_m"],
        results[0]["min_separation_m"]
    );
    // And the text report names every role.
    let text = bin()
        .args(["evaluate", "traffic", "--seed", "3", "--count", "7"])
        .output()
        .unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    for role in [
        "head_on",
        "overtaking",
        "being_overtaken",
        "crossing_give_way",
        "crossing_stand_on",
    ] {
        assert!(text.contains(role), "{text}");
    }
    assert!(text.contains("traffic suite, seed 3: 7 cases"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn evaluate_runs_a_generated_suite_and_reports_rates() {
    let run = |json: bool| {
        let mut cmd = bin();
        cmd.args(["evaluate", "--seed", "5", "--count", "6", "--threads", "2"]);
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let v: Value = serde_json::from_slice(&run(true)).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 6);
    assert_eq!(v["missions"], 6);
    // The counts are the missions' outcomes, each counted once.
    let count = |end: &str| results.iter().filter(|r| r["end_reason"] == end).count();
    for (field, end) in [
        ("reached", "goal_reached"),
        ("collisions", "collision"),
        ("no_path", "no_path"),
        ("ended_stalled", "stalled"),
        ("timeouts", "timeout"),
    ] {
        assert_eq!(v[field], count(end), "{field}");
    }
    let total: u64 = [
        "reached",
        "collisions",
        "no_path",
        "ended_stalled",
        "timeouts",
    ]
    .iter()
    .map(|f| v[f].as_u64().unwrap())
    .sum();
    assert_eq!(total, 6);
    let routed = results.iter().filter(|r| r["no_path_at_s"] != 0.0).count();
    assert_eq!(v["routed"], routed);
    assert_eq!(v["reach_rate"], v["reached"].as_f64().unwrap() / 6.0);
    // Kinds are taken in turn: cells, rectangles, rooms.
    let kinds: Vec<&str> = results
        .iter()
        .map(|r| r["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "cells",
            "rectangles",
            "rooms",
            "cells",
            "rectangles",
            "rooms"
        ]
    );
    // The same seed gives the same suite.
    let again: Value = serde_json::from_slice(&run(true)).unwrap();
    assert_eq!(again["results"], v["results"]);
    // The table says the same in words.
    let table = String::from_utf8(run(false)).unwrap();
    assert!(table.starts_with("6 missions, seed 5"), "{table}");
    let reached = v["reached"].as_u64().unwrap();
    assert!(
        table.contains(&format!("| all        |        6 | {reached:>7} |")),
        "{table}"
    );
}
