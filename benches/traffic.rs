//! The traffic suite of `auv-planner evaluate traffic --count 1000`: its
//! report and wall time, for the CLI's default seed and for the seed of
//! the traffic test, every case run to its end on every thread.
//!
//! Target: a thousand cases in under 2 minutes on 2 cores.

use std::time::Instant;

use auv_planner::suite::traffic::{self, TrafficConfig, TrafficReport};
use common::figures::{count, num, text, Figures};

mod common;

fn main() {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut figures = Figures::new("traffic");
    let table = figures.table(
        "traffic",
        "`auv-planner evaluate traffic --count 1000 --seed <seed>` (the default vehicle): 1000 \
         generated encounters with 1 to 5 vessels each",
        &[
            "seed",
            "cases",
            "collisions",
            "closest approach p1",
            "p50",
            "head-on complied",
            "give-way complied",
            "stand-on complied",
            "open water reached",
            "wall time",
        ],
    );
    // The CLI's default, then the traffic test's.
    for seed in [1, 2026] {
        let config = TrafficConfig {
            seed,
            count: 1000,
            settings: Default::default(),
        };
        let started = Instant::now();
        let cases = traffic::generate(&config);
        let results = traffic::run(&cases, &config.settings, threads, &|_| {}).unwrap();
        let wall_s = started.elapsed().as_secs_f64();
        let report = TrafficReport::of(config.seed, results);
        eprintln!("traffic suite, {wall_s:.1} s on {threads} threads:\n{report}");
        let rate = |role: &str| {
            report.compliance[role]
                .rate
                .map_or_else(|| text("—"), |r| num(r * 100.0, 1, "%"))
        };
        let metres = |m: Option<f64>| m.map_or_else(|| text("—"), |m| num(m, 2, "m"));
        table.row(vec![
            text(seed.to_string()),
            count(report.cases as u64),
            count(report.collisions as u64),
            metres(report.separation_p1_m),
            metres(report.separation_p50_m),
            rate("head_on"),
            rate("crossing_give_way"),
            rate("crossing_stand_on"),
            report
                .open_water_reach_rate
                .map_or_else(|| text("—"), |r| num(r * 100.0, 1, "%")),
            num(wall_s, 1, &format!("s on {threads} threads")),
        ]);
    }
    figures.write();
}
