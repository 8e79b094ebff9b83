//! Built-in simulation scenarios: the paper's two grids without moving
//! obstacles, the lateral and head-on encounters of its Fig. 8–9 on the
//! 30×30 grid (the lateral one with a static obstacle dropped on the path
//! mid-run), overtaking and crossings from either side in open water, and
//! two cluttered maps (single blocks, rooms with narrow doors). Every
//! scenario uses the default vehicle.
//!
//! Encounters are built on collision courses by construction: the mission is
//! first run without the obstacle, and the obstacle is placed so that it
//! reaches a chosen point of the planned path when the vehicle does.
//!
//! Long because the built-in maps are here as rows, beside the scenarios
//! and the obstacle-free reference run they are built on.

use std::sync::OnceLock;

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use super::current::{CurrentGridInput, CurrentInput, PointInput, VelocityInput, VortexInput};
use super::error::{ErrorKind, Limits, RequestError};
use super::grid::{CellInput, GridInput};
use super::obstacles::StaticEventInput;
use super::simulate::SimRequest;
use crate::presets;
use crate::sim::obstacles::{MovingObstacle, Xy};
use crate::sim::path::PathTracker;
use crate::sim::Simulation;

/// A scenario's name and what it shows.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioInfo {
    pub id: &'static str,
    pub description: &'static str,
}

/// Open water, 40×20 m, with a few reefs away from the centre line.
pub const OPEN_40X20: &[&str] = &[
    "........................................",
    "........................................",
    "...@@..............@@@..................",
    "...@@..............@@@...........@@.....",
    "...................................@....",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    "........................................",
    ".........@@@...............@@...........",
    ".........@@@...............@@...........",
    "........................................",
    "..................................@@....",
    "........................................",
];

/// Open water, 40×40 m, with 8 % of the cells single blocks at random
/// (clear around start and goal): diagonal gaps a point would thread.
pub const CLUTTERED_40X40: &[&str] = &[
    ".........@...@.....@@.....@........@....",
    "................@..............@@.......",
    "...........@........@...........@.......",
    ".....@.....@........@.........@@........",
    "........@..........@.@..................",
    "...@.................................@@.",
    ".................@....@.................",
    "@@.....@................................",
    ".@.@.@@........@.............@..........",
    "...@.........@...@.........@............",
    "....@@.....................@......@.....",
    "........................@..@............",
    ".......................@..........@.....",
    "...........@............................",
    "...@.....@..........@...................",
    "..@..............................@...@..",
    ".....................@...........@..@...",
    "..@@.@...@..........@......@............",
    "....@.....@......@....@.................",
    "................@.............@.........",
    "......................@.......@@....@...",
    ".......................@.....@..........",
    "..................................@.....",
    "................@.......................",
    "...........................@............",
    "......................@.................",
    "....@@.........@.....@@....@@...........",
    "...............@..................@.....",
    "................@.............@.@.@@....",
    "....................@........@........@.",
    ".......................@@.........@.....",
    ".@..............................@.......",
    ".....................................@.@",
    "......@.....................@...........",
    ".........@.....................@.......@",
    "............@.......@...................",
    "............@............@..............",
    ".......@...............@.......@........",
    "........@......@.@..@...@...............",
    "@.......@.......................@.......",
];

/// 4×4 rooms of 9×9 m whose walls have doors 1, 2 or 3 m wide.
pub const ROOMS_40X40: &[&str] = &[
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@...................@.........",
    "..........@...................@.........",
    "..........@.............................",
    "..........@.........@...................",
    "..........@.........@.........@.........",
    "....................@.........@.........",
    "..........@.........@.........@.........",
    "@@@@@@@@.@@@@...@@@@@@@@@..@@@@@@@...@@@",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@.........@...................",
    "....................@...................",
    "....................@...................",
    "....................@.........@.........",
    "..........@.........@.........@.........",
    "..........@...................@.........",
    "..........@.........@.........@.........",
    "@@@...@@@@@@@@@@@@.@@@@...@@@@@@.@@@@@@@",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@...................@.........",
    "..............................@.........",
    "..............................@.........",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@.........@...................",
    "..........@.........@.........@.........",
    "@@@@@..@@@@@@@...@@@@@@@@@@@.@@@@...@@@@",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "....................@...................",
    "..........@.........@...................",
    "..........@.............................",
    "..........@...................@.........",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
    "..........@.........@.........@.........",
];

