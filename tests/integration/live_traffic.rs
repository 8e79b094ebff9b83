//! Live traffic over a real socket: track updates of a contact (a
//! turn onto a collision course, sonar fixes without velocity, lat/lon and
//! course/speed on a chart, unknown ids), and a tracked vessel that turns
//! onto the vehicle's path, seen only through its sensor.

use crate::common;
use crate::sessions::{connect, next, send, until, Ws};

use auv_planner::api::Config;
use auv_planner::sim::rng::Rng;
use serde_json::{json, Value};

/// An open grid `w` × `h` with the vehicle crossing it along the middle row.
fn open_start(w: usize, h: usize, time_scale: f64) -> Value {
    let rows = vec![".".repeat(w); h];
    json!({"type": "start", "time_scale": time_scale, "grid": {"rows": rows},
        "start": {"x": 2, "y": h / 2}, "goal": {"x": w - 3, "y": h / 2}})
}

/// Reads states until one at or after `t_s`, keeping the events seen on the way.
async fn state_at(ws: &mut Ws, t_s: f64, events: &mut Vec<Value>) -> Value {
    loop {
        let v = next(ws).await;
        match v["type"].as_str() {
            Some("state") if v["t_s"].as_f64().unwrap() >= t_s - 1e-9 => return v,
            Some("event") => events.push(v["event"].clone()),
            Some("summary") => panic!("the mission ended early: {v}"),
            Some("error") => panic!("an error: {v}"),
            _ => {}
        }
    }
}

fn obstacle<'a>(state: &'a Value, id: &str) -> &'a Value {
    state["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == id)
        .unwrap_or_else(|| panic!("{id} in {state}"))
}

#[tokio::test]
async fn a_contact_updated_onto_a_collision_course_is_an_encounter_at_the_next_tick() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(&mut ws, open_start(80, 21, 4.0)).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    // Ahead on our line and drawing away faster than we go: no threat.
    send(
        &mut ws,
        json!({"type": "add_obstacle", "id": "c", "position_m": {"x": 20.0, "y": 10.5},
            "velocity_mps": {"x": 1.5, "y": 0.0}, "radius_m": 0.5}),
    )
    .await;
    let mut events = Vec::new();
    let before = state_at(&mut ws, 3.0, &mut events).await;
    assert!(
        events.iter().all(|e| e["kind"] != "encounter"),
        "{events:?}"
    );
    // Paused, so that the tick the update takes effect at is known; then
    // reported turned round, coming straight at us.
    send(&mut ws, json!({"type": "pause"})).await;
    let ahead = obstacle(&before, "c")["position_m"]["x"].as_f64().unwrap();
    send(
        &mut ws,
        json!({"type": "update_obstacle", "id": "c", "position_m": {"x": ahead, "y": 10.5},
            "velocity_mps": {"x": -1.0, "y": 0.0}}),
    )
    .await;
    // Every state sent before the pause took hold, then the resumed ones.
    let mut last = before["tick"].as_u64().unwrap();
    send(&mut ws, json!({"type": "resume"})).await;
    let encounter = loop {
        let v = next(&mut ws).await;
        match v["type"].as_str() {
            Some("state") => {
                let tick = v["tick"].as_u64().unwrap();
                // (The event may come just after the state of its tick.)
                assert!(
                    tick <= last + 2,
                    "no encounter by tick {tick} (update after {last})"
                );
                if obstacle(&v, "c")["velocity_mps"]["x"].as_f64().unwrap() > 0.0 {
                    // Still the old motion: the update is not applied yet.
                    last = tick;
                }
            }
            Some("event") if v["event"]["kind"] == "encounter" => break v["event"].clone(),
            _ => {}
        }
    };
    // Taken at the tick the update took effect, as the same obstacle.
    assert_eq!(encounter["obstacle_id"], "c");
    assert_eq!(encounter["role"], "head_on");
    let t = encounter["t_s"].as_f64().unwrap();
    assert!(
        (t - last as f64 * 0.1).abs() < 1e-9,
        "encounter at {t} s, update after tick {last}"
    );
    let after = state_at(&mut ws, t + 0.1, &mut events).await;
    let c = obstacle(&after, "c");
    assert_eq!(c["reported"], true);
    assert_eq!(c["role"], "head_on");
    assert!(
        c["estimate"]["velocity_mps"]["x"].as_f64().unwrap() < -0.8,
        "{c}"
    );
    server.stop().await;
}

