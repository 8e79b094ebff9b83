//! The simulated mission: determinism, path tracking, the encounter
//! presets, random avoidable encounters, replanning and vehicle limits.

use std::sync::OnceLock;

use auv_planner::sim::obstacles::{EncounterKind, MovingObstacle};
use auv_planner::sim::vehicle::VehicleParams;
use auv_planner::sim::{EventKind, SimSummary, Simulation};
use auv_planner::wire::obstacles::StaticEventInput;
use auv_planner::wire::scenarios::{self, Reference};
use auv_planner::wire::simulate::SimRequest;
use auv_planner::wire::CellInput;
use auv_planner::wire::Limits;
use nalgebra::Vector2;
use proptest::prelude::*;

const LIMITS: Limits = Limits { max_cells: 1 << 22 };

pub(crate) fn run(request: SimRequest) -> Simulation {
    let mut sim = Simulation::new(request.validate(&LIMITS, 64).expect("valid request"));
    sim.run();
    sim
}

fn scenario(name: &str) -> SimRequest {
    scenarios::request(name).unwrap_or_else(|| panic!("scenario {name}"))
}

fn assert_safe_arrival(name: &str, s: &SimSummary) {
    assert!(s.reached_goal, "{name}: {s:?}");
    assert!(!s.collided, "{name}: {s:?}");
    assert!(s.min_clearance_m > 0.0, "{name}: {s:?}");
}

