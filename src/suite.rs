//! Generated mission suites: ordinary cluttered maps from a fixed seed, run
//! to the end, with the rates a user compares controller settings by
//! (behind `auv-planner evaluate`).
//!
//! Four kinds of map, each `size × size` cells, start near the top-left
//! corner and goal near the bottom-right one:
//! - `cells`: single blocked cells, 5–20 % of the map;
//! - `rectangles`: 6–14 random blocks of 2–8 cells a side;
//! - `rooms`: a 4×4 grid of rooms whose walls have doors 1–3 cells wide;
//! - `movingai`: crops of MovingAI benchmark maps the caller supplies.
//!
//! Start and goal keep a clear disc around them so that every mission can
//! at least begin. Missions optionally meet moving obstacles crossing the
//! straight line from start to goal.

use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::grid::{Cell, Grid};
use crate::plan::NoPathReason;
use crate::sim::obstacles::{MovingObstacle, Xy};
use crate::sim::{EndReason, EventKind, Simulation};
use crate::wire::simulate::SimRequest;
use crate::wire::{CellInput, GridInput, Limits, RequestError};

/// Kinds of generated map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapKind {
    Cells,
    Rectangles,
    Rooms,
    Movingai,
}

impl MapKind {
    pub const ALL: [MapKind; 4] = [
        MapKind::Cells,
        MapKind::Rectangles,
        MapKind::Rooms,
        MapKind::Movingai,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            MapKind::Cells => "cells",
            MapKind::Rectangles => "rectangles",
            MapKind::Rooms => "rooms",
            MapKind::Movingai => "movingai",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

/// A small deterministic generator (SplitMix64): the same seed gives the
/// same suite on every machine.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `lo..=hi`.
    pub fn range(&mut self, lo: u32, hi: u32) -> u32 {
        lo + (self.next_u64() % u64::from(hi - lo + 1)) as u32
    }
}

/// How a suite is generated.
#[derive(Debug, Clone)]
pub struct SuiteConfig {
    pub seed: u64,
    pub count: usize,
    /// Map kinds, taken in turn.
    pub kinds: Vec<MapKind>,
    /// Map side, cells.
    pub size: u32,
    /// Cell sides, m, taken in turn (after the kinds).
    pub resolutions_m: Vec<f64>,
    /// Moving obstacles per mission, crossing the line from start to goal.
    pub obstacles: u32,
    /// MovingAI maps to crop (`movingai` missions need at least one).
    pub movingai: Vec<Grid>,
    /// Vehicle, controller, plan options and engine settings of every
    /// mission (its grid, start and goal are the suite's).
    pub settings: SimRequest,
}

impl Default for SuiteConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            count: 40,
            kinds: vec![MapKind::Cells, MapKind::Rectangles, MapKind::Rooms],
            size: 40,
            resolutions_m: vec![1.0],
            obstacles: 0,
            movingai: Vec::new(),
            settings: SimRequest::default(),
        }
    }
}

/// One generated mission.
#[derive(Debug, Clone)]
pub struct Mission {
    pub index: usize,
    pub kind: MapKind,
    pub resolution_m: f64,
    pub grid: Grid,
    pub start: Cell,
    pub goal: Cell,
    pub obstacles: Vec<MovingObstacle>,
}

impl Mission {
    /// The simulation request of this mission on top of the settings.
    pub fn request(&self, settings: &SimRequest) -> SimRequest {
        let mut req = settings.clone();
        req.scenario = None;
        req.grid = Some(GridInput {
            rows: Some(self.grid.to_rows()),
            ..GridInput::default()
        });
        req.start = Some(CellInput {
            x: i64::from(self.start.x),
            y: i64::from(self.start.y),
        });
        req.goal = Some(CellInput {
            x: i64::from(self.goal.x),
            y: i64::from(self.goal.y),
        });
        req.resolution_m = Some(self.resolution_m);
        if !self.obstacles.is_empty() {
            req.obstacles = Some(self.obstacles.iter().cloned().map(Into::into).collect());
        }
        req
    }
}

/// Radius of the clear disc kept around start and goal, cells.
const CLEAR_RADIUS_CELLS: f64 = 2.5;

