//! Pulling a waypoint path tight: dropping a waypoint its neighbours see
//! past, moving one to an adjacent cell centre, or bending earlier, while
//! that makes the path cheaper and keeps every segment visible. Theta*
//! finishes its paths so; smoothing minimising time does too, where
//! shortcuts alone leave the zigzags of the grid's moves.

use crate::budget::{Budget, Stopped};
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
pub(crate) fn refine<S: Segments>(
    space: &S,
    path: Vec<Cell>,
    budget: &Budget,
) -> Result<Vec<Cell>, Stopped> {
    let band = Band::new(space, path);
    Ok(refine_with(space, band, 1e-9, 0.0, budget)?.path)
}

/// Relaxes a path as an elastic band: every segment longer than `spacing`
/// cells gets waypoints on it at about that spacing, which move as
/// [`refine`] moves waypoints but are dropped only when that is strictly
/// cheaper, so a straight segment can bend where bending pays (minimising
/// time, across a current band); then a last [`refine`] drops the ones
/// that did not move off the line.
pub(crate) fn relax<S: Segments>(
    space: &S,
    path: Vec<Cell>,
    spacing: i64,
    budget: &Budget,
) -> Result<Vec<Cell>, Stopped> {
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
    let mut band = refine_with(
        space,
        Band::new(space, dense),
        -1e-9,
        RELAX_MIN_GAIN,
        budget,
    )?;
    // The last refine drops where the relaxation kept: a waypoint that
    // stayed put since its neighbours last changed would stay put again,
    // but may now be dropped.
    for look in &mut band.look {
        if *look == Look::Settled {
            *look = Look::Drop;
        }
    }
    Ok(refine_with(space, band, 1e-9, 0.0, budget)?.path)
}

/// How many waypoints a pass looks at between two looks at the budget
/// (each look costs up to nine pairs of segments).
const LOOKS_PER_BUDGET_CHECK: u32 = 256;

/// [`refine`], dropping a waypoint when the direct segment costs at most
/// `slack` more than the two it replaces, and stopping once a pass gains
/// less than `min_gain` of the path's cost.
///
/// Each segment's cost is kept with the path, and a waypoint is looked at
/// again only when it or a neighbour changed since it last stayed put (the
/// look depends on nothing else), so a pass costs what changed in the one
/// before, not the whole path; the result is the same as looking at every
/// waypoint every pass. Stops when `budget` is spent.
fn refine_with<S: Segments>(
    space: &S,
    mut band: Band,
    slack: f64,
    min_gain: f64,
    budget: &Budget,
) -> Result<Band, Stopped> {
    let mut before = if min_gain > 0.0 { band.total() } else { 0.0 };
    let mut until_check = LOOKS_PER_BUDGET_CHECK;
    for _ in 0..REFINE_PASSES {
        budget.check(0)?;
        if min_gain > 0.0 {
            let now = band.total();
            if before - now < min_gain * now && before != now {
                break;
            }
            before = now;
        }
        let mut changed = false;
        let mut i = 1;
        while i + 1 < band.path.len() {
            let look = std::mem::replace(&mut band.look[i], Look::Settled);
            if look == Look::Settled {
                i += 1;
                continue;
            }
            until_check -= 1;
            if until_check == 0 {
                until_check = LOOKS_PER_BUDGET_CHECK;
                budget.check(0)?;
            }
            let (a, b) = (band.path[i - 1], band.path[i + 1]);
            let here = band.cost[i - 1] + band.cost[i];
            let direct = space.cost(xy(a), xy(b));
            if direct <= here + slack && space.visible(a, b) {
                band.remove(i, direct);
                changed = true;
                continue;
            }
            if look == Look::Drop {
                i += 1;
                continue;
            }
            let mut best = (here - 1e-9, band.path[i], (0.0, 0.0));
            for (dx, dy) in DIRECTIONS {
                let (x, y) = (
                    i64::from(band.path[i].x) + dx,
                    i64::from(band.path[i].y) + dy,
                );
                if !space.grid().contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                if !space.traversable(c) {
                    continue;
                }
                let (into, out) = (space.cost(xy(a), (x, y)), space.cost((x, y), xy(b)));
                if into + out < best.0 && space.visible(a, c) && space.visible(c, b) {
                    best = (into + out, c, (into, out));
                }
            }
            if best.1 != band.path[i] {
                band.replace(i, best.1, best.2);
                changed = true;
            }
            i += 1;
        }
        if !changed && !cut_corners(space, &mut band) {
            break;
        }
    }
    debug_assert!(
        band.path
            .windows(2)
            .zip(&band.cost)
            .all(|(w, &c)| c.to_bits() == space.cost(xy(w[0]), xy(w[1])).to_bits()),
        "a kept segment cost went stale"
    );
    Ok(band)
}

