//! The planar AUV: pose and body velocities, limits, and a first-order lag
//! between commanded and actual velocities (so tracking curves are real).
//!
//! Frame: the grid's world frame in metres, `x` along columns, `y` along
//! rows (row 0 first); `heading_rad` is measured from `+x` towards `+y`.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::plan::travel::PowerModel;

/// Vehicle limits and dynamics. Every field has a documented default and can
/// be overridden per run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Largest forward (surge) speed, m/s.
    pub max_surge_mps: f64,
    /// Largest yaw rate magnitude, rad/s.
    pub max_yaw_rate_radps: f64,
    /// Largest surge acceleration magnitude, m/s².
    pub max_surge_accel_mps2: f64,
    /// Largest yaw acceleration magnitude, rad/s².
    pub max_yaw_accel_radps2: f64,
    /// Radius of the hull's enclosing circle, m.
    pub radius_m: f64,
    /// Time constant of the surge response to a command, s.
    pub surge_time_constant_s: f64,
    /// Time constant of the yaw-rate response to a command, s.
    pub yaw_time_constant_s: f64,
    /// Hotel load (sensors, computers, payload), W.
    pub hotel_power_w: f64,
    /// Propulsion power at 1 m/s through the water, W; it scales as the
    /// cube of the speed through the water.
    pub drag_power_w_at_1mps: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            max_surge_mps: 1.0,
            max_yaw_rate_radps: 0.5,
            max_surge_accel_mps2: 0.2,
            max_yaw_accel_radps2: 0.5,
            radius_m: 0.4,
            surge_time_constant_s: 1.0,
            yaw_time_constant_s: 0.5,
            hotel_power_w: PowerModel::default().hotel_power_w,
            drag_power_w_at_1mps: PowerModel::default().drag_power_w_at_1mps,
        }
    }
}

impl VehicleParams {
    /// The power model of this vehicle.
    pub fn power(&self) -> PowerModel {
        PowerModel {
            hotel_power_w: self.hotel_power_w,
            drag_power_w_at_1mps: self.drag_power_w_at_1mps,
        }
    }

    /// Names the first parameter that is not a positive finite number up to
    /// 10⁴ (the powers may be 0).
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let powers = [
            ("hotel_power_w", self.hotel_power_w),
            ("drag_power_w_at_1mps", self.drag_power_w_at_1mps),
        ];
        if let Some(bad) = powers
            .into_iter()
            .find(|(_, v)| !(v.is_finite() && *v >= 0.0 && *v <= 1.0e4))
        {
            return Err(bad);
        }
        let fields = [
            ("max_surge_mps", self.max_surge_mps),
            ("max_yaw_rate_radps", self.max_yaw_rate_radps),
            ("max_surge_accel_mps2", self.max_surge_accel_mps2),
            ("max_yaw_accel_radps2", self.max_yaw_accel_radps2),
            ("radius_m", self.radius_m),
            ("surge_time_constant_s", self.surge_time_constant_s),
            ("yaw_time_constant_s", self.yaw_time_constant_s),
        ];
        match fields
            .into_iter()
            .find(|(_, v)| !(v.is_finite() && *v > 0.0 && *v <= 1.0e4))
        {
            Some(bad) => Err(bad),
            None => Ok(()),
        }
    }
}

/// Pose and body velocities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    pub surge_mps: f64,
    pub yaw_rate_radps: f64,
}

impl VehicleState {
    pub fn at_rest(position: Point2<f64>, heading_rad: f64) -> Self {
        Self {
            x_m: position.x,
            y_m: position.y,
            heading_rad,
            surge_mps: 0.0,
            yaw_rate_radps: 0.0,
        }
    }

    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x_m, self.y_m)
    }

    /// Velocity through the water, m/s (over ground in still water: add
    /// the current for the velocity over ground).
    pub fn velocity(&self) -> Vector2<f64> {
        Vector2::new(self.heading_rad.cos(), self.heading_rad.sin()) * self.surge_mps
    }
}

/// A velocity command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    pub surge_mps: f64,
    pub yaw_rate_radps: f64,
}

/// Wraps an angle to `(-π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Headings change by little per step: two comparisons are the common case.
    let mut r = if (-3.0 * PI..=3.0 * PI).contains(&a) {
        a
    } else {
        a % TAU
    };
    if r <= -PI {
        r += TAU;
    } else if r > PI {
        r -= TAU;
    }
    r
}

/// Advances the vehicle by `dt_s` under a command: commands are clamped to
/// the limits, each velocity approaches its command with a first-order lag
/// whose rate is clamped to the acceleration limit, then the pose integrates
/// the new velocities (semi-implicit Euler). Surge is never negative.
pub fn step(p: &VehicleParams, s: &VehicleState, cmd: Command, dt_s: f64) -> VehicleState {
    let surge = surge_step(p, s.surge_mps, cmd.surge_mps, dt_s);
    let yaw_rate = yaw_rate_step(p, s.yaw_rate_radps, cmd.yaw_rate_radps, dt_s);
    let heading = wrap_angle(s.heading_rad + yaw_rate * dt_s);
    VehicleState {
        x_m: s.x_m + surge * heading.cos() * dt_s,
        y_m: s.y_m + surge * heading.sin() * dt_s,
        heading_rad: heading,
        surge_mps: surge,
        yaw_rate_radps: yaw_rate,
    }
}

