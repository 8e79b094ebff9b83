//! Pulling a waypoint path tight: dropping a waypoint its neighbours see
//! past, moving one to an adjacent cell centre, or bending earlier, while
//! that makes the path cheaper and keeps every segment visible. Theta*
//! finishes its paths so; smoothing minimising time does too, where
//! shortcuts alone leave the zigzags of the grid's moves.

use crate::grid::{Cell, Grid, DIRECTIONS};

use super::travel::Travel;

/// What tightening needs to know of a path's segments.
pub(crate) trait Segments {
    fn grid(&self) -> &Grid;
    /// Whether the segment between two cell centres is clear.
    fn visible(&self, a: Cell, b: Cell) -> bool;
    /// Whether the vehicle may stand on the cell.
    fn traversable(&self, c: Cell) -> bool;
    /// What the segment from `a` to `b` costs (infinite when impassable).
    fn cost(&self, a: (i64, i64), b: (i64, i64)) -> f64;
}

/// What a segment between two cell centres costs, in cells: its length,
/// or with `time` its travel time in the units of length (the time at the
/// cruise speed in still water), infinite when impassable.
pub(crate) fn segment_cost(time: Option<&Travel<'_>>, a: (i64, i64), b: (i64, i64)) -> f64 {
    match time {
        None => distance(a, b),
        Some(t) => {
            let r = t.resolution_m;
            let at = |(x, y): (i64, i64)| {
                nalgebra::Point2::new((x as f64 + 0.5) * r, (y as f64 + 0.5) * r)
            };
            t.segment_time_s(at(a), at(b))
                .map_or(f64::INFINITY, |s| s * t.speed_mps / r)
        }
    }
}

pub(crate) fn distance(a: (i64, i64), b: (i64, i64)) -> f64 {
    (((a.0 - b.0).pow(2) + (a.1 - b.1).pow(2)) as f64).sqrt()
}

/// Pulls the path tight: drops a waypoint its neighbours see past, or
/// moves it to an adjacent cell centre where both its segments stay
/// visible and get cheaper, until nothing changes (a bounded number of
/// passes). The search puts bends at the centres its parents allow;
/// this finds the nearby centres that bend less.
pub(crate) fn refine<S: Segments>(space: &S, path: Vec<Cell>) -> Vec<Cell> {
    refine_with(space, path, 1e-9, 0.0)
}

/// Relaxes a path as an elastic band: every segment longer than `spacing`
/// cells gets waypoints on it at about that spacing, which move as
/// [`refine`] moves waypoints but are dropped only when that is strictly
/// cheaper, so a straight segment can bend where bending pays (minimising
/// time, across a current band); then a last [`refine`] drops the ones
/// that did not move off the line.
pub(crate) fn relax<S: Segments>(space: &S, path: Vec<Cell>, spacing: i64) -> Vec<Cell> {
    let mut dense = Vec::with_capacity(path.len());
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (
            i64::from(b.x) - i64::from(a.x),
            i64::from(b.y) - i64::from(a.y),
        );
        let pieces = (dx.abs().max(dy.abs()) / spacing).max(1);
        dense.push(a);
        for k in 1..pieces {
            let at = |o: u32, d: i64| (i64::from(o) + (d * k + pieces / 2) / pieces) as u32;
            let c = Cell::new(at(a.x, dx), at(a.y, dy));
            if space.traversable(c) {
                dense.push(c);
            }
        }
    }
    dense.extend(path.last());
    let relaxed = refine_with(space, dense, -1e-9, RELAX_MIN_GAIN);
    refine(space, relaxed)
}

/// [`refine`], dropping a waypoint when the direct segment costs at most
/// `slack` more than the two it replaces, and stopping once a pass gains
/// less than `min_gain` of the path's cost.
fn refine_with<S: Segments>(
    space: &S,
    mut path: Vec<Cell>,
    slack: f64,
    min_gain: f64,
) -> Vec<Cell> {
    let xy = |c: Cell| (i64::from(c.x), i64::from(c.y));
    let total = |p: &[Cell]| -> f64 { p.windows(2).map(|w| space.cost(xy(w[0]), xy(w[1]))).sum() };
    let mut before = if min_gain > 0.0 { total(&path) } else { 0.0 };
    for _ in 0..REFINE_PASSES {
        if min_gain > 0.0 {
            let now = total(&path);
            if before - now < min_gain * now && before != now {
                break;
            }
            before = now;
        }
        let mut changed = false;
        let mut i = 1;
        while i + 1 < path.len() {
            let (a, b) = (path[i - 1], path[i + 1]);
            let here = space.cost(xy(a), xy(path[i])) + space.cost(xy(path[i]), xy(b));
            if space.visible(a, b) && space.cost(xy(a), xy(b)) <= here + slack {
                path.remove(i);
                changed = true;
                continue;
            }
            let mut best = (here - 1e-9, path[i]);
            for (dx, dy) in DIRECTIONS {
                let (x, y) = (i64::from(path[i].x) + dx, i64::from(path[i].y) + dy);
                if !space.grid().contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                let through = space.cost(xy(a), (x, y)) + space.cost((x, y), xy(b));
                if through < best.0
                    && space.traversable(c)
                    && space.visible(a, c)
                    && space.visible(c, b)
                {
                    best = (through, c);
                }
            }
            if best.1 != path[i] {
                path[i] = best.1;
                changed = true;
            }
            i += 1;
        }
        if !changed && !cut_corners(space, &mut path) {
            break;
        }
    }
    path
}

/// Bends earlier: for each waypoint, a centre on the segment leading to
/// it that sees one of the next [`CUT_REACH`] waypoints directly, when
/// that is shorter. Returns whether the path changed.
fn cut_corners<S: Segments>(space: &S, path: &mut Vec<Cell>) -> bool {
    let xy = |c: Cell| (i64::from(c.x), i64::from(c.y));
    let length = |p: &[Cell]| {
        p.windows(2)
            .map(|w| space.cost(xy(w[0]), xy(w[1])))
            .sum::<f64>()
    };
    for i in 1..path.len().saturating_sub(1) {
        let (a, b) = (xy(path[i - 1]), xy(path[i]));
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        for k in (i + 1..path.len()).take(CUT_REACH) {
            let old = length(&path[i - 1..=k]);
            for t in 1..steps {
                // The centre nearest the segment at this step.
                let c = Cell::new(
                    (a.0 + (b.0 - a.0) * t / steps) as u32,
                    (a.1 + (b.1 - a.1) * t / steps) as u32,
                );
                let new = space.cost(a, xy(c)) + space.cost(xy(c), xy(path[k]));
                if new < old - 1e-9
                    && space.traversable(c)
                    && space.visible(path[i - 1], c)
                    && space.visible(c, path[k])
                {
                    path.splice(i..k, [c]);
                    return true;
                }
            }
        }
    }
    false
}

/// The elastic band stops once a pass gains less than this share of the
/// path's cost.
const RELAX_MIN_GAIN: f64 = 1e-3;
/// Most passes of [`refine`].
const REFINE_PASSES: usize = 64;
/// How many waypoints ahead [`cut_corners`] looks.
const CUT_REACH: usize = 3;
