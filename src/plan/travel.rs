//! Travel through moving water: what a path costs in time and energy at a
//! cruise speed through the water, in a current, and the time objective the
//! planners can minimise instead of length.
//!
//! At water speed `V` along a unit direction `ê` in a current `c`, the
//! vehicle crabs so that its velocity over ground lies along `ê`; its ground
//! speed is `s = c·ê + sqrt(V² − (c×ê)²)`. With `|c×ê| > V` it cannot hold
//! the line at all, and with `s ≤ 0` it is swept back: the way is
//! impassable. A segment's time is `∫ dl / s`, by the midpoint rule on
//! pieces of at most a map cell, or of half the sample spacing of a
//! sampled field coarser than that (the bilinear field is smooth between
//! its samples); it is exact for a uniform current, which makes `s`
//! constant.
//!
//! Energy: the vehicle draws its hotel load `P_h` (sensors, computers) and
//! the power to overcome drag, which grows with the cube of its speed
//! through the water: `P = P_h + P_1 · (u / 1 m/s)³`, `P_1` the drag power
//! at 1 m/s. At constant water speed `V` a path of time `T` costs
//! `E = (P_h + P_1·V³) · T`.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::grid::current::CurrentField;
use crate::grid::los::centre;
use crate::grid::Cell;

/// What a planner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Path length (the paper's).
    #[default]
    Distance,
    /// Travel time at the cruise speed, in the current.
    Time,
}

/// Default cruise speed through the water, m/s: the default vehicle's
/// largest surge.
pub const DEFAULT_CRUISE_SPEED_MPS: f64 = 1.0;

/// The power a vehicle draws: hotel load plus drag power ∝ speed³.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerModel {
    /// Hotel load (sensors, computers, payload), W.
    pub hotel_power_w: f64,
    /// Propulsion power at 1 m/s through the water, W (it scales as speed³).
    pub drag_power_w_at_1mps: f64,
}

/// The defaults: a mid-sized survey AUV (100 W of hotel load; 50 W of
/// propulsion at 1 m/s, 169 W at 1.5 m/s).
impl Default for PowerModel {
    fn default() -> Self {
        Self {
            hotel_power_w: 100.0,
            drag_power_w_at_1mps: 50.0,
        }
    }
}

impl PowerModel {
    /// Power drawn at water speed `u_mps`, W.
    pub fn power_w(&self, u_mps: f64) -> f64 {
        self.hotel_power_w + self.drag_power_w_at_1mps * u_mps.abs().powi(3)
    }

    /// Energy of `time_s` at water speed `u_mps`, kJ.
    pub fn energy_kj(&self, u_mps: f64, time_s: f64) -> f64 {
        self.power_w(u_mps) * time_s / 1e3
    }
}

/// Ground speed along the unit direction `e` at water speed `v_mps` in the
/// current `c`, m/s; `None` when the vehicle cannot make headway along it.
#[inline]
pub fn ground_speed_mps(c: Vector2<f64>, e: Vector2<f64>, v_mps: f64) -> Option<f64> {
    let along = c.dot(&e);
    let across = c.x * e.y - c.y * e.x;
    let left = v_mps * v_mps - across * across;
    if left < 0.0 {
        return None;
    }
    let s = along + left.sqrt();
    (s > 0.0).then_some(s)
}

/// How long paths take on a grid of `resolution_m` cells at `speed_mps`
/// through the water in `field`.
#[derive(Debug, Clone, Copy)]
pub struct Travel<'a> {
    pub field: &'a CurrentField,
    pub speed_mps: f64,
    pub resolution_m: f64,
}