#[test]
fn the_same_input_gives_the_same_trajectory_bit_for_bit() {
    let a = run(scenario("paper-30x30-lateral"));
    let b = run(scenario("paper-30x30-lateral"));
    assert!(a.trajectory().len() > 100);
    let bits = |s: &Simulation| -> Vec<u64> {
        s.trajectory()
            .iter()
            .flat_map(|t| {
                [
                    t.t_s,
                    t.x_m,
                    t.y_m,
                    t.heading_rad,
                    t.surge_mps,
                    t.yaw_rate_radps,
                ]
            })
            .map(f64::to_bits)
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    // Events and summaries agree except for the planning wall time.
    let strip = |s: &Simulation| {
        let mut events = s.events().to_vec();
        events
            .iter_mut()
            .filter_map(|e| e.replan.as_mut())
            .for_each(|r| r.planning_time_ms = 0.0);
        let mut summary = s.summary();
        summary.planning_time_ms = 0.0;
        (events, summary)
    };
    assert_eq!(strip(&a), strip(&b));
}

#[test]
fn without_moving_obstacles_the_vehicle_tracks_the_plan() {
    for name in ["paper-20x20", "paper-30x30"] {
        let sim = run(scenario(name));
        let s = sim.summary();
        assert_safe_arrival(name, &s);
        assert_eq!(s.encounters, 0);
        // Starting along the first segment, there is no initial turn. The
        // controller slows for each corner so as to cut it by about 0.3 m
        // (`corner_cut_m`); the lag adds to that (measured: 0.48 m, 0.44 m).
        assert!(
            s.max_cross_track_error_m <= 0.55,
            "{name}: {}",
            s.max_cross_track_error_m
        );
        assert!(
            s.distance_travelled_m <= sim.plan().metrics.path_length_m + 0.5,
            "{name}: {s:?}"
        );
    }
}

#[test]
fn after_the_initial_turn_the_path_stays_close_to_the_plan() {
    // Facing away from the first segment (as in the paper's Fig. 7): once the
    // heading has converged the actual path stays within 0.65 m of the plan
    // (measured: 0.56 m, most of it from the drift during the first turn).
    let mut req = scenario("paper-30x30");
    req.start_heading_rad = Some(-std::f64::consts::FRAC_PI_2);
    let sim = run(req);
    assert_safe_arrival("paper-30x30 facing north", &sim.summary());
    let traj = sim.trajectory();
    let turned = traj
        .iter()
        .position(|t| {
            auv_planner::sim::vehicle::wrap_angle(t.heading_rad - t.planned_heading_rad).abs() < 0.1
        })
        .expect("the heading converges");
    assert!(traj[turned].t_s < 10.0, "turned at {}", traj[turned].t_s);
    let worst = traj[turned..]
        .iter()
        .map(|t| t.cross_track_error_m)
        .fold(0.0, f64::max);
    assert!(worst <= 0.65, "cross-track error {worst} after the turn");
}

fn first_encounter(sim: &Simulation) -> EncounterKind {
    sim.events()
        .iter()
        .find(|e| e.kind == EventKind::Encounter)
        .and_then(|e| e.encounter)
        .map(|e| e.kind)
        .expect("an encounter event")
}

#[test]
fn encounter_presets_are_avoided_with_the_right_type() {
    for (name, kind) in [
        ("paper-30x30-lateral", EncounterKind::Crossing),
        ("paper-30x30-head-on", EncounterKind::HeadOn),
        ("overtaking", EncounterKind::Overtaking),
        ("crossing-port", EncounterKind::Crossing),
        ("crossing-starboard", EncounterKind::Crossing),
    ] {
        let sim = run(scenario(name));
        let s = sim.summary();
        assert_safe_arrival(name, &s);
        assert_eq!(first_encounter(&sim), kind, "{name}");
        let safety = sim.controller().safety_distance_m();
        let gap = s.min_obstacle_clearance_m.expect("a moving obstacle");
        assert!(
            gap >= safety,
            "{name}: closest moving-obstacle gap {gap} under the safety distance {safety}"
        );
    }
}

#[test]
fn the_lateral_preset_replans_around_the_dropped_obstacle() {
    let sim = run(scenario("paper-30x30-lateral"));
    let s = sim.summary();
    assert_safe_arrival("lateral", &s);
    assert_eq!(s.replans, 1);
    assert!(sim.events().iter().any(|e| e.kind == EventKind::Replanned));
    assert_eq!(
        s.expanded_nodes,
        sim.plan().metrics.expanded_nodes + replanned_nodes(&sim)
    );
}

fn replanned_nodes(sim: &Simulation) -> u64 {
    sim.events()
        .iter()
        .filter_map(|e| e.replan.as_ref())
        .map(|r| r.expanded_nodes)
        .sum()
}

#[test]
fn a_wall_dropped_on_the_path_triggers_a_replan_and_the_goal_is_reached() {
    let mut req = scenarios::base(scenarios::OPEN_40X20, (2, 10), (37, 10));
    // At t = 5 s a wall from row 5 to row 14 appears across the straight path at x = 20.
    let cells = (5..15).map(|y| CellInput { x: 20, y }).collect();
    req.static_events = Some(vec![StaticEventInput { at_s: 5.0, cells }]);
    let sim = run(req);
    let s = sim.summary();
    assert_safe_arrival("wall", &s);
    assert_eq!(s.replans, 1, "{:?}", sim.events());
    let replanned = sim
        .events()
        .iter()
        .find(|e| e.kind == EventKind::Replanned)
        .unwrap();
    assert_eq!(replanned.t_s, 5.0);
    // The new path goes round the wall's end.
    assert!(sim.current_path().iter().any(|p| p.y < 5.0 || p.y > 15.0));
}

#[test]
fn every_scenario_flies_the_default_vehicle_to_the_goal() {
    for name in scenarios::names() {
        let req = scenario(name);
        assert_eq!(req.vehicle, None, "{name} uses the default vehicle");
        let sim = run(req);
        assert_eq!(sim.vehicle_params(), &VehicleParams::default());
        let s = sim.summary();
        assert_safe_arrival(name, &s);
        assert_eq!(s.stalls, 0, "{name}");
        // The plan keeps the hull plus the default margin clear.
        let plan = sim.plan().metrics.min_clearance_m.expect("a path");
        assert!(plan >= 0.5 - 1e-9, "{name}: plan clearance {plan}");
    }
}

#[test]
fn the_vehicle_never_exceeds_its_limits() {
    for name in scenarios::names() {
        let sim = run(scenario(name));
        let v = sim.vehicle_params();
        let dt = sim.sim_params().dt_s;
        let traj = sim.trajectory();
        for t in traj {
            assert!(
                t.surge_mps >= 0.0 && t.surge_mps <= v.max_surge_mps + 1e-12,
                "{name}: {t:?}"
            );
            assert!(
                t.yaw_rate_radps.abs() <= v.max_yaw_rate_radps + 1e-12,
                "{name}: {t:?}"
            );
            assert!(t.commanded_surge_mps <= v.max_surge_mps + 1e-12);
            assert!(t.commanded_yaw_rate_radps.abs() <= v.max_yaw_rate_radps + 1e-12);
        }
        for w in traj.windows(2) {
            let step = w[1].t_s - w[0].t_s;
            assert!((step - dt).abs() < 1e-9, "{name}: every tick is sampled");
            assert!(
                (w[1].surge_mps - w[0].surge_mps).abs() <= v.max_surge_accel_mps2 * dt + 1e-9,
                "{name}: {w:?}"
            );
            assert!(
                (w[1].yaw_rate_radps - w[0].yaw_rate_radps).abs()
                    <= v.max_yaw_accel_radps2 * dt + 1e-9,
                "{name}: {w:?}"
            );
        }
    }
}

/// The open-water mission every random encounter is built on, and its obstacle-free reference run.
fn open_water() -> &'static (SimRequest, Reference) {
    static R: OnceLock<(SimRequest, Reference)> = OnceLock::new();
    R.get_or_init(|| {
        let req = scenarios::base(scenarios::OPEN_40X20, (2, 10), (37, 10));
        let reference = Reference::of(&req);
        (req, reference)
    })
}

