//! Improved A* against classic A* over whole MovingAI scenario files: mean
//! expanded nodes, mean path length relative to the file's optimum, mean
//! turning points. Not a timing benchmark: the counts are exact and the
//! same on every machine.
//!
//! Target (the paper's 35–37.5 %): at least 35 % fewer expansions with the
//! smoothed path within 5 % of optimal on the open maps (street, game,
//! random); the maze and the room map are reported as they come out.
//!
//! `cargo bench --bench expansions` runs the five maps kept in the
//! repository; `cargo bench --bench expansions -- DIR` runs every
//! `*.map` with a `.map.scen` beside it in DIR instead.

mod common;

use common::figures::{count, num, percent_change, text, Cell, Figures};

use std::path::PathBuf;

use auv_planner::plan::PlanOptions;
use auv_planner::scen::{self, ScenSummary};

const EXPANSION_TARGET: f64 = 0.65;
const LENGTH_TARGET: f64 = 1.05;

fn main() {
    // cargo passes `--bench`; anything else not a flag is the directory.
    let dir = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .map(PathBuf::from);
    let maps: Vec<(String, String)> = match &dir {
        None => common::MAPS
            .iter()
            .map(|&(_, file)| (kind_of(file).to_string(), file.to_string()))
            .collect(),
        Some(dir) => {
            let mut files: Vec<String> = std::fs::read_dir(dir)
                .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter(|f| f.ends_with(".map") && dir.join(format!("{f}.scen")).exists())
                .collect();
            files.sort();
            files
                .into_iter()
                .map(|f| (kind_of(&f).to_string(), f))
                .collect()
        }
    };
    let data = dir.unwrap_or_else(common::data_dir);
    let mut figures = Figures::new("expansions");
    let table = figures.table(
        "whole_files",
        "improved A* against classic A*, whole scenario files (default options: Euclidean, no \
         corner cutting; classic raw, improved smoothed)",
        &[
            "map",
            "kind",
            "queries",
            "classic = optimal",
            "mean expanded, classic",
            "mean expanded, improved",
            "change",
            "smoothed / optimal",
            "raw / optimal",
            "turning points, classic",
            "turning points, improved",
            "fallbacks",
            "target",
        ],
    );
    for (label, file) in &maps {
        let (grid, scenarios) = common::load_from(&data, file);
        eprint!("{file}: {} queries ...", scenarios.len());
        let s = scen::run(file, &grid, &scenarios, &PlanOptions::default(), |_, _| {});
        eprintln!(" done");
        let open = is_open(label);
        let met =
            s.expansion_ratio <= EXPANSION_TARGET && s.mean_length_ratio_improved <= LENGTH_TARGET;
        table.row(row(label, &s, open, met));
        assert_eq!(
            s.astar_optimal, s.scenarios,
            "{file}: classic A* must be optimal on every query"
        );
    }
    figures.write();
}

fn row(label: &str, s: &ScenSummary, open: bool, met: bool) -> Vec<Cell> {
    vec![
        text(s.map.trim_end_matches(".map")),
        text(label),
        count(s.scenarios as u64),
        count(s.astar_optimal as u64),
        num(s.mean_expanded_astar, 1, ""),
        num(s.mean_expanded_improved, 1, ""),
        percent_change(s.expansion_ratio - 1.0, 1),
        num(s.mean_length_ratio_improved, 4, ""),
        num(s.mean_raw_length_ratio_improved, 4, ""),
        num(s.mean_turning_points_astar, 2, ""),
        num(s.mean_turning_points_improved, 2, ""),
        count(s.improved_fallbacks as u64),
        text(match (open, met) {
            (false, _) => "reported",
            (true, true) => "met",
            (true, false) => "not met",
        }),
    ]
}

/// The open maps the target applies to.
fn is_open(kind: &str) -> bool {
    matches!(kind, "street" | "game" | "random") || kind.starts_with("random")
}

/// A map's kind from its MovingAI file name.
fn kind_of(file: &str) -> &'static str {
    if file.starts_with("maze") {
        "maze"
    } else if file.contains("room") {
        "room"
    } else if file.starts_with("random") {
        "random"
    } else if file.contains("_0_") {
        "street"
    } else {
        "game"
    }
}
