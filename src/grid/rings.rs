//! Whether a polygon's rings make a polygon (RFC 7946 §3.1.6, after the
//! Simple Features rules): no ring crosses itself or another ring, and
//! every hole lies inside the outer ring. Rings may touch at a point.
//!
//! Crossings are found by a sweep line (Shamos and Hoey): O(n log n) in
//! the edges, whatever the polygon's shape.
//!
//! Long because the sweep's order and its handling of vertical edges need
//! their reasons beside them, and its generated suite (judged by testing
//! every pair) sits with it.

use nalgebra::Point2;

use crate::budget::{Budget, Stopped};

/// Why rings do not make a polygon. Rings and edges are numbered from 0 in
/// the order given (ring 0 is the outer ring; edge `j` runs from position
/// `j` to position `j + 1`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RingError {
    #[error("ring {ring} crosses itself (edges {edge} and {other})")]
    SelfCrossing {
        ring: usize,
        edge: usize,
        other: usize,
    },
    #[error("ring {ring} crosses ring {other} (its edge {edge} and their edge {other_edge})")]
    Crossing {
        ring: usize,
        edge: usize,
        other: usize,
        other_edge: usize,
    },
    #[error("hole {ring} lies outside the outer ring")]
    HoleOutside { ring: usize },
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// Checks `rings` (closed: the last position equals the first), the outer
/// ring first.
pub fn check(rings: &[Vec<Point2<f64>>], budget: &Budget) -> Result<(), RingError> {
    let edges = edges_of(rings);
    crossings(&edges, rings, budget)?;
    // No ring crosses another: a hole is inside the outer ring exactly when
    // one of its positions off the outer ring's outline is.
    let Some(outer) = rings.first() else {
        return Ok(());
    };
    for (r, hole) in rings.iter().enumerate().skip(1) {
        budget.check(0)?;
        let off_outline = hole.iter().find(|p| !on_outline(outer, **p));
        if off_outline.is_some_and(|p| !inside(outer, *p)) {
            return Err(RingError::HoleOutside { ring: r });
        }
    }
    Ok(())
}

/// The rings' edges of non-zero length, numbered within their ring.
fn edges_of(rings: &[Vec<Point2<f64>>]) -> Vec<Edge> {
    let mut edges = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        for (j, w) in ring.windows(2).enumerate() {
            if w[0] != w[1] {
                edges.push(Edge {
                    ring: r,
                    index: j,
                    a: w[0],
                    b: w[1],
                });
            }
        }
    }
    edges
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    ring: usize,
    index: usize,
    a: Point2<f64>,
    b: Point2<f64>,
}

/// An edge for the sweep: its ends ordered left to right (then bottom to
/// top), and its place in `edges`.
#[derive(Debug, Clone, Copy)]
struct Swept {
    left: Point2<f64>,
    right: Point2<f64>,
    id: u32,
}

impl Swept {
    /// The edge's height at `x` within its span (a vertical edge: its foot).
    fn y_at(&self, x: f64) -> f64 {
        let (l, r) = (self.left, self.right);
        if x <= l.x || l.x == r.x {
            l.y
        } else if x >= r.x {
            r.y
        } else {
            l.y + (x - l.x) * (r.y - l.y) / (r.x - l.x)
        }
    }

    fn slope(&self) -> f64 {
        let (l, r) = (self.left, self.right);
        if l.x == r.x {
            f64::INFINITY
        } else {
            (r.y - l.y) / (r.x - l.x)
        }
    }
}

/// Edges above one another on the sweep line, compared where both are:
/// at the later of their left ends. Edges that do not cross keep one order
/// over all the x they share, so this is a total order of the edges the
/// sweep holds at any time before the first crossing is found.
impl Ord for Swept {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        if self.id == other.id {
            return std::cmp::Ordering::Equal;
        }
        let x = self.left.x.max(other.left.x);
        self.y_at(x)
            .total_cmp(&other.y_at(x))
            .then(self.slope().total_cmp(&other.slope()))
            .then(self.id.cmp(&other.id))
    }
}

