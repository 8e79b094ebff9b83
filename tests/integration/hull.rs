//! Planning for a hull, checked against a brute-force configuration space
//! and a Dijkstra written here: which cells and steps a hull may use, the
//! optimal cost with the soft clearance cost, and "no path" explained.

use crate::common::oracle;

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{AStar, GlobalPlanner, NoPathReason, PlanOptions, PlanProblem, Workspace};
use auv_planner::plan::{Budget, ImprovedAStar};
use auv_planner::wire::{plan_json, Limits, PlanResponse};

/// Plans a request body through the same decoder and validation as the API.
fn plan(body: &str) -> PlanResponse {
    plan_json(
        body.as_bytes(),
        &Limits { max_cells: 1 << 20 },
        &mut Workspace::new(),
        &Budget::unlimited(),
    )
    .unwrap()
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Blocked squares and the map's outside, brute force.
struct Oracle {
    w: i64,
    h: i64,
    blocked: Vec<(f64, f64)>,
}

impl Oracle {
    fn new(g: &Grid) -> Self {
        let mut blocked = Vec::new();
        for y in 0..g.height() {
            for x in 0..g.width() {
                if !g.is_free(Cell::new(x, y)) {
                    blocked.push((f64::from(x), f64::from(y)));
                }
            }
        }
        Self {
            w: i64::from(g.width()),
            h: i64::from(g.height()),
            blocked,
        }
    }

    fn point(&self, px: f64, py: f64) -> f64 {
        let edge = px.min(py).min(self.w as f64 - px).min(self.h as f64 - py);
        self.blocked
            .iter()
            .map(|&(x, y)| {
                let dx = (x - px).max(px - (x + 1.0)).max(0.0);
                let dy = (y - py).max(py - (y + 1.0)).max(0.0);
                dx.hypot(dy)
            })
            .fold(edge, f64::min)
    }

    /// Smallest clearance along a segment, by dense sampling (1/400 cell)
    /// — enough to tell the thresholds the tests use apart.
    fn segment(&self, a: (f64, f64), b: (f64, f64)) -> f64 {
        (0..=400)
            .map(|k| {
                let t = f64::from(k) / 400.0;
                self.point(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The least cost over the hull's moves, costs as documented for the soft
/// cost, by the shared oracle: a step needs the hull's clearance at its
/// cell, and a diagonal along its whole segment.
fn dijkstra(
    g: &Grid,
    o: &Oracle,
    start: Cell,
    goal: Cell,
    req: f64,
    weight: f64,
    decay: f64,
) -> Option<f64> {
    let (w, h) = (i64::from(g.width()), i64::from(g.height()));
    let centre = |(x, y): oracle::Xy| (x as f64 + 0.5, y as f64 + 0.5);
    let clear: Vec<f64> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if g.is_free(Cell::new(x as u32, y as u32)) {
                let (px, py) = centre((x, y));
                o.point(px, py)
            } else {
                -1.0
            }
        })
        .collect();
    let clear_at = |(x, y): oracle::Xy| {
        if (0..w).contains(&x) && (0..h).contains(&y) {
            clear[(y * w + x) as usize]
        } else {
            -1.0
        }
    };
    let pen = |p| weight * (1.0 - (clear_at(p) - req) / decay).clamp(0.0, 1.0);
    let (s, t) = (oracle::xy(start), oracle::xy(goal));
    if clear_at(s) < req || clear_at(t) < req {
        return None;
    }
    oracle::least_cost(s, t, |a, b| {
        let diagonal = a.0 != b.0 && a.1 != b.1;
        if clear_at(b) < req || (diagonal && o.segment(centre(a), centre(b)) < req - 1e-9) {
            return None;
        }
        let len = if diagonal {
            std::f64::consts::SQRT_2
        } else {
            1.0
        };
        Some(len * (1.0 + 0.5 * (pen(a) + pen(b))))
    })
}

#[test]
fn classic_astar_with_a_hull_and_soft_cost_matches_dijkstra() {
    let mut seed = 99u64;
    let mut checked = (0, 0);
    for case in 0..40 {
        let (w, h) = (18 + case % 7, 14 + case % 5);
        let rate = 0.08 + 0.02 * f64::from(case % 6);
        let blocked: Vec<bool> = (0..w * h).map(|_| lcg(&mut seed) < rate).collect();
        let mut g = Grid::from_blocked(w, h, &blocked);
        let (start, goal) = (Cell::new(2, 2), Cell::new(w - 3, h - 3));
        for c in [start, goal] {
            g.set_blocked(c, false);
        }
        let o = Oracle::new(&g);
        let radius = [0.3, 0.5, 0.62, 0.75, 1.1][case as usize % 5];
        let (weight, decay) = if case % 2 == 0 {
            (0.0, 1.0)
        } else {
            (3.0, 1.5)
        };
        let options = PlanOptions {
            vehicle_radius_m: radius,
            clearance_weight: weight,
            clearance_decay_m: decay,
            smoothing: Some(false),
            ..PlanOptions::default()
        };
        let problem = PlanProblem::new(&g, start, goal, 1.0, &options).unwrap();
        let out = AStar
            .plan(&problem, &mut Workspace::new(), &Budget::unlimited())
            .unwrap();
        let expected = dijkstra(&g, &o, start, goal, radius, weight, decay);
        assert_eq!(
            out.found,
            expected.is_some(),
            "case {case}: {:?}",
            out.no_path
        );
        let Some(best) = expected else {
            assert_eq!(
                out.metrics.expanded_nodes, 0,
                "no path is answered without a search"
            );
            assert!(out.no_path.is_some());
            checked.1 += 1;
            continue;
        };
        // Recompute the found path's cost and check each of its steps.
        let mut cost = 0.0;
        for s in out.raw_path.windows(2) {
            let (a, b) = (
                (f64::from(s[0].x) + 0.5, f64::from(s[0].y) + 0.5),
                (f64::from(s[1].x) + 0.5, f64::from(s[1].y) + 0.5),
            );
            assert!(
                o.segment(a, b) >= radius - 1e-9,
                "case {case}: step {s:?} too close"
            );
            let p = |q: (f64, f64)| {
                weight * (1.0 - (o.point(q.0, q.1) - radius) / decay).clamp(0.0, 1.0)
            };
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            cost += len * (1.0 + 0.5 * (p(a) + p(b)));
        }
        assert!(
            (cost - best).abs() < 1e-6,
            "case {case}: A* cost {cost}, Dijkstra {best}"
        );
        let min = out.metrics.min_clearance_m.unwrap();
        assert!(min >= radius - 1e-9, "case {case}: min clearance {min}");
        // The metric is the full measure over every segment.
        let full = auv_planner::plan::metrics::path_clearance_cells(&g, &out.path).unwrap();
        assert!((min - full).abs() < 1e-9, "case {case}: {min} vs {full}");
        checked.0 += 1;
    }
    // Both kinds of answer were exercised.
    assert!(checked.0 >= 10 && checked.1 >= 3, "{checked:?}");
}

#[test]
fn a_door_too_narrow_for_the_hull_is_explained() {
    // One-cell door at x = 3 in a wall: a point passes, a 0.45 m hull with
    // a 0.1 m margin does not (the door keeps 0.5 m).
    let body = r#"{"grid": {"rows": [".......", ".......", ".......", "@@@.@@@", ".......", ".......", "......."]},
        "start": {"x": 3, "y": 1}, "goal": {"x": 3, "y": 5},
        "options": {"vehicle_radius_m": 0.45, "safety_margin_m": 0.1}}"#;
    let r = plan(body);
    for result in &r.results {
        assert!(!result.found);
        assert_eq!(result.metrics.expanded_nodes, 0);
        let why = result.no_path.as_ref().unwrap();
        assert_eq!(why.reason, NoPathReason::TooNarrow);
        assert!((why.required_clearance_m - 0.55).abs() < 1e-12);
        assert!(
            (why.best_clearance_m.unwrap() - 0.5).abs() < 1e-6,
            "{why:?}"
        );
        assert_eq!(why.narrowest, Some(Cell::new(3, 3)));
    }
    // At 0.5 m the door admits the hull, both planners find it, and the
    // path keeps exactly 0.5 m.
    let body = body.replace("0.45", "0.4");
    let r = plan(&body);
    for result in &r.results {
        assert!(result.found && result.no_path.is_none());
        assert!((result.metrics.min_clearance_m.unwrap() - 0.5).abs() < 1e-9);
    }
    // A wall with no door at all: unreachable, for a point too.
    let body = body.replace("@@@.@@@", "@@@@@@@");
    let r = plan(&body);
    let why = r.results[1].no_path.as_ref().unwrap();
    assert_eq!(
        (why.reason, why.best_clearance_m),
        (NoPathReason::Unreachable, None)
    );
}

#[test]
fn smoothed_hull_paths_keep_their_clearance() {
    let g = Grid::from_rows_str(auv_planner::presets::find("paper-30x30").unwrap().rows).unwrap();
    let (start, goal) = (Cell::new(1, 1), Cell::new(28, 28));
    for radius in [0.0, 0.3, 0.5, 0.7] {
        let options = PlanOptions {
            vehicle_radius_m: radius,
            ..PlanOptions::default()
        };
        let problem = PlanProblem::new(&g, start, goal, 1.0, &options).unwrap();
        let out = ImprovedAStar
            .plan(&problem, &mut Workspace::new(), &Budget::unlimited())
            .unwrap();
        // The paper's map has routes for hulls up to 0.5 m.
        assert_eq!(out.found, radius <= 0.5, "radius {radius}");
        if out.found {
            let o = Oracle::new(&g);
            for s in out.path.windows(2) {
                let c = |c: Cell| (f64::from(c.x) + 0.5, f64::from(c.y) + 0.5);
                assert!(
                    o.segment(c(s[0]), c(s[1])) >= radius - 1e-9,
                    "r {radius}: {s:?}"
                );
            }
        }
    }
}

/// Distance in cells from point (x, y) to the nearest blocked square of
/// `rows` or to the map's edge, by brute force.
fn brute_clearance_cells(rows: &[&str], x: f64, y: f64) -> f64 {
    let (w, h) = (rows[0].len() as f64, rows.len() as f64);
    let mut d = x.min(y).min(w - x).min(h - y);
    for (by, row) in rows.iter().enumerate() {
        for (bx, c) in row.bytes().enumerate() {
            if c != b'.' {
                let dx = (bx as f64 - x).max(x - bx as f64 - 1.0).max(0.0);
                let dy = (by as f64 - y).max(y - by as f64 - 1.0).max(0.0);
                d = d.min(dx.hypot(dy));
            }
        }
    }
    d
}

#[tokio::test]
async fn the_grid_route_samples_the_hull_band_as_the_configuration_space_has_it() {
    use crate::common::post_conforming;
    use axum::http::StatusCode;
    use serde_json::json;
    let rows = ["........", "..@.....", "......@@", "........"];
    let r = post_conforming(
        "/api/v1/grid",
        &json!({"grid": {"rows": rows}, "resolution_m": 2.0, "clearance_m": 1.3}),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    let band = &r.body["hull_band"];
    assert_eq!(band["clearance_m"], 1.3);
    // 32 cells: the most samples a side, 8.
    assert_eq!(band["samples_per_cell"], 8);
    let sampled: Vec<&str> = band["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    assert_eq!(sampled.len(), 4 * 8);
    let mut in_band = 0;
    for (py, row) in sampled.iter().enumerate() {
        assert_eq!(row.len(), 8 * 8);
        for (px, got) in row.chars().enumerate() {
            let (x, y) = ((px as f64 + 0.5) / 8.0, (py as f64 + 0.5) / 8.0);
            let blocked = rows[py / 8].as_bytes()[px / 8] != b'.';
            // 1.3 m on 2 m cells: 0.65 cells.
            let want = match (blocked, brute_clearance_cells(&rows, x, y) < 0.65) {
                (true, _) => '@',
                (false, true) => 'o',
                (false, false) => '.',
            };
            assert_eq!(got, want, "sample ({px}, {py})");
            in_band += usize::from(got == 'o');
        }
    }
    assert!(in_band > 0);
    // The planners use exactly the free cells whose centre lies outside
    // the band.
    let grid = Grid::from_rows_str(&rows).unwrap();
    let hull = grid.hull(0.65, 0.65);
    for y in 0..4 {
        for x in 0..8 {
            let cell = Cell::new(x as u32, y as u32);
            if grid.is_free(cell) {
                assert_eq!(
                    hull.traversable(&grid, cell),
                    brute_clearance_cells(&rows, x as f64 + 0.5, y as f64 + 0.5) >= 0.65,
                    "{cell}"
                );
            }
        }
    }
    let too_wide = post_conforming(
        "/api/v1/grid",
        &json!({"grid": {"rows": rows}, "clearance_m": 33.0}),
    )
    .await;
    assert_eq!(too_wide.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(too_wide.body["pointer"], "/clearance_m");
}
