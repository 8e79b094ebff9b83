//! The traffic suite of `auv-planner evaluate traffic` (1000 generated
//! cases, seed 2026), judged by an oracle written here: the vessels' true
//! positions from their own definitions, the separations tick by tick, the
//! COLREG checks of head-on, give-way and stand-on encounters redone on
//! the true tracks, and, for a collision, a search for any command the
//! vehicle could have held from the moment the threat could be known that
//! avoids every vessel and every blocked cell. A collision is excused only
//! when that search proves none exists. A head-on vessel gone (its track
//! ended), or an encounter over, while the range was still closing never
//! passed: the oracle does not judge its side, and the report must say the
//! same; nor does it judge
//! an encounter its vessel was not there for at all (a track kept after
//! the vessel had gone).

use auv_planner::grid::{Cell, Grid};
use auv_planner::sim::colreg::{ColregRecord, Role};
use auv_planner::sim::obstacles::MovingObstacle;
use auv_planner::sim::vehicle::{self, Command, VehicleParams, VehicleState};
use auv_planner::sim::{EndReason, SimSummary, Simulation, TrajectorySample};
use auv_planner::suite::traffic::{self, TrafficCase, TrafficConfig};
use auv_planner::wire::simulate::SimRequest;
use auv_planner::wire::Limits;

const SEED: u64 = 2026;
pub(super) const CASES: usize = 1000;

/// A vessel's true centre at `t`, from its definition (or `None` when it
/// is not there).
pub(super) fn truth(o: &MovingObstacle, t: f64) -> Option<(f64, f64)> {
    if o.track.is_empty() {
        return (t >= o.appear_at_s).then(|| {
            let dt = t - o.appear_at_s;
            (
                o.position_m.x + o.velocity_mps.x * dt,
                o.position_m.y + o.velocity_mps.y * dt,
            )
        });
    }
    let (first, last) = (o.track[0], o.track[o.track.len() - 1]);
    if t < first.t_s || (t > last.t_s && !o.hold_at_end) {
        return None;
    }
    if t >= last.t_s {
        return Some((last.position_m.x, last.position_m.y));
    }
    let w = o
        .track
        .windows(2)
        .find(|w| w[0].t_s <= t && t <= w[1].t_s)
        .expect("inside the track");
    let f = (t - w[0].t_s) / (w[1].t_s - w[0].t_s);
    Some((
        w[0].position_m.x + (w[1].position_m.x - w[0].position_m.x) * f,
        w[0].position_m.y + (w[1].position_m.y - w[0].position_m.y) * f,
    ))
}

/// A vessel's true velocity at `t` (finite differences of [`truth`]).
fn truth_velocity(o: &MovingObstacle, t: f64) -> Option<(f64, f64)> {
    let (a, b) = (truth(o, t)?, truth(o, t + 0.05)?);
    Some(((b.0 - a.0) / 0.05, (b.1 - a.1) / 0.05))
}

/// Whether a point (m, 1 m cells) keeps `r` from every blocked cell and
/// the map's edge, by brute force.
fn clear_of_cells(grid: &Grid, x: f64, y: f64, r: f64) -> bool {
    let (w, h) = (f64::from(grid.width()), f64::from(grid.height()));
    if x < r || y < r || x > w - r || y > h - r {
        return false;
    }
    let reach = r.ceil() as i64 + 1;
    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
    for gy in cy - reach..=cy + reach {
        for gx in cx - reach..=cx + reach {
            if grid.contains(gx, gy) && !grid.is_free(Cell::new(gx as u32, gy as u32)) {
                let dx = (gx as f64 - x).max(x - (gx as f64 + 1.0)).max(0.0);
                let dy = (gy as f64 - y).max(y - (gy as f64 + 1.0)).max(0.0);
                if dx.hypot(dy) < r {
                    return false;
                }
            }
        }
    }
    true
}

/// Whether some command held from `state` at `t0_s` until `until_s`
/// avoids every vessel and blocked cell: 6 surges × 21 yaw rates within
/// the vehicle's limits, integrated with its model at 0.1 s.
fn some_command_avoids(
    case: &TrafficCase,
    grid: &Grid,
    vehicle_params: &VehicleParams,
    state: VehicleState,
    t0_s: f64,
    until_s: f64,
) -> bool {
    let v = vehicle_params;
    (0..6).any(|i| {
        (0..21).any(|j| {
            let cmd = Command {
                surge_mps: v.max_surge_mps * f64::from(i) / 5.0,
                yaw_rate_radps: v.max_yaw_rate_radps * (f64::from(j) - 10.0) / 10.0,
            };
            let mut s = state;
            let mut t = t0_s;
            while t < until_s {
                s = vehicle::step(v, &s, cmd, 0.1);
                t += 0.1;
                if !clear_of_cells(grid, s.x_m, s.y_m, v.radius_m) {
                    return false;
                }
                let hit = case.vessels.iter().any(|o| {
                    truth(o, t).is_some_and(|(x, y)| {
                        (x - s.x_m).hypot(y - s.y_m) < v.radius_m + o.radius_m
                    })
                });
                if hit {
                    return false;
                }
            }
            true
        })
    })
}