impl PartialOrd for Swept {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Swept {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}

impl Eq for Swept {}

/// The first crossing among `edges`, by a sweep from left to right
/// (Shamos and Hoey): edges are put in order on the sweep line as it
/// reaches them, and only neighbours on it are tested, so the first
/// crossing is met before the sweep passes it. O(n log n) whatever the
/// shape, in memory linear in the edges.
fn crossings(edges: &[Edge], rings: &[Vec<Point2<f64>>], budget: &Budget) -> Result<(), RingError> {
    use std::collections::BTreeSet;
    use std::ops::Bound::{Excluded, Unbounded};
    let lexical = |p: &Point2<f64>, q: &Point2<f64>| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y));
    let swept: Vec<Swept> = edges
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let (left, right) = if lexical(&e.a, &e.b).is_le() {
                (e.a, e.b)
            } else {
                (e.b, e.a)
            };
            Swept {
                left,
                right,
                id: i as u32,
            }
        })
        .collect();
    // (point, 0 for a removal and 1 for an insertion, edge): at one point
    // edges end before others begin.
    let mut events: Vec<(Point2<f64>, u8, u32)> = Vec::with_capacity(2 * swept.len());
    for s in &swept {
        events.push((s.left, 1, s.id));
        events.push((s.right, 0, s.id));
    }
    events.sort_by(|a, b| lexical(&a.0, &b.0).then(a.1.cmp(&b.1)));
    budget.check(0)?;
    let test = |i: u32, j: u32| -> Result<(), RingError> {
        let (e, f) = (&edges[i as usize], &edges[j as usize]);
        let crossing = if adjacent(e, f, rings) {
            folds_back(e, f)
        } else {
            cross(e, f)
        };
        if !crossing {
            return Ok(());
        }
        let (e, f) = if (e.ring, e.index) <= (f.ring, f.index) {
            (e, f)
        } else {
            (f, e)
        };
        Err(if e.ring == f.ring {
            RingError::SelfCrossing {
                ring: e.ring,
                edge: e.index,
                other: f.index,
            }
        } else {
            RingError::Crossing {
                ring: e.ring,
                edge: e.index,
                other: f.ring,
                other_edge: f.index,
            }
        })
    };
    // A vertical edge stands on the sweep line at its foot, but covers its
    // whole height there: vertical edges at one x are tested against each
    // other by their spans, and each against the edges the line holds
    // within its height when it is reached.
    let mut verticals: Vec<&Swept> = swept.iter().filter(|s| s.left.x == s.right.x).collect();
    verticals.sort_by(|a, b| lexical(&a.left, &b.left));
    let mut tallest: Option<&Swept> = None;
    for v in verticals {
        match tallest {
            Some(t) if t.left.x == v.left.x && v.left.y < t.right.y => {
                test(t.id, v.id)?;
                if v.right.y > t.right.y {
                    tallest = Some(v);
                }
            }
            _ => tallest = Some(v),
        }
    }
    let mut line: BTreeSet<Swept> = BTreeSet::new();
    for (k, &(_, insert, id)) in events.iter().enumerate() {
        if k % 4096 == 0 {
            budget.check(0)?;
        }
        let s = swept[id as usize];
        let below = line.range(..s).next_back().map(|b| b.id);
        let above = line.range((Excluded(s), Unbounded)).next().map(|a| a.id);
        if insert == 1 {
            line.insert(s);
            for n in [below, above].into_iter().flatten() {
                test(id, n)?;
            }
            if s.left.x == s.right.x {
                for t in line
                    .range((Excluded(s), Unbounded))
                    .take_while(|t| t.y_at(s.left.x) <= s.right.y)
                {
                    test(id, t.id)?;
                }
            }
        } else {
            line.remove(&s);
            if let (Some(b), Some(a)) = (below, above) {
                test(b, a)?;
            }
        }
    }
    Ok(())
}

/// Consecutive edges of one ring (the last and the first included), which
/// share their common position by construction.
fn adjacent(e: &Edge, f: &Edge, rings: &[Vec<Point2<f64>>]) -> bool {
    if e.ring != f.ring {
        return false;
    }
    let n = rings[e.ring].len() - 1;
    let (i, j) = (e.index.min(f.index), e.index.max(f.index));
    j == i + 1 || (i == 0 && j + 1 == n)
}

