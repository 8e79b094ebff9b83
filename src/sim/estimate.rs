//! What the controller knows of a moving obstacle: a *contact*, estimated
//! from fixes by a constant-velocity Kalman filter.
//!
//! Fixes come from a simulated sensor ([`Sensing`]: seeded noise, an
//! update period, dropouts, with or without a velocity) or from a client's
//! track updates in a session. The filter's state is the contact's
//! position and velocity; between fixes it moves on at constant velocity,
//! its covariance growing by a white-noise acceleration
//! ([`EstimatorParams::accel_sigma_mps2`]). A fix whose normalised
//! innovation passes the gate is a manoeuvre (a turn, a stop, a burst of
//! speed): the prediction to it is made again with
//! [`EstimatorParams::manoeuvre_accel_sigma_mps2`], so the estimate
//! follows the turn within a fix or two instead of lagging behind it.
//!
//! The controller plans against the estimate, its safety distance widened
//! by [`EstimatorParams::sigmas`] times the position's standard deviation
//! along its worst axis.
//!
//! Long because the filter's tests (its settling, the honesty of its
//! covariance, a turn, a reported velocity, dropouts) sit beside it.

use nalgebra::{Matrix2, Matrix4, Point2, Vector2, Vector4};
use serde::{Deserialize, Serialize};

use super::rng::Rng;

/// A simulated sensor on one obstacle (or every obstacle of a run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sensing {
    /// Standard deviation of each coordinate of a position fix, m.
    pub position_sigma_m: f64,
    /// Standard deviation of each component of a velocity fix, m/s;
    /// `None`: fixes carry no velocity (a sonar), the filter estimates it.
    pub velocity_sigma_mps: Option<f64>,
    /// Time between two fixes, s.
    pub period_s: f64,
    /// Probability that a fix is lost, in `[0, 1)`.
    pub dropout: f64,
    /// Seed of the noise and the dropouts: the same seed gives the same
    /// fixes. Each obstacle draws from its own stream of it.
    pub seed: u64,
}

impl Default for Sensing {
    fn default() -> Self {
        Self {
            position_sigma_m: 0.3,
            velocity_sigma_mps: None,
            period_s: 1.0,
            dropout: 0.0,
            seed: 1,
        }
    }
}

/// The contact estimator's settings; every field has a documented default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EstimatorParams {
    /// Root of the spectral density of the white acceleration a contact
    /// is allowed between fixes, m/s² per √(1/s): how fast the velocity
    /// estimate may wander.
    pub accel_sigma_mps2: f64,
    /// The same while a manoeuvre is detected.
    pub manoeuvre_accel_sigma_mps2: f64,
    /// Gate on the fix's normalised innovation squared (χ² with 2 degrees
    /// of freedom for a position, 4 with a velocity: the value is for 2,
    /// scaled by the degrees of freedom); past it the fix is a manoeuvre.
    pub manoeuvre_gate: f64,
    /// Standard deviation of a reported position (a track update), m.
    pub position_sigma_m: f64,
    /// Standard deviation of a reported velocity, m/s.
    pub velocity_sigma_mps: f64,
    /// Standard deviation of a new contact's velocity before any fix
    /// gives it, m/s.
    pub initial_speed_sigma_mps: f64,
    /// A contact with no fix for this long is dropped from the picture, s.
    pub drop_after_s: f64,
    /// The safety distance is widened by this many standard deviations of
    /// the position estimate ...
    pub sigmas: f64,
    /// ... but by no more than this, m: a contact known from a single fix
    /// (its velocity unknown) would otherwise fill the water around it and
    /// leave the vehicle no command to take.
    pub max_widening_m: f64,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        Self {
            accel_sigma_mps2: 0.03,
            manoeuvre_accel_sigma_mps2: 1.0,
            // χ²(2) at 99.9 %: one false alarm in a thousand fixes.
            manoeuvre_gate: 13.8,
            position_sigma_m: 0.5,
            velocity_sigma_mps: 0.2,
            initial_speed_sigma_mps: 2.0,
            drop_after_s: 10.0,
            sigmas: 2.0,
            max_widening_m: 2.0,
        }
    }
}

