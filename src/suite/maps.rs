//! The suite's maps: the four kinds, the deterministic generator, and one
//! mission's map, endpoints and crossing obstacles.

use serde::{Deserialize, Serialize};

use super::{Mission, SuiteConfig};
use crate::grid::{Cell, Grid};
use crate::sim::obstacles::{MovingObstacle, Xy};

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

pub use crate::sim::rng::Rng;

/// Radius of the clear disc kept around start and goal, cells.
const CLEAR_RADIUS_CELLS: f64 = 2.5;

pub(super) fn mission(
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
        ..MovingObstacle::default()
    }
}