/// Whether consecutive edges run back over each other (collinear, in
/// opposite directions): they share more than their common position.
fn folds_back(e: &Edge, f: &Edge) -> bool {
    let (p, q) = if e.b == f.a { (e, f) } else { (f, e) };
    orient(p.a, p.b, q.b) == 0.0
        && (p.b.x - p.a.x) * (q.b.x - q.a.x) + (p.b.y - p.a.y) * (q.b.y - q.a.y) < 0.0
}

/// The sign of the turn a → b → c: positive to the left.
fn orient(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Whether `p`, collinear with `a`–`b`, lies strictly between them.
fn strictly_within(a: Point2<f64>, b: Point2<f64>, p: Point2<f64>) -> bool {
    let t = if (b.x - a.x).abs() >= (b.y - a.y).abs() {
        (p.x - a.x) / (b.x - a.x)
    } else {
        (p.y - a.y) / (b.y - a.y)
    };
    t > 0.0 && t < 1.0
}

/// Whether two edges cross: meet at a point inside both, or overlap along
/// a stretch. Meeting at an end (a touch) is not a crossing.
fn cross(e: &Edge, f: &Edge) -> bool {
    let (d1, d2) = (orient(e.a, e.b, f.a), orient(e.a, e.b, f.b));
    let (d3, d4) = (orient(f.a, f.b, e.a), orient(f.a, f.b, e.b));
    if d1 == 0.0 && d2 == 0.0 {
        // Collinear: a crossing when they share more than a point.
        return strictly_within(e.a, e.b, f.a)
            || strictly_within(e.a, e.b, f.b)
            || strictly_within(f.a, f.b, e.a)
            || strictly_within(f.a, f.b, e.b)
            || (e.a == f.a && e.b == f.b)
            || (e.a == f.b && e.b == f.a);
    }
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Whether `p` lies on the outline of `ring`.
fn on_outline(ring: &[Point2<f64>], p: Point2<f64>) -> bool {
    ring.windows(2).any(|w| {
        orient(w[0], w[1], p) == 0.0
            && p.x >= w[0].x.min(w[1].x)
            && p.x <= w[0].x.max(w[1].x)
            && p.y >= w[0].y.min(w[1].y)
            && p.y <= w[0].y.max(w[1].y)
    })
}

/// Whether `p` is inside `ring` (even-odd).
fn inside(ring: &[Point2<f64>], p: Point2<f64>) -> bool {
    let mut inside = false;
    for w in ring.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(points: &[(f64, f64)]) -> Vec<Point2<f64>> {
        let mut r: Vec<_> = points.iter().map(|&(x, y)| Point2::new(x, y)).collect();
        r.push(r[0]);
        r
    }

    fn check_of(rings: &[Vec<Point2<f64>>]) -> Result<(), RingError> {
        check(rings, &Budget::unlimited())
    }

    #[test]
    fn simple_rings_and_holes_inside_pass() {
        let square = ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = ring(&[(2.0, 2.0), (2.0, 4.0), (4.0, 4.0), (4.0, 2.0)]);
        // A hole touching the outer ring at one position.
        let touching = ring(&[(0.0, 5.0), (3.0, 6.0), (3.0, 4.0)]);
        assert_eq!(check_of(&[square.clone(), hole, touching]), Ok(()));
    }

    #[test]
    fn a_bow_tie_crosses_itself() {
        let bow = ring(&[(0.0, 0.0), (4.0, 4.0), (4.0, 0.0), (0.0, 4.0)]);
        assert_eq!(
            check_of(&[bow]),
            Err(RingError::SelfCrossing {
                ring: 0,
                edge: 0,
                other: 2
            })
        );
        // An edge doubling back over the one before it.
        let spike = ring(&[(0.0, 0.0), (4.0, 0.0), (2.0, 0.0), (2.0, 3.0)]);
        assert!(matches!(
            check_of(&[spike]),
            Err(RingError::SelfCrossing { ring: 0, .. })
        ));
    }

    #[test]
    fn holes_outside_or_across_the_outer_ring_are_refused() {
        let square = ring(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let outside = ring(&[(20.0, 20.0), (22.0, 20.0), (22.0, 22.0)]);
        assert_eq!(
            check_of(&[square.clone(), outside]),
            Err(RingError::HoleOutside { ring: 1 })
        );
        let across = ring(&[(8.0, 4.0), (12.0, 4.0), (12.0, 6.0), (8.0, 6.0)]);
        assert_eq!(
            check_of(&[square, across]),
            Err(RingError::Crossing {
                ring: 0,
                edge: 1,
                other: 1,
                other_edge: 0
            })
        );
    }

    /// Whether any two edges cross, by testing every pair.
    fn any_pair_crosses(rings: &[Vec<Point2<f64>>]) -> bool {
        let edges = edges_of(rings);
        (0..edges.len()).any(|i| {
            (i + 1..edges.len()).any(|j| {
                let (e, f) = (&edges[i], &edges[j]);
                if adjacent(e, f, rings) {
                    folds_back(e, f)
                } else {
                    cross(e, f)
                }
            })
        })
    }

    #[test]
    fn the_sweep_finds_a_crossing_exactly_when_some_pair_crosses() {
        // 2000 generated polygons: star-shaped rings (simple), the same with
        // two positions swapped (mostly crossing), rings of random points
        // (mostly crossing), a third of them snapped to a coarse lattice
        // (vertical edges, collinear runs, touching positions), some with
        // a hole; judged by testing every pair.
        let mut seed = 11u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut agree, mut crossing) = (0, 0);
        for case in 0..2000 {
            let n = 4 + case % 40;
            let snap = |v: f64| {
                if case % 3 == 0 {
                    (v / 8.0).round() * 8.0
                } else {
                    v
                }
            };
            let mut star: Vec<(f64, f64)> = (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * (k as f64 + 0.8 * next()) / n as f64;
                    let r = 20.0 + 80.0 * next();
                    (snap(r * a.cos()), snap(r * a.sin()))
                })
                .collect();
            match case % 4 {
                1 => {
                    let (i, j) = (
                        (next() * n as f64) as usize % n,
                        (next() * n as f64) as usize % n,
                    );
                    star.swap(i, j);
                }
                2 => {
                    for p in &mut star {
                        *p = (snap(200.0 * next() - 100.0), snap(200.0 * next() - 100.0));
                    }
                }
                _ => {}
            }
            star.dedup();
            if star.len() < 3 {
                continue;
            }
            let mut rings = vec![ring(&star)];
            if case % 5 == 0 {
                let (cx, cy) = (snap(20.0 * next() - 10.0), snap(20.0 * next() - 10.0));
                rings.push(ring(&[
                    (cx, cy),
                    (cx, cy + 8.0),
                    (cx + 8.0, cy + 8.0),
                    (cx + 8.0, cy),
                ]));
            }
            let edges = edges_of(&rings);
            let swept = crossings(&edges, &rings, &Budget::unlimited()).is_err();
            let every_pair = any_pair_crosses(&rings);
            crossing += usize::from(every_pair);
            if swept == every_pair {
                agree += 1;
            } else {
                eprintln!(
                    "case {case}: the sweep says {swept}, every pair {every_pair}: {rings:?}"
                );
            }
        }
        eprintln!("{agree} polygons agree, {crossing} of them crossing");
        assert_eq!(agree, 2000);
        assert!(crossing > 600 && crossing < 1400, "{crossing}");
    }

    #[test]
    fn a_ring_of_long_spikes_is_swept_in_time() {
        // 100 000 spikes round a circle, each edge 10 % of the radius long,
        // simple: checked without testing the pairs that share a box.
        let star: Vec<(f64, f64)> = (0..100_000)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 100_000.0;
                let r = 900.0 * (1.0 + 0.1 * (k % 7) as f64 / 7.0);
                (r * a.cos(), r * a.sin())
            })
            .collect();
        let spent = Budget::unlimited().with_deadline(
            std::time::Instant::now(),
            std::time::Duration::from_secs(60),
        );
        assert_eq!(check(&[ring(&star)], &spent), Ok(()));
    }
}
