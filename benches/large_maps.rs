//! Large maps, corner to corner: plan time (criterion) and peak memory per
//! query (a counting allocator) on 1024×1024 and 2048×2048 grids: the
//! Berlin street map scaled up 4× and 8× (each cell becomes a block), and
//! seeded random maps with 20 % obstacles.
//!
//! Also no-go zones burned into a free 2048² map (the scanline, with the
//! check that its rings make polygons): a 100 000-vertex ring, smooth and
//! spiked, and 24 999 thin slivers. Target: 100 000 vertices in under 1 s.
//!
//! Target: a 1024² query in under 50 ms; memory per query a few bytes per
//! cell (the workspace holds 12 bytes per padded cell; the grid keeps 1 byte
//! per cell for the map, 4 for component labels and 4 for the obstacle-rate
//! table, built once per grid and reused by every query on it).

mod common;

use common::figures::{count, criterion_median_s, measured, num, run_started, text, Figures};

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use auv_planner::grid::{Cell, Grid};
use auv_planner::plan::{Budget, PlanOptions, PlanProblem, PlannerKind, Workspace};
use criterion::{criterion_group, criterion_main, Criterion};

/// The system allocator, counting live bytes and their high-water mark.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size
                    - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes allocated at the high-water mark of `f`, above what was live before.
fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed) - before)
}

struct Case {
    name: String,
    grid: Grid,
    start: Cell,
    goal: Cell,
}

/// Each cell of `grid` becomes a `factor`×`factor` block.
fn scaled(grid: &Grid, factor: u32) -> Grid {
    let (w, h) = (grid.width() * factor, grid.height() * factor);
    let blocked: Vec<bool> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| !grid.is_free(Cell::new(x / factor, y / factor)))
        .collect();
    Grid::from_blocked(w, h, &blocked)
}

/// Blocked cells with probability `rate`, from a fixed seed.
fn random(side: u32, rate: f64, mut seed: u64) -> Grid {
    let blocked: Vec<bool> = (0..u64::from(side) * u64::from(side))
        .map(|_| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) < rate
        })
        .collect();
    Grid::from_blocked(side, side, &blocked)
}

/// The free cells nearest the top-left and bottom-right corners that are
/// joined by a path.
fn corners(grid: &Grid) -> (Cell, Cell) {
    let (w, h) = (grid.width(), grid.height());
    let near = |from_end: bool| {
        (0..w.min(h)).flat_map(move |r| {
            (0..=r).flat_map(move |k| {
                let cells = [(k, r), (r, k)];
                cells.into_iter().map(move |(x, y)| {
                    if from_end {
                        Cell::new(w - 1 - x, h - 1 - y)
                    } else {
                        Cell::new(x, y)
                    }
                })
            })
        })
    };
    for start in near(false).filter(|&c| grid.is_free(c)).take(64) {
        if let Some(goal) = near(true)
            .filter(|&c| grid.is_free(c))
            .take(64)
            .find(|&g| grid.connected(start, g))
        {
            return (start, goal);
        }
    }
    panic!("no connected corners");
}

fn cases() -> Vec<Case> {
    let (berlin, _) = common::load("Berlin_0_256.map");
    let mut out = Vec::new();
    for (name, grid) in [
        ("berlin-x4-1024", scaled(&berlin, 4)),
        ("random20-1024", random(1024, 0.2, 1)),
        ("berlin-x8-2048", scaled(&berlin, 8)),
        ("random20-2048", random(2048, 0.2, 2)),
    ] {
        let (start, goal) = corners(&grid);
        out.push(Case {
            name: name.to_string(),
            grid,
            start,
            goal,
        });
    }
    out
}

fn plan(case: &Case, kind: PlannerKind, ws: &mut Workspace) -> auv_planner::plan::PlanOutcome {
    let options = PlanOptions::default();
    let problem = PlanProblem::new(&case.grid, case.start, case.goal, 1.0, &options).unwrap();
    kind.planner()
        .plan(&problem, ws, &Budget::unlimited())
        .unwrap()
}

