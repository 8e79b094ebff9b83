//! The command line's tables, as `Display` values: the paper's Tables I–II
//! on the built-in presets, and a simulated mission's event log with its
//! Tables III–IV summary. (The MovingAI benchmark's tables live with it, in
//! [`crate::scen`], and the mission suite's in [`crate::suite`].)

use std::fmt;

use crate::plan::{
    Budget, Metrics, OwnValue, OwnValues, PlanOptions, PlanProblem, PlannerKind, Workspace,
    ALLOW_CORNER_CUTTING,
};
use crate::presets;
use crate::sim::EndReason;
use crate::wire::SimResponse;

/// The paper's four rows (Tables I–II) for classic A* (without and with
/// corner cutting, the paper's "traditional A*") and improved A*, on each
/// of the paper-style presets. Planned when built.
pub struct PaperTable {
    presets: Vec<PresetRows>,
}

struct PresetRows {
    preset: &'static presets::Preset,
    astar: Metrics,
    cutting: Metrics,
    improved: Metrics,
}

impl PaperTable {
    /// Plans both presets with the three planner settings.
    pub fn plan() -> Self {
        let mut ws = Workspace::new();
        let presets = ["paper-20x20", "paper-30x30"]
            .into_iter()
            .map(|name| {
                let preset = presets::find(name).expect("built-in preset");
                let grid = preset.grid();
                let mut run = |kind: PlannerKind, options: PlanOptions| {
                    let problem = PlanProblem::new(
                        &grid,
                        preset.start,
                        preset.goal,
                        preset.resolution_m,
                        &options,
                    )
                    .expect("preset endpoints are free");
                    kind.planner()
                        .plan(&problem, &mut ws, &Budget::unlimited())
                        .expect("no budget")
                        .metrics
                };
                let cutting = PlanOptions {
                    own: OwnValues::default().with(&ALLOW_CORNER_CUTTING, OwnValue::Flag(true)),
                    ..PlanOptions::default()
                };
                PresetRows {
                    preset,
                    astar: run(PlannerKind::ASTAR, PlanOptions::default()),
                    cutting: run(PlannerKind::ASTAR, cutting),
                    improved: run(PlannerKind::IMPROVED_ASTAR, PlanOptions::default()),
                }
            })
            .collect();
        Self { presets }
    }
}

impl fmt::Display for PaperTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for PresetRows {
            preset: p,
            astar: a,
            cutting: c,
            improved: b,
        } in &self.presets
        {
            let pct = |x: f64, y: f64| if x == 0.0 { 0.0 } else { (y - x) / x * 100.0 };
            writeln!(
                f,
                "{}  start {} goal {}  P = {:.3}  w = 1 - ln P = {:.3}",
                p.name, p.start, p.goal, b.obstacle_rate, b.heuristic_weight
            )?;
            writeln!(
                f,
                "| {:<20} | {:>9} | {:>17} | {:>11} | {:>14} |",
                "", "A*", "A* (cuts corners)", "Improved A*", "improved vs A*"
            )?;
            let rows: [(&str, [f64; 3], usize); 4] = [
                (
                    "Traversed nodes",
                    [a.expanded_nodes, c.expanded_nodes, b.expanded_nodes].map(|n| n as f64),
                    0,
                ),
                (
                    "Path length (m)",
                    [a.path_length_m, c.path_length_m, b.path_length_m],
                    2,
                ),
                (
                    "Turning points",
                    [a.turning_points, c.turning_points, b.turning_points].map(f64::from),
                    0,
                ),
                (
                    "Turning angle (deg)",
                    [
                        a.turning_angle_deg,
                        c.turning_angle_deg,
                        b.turning_angle_deg,
                    ],
                    2,
                ),
            ];
            for (label, [x, z, y], d) in rows {
                writeln!(
                    f,
                    "| {label:<20} | {x:>9.d$} | {z:>17.d$} | {y:>11.d$} | {:>+13.1}% |",
                    pct(x, y)
                )?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// A simulated mission's event log, one line an event, then its summary
/// (the paper's Tables III–IV and more) and how fast it ran.
pub struct MissionReport<'a> {
    pub response: &'a SimResponse,
    /// Wall time of the whole request, s.
    pub wall_s: f64,
}

impl fmt::Display for MissionReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for e in &self.response.events {
            write!(f, "{:>7.1} s  {:?}", e.t_s, e.kind)?;
            if let Some(id) = &e.obstacle_id {
                write!(f, "  {id}")?;
            }
            if let Some(enc) = &e.encounter {
                write!(
                    f,
                    "  {:?} from {:?}, closest {:.2} m in {:.1} s",
                    enc.kind, enc.side, enc.cpa_distance_m, enc.cpa_time_s
                )?;
            }
            if let Some(d) = &e.detail {
                write!(f, "  ({d})")?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        let s = &self.response.summary;
        let wall_s = self.wall_s;
        let rows: [(&str, String); 14] = [
            ("Planner", self.response.parameters.planner.to_string()),
            ("Total time (s)", format!("{:.2}", s.total_time_s)),
            (
                "Total distance travelled (m)",
                format!("{:.2}", s.distance_travelled_m),
            ),
            ("Traversed nodes", s.expanded_nodes.to_string()),
            ("Number of turning points", s.turning_points.to_string()),
            ("Turning angle (deg)", format!("{:.2}", s.turning_angle_deg)),
            ("Planning time (ms)", format!("{:.3}", s.planning_time_ms)),
            ("Minimum clearance (m)", format!("{:.2}", s.min_clearance_m)),
            (
                "Max cross-track error (m)",
                format!("{:.2}", s.max_cross_track_error_m),
            ),
            ("Encounters", s.encounters.to_string()),
            ("Replans", s.replans.to_string()),
            (
                "Outcome",
                format!("{:?}", s.end_reason.unwrap_or(EndReason::Timeout)),
            ),
            (
                "Wall time of the request (ms)",
                format!("{:.1}", wall_s * 1e3),
            ),
            (
                "Simulated / wall time",
                format!("{:.0}x real time", s.total_time_s / wall_s.max(1e-9)),
            ),
        ];
        for (k, v) in rows {
            writeln!(f, "| {k:<30} | {v:>14} |")?;
        }
        Ok(())
    }
}
