//! A warehouse-sized ROS map (1006 × 1674 pixels at 0.03 m, the size of
//! Nav2's warehouse map; made here: shelving rows with aisles and cross
//! aisles, walls around), loaded from its YAML and PGM as a client sends
//! them (base64 in a JSON body) and planned corner to corner.
//!
//! Target: load and plan in under 300 ms. Printed: the load alone, and
//! load plus plan for each planner.

use std::hint::black_box;
use std::time::{Duration, Instant};

use auv_planner::plan::{Budget, Workspace};
use auv_planner::wire::{plan_json, Limits};
use base64::Engine as _;
mod common;

use common::figures::{num, text, Figures};

use criterion::{criterion_group, criterion_main, Criterion};

const WIDTH: usize = 1006;
const HEIGHT: usize = 1674;

/// The warehouse as a binary PGM: 254 free, 0 shelves and walls.
fn warehouse_pgm() -> Vec<u8> {
    let mut pixels = vec![254u8; WIDTH * HEIGHT];
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let wall = x < 3 || y < 3 || x >= WIDTH - 3 || y >= HEIGHT - 3;
            // Shelves 40 px (1.2 m) deep every 100 px, broken by a cross
            // aisle every 300 px and kept clear of a 60 px band by the walls.
            let shelf =
                (x % 100) >= 30 && (x % 100) < 70 && y % 300 >= 40 && x > 60 && x < WIDTH - 60;
            if wall || shelf {
                pixels[y * WIDTH + x] = 0;
            }
        }
    }
    let mut out = format!("P5\n# a generated warehouse\n{WIDTH} {HEIGHT}\n255\n").into_bytes();
    out.extend(pixels);
    out
}

fn body(planner: &str) -> String {
    let yaml = "image: warehouse.pgm\nmode: trinary\nresolution: 0.03\norigin: [-15.0, -25.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
    let image = base64::engine::general_purpose::STANDARD.encode(warehouse_pgm());
    serde_json::json!({
        "grid": {"ros_map": {"yaml": yaml, "image_base64": image}},
        // Corner to corner, in the map frame: near the south-west and north-east walls.
        "start": {"x_m": -15.0 + 0.2, "y_m": -25.0 + 0.2},
        "goal": {"x_m": -15.0 + 0.03 * WIDTH as f64 - 0.2, "y_m": -25.0 + 0.03 * HEIGHT as f64 - 0.2},
        "planners": [planner],
    })
    .to_string()
}

fn run(body: &str) -> f64 {
    let limits = Limits {
        max_cells: u64::MAX,
    };
    let r = plan_json(
        body.as_bytes(),
        &limits,
        &mut Workspace::new(),
        &Budget::unlimited(),
    )
    .expect("the warehouse plans");
    assert!(r.results[0].found, "a route through the aisles");
    r.results[0].metrics.path_length_m
}

fn best(f: impl Fn() -> f64) -> Duration {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed()
        })
        .min()
        .unwrap()
}

fn ros_maps(c: &mut Criterion) {
    let pgm = warehouse_pgm();
    let load_only = best(|| {
        let yaml = "image: w.pgm\nresolution: 0.03\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
        let m = auv_planner::grid::ros::RosMap::load(yaml, &pgm, u64::MAX).unwrap();
        m.occupancy.len() as f64
    });
    let mut figures = Figures::new("ros_maps");
    let table = figures.table(
        "warehouse",
        &format!(
            "a ROS map of {WIDTH}×{HEIGHT} pixels at 0.03 m, best of 5 (target: load and plan \
             under 300 ms)"
        ),
        &["stage", "time", "path (m)"],
    );
    table.row(vec![
        text("load alone (PGM decode and Nav2's rules)"),
        num(load_only.as_secs_f64() * 1e3, 1, "ms"),
        text("—"),
    ]);
    for planner in ["jps", "improved_astar", "astar"] {
        let b = body(planner);
        let d = best(|| run(&b));
        table.row(vec![
            text(format!(
                "request to answer, `{planner}` (JSON, base64, load, plan)"
            )),
            num(d.as_secs_f64() * 1e3, 1, "ms"),
            num(run(&b), 1, ""),
        ]);
    }
    figures.write();
    let b = body("jps");
    let mut group = c.benchmark_group("ros_map/warehouse");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    group.bench_function("jps", |bench| bench.iter(|| run(black_box(&b))));
    group.finish();
}

criterion_group!(benches, ros_maps);
criterion_main!(benches);