fn report(cases: &[Case]) {
    let mut figures = Figures::new("large_maps");
    let table = figures.table(
        "corner_to_corner",
        "corner to corner on large maps: time best of 5, peak heap of a cold query (a new \
         workspace) and of a warm one (the workspace reused)",
        &[
            "map",
            "cells",
            "start → goal",
            "planner",
            "expanded",
            "path (m)",
            "time",
            "peak, cold query",
            "per cell",
            "peak, warm query",
            "per cell",
        ],
    );
    for case in cases {
        let cells = case.grid.cell_count();
        // The grid's own lazily built tables, once, outside the queries.
        let mut warm = Workspace::new();
        let (_, grid_tables) = peak_during(|| plan(case, PlannerKind::ASTAR, &mut warm));
        for kind in PlannerKind::PAPER {
            let (outcome, cold) = peak_during(|| plan(case, kind, &mut Workspace::new()));
            let (_, warm_peak) = peak_during(|| plan(case, kind, &mut warm));
            let best = (0..5)
                .map(|_| {
                    let t = Instant::now();
                    black_box(plan(case, kind, &mut warm));
                    t.elapsed()
                })
                .min()
                .unwrap_or(Duration::ZERO);
            table.row(vec![
                text(case.name.as_str()),
                count(cells as u64),
                text(format!("{} → {}", case.start, case.goal)),
                text(kind.as_str()),
                count(outcome.metrics.expanded_nodes),
                num(outcome.metrics.path_length_m, 1, ""),
                num(best.as_secs_f64() * 1e3, 1, "ms"),
                num(cold as f64 / 1e6, 1, "MB"),
                num(cold as f64 / cells as f64, 1, "B"),
                num(warm_peak as f64 / 1e6, 2, "MB"),
                num(warm_peak as f64 / cells as f64, 2, "B"),
            ]);
        }
        eprintln!(
            "{}: first query (workspace and grid tables built) {grid_tables} bytes",
            case.name
        );
    }
    figures.write();
}

fn large_maps(c: &mut Criterion) {
    run_started();
    let cases = cases();
    report(&cases);
    let mut ws = Workspace::new();
    for case in &cases {
        let mut group = c.benchmark_group(format!("large/{}", case.name));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));
        for kind in PlannerKind::PAPER {
            group.bench_function(kind.as_str(), |b| b.iter(|| plan(case, kind, &mut ws)));
        }
        group.finish();
    }
}

/// A closed ring of `n` vertices round the map's centre, radius 900 cells,
/// its vertices `spike` of the radius out of round in a cycle of 7.
fn zone_ring(n: usize, spike: f64) -> Vec<nalgebra::Point2<f64>> {
    let mut ring: Vec<_> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let r = 900.0 * (1.0 + spike * (k % 7) as f64 / 7.0);
            nalgebra::Point2::new(1024.0 + r * a.cos(), 1024.0 + r * a.sin())
        })
        .collect();
    ring.push(ring[0]);
    ring
}

fn zones(c: &mut Criterion) {
    use auv_planner::grid::{rings, zones::Zone};
    let slivers: Vec<Zone> = (0..24_999)
        .map(|i| {
            let x = 0.08 * f64::from(i);
            let p = |x: f64, y: f64| nalgebra::Point2::new(x, y);
            Zone {
                rings: vec![vec![
                    p(x, 100.0),
                    p(x + 0.02, 100.0),
                    p(x + 30.0, 300.0),
                    p(x, 100.0),
                ]],
            }
        })
        .collect();
    let cases = [
        (
            "ring 100k smooth",
            vec![Zone {
                rings: vec![zone_ring(100_000, 0.0)],
            }],
        ),
        (
            "ring 100k spiked",
            vec![Zone {
                rings: vec![zone_ring(100_000, 0.1)],
            }],
        ),
        ("slivers 24999 x 200 rows", slivers),
    ];
    let mut group = c.benchmark_group("zones/2048");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (name, zones) in &cases {
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut grid = Grid::open(2048, 2048);
                for z in zones {
                    rings::check(&z.rings, &Budget::unlimited()).unwrap();
                }
                auv_planner::grid::zones::burn(&mut grid, black_box(zones), &Budget::unlimited())
                    .unwrap()
            })
        });
    }
    group.finish();
}

/// This run's no-go zone figures: burning each set on a 2048² map.
fn zone_figures(_: &mut Criterion) {
    let mut figures = Figures::new("large_maps_zones");
    let table = figures.table(
        "zones",
        "no-go zones burned into an open 2048² map (rings checked, then scanlines), median of \
         criterion's samples",
        &["zones", "vertices", "rows each edge spans", "time"],
    );
    for (name, what, vertices, rows) in [
        (
            "ring 100k smooth",
            "one round ring, radius 900 cells",
            100_000u64,
            "at most 1",
        ),
        (
            "ring 100k spiked",
            "one jagged ring, radius 900 to 1029 cells in cycles of 7 vertices",
            100_000,
            "up to 128",
        ),
        (
            "slivers 24999 x 200 rows",
            "24 999 slivers, 200 rows tall",
            99_996,
            "200",
        ),
    ] {
        let time = measured(criterion_median_s("zones/2048", name), |s| {
            num(s * 1e3, 0, "ms")
        });
        table.row(vec![text(what), count(vertices), text(rows), time]);
    }
    figures.write();
}

criterion_group!(benches, large_maps, zones, zone_figures);
criterion_main!(benches);