impl EstimatorParams {
    /// How fast a contact whose velocity no fix has told yet may be
    /// moving: `sigmas` times the prior's speed deviation, m/s.
    pub fn unknown_speed_mps(&self) -> f64 {
        self.sigmas * self.initial_speed_sigma_mps
    }

    /// The safety distance's widening for an estimate, m.
    pub fn widening_m(&self, e: &Estimate) -> f64 {
        (self.sigmas * e.worst_sigma_m()).min(self.max_widening_m)
    }

    /// The first field out of its range, and its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        for (name, v, lo, hi) in [
            ("accel_sigma_mps2", self.accel_sigma_mps2, 0.0, 10.0),
            (
                "manoeuvre_accel_sigma_mps2",
                self.manoeuvre_accel_sigma_mps2,
                0.0,
                100.0,
            ),
            ("manoeuvre_gate", self.manoeuvre_gate, 0.1, 1.0e6),
            ("position_sigma_m", self.position_sigma_m, 1e-3, 1.0e3),
            ("velocity_sigma_mps", self.velocity_sigma_mps, 1e-3, 100.0),
            (
                "initial_speed_sigma_mps",
                self.initial_speed_sigma_mps,
                1e-3,
                100.0,
            ),
            ("drop_after_s", self.drop_after_s, 0.1, 3600.0),
            ("sigmas", self.sigmas, 0.0, 10.0),
            ("max_widening_m", self.max_widening_m, 0.0, 100.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err((name, v));
            }
        }
        Ok(())
    }
}

impl Sensing {
    /// The first field out of its range, and its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let v = self.velocity_sigma_mps.unwrap_or(0.0);
        for (name, x, lo, hi) in [
            ("position_sigma_m", self.position_sigma_m, 0.0, 1.0e3),
            ("velocity_sigma_mps", v, 0.0, 100.0),
            ("period_s", self.period_s, 0.01, 3600.0),
            ("dropout", self.dropout, 0.0, 0.99),
        ] {
            if !(x.is_finite() && (lo..=hi).contains(&x)) {
                return Err((name, x));
            }
        }
        Ok(())
    }
}

/// One fix of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    pub t_s: f64,
    pub position_m: Point2<f64>,
    pub position_sigma_m: f64,
    /// A measured velocity and its standard deviation.
    pub velocity: Option<(Vector2<f64>, f64)>,
}

/// A constant-velocity Kalman filter over `[x, y, vx, vy]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// The estimate after the last fix, at `t_s`.
    x: Vector4<f64>,
    p: Matrix4<f64>,
    t_s: f64,
    /// Fixes taken as manoeuvres so far.
    pub manoeuvres: u32,
    /// Fixes taken so far.
    pub fixes: u32,
    /// Whether a fix has told the velocity: one with a velocity, or a
    /// second position.
    velocity_known: bool,
}

/// The estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub position_m: Point2<f64>,
    pub velocity_mps: Vector2<f64>,
    /// The position's covariance, m².
    pub position_cov_m2: Matrix2<f64>,
}

impl Estimate {
    /// The position's standard deviation along its worst axis, m.
    pub fn worst_sigma_m(&self) -> f64 {
        self.ellipse().0
    }

    /// The position's 1σ ellipse: semi-major and semi-minor axes (m) and
    /// the major axis's angle from +x (rad).
    pub fn ellipse(&self) -> (f64, f64, f64) {
        let c = &self.position_cov_m2;
        let (a, b, d) = (c[(0, 0)], c[(0, 1)], c[(1, 1)]);
        let mean = 0.5 * (a + d);
        let spread = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        let (l1, l2) = (mean + spread, (mean - spread).max(0.0));
        let angle = 0.5 * (2.0 * b).atan2(a - d);
        (l1.max(0.0).sqrt(), l2.sqrt(), angle)
    }
}

