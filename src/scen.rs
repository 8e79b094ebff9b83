//! MovingAI scenario files (`.map.scen`) and the benchmark runner behind
//! `auv-planner scen`: every query is planned with classic and improved A*
//! on one grid with one reused workspace, and compared with the file's
//! optimal length.

use std::time::Instant;

use serde::Serialize;

use crate::grid::{Cell, Grid};
use crate::plan::{
    metrics, AStar, Budget, GlobalPlanner, ImprovedAStar, PlanOptions, PlanProblem, PlannerKind,
    Workspace,
};

/// One query of a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// 1-based line number in the file.
    pub line: usize,
    pub bucket: u32,
    /// The map's basename.
    pub map: String,
    pub width: u32,
    pub height: u32,
    pub start: Cell,
    pub goal: Cell,
    /// Shortest 8-connected path cost without corner cutting, in cells.
    pub optimal_length: f64,
}

/// A scenario file that could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("scenario file, line {line}: {message}")]
pub struct ScenError {
    pub line: usize,
    pub message: String,
}

/// Parses a `.scen` file: a `version` line, then 9 whitespace-separated fields per query.
pub fn parse(text: &str) -> Result<Vec<Scenario>, ScenError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if l.trim_start().starts_with("version") => {}
        _ => {
            return Err(ScenError {
                line: 1,
                message: "expected a `version` line".into(),
            })
        }
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let line_no = i + 1;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        let err = |message: String| ScenError {
            line: line_no,
            message,
        };
        if fields.len() != 9 {
            return Err(err(format!("expected 9 fields, found {}", fields.len())));
        }
        let int = |k: usize| {
            fields[k]
                .parse::<u32>()
                .map_err(|_| err(format!("field {} is not a count: {:?}", k + 1, fields[k])))
        };
        let optimal_length: f64 = fields[8]
            .parse()
            .map_err(|_| err(format!("optimal length is not a number: {:?}", fields[8])))?;
        out.push(Scenario {
            line: line_no,
            bucket: int(0)?,
            map: fields[1]
                .rsplit(['/', '\\'])
                .next()
                .unwrap_or(fields[1])
                .to_string(),
            width: int(2)?,
            height: int(3)?,
            start: Cell::new(int(4)?, int(5)?),
            goal: Cell::new(int(6)?, int(7)?),
            optimal_length,
        });
    }
    Ok(out)
}

/// Largest difference from a file's optimal length still counted as equal.
/// The files print lengths with 6 significant digits (`%g`) or more, so the
/// rounding is at most half a unit in the 6th digit, and never below 0.0051
/// (the 2-decimal files).
pub fn length_tolerance(optimal_length: f64) -> f64 {
    (5.1e-6 * optimal_length).max(0.0051)
}

/// A query whose classic-A* length differs from the file's optimum.
#[derive(Debug, Clone, Serialize)]
pub struct Mismatch {
    pub line: usize,
    pub start: Cell,
    pub goal: Cell,
    pub optimal_length: f64,
    /// `None` when classic A* found no path.
    pub astar_length: Option<f64>,
}

/// What `auv-planner scen` reports.
#[derive(Debug, Clone, Serialize)]
pub struct ScenSummary {
    pub map: String,
    pub scenarios: usize,
    /// Queries whose classic-A* length equals the optimal length.
    pub astar_optimal: usize,
    pub mismatches: Vec<Mismatch>,
    pub mean_expanded_astar: f64,
    pub mean_expanded_improved: f64,
    /// `mean_expanded_improved / mean_expanded_astar`.
    pub expansion_ratio: f64,
    /// Mean of improved smoothed length / optimal length.
    pub mean_length_ratio_improved: f64,
    /// Mean of improved raw (unsmoothed) length / optimal length.
    pub mean_raw_length_ratio_improved: f64,
    pub mean_turning_points_astar: f64,
    pub mean_turning_points_improved: f64,
    /// Queries where improved A* found a path (every query of a valid file).
    pub improved_found: usize,
    /// Queries where improved A* needed the eight-direction fallback.
    pub improved_fallbacks: usize,
    pub time_per_query_astar_ms: f64,
    pub time_per_query_improved_ms: f64,
}