#[derive(Debug, Clone)]
enum Encounter {
    Crossing {
        side: f64,
        speed: f64,
        at: f64,
        radius: f64,
    },
    HeadOn {
        speed: f64,
        at: f64,
        lateral: f64,
        radius: f64,
    },
    Overtaking {
        speed: f64,
        at: f64,
        radius: f64,
    },
}

fn encounter() -> impl Strategy<Value = Encounter> {
    prop_oneof![
        (prop::bool::ANY, 0.2..0.5f64, 0.3..0.7f64, 0.3..0.8f64).prop_map(
            |(port, speed, at, radius)| {
                Encounter::Crossing {
                    side: if port { -1.0 } else { 1.0 },
                    speed,
                    at,
                    radius,
                }
            }
        ),
        (0.2..0.5f64, 0.4..0.8f64, -0.5..0.5f64, 0.3..0.8f64).prop_map(
            |(speed, at, lateral, radius)| Encounter::HeadOn {
                speed,
                at,
                lateral,
                radius
            }
        ),
        (0.1..0.4f64, 0.15..0.35f64, 0.3..0.8f64)
            .prop_map(|(speed, at, radius)| Encounter::Overtaking { speed, at, radius }),
    ]
}

fn build(e: &Encounter) -> MovingObstacle {
    let (_, r) = open_water();
    let mut o = match *e {
        Encounter::Crossing {
            side, speed, at, ..
        } => {
            let (p, d) = r.on_longest_segment(at);
            scenarios::crosser("o", r, p, d, side, speed)
        }
        Encounter::HeadOn {
            speed, at, lateral, ..
        } => {
            let (p, d) = r.on_longest_segment(at);
            let mut o = scenarios::oncoming("o", r, p, d, speed);
            let n = Vector2::new(-d.y, d.x) * lateral;
            o.position_m.x += n.x;
            o.position_m.y += n.y;
            o
        }
        Encounter::Overtaking { speed, at, .. } => {
            let (p, d) = r.on_longest_segment(at);
            scenarios::obstacle("o", p, d * speed, 0.6)
        }
    };
    o.radius_m = match *e {
        Encounter::Crossing { radius, .. }
        | Encounter::HeadOn { radius, .. }
        | Encounter::Overtaking { radius, .. } => radius,
    };
    o
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn avoidable_encounters_never_collide(e in encounter()) {
        let (base, _) = open_water();
        let mut req = base.clone();
        req.obstacles = Some(vec![build(&e).into()]);
        let sim = run(req);
        let s = sim.summary();
        prop_assert!(!s.collided, "{:?}: {:?}", e, sim.events());
        prop_assert!(s.reached_goal, "{:?}: {:?}", e, s);
    }
}

#[test]
fn a_deadline_that_passes_while_planning_stops_the_simulation_before_its_first_tick() {
    use auv_planner::plan::Budget;
    use std::time::{Duration, Instant};
    let body = serde_json::json!({
        "grid": {"occupancy": {"width": 300, "height": 300, "data": vec![0; 300 * 300]}},
        "start": {"x": 1, "y": 1}, "goal": {"x": 298, "y": 298}})
    .to_string();
    let passed = Budget::unlimited().with_deadline(
        Instant::now() - Duration::from_secs(1),
        Duration::from_millis(250),
    );
    // The whole request, stopped at its first stage: decoding.
    let e = auv_planner::wire::simulate_json(body.as_bytes(), &LIMITS, 64, &passed).unwrap_err();
    assert_eq!(e.kind, auv_planner::wire::ErrorKind::DeadlineExceeded);
    assert_eq!(
        e.detail,
        "the request's deadline of 250 ms passed while decoding the grid"
    );
    // Decoded in time, its planning stopped before the first tick.
    let request: auv_planner::wire::SimRequest = serde_json::from_str(&body).unwrap();
    let setup = request.validate(&LIMITS, 64).unwrap();
    let e = auv_planner::wire::RequestError::from(
        auv_planner::sim::Simulation::new_within(setup, &passed)
            .err()
            .expect("stopped before its first tick"),
    );
    assert_eq!(e.kind, auv_planner::wire::ErrorKind::DeadlineExceeded);
    assert_eq!(
        e.detail,
        "the simulation exceeded its deadline of 250 ms while planning its route, before its first tick"
    );
}