impl Travel<'_> {
    /// Time from `a` to `b` (map-frame metres) on a straight line, s;
    /// `None` when some part of it is impassable.
    pub fn segment_time_s(&self, a: Point2<f64>, b: Point2<f64>) -> Option<f64> {
        let d = b - a;
        let length_m = d.norm();
        if length_m == 0.0 {
            return Some(0.0);
        }
        let e = d / length_m;
        if let CurrentField::Uniform(c) = self.field {
            return ground_speed_mps(*c, e, self.speed_mps).map(|s| length_m / s);
        }
        // ⌈length / piece⌉ without the library call `f64::ceil` becomes on
        // the baseline x86-64 target (the quotient is positive and finite).
        let q = length_m / self.piece_m();
        let pieces = (q as usize + usize::from((q as usize as f64) < q)).max(1);
        let piece_m = length_m / pieces as f64;
        let mut time_s = 0.0;
        for k in 0..pieces {
            let mid = a + d * ((k as f64 + 0.5) / pieces as f64);
            time_s += piece_m / ground_speed_mps(self.field.at(mid), e, self.speed_mps)?;
        }
        Some(time_s)
    }

    /// The longest piece a segment's time sums over, m: a map cell, or
    /// half the sample spacing of a coarser sampled field. Never shorter
    /// than a cell, so a segment costs at most one sample a cell it
    /// crosses.
    fn piece_m(&self) -> f64 {
        match self.field {
            CurrentField::Sampled { resolution_m, .. } => self.resolution_m.max(resolution_m / 2.0),
            _ => self.resolution_m,
        }
    }

    /// Time between two cell centres, s.
    pub fn cells_time_s(&self, a: Cell, b: Cell) -> Option<f64> {
        let r = self.resolution_m;
        self.segment_time_s(centre(a) * r, centre(b) * r)
    }

    /// Time along a waypoint path between cell centres, s; `None` when
    /// some segment is impassable.
    pub fn path_time_s(&self, path: &[Cell]) -> Option<f64> {
        path.windows(2).map(|w| self.cells_time_s(w[0], w[1])).sum()
    }

    /// The factor between the heuristic's distance and the least time it
    /// can take, as a fraction of the time at `speed_mps` in still water:
    /// `V / (V + max |c|)` (no ground speed exceeds `V + |c|`).
    pub fn heuristic_scale(&self) -> f64 {
        self.speed_mps / (self.speed_mps + self.field.max_speed_mps())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_speed_with_against_and_across() {
        let east = Vector2::new(1.0, 0.0);
        // With and against: V ± c.
        assert_eq!(
            ground_speed_mps(Vector2::new(0.5, 0.0), east, 1.5),
            Some(2.0)
        );
        assert_eq!(
            ground_speed_mps(Vector2::new(-0.5, 0.0), east, 1.5),
            Some(1.0)
        );
        // Straight across: the vehicle crabs, sqrt(V² − c²) = 0.8 for 1, 0.6.
        let s = ground_speed_mps(Vector2::new(0.0, 0.6), east, 1.0).unwrap();
        assert!((s - 0.8).abs() < 1e-12);
        // Stronger than the vehicle against it, or across it: impassable.
        assert_eq!(ground_speed_mps(Vector2::new(-1.2, 0.0), east, 1.0), None);
        assert_eq!(ground_speed_mps(Vector2::new(0.0, 1.1), east, 1.0), None);
        // Exactly as strong as the vehicle against it: no headway.
        assert_eq!(ground_speed_mps(Vector2::new(-1.0, 0.0), east, 1.0), None);
    }

    #[test]
    fn segment_time_in_a_sampled_field_sums_its_pieces() {
        // Two columns of 10 m: still water, then 0.5 m/s with the vehicle.
        let field = CurrentField::Sampled {
            width: 2,
            height: 1,
            resolution_m: 10.0,
            x: vec![0.0, 0.5],
            y: vec![0.0, 0.0],
        };
        let travel = Travel {
            field: &field,
            speed_mps: 1.0,
            resolution_m: 10.0,
        };
        // From the first centre 15 m on, in two pieces of 7.5 m: c = 0.1875
        // and 0.5 at their midpoints (bilinear between the centres, flat
        // beyond the last).
        let t = travel
            .segment_time_s(Point2::new(5.0, 5.0), Point2::new(20.0, 5.0))
            .unwrap();
        assert!((t - (7.5 / 1.1875 + 7.5 / 1.5)).abs() < 1e-12, "{t}");
        // Back against it, slower.
        let back = travel
            .segment_time_s(Point2::new(20.0, 5.0), Point2::new(5.0, 5.0))
            .unwrap();
        assert!((back - (7.5 / 0.5 + 7.5 / 0.8125)).abs() < 1e-12, "{back}");
    }

    #[test]
    fn pieces_of_half_a_coarse_fields_spacing_keep_the_time_within_three_thousandths() {
        // A field of 16 m samples (smooth eddies up to 0.6 m/s) on a map
        // of 1 m cells: 8 m pieces, against the integral on 1 cm pieces.
        // Sines advancing 0.7–0.9 rad a sample: the components change by
        // up to 40 % of their range from one sample to the next. The worst
        // of these segments is 0.17 % off.
        let (w, h) = (12usize, 12usize);
        let field = CurrentField::Sampled {
            width: w,
            height: h,
            resolution_m: 16.0,
            x: (0..w * h)
                .map(|i| 0.6 * ((i % w) as f64 * 0.9).sin())
                .collect(),
            y: (0..w * h)
                .map(|i| 0.6 * ((i / w) as f64 * 0.7).cos())
                .collect(),
        };
        let travel = Travel {
            field: &field,
            speed_mps: 1.5,
            resolution_m: 1.0,
        };
        let fine = |a: Point2<f64>, b: Point2<f64>| {
            let d = b - a;
            let (n, e) = (d.norm() * 100.0, d.normalize());
            (0..n as usize)
                .map(|k| {
                    let c = field.at(a + d * ((k as f64 + 0.5) / n.floor()));
                    d.norm() / n.floor() / ground_speed_mps(c, e, 1.5).unwrap()
                })
                .sum::<f64>()
        };
        for (a, b) in [
            ((5.0, 5.0), (180.0, 20.0)),
            ((100.0, 3.0), (7.0, 150.0)),
            ((40.5, 60.5), (60.5, 61.5)),
        ] {
            let (a, b) = (Point2::new(a.0, a.1), Point2::new(b.0, b.1));
            let (t, exact) = (travel.segment_time_s(a, b).unwrap(), fine(a, b));
            assert!(
                (t - exact).abs() < 3e-3 * exact,
                "{a} → {b}: {t} s, {exact} s"
            );
        }
    }

    #[test]
    fn energy_is_hotel_plus_cubic_drag() {
        let p = PowerModel {
            hotel_power_w: 100.0,
            drag_power_w_at_1mps: 50.0,
        };
        assert_eq!(p.power_w(2.0), 500.0);
        assert_eq!(p.energy_kj(1.0, 100.0), 15.0);
    }
}
