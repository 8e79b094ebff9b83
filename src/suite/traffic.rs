//! The traffic suite (behind `auv-planner evaluate traffic`): generated
//! encounters with other vessels, from a fixed seed, run to the end.
//!
//! Each case puts 1–5 vessels on the vehicle's route: each is aimed at a
//! point of the obstacle-free run (a meeting at the time the vehicle
//! passes there, give or take a few metres of miss), from a bearing drawn
//! all round, at 0.2–3× the vehicle's speed. About half follow a track
//! instead of a constant velocity: they turn onto their meeting course (by
//! 30°–120°), or change speed, partway. About half are sensed (position
//! noise 0.1–0.5 m, with or without a velocity, fixes every 0.5–2 s, up to
//! 20 % lost) instead of seen as they are. Maps: open water (a 90 m square
//! crossed four ways) and the built-in maps (`paper-30x30`,
//! `cluttered-field`, `rooms-and-doors`). On a built-in map a vessel keeps
//! to the water: it goes straight through free water only, in sight at
//! least 15 s before the meeting, and is gone where the water ends (a
//! vessel that finds no such course in 200 draws is left out).
//!
//! The report gives collisions, the distribution of the closest approach,
//! COLREG compliance by role and the rate of missions that reach the goal.
//!
//! Long because the generator (the maps, the vessels, keeping to the
//! water), the runner and the report's rates are one suite.

use std::collections::BTreeMap;
use std::fmt;
use std::sync::OnceLock;

use nalgebra::{Point2, Rotation2, Vector2};
use serde::{Deserialize, Serialize};

use crate::sim::colreg::Role;
use crate::sim::estimate::Sensing;
use crate::sim::obstacles::{MovingObstacle, TrackPoint, Xy};
use crate::sim::rng::Rng;
use crate::sim::{EndReason, Simulation};
use crate::wire::scenarios::{self, Reference};
use crate::wire::simulate::SimRequest;
use crate::wire::{Limits, RequestError};

/// The maps of the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrafficMap {
    /// A 90 m square of open water, crossed west to east.
    OpenEast,
    /// ... north to south.
    OpenSouth,
    /// ... south-west to north-east.
    OpenNorthEast,
    /// ... south-east to north-west.
    OpenNorthWest,
    Paper30x30,
    ClutteredField,
    RoomsAndDoors,
}

impl TrafficMap {
    pub const ALL: [TrafficMap; 7] = [
        TrafficMap::OpenEast,
        TrafficMap::OpenSouth,
        TrafficMap::OpenNorthEast,
        TrafficMap::OpenNorthWest,
        TrafficMap::Paper30x30,
        TrafficMap::ClutteredField,
        TrafficMap::RoomsAndDoors,
    ];

    /// Whether it is open water.
    pub fn open(self) -> bool {
        matches!(
            self,
            TrafficMap::OpenEast
                | TrafficMap::OpenSouth
                | TrafficMap::OpenNorthEast
                | TrafficMap::OpenNorthWest
        )
    }

    /// The map, start and goal (no vessels).
    pub fn request(self) -> SimRequest {
        const SIDE: u32 = 90;
        let open = |start: (u32, u32), goal: (u32, u32)| {
            let row = ".".repeat(SIDE as usize);
            let rows: Vec<&str> = (0..SIDE).map(|_| row.as_str()).collect();
            scenarios::base(&rows, start, goal)
        };
        match self {
            TrafficMap::OpenEast => open((5, 45), (84, 45)),
            TrafficMap::OpenSouth => open((45, 5), (45, 84)),
            TrafficMap::OpenNorthEast => open((8, 81), (81, 8)),
            TrafficMap::OpenNorthWest => open((81, 81), (8, 8)),
            TrafficMap::Paper30x30 => scenarios::preset_base("paper-30x30"),
            TrafficMap::ClutteredField => {
                scenarios::base(scenarios::CLUTTERED_40X40, (2, 2), (37, 37))
            }
            TrafficMap::RoomsAndDoors => scenarios::base(scenarios::ROOMS_40X40, (2, 2), (37, 37)),
        }
    }

    /// The obstacle-free run of the map (built once).
    fn reference(self) -> &'static Reference {
        static BUILT: [OnceLock<Reference>; 7] = [const { OnceLock::new() }; 7];
        let i = TrafficMap::ALL
            .iter()
            .position(|m| *m == self)
            .expect("listed");
        BUILT[i].get_or_init(|| Reference::of(&self.request()))
    }
}

/// How a traffic suite is generated.
#[derive(Debug, Clone)]
pub struct TrafficConfig {
    pub seed: u64,
    pub count: usize,
    /// Vehicle, controller and engine settings of every case (its map,
    /// start, goal and obstacles are the suite's).
    pub settings: SimRequest,
}

