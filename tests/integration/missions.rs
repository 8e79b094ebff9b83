//! Mission completion on ordinary generated maps, judged by an oracle that
//! never calls the planner.
//!
//! 200 missions with the default vehicle (radius 0.4 m) over the four map
//! kinds of [`auv_planner::suite`] (MovingAI crops from `tests/data`), at
//! 1 m and 0.5 m cells. The oracle puts a lattice of spacing `h` (an eighth
//! of a cell, so that cell centres are lattice points) over each map and
//! computes the exact clearance of every lattice point by brute force.
//! The clearance is 1-Lipschitz, so:
//! - a lattice path whose points all keep `R + s + h/√2` proves a route
//!   that keeps `R + s` everywhere ("feasible with `s` to spare");
//! - when no lattice path keeps `R − h/√2`, no route keeps the hull clear
//!   at all (any such route passes within `h/√2` of a chain of 8-adjacent
//!   lattice points): "infeasible";
//! - everything else is "tight".

use std::collections::VecDeque;

use auv_planner::grid::{Cell, Grid};
use auv_planner::sim::EndReason;
use auv_planner::suite::{self, Mission};

use crate::common::reference_suite as reference;
use reference::reference_suite;

const HULL_M: f64 = 0.4;
const SPARE_M: f64 = 0.3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    Feasible,
    Tight,
    Infeasible,
}

/// Exact distance from `(px, py)` (cells) to the nearest blocked square or
/// the map's edge, looking no farther than `cap` cells.
fn clearance(grid: &Grid, px: f64, py: f64, cap: f64) -> f64 {
    let (w, h) = (f64::from(grid.width()), f64::from(grid.height()));
    let mut best = px.min(py).min(w - px).min(h - py).min(cap);
    let reach = cap.ceil() as i64 + 1;
    let (cx, cy) = (px.floor() as i64, py.floor() as i64);
    for y in cy - reach..=cy + reach {
        for x in cx - reach..=cx + reach {
            if grid.contains(x, y) && !grid.is_free(Cell::new(x as u32, y as u32)) {
                let dx = (x as f64 - px).max(px - (x as f64 + 1.0)).max(0.0);
                let dy = (y as f64 - py).max(py - (y as f64 + 1.0)).max(0.0);
                best = best.min(dx.hypot(dy));
            }
        }
    }
    best
}