/// The white-noise-acceleration transition and process noise over `dt`.
fn transition(dt: f64, accel_sigma: f64) -> (Matrix4<f64>, Matrix4<f64>) {
    let mut f = Matrix4::identity();
    f[(0, 2)] = dt;
    f[(1, 3)] = dt;
    let q = accel_sigma * accel_sigma;
    let (a, b, c) = (q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt);
    #[rustfmt::skip]
    let noise = Matrix4::new(
        a, 0.0, b, 0.0,
        0.0, a, 0.0, b,
        b, 0.0, c, 0.0,
        0.0, b, 0.0, c,
    );
    (f, noise)
}

impl Kalman {
    /// A filter started by its first fix; a fix without a velocity takes
    /// `prior_velocity` (still, for a new contact) with `prior_sigma_mps`.
    pub fn start(fix: &Fix, prior_velocity: Vector2<f64>, prior_sigma_mps: f64) -> Self {
        let (v, sv) = fix.velocity.unwrap_or((prior_velocity, prior_sigma_mps));
        let (sp2, sv2) = (fix.position_sigma_m.powi(2), sv * sv);
        Self {
            x: Vector4::new(fix.position_m.x, fix.position_m.y, v.x, v.y),
            p: Matrix4::from_diagonal(&Vector4::new(sp2, sp2, sv2, sv2)),
            t_s: fix.t_s,
            manoeuvres: 0,
            fixes: 1,
            velocity_known: fix.velocity.is_some(),
        }
    }

    /// Whether the velocity is known from the fixes, not only the prior.
    pub fn velocity_known(&self) -> bool {
        self.velocity_known
    }

    /// Time of the last fix, s.
    pub fn last_fix_s(&self) -> f64 {
        self.t_s
    }

    fn predicted(&self, t_s: f64, accel_sigma: f64) -> (Vector4<f64>, Matrix4<f64>) {
        let dt = (t_s - self.t_s).max(0.0);
        if dt == 0.0 {
            return (self.x, self.p);
        }
        let (f, q) = transition(dt, accel_sigma);
        (f * self.x, f * self.p * f.transpose() + q)
    }

    /// The estimate at `t_s` (at or after the last fix).
    pub fn estimate(&self, t_s: f64, params: &EstimatorParams) -> Estimate {
        let (x, p) = self.predicted(t_s, params.accel_sigma_mps2);
        Estimate {
            position_m: Point2::new(x[0], x[1]),
            velocity_mps: Vector2::new(x[2], x[3]),
            position_cov_m2: p.fixed_view::<2, 2>(0, 0).into_owned(),
        }
    }

    /// Takes a fix (at or after the last one); `true` when it was taken as
    /// a manoeuvre.
    pub fn update(&mut self, fix: &Fix, params: &EstimatorParams) -> bool {
        let gated = |x: &Vector4<f64>, p: &Matrix4<f64>| -> (f64, Vector4<f64>, Matrix4<f64>) {
            match fix.velocity {
                None => {
                    let z = Vector2::new(fix.position_m.x, fix.position_m.y);
                    let h = nalgebra::Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
                    let r = Matrix2::identity() * fix.position_sigma_m.powi(2);
                    let y = z - h * x;
                    let s = h * p * h.transpose() + r;
                    let s_inv = s.try_inverse().unwrap_or_else(Matrix2::zeros);
                    let nis = (y.transpose() * s_inv * y)[(0, 0)];
                    let k = p * h.transpose() * s_inv;
                    let i_kh = Matrix4::identity() - k * h;
                    // Joseph form: stays symmetric and positive.
                    let p_new = i_kh * p * i_kh.transpose() + k * r * k.transpose();
                    (nis, x + k * y, p_new)
                }
                Some((v, sv)) => {
                    let z = Vector4::new(fix.position_m.x, fix.position_m.y, v.x, v.y);
                    let (sp2, sv2) = (fix.position_sigma_m.powi(2), sv * sv);
                    let r = Matrix4::from_diagonal(&Vector4::new(sp2, sp2, sv2, sv2));
                    let y = z - x;
                    let s = p + r;
                    let s_inv = s.try_inverse().unwrap_or_else(Matrix4::zeros);
                    // Half the χ² of 4 degrees of freedom: the gate is for 2.
                    let nis = 0.5 * (y.transpose() * s_inv * y)[(0, 0)];
                    let k = p * s_inv;
                    let i_k = Matrix4::identity() - k;
                    let p_new = i_k * p * i_k.transpose() + k * r * k.transpose();
                    (nis, x + k * y, p_new)
                }
            }
        };
        let (x, p) = self.predicted(fix.t_s, params.accel_sigma_mps2);
        let (nis, mut x_new, mut p_new) = gated(&x, &p);
        let manoeuvre = nis > params.manoeuvre_gate;
        if manoeuvre {
            let (x, p) = self.predicted(fix.t_s, params.manoeuvre_accel_sigma_mps2);
            (_, x_new, p_new) = gated(&x, &p);
            self.manoeuvres += 1;
        }
        self.x = x_new;
        self.p = 0.5 * (p_new + p_new.transpose());
        self.t_s = fix.t_s;
        self.fixes += 1;
        self.velocity_known = true;
        manoeuvre
    }
}