impl Default for TrafficConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            count: 100,
            settings: SimRequest::default(),
        }
    }
}

/// One generated case.
#[derive(Debug, Clone)]
pub struct TrafficCase {
    pub index: usize,
    pub map: TrafficMap,
    pub vessels: Vec<MovingObstacle>,
    /// Longest the mission may take, s.
    pub max_time_s: f64,
}

impl TrafficCase {
    /// The case as a `/simulate` body on top of the settings.
    pub fn request(&self, settings: &SimRequest) -> SimRequest {
        let base = self.map.request();
        let mut req = settings.clone();
        req.scenario = None;
        req.grid = base.grid;
        req.start = base.start;
        req.goal = base.goal;
        req.resolution_m = base.resolution_m;
        req.obstacles = Some(self.vessels.iter().cloned().map(Into::into).collect());
        req.max_time_s = Some(req.max_time_s.unwrap_or(self.max_time_s));
        req
    }
}

/// The vehicle's cruising speed the cases are scaled to, m/s.
fn cruise_mps(settings: &SimRequest) -> f64 {
    settings.vehicle.unwrap_or_default().max_surge_mps
}

fn rotate(v: Vector2<f64>, rad: f64) -> Vector2<f64> {
    Rotation2::new(rad) * v
}

/// Where a vessel may go on a map: open water everywhere; on a built-in
/// map, only the free water inside it (a vessel keeps to the water).
struct Water {
    field: Option<crate::grid::field::DistanceField>,
}

impl Water {
    fn of(map: TrafficMap) -> Self {
        if map.open() {
            return Self { field: None };
        }
        let req = map.request();
        let rows = req
            .grid
            .and_then(|g| g.rows)
            .expect("a built-in map has rows");
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let grid = crate::grid::Grid::from_rows_str(&rows).expect("a built-in map parses");
        Self {
            field: Some(crate::grid::field::DistanceField::new(&grid, 1.0)),
        }
    }

    fn open(&self) -> bool {
        self.field.is_none()
    }

    /// Whether a vessel of radius `r` can go straight from `a` to `b`.
    fn free(&self, a: Point2<f64>, b: Point2<f64>, r: f64) -> bool {
        let Some(field) = &self.field else {
            return true;
        };
        let steps = ((b - a).norm() / 0.25).ceil().max(1.0) as usize;
        (0..=steps).all(|k| field.clearance_m(a + (b - a) * (k as f64 / steps as f64)) >= r)
    }
}

/// Generates the suite's cases (the same for the same config).
pub fn generate(config: &TrafficConfig) -> Vec<TrafficCase> {
    let cruise = cruise_mps(&config.settings);
    let waters: Vec<Water> = TrafficMap::ALL.iter().map(|&m| Water::of(m)).collect();
    (0..config.count)
        .map(|index| {
            let mut rng = Rng::stream(config.seed, index as u64);
            // Open water in four cases of seven, the built-in maps in three.
            let k = index % TrafficMap::ALL.len();
            let map = TrafficMap::ALL[k];
            let reference = map.reference();
            let duration = reference.duration_s();
            let n = rng.range(1, 5);
            let vessels = (0..n)
                .filter_map(|k_vessel| {
                    // On a built-in map, drawn again until it keeps to the
                    // water (a few vessels find no such course and stay out).
                    (0..MAX_DRAWS).find_map(|_| {
                        vessel(k_vessel, &mut rng, reference, duration, cruise, &waters[k])
                    })
                })
                .collect();
            TrafficCase {
                index,
                map,
                vessels,
                max_time_s: (3.0 * duration).max(duration + 120.0),
            }
        })
        .collect()
}

/// Draws of a vessel tried before it is left out.
const MAX_DRAWS: usize = 200;
/// A vessel is in sight this long before the meeting at least, s.
const IN_SIGHT_S: f64 = 15.0;