/// Generates the suite's missions (the same for the same config).
pub fn generate(config: &SuiteConfig) -> Result<Vec<Mission>, String> {
    if config.kinds.is_empty() {
        return Err("no map kinds to generate".into());
    }
    if config.size < 12 {
        return Err("maps must be at least 12 cells a side".into());
    }
    if config.kinds.contains(&MapKind::Movingai) && config.movingai.is_empty() {
        return Err("movingai missions need at least one MovingAI map to crop".into());
    }
    if let Some(m) = config
        .movingai
        .iter()
        .find(|m| m.width() < config.size || m.height() < config.size)
    {
        return Err(format!(
            "a {}×{} MovingAI map is smaller than the {} cells a side of the suite's maps",
            m.width(),
            m.height(),
            config.size
        ));
    }
    let resolutions = if config.resolutions_m.is_empty() {
        vec![1.0]
    } else {
        config.resolutions_m.clone()
    };
    Ok((0..config.count)
        .map(|index| {
            let kind = config.kinds[index % config.kinds.len()];
            let resolution_m = resolutions[(index / config.kinds.len()) % resolutions.len()];
            // Each mission has its own stream, so that changing the count
            // keeps the missions before it.
            let mut rng =
                Rng::new(config.seed ^ (index as u64).wrapping_mul(0xA24B_AED4_963E_E407));
            mission(config, index, kind, resolution_m, &mut rng)
        })
        .collect())
}

fn mission(
    config: &SuiteConfig,
    index: usize,
    kind: MapKind,
    resolution_m: f64,
    rng: &mut Rng,
) -> Mission {
    let n = config.size;
    let (start, goal) = (Cell::new(2, 2), Cell::new(n - 3, n - 3));
    let mut blocked = vec![false; (n * n) as usize];
    let set = |x: i64, y: i64, blocked: &mut Vec<bool>| {
        if (0..i64::from(n)).contains(&x) && (0..i64::from(n)).contains(&y) {
            blocked[(y * i64::from(n) + x) as usize] = true;
        }
    };
    match kind {
        MapKind::Cells => {
            let density = 0.05 + 0.15 * rng.unit();
            for b in blocked.iter_mut() {
                *b = rng.unit() < density;
            }
        }
        MapKind::Rectangles => {
            for _ in 0..rng.range(6, 14) {
                let (w, h) = (rng.range(2, 8), rng.range(2, 8));
                let (x0, y0) = (rng.range(0, n - w), rng.range(0, n - h));
                for y in y0..y0 + h {
                    for x in x0..x0 + w {
                        set(i64::from(x), i64::from(y), &mut blocked);
                    }
                }
            }
        }
        MapKind::Rooms => {
            // Walls at every quarter; each wall between two rooms has one
            // door (sometimes two) 1–3 cells wide.
            let rooms = 4u32;
            let walls: Vec<u32> = (1..rooms).map(|k| k * n / rooms).collect();
            for &w in &walls {
                for t in 0..n {
                    set(i64::from(w), i64::from(t), &mut blocked);
                    set(i64::from(t), i64::from(w), &mut blocked);
                }
            }
            let mut bounds = vec![0u32];
            bounds.extend(walls.iter().copied());
            bounds.push(n);
            for &w in &walls {
                for r in 0..rooms as usize {
                    let (lo, hi) = (bounds[r] + usize::from(r > 0) as u32, bounds[r + 1]);
                    if hi <= lo + 3 {
                        continue;
                    }
                    let doors = if rng.unit() < 0.25 { 2 } else { 1 };
                    for _ in 0..doors {
                        let width = rng.range(1, 3);
                        let at = rng.range(lo, hi - width);
                        for t in at..at + width {
                            let i = (t * n + w) as usize; // a door in the vertical wall
                            blocked[i] = false;
                        }
                        let width = rng.range(1, 3);
                        let at = rng.range(lo, hi - width);
                        for t in at..at + width {
                            let i = (w * n + t) as usize; // and one in the horizontal wall
                            blocked[i] = false;
                        }
                    }
                }
            }
        }
        MapKind::Movingai => {
            let map = &config.movingai[rng.range(0, config.movingai.len() as u32 - 1) as usize];
            let (x0, y0) = (
                rng.range(0, map.width() - n),
                rng.range(0, map.height() - n),
            );
            for y in 0..n {
                for x in 0..n {
                    blocked[(y * n + x) as usize] = !map.is_free(Cell::new(x0 + x, y0 + y));
                }
            }
        }
    }
    for c in [start, goal] {
        for y in 0..n {
            for x in 0..n {
                let d = (f64::from(x) - f64::from(c.x)).hypot(f64::from(y) - f64::from(c.y));
                if d <= CLEAR_RADIUS_CELLS {
                    blocked[(y * n + x) as usize] = false;
                }
            }
        }
    }
    let grid = Grid::from_blocked(n, n, &blocked);
    let obstacles = (0..config.obstacles)
        .map(|k| crossing_obstacle(k, resolution_m, start, goal, rng))
        .collect();
    Mission {
        index,
        kind,
        resolution_m,
        grid,
        start,
        goal,
        obstacles,
    }
}

