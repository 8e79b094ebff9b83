//! Following the global path: the vehicle's projection on it (which only
//! moves forward), the look-ahead point, and distances to the path.

use nalgebra::Point2;

use super::vehicle::wrap_angle;
use crate::grid::los::point_segment_distance;

/// How far ahead of the current projection (along the path) the projection
/// may jump in one update, m. Keeps a path that loops back near itself from
/// being short-cut.
const PROJECTION_WINDOW_M: f64 = 3.0;

/// Where a point stands against the path, and where it should aim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pursuit {
    /// Signed distance to the path, positive to starboard, m.
    pub lateral_m: f64,
    /// Arc length of the point's projection on the path, m.
    pub arc_length_m: f64,
    /// The pure-pursuit target.
    pub target: Point2<f64>,
}

/// A polyline path with the vehicle's progress along it.
#[derive(Debug, Clone)]
pub struct PathTracker {
    points: Vec<Point2<f64>>,
    /// Arc length at each point.
    cumulative_m: Vec<f64>,
    /// Segment holding the projection.
    segment: usize,
    /// Arc length of the projection.
    progress_m: f64,
    /// End (exclusive) of the segments within the projection window.
    window_end: usize,
    /// Clearance of each segment (distance from the segment to the nearest
    /// blocked square), m; infinite until set.
    segment_clearance_m: Vec<f64>,
}

impl PathTracker {
    /// A tracker at the start of `points` (at least one point).
    pub fn new(points: Vec<Point2<f64>>) -> Self {
        assert!(!points.is_empty(), "a path has at least one point");
        let mut cumulative_m = Vec::with_capacity(points.len());
        let mut total = 0.0;
        cumulative_m.push(0.0);
        for w in points.windows(2) {
            total += (w[1] - w[0]).norm();
            cumulative_m.push(total);
        }
        let mut t = Self {
            points,
            cumulative_m,
            segment: 0,
            progress_m: 0.0,
            window_end: 0,
            segment_clearance_m: Vec::new(),
        };
        t.window_end = t.compute_window_end();
        t
    }

    pub fn points(&self) -> &[Point2<f64>] {
        &self.points
    }

    /// Sets the clearance of each segment, m (one value per segment).
    pub fn set_segment_clearances(&mut self, clearance_m: Vec<f64>) {
        debug_assert_eq!(clearance_m.len(), self.points.len().saturating_sub(1));
        self.segment_clearance_m = clearance_m;
    }

    /// The path's corners from the projection to `ahead_m` beyond it: the
    /// distance along the path to each and its change of heading, rad.
    pub fn corners_ahead(&self, ahead_m: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let from = self.progress_m;
        (self.segment + 1..self.points.len().saturating_sub(1))
            .take_while(move |&i| self.cumulative_m[i] - from <= ahead_m)
            .filter_map(move |i| {
                let (a, b) = (
                    self.points[i] - self.points[i - 1],
                    self.points[i + 1] - self.points[i],
                );
                (a.norm() > 0.0 && b.norm() > 0.0).then(|| {
                    let turn = wrap_angle(b.y.atan2(b.x) - a.y.atan2(a.x)).abs();
                    (self.cumulative_m[i] - from, turn)
                })
            })
    }

    /// The smallest clearance of the path from the projection to `ahead_m`
    /// beyond it, m (infinite when the clearances are not set).
    pub fn clearance_ahead_m(&self, ahead_m: f64) -> f64 {
        let end = self.progress_m + ahead_m;
        let mut best = f64::INFINITY;
        for (i, c) in self
            .segment_clearance_m
            .iter()
            .enumerate()
            .skip(self.segment)
        {
            if self.cumulative_m[i] > end {
                break;
            }
            best = best.min(*c);
        }
        best
    }

    pub fn length_m(&self) -> f64 {
        *self.cumulative_m.last().unwrap_or(&0.0)
    }

    pub fn progress_m(&self) -> f64 {
        self.progress_m
    }

    fn compute_window_end(&self) -> usize {
        let limit = self.progress_m + PROJECTION_WINDOW_M;
        let n_seg = self.points.len().saturating_sub(1);
        let mut end = self.segment;
        while end < n_seg && self.cumulative_m[end] <= limit {
            end += 1;
        }
        end.max(self.segment + 1).min(n_seg.max(self.segment + 1))
    }

    #[inline]
    fn segments_in_window(&self) -> std::ops::Range<usize> {
        self.segment..self.window_end
    }