/// Checks that every query fits the map.
pub fn check_against(grid: &Grid, scenarios: &[Scenario]) -> Result<(), ScenError> {
    for s in scenarios {
        let err = |message: String| {
            Err(ScenError {
                line: s.line,
                message,
            })
        };
        if (s.width, s.height) != (grid.width(), grid.height()) {
            return err(format!(
                "the query is for a {}×{} map, the map is {}×{}",
                s.width,
                s.height,
                grid.width(),
                grid.height()
            ));
        }
        for (what, c) in [("start", s.start), ("goal", s.goal)] {
            if !grid.is_free(c) {
                return err(format!("{what} {c} is outside the map or blocked"));
            }
        }
    }
    Ok(())
}

/// One scenario planned with `planner` on cells of 1, and the seconds it took.
fn plan_timed(
    planner: &dyn GlobalPlanner,
    grid: &Grid,
    s: &Scenario,
    options: &PlanOptions,
    ws: &mut Workspace,
    budget: &Budget,
) -> (crate::plan::PlanOutcome, f64) {
    let problem = PlanProblem {
        grid,
        start: s.start,
        goal: s.goal,
        resolution_m: 1.0,
        options,
    };
    let t = Instant::now();
    let out = planner
        .plan(&problem, ws, budget)
        .expect("no budget, endpoints checked");
    (out, t.elapsed().as_secs_f64())
}

/// Plans every scenario with both planners (classic raw, improved smoothed)
/// and summarises. `progress` is called after each query with (done, total).
pub fn run(
    map_name: &str,
    grid: &Grid,
    scenarios: &[Scenario],
    options: &PlanOptions,
    mut progress: impl FnMut(usize, usize),
) -> ScenSummary {
    let mut ws = Workspace::new();
    let budget = Budget::unlimited();
    let n = scenarios.len();
    let mut summary = ScenSummary {
        map: map_name.to_string(),
        scenarios: n,
        astar_optimal: 0,
        mismatches: Vec::new(),
        mean_expanded_astar: 0.0,
        mean_expanded_improved: 0.0,
        expansion_ratio: 0.0,
        mean_length_ratio_improved: 0.0,
        mean_raw_length_ratio_improved: 0.0,
        mean_turning_points_astar: 0.0,
        mean_turning_points_improved: 0.0,
        improved_found: 0,
        improved_fallbacks: 0,
        time_per_query_astar_ms: 0.0,
        time_per_query_improved_ms: 0.0,
    };
    let (mut astar_s, mut improved_s) = (0.0, 0.0);
    let mut ratio_count = 0usize;
    for (done, s) in scenarios.iter().enumerate() {
        let (a, seconds) = plan_timed(&AStar, grid, s, options, &mut ws, &budget);
        astar_s += seconds;
        let (b, seconds) = plan_timed(&ImprovedAStar, grid, s, options, &mut ws, &budget);
        improved_s += seconds;

        let length = a.found.then_some(a.metrics.raw_path_length_m);
        match length {
            Some(l) if (l - s.optimal_length).abs() <= length_tolerance(s.optimal_length) => {
                summary.astar_optimal += 1
            }
            _ => summary.mismatches.push(Mismatch {
                line: s.line,
                start: s.start,
                goal: s.goal,
                optimal_length: s.optimal_length,
                astar_length: length,
            }),
        }
        summary.mean_expanded_astar += a.metrics.expanded_nodes as f64;
        summary.mean_expanded_improved += b.metrics.expanded_nodes as f64;
        summary.mean_turning_points_astar += f64::from(a.metrics.turning_points);
        summary.mean_turning_points_improved += f64::from(b.metrics.turning_points);
        summary.improved_fallbacks += usize::from(b.metrics.fallback_used);
        summary.improved_found += usize::from(b.found);
        if s.optimal_length > 0.0 && b.found {
            summary.mean_length_ratio_improved += b.metrics.path_length_m / s.optimal_length;
            summary.mean_raw_length_ratio_improved +=
                metrics::path_length_cells(&b.raw_path) / s.optimal_length;
            ratio_count += 1;
        }
        progress(done + 1, n);
    }
    let nf = n.max(1) as f64;
    summary.mean_expanded_astar /= nf;
    summary.mean_expanded_improved /= nf;
    summary.expansion_ratio =
        summary.mean_expanded_improved / summary.mean_expanded_astar.max(f64::MIN_POSITIVE);
    summary.mean_turning_points_astar /= nf;
    summary.mean_turning_points_improved /= nf;
    summary.mean_length_ratio_improved /= ratio_count.max(1) as f64;
    summary.mean_raw_length_ratio_improved /= ratio_count.max(1) as f64;
    summary.time_per_query_astar_ms = astar_s * 1e3 / nf;
    summary.time_per_query_improved_ms = improved_s * 1e3 / nf;
    summary
}