/// An obstacle crossing the straight line start–goal at a random point,
/// timed for a vehicle at about half its top speed, from a random side.
fn crossing_obstacle(k: u32, r: f64, start: Cell, goal: Cell, rng: &mut Rng) -> MovingObstacle {
    let a = (f64::from(start.x) + 0.5, f64::from(start.y) + 0.5);
    let b = (f64::from(goal.x) + 0.5, f64::from(goal.y) + 0.5);
    let f = 0.25 + 0.5 * rng.unit();
    let p = ((a.0 + (b.0 - a.0) * f) * r, (a.1 + (b.1 - a.1) * f) * r);
    let len = ((b.0 - a.0).hypot(b.1 - a.1)) * r;
    let t = f * len / 0.5;
    let (dx, dy) = ((b.0 - a.0) * r / len, (b.1 - a.1) * r / len);
    let side = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
    let speed = 0.2 + 0.4 * rng.unit();
    let (nx, ny) = (-dy * side, dx * side);
    MovingObstacle {
        id: format!("crosser-{}", k + 1),
        position_m: Xy {
            x: p.0 + nx * speed * t,
            y: p.1 + ny * speed * t,
        },
        velocity_mps: Xy {
            x: -nx * speed,
            y: -ny * speed,
        },
        radius_m: 0.3 + 0.4 * rng.unit(),
        appear_at_s: 0.0,
    }
}

/// How one mission ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionResult {
    pub index: usize,
    pub kind: MapKind,
    pub resolution_m: f64,
    pub end_reason: EndReason,
    pub total_time_s: f64,
    pub collided: bool,
    pub stalls: u32,
    pub replans: u32,
    /// Why there was no path, for `no_path` missions.
    pub no_path_reason: Option<NoPathReason>,
    /// Time of the `no_path` event (0 when the first plan found nothing).
    pub no_path_at_s: Option<f64>,
}

/// Runs one mission to its end.
pub fn run_mission(
    mission: &Mission,
    settings: &SimRequest,
) -> Result<MissionResult, RequestError> {
    let setup = mission.request(settings).validate(
        &Limits {
            max_cells: u64::MAX,
        },
        usize::MAX,
    )?;
    let mut sim = Simulation::new(setup);
    sim.run();
    let summary = sim.summary();
    let no_path = sim.events().iter().find(|e| e.kind == EventKind::NoPath);
    Ok(MissionResult {
        index: mission.index,
        kind: mission.kind,
        resolution_m: mission.resolution_m,
        end_reason: summary.end_reason.unwrap_or(EndReason::Timeout),
        total_time_s: summary.total_time_s,
        collided: summary.collided,
        stalls: summary.stalls,
        replans: summary.replans,
        no_path_reason: no_path.and_then(|e| e.no_path.as_ref()).map(|n| n.reason),
        no_path_at_s: no_path.map(|e| e.t_s),
    })
}

/// Runs every mission on `threads` threads (results in mission order);
/// `progress` is called after each mission with the number done.
pub fn run(
    missions: &[Mission],
    settings: &SimRequest,
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<MissionResult>, RequestError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    // Each thread takes the next mission and keeps its own results.
    let mut ran: Vec<(usize, Result<MissionResult, RequestError>)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    while let Some(m) = missions.get(next.fetch_add(1, Ordering::Relaxed)) {
                        mine.push((m.index, run_mission(m, settings)));
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a mission thread panicked"))
            .collect()
    });
    ran.sort_by_key(|(index, _)| *index);
    ran.into_iter().map(|(_, r)| r).collect()
}

/// How a set of missions ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Counts {
    pub missions: usize,
    pub reached: usize,
    pub collisions: usize,
    pub no_path: usize,
    /// Missions that ended `stalled` (every recovery failed).
    pub ended_stalled: usize,
    pub timeouts: usize,
}