    /// Arc length of the point of the whole path nearest to `p`
    /// (whatever the projection).
    pub fn arc_length_of(&self, p: Point2<f64>) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for (i, w) in self.points.windows(2).enumerate() {
            let ab = w[1] - w[0];
            let len = ab.norm();
            let t = if len == 0.0 {
                0.0
            } else {
                ((p - w[0]).dot(&ab) / (len * len)).clamp(0.0, 1.0)
            };
            let d = (p - (w[0] + ab * t)).norm();
            if d < best.0 {
                best = (d, self.cumulative_m[i] + t * len);
            }
        }
        best.1
    }

    /// Pure pursuit for a point `p` near the path: its signed lateral
    /// distance (positive to starboard), the arc length of its projection
    /// (at or ahead of the vehicle's), and the target `ahead_m` beyond that
    /// projection, shifted `offset_m` to starboard.
    pub fn pursuit(&self, p: Point2<f64>, ahead_m: f64, offset_m: f64) -> Pursuit {
        if self.points.len() < 2 {
            return Pursuit {
                lateral_m: (p - self.points[0]).norm(),
                arc_length_m: 0.0,
                target: self.points[0],
            };
        }
        let (d, s, i) = self.nearest_ahead(p);
        let normal = |j: usize| {
            let v = self.points[j + 1] - self.points[j];
            let len = v.norm();
            if len == 0.0 {
                nalgebra::Vector2::new(0.0, 1.0)
            } else {
                nalgebra::Vector2::new(-v.y, v.x) / len
            }
        };
        let lateral = if (p - self.points[i]).dot(&normal(i)) < 0.0 {
            -d
        } else {
            d
        };
        // Walk forward from the projection's segment to the target's.
        let target_s = (s + ahead_m).min(self.length_m());
        let mut j = i;
        while j + 2 < self.points.len() && self.cumulative_m[j + 1] < target_s {
            j += 1;
        }
        let seg = self.cumulative_m[j + 1] - self.cumulative_m[j];
        let t = if seg > 0.0 {
            ((target_s - self.cumulative_m[j]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let point = self.points[j] + (self.points[j + 1] - self.points[j]) * t;
        Pursuit {
            lateral_m: lateral,
            arc_length_m: s,
            target: point + normal(j) * offset_m,
        }
    }

    /// The unit normal to starboard of the path at arc length `s_m`.
    pub fn normal_at(&self, s_m: f64) -> nalgebra::Vector2<f64> {
        if self.points.len() < 2 {
            return nalgebra::Vector2::new(0.0, 1.0);
        }
        let s = s_m.clamp(0.0, self.length_m());
        let i = match self.cumulative_m.binary_search_by(|c| c.total_cmp(&s)) {
            Ok(i) | Err(i) => i.saturating_sub(1).min(self.points.len() - 2),
        };
        let d = self.points[i + 1] - self.points[i];
        let len = d.norm();
        if len == 0.0 {
            return nalgebra::Vector2::new(0.0, 1.0);
        }
        nalgebra::Vector2::new(-d.y, d.x) / len
    }

    /// Moves the projection to the nearest point of the path ahead (never back).
    pub fn update(&mut self, p: Point2<f64>) {
        if self.points.len() < 2 {
            return;
        }
        let (_, s, i) = self.nearest_ahead(p);
        self.segment = i;
        self.progress_m = s;
        self.window_end = self.compute_window_end();
    }

    /// The nearest point of the path within the window, at or ahead of the
    /// projection: (distance, arc length, segment).
    fn nearest_ahead(&self, p: Point2<f64>) -> (f64, f64, usize) {
        let mut best = (f64::INFINITY, self.progress_m, self.segment);
        for i in self.segments_in_window() {
            let (a, b) = (self.points[i], self.points[i + 1]);
            let ab = b - a;
            let len = ab.norm();
            // Points of this segment behind the projection are out of bounds.
            let t_min = if len == 0.0 {
                0.0
            } else {
                ((self.progress_m - self.cumulative_m[i]) / len).clamp(0.0, 1.0)
            };
            let t = if len == 0.0 {
                0.0
            } else {
                ((p - a).dot(&ab) / (len * len)).clamp(t_min, 1.0)
            };
            let d = (p - (a + ab * t)).norm();
            if d < best.0 - 1e-12 {
                best = (d, self.cumulative_m[i] + t * len, i);
            }
        }
        best
    }

    /// The point `ahead_m` along the path from the projection (the end if past it).
    pub fn lookahead(&self, ahead_m: f64) -> Point2<f64> {
        self.point_at(self.progress_m + ahead_m)
    }

    /// The point at arc length `s_m`, clamped to the path.
    pub fn point_at(&self, s_m: f64) -> Point2<f64> {
        let s = s_m.clamp(0.0, self.length_m());
        let i = match self.cumulative_m.binary_search_by(|c| c.total_cmp(&s)) {
            Ok(i) => return self.points[i],
            Err(i) => i.saturating_sub(1),
        };
        if i + 1 >= self.points.len() {
            return self.points[self.points.len() - 1];
        }
        let seg = self.cumulative_m[i + 1] - self.cumulative_m[i];
        let t = if seg > 0.0 {
            (s - self.cumulative_m[i]) / seg
        } else {
            0.0
        };
        self.points[i] + (self.points[i + 1] - self.points[i]) * t
    }

    /// Distance from `p` to the path near and ahead of the projection.
    pub fn distance_to(&self, p: Point2<f64>) -> f64 {
        if self.points.len() < 2 {
            return (p - self.points[0]).norm();
        }
        self.segments_in_window()
            .map(|i| point_segment_distance(p, self.points[i], self.points[i + 1]))
            .fold(f64::INFINITY, f64::min)
    }

    /// How far the path runs straight on from the projection, m: to the end
    /// of its segment and on through any segments in the same direction.
    pub fn straight_ahead_m(&self) -> f64 {
        if self.points.len() < 2 {
            return 0.0;
        }
        let i = self.segment.min(self.points.len() - 2);
        let dir = |j: usize| (self.points[j + 1] - self.points[j]).try_normalize(0.0);
        let mut end = i;
        while end + 2 < self.points.len() {
            match (dir(i), dir(end + 1)) {
                (Some(a), Some(b)) if a.dot(&b) > 1.0 - 1e-12 => end += 1,
                _ => break,
            }
        }
        (self.cumulative_m[end + 1] - self.progress_m).max(0.0)
    }

    /// Heading of the segment holding the projection, rad.
    pub fn heading_rad(&self) -> f64 {
        if self.points.len() < 2 {
            return 0.0;
        }
        let i = self.segment.min(self.points.len() - 2);
        let d = self.points[i + 1] - self.points[i];
        d.y.atan2(d.x)
    }

    /// The path from the projection to the end: the projection point, then the remaining points.
    pub fn remaining(&self) -> Vec<Point2<f64>> {
        let mut out = vec![self.point_at(self.progress_m)];
        out.extend_from_slice(&self.points[(self.segment + 1).min(self.points.len())..]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_path() -> PathTracker {
        PathTracker::new(vec![
            Point2::new(0.0, 0.0),
            Point2::new(10.0, 0.0),
            Point2::new(10.0, 10.0),
        ])
    }

    #[test]
    fn projection_advances_and_lookahead_turns_the_corner() {
        let mut t = l_path();
        assert_eq!(t.length_m(), 20.0);
        t.update(Point2::new(4.0, 0.5));
        assert!((t.progress_m() - 4.0).abs() < 1e-12);
        assert!((t.distance_to(Point2::new(4.0, 0.5)) - 0.5).abs() < 1e-12);
        t.update(Point2::new(6.5, -0.2));
        let la = t.lookahead(5.0);
        assert!((la - Point2::new(10.0, 1.5)).norm() < 1e-12, "{la:?}");
        assert_eq!(t.heading_rad(), 0.0);
    }

    #[test]
    fn arc_length_of_any_point_of_the_path() {
        let t = l_path();
        assert!((t.arc_length_of(Point2::new(10.3, 4.0)) - 14.0).abs() < 1e-12);
        assert!((t.arc_length_of(Point2::new(3.0, -1.0)) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn projection_never_moves_back() {
        let mut t = l_path();
        t.update(Point2::new(9.0, 0.0));
        t.update(Point2::new(1.0, 0.0));
        assert!((t.progress_m() - 9.0).abs() < 1e-12);
        assert_eq!(t.lookahead(100.0), Point2::new(10.0, 10.0));
    }

    #[test]
    fn remaining_starts_at_the_projection() {
        let mut t = l_path();
        t.update(Point2::new(9.5, 0.1));
        t.update(Point2::new(10.2, 3.0));
        let r = t.remaining();
        assert!((r[0] - Point2::new(10.0, 3.0)).norm() < 1e-12);
        assert_eq!(r.last(), Some(&Point2::new(10.0, 10.0)));
    }
}