/// A simulated sensor's state: its noise stream and its next fix.
#[derive(Debug, Clone)]
pub struct Sensor {
    pub sensing: Sensing,
    rng: Rng,
    /// Time of the next fix, s.
    pub next_s: f64,
}

impl Sensor {
    /// The sensor of obstacle number `member` of a run, first fixing at
    /// `first_s`.
    pub fn new(sensing: Sensing, member: u64, first_s: f64) -> Self {
        Self {
            sensing,
            rng: Rng::stream(sensing.seed, member.wrapping_add(1)),
            next_s: first_s,
        }
    }

    /// The fix due at `next_s` of a contact truly at `position` moving at
    /// `velocity` then (`None` when it is lost), and the time of the next.
    pub fn fix(&mut self, position: Point2<f64>, velocity: Vector2<f64>) -> Option<Fix> {
        let s = self.sensing;
        let t_s = self.next_s;
        self.next_s += s.period_s;
        // Every draw is made whether or not the fix is lost, so a stream's
        // noise does not depend on the dropouts.
        let lost = self.rng.unit() < s.dropout;
        let noise = Vector2::new(self.rng.gaussian(), self.rng.gaussian());
        let vnoise = Vector2::new(self.rng.gaussian(), self.rng.gaussian());
        if lost {
            return None;
        }
        Some(Fix {
            t_s,
            position_m: position + noise * s.position_sigma_m,
            // A noiseless sensor is still reported with a small σ: the
            // filter's covariance stays invertible.
            position_sigma_m: s.position_sigma_m.max(1e-3),
            velocity: s
                .velocity_sigma_mps
                .map(|sv| (velocity + vnoise * sv, sv.max(1e-3))),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A contact at 1 m/s north-east, fixed at 1 Hz with 0.3 m of noise and
    /// no velocity: the velocity error after each of the first 20 fixes,
    /// over 200 seeds.
    fn velocity_errors(params: &EstimatorParams) -> Vec<Vec<f64>> {
        let v = Vector2::new(0.6, 0.8);
        (0..200)
            .map(|seed| {
                let sensing = Sensing {
                    seed,
                    ..Sensing::default()
                };
                let mut sensor = Sensor::new(sensing, 0, 0.0);
                let truth = |t: f64| Point2::new(5.0, -3.0) + v * t;
                let first = sensor.fix(truth(0.0), v).unwrap();
                let mut k = Kalman::start(&first, Vector2::zeros(), params.initial_speed_sigma_mps);
                (1..20)
                    .map(|_| {
                        let t = sensor.next_s;
                        k.update(&sensor.fix(truth(t), v).unwrap(), params);
                        (k.estimate(t, params).velocity_mps - v).norm()
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn a_sonar_contacts_velocity_settles_within_ten_percent_after_ten_fixes() {
        let errors = velocity_errors(&EstimatorParams::default());
        // After the 10th fix (index 8: the first starts the filter), in 95 % of seeds.
        let mut tenth: Vec<f64> = errors.iter().map(|e| e[8]).collect();
        tenth.sort_by(f64::total_cmp);
        let p95 = tenth[189];
        assert!(
            p95 < 0.1,
            "95th percentile of the velocity error: {p95:.3} m/s"
        );
        // And it keeps improving.
        let mut last: Vec<f64> = errors.iter().map(|e| e[18]).collect();
        last.sort_by(f64::total_cmp);
        assert!(last[189] < p95, "{} vs {p95}", last[189]);
    }

    #[test]
    fn the_covariance_is_honest() {
        // On contacts that move as the filter's model says (a white-noise
        // acceleration of its density), the normalised estimation error
        // squared of the position, averaged over seeds, is near its 2
        // degrees of freedom: neither over- nor under-confident.
        let params = EstimatorParams {
            // No manoeuvre gate: this is the model's own motion.
            manoeuvre_gate: 1.0e6,
            ..EstimatorParams::default()
        };
        let q = params.accel_sigma_mps2.powi(2);
        let mut sum = 0.0;
        let mut n = 0;
        for seed in 0..400 {
            let mut sensor = Sensor::new(
                Sensing {
                    seed,
                    ..Sensing::default()
                },
                3,
                0.0,
            );
            let mut motion = Rng::stream(seed, 99);
            let (mut p, mut v) = (Point2::new(0.0, 0.0), Vector2::new(-1.0, 0.5));
            let mut k = Kalman::start(&sensor.fix(p, v).unwrap(), v, 0.5);
            for _ in 0..30 {
                // One second of the model: the exact discrete noise, per
                // axis (Cholesky of q·[[1/3, 1/2], [1/2, 1]]).
                let (a, b) = (motion.gaussian(), motion.gaussian());
                let (c, d) = (motion.gaussian(), motion.gaussian());
                let (l11, l21, l22) = (
                    (q / 3.0).sqrt(),
                    (q / 2.0) / (q / 3.0).sqrt(),
                    (q / 4.0).sqrt(),
                );
                p += v + Vector2::new(l11 * a, l11 * c);
                v += Vector2::new(l21 * a + l22 * b, l21 * c + l22 * d);
                k.update(&sensor.fix(p, v).unwrap(), &params);
            }
            let e = k.estimate(k.last_fix_s(), &params);
            let err = e.position_m - p;
            let inv = e.position_cov_m2.try_inverse().unwrap();
            sum += (err.transpose() * inv * err)[(0, 0)];
            n += 1;
        }
        let nees = sum / f64::from(n);
        // 400 draws of a χ²(2): the mean's standard error is 0.1.
        assert!(
            (1.7..2.3).contains(&nees),
            "mean NEES {nees:.2}, expected about 2"
        );
    }

    #[test]
    fn a_turn_is_followed_within_a_few_fixes() {
        // East at 2 m/s for 10 s, then south at 2 m/s: exact fixes at 1 Hz.
        let params = EstimatorParams::default();
        let truth = |t: f64| {
            if t <= 10.0 {
                (Point2::new(2.0 * t, 0.0), Vector2::new(2.0, 0.0))
            } else {
                (Point2::new(20.0, 2.0 * (t - 10.0)), Vector2::new(0.0, 2.0))
            }
        };
        let fix = |t: f64| Fix {
            t_s: t,
            position_m: truth(t).0,
            position_sigma_m: 0.3,
            velocity: None,
        };
        let mut k = Kalman::start(&fix(0.0), Vector2::zeros(), 2.0);
        for t in 1..=10 {
            k.update(&fix(f64::from(t)), &params);
        }
        assert_eq!(k.manoeuvres, 0, "no turn yet");
        for t in 11..=13 {
            k.update(&fix(f64::from(t)), &params);
        }
        assert!(k.manoeuvres >= 1, "the turn is detected");
        let e = k.estimate(13.0, &params);
        assert!(
            (e.velocity_mps - Vector2::new(0.0, 2.0)).norm() < 0.5,
            "{:?}",
            e.velocity_mps
        );
    }

    #[test]
    fn the_velocity_is_known_from_a_second_position_or_a_first_velocity() {
        let params = EstimatorParams::default();
        let sonar = Fix {
            t_s: 0.0,
            position_m: Point2::new(0.0, 0.0),
            position_sigma_m: 0.3,
            velocity: None,
        };
        let mut k = Kalman::start(&sonar, Vector2::zeros(), params.initial_speed_sigma_mps);
        assert!(!k.velocity_known());
        k.update(
            &Fix {
                t_s: 1.0,
                position_m: Point2::new(1.0, 0.0),
                ..sonar
            },
            &params,
        );
        assert!(k.velocity_known());
        let ais = Fix {
            velocity: Some((Vector2::new(1.0, 0.0), 0.2)),
            ..sonar
        };
        assert!(Kalman::start(&ais, Vector2::zeros(), 2.0).velocity_known());
        // Until then it may be going at the prior's 2σ: 2 × 2 m/s.
        assert_eq!(params.unknown_speed_mps(), 4.0);
    }

    #[test]
    fn a_reported_velocity_is_taken_at_once() {
        let params = EstimatorParams::default();
        let first = Fix {
            t_s: 0.0,
            position_m: Point2::new(0.0, 0.0),
            position_sigma_m: 0.5,
            velocity: Some((Vector2::new(-1.0, 0.0), 0.2)),
        };
        let mut k = Kalman::start(&first, Vector2::zeros(), 2.0);
        assert_eq!(
            k.estimate(0.0, &params).velocity_mps,
            Vector2::new(-1.0, 0.0)
        );
        // Reported turning round: a manoeuvre, the new velocity taken nearly whole.
        let turned = Fix {
            t_s: 1.0,
            position_m: Point2::new(-1.0, 0.0),
            velocity: Some((Vector2::new(1.0, 0.0), 0.2)),
            ..first
        };
        assert!(k.update(&turned, &params));
        let v = k.estimate(1.0, &params).velocity_mps;
        assert!((v - Vector2::new(1.0, 0.0)).norm() < 0.15, "{v:?}");
    }

    #[test]
    fn dropouts_lose_fixes_at_their_rate_and_keep_the_noise() {
        let sensing = Sensing {
            dropout: 0.3,
            seed: 9,
            ..Sensing::default()
        };
        let mut lossy = Sensor::new(sensing, 2, 0.0);
        let mut clean = Sensor::new(
            Sensing {
                dropout: 0.0,
                ..sensing
            },
            2,
            0.0,
        );
        let n = 20_000;
        let mut lost = 0;
        for _ in 0..n {
            let (a, b) = (
                lossy.fix(Point2::origin(), Vector2::zeros()),
                clean.fix(Point2::origin(), Vector2::zeros()).unwrap(),
            );
            match a {
                None => lost += 1,
                Some(a) => assert_eq!(a.position_m, b.position_m),
            }
        }
        let rate = f64::from(lost) / f64::from(n);
        assert!((rate - 0.3).abs() < 0.015, "{rate}");
        assert_eq!(lossy.next_s, f64::from(n));
    }

    #[test]
    fn the_ellipse_has_the_covariances_axes() {
        let e = Estimate {
            position_m: Point2::origin(),
            velocity_mps: Vector2::zeros(),
            position_cov_m2: Matrix2::new(4.0, 0.0, 0.0, 1.0),
        };
        let (major, minor, angle) = e.ellipse();
        assert!((major - 2.0).abs() < 1e-12 && (minor - 1.0).abs() < 1e-12 && angle.abs() < 1e-12);
        // Rotated by 90°.
        let e = Estimate {
            position_cov_m2: Matrix2::new(1.0, 0.0, 0.0, 4.0),
            ..e
        };
        let (major, _, angle) = e.ellipse();
        assert!((major - 2.0).abs() < 1e-12);
        assert!(
            (angle.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-12,
            "{angle}"
        );
    }
}