/// The first moment a vessel's course into a contact at `t_c` could be
/// known: its last turn before the contact (or the start); for a sensed
/// vessel, the first fix due after that turn when fixes carry a velocity,
/// the second when they carry only a position (one position after a turn
/// shows that it turned, not where it is going). Fixes are due every
/// period from the vessel's first point; a lost one only makes the true
/// moment later, so the proof from here is the stronger one.
fn threat_known_s(o: &MovingObstacle, t_c: f64) -> f64 {
    let turned_s = o
        .track
        .iter()
        .map(|p| p.t_s)
        .filter(|&t| t < t_c)
        .fold(0.0, f64::max);
    match o.sensing {
        Some(sensing) if turned_s > o.first_s() => {
            let first = ((turned_s - o.first_s()) / sensing.period_s - 1e-9).ceil();
            let fixes = if sensing.velocity_sigma_mps.is_some() {
                0.0
            } else {
                1.0
            };
            (o.first_s() + (first + fixes) * sensing.period_s).min(t_c)
        }
        _ => turned_s,
    }
}

/// What one case left to judge.
pub(super) struct Ran {
    pub case: TrafficCase,
    pub grid: Grid,
    pub vehicle: VehicleParams,
    pub trajectory: Vec<TrajectorySample>,
    pub summary: SimSummary,
}

fn run_all(cases: Vec<TrafficCase>, settings: &SimRequest) -> Vec<Ran> {
    // One thread: the suite shares the machine with the other tests
    // (timing ones among them) for its 40 s.
    auv_planner::suite::run_each(&cases, 1, &|_| {}, |case| {
        let setup = case
            .request(settings)
            .validate(
                &Limits {
                    max_cells: u64::MAX,
                },
                usize::MAX,
            )
            .expect("a generated case is valid");
        let (grid, vehicle) = (setup.grid.clone(), setup.vehicle);
        let mut sim = Simulation::new(setup);
        sim.run();
        Ran {
            case: case.clone(),
            grid,
            vehicle,
            trajectory: sim.trajectory().to_vec(),
            summary: sim.summary(),
        }
    })
}

/// The samples of an encounter's span.
fn span<'a>(r: &'a Ran, rec: &ColregRecord) -> impl Iterator<Item = &'a TrajectorySample> {
    let (a, b) = (rec.start_s - 1e-6, rec.end_s + 1e-6);
    r.trajectory
        .iter()
        .filter(move |s| s.t_s >= a && s.t_s <= b)
}