/// One planner over a scenario file (`auv-planner scen --planners`).
#[derive(Debug, Clone, Serialize)]
pub struct PlannerScen {
    pub planner: PlannerKind,
    /// Queries where it found a path.
    pub found: usize,
    /// For a planner that is optimal on the point robot's moves (its raw
    /// length is the shortest): queries whose raw length equals the file's
    /// optimum. `null` for the others.
    pub optimal: Option<usize>,
    /// Lines (1-based) where an optimal planner's length differs.
    pub mismatched_lines: Vec<usize>,
    pub mean_expanded: f64,
    /// Mean of returned length / optimal length, over the found paths.
    pub mean_length_ratio: f64,
    /// Mean of raw length / optimal length, over the found paths.
    pub mean_raw_length_ratio: f64,
    pub mean_turning_points: f64,
    pub time_per_query_ms: f64,
}

/// Plans every scenario with each of `planners` in turn (each with its own
/// pass over the file, so that each has the caches to itself) and
/// summarises each. `progress` gets (done, total) over all passes.
pub fn run_planners(
    grid: &Grid,
    scenarios: &[Scenario],
    options: &PlanOptions,
    planners: &[PlannerKind],
    mut progress: impl FnMut(usize, usize),
) -> Vec<PlannerScen> {
    let mut ws = Workspace::new();
    let budget = Budget::unlimited();
    let total = scenarios.len() * planners.len();
    let mut done = 0;
    planners
        .iter()
        .map(|&kind| {
            let planner = kind.planner();
            let optimal = planner.optimal();
            let mut row = PlannerScen {
                planner: kind,
                found: 0,
                optimal: optimal.then_some(0),
                mismatched_lines: Vec::new(),
                mean_expanded: 0.0,
                mean_length_ratio: 0.0,
                mean_raw_length_ratio: 0.0,
                mean_turning_points: 0.0,
                time_per_query_ms: 0.0,
            };
            let (mut seconds, mut ratios) = (0.0, 0usize);
            for s in scenarios {
                let (out, took) = plan_timed(planner, grid, s, options, &mut ws, &budget);
                seconds += took;
                row.found += usize::from(out.found);
                row.mean_expanded += out.metrics.expanded_nodes as f64;
                row.mean_turning_points += f64::from(out.metrics.turning_points);
                let raw = out.metrics.raw_path_length_m;
                if let Some(n) = row.optimal.as_mut() {
                    if out.found
                        && (raw - s.optimal_length).abs() <= length_tolerance(s.optimal_length)
                    {
                        *n += 1;
                    } else {
                        row.mismatched_lines.push(s.line);
                    }
                }
                if out.found && s.optimal_length > 0.0 {
                    row.mean_length_ratio += out.metrics.path_length_m / s.optimal_length;
                    row.mean_raw_length_ratio += raw / s.optimal_length;
                    ratios += 1;
                }
                done += 1;
                progress(done, total);
            }
            let n = scenarios.len().max(1) as f64;
            row.mean_expanded /= n;
            row.mean_turning_points /= n;
            row.mean_length_ratio /= ratios.max(1) as f64;
            row.mean_raw_length_ratio /= ratios.max(1) as f64;
            row.time_per_query_ms = seconds * 1e3 / n;
            row
        })
        .collect()
}

/// The rows of [`run_planners`] as a table.
pub struct PlannerTable<'a>(pub &'a [PlannerScen]);

/// `auv-planner scen --planners … --json`: the map, the number of queries
/// and each planner's row.
#[derive(Debug, Serialize)]
pub struct PlannerReport<'a> {
    pub map: &'a str,
    pub scenarios: usize,
    pub planners: &'a [PlannerScen],
}

