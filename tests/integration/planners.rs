//! Planner behaviour on generated grids: classic A* against an independent
//! Dijkstra, improved A*'s guarantees (no corner cutting, smoothed segments
//! clear of obstacles, never longer, never "no path" while one exists), and
//! metrics that anyone can recompute from the returned path.

use crate::common::oracle;

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::jps::Jps;
use auv_planner::plan::search::{search, Moves, SearchParams};
use auv_planner::plan::{
    AStar, Budget, GlobalPlanner, Heuristic, ImprovedAStar, OwnValue, OwnValues, PlanOptions,
    PlanOutcome, PlanProblem, Workspace, ALLOW_CORNER_CUTTING, HEURISTIC_WEIGHT, MIN_OBSTACLE_RATE,
};
use proptest::prelude::*;

/// A deterministic random grid from a seed (xorshift), `density` in percent.
fn random_grid(width: u32, height: u32, density: u32, seed: u64) -> Grid {
    let mut s = seed | 1;
    let blocked: Vec<bool> = (0..width * height)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 100) < u64::from(density)
        })
        .collect();
    Grid::from_blocked(width, height, &blocked)
}

fn free_cells(g: &Grid) -> Vec<Cell> {
    (0..g.height())
        .flat_map(|y| (0..g.width()).map(move |x| Cell::new(x, y)))
        .filter(|&c| g.is_free(c))
        .collect()
}

/// The optimal length by the shared oracle (Dijkstra written in the tests).
fn dijkstra(g: &Grid, start: Cell, goal: Cell, corner_cutting: bool) -> Option<f64> {
    oracle::least_cost(
        oracle::xy(start),
        oracle::xy(goal),
        oracle::grid_step(g, corner_cutting),
    )
}

fn plan(
    planner: &dyn GlobalPlanner,
    g: &Grid,
    start: Cell,
    goal: Cell,
    options: &PlanOptions,
) -> PlanOutcome {
    let problem = PlanProblem::new(g, start, goal, 1.0, options).unwrap();
    planner
        .plan(&problem, &mut Workspace::new(), &Budget::unlimited())
        .unwrap()
}

/// Whether the segment between two cell centres meets the closed square of
/// `(cx, cy)`: separating-axis test (independent of the crate's clipping).
fn segment_meets_square(a: Cell, b: Cell, cx: u32, cy: u32) -> bool {
    let (ax, ay) = (f64::from(a.x) + 0.5, f64::from(a.y) + 0.5);
    let (bx, by) = (f64::from(b.x) + 0.5, f64::from(b.y) + 0.5);
    let (x0, y0, x1, y1) = (
        f64::from(cx),
        f64::from(cy),
        f64::from(cx) + 1.0,
        f64::from(cy) + 1.0,
    );
    if ax.max(bx) < x0 || ax.min(bx) > x1 || ay.max(by) < y0 || ay.min(by) > y1 {
        return false;
    }
    // The square's corners must not all lie strictly on one side of the line.
    let side = |px: f64, py: f64| (bx - ax) * (py - ay) - (by - ay) * (px - ax);
    let s = [side(x0, y0), side(x1, y0), side(x0, y1), side(x1, y1)];
    !(s.iter().all(|&v| v > 1e-12) || s.iter().all(|&v| v < -1e-12))
}

