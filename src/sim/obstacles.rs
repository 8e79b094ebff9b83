//! Moving obstacles (fish, other vehicles): circles with constant velocity,
//! optionally appearing at a given time, or following a track; and the encounter analysis of the
//! paper's Fig. 2–4 (closest point of approach, virtual collision point P,
//! the times `t1`, `t2` to reach it, head-on / overtaking / crossing).

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

/// A point or vector in metres as JSON `{"x": .., "y": ..}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Xy {
    pub x: f64,
    pub y: f64,
}

impl From<Xy> for Point2<f64> {
    fn from(v: Xy) -> Self {
        Point2::new(v.x, v.y)
    }
}
impl From<Xy> for Vector2<f64> {
    fn from(v: Xy) -> Self {
        Vector2::new(v.x, v.y)
    }
}
impl From<Point2<f64>> for Xy {
    fn from(p: Point2<f64>) -> Self {
        Self { x: p.x, y: p.y }
    }
}
impl From<Vector2<f64>> for Xy {
    fn from(v: Vector2<f64>) -> Self {
        Self { x: v.x, y: v.y }
    }
}

/// A point of a manoeuvring obstacle's track: its centre at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackPoint {
    pub t_s: f64,
    pub position_m: Xy,
}

/// A moving obstacle: a circle moving at constant velocity from
/// `position_m` (its position at `appear_at_s`), absent before
/// `appear_at_s`; or, with a `track`, one that follows its waypoints
/// piecewise-linearly (turning, stopping, speeding up), present from the
/// first point's time to the last's (for ever after, holding the last
/// point, with `hold_at_end`).
///
/// `sensing` says how the controller learns of it: without, it sees the
/// obstacle as it is (position and velocity, every tick); with, only the
/// estimate made from noisy fixes (see [`super::estimate`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MovingObstacle {
    pub id: String,
    pub position_m: Xy,
    pub velocity_mps: Xy,
    pub radius_m: f64,
    #[serde(default)]
    pub appear_at_s: f64,
    /// Waypoints in time order (empty: the constant-velocity form).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub track: Vec<TrackPoint>,
    /// Whether a tracked obstacle stays at its last point.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hold_at_end: bool,
    /// How the controller senses it (`None`: it sees the truth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<super::estimate::Sensing>,
}

impl Default for Xy {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0 }
    }
}

impl MovingObstacle {
    /// A constant-velocity obstacle present from t = 0.
    pub fn constant(id: &str, position_m: Xy, velocity_mps: Xy, radius_m: f64) -> Self {
        Self {
            id: id.to_string(),
            position_m,
            velocity_mps,
            radius_m,
            ..Self::default()
        }
    }

    /// When it first exists, s.
    pub fn first_s(&self) -> f64 {
        self.track.first().map_or(self.appear_at_s, |p| p.t_s)
    }

    /// Whether it exists at time `t_s`.
    pub fn present(&self, t_s: f64) -> bool {
        match (self.track.first(), self.track.last()) {
            (Some(first), Some(last)) => t_s >= first.t_s && (self.hold_at_end || t_s <= last.t_s),
            _ => t_s >= self.appear_at_s,
        }
    }

    /// The track's segment at `t_s` (the first before it starts, the last
    /// after it ends): its ends.
    fn segment(&self, t_s: f64) -> (TrackPoint, TrackPoint) {
        let k = self.track.partition_point(|p| p.t_s <= t_s);
        let k = k.clamp(1, self.track.len().max(2) - 1);
        match (self.track.get(k - 1), self.track.get(k)) {
            (Some(&a), Some(&b)) => (a, b),
            (Some(&a), None) => (a, a),
            _ => unreachable!("a track has points"),
        }
    }