/// One vessel aimed at a point of the obstacle-free run, keeping to the
/// water: `None` when this draw does not.
fn vessel(
    k: u32,
    rng: &mut Rng,
    r: &Reference,
    duration_s: f64,
    cruise: f64,
    water: &Water,
) -> Option<MovingObstacle> {
    let t_meet = rng.between(0.2, 0.8) * duration_s;
    let (meet, along) = r.pose_at(t_meet);
    // The bearing it comes from, relative to our course, all round; its
    // course points through the meeting point, give or take the miss.
    let from = rng.between(-std::f64::consts::PI, std::f64::consts::PI);
    let speed = cruise * rng.between(0.2, 3.0);
    let course = rotate(-along, from);
    let v = -course * speed;
    let miss = rng.between(-2.0, 2.0);
    let meet = meet + rotate(v / speed, std::f64::consts::FRAC_PI_2) * miss;
    let radius_m = rng.between(0.3, 1.0);
    let sensing = (rng.unit() < 0.5).then(|| Sensing {
        position_sigma_m: rng.between(0.1, 0.5),
        velocity_sigma_mps: (rng.unit() < 0.5).then_some(0.1),
        period_s: rng.between(0.5, 2.0),
        dropout: rng.between(0.0, 0.2),
        seed: rng.next_u64(),
    });
    let id = format!("vessel-{}", k + 1);
    let tracked = rng.unit() < 0.5;
    let (turn, factor, t_turn_f) = (rng.unit(), rng.unit(), rng.between(0.3, 0.8));
    let point = |t_s: f64, p: Point2<f64>| TrackPoint {
        t_s,
        position_m: Xy::from(p),
    };
    if !water.open() {
        // In sight for a while before the meeting, gone where the water ends.
        let back = (0..)
            .map(|i| f64::from(i) * 0.5)
            .take_while(|&d| {
                d <= speed * t_meet && water.free(meet - v / speed * d, meet, radius_m)
            })
            .last()?;
        if back < speed * IN_SIGHT_S.min(t_meet) {
            return None;
        }
        let ahead = (0..200)
            .map(|i| f64::from(i) * 0.5)
            .take_while(|&d| water.free(meet, meet + v / speed * d, radius_m))
            .last()?;
        let (t0, t1) = (t_meet - back / speed, t_meet + ahead / speed);
        return Some(MovingObstacle {
            id,
            radius_m,
            position_m: Xy::from(meet - v * (t_meet - t0)),
            track: vec![
                point(t0, meet - v * (t_meet - t0)),
                point(t1, meet + v * (t1 - t_meet)),
            ],
            sensing,
            ..MovingObstacle::default()
        });
    }
    // Long enough to have passed the meeting by far.
    let after_s = 200.0;
    if !tracked {
        let at0 = meet - v * t_meet;
        return Some(MovingObstacle {
            sensing,
            ..MovingObstacle::constant(&id, at0.into(), v.into(), radius_m)
        });
    }
    // A track: a first leg, then onto the meeting course at `t_turn`.
    let t_turn = t_meet * t_turn_f;
    let p_turn = meet - v * (t_meet - t_turn);
    let first = if turn < 0.6 {
        // A turn of 30°–120° either way.
        let angle = (30.0 + 90.0 * factor).to_radians();
        rotate(v, if turn < 0.3 { angle } else { -angle })
    } else {
        // A change of speed (a stop when the factor is small).
        v * (2.0 * factor).min(3.0 * cruise / speed)
    };
    let p0 = p_turn - first * t_turn;
    Some(MovingObstacle {
        id,
        radius_m,
        position_m: p0.into(),
        track: vec![
            point(0.0, p0),
            point(t_turn, p_turn),
            point(t_meet + after_s, meet + v * after_s),
        ],
        sensing,
        ..MovingObstacle::default()
    })
}

/// How one case ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrafficResult {
    pub index: usize,
    pub map: TrafficMap,
    pub vessels: usize,
    pub end_reason: EndReason,
    pub collided: bool,
    /// Closest approach to any vessel, surface to surface, m.
    pub min_separation_m: Option<f64>,
    /// Per encounter: its role, whether it complied, and the rules it failed.
    pub encounters: Vec<EncounterResult>,
}

/// One encounter of a case, as the COLREG report judged it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EncounterResult {
    pub obstacle_id: String,
    pub role: Role,
    pub action: crate::sim::colreg::Action,
    pub complied: bool,
    /// The rules whose checks failed, with what happened.
    pub failed: Vec<String>,
    /// Why the role's rule could not be judged (then it counts in no rate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_judged: Option<String>,
}

/// Runs one case to its end.
pub fn run_case(case: &TrafficCase, settings: &SimRequest) -> Result<TrafficResult, RequestError> {
    let setup = case.request(settings).validate(
        &Limits {
            max_cells: u64::MAX,
        },
        usize::MAX,
    )?;
    let mut sim = Simulation::new(setup);
    sim.run();
    let summary = sim.summary();
    Ok(TrafficResult {
        index: case.index,
        map: case.map,
        vessels: case.vessels.len(),
        end_reason: summary.end_reason.unwrap_or(EndReason::Timeout),
        collided: summary.collided,
        min_separation_m: summary.min_obstacle_clearance_m,
        encounters: summary
            .colreg
            .iter()
            .map(|r| EncounterResult {
                obstacle_id: r.obstacle_id.clone(),
                role: r.role,
                action: r.action,
                complied: r.complied,
                failed: r
                    .checks
                    .iter()
                    .filter(|c| !c.passed)
                    .map(|c| format!("rule {}: {}", c.rule, c.detail))
                    .collect(),
                not_judged: r.not_judged.clone(),
            })
            .collect(),
    })
}