const INFO: &[ScenarioInfo; SCENARIOS] = &[
    ScenarioInfo {
        id: "paper-20x20",
        description: "the 20×20 preset, no moving obstacles (Table I grid), with the default vehicle",
    },
    ScenarioInfo {
        id: "paper-30x30",
        description: "the 30×30 preset, no moving obstacles (the paper's Fig. 7 and Table III), with the default vehicle",
    },
    ScenarioInfo {
        id: "paper-30x30-lateral",
        description: "30×30: an obstacle crosses the path from the side, then a static obstacle drops onto the path (Fig. 8)",
    },
    ScenarioInfo {
        id: "paper-30x30-head-on",
        description: "30×30: an obstacle comes straight down the path towards the vehicle (Fig. 9)",
    },
    ScenarioInfo { id: "overtaking", description: "open water: a slower obstacle ahead on the path, going the same way" },
    ScenarioInfo { id: "crossing-port", description: "open water: an obstacle crosses the path from port (the left)" },
    ScenarioInfo {
        id: "crossing-starboard",
        description: "open water: an obstacle crosses the path from starboard (the right)",
    },
    ScenarioInfo {
        id: "cluttered-field",
        description: "40×40 m with 8 % single blocks: the plan for the hull keeps clear of the diagonal gaps a point would thread",
    },
    ScenarioInfo {
        id: "rooms-and-doors",
        description: "4×4 rooms with doors 1–3 m wide: the 0.8 m hull fits a 1 m door with 0.1 m a side, and the plan takes one only where a wider door is far",
    },
    ScenarioInfo {
        id: "uniform-current-crossing",
        description: "open water, 0.4 m/s across the route: the vehicle crabs up-current to hold its track (planned for time)",
    },
    ScenarioInfo {
        id: "vortex",
        description: "a clockwise Rankine vortex (0.5 m/s at its 8 m core) on the route: the time route rides its eastward side",
    },
    ScenarioInfo {
        id: "channel-crossing",
        description: "a 12 m band of 0.8 m/s across the route: the time route enters up-stream and lets the band carry it",
    },
];

/// Every scenario, in a fixed order.
pub fn list() -> &'static [ScenarioInfo] {
    INFO
}

pub fn names() -> Vec<&'static str> {
    INFO.iter().map(|s| s.id).collect()
}

/// The scenario's full request body.
pub fn request(name: &str) -> Option<SimRequest> {
    // Built on first use, each on its own: building runs the mission once.
    static BUILT: [OnceLock<SimRequest>; SCENARIOS] = [const { OnceLock::new() }; SCENARIOS];
    let i = INFO.iter().position(|s| s.id == name)?;
    Some(BUILT[i].get_or_init(|| build(INFO[i].id)).clone())
}

/// A request with its `scenario` resolved: the scenario's full request with
/// the request's own fields on top. Requests without one pass unchanged.
pub fn resolve(request: SimRequest) -> Result<SimRequest, RequestError> {
    let Some(name) = request.scenario.clone() else {
        return Ok(request);
    };
    let base = self::request(&name).ok_or_else(|| {
        RequestError::new(
            ErrorKind::InvalidOption,
            "/scenario",
            format!(
                "no scenario named {name:?}; scenarios are {}",
                names().join(", ")
            ),
        )
    })?;
    Ok(request.over(base))
}

/// Number of built-in scenarios.
const SCENARIOS: usize = 12;

/// A request on a rows grid with default vehicle and controller.
pub fn base(rows: &[&str], start: (u32, u32), goal: (u32, u32)) -> SimRequest {
    SimRequest {
        grid: Some(GridInput {
            rows: Some(rows.iter().map(|r| r.to_string()).collect()),
            ..GridInput::default()
        }),
        start: Some(
            CellInput {
                x: i64::from(start.0),
                y: i64::from(start.1),
            }
            .into(),
        ),
        goal: Some(
            CellInput {
                x: i64::from(goal.0),
                y: i64::from(goal.1),
            }
            .into(),
        ),
        resolution_m: Some(1.0),
        ..SimRequest::default()
    }
}

/// A paper preset with the default vehicle (0.4 m radius): its plan keeps
/// the hull plus the default margin clear, through the one-cell passages
/// only where they leave room.
pub(crate) fn preset_base(name: &str) -> SimRequest {
    let p = presets::find(name).expect("built-in preset");
    base(p.rows, (p.start.x, p.start.y), (p.goal.x, p.goal.y))
}