#[test]
fn a_request_chooses_the_global_planner_of_the_mission_and_its_replans() {
    use auv_planner::plan::PlannerKind;
    // A wall dropped across the straight path: both plans by Theta*.
    let mut request = scenarios::base(scenarios::OPEN_40X20, (2, 10), (37, 10));
    let cells = (5..15).map(|y| CellInput { x: 20, y }).collect();
    request.static_events = Some(vec![StaticEventInput { at_s: 5.0, cells }]);
    request.planner = Some(PlannerKind::THETA_STAR);
    let setup = request.clone().validate(&LIMITS, 64).expect("valid");
    // Theta* has no clearance cost: the simulation's default weight is dropped for it.
    assert_eq!(setup.plan_options.clearance_weight, 0.0);
    let mut sim = Simulation::new(setup);
    sim.run();
    assert_eq!(sim.plan().planner, PlannerKind::THETA_STAR);
    assert_eq!(sim.planner().kind(), PlannerKind::THETA_STAR);
    assert_safe_arrival("wall, theta_star", &sim.summary());
    assert_eq!(sim.summary().replans, 1, "{:?}", sim.events());
    // Theta*'s first plan is one straight segment across open water.
    assert_eq!(sim.plan().path.len(), 2, "{:?}", sim.plan().path);
    assert!(sim.current_path().iter().any(|p| p.y < 5.0 || p.y > 15.0));

    // Jump Point Search plans for a point, and a simulated vehicle has a hull.
    request.planner = Some(PlannerKind::JPS);
    let e = request.validate(&LIMITS, 64).unwrap_err();
    assert_eq!(e.pointer, "/vehicle/radius_m");
    assert!(e.detail.contains("planner jps"), "{}", e.detail);
}

/// A controller that never moves: the seam takes any controller, and the
/// engine's stall handling sees one that makes no progress.
struct StandStill;

impl auv_planner::sim::control::LocalController for StandStill {
    fn compute(
        &mut self,
        ctx: &auv_planner::sim::control::ControlContext<'_>,
    ) -> auv_planner::sim::control::ControlOutput {
        auv_planner::sim::control::ControlOutput {
            command: Default::default(),
            admissible: 1,
            chosen_dynamic_gap_m: f64::INFINITY,
            lookahead: ctx.path.lookahead(0.0),
            cruise_mps: 0.0,
        }
    }
    fn admissible(
        &mut self,
        _: &auv_planner::sim::control::ControlContext<'_>,
        _: auv_planner::sim::vehicle::Command,
    ) -> bool {
        false
    }
    fn static_margin_m(&self) -> f64 {
        0.2
    }
    fn safety_distance_m(&self) -> f64 {
        1.0
    }
    fn tick_cost(&self, _: usize) -> u64 {
        1
    }
}

#[test]
fn a_simulation_runs_any_planner_and_controller() {
    use auv_planner::plan::{AStar, Budget};
    let setup = scenario("paper-20x20").validate(&LIMITS, 64).unwrap();
    let stall_s = setup.params.stall_time_s;
    let recoveries = setup.params.max_recoveries;
    let mut sim = Simulation::with(
        setup,
        Box::new(AStar),
        Box::new(StandStill),
        &Budget::unlimited(),
    )
    .unwrap();
    sim.run();
    let s = sim.summary();
    assert_eq!(sim.plan().planner, auv_planner::plan::PlannerKind::ASTAR);
    assert_eq!(s.end_reason, Some(auv_planner::sim::EndReason::Stalled));
    assert_eq!(s.distance_travelled_m, 0.0);
    // One stall per recovery plus the last: every `stall_time_s` without progress.
    assert_eq!(s.stalls, recoveries + 1);
    assert!(
        (s.total_time_s - f64::from(recoveries + 1) * stall_s).abs() < 1e-6,
        "{s:?}"
    );
}