/// Every check a returned path must pass, whatever the grid.
fn assert_valid(g: &Grid, start: Cell, goal: Cell, out: &PlanOutcome, corner_cutting: bool) {
    assert_eq!(out.raw_path.first(), Some(&start));
    assert_eq!(out.raw_path.last(), Some(&goal));
    assert_eq!(out.path.first(), Some(&start));
    assert_eq!(out.path.last(), Some(&goal));
    for w in out.raw_path.windows(2) {
        let (dx, dy) = (
            i64::from(w[1].x) - i64::from(w[0].x),
            i64::from(w[1].y) - i64::from(w[0].y),
        );
        assert!(
            dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0),
            "not a grid step: {w:?}"
        );
        assert!(g.is_free(w[1]));
        if dx != 0 && dy != 0 && !corner_cutting {
            assert!(
                g.is_free(Cell::new(w[1].x, w[0].y)) && g.is_free(Cell::new(w[0].x, w[1].y)),
                "corner cut at {w:?}"
            );
        }
    }
    // Metrics recomputed from the returned paths, by the paper's formulas.
    let m = &out.metrics;
    assert!((m.raw_path_length_m - length_cells(&out.raw_path)).abs() < 1e-9);
    assert!((m.path_length_m - length_cells(&out.path)).abs() < 1e-9);
    let (turns, angle) = turning(&out.path);
    assert_eq!(m.turning_points, turns);
    assert!((m.turning_angle_rad - angle).abs() < 1e-9);
    assert!((m.turning_angle_deg - angle.to_degrees()).abs() < 1e-9);
    assert!(
        m.path_length_m <= m.raw_path_length_m + 1e-9,
        "smoothing lengthened the path"
    );
    assert!(m.expanded_nodes >= 1);
    // The clearance, measured over every segment (no shortcut).
    let full = clearance_cells(g, &out.path);
    let got = m.min_clearance_m.unwrap();
    assert!((got - full).abs() < 1e-9, "min clearance {got} vs {full}");
}

/// A path's length between cell centres, cells.
fn length_cells(path: &[Cell]) -> f64 {
    path.windows(2)
        .map(|w| {
            (f64::from(w[1].x) - f64::from(w[0].x)).hypot(f64::from(w[1].y) - f64::from(w[0].y))
        })
        .sum()
}

/// Turning points and the total turning angle (rad): every change of
/// heading between consecutive non-empty segments, each taken in [0, π].
fn turning(path: &[Cell]) -> (u32, f64) {
    let headings: Vec<f64> = path
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| {
            (f64::from(w[1].y) - f64::from(w[0].y)).atan2(f64::from(w[1].x) - f64::from(w[0].x))
        })
        .collect();
    let mut turns = 0;
    let mut total_rad = 0.0;
    for h in headings.windows(2) {
        let mut change = (h[1] - h[0]).abs();
        if change > std::f64::consts::PI {
            change = std::f64::consts::TAU - change;
        }
        if change > 1e-9 {
            turns += 1;
            total_rad += change;
        }
    }
    (turns, total_rad)
}

/// The smallest distance from the path (its segments between cell
/// centres) to a blocked cell's square or the map's edge, cells. Exact:
/// two disjoint convex sets are nearest at a vertex of one of them.
fn clearance_cells(g: &Grid, path: &[Cell]) -> f64 {
    let centre = |c: Cell| (f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
    let (w, h) = (f64::from(g.width()), f64::from(g.height()));
    let mut best = path
        .iter()
        .map(|&c| {
            let (x, y) = centre(c);
            x.min(y).min(w - x).min(h - y)
        })
        .fold(f64::INFINITY, f64::min);
    let segments: Vec<(Cell, Cell)> = if path.len() == 1 {
        vec![(path[0], path[0])]
    } else {
        path.windows(2).map(|s| (s[0], s[1])).collect()
    };
    for (a, b) in segments {
        let (pa, pb) = (centre(a), centre(b));
        for y in 0..g.height() {
            for x in 0..g.width() {
                if g.is_free(Cell::new(x, y)) {
                    continue;
                }
                if segment_meets_square(a, b, x, y) {
                    return 0.0;
                }
                let (x0, y0) = (f64::from(x), f64::from(y));
                let to_square = |(px, py): (f64, f64)| {
                    let dx = (x0 - px).max(px - (x0 + 1.0)).max(0.0);
                    let dy = (y0 - py).max(py - (y0 + 1.0)).max(0.0);
                    dx.hypot(dy)
                };
                let corners = [
                    (x0, y0),
                    (x0 + 1.0, y0),
                    (x0, y0 + 1.0),
                    (x0 + 1.0, y0 + 1.0),
                ];
                let d = corners
                    .iter()
                    .map(|&q| point_to_segment(q, pa, pb))
                    .fold(to_square(pa).min(to_square(pb)), f64::min);
                best = best.min(d);
            }
        }
    }
    best
}

fn point_to_segment(q: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (vx, vy) = (b.0 - a.0, b.1 - a.1);
    let len2 = vx * vx + vy * vy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((q.0 - a.0) * vx + (q.1 - a.1) * vy) / len2).clamp(0.0, 1.0)
    };
    (q.0 - (a.0 + t * vx)).hypot(q.1 - (a.1 + t * vy))
}

