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

use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

mod maps;
mod report;
pub mod traffic;

pub use maps::{MapKind, Rng};
pub use report::{Counts, KindReport, SuiteReport};

use crate::grid::{Cell, Grid};
use crate::plan::NoPathReason;
use crate::sim::obstacles::MovingObstacle;
use crate::sim::{EndReason, EventKind, Simulation};
use crate::wire::simulate::SimRequest;
use crate::wire::{CellInput, GridInput, Limits, RequestError};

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
        req.start = Some(
            CellInput {
                x: i64::from(self.start.x),
                y: i64::from(self.start.y),
            }
            .into(),
        );
        req.goal = Some(
            CellInput {
                x: i64::from(self.goal.x),
                y: i64::from(self.goal.y),
            }
            .into(),
        );
        req.resolution_m = Some(self.resolution_m);
        if !self.obstacles.is_empty() {
            req.obstacles = Some(self.obstacles.iter().cloned().map(Into::into).collect());
        }
        req
    }
}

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
            maps::mission(config, index, kind, resolution_m, &mut rng)
        })
        .collect())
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
    run_each(missions, threads, progress, |m| run_mission(m, settings))
        .into_iter()
        .collect()
}

/// `work` on every item, on `threads` threads, the results in the items'
/// order: each thread takes the next item left. `progress` is called after
/// each item with the number done.
pub fn run_each<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
    work: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    // Each thread keeps its own results, with the items' indices.
    let mut ran: Vec<(usize, R)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(item) = items.get(i) else { break };
                        mine.push((i, work(item)));
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a suite thread panicked"))
            .collect()
    });
    ran.sort_by_key(|(i, _)| *i);
    ran.into_iter().map(|(_, r)| r).collect()
}