/// The obstacle-free run of a request: the planned path and when the
/// vehicle passes each point. Used to put obstacles on collision courses.
pub struct Reference {
    path: PathTracker,
    samples: Vec<(f64, Point2<f64>)>,
}

impl Reference {
    /// Runs the request without moving obstacles.
    pub fn of(request: &SimRequest) -> Self {
        let setup = request
            .clone()
            .validate(
                &Limits {
                    max_cells: u64::MAX,
                },
                usize::MAX,
            )
            .expect("built-in scenario is valid");
        let mut sim = Simulation::new(setup);
        sim.run();
        let path = PathTracker::new(sim.current_path().to_vec());
        let samples = sim
            .trajectory()
            .iter()
            .map(|s| (s.t_s, Point2::new(s.x_m, s.y_m)))
            .collect();
        Self { path, samples }
    }

    /// How long the obstacle-free run took, s.
    pub fn duration_s(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.0)
    }

    /// Where the obstacle-free run was at `t_s`, and its direction of
    /// travel there (over the next second).
    pub fn pose_at(&self, t_s: f64) -> (Point2<f64>, Vector2<f64>) {
        let at = |t: f64| {
            let k = self
                .samples
                .partition_point(|s| s.0 < t)
                .min(self.samples.len() - 1);
            self.samples[k].1
        };
        let (p, q) = (at(t_s), at(t_s + 1.0));
        let d = q - p;
        let d = if d.norm() > 1e-9 {
            d / d.norm()
        } else {
            Vector2::new(1.0, 0.0)
        };
        (p, d)
    }

    /// When the vehicle passes nearest to `p`.
    pub fn time_at(&self, p: Point2<f64>) -> f64 {
        self.samples
            .iter()
            .min_by(|a, b| (a.1 - p).norm().total_cmp(&(b.1 - p).norm()))
            .map_or(0.0, |s| s.0)
    }

    /// A point at fraction `f` of the longest straight segment, and that segment's direction.
    pub fn on_longest_segment(&self, f: f64) -> (Point2<f64>, Vector2<f64>) {
        let pts = self.path.points();
        let (i, _) = pts
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, (w[1] - w[0]).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a path of at least two points");
        let (a, b) = (pts[i], pts[i + 1]);
        (a + (b - a) * f, (b - a).normalize())
    }
}

/// A moving obstacle appearing at time 0.
pub fn obstacle(
    id: &str,
    at: Point2<f64>,
    velocity: Vector2<f64>,
    radius_m: f64,
) -> MovingObstacle {
    MovingObstacle {
        id: id.into(),
        position_m: Xy::from(at),
        velocity_mps: Xy::from(velocity),
        radius_m,
        ..MovingObstacle::default()
    }
}

/// An obstacle that crosses the path at `p` (direction `d`) when the vehicle
/// gets there, coming from the side `side` (+1 starboard, -1 port).
pub fn crosser(
    id: &str,
    r: &Reference,
    p: Point2<f64>,
    d: Vector2<f64>,
    side: f64,
    speed_mps: f64,
) -> MovingObstacle {
    let t = r.time_at(p);
    // (-d.y, d.x) is d turned towards +y, the vehicle's right in this frame.
    let n = Vector2::new(-d.y, d.x) * side;
    obstacle(id, p + n * (speed_mps * t), -n * speed_mps, 0.6)
}

/// An obstacle coming down the path's direction `d` that reaches `p` when the vehicle does.
pub fn oncoming(
    id: &str,
    r: &Reference,
    p: Point2<f64>,
    d: Vector2<f64>,
    speed_mps: f64,
) -> MovingObstacle {
    let t = r.time_at(p);
    obstacle(id, p + d * (speed_mps * t), -d * speed_mps, 0.6)
}