fn assert_segments_clear(g: &Grid, path: &[Cell]) {
    for w in path.windows(2) {
        for y in 0..g.height() {
            for x in 0..g.width() {
                if !g.is_free(Cell::new(x, y)) {
                    assert!(
                        !segment_meets_square(w[0], w[1], x, y),
                        "segment {w:?} touches blocked ({x}, {y})"
                    );
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn classic_astar_cost_equals_dijkstra(
        w in 1u32..24, h in 1u32..24, density in 0u32..45, seed: u64, pick: (usize, usize),
        corner_cutting: bool, octile: bool,
    ) {
        let g = random_grid(w, h, density, seed);
        let free = free_cells(&g);
        prop_assume!(!free.is_empty());
        let (start, goal) = (free[pick.0 % free.len()], free[pick.1 % free.len()]);
        let options = PlanOptions {
            own: OwnValues::default().with(&ALLOW_CORNER_CUTTING, OwnValue::Flag(corner_cutting)),
            heuristic: if octile { Heuristic::Octile } else { Heuristic::Euclidean },
            ..PlanOptions::default()
        };
        let out = plan(&AStar, &g, start, goal, &options);
        match dijkstra(&g, start, goal, corner_cutting) {
            Some(cost) => {
                prop_assert!(out.found);
                prop_assert!((out.metrics.raw_path_length_m - cost).abs() < 1e-9,
                    "A* {} vs Dijkstra {}", out.metrics.raw_path_length_m, cost);
                assert_valid(&g, start, goal, &out, corner_cutting);
            }
            None => {
                prop_assert!(!out.found);
                prop_assert!(out.path.is_empty() && out.raw_path.is_empty());
                prop_assert_eq!(out.metrics.expanded_nodes, 0);
            }
        }
    }

    #[test]
    fn jps_cost_equals_dijkstra_and_its_metrics_recompute(
        w in 1u32..24, h in 1u32..24, density in 0u32..45, seed: u64, pick: (usize, usize),
    ) {
        let g = random_grid(w, h, density, seed);
        let free = free_cells(&g);
        prop_assume!(!free.is_empty());
        let (start, goal) = (free[pick.0 % free.len()], free[pick.1 % free.len()]);
        let out = plan(&Jps, &g, start, goal, &PlanOptions::default());
        match dijkstra(&g, start, goal, false) {
            Some(cost) => {
                prop_assert!(out.found);
                prop_assert!((out.metrics.raw_path_length_m - cost).abs() < 1e-9);
                assert_valid(&g, start, goal, &out, false);
            }
            None => prop_assert!(!out.found),
        }
    }

    #[test]
    fn improved_astar_paths_are_valid_and_clear(
        w in 2u32..28, h in 2u32..28, density in 0u32..40, seed: u64, pick: (usize, usize),
    ) {
        let g = random_grid(w, h, density, seed);
        let free = free_cells(&g);
        prop_assume!(free.len() >= 2);
        let (start, goal) = (free[pick.0 % free.len()], free[pick.1 % free.len()]);
        let out = plan(&ImprovedAStar, &g, start, goal, &PlanOptions::default());
        let reachable = dijkstra(&g, start, goal, false);
        prop_assert_eq!(out.found, reachable.is_some(), "improved A* must find a path whenever one exists");
        if let Some(optimal) = reachable {
            assert_valid(&g, start, goal, &out, false);
            assert_segments_clear(&g, &out.path);
            prop_assert!(out.metrics.raw_path_length_m >= optimal - 1e-9);
            let p = oracle::obstacle_rate(&g, start, goal);
            prop_assert!((out.metrics.heuristic_weight - (1.0 - p.max(0.05).ln())).abs() < 1e-12);
        }
    }

    #[test]
    fn smoothing_keeps_the_clearance(
        w in 4u32..24, h in 4u32..24, density in 0u32..25, seed: u64, pick: (usize, usize), tenths in 1u32..20,
    ) {
        let g = random_grid(w, h, density, seed);
        let free = free_cells(&g);
        prop_assume!(free.len() >= 2);
        let (start, goal) = (free[pick.0 % free.len()], free[pick.1 % free.len()]);
        let clearance = f64::from(tenths) / 10.0;
        let options = PlanOptions { clearance_m: clearance, ..PlanOptions::default() };
        let out = plan(&ImprovedAStar, &g, start, goal, &options);
        prop_assume!(out.found);
        for seg in out.path.windows(2) {
            // Straight runs of the raw path are kept as they are; every
            // other segment is a shortcut and must keep the clearance.
            if is_run(&out.raw_path, seg) {
                continue;
            }
            let (a, b) = (auv_planner::grid::los::centre(seg[0]), auv_planner::grid::los::centre(seg[1]));
            for y in 0..g.height() {
                for x in 0..g.width() {
                    if g.is_free(Cell::new(x, y)) {
                        continue;
                    }
                    // Dense sampling of the segment against the square.
                    let d = (0..=400).map(|k| {
                        let t = f64::from(k) / 400.0;
                        let p = a + (b - a) * t;
                        let dx = (f64::from(x) - p.x).max(p.x - f64::from(x + 1)).max(0.0);
                        let dy = (f64::from(y) - p.y).max(p.y - f64::from(y + 1)).max(0.0);
                        dx.hypot(dy)
                    }).fold(f64::INFINITY, f64::min);
                    prop_assert!(d >= clearance - 0.02, "shortcut {:?} passes {} from ({}, {})", seg, d, x, y);
                }
            }
        }
    }
}

/// Whether `seg` joins two cells of the raw path by a straight run of it.
fn is_run(raw: &[Cell], seg: &[Cell]) -> bool {
    let (Some(i), Some(j)) = (
        raw.iter().position(|&c| c == seg[0]),
        raw.iter().position(|&c| c == seg[1]),
    ) else {
        return false;
    };
    if j <= i {
        return false;
    }
    let run = &raw[i..=j];
    turning(run).0 == 0
}

#[test]
fn five_directions_fall_back_to_eight_in_a_bay() {
    // The start sits in a bay that opens away from the goal: none of the five
    // directions facing east leads out.
    let g = Grid::from_rows_str(&[
        "..........",
        ".@@@@@@@..",
        "......S@..",
        ".@@@@@@@..",
        "..........",
    ])
    .unwrap();
    let (start, goal) = (Cell::new(6, 2), Cell::new(9, 2));
    let out = plan(&ImprovedAStar, &g, start, goal, &PlanOptions::default());
    assert!(out.found);
    assert!(out.metrics.fallback_used);
    assert_valid(&g, start, goal, &out, false);
    assert_segments_clear(&g, &out.path);
    // Both passes are counted. The first expands the start alone (each of
    // the five directions facing the goal is blocked) and finds nothing;
    // the second, with all eight, is the same weighted search run alone.
    let pass = |moves| {
        let params = SearchParams {
            heuristic: PlanOptions::default().heuristic,
            weight: out.metrics.heuristic_weight,
            corner_cutting: false,
            moves,
        };
        search(
            &g,
            start,
            goal,
            &params,
            &mut Workspace::new(),
            &Budget::unlimited(),
        )
        .unwrap()
    };
    let (five, eight) = (pass(Moves::FiveTowardGoal), pass(Moves::Eight));
    assert_eq!((five.expanded, five.path.is_none()), (1, true));
    assert_eq!(out.metrics.expanded_nodes, 1 + eight.expanded);
    assert_eq!(out.raw_path, eight.path.unwrap());
}

#[test]
fn no_fallback_on_an_open_map() {
    let g = Grid::open(40, 30);
    let out = plan(
        &ImprovedAStar,
        &g,
        Cell::new(0, 0),
        Cell::new(39, 29),
        &PlanOptions::default(),
    );
    assert!(out.found && !out.metrics.fallback_used);
    // Open map: the smoothed path is the straight line.
    assert_eq!(out.path, vec![Cell::new(0, 0), Cell::new(39, 29)]);
    assert_eq!(out.metrics.turning_points, 0);
    assert!((out.metrics.path_length_m - 39f64.hypot(29.0)).abs() < 1e-9);
}

#[test]
fn improved_expands_fewer_nodes_than_classic_on_open_grids() {
    for (w, h, density, seed) in [
        (64, 64, 0, 1),
        (64, 64, 5, 2),
        (100, 60, 10, 3),
        (128, 128, 15, 4),
    ] {
        let g = random_grid(w, h, density, seed);
        let free = free_cells(&g);
        // Not on a pure diagonal, where classic A* already expands only the path.
        let row = h * 2 / 3;
        let goal = *free.iter().rev().find(|c| c.y == row).unwrap();
        let start = free[0];
        let a = plan(&AStar, &g, start, goal, &PlanOptions::default());
        let b = plan(&ImprovedAStar, &g, start, goal, &PlanOptions::default());
        assert!(a.found && b.found);
        assert!(
            b.metrics.expanded_nodes < a.metrics.expanded_nodes,
            "{w}×{h} {density}%: improved {} vs classic {}",
            b.metrics.expanded_nodes,
            a.metrics.expanded_nodes
        );
    }
}

#[test]
fn the_obstacle_rate_may_be_taken_over_the_whole_map() {
    // The start–goal rectangle (columns and rows 0..4) is open; 30 of the
    // 100 cells, all outside it, are blocked.
    let rows: Vec<String> = (0..10)
        .map(|y| {
            (0..10)
                .map(|x| if y >= 5 && x < 6 { '@' } else { '.' })
                .collect()
        })
        .collect();
    let g = Grid::from_rows(&rows, u64::MAX).unwrap();
    let (s, t) = (Cell::new(0, 0), Cell::new(3, 3));
    let rectangle = plan(&ImprovedAStar, &g, s, t, &PlanOptions::default());
    assert_eq!(rectangle.metrics.obstacle_rate, 0.0);
    assert_eq!(rectangle.metrics.heuristic_weight, 1.0 - 0.05f64.ln());
    let option = auv_planner::plan::kind::own_option("whole_map_obstacle_rate").unwrap();
    let options = PlanOptions {
        own: OwnValues::default().with(option, OwnValue::Flag(true)),
        ..PlanOptions::default()
    };
    let whole = plan(&ImprovedAStar, &g, s, t, &options);
    assert_eq!(whole.metrics.obstacle_rate, 0.3);
    assert_eq!(whole.metrics.heuristic_weight, 1.0 - 0.3f64.ln());
    // Classic A* does not own it: a request that runs only classic A* and
    // sets it is refused at the option.
    let body = serde_json::json!({"grid": {"rows": rows}, "start": {"x": 0, "y": 0},
        "goal": {"x": 3, "y": 3}, "planners": ["astar"],
        "options": {"whole_map_obstacle_rate": true}});
    let err = auv_planner::wire::plan_json(
        body.to_string().as_bytes(),
        &auv_planner::wire::Limits { max_cells: 1 << 20 },
        &mut Workspace::new(),
        &Budget::unlimited(),
    )
    .unwrap_err();
    assert_eq!(err.pointer, "/options/whole_map_obstacle_rate");
}

#[test]
fn heuristic_weight_override_and_clamp() {
    let g = Grid::open(20, 20);
    let (s, t) = (Cell::new(0, 0), Cell::new(19, 19));
    // An empty rectangle has P = 0, clamped to 0.05: w = 1 + ln 20.
    let out = plan(&ImprovedAStar, &g, s, t, &PlanOptions::default());
    assert!((out.metrics.heuristic_weight - (1.0 + 20f64.ln())).abs() < 1e-12);
    assert_eq!(out.metrics.obstacle_rate, 0.0);
    let options = PlanOptions {
        own: OwnValues::default().with(&HEURISTIC_WEIGHT, OwnValue::Number(1.0)),
        ..PlanOptions::default()
    };
    assert_eq!(
        plan(&ImprovedAStar, &g, s, t, &options)
            .metrics
            .heuristic_weight,
        1.0
    );
    let options = PlanOptions {
        own: OwnValues::default().with(&MIN_OBSTACLE_RATE, OwnValue::Number(0.5)),
        ..PlanOptions::default()
    };
    let w = plan(&ImprovedAStar, &g, s, t, &options)
        .metrics
        .heuristic_weight;
    assert!((w - (1.0 - 0.5f64.ln())).abs() < 1e-12);
}

#[test]
fn unreachable_goal_is_answered_without_searching() {
    // A wall across a 1000×1000 grid: the goal's component differs, so no
    // expansion happens at all, even with an inflated weight.
    let mut rows = vec![".".repeat(1000); 1000];
    rows[500] = "@".repeat(1000);
    let g = Grid::from_rows(&rows, u64::MAX).unwrap();
    for planner in [&AStar as &dyn GlobalPlanner, &ImprovedAStar] {
        let options = PlanOptions {
            own: OwnValues::default().with(&HEURISTIC_WEIGHT, OwnValue::Number(2.6)),
            ..PlanOptions::default()
        };
        let out = plan(planner, &g, Cell::new(0, 0), Cell::new(999, 999), &options);
        assert!(!out.found);
        assert_eq!(out.metrics.expanded_nodes, 0);
    }
}

#[test]
fn deadline_and_cancel_stop_the_search() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    use std::time::{Duration, Instant};
    let g = random_grid(600, 600, 20, 9);
    let free = free_cells(&g);
    let options = PlanOptions::default();
    let problem = PlanProblem::new(&g, free[0], free[free.len() - 1], 1.0, &options).unwrap();
    let expired =
        Budget::unlimited().with_deadline(Instant::now() - Duration::from_secs(1), Duration::ZERO);
    let err = AStar
        .plan(&problem, &mut Workspace::new(), &expired)
        .unwrap_err();
    assert!(err.to_string().contains("deadline"), "{err}");
    let flag = Arc::new(AtomicBool::new(true));
    let cancelled = Budget::unlimited().with_cancel_flag(flag);
    let err = AStar
        .plan(&problem, &mut Workspace::new(), &cancelled)
        .unwrap_err();
    assert!(err.to_string().contains("cancelled"), "{err}");
}

#[test]
fn corner_cutting_option_changes_classic_paths() {
    // The diagonal (0,1) → (1,0) passes the blocked corner of (0,0).
    let g = Grid::from_rows_str(&["@..", "...", "..."]).unwrap();
    let (s, t) = (Cell::new(0, 1), Cell::new(1, 0));
    let strict = plan(&AStar, &g, s, t, &PlanOptions::default());
    assert_eq!(strict.metrics.raw_path_length_m, 2.0);
    let cutting = PlanOptions {
        own: OwnValues::default().with(&ALLOW_CORNER_CUTTING, OwnValue::Flag(true)),
        ..PlanOptions::default()
    };
    let cut = plan(&AStar, &g, s, t, &cutting);
    assert!((cut.metrics.raw_path_length_m - std::f64::consts::SQRT_2).abs() < 1e-12);
    // Improved A* ignores the option: it never cuts corners.
    let improved = plan(&ImprovedAStar, &g, s, t, &cutting);
    assert_eq!(improved.metrics.raw_path_length_m, 2.0);
}

#[test]
fn a_planner_asked_for_an_option_it_refuses_answers_so() {
    use auv_planner::plan::theta::ThetaStar;
    use auv_planner::plan::{PlanError, Unsupported};
    let g = Grid::open(8, 8);
    let refused = |planner: &dyn GlobalPlanner, options: PlanOptions| {
        let problem =
            PlanProblem::new(&g, Cell::new(0, 0), Cell::new(7, 7), 1.0, &options).unwrap();
        match planner.plan(&problem, &mut Workspace::new(), &Budget::unlimited()) {
            Err(PlanError::Unsupported(Unsupported { option, .. })) => option,
            other => panic!("{other:?}"),
        }
    };
    let hull = PlanOptions {
        vehicle_radius_m: 0.5,
        ..PlanOptions::default()
    };
    assert_eq!(refused(&Jps, hull), "vehicle_radius_m");
    let soft = PlanOptions {
        clearance_weight: 1.0,
        ..PlanOptions::default()
    };
    assert_eq!(refused(&ThetaStar, soft), "clearance_weight");
}