impl std::fmt::Display for PlannerTable<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{:<16} {:>7} {:>9} {:>13} {:>9} {:>9} {:>7} {:>12}",
            "planner", "found", "optimal", "mean expanded", "length", "raw", "turns", "ms / query"
        )?;
        for r in self.0 {
            writeln!(
                f,
                "{:<16} {:>7} {:>9} {:>13.1} {:>9.4} {:>9.4} {:>7.2} {:>12.4}",
                r.planner.as_str(),
                r.found,
                r.optimal.map_or_else(|| "-".to_string(), |n| n.to_string()),
                r.mean_expanded,
                r.mean_length_ratio,
                r.mean_raw_length_ratio,
                r.mean_turning_points,
                r.time_per_query_ms
            )?;
        }
        writeln!(f, "(length and raw: mean ratio to the file's optimum)")
    }
}

impl std::fmt::Display for ScenSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "map                          {}", self.map)?;
        writeln!(f, "scenarios run                {}", self.scenarios)?;
        writeln!(
            f,
            "A* length = optimal          {} / {}{}",
            self.astar_optimal,
            self.scenarios,
            if self.mismatches.is_empty() {
                ""
            } else {
                "  (MISMATCHES below)"
            }
        )?;
        writeln!(
            f,
            "mean expanded nodes          A* {:.1}   improved A* {:.1}",
            self.mean_expanded_astar, self.mean_expanded_improved
        )?;
        writeln!(
            f,
            "expansion ratio              {:.3} (improved / A*, {:+.1} %)",
            self.expansion_ratio,
            (self.expansion_ratio - 1.0) * 100.0
        )?;
        writeln!(
            f,
            "improved length / optimal    {:.4} smoothed, {:.4} raw",
            self.mean_length_ratio_improved, self.mean_raw_length_ratio_improved
        )?;
        writeln!(
            f,
            "mean turning points          A* {:.2}   improved A* {:.2}",
            self.mean_turning_points_astar, self.mean_turning_points_improved
        )?;
        writeln!(
            f,
            "improved A* fallbacks        {}",
            self.improved_fallbacks
        )?;
        writeln!(
            f,
            "time per query               A* {:.3} ms   improved A* {:.3} ms",
            self.time_per_query_astar_ms, self.time_per_query_improved_ms
        )?;
        for m in &self.mismatches {
            writeln!(
                f,
                "  line {}: {} -> {}: optimal {} but A* {}",
                m.line,
                m.start,
                m.goal,
                m.optimal_length,
                m.astar_length
                    .map_or("found no path".to_string(), |l| format!("{l:.5}"))
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_tabs_spaces_and_directory_prefixes() {
        let text = "version 1.0\n61 maps/bgmaps/AR0011SR.map 512 512 210 395 87 201 244.95\n\
                    0\tBerlin_0_256.map\t256\t256\t248\t165\t249\t164\t2.00000000\n\n";
        let s = parse(text).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].map, "AR0011SR.map");
        assert_eq!(
            (s[0].start, s[0].goal),
            (Cell::new(210, 395), Cell::new(87, 201))
        );
        assert_eq!(s[0].optimal_length, 244.95);
        assert_eq!((s[1].line, s[1].bucket, s[1].width), (3, 0, 256));
    }

    #[test]
    fn rejects_bad_files() {
        assert_eq!(parse("1 a 1 1 0 0 0 0 0").unwrap_err().line, 1);
        assert_eq!(parse("version 1\n1 a 1 1 0 0 0 0").unwrap_err().line, 2);
        assert!(parse("version 1\n1 a 1 1 0 0 0 x 0").is_err());
    }

    #[test]
    fn tolerance_follows_printed_precision() {
        assert_eq!(length_tolerance(2.0), 0.0051);
        assert!((length_tolerance(4787.0) - 0.0244).abs() < 1e-4);
    }

    #[test]
    fn runs_a_tiny_scenario_set() {
        let grid = Grid::from_rows_str(&["....", ".@@.", "...."]).unwrap();
        let scen = parse("version 1\n0 t.map 4 3 0 1 3 1 5\n0 t.map 4 3 0 0 3 0 3\n").unwrap();
        check_against(&grid, &scen).unwrap();
        let s = run("t.map", &grid, &scen, &PlanOptions::default(), |_, _| {});
        assert_eq!((s.scenarios, s.astar_optimal), (2, 2), "{s}");
        let bad = parse("version 1\n0 t.map 4 3 1 1 3 0 3\n").unwrap();
        assert_eq!(check_against(&grid, &bad).unwrap_err().line, 2);
    }
}