    /// Centre at time `t_s` (extrapolated backwards before it appears; a
    /// track's ends before its first point and after its last).
    pub fn position_at(&self, t_s: f64) -> Point2<f64> {
        if self.track.is_empty() {
            return Point2::from(self.position_m)
                + Vector2::from(self.velocity_mps) * (t_s - self.appear_at_s);
        }
        let (a, b) = self.segment(t_s);
        let span = b.t_s - a.t_s;
        let f = if span > 0.0 {
            ((t_s - a.t_s) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Point2::from(a.position_m) + (Vector2::from(b.position_m) - Vector2::from(a.position_m)) * f
    }

    /// Velocity at time `t_s` (a track's segment's; still outside the track).
    pub fn velocity_at(&self, t_s: f64) -> Vector2<f64> {
        if self.track.is_empty() {
            return self.velocity_mps.into();
        }
        let (a, b) = self.segment(t_s);
        let span = b.t_s - a.t_s;
        if span > 0.0 && t_s >= a.t_s && t_s < b.t_s {
            (Vector2::from(b.position_m) - Vector2::from(a.position_m)) / span
        } else {
            Vector2::zeros()
        }
    }

    /// The constant-velocity form's velocity.
    pub fn velocity(&self) -> Vector2<f64> {
        self.velocity_mps.into()
    }

    /// Fastest it ever moves, m/s.
    pub fn speed_mps(&self) -> f64 {
        if self.track.is_empty() {
            return self.velocity().norm();
        }
        self.track
            .windows(2)
            .map(|w| {
                let d = (Vector2::from(w[1].position_m) - Vector2::from(w[0].position_m)).norm();
                let span = w[1].t_s - w[0].t_s;
                if span > 0.0 {
                    d / span
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max)
    }
}

/// How two courses meet, by the angle between the velocities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EncounterKind {
    /// Courses within 45° of opposite.
    HeadOn,
    /// Courses within 45° of the same direction (one catches up the other).
    Overtaking,
    /// Anything between: the obstacle crosses from the side (the paper's lateral case).
    Crossing,
}

/// Side of the AUV the obstacle is on (relative to the AUV's heading).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Port,
    Starboard,
    Ahead,
}

/// The analysis of one AUV–obstacle pair at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Encounter {
    pub kind: EncounterKind,
    pub side: Side,
    /// Time from now to the closest point of approach (0 if already receding), s.
    pub cpa_time_s: f64,
    /// Centre-to-centre distance at the closest point of approach, m.
    pub cpa_distance_m: f64,
    /// Virtual collision point P: where the two courses cross (for parallel
    /// courses, the AUV's position at the closest approach); `None` when the
    /// courses cross behind one of them.
    pub collision_point_m: Option<Xy>,
    /// Time the AUV needs to reach P at its current speed, s.
    pub t1_s: Option<f64>,
    /// Time the obstacle needs to reach P, s.
    pub t2_s: Option<f64>,
}

/// Speeds below this count as stationary for the analysis, m/s.
const STILL_MPS: f64 = 1e-6;

/// Closest point of approach and virtual collision point of an AUV at `p_a`
/// with velocity `v_a` and an obstacle at `p_o` with velocity `v_o`.
pub fn analyse(
    p_a: Point2<f64>,
    v_a: Vector2<f64>,
    heading_rad: f64,
    p_o: Point2<f64>,
    v_o: Vector2<f64>,
) -> Encounter {
    let r = p_o - p_a;
    let v = v_o - v_a;
    let vv = v.norm_squared();
    let cpa_time_s = if vv > STILL_MPS * STILL_MPS {
        (-r.dot(&v) / vv).max(0.0)
    } else {
        0.0
    };
    let cpa_distance_m = (r + v * cpa_time_s).norm();

    let heading = Vector2::new(heading_rad.cos(), heading_rad.sin());
    let along = if v_a.norm() > STILL_MPS {
        v_a.normalize()
    } else {
        heading
    };
    let kind = if v_o.norm() <= STILL_MPS {
        // A still obstacle ahead is met like an oncoming one.
        EncounterKind::HeadOn
    } else {
        let cos = along.dot(&v_o.normalize());
        if cos <= -std::f64::consts::FRAC_1_SQRT_2 {
            EncounterKind::HeadOn
        } else if cos >= std::f64::consts::FRAC_1_SQRT_2 {
            EncounterKind::Overtaking
        } else {
            EncounterKind::Crossing
        }
    };
    let lateral = heading.perp(&r);
    let side = if lateral.abs() <= 1e-9 * r.norm().max(1.0) {
        Side::Ahead
    } else if lateral > 0.0 {
        // +y is to the right of +x in this frame (rows grow downwards).
        Side::Starboard
    } else {
        Side::Port
    };

    // Virtual collision point: p_a + s·v_a = p_o + q·v_o with s, q ≥ 0.
    let cross = v_a.perp(&v_o);
    let (point, t1, t2) = if cross.abs() > 1e-9 * (v_a.norm() * v_o.norm()).max(1e-12) {
        let s = r.perp(&v_o) / cross;
        let q = r.perp(&v_a) / cross;
        if s >= 0.0 && q >= 0.0 {
            (Some(p_a + v_a * s), Some(s), Some(q))
        } else {
            (None, None, None)
        }
    } else if v_a.norm() > STILL_MPS {
        // Parallel courses (or a still obstacle): P is where the AUV is at the closest approach.
        let p = p_a + v_a * cpa_time_s;
        let t2 = if v_o.norm() > STILL_MPS {
            let q = (p - p_o).dot(&v_o) / v_o.norm_squared();
            (q >= 0.0).then_some(q)
        } else {
            None
        };
        (Some(p), Some(cpa_time_s), t2)
    } else {
        (None, None, None)
    };
    Encounter {
        kind,
        side,
        cpa_time_s,
        cpa_distance_m,
        collision_point_m: point.map(Xy::from),
        t1_s: t1,
        t2_s: t2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point2<f64> {
        Point2::new(x, y)
    }
    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn crossing_from_the_side_meets_at_p() {
        // AUV east at 1 m/s from the origin; obstacle from (10, -5) heading south at 0.5 m/s.
        let e = analyse(p(0.0, 0.0), v(1.0, 0.0), 0.0, p(10.0, -5.0), v(0.0, 0.5));
        assert_eq!(e.kind, EncounterKind::Crossing);
        assert_eq!(e.side, Side::Port);
        let cp = e.collision_point_m.unwrap();
        assert!((cp.x - 10.0).abs() < 1e-12 && cp.y.abs() < 1e-12);
        assert!((e.t1_s.unwrap() - 10.0).abs() < 1e-12);
        assert!((e.t2_s.unwrap() - 10.0).abs() < 1e-12);
        // Both arrive at t = 10: a direct hit.
        assert!((e.cpa_time_s - 10.0).abs() < 1e-9);
        assert!(e.cpa_distance_m < 1e-9);
    }

    #[test]
    fn head_on_and_overtaking() {
        let e = analyse(p(0.0, 0.0), v(1.0, 0.0), 0.0, p(20.0, 0.5), v(-0.5, 0.0));
        assert_eq!(e.kind, EncounterKind::HeadOn);
        assert!((e.cpa_time_s - 20.0 / 1.5).abs() < 1e-9);
        assert!((e.cpa_distance_m - 0.5).abs() < 1e-9);
        assert_eq!(e.side, Side::Starboard);
        let e = analyse(p(0.0, 0.0), v(1.0, 0.0), 0.0, p(5.0, 0.0), v(0.3, 0.0));
        assert_eq!(e.kind, EncounterKind::Overtaking);
        assert_eq!(e.side, Side::Ahead);
        assert!((e.cpa_time_s - 5.0 / 0.7).abs() < 1e-9);
        let cp = e.collision_point_m.unwrap();
        assert!((cp.x - 5.0 / 0.7).abs() < 1e-9);
    }

    #[test]
    fn receding_obstacles_have_cpa_now() {
        let e = analyse(p(0.0, 0.0), v(1.0, 0.0), 0.0, p(-5.0, 0.0), v(-1.0, 0.0));
        assert_eq!(e.cpa_time_s, 0.0);
        assert!((e.cpa_distance_m - 5.0).abs() < 1e-12);
    }

    #[test]
    fn obstacles_move_from_their_appearance() {
        let o = MovingObstacle {
            appear_at_s: 10.0,
            ..MovingObstacle::constant("a", Xy { x: 1.0, y: 2.0 }, Xy { x: 0.5, y: 0.0 }, 0.5)
        };
        assert!(!o.present(9.9) && o.present(10.0));
        assert_eq!(o.position_at(12.0), p(2.0, 2.0));
    }

    #[test]
    fn tracks_turn_stop_and_end() {
        let at = |t_s: f64, x: f64, y: f64| TrackPoint {
            t_s,
            position_m: Xy { x, y },
        };
        // East 10 m in 10 s, wait 5 s, then south 10 m in 5 s (2 m/s).
        let mut o = MovingObstacle {
            track: vec![
                at(2.0, 0.0, 0.0),
                at(12.0, 10.0, 0.0),
                at(17.0, 10.0, 0.0),
                at(22.0, 10.0, 10.0),
            ],
            ..MovingObstacle::constant("t", Xy::default(), Xy::default(), 1.0)
        };
        assert!(!o.present(1.9) && o.present(2.0) && o.present(22.0) && !o.present(22.1));
        assert_eq!(o.position_at(7.0), p(5.0, 0.0));
        assert_eq!(o.velocity_at(7.0), v(1.0, 0.0));
        assert_eq!(o.position_at(14.0), p(10.0, 0.0));
        assert_eq!(o.velocity_at(14.0), v(0.0, 0.0));
        assert_eq!(o.position_at(19.5), p(10.0, 5.0));
        assert_eq!(o.velocity_at(19.5), v(0.0, 2.0));
        assert_eq!(o.speed_mps(), 2.0);
        assert_eq!(o.first_s(), 2.0);
        // Held, it stays at its last point, still.
        o.hold_at_end = true;
        assert!(o.present(1000.0));
        assert_eq!(o.position_at(1000.0), p(10.0, 10.0));
        assert_eq!(o.velocity_at(1000.0), v(0.0, 0.0));
    }
}
