//! A chart-scale transit offline: the Aegean crop (ETOPO5) from the Saronic
//! Gulf to north of Heraklion, about 296 km, with the default vehicle
//! (1 m/s), flown to the goal with `hold_s` (the controller's command held
//! while nothing is near) and, for a share of it, tick by tick. Three runs
//! each, the median reported. Figures: `target/figures/chart_transit.json`.
//!
//!     cargo bench --bench chart_transit

use std::time::Instant;

use auv_planner::plan::Budget;
use auv_planner::wire::{simulate_json, Limits};
use serde_json::json;

mod common;

use common::figures::{num, ratio, text, Figures};

fn request(hold_s: f64, max_time_s: f64) -> Vec<u8> {
    let asc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/bathymetry/aegean_etopo5.asc"
    ))
    .expect("the Aegean crop");
    json!({
        "grid": {"bathymetry": {"esri_ascii": asc, "min_depth_m": 50, "resolution_m": 4000}},
        "start": {"lat": 37.75, "lon": 23.55},
        "goal": {"lat": 35.45, "lon": 25.15},
        "options": {"endpoint_tolerance_m": 10000},
        "max_time_s": max_time_s, "sample_every": 100, "hold_s": hold_s,
    })
    .to_string()
    .into_bytes()
}

/// The median of three runs: (wall s, the answer's summary).
fn run(hold_s: f64, max_time_s: f64) -> (f64, serde_json::Value) {
    let body = request(hold_s, max_time_s);
    let limits = Limits { max_cells: 1 << 22 };
    let mut runs: Vec<(f64, serde_json::Value)> = (0..3)
        .map(|_| {
            let started = Instant::now();
            let answer =
                simulate_json(&body, &limits, 8, &Budget::unlimited()).expect("the transit runs");
            let wall = started.elapsed().as_secs_f64();
            (wall, serde_json::to_value(&answer.summary).unwrap())
        })
        .collect();
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    runs.swap_remove(1)
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        println!("chart_transit: bench");
        return;
    }
    let mut figures = Figures::new("chart_transit");
    let table = figures.table(
        "aegean",
        "the Aegean transit offline, Saronic Gulf to north of Heraklion (ETOPO5 on 4 km cells, 50 m minimum \
         depth, the default vehicle at 1 m/s, dt 0.1 s), median of three runs; tick by tick only \
         for its first 10 000 s",
        &[
            "run",
            "simulated",
            "distance",
            "outcome",
            "ticks held",
            "wall time",
            "faster than real time",
        ],
    );
    let only = std::env::var("CHART_TRANSIT_ONLY").ok();
    for (label, hold_s, max_time_s) in [
        ("hold_s 60 s", 60.0, 400_000.0),
        ("hold_s 10 s", 10.0, 400_000.0),
        ("tick by tick, first 10 000 s", 0.0, 10_000.0),
    ] {
        if only.as_deref().is_some_and(|o| !label.starts_with(o)) {
            continue;
        }
        let (wall_s, s) = run(hold_s, max_time_s);
        let simulated = s["total_time_s"].as_f64().unwrap();
        let ticks = (simulated / 0.1).round();
        let held = s["held_ticks"].as_u64().unwrap();
        table.row(vec![
            text(label),
            num(simulated / 3600.0, 1, "h"),
            num(
                s["distance_travelled_m"].as_f64().unwrap() / 1000.0,
                1,
                "km",
            ),
            text(
                s["end_reason"]
                    .as_str()
                    .unwrap_or("running")
                    .replace('_', " "),
            ),
            num(100.0 * held as f64 / ticks, 1, "%"),
            num(wall_s, 2, "s"),
            ratio(simulated / wall_s, 0),
        ]);
    }
    figures.write();
}