/// [`step`] in a current: the pose also moves with the water, `current`
/// m/s over ground (sampled where the step starts); the velocities and
/// their limits stay relative to the water.
pub fn step_in(
    p: &VehicleParams,
    s: &VehicleState,
    cmd: Command,
    dt_s: f64,
    current: Vector2<f64>,
) -> VehicleState {
    let mut next = step(p, s, cmd, dt_s);
    next.x_m += current.x * dt_s;
    next.y_m += current.y * dt_s;
    next
}

/// The surge after `dt_s` under a surge command (the surge part of
/// [`step`], which does not depend on the yaw).
pub fn surge_step(p: &VehicleParams, surge_mps: f64, cmd_mps: f64, dt_s: f64) -> f64 {
    let u_cmd = cmd_mps.clamp(0.0, p.max_surge_mps);
    let du = ((u_cmd - surge_mps) / p.surge_time_constant_s)
        .clamp(-p.max_surge_accel_mps2, p.max_surge_accel_mps2);
    // The lag must not overshoot its command within one step.
    approach(surge_mps, u_cmd, du * dt_s).clamp(0.0, p.max_surge_mps)
}

/// The yaw rate after `dt_s` under a yaw-rate command (the yaw part of
/// [`step`], which does not depend on the surge).
pub fn yaw_rate_step(p: &VehicleParams, yaw_rate_radps: f64, cmd_radps: f64, dt_s: f64) -> f64 {
    let r_cmd = cmd_radps.clamp(-p.max_yaw_rate_radps, p.max_yaw_rate_radps);
    let dr = ((r_cmd - yaw_rate_radps) / p.yaw_time_constant_s)
        .clamp(-p.max_yaw_accel_radps2, p.max_yaw_accel_radps2);
    approach(yaw_rate_radps, r_cmd, dr * dt_s).clamp(-p.max_yaw_rate_radps, p.max_yaw_rate_radps)
}

fn approach(value: f64, target: f64, delta: f64) -> f64 {
    let next = value + delta;
    if (target - value) * (target - next) < 0.0 {
        target
    } else {
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerates_within_limits_and_lags() {
        let p = VehicleParams::default();
        let mut s = VehicleState::at_rest(Point2::new(0.0, 0.0), 0.0);
        let cmd = Command {
            surge_mps: 1.0,
            yaw_rate_radps: 0.0,
        };
        let mut prev = s.surge_mps;
        for _ in 0..100 {
            s = step(&p, &s, cmd, 0.1);
            assert!(s.surge_mps - prev <= p.max_surge_accel_mps2 * 0.1 + 1e-12);
            prev = s.surge_mps;
        }
        // 10 s: acceleration-limited for the first seconds, then the lag; close but below 1.
        assert!(s.surge_mps > 0.9 && s.surge_mps <= 1.0, "{}", s.surge_mps);
        assert!(s.y_m.abs() < 1e-12 && s.x_m > 5.0);
    }

    #[test]
    fn commands_are_clamped() {
        let p = VehicleParams::default();
        let flat_out = Command {
            surge_mps: 5.0,
            yaw_rate_radps: -3.0,
        };
        let mut s = VehicleState::at_rest(Point2::new(0.0, 0.0), 0.0);
        // The first second from rest, in closed form. Surge: the lag asks
        // for (1 − u)/1 s, more than the 0.2 m/s² allowed all along, so
        // u = 0.2. Yaw rate: the lag asks for (−0.5 − r)/0.5 s, capped at
        // 0.5 rad/s² until r = −0.25 (0.5 s), then the lag alone closes
        // the gap by a factor 1 − 0.1/0.5 a step: r = −0.5 + 0.25·0.8⁵.
        for _ in 0..10 {
            s = step(&p, &s, flat_out, 0.1);
        }
        assert!((s.surge_mps - 0.2).abs() < 1e-12, "{}", s.surge_mps);
        let yaw_radps = -0.5 + 0.25 * 0.8f64.powi(5);
        assert!(
            (s.yaw_rate_radps - yaw_radps).abs() < 1e-12,
            "{}",
            s.yaw_rate_radps
        );
        // Then the lags settle on the limits, not on the commands.
        for _ in 10..400 {
            s = step(&p, &s, flat_out, 0.1);
        }
        assert!(
            (s.surge_mps - p.max_surge_mps).abs() < 1e-12,
            "{}",
            s.surge_mps
        );
        assert!(
            (s.yaw_rate_radps + p.max_yaw_rate_radps).abs() < 1e-12,
            "{}",
            s.yaw_rate_radps
        );
        // Astern is stopping: one step slows by the deceleration limit,
        // and no number of them goes below zero.
        let astern = Command {
            surge_mps: -1.0,
            yaw_rate_radps: 0.0,
        };
        s = step(&p, &s, astern, 0.1);
        assert!((s.surge_mps - 0.98).abs() < 1e-12, "{}", s.surge_mps);
        for _ in 0..400 {
            s = step(&p, &s, astern, 0.1);
            assert!(s.surge_mps >= 0.0);
        }
        assert!(s.surge_mps < 1e-12, "{}", s.surge_mps);
    }

    #[test]
    fn wraps_angles() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!(
            (wrap_angle(-1.5 * std::f64::consts::PI) - 0.5 * std::f64::consts::PI).abs() < 1e-12
        );
        assert_eq!(wrap_angle(0.25), 0.25);
    }

    #[test]
    fn rejects_bad_parameters() {
        let p = VehicleParams {
            radius_m: -1.0,
            ..VehicleParams::default()
        };
        assert_eq!(p.validate(), Err(("radius_m", -1.0)));
        let p = VehicleParams {
            max_surge_mps: f64::NAN,
            ..VehicleParams::default()
        };
        assert_eq!(p.validate().unwrap_err().0, "max_surge_mps");
    }
}