#[tokio::test]
async fn a_sonar_contact_is_avoided_and_its_velocity_settles_within_ten_percent() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    // The estimator told the sonar's noise (a documented option).
    let mut start = open_start(70, 41, 8.0);
    start["estimator"] = json!({"position_sigma_m": 0.3});
    send(&mut ws, start).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    // The truth, known only here: from the starboard side across our path
    // at 1 m/s, to reach it (x = 25, y = 20.5) when we do, about 23 s in.
    let truth = |t: f64| (25.0, 20.5 + 23.0 - t);
    let v_true = (0.0, -1.0);
    let mut rng = Rng::new(11);
    let fix = |t: f64, rng: &mut Rng| {
        let (x, y) = truth(t);
        (x + 0.3 * rng.gaussian(), y + 0.3 * rng.gaussian())
    };
    // First seen at t = 0 without a velocity (a sonar gives none).
    let (x0, y0) = fix(0.0, &mut rng);
    send(
        &mut ws,
        json!({"type": "add_obstacle", "id": "sonar-1", "position_m": {"x": x0, "y": y0},
            "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 0.5, "appear_at_s": 0}),
    )
    .await;
    let mut events = Vec::new();
    let mut closest = f64::INFINITY;
    let mut error_after_10 = None;
    for k in 1..=40u32 {
        let t = f64::from(k);
        let state = state_at(&mut ws, t, &mut events).await;
        // The separation from the truth, surface to surface.
        let (tx, ty) = truth(state["t_s"].as_f64().unwrap());
        let (vx, vy) = (
            state["vehicle"]["x_m"].as_f64().unwrap(),
            state["vehicle"]["y_m"].as_f64().unwrap(),
        );
        closest = closest.min((tx - vx).hypot(ty - vy) - 0.4 - 0.5);
        let e = &obstacle(&state, "sonar-1")["estimate"];
        if e["fixes"] == 10 && error_after_10.is_none() {
            let (ex, ey) = (
                e["velocity_mps"]["x"].as_f64().unwrap(),
                e["velocity_mps"]["y"].as_f64().unwrap(),
            );
            error_after_10 = Some((ex - v_true.0).hypot(ey - v_true.1));
        }
        let (x, y) = fix(t, &mut rng);
        send(
            &mut ws,
            json!({"type": "update_obstacle", "id": "sonar-1", "position_m": {"x": x, "y": y},
                "at_s": t}),
        )
        .await;
    }
    let error = error_after_10.unwrap();
    eprintln!(
        "sonar contact: velocity error after 10 fixes {error:.3} m/s of 1; closest approach \
         {closest:.2} m surface to surface; events {:?}",
        events
            .iter()
            .map(|e| e["kind"].as_str().unwrap())
            .collect::<Vec<_>>()
    );
    assert!(
        error <= 0.1,
        "the velocity estimate is off by {error:.3} m/s after 10 fixes"
    );
    assert!(events
        .iter()
        .any(|e| e["kind"] == "encounter" && e["obstacle_id"] == "sonar-1"));
    // The safety distance (0.5 m) kept from the true contact.
    assert!(closest >= 0.5, "closest approach {closest:.2} m");
    server.stop().await;
}

#[tokio::test]
async fn updates_of_unknown_contacts_or_out_of_range_fields_get_errors_and_the_session_goes_on() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    send(&mut ws, open_start(40, 21, 2.0)).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    send(
        &mut ws,
        json!({"type": "add_obstacle", "id": "a", "position_m": {"x": 30.0, "y": 3.0},
            "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 0.5}),
    )
    .await;
    for (update, pointer) in [
        (
            json!({"id": "nobody", "position_m": {"x": 1.0, "y": 1.0}}),
            "/id",
        ),
        (json!({"id": "a"}), "/position_m"),
        (
            json!({"id": "a", "position_m": {"x": 1.0, "y": 1.0}, "velocity_mps": {"x": 20.0, "y": 0.0}}),
            "/velocity_mps",
        ),
        (
            json!({"id": "a", "position_m": {"x": 1.0, "y": 1.0}, "course_deg": 90}),
            "/speed_mps",
        ),
        (
            json!({"id": "a", "position_m": {"x": 1.0, "y": 1.0}, "at_s": 999.0}),
            "/at_s",
        ),
        // Lat/lon on a grid with no georeference.
        (
            json!({"id": "a", "position": {"lat": 10.0, "lon": 10.0}}),
            "/position",
        ),
    ] {
        let mut message = update.clone();
        message["type"] = json!("update_obstacle");
        send(&mut ws, message).await;
        let (error, _) = until(&mut ws, "error").await;
        assert_eq!(error["pointer"], pointer, "{update}: {error}");
    }
    // The session goes on: states keep coming, the obstacle untouched.
    let (state, _) = until(&mut ws, "state").await;
    assert_eq!(
        obstacle(&state, "a")["position_m"],
        json!({"x": 30.0, "y": 3.0})
    );
    server.stop().await;
}

#[tokio::test]
async fn lat_lon_and_course_updates_land_where_an_independent_conversion_says() {
    let server = common::start_server(Config::default()).await;
    let mut ws = connect(&server).await;
    let (lat0, lon0) = (43.29_f64, 5.35_f64);
    let mut start = open_start(60, 40, 1.0);
    start["grid"]["georef"] = json!({"origin": {"lat": lat0, "lon": lon0}, "resolution_m": 1.0});
    send(&mut ws, start).await;
    assert_eq!(next(&mut ws).await["type"], "session");
    send(
        &mut ws,
        json!({"type": "add_obstacle", "id": "ais-1", "position_m": {"x": 50.0, "y": 5.0},
            "velocity_mps": {"x": 0.0, "y": 0.0}, "radius_m": 1.0}),
    )
    .await;
    // An AIS report 41.3 m east and 27.8 m north of the south-west corner,
    // on course 135° (south-east) at 1.2 m/s.
    let (east_m, north_m) = (41.3, 27.8);
    // The independent conversion: the WGS-84 ellipsoid's radii of
    // curvature at the corner (meridian M, prime vertical N).
    let (a, e2) = (6_378_137.0_f64, 0.006_694_379_990_14_f64);
    let phi = lat0.to_radians();
    let w = (1.0 - e2 * phi.sin().powi(2)).sqrt();
    let (m, n) = (a * (1.0 - e2) / w.powi(3), a / w);
    let lat = lat0 + (north_m / m).to_degrees();
    let lon = lon0 + (east_m / (n * phi.cos())).to_degrees();
    send(
        &mut ws,
        json!({"type": "update_obstacle", "id": "ais-1", "position": {"lat": lat, "lon": lon},
            "course_deg": 135.0, "speed_mps": 1.2}),
    )
    .await;
    // The first state after it: where the report put it, moved on for at
    // most one tick.
    let mut events = Vec::new();
    let state = loop {
        let s = state_at(&mut ws, 0.0, &mut events).await;
        let reported = s["obstacles"]
            .as_array()
            .unwrap()
            .iter()
            .any(|o| o["id"] == "ais-1" && o["reported"] == true);
        if reported {
            break s;
        }
    };
    let o = obstacle(&state, "ais-1");
    let (vx, vy) = (
        o["velocity_mps"]["x"].as_f64().unwrap(),
        o["velocity_mps"]["y"].as_f64().unwrap(),
    );
    // South-east in the grid frame (y down the rows): +x and +y alike.
    let s = 1.2 / 2f64.sqrt();
    assert!(
        (vx - s).abs() < 0.01 && (vy - s).abs() < 0.01,
        "velocity ({vx}, {vy})"
    );
    let (x, y) = (
        o["position_m"]["x"].as_f64().unwrap(),
        o["position_m"]["y"].as_f64().unwrap(),
    );
    // The grid frame: x east from the west edge, y down from the north edge (40 rows).
    let (ex, ey) = (east_m, 40.0 - north_m);
    let moved = 1.2 * 0.1;
    let off = (x - ex).hypot(y - ey);
    assert!(
        off <= moved + 0.05,
        "at ({x:.3}, {y:.3}), expected ({ex:.3}, {ey:.3}) ± {moved}"
    );
    server.stop().await;
}

/// A `/simulate` body run to its end.
fn run_request(body: Value) -> auv_planner::sim::Simulation {
    crate::simulation::run(serde_json::from_value(body).unwrap())
}

/// A run of the open-water crossing with one sensed vessel on `track`.
fn tracked_run(track: Value) -> auv_planner::sim::Simulation {
    let rows = vec![".".repeat(70); 21];
    run_request(json!({
        "grid": {"rows": rows}, "start": {"x": 2, "y": 10}, "goal": {"x": 67, "y": 10},
        "obstacles": [{"id": "v", "radius_m": 0.6, "track": track,
            "sensing": {"position_sigma_m": 0.2, "period_s": 1.0, "seed": 7}}]
    }))
}

#[test]
fn a_vessel_that_turns_onto_our_path_after_we_passed_its_line_is_avoided_from_its_fixes() {
    // It comes down the line x = 10 from the north at 1 m/s, to cross our
    // line (y = 10.5) at t = 22 s, well astern of us (we pass x = 10 at
    // about 13 s). At t = 13 s, 9 m short of our line, it turns onto our
    // path: for where we will be at t = 25 s.
    let track = |then: Value| {
        json!([{"t_s": 0.0, "position_m": {"x": 10.0, "y": -11.5}},
               {"t_s": 13.0, "position_m": {"x": 10.0, "y": 1.5}}, then])
    };
    let straight = tracked_run(track(
        json!({"t_s": 113.0, "position_m": {"x": 10.0, "y": 101.5}}),
    ));
    // Where the vehicle is at 25 s when nothing turns: the vessel aims there.
    let at = straight
        .trajectory()
        .iter()
        .find(|p| p.t_s >= 25.0 - 1e-9)
        .unwrap();
    let aim = json!({"t_s": 25.0, "position_m": {"x": at.x_m, "y": at.y_m}});
    let turned = tracked_run(track(aim));
    let s = turned.summary();
    assert!(!s.collided && s.reached_goal, "{:?}", s.end_reason);
    // The turn was met as an encounter begun after it, and avoided.
    let report: Vec<_> = s.colreg.iter().filter(|r| r.obstacle_id == "v").collect();
    assert!(report.iter().any(|r| r.start_s >= 13.0), "{report:?}");
    let gap = s.min_obstacle_clearance_m.unwrap();
    assert!(gap >= 0.5, "closest approach {gap:.2} m");
    // The controller never saw the track: until the first fix after the
    // turn (t = 14 s: the fix at 13 s sees the turning point, where both
    // tracks are), the two runs are the same tick for tick; after it, not.
    let (a, b) = (turned.trajectory(), straight.trajectory());
    let same = a.iter().zip(b).take_while(|(p, q)| p == q).count();
    let first_different_s = a[same].t_s;
    assert!(
        (14.0..=14.2).contains(&first_different_s),
        "the runs part at t = {first_different_s} s"
    );
    eprintln!(
        "a vessel turning onto our path: closest approach {gap:.2} m; the runs part at \
         {first_different_s:.1} s; roles {:?}",
        report
            .iter()
            .map(|r| (r.role, r.action, r.start_s, r.complied))
            .collect::<Vec<_>>()
    );
}

/// The open-water run with one vessel that appears at t = 10 s at
/// `(x, y)` a few metres from the vehicle and moves at `(vx, vy)`, fixed
/// every 2 s without velocity; `prior_sigma_mps` is the estimator's prior
/// on a new contact's speed.
fn close_appearance(x: f64, y: f64, vx: f64, vy: f64, prior_sigma_mps: f64) -> (bool, f64) {
    let rows = vec![".".repeat(60); 21];
    let sim = run_request(json!({
        "grid": {"rows": rows}, "start": {"x": 2, "y": 10}, "goal": {"x": 57, "y": 10},
        "estimator": {"initial_speed_sigma_mps": prior_sigma_mps},
        "obstacles": [{"id": "v", "radius_m": 0.6,
            "track": [{"t_s": 10.0, "position_m": {"x": x, "y": y}},
                      {"t_s": 40.0, "position_m": {"x": x + 30.0 * vx, "y": y + 30.0 * vy}}],
            "sensing": {"position_sigma_m": 0.2, "period_s": 2.0, "seed": 3}}]
    }));
    let s = sim.summary();
    (s.collided, s.min_obstacle_clearance_m.unwrap())
}

#[test]
fn a_vessel_first_fixed_a_few_metres_off_is_given_room_before_its_velocity_is_known() {
    // The vehicle is near x = 11.5 on y = 10.5 at t = 10 s. Each vessel
    // appears 3–5 m from it, heading across or at it at 0.6–1.2 m/s; its
    // second fix, the first that tells its velocity, comes 2 s later.
    let cases = [
        (5.0, 0.0, -1.2, 0.0),
        (5.0, 1.5, -1.2, -0.3),
        (4.0, -2.0, -0.6, 0.6),
        (3.0, -3.0, 0.0, 1.0),
        (4.0, 3.0, -0.5, -1.0),
    ];
    let mut still_hits = 0;
    for &(dx, dy, vx, vy) in &cases {
        let (x, y) = (11.5 + dx, 10.5 + dy);
        let (collided, gap) = close_appearance(x, y, vx, vy, 2.0);
        assert!(
            !collided && gap > 0.0,
            "vessel from ({x}, {y}) at ({vx}, {vy}) m/s: closest approach {gap:.2} m"
        );
        // The same vessel taken for one standing still until its velocity
        // is known (a prior of almost no speed).
        let (hit, still_gap) = close_appearance(x, y, vx, vy, 1e-3);
        still_hits += usize::from(hit);
        eprintln!(
            "vessel from ({x}, {y}) at ({vx}, {vy}) m/s: closest approach {gap:.2} m \
             (taken for still: {still_gap:.2} m)"
        );
    }
    // The geometry is a real threat: taken for still, some are hit.
    assert!(still_hits >= 1, "no vessel was a threat");
}

#[test]
fn a_head_on_vessel_gone_before_the_pass_is_not_judged_and_one_that_passes_is() {
    // Down our line from the east at 1 m/s: it would meet us near x = 21
    // at t = 19 s.
    let record = |track: Value| {
        let sim = tracked_run(track);
        let s = sim.summary();
        assert!(!s.collided);
        s.colreg
            .into_iter()
            .find(|r| r.obstacle_id == "v" && r.role == auv_planner::sim::colreg::Role::HeadOn)
            .expect("a head-on encounter")
    };
    let from = json!({"t_s": 0.0, "position_m": {"x": 40.0, "y": 10.5}});
    // Its track ends at t = 14 s, 10 m or more off and still closing.
    let gone = record(json!([from, {"t_s": 14.0, "position_m": {"x": 26.0, "y": 10.5}}]));
    assert!(
        gone.not_judged
            .as_deref()
            .is_some_and(|why| why.contains("before the closest approach")),
        "{gone:?}"
    );
    let rules: Vec<&str> = gone.checks.iter().map(|c| c.rule.as_str()).collect();
    assert_eq!(rules, ["8"], "only the distance is judged");
    assert!(gone.complied);
    // The same vessel going on past us is judged: port to port.
    let passed = record(json!([from, {"t_s": 60.0, "position_m": {"x": -20.0, "y": 10.5}}]));
    assert_eq!(passed.not_judged, None);
    let rule_14 = passed
        .checks
        .iter()
        .find(|c| c.rule == "14")
        .expect("Rule 14 judged");
    assert!(rule_14.passed, "{passed:?}");
}