fn wrap(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a < -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// The oracle's verdict on one encounter (`None`: a role it does not judge).
pub(super) fn oracle_complies(r: &Ran, rec: &ColregRecord) -> Option<bool> {
    let o = r.case.vessels.iter().find(|o| o.id == rec.obstacle_id)?;
    let samples: Vec<&TrajectorySample> = span(r, rec).collect();
    let first = samples.first()?;
    // Its vessel not there at any tick: the controller saw only a track it
    // had left, and there is nothing to judge.
    if samples.iter().all(|s| truth(o, s.t_s).is_none()) {
        return None;
    }
    match rec.role {
        Role::HeadOn => {
            // Port to port: at the closest approach it is on our port side.
            let present: Vec<(&&TrajectorySample, (f64, f64))> = samples
                .iter()
                .filter_map(|s| truth(o, s.t_s).map(|p| (s, p)))
                .collect();
            let d = |(s, p): &(&&TrajectorySample, (f64, f64))| (p.0 - s.x_m).hypot(p.1 - s.y_m);
            let k =
                (0..present.len()).min_by(|&a, &b| d(&present[a]).total_cmp(&d(&present[b])))?;
            // Still closing when it was last there in the encounter, and
            // then gone, or closer still at the next tick (or the run
            // over): it never passed, and there is no side to judge.
            let (last, p_last) = present[present.len() - 1];
            let closing = match r.trajectory.iter().find(|s| s.t_s > last.t_s + 1e-9) {
                None => true,
                Some(next) => truth(o, next.t_s).is_none_or(|p| {
                    (p.0 - next.x_m).hypot(p.1 - next.y_m)
                        < (p_last.0 - last.x_m).hypot(p_last.1 - last.y_m)
                }),
            };
            if k == present.len() - 1 && closing {
                return None;
            }
            let (s, p) = present[k];
            let (hx, hy) = (s.heading_rad.cos(), s.heading_rad.sin());
            Some(hx * (p.1 - s.y_m) - hy * (p.0 - s.x_m) < 0.0)
        }
        Role::CrossingGiveWay => {
            // Never on its course line's other side while ahead of it.
            let mut side: Option<f64> = None;
            let mut crossed_ahead = false;
            for s in &samples {
                let (Some(p), Some(v)) = (truth(o, s.t_s), truth_velocity(o, s.t_s)) else {
                    continue;
                };
                let n = v.0.hypot(v.1);
                if n < 0.05 {
                    continue;
                }
                let (ux, uy) = (v.0 / n, v.1 / n);
                let (rx, ry) = (s.x_m - p.0, s.y_m - p.1);
                let now = ux * ry - uy * rx;
                if side.is_some_and(|b| b * now < 0.0) && ux * rx + uy * ry > 0.0 {
                    crossed_ahead = true;
                }
                side = Some(now);
            }
            let turned = samples
                .iter()
                .map(|s| wrap(s.heading_rad - first.heading_rad).to_degrees())
                .fold(0.0, f64::max);
            let slowest = samples
                .iter()
                .map(|s| s.surge_mps)
                .fold(f64::INFINITY, f64::min);
            let plain = turned >= 29.0 || slowest <= 0.52 * first.surge_mps.max(1e-3);
            Some(!crossed_ahead && plain)
        }
        Role::CrossingStandOn | Role::BeingOvertaken => {
            // Until it acts: on its route (not more than 1 m further off
            // it than at the start) and not slower than 75 % of its start
            // speed but where its route turns (a corner asks to slow).
            let until = rec.triggered_s.unwrap_or(rec.end_s);
            let mut corner_until = f64::NEG_INFINITY;
            let mut planned = first.planned_heading_rad;
            for s in samples.iter().take_while(|s| s.t_s < until - 1e-6) {
                if wrap(s.planned_heading_rad - planned).abs() > 0.05 {
                    corner_until = s.t_s + 8.0;
                    planned = s.planned_heading_rad;
                }
                let off = s.cross_track_error_m > first.cross_track_error_m + 1.0;
                let slow = s.t_s > corner_until && s.surge_mps < 0.75 * first.surge_mps - 0.05;
                if off || slow {
                    return Some(false);
                }
            }
            Some(true)
        }
        Role::Overtaking => None,
    }
}

/// A collision the oracle found: case, map, vessel, time.
pub(super) type Collision = (usize, traffic::TrafficMap, String, f64);

/// The oracle's judgement of one seed's suite.
pub(super) struct Judged {
    /// Collisions that some held command would have avoided.
    pub collisions: Vec<Collision>,
    /// Per role: judged, complied by the oracle, the report agreeing.
    pub by_role: std::collections::BTreeMap<&'static str, (usize, usize, usize)>,
    /// Open-water cases, and those that reached the goal.
    pub open: (usize, usize),
}

impl Judged {
    fn rate(&self, role: Role) -> f64 {
        let (n, ok, _) = self.by_role[role.name()];
        ok as f64 / n as f64
    }
}

/// Generates, runs and judges the suite of `seed`.
pub(super) fn judge_suite(seed: u64) -> Judged {
    let settings = SimRequest::default();
    let config = TrafficConfig {
        seed,
        count: CASES,
        settings: settings.clone(),
    };
    let cases = traffic::generate(&config);
    assert_eq!(cases.len(), CASES);
    let vessels: usize = cases.iter().map(|c| c.vessels.len()).sum();
    let tracked = cases
        .iter()
        .flat_map(|c| &c.vessels)
        .filter(|o| !o.track.is_empty())
        .count();
    let sensed = cases
        .iter()
        .flat_map(|c| &c.vessels)
        .filter(|o| o.sensing.is_some())
        .count();
    let ran = run_all(cases, &settings);
    let mut separations = Vec::new();
    let mut collisions = Vec::new();
    let mut excluded = Vec::new();
    for r in &ran {
        // The closest approach, tick by tick, on the true positions.
        let mut closest = f64::INFINITY;
        let mut first_contact: Option<(f64, usize)> = None;
        for s in &r.trajectory {
            for (k, o) in r.case.vessels.iter().enumerate() {
                if let Some((x, y)) = truth(o, s.t_s) {
                    let gap = (x - s.x_m).hypot(y - s.y_m) - r.vehicle.radius_m - o.radius_m;
                    closest = closest.min(gap);
                    if gap < 0.0 && first_contact.is_none() {
                        first_contact = Some((s.t_s, k));
                    }
                }
            }
        }
        separations.push(closest);
        // The engine says what the oracle sees.
        assert_eq!(
            r.summary.collided,
            first_contact.is_some(),
            "case {}: the engine and the oracle disagree on a collision",
            r.case.index
        );
        let Some((t_c, k)) = first_contact else {
            continue;
        };
        // Excused only if, from the first moment the threat could be known,
        // no command held avoids every vessel until well past the contact.
        let o = &r.case.vessels[k];
        let known_s = threat_known_s(o, t_c);
        let s = r
            .trajectory
            .iter()
            .rev()
            .find(|s| s.t_s <= known_s + 1e-9)
            .expect("a sample at or before");
        let state = VehicleState {
            x_m: s.x_m,
            y_m: s.y_m,
            heading_rad: s.heading_rad,
            surge_mps: s.surge_mps,
            yaw_rate_radps: s.yaw_rate_radps,
        };
        if some_command_avoids(&r.case, &r.grid, &r.vehicle, state, s.t_s, t_c + 10.0) {
            collisions.push((r.case.index, r.case.map, o.id.clone(), t_c));
        } else {
            excluded.push(r.case.index);
        }
    }
    separations.sort_by(f64::total_cmp);
    let pct = |q: f64| separations[((q * separations.len() as f64).ceil() as usize).max(1) - 1];

    // Compliance by role, by the oracle.
    let mut by_role: std::collections::BTreeMap<&'static str, (usize, usize, usize)> =
        Default::default();
    let mut not_passed = 0;
    for r in ran.iter().filter(|r| !excluded.contains(&r.case.index)) {
        for rec in &r.summary.colreg {
            let verdict = oracle_complies(r, rec);
            if rec.role != Role::Overtaking {
                assert_eq!(
                    verdict.is_none(),
                    rec.not_judged.is_some(),
                    "case {}, {}: the report and the oracle disagree on whether it can be judged",
                    r.case.index,
                    rec.obstacle_id
                );
            }
            let Some(ok) = verdict else {
                if rec.role == Role::HeadOn {
                    not_passed += 1;
                }
                continue;
            };
            let e = by_role.entry(rec.role.name()).or_default();
            e.0 += 1;
            e.1 += usize::from(ok);
            e.2 += usize::from(ok == rec.complied);
        }
    }
    let open: Vec<&Ran> = ran.iter().filter(|r| r.case.map.open()).collect();
    let open_reached = open
        .iter()
        .filter(|r| r.summary.end_reason == Some(EndReason::GoalReached))
        .count();
    eprintln!(
        "traffic, seed {seed}: {CASES} cases, {vessels} vessels ({tracked} on tracks, {sensed} sensed); \
         {} collisions ({} excluded as unavoidable: {excluded:?}); closest approach p1 {:.2} m, \
         p5 {:.2} m, p50 {:.2} m; open water reached {open_reached} of {}",
        collisions.len() + excluded.len(),
        excluded.len(),
        pct(0.01),
        pct(0.05),
        pct(0.5),
        open.len()
    );
    eprintln!(
        "  head-on encounters over (or their vessel gone) before the pass, not judged: {not_passed}"
    );
    for (role, (n, ok, agree)) in &by_role {
        eprintln!(
            "  {role}: {ok} of {n} complied ({:.1} %), the report agrees on {agree}",
            100.0 * *ok as f64 / *n as f64
        );
    }
    let open = (open.len(), open_reached);
    Judged {
        collisions,
        by_role,
        open,
    }
}

/// The targets: no collision that a held command could have avoided,
/// compliance of 95 % head-on and give-way, 90 % stand-on, 99 % of the
/// open-water missions reaching the goal.
fn assert_targets(j: &Judged) {
    assert!(
        j.collisions.is_empty(),
        "avoidable collisions: {:?}",
        j.collisions
    );
    for (role, target) in [
        (Role::HeadOn, 0.95),
        (Role::CrossingGiveWay, 0.95),
        (Role::CrossingStandOn, 0.90),
    ] {
        let rate = j.rate(role);
        assert!(rate >= target, "{}: {rate:.3} < {target}", role.name());
    }
    let (open, reached) = j.open;
    assert!(
        reached * 100 >= open * 99,
        "open water: {reached} of {open} reached"
    );
}

#[test]
fn the_traffic_suite_never_collides_and_keeps_the_rules() {
    assert_targets(&judge_suite(SEED));
}

/// The same targets on a second generated suite, the CLI's default seed:
/// the behaviour is not tuned to one draw.
#[test]
fn a_second_traffic_suite_never_collides_and_keeps_the_rules() {
    assert_targets(&judge_suite(1));
}
