//! Holding the controller's command while nothing is near (`hold_s`): a
//! transit flown with holds follows the one flown tick by tick within a
//! metre, asks the controller a fraction as often, and still meets
//! obstacles and the goal as the fine run does; live sessions refuse holds
//! and missions past an hour.

use auv_planner::sim::Simulation;
use auv_planner::wire::simulate::SimRequest;
use auv_planner::wire::Limits;
use nalgebra::Point2;
use serde_json::json;

const LIMITS: Limits = Limits { max_cells: 1 << 22 };

/// A 6 km × 2 km channel of 100 m cells with an island in its middle: the
/// route bends round it.
fn transit(hold_s: f64, extra: serde_json::Value) -> Simulation {
    let mut rows: Vec<String> = vec![".".repeat(60); 20];
    for row in rows.iter_mut().take(15).skip(5) {
        row.replace_range(25..35, &"@".repeat(10));
    }
    let mut body = json!({
        "grid": {"rows": rows}, "resolution_m": 100.0,
        "start": {"x": 2, "y": 10}, "goal": {"x": 57, "y": 10},
        "max_time_s": 20000, "sample_every": 10, "hold_s": hold_s,
    });
    for (k, v) in extra.as_object().unwrap() {
        body[k] = v.clone();
    }
    let request: SimRequest = serde_json::from_value(body).unwrap();
    let mut sim = Simulation::new(request.validate(&LIMITS, 8).expect("valid request"));
    sim.run();
    sim
}

/// The distance from `p` to the polyline through `line`.
fn distance_to(p: Point2<f64>, line: &[Point2<f64>]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let t = if ab.norm_squared() > 0.0 {
                ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (a + ab * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

fn track(sim: &Simulation) -> Vec<Point2<f64>> {
    sim.trajectory()
        .iter()
        .map(|s| Point2::new(s.x_m, s.y_m))
        .collect()
}

#[test]
fn a_transit_with_holds_follows_the_fine_run_within_a_metre() {
    let fine = transit(0.0, json!({}));
    let held = transit(10.0, json!({}));
    let (f, h) = (fine.summary(), held.summary());
    assert!(f.reached_goal && h.reached_goal, "{f:?} {h:?}");
    assert_eq!(f.held_ticks, 0);
    let ticks = (h.total_time_s / 0.1).round() as u64;
    // Every sample of the held run lies within a metre of the fine run's
    // track, and the other way round.
    let (ft, ht) = (track(&fine), track(&held));
    let worst = |a: &[Point2<f64>], b: &[Point2<f64>]| {
        a.iter().map(|p| distance_to(*p, b)).fold(0.0, f64::max)
    };
    let apart = worst(&ht, &ft).max(worst(&ft, &ht));
    println!(
        "holds: {} of {ticks} ticks held; tracks at most {apart:.3} m apart; times {:.1} s and {:.1} s",
        h.held_ticks, f.total_time_s, h.total_time_s
    );
    // Most of the transit runs on held commands (the rest: starting,
    // turning round the island's corners, arriving): three ticks in four.
    assert!(
        h.held_ticks * 4 >= ticks * 3,
        "{} of {ticks} ticks held",
        h.held_ticks
    );
    assert!(apart < 1.0, "the tracks are {apart} m apart");
    assert!((f.total_time_s - h.total_time_s).abs() < 0.01 * f.total_time_s);
    assert!(
        (f.distance_travelled_m - h.distance_travelled_m).abs() < 0.01 * f.distance_travelled_m
    );
}

#[test]
fn holds_never_skip_an_obstacle_on_the_route() {
    // A vessel that appears ahead on a straight leg and comes at the
    // vehicle head-on: the held run meets it as the fine run does, with
    // the same encounter, and keeps clear of it.
    let clear = transit(0.0, json!({}));
    let at = |t_s: f64| {
        let s = clear.trajectory().iter().find(|s| s.t_s >= t_s).unwrap();
        Point2::new(s.x_m, s.y_m)
    };
    let (here, later) = (at(4000.0), at(4010.0));
    let ahead = (later - here).normalize();
    let spawn = here + ahead * 120.0;
    let buoy = json!({"obstacles": [{"id": "vessel", "position_m": {"x": spawn.x, "y": spawn.y},
                       "velocity_mps": {"x": -0.5 * ahead.x, "y": -0.5 * ahead.y}, "radius_m": 3.0,
                       "appear_at_s": 4000.0}]});
    let fine = transit(0.0, buoy.clone());
    let held = transit(10.0, buoy);
    let (f, h) = (fine.summary(), held.summary());
    assert!(
        f.reached_goal && h.reached_goal && !h.collided,
        "{f:?} {h:?}"
    );
    assert_eq!(h.encounters, f.encounters);
    assert!(h.encounters >= 1);
    let gap = h.min_obstacle_clearance_m.unwrap();
    assert!(gap > 0.0, "{gap}");
    assert!(h.held_ticks > 0);
}

#[tokio::test]
async fn sessions_refuse_holds_and_missions_past_an_hour() {
    use crate::common::{call, test_config};
    use axum::http::{Method, StatusCode};
    let hour = auv_planner::wire::simulate::MAX_LIVE_MISSION_S;
    // Offline, both are accepted.
    let body = json!({"scenario": "paper-30x30", "max_time_s": hour * 2.0, "hold_s": 5.0, "sample_every": 100});
    let r = call(
        test_config(),
        Method::POST,
        "/api/v1/simulate",
        Some(&body.to_string()),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{:#}", r.body);
    assert_eq!(r.body["parameters"]["sim"]["hold_s"], 5.0);
    // A session refuses each with a pointer.
    for (field, value, words) in [
        (
            "max_time_s",
            json!(hour * 2.0),
            "a live mission lasts at most 3600 s",
        ),
        ("hold_s", json!(5.0), "hold_s is for offline simulations"),
    ] {
        let mut request: SimRequest =
            serde_json::from_value(json!({"scenario": "paper-30x30"})).unwrap();
        match field {
            "max_time_s" => request.max_time_s = value.as_f64(),
            _ => request.hold_s = value.as_f64(),
        }
        let e = request.check_live().unwrap_err();
        assert_eq!(e.pointer, format!("/{field}"));
        assert!(e.detail.starts_with(words), "{}", e.detail);
    }
}