/// Whether a lattice path from start to goal keeps `threshold` (cells) at every point.
fn lattice_route(c: &[f64], n: usize, a: usize, b: usize, threshold: f64) -> bool {
    if c[a] < threshold || c[b] < threshold {
        return false;
    }
    let mut seen = vec![false; c.len()];
    let mut queue = VecDeque::from([a]);
    seen[a] = true;
    while let Some(i) = queue.pop_front() {
        if i == b {
            return true;
        }
        let (x, y) = ((i % n) as i64, (i / n) as i64);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= n as i64 || ny >= n as i64 {
                    continue;
                }
                let j = ny as usize * n + nx as usize;
                if !seen[j] && c[j] >= threshold {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
    }
    false
}

fn classify(m: &Mission) -> Class {
    let r = m.resolution_m;
    let steps = 8usize; // lattice points per cell
    let h = 1.0 / steps as f64; // cells
    let n = m.grid.width() as usize * steps + 1;
    let (hull, spare) = (HULL_M / r, SPARE_M / r);
    let slack = h * std::f64::consts::FRAC_1_SQRT_2;
    let cap = hull + spare + 2.0;
    let c: Vec<f64> = (0..n * n)
        .map(|i| clearance(&m.grid, (i % n) as f64 * h, (i / n) as f64 * h, cap))
        .collect();
    let index = |cell: Cell| {
        (cell.y as usize * steps + steps / 2) * n + cell.x as usize * steps + steps / 2
    };
    let (a, b) = (index(m.start), index(m.goal));
    if lattice_route(&c, n, a, b, hull + spare + slack) {
        Class::Feasible
    } else if !lattice_route(&c, n, a, b, hull - slack) {
        Class::Infeasible
    } else {
        Class::Tight
    }
}

#[test]
fn generated_missions_reach_the_goal_or_say_why_not() {
    let config = reference_suite(0);
    let missions = suite::generate(&config).unwrap();
    assert_eq!(missions.len(), 200);
    let results = suite::run(&missions, &config.settings, 2, &|_| {}).unwrap();
    let classes: Vec<Class> = missions.iter().map(classify).collect();

    let mut table = std::collections::BTreeMap::new();
    for (class, result) in classes.iter().zip(&results) {
        *table
            .entry((format!("{class:?}"), format!("{:?}", result.end_reason)))
            .or_insert(0) += 1;
    }
    eprintln!("oracle class × outcome over {} missions:", results.len());
    for ((class, end), n) in &table {
        eprintln!("  {class:<10} {end:<12} {n}");
    }
    let feasible: Vec<_> = classes
        .iter()
        .zip(&results)
        .filter(|(c, _)| **c == Class::Feasible)
        .map(|(_, r)| r)
        .collect();
    let reached = feasible
        .iter()
        .filter(|r| r.end_reason == EndReason::GoalReached)
        .count();
    eprintln!(
        "feasible with {SPARE_M} m to spare: {reached} of {} reach the goal",
        feasible.len()
    );
    for ((m, class), r) in missions.iter().zip(&classes).zip(&results) {
        if (*class == Class::Feasible && r.end_reason != EndReason::GoalReached) || r.collided {
            eprintln!(
                "  {class:?} mission {} ({:?}, {} m cells, start {:?}, goal {:?}): {:?} after {:.1} s, {} stalls",
                m.index, m.kind, m.resolution_m, m.start, m.goal, r.end_reason, r.total_time_s, r.stalls
            );
            // MISSIONS_DUMP_DIR=dir writes each such mission as a simulation
            // request, to replay with `auv-planner simulate FILE --json`.
            if let Ok(dir) = std::env::var("MISSIONS_DUMP_DIR") {
                let req = m.request(&config.settings);
                std::fs::write(
                    format!("{dir}/mission-{}.json", m.index),
                    serde_json::to_string(&req).unwrap(),
                )
                .unwrap();
            }
        }
    }

    for ((m, class), r) in missions.iter().zip(&classes).zip(&results) {
        // Never a collision, whatever the map.
        assert!(!r.collided, "mission {} ({:?}) collided", m.index, m.kind);
        // Never a silent wait for max_time_s.
        assert_ne!(
            r.end_reason,
            EndReason::Timeout,
            "mission {} timed out",
            m.index
        );
        // No route keeps the hull clear: the answer is no_path at t = 0.
        if *class == Class::Infeasible {
            assert_eq!(
                (r.end_reason, r.no_path_at_s),
                (EndReason::NoPath, Some(0.0)),
                "mission {} ({:?}, {} m cells) has no route for the hull",
                m.index,
                m.kind,
                m.resolution_m
            );
        }
        // A route with room to spare is never answered "no path".
        if *class == Class::Feasible {
            assert_ne!(
                r.end_reason,
                EndReason::NoPath,
                "mission {} has a wide route",
                m.index
            );
        }
    }
    // Where the oracle proves a wide route, the goal is reached. The target
    // is every such mission; this is the floor reached so far, so that a
    // change that loses missions fails here.
    assert!(
        reached * 100 >= feasible.len() * MIN_FEASIBLE_REACH_PERCENT,
        "{reached} of {} feasible missions reached the goal",
        feasible.len()
    );
}

/// Share of the oracle-feasible missions that must reach the goal, %
/// (measured: 109 of 109).
const MIN_FEASIBLE_REACH_PERCENT: usize = 100;

#[test]
fn moving_obstacles_crossing_generated_missions_never_hit_the_vehicle() {
    // The same 200 maps, each mission crossed by two moving obstacles that
    // ignore the map (they pass through walls) and the vehicle. The vehicle
    // cannot reverse, so nothing here is designed to be escapable; still the
    // controller's checks (roll-out, stop, and a safe wait after stopping)
    // keep it clear in all of them.
    let config = reference_suite(2);
    let missions = suite::generate(&config).unwrap();
    assert!(missions.iter().all(|m| m.obstacles.len() == 2));
    let results = suite::run(&missions, &config.settings, 2, &|_| {}).unwrap();
    let count = |end: EndReason| results.iter().filter(|r| r.end_reason == end).count();
    let (reached, no_path) = (count(EndReason::GoalReached), count(EndReason::NoPath));
    eprintln!(
        "with 2 moving obstacles: {reached} reached, {no_path} no path, {} stalled, {} collisions",
        count(EndReason::Stalled),
        count(EndReason::Collision)
    );
    for (m, r) in missions.iter().zip(&results) {
        assert!(!r.collided, "mission {} ({:?}) collided", m.index, m.kind);
        assert_ne!(r.end_reason, EndReason::Timeout, "mission {}", m.index);
    }
    // Every mission with a route for the hull gets there.
    assert_eq!(reached + no_path, results.len());
}

/// Share of the oracle-feasible missions that must reach the goal in a
/// current of 0.1–0.3 of the vehicle's speed, % (measured: 106 of 109; the
/// three others stall stemming a current in a narrow place, and say so).
/// The target is every one; this floor makes a change that loses missions
/// fail.
const MIN_CURRENT_REACH_PERCENT: usize = 97;

#[test]
fn generated_missions_in_currents_reach_the_goal_without_collision() {
    use auv_planner::wire::current::{CurrentInput, VelocityInput};
    let config = reference_suite(0);
    let missions = suite::generate(&config).unwrap();
    let classes: Vec<Class> = missions.iter().map(classify).collect();
    // Each mission gets its own uniform current: a seeded direction and a
    // speed of 0.1–0.3 m/s against the default vehicle's 1 m/s.
    let mut seed: u64 = 2027;
    let mut next = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let currents: Vec<(f64, f64)> = missions
        .iter()
        .map(|_| {
            let (angle, speed) = (next() * std::f64::consts::TAU, 0.1 + 0.2 * next());
            (speed * angle.cos(), speed * angle.sin())
        })
        .collect();
    let results: Vec<_> = std::thread::scope(|scope| {
        let halves: Vec<_> = [0usize, 1]
            .into_iter()
            .map(|half| {
                let (missions, currents, settings) = (&missions, &currents, &config.settings);
                scope.spawn(move || {
                    (half..missions.len())
                        .step_by(2)
                        .map(|i| {
                            let mut s = settings.clone();
                            s.current = Some(CurrentInput {
                                uniform: Some(VelocityInput {
                                    x: Some(currents[i].0),
                                    y: Some(currents[i].1),
                                    ..VelocityInput::default()
                                }),
                                ..CurrentInput::default()
                            });
                            (i, suite::run_mission(&missions[i], &s).unwrap())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = halves.into_iter().flat_map(|h| h.join().unwrap()).collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, r)| r).collect()
    });
    let mut feasible = 0;
    let mut reached = 0;
    let mut collided = Vec::new();
    let mut table = std::collections::BTreeMap::new();
    for ((m, class), r) in missions.iter().zip(&classes).zip(&results) {
        *table
            .entry((format!("{class:?}"), format!("{:?}", r.end_reason)))
            .or_insert(0) += 1;
        if r.collided {
            if let Ok(dir) = std::env::var("MISSIONS_DUMP_DIR") {
                let mut req = m.request(&config.settings);
                req.current = Some(CurrentInput {
                    uniform: Some(VelocityInput {
                        x: Some(currents[m.index].0),
                        y: Some(currents[m.index].1),
                        ..VelocityInput::default()
                    }),
                    ..CurrentInput::default()
                });
                std::fs::write(
                    format!("{dir}/current-mission-{}.json", m.index),
                    serde_json::to_string(&req).unwrap(),
                )
                .unwrap();
            }
        }
        if r.collided {
            collided.push(m.index);
        }
        assert_ne!(
            r.end_reason,
            EndReason::Timeout,
            "mission {} timed out",
            m.index
        );
        if *class == Class::Infeasible {
            assert_eq!(r.end_reason, EndReason::NoPath, "mission {}", m.index);
        }
        if *class == Class::Feasible {
            feasible += 1;
            if r.end_reason == EndReason::GoalReached {
                reached += 1;
            } else {
                eprintln!(
                    "  feasible mission {} ({:?}, {} m cells) in current {:?}: {:?} after {:.1} s",
                    m.index,
                    m.kind,
                    m.resolution_m,
                    currents[m.index],
                    r.end_reason,
                    r.total_time_s
                );
            }
        }
    }
    eprintln!("in currents of 0.1–0.3 m/s, oracle class × outcome:");
    for ((class, end), n) in &table {
        eprintln!("  {class:<10} {end:<12} {n}");
    }
    eprintln!("feasible: {reached} of {feasible} reach the goal; collisions: {collided:?}");
    assert!(
        collided.is_empty(),
        "missions {collided:?} collided in a current"
    );
    assert!(
        reached * 100 >= feasible * MIN_CURRENT_REACH_PERCENT,
        "{reached} of {feasible} feasible missions reached the goal in a current"
    );
}