fn xy(c: Cell) -> (i64, i64) {
    (i64::from(c.x), i64::from(c.y))
}

/// A path being tightened, with what each of its segments costs
/// (`cost[i]`: from waypoint `i` to `i + 1`) and which waypoints need a
/// look: by the moves (`look`) and by [`cut_corners`] (`cut`, whose look
/// at waypoint `i` depends on waypoints `i − 1 ..= i + CUT_REACH`).
struct Band {
    path: Vec<Cell>,
    cost: Vec<f64>,
    look: Vec<Look>,
    cut: Vec<bool>,
}

/// What a waypoint's next look is to try.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Look {
    /// Nothing: it stayed put since it or a neighbour last changed.
    Settled,
    /// Only dropping it (it would not move, but the slack changed).
    Drop,
    /// Dropping it, then moving it.
    Full,
}

impl Band {
    fn new<S: Segments>(space: &S, path: Vec<Cell>) -> Self {
        let cost = path
            .windows(2)
            .map(|w| space.cost(xy(w[0]), xy(w[1])))
            .collect();
        let n = path.len();
        Self {
            path,
            cost,
            look: vec![Look::Full; n],
            cut: vec![true; n],
        }
    }

    /// The path's cost, summed in order.
    fn total(&self) -> f64 {
        self.cost.iter().sum()
    }

    /// Waypoint `j` or its place changed: its neighbours' looks and the
    /// corner cuts whose window holds it are due again.
    fn touched(&mut self, j: usize) {
        let n = self.path.len();
        for i in j.saturating_sub(1)..(j + 2).min(n) {
            self.look[i] = Look::Full;
        }
        for i in j.saturating_sub(CUT_REACH + 1)..(j + 2).min(n) {
            self.cut[i] = true;
        }
    }

    /// Moves waypoint `i` to `c`, its segments now costing `into` and `out`.
    fn replace(&mut self, i: usize, c: Cell, (into, out): (f64, f64)) {
        self.path[i] = c;
        self.cost[i - 1] = into;
        self.cost[i] = out;
        self.touched(i);
    }

    /// Drops waypoint `i`, the segment past it costing `direct`.
    fn remove(&mut self, i: usize, direct: f64) {
        self.path.remove(i);
        self.look.remove(i);
        self.cut.remove(i);
        self.cost.remove(i);
        self.cost[i - 1] = direct;
        self.touched(i - 1);
        self.touched(i);
    }

    /// Replaces waypoints `i..k` by `c`, its segments costing `into` and
    /// `out`.
    fn splice(&mut self, i: usize, k: usize, c: Cell, (into, out): (f64, f64)) {
        self.path.splice(i..k, [c]);
        self.look.splice(i..k, [Look::Full]);
        self.cut.splice(i..k, [true]);
        self.cost.splice(i - 1..k, [into, out]);
        self.touched(i - 1);
        self.touched(i);
        self.touched(i + 1);
    }
}

/// Bends earlier: for each waypoint, a centre on the segment leading to
/// it that sees one of the next [`CUT_REACH`] waypoints directly, when
/// that is cheaper. Returns whether the path changed (at the first such
/// bend). Waypoints whose window did not change since they last found
/// nothing are passed over.
fn cut_corners<S: Segments>(space: &S, band: &mut Band) -> bool {
    let mut into = Vec::new();
    for i in 1..band.path.len().saturating_sub(1) {
        if !band.cut[i] {
            continue;
        }
        let (a, b) = (xy(band.path[i - 1]), xy(band.path[i]));
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        // The centre nearest the segment at step `t`.
        let at = |t: i64| {
            Cell::new(
                (a.0 + (b.0 - a.0) * t / steps) as u32,
                (a.1 + (b.1 - a.1) * t / steps) as u32,
            )
        };
        // The cost to each, and (once asked) whether it can be stood on
        // and seen from the waypoint before.
        into.clear();
        into.extend((1..steps).map(|t| (space.cost(a, xy(at(t))), None)));
        let mut old = band.cost[i - 1];
        for k in (i + 1..band.path.len()).take(CUT_REACH) {
            old += band.cost[k - 1];
            for t in 1..steps {
                let c = at(t);
                let (first, reachable) = &mut into[t as usize - 1];
                let out = space.cost(xy(c), xy(band.path[k]));
                if *first + out < old - 1e-9
                    && *reachable.get_or_insert_with(|| {
                        space.traversable(c) && space.visible(band.path[i - 1], c)
                    })
                    && space.visible(c, band.path[k])
                {
                    let first = *first;
                    band.splice(i, k, c, (first, out));
                    return true;
                }
            }
        }
        band.cut[i] = false;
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