impl Counts {
    fn of<'a>(results: impl Iterator<Item = &'a MissionResult>) -> Self {
        let mut c = Self {
            missions: 0,
            reached: 0,
            collisions: 0,
            no_path: 0,
            ended_stalled: 0,
            timeouts: 0,
        };
        for r in results {
            c.missions += 1;
            c.collisions += usize::from(r.collided);
            match r.end_reason {
                EndReason::GoalReached => c.reached += 1,
                EndReason::NoPath => c.no_path += 1,
                EndReason::Stalled => c.ended_stalled += 1,
                EndReason::Timeout => c.timeouts += 1,
                EndReason::Collision | EndReason::Stopped => {}
            }
        }
        c
    }

    /// One row of the report's table.
    fn row(&self, f: &mut fmt::Formatter<'_>, label: &str) -> fmt::Result {
        writeln!(
            f,
            "| {:<10} | {:>8} | {:>7} | {:>10} | {:>7} | {:>7} | {:>7} |",
            label,
            self.missions,
            self.reached,
            self.collisions,
            self.no_path,
            self.ended_stalled,
            self.timeouts
        )
    }
}

/// The suite's rates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SuiteReport {
    pub seed: u64,
    #[serde(flatten)]
    pub all: Counts,
    pub reach_rate: f64,
    /// Missions whose first plan found a route (all but the `no_path`
    /// answers at t = 0).
    pub routed: usize,
    /// Share of those that reached the goal (`null` when there are none).
    pub routed_reach_rate: Option<f64>,
    /// Missions that stalled at least once.
    pub missions_with_stalls: usize,
    /// Stalls over all missions.
    pub stalls: u32,
    /// Mean mission time of the missions that reached the goal, s.
    pub mean_time_s: Option<f64>,
    pub by_kind: Vec<KindReport>,
    pub results: Vec<MissionResult>,
}

/// The rates of one map kind.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct KindReport {
    pub kind: MapKind,
    #[serde(flatten)]
    pub counts: Counts,
}

impl SuiteReport {
    pub fn of(seed: u64, results: Vec<MissionResult>) -> Self {
        let all = Counts::of(results.iter());
        let times: Vec<f64> = results
            .iter()
            .filter(|r| r.end_reason == EndReason::GoalReached)
            .map(|r| r.total_time_s)
            .collect();
        let mut kinds: Vec<MapKind> = Vec::new();
        for r in &results {
            if !kinds.contains(&r.kind) {
                kinds.push(r.kind);
            }
        }
        let by_kind = kinds
            .into_iter()
            .map(|kind| KindReport {
                kind,
                counts: Counts::of(results.iter().filter(|r| r.kind == kind)),
            })
            .collect();
        let routed = results
            .iter()
            .filter(|r| r.no_path_at_s != Some(0.0))
            .count();
        Self {
            seed,
            routed,
            routed_reach_rate: (routed > 0).then(|| all.reached as f64 / routed as f64),
            reach_rate: if all.missions == 0 {
                0.0
            } else {
                all.reached as f64 / all.missions as f64
            },
            all,
            missions_with_stalls: results.iter().filter(|r| r.stalls > 0).count(),
            stalls: results.iter().map(|r| r.stalls).sum(),
            mean_time_s: (!times.is_empty())
                .then(|| times.iter().sum::<f64>() / times.len() as f64),
            by_kind,
            results,
        }
    }
}

impl fmt::Display for SuiteReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} missions, seed {}", self.all.missions, self.seed)?;
        writeln!(f)?;
        writeln!(
            f,
            "| {:<10} | {:>8} | {:>7} | {:>10} | {:>7} | {:>7} | {:>7} |",
            "maps", "missions", "reached", "collisions", "no path", "stalled", "timeout"
        )?;
        writeln!(
            f,
            "|{:-<12}|{:->10}|{:->9}|{:->12}|{:->9}|{:->9}|{:->9}|",
            "", "", "", "", "", "", ""
        )?;
        for k in &self.by_kind {
            k.counts.row(f, k.kind.as_str())?;
        }
        self.all.row(f, "all")?;
        writeln!(f)?;
        writeln!(f, "reach rate          {:.1} %", 100.0 * self.reach_rate)?;
        if let Some(rate) = self.routed_reach_rate {
            writeln!(
                f,
                "  with a route      {:.1} % ({} of the {} missions whose first plan found one)",
                100.0 * rate,
                self.all.reached,
                self.routed
            )?;
        }
        writeln!(
            f,
            "stalls              {} in {} missions (recovered unless the mission ended stalled)",
            self.stalls, self.missions_with_stalls
        )?;
        match self.mean_time_s {
            Some(t) => writeln!(
                f,
                "mean mission time   {t:.1} s (missions that reached the goal)"
            ),
            None => writeln!(f, "mean mission time   -"),
        }
    }
}