/// Runs every case on `threads` threads (results in case order);
/// `progress` is called after each case with the number done.
pub fn run(
    cases: &[TrafficCase],
    settings: &SimRequest,
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<TrafficResult>, RequestError> {
    super::run_each(cases, threads, progress, |c| run_case(c, settings))
        .into_iter()
        .collect()
}

/// Compliance with one role.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RoleRate {
    /// Encounters judged by the role's rule.
    pub encounters: usize,
    pub complied: usize,
    pub rate: Option<f64>,
    /// Encounters its rule could not judge (no pass, or no vessel there:
    /// see `ColregRecord::not_judged`), in no rate.
    pub not_judged: usize,
}

/// The suite's rates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrafficReport {
    pub seed: u64,
    pub cases: usize,
    pub collisions: usize,
    /// Closest approaches (surface to surface, m) over the cases with
    /// vessels: 1st, 5th and 50th percentiles.
    pub separation_p1_m: Option<f64>,
    pub separation_p5_m: Option<f64>,
    pub separation_p50_m: Option<f64>,
    pub compliance: BTreeMap<String, RoleRate>,
    pub reached: usize,
    pub open_water_cases: usize,
    pub open_water_reached: usize,
    pub open_water_reach_rate: Option<f64>,
    pub results: Vec<TrafficResult>,
}

/// The `q`-quantile of sorted values (nearest rank).
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let k = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    Some(sorted[k])
}

impl TrafficReport {
    pub fn of(seed: u64, results: Vec<TrafficResult>) -> Self {
        let mut separations: Vec<f64> = results.iter().filter_map(|r| r.min_separation_m).collect();
        separations.sort_by(f64::total_cmp);
        let mut compliance: BTreeMap<String, RoleRate> = Role::ALL
            .iter()
            .map(|r| (r.name().to_string(), RoleRate::default()))
            .collect();
        for e in results.iter().flat_map(|r| &r.encounters) {
            let rate = compliance
                .get_mut(e.role.name())
                .expect("every role listed");
            if e.not_judged.is_some() {
                rate.not_judged += 1;
                continue;
            }
            rate.encounters += 1;
            rate.complied += usize::from(e.complied);
        }
        for rate in compliance.values_mut() {
            rate.rate =
                (rate.encounters > 0).then(|| rate.complied as f64 / rate.encounters as f64);
        }
        let reached = |r: &TrafficResult| r.end_reason == EndReason::GoalReached;
        let open: Vec<&TrafficResult> = results.iter().filter(|r| r.map.open()).collect();
        let open_reached = open.iter().filter(|r| reached(r)).count();
        Self {
            seed,
            cases: results.len(),
            collisions: results.iter().filter(|r| r.collided).count(),
            separation_p1_m: quantile(&separations, 0.01),
            separation_p5_m: quantile(&separations, 0.05),
            separation_p50_m: quantile(&separations, 0.5),
            compliance,
            reached: results.iter().filter(|r| reached(r)).count(),
            open_water_cases: open.len(),
            open_water_reached: open_reached,
            open_water_reach_rate: (!open.is_empty())
                .then(|| open_reached as f64 / open.len() as f64),
            results,
        }
    }
}

impl fmt::Display for TrafficReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.2} m"));
        writeln!(f, "traffic suite, seed {}: {} cases", self.seed, self.cases)?;
        writeln!(f, "collisions: {}", self.collisions)?;
        writeln!(
            f,
            "closest approach (surface to surface): p1 {}, p5 {}, p50 {}",
            m(self.separation_p1_m),
            m(self.separation_p5_m),
            m(self.separation_p50_m)
        )?;
        writeln!(
            f,
            "reached the goal: {} of {} ({} of {} in open water)",
            self.reached, self.cases, self.open_water_reached, self.open_water_cases
        )?;
        writeln!(f)?;
        writeln!(
            f,
            "| role              | encounters | complied |   rate | not judged |"
        )?;
        writeln!(
            f,
            "|-------------------|-----------:|---------:|-------:|-----------:|"
        )?;
        for (role, r) in &self.compliance {
            let rate = r
                .rate
                .map_or("—".to_string(), |x| format!("{:.1} %", 100.0 * x));
            writeln!(
                f,
                "| {role:<17} | {:>10} | {:>8} | {rate:>6} | {:>10} |",
                r.encounters, r.complied, r.not_judged
            )?;
        }
        Ok(())
    }
}