fn build(name: &str) -> SimRequest {
    match name {
        "paper-20x20" | "paper-30x30" => preset_base(name),
        "paper-30x30-lateral" => {
            let mut req = preset_base("paper-30x30");
            let r = Reference::of(&req);
            let (p, d) = r.on_longest_segment(0.45);
            req.obstacles = Some(vec![crosser("fish-1", &r, p, d, -1.0, 0.4).into()]);
            // A static block dropped on the path 7 m further on, while the vehicle is 5 m short of it.
            let s_block = (r.path.arc_length_of(p) + 7.0).min(r.path.length_m() - 4.0);
            let q = r.path.point_at(s_block);
            let at_s = r.time_at(r.path.point_at(s_block - 5.0));
            let cells = block_cells(&req, q);
            req.static_events = Some(vec![StaticEventInput { at_s, cells }]);
            req
        }
        "paper-30x30-head-on" => {
            let mut req = preset_base("paper-30x30");
            let r = Reference::of(&req);
            let (p, d) = r.on_longest_segment(0.7);
            req.obstacles = Some(vec![oncoming("vehicle-2", &r, p, d, 0.3).into()]);
            req
        }
        "overtaking" => {
            let mut req = base(OPEN_40X20, (2, 10), (37, 10));
            let r = Reference::of(&req);
            let (p, d) = r.on_longest_segment(0.25);
            req.obstacles = Some(vec![obstacle("slow-1", p, d * 0.3, 0.6).into()]);
            req
        }
        "crossing-port" | "crossing-starboard" => {
            let mut req = base(OPEN_40X20, (2, 10), (37, 10));
            let r = Reference::of(&req);
            let (p, d) = r.on_longest_segment(0.5);
            let side = if name == "crossing-port" { -1.0 } else { 1.0 };
            req.obstacles = Some(vec![crosser("crosser-1", &r, p, d, side, 0.5).into()]);
            req
        }
        "cluttered-field" => base(CLUTTERED_40X40, (2, 2), (37, 37)),
        "rooms-and-doors" => base(ROOMS_40X40, (2, 2), (37, 37)),
        "uniform-current-crossing" => in_current(
            60,
            30,
            CurrentInput {
                uniform: Some(VelocityInput {
                    x: Some(0.0),
                    y: Some(0.4),
                    ..VelocityInput::default()
                }),
                ..CurrentInput::default()
            },
        ),
        "vortex" => in_current(
            60,
            40,
            CurrentInput {
                vortex: Some(VortexInput {
                    center_m: PointInput { x: 30.0, y: 20.5 },
                    max_speed_mps: 0.5,
                    core_radius_m: 8.0,
                    clockwise: Some(true),
                }),
                ..CurrentInput::default()
            },
        ),
        "channel-crossing" => {
            let (w, h) = (60usize, 40usize);
            let y = (0..w * h)
                .map(|i| {
                    if (24..36).contains(&(i % w)) {
                        0.8
                    } else {
                        0.0
                    }
                })
                .collect();
            in_current(
                w,
                h,
                CurrentInput {
                    grid: Some(CurrentGridInput {
                        width: w as i64,
                        height: h as i64,
                        resolution_m: 1.0,
                        x: Some(vec![0.0; w * h]),
                        y: Some(y),
                        east: None,
                        north: None,
                    }),
                    ..CurrentInput::default()
                },
            )
        }
        _ => unreachable!("every scenario in INFO is built"),
    }
}

/// Open water `w × h` at 1 m, from the middle of the west side to the
/// middle of the east side, in `current`, planned for time.
fn in_current(w: usize, h: usize, current: CurrentInput) -> SimRequest {
    let rows: Vec<String> = (0..h).map(|_| ".".repeat(w)).collect();
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let mid = (h / 2) as u32;
    let mut req = base(&rows, (2, mid), (w as u32 - 3, mid));
    req.current = Some(current);
    req.options = Some(super::options::OptionsInput {
        objective: Some(crate::plan::Objective::Time),
        ..Default::default()
    });
    req
}

/// The free cells of the 2×2 block nearest to `q` (a point on the path).
fn block_cells(req: &SimRequest, q: Point2<f64>) -> Vec<CellInput> {
    let (x0, y0) = ((q.x - 0.5).floor() as i64, (q.y - 0.5).floor() as i64);
    let goal = req.goal.expect("scenario has a goal");
    let rows = req
        .grid
        .as_ref()
        .and_then(|g| g.rows.as_ref())
        .expect("scenario grid is rows");
    let mut cells = Vec::new();
    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let (x, y) = (x0 + dx, y0 + dy);
        let free = rows
            .get(y as usize)
            .and_then(|r| r.as_bytes().get(x as usize))
            .is_some_and(|&b| b == b'.');
        if free && (Some(x), Some(y)) != (goal.x, goal.y) {
            cells.push(CellInput { x, y });
        }
    }
    cells
}
