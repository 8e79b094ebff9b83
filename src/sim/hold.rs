//! Holding the controller's command over several ticks while nothing is
//! near (offline runs of chart-scale transits): the vehicle model still
//! steps every `dt_s`, and every tick is still checked for collisions, the
//! goal, the time limit and stalls; only the controller is not asked again
//! until the hold ends. A hold is taken only when the controller's choice
//! cannot change within it: the vehicle steady on a straight stretch of
//! its path, the goal, blocked cells and every moving obstacle beyond what
//! the controller looks at (its reach, see
//! [`LocalController::reach_m`](super::control::LocalController::reach_m))
//! for the whole hold and the encounter horizon after it, the current the
//! same along the way, and no static event due.

use super::control::Mode;
use super::vehicle::Command;
use super::Simulation;

/// Yaw rates (commanded and actual) under this count as steady, rad/s.
const STEADY_YAW_RADPS: f64 = 1e-3;
/// A surge this close to its command counts as steady, m/s.
const STEADY_SURGE_MPS: f64 = 1e-3;
/// The vehicle is on its path within this distance, m (the controller's own
/// tolerance: it flies a tenth of a metre or so off a straight path).
const ON_PATH_M: f64 = 0.5;
/// The course over ground runs along the path within this angle, rad
/// (held for 10 s at 1 m/s, 0.01 rad drifts 0.1 m off the path).
const ALONG_PATH_RAD: f64 = 0.01;
/// Currents that differ by less than this are the same, m/s.
const SAME_CURRENT_MPS: f64 = 1e-3;

impl Simulation {
    /// Ticks the command just computed may be held for: 1 unless the run
    /// allows holds (`hold_s`) and nothing can change the controller's
    /// choice before the hold ends.
    pub(super) fn hold_ticks(&self, command: Command) -> u64 {
        let p = &self.params;
        let ticks = (p.hold_s / p.dt_s + 1e-9).floor() as u64;
        if ticks <= 1
            || self.recovering
            || self.mode != Mode::Tracking
            || !self.active_encounters.is_empty()
        {
            return 1;
        }
        let hold_s = ticks as f64 * p.dt_s;
        let (v, s) = (&self.vehicle, &self.state);
        let steady = command.yaw_rate_radps.abs() < STEADY_YAW_RADPS
            && s.yaw_rate_radps.abs() < STEADY_YAW_RADPS
            && (s.surge_mps - command.surge_mps).abs() < STEADY_SURGE_MPS;
        let pos = s.position();
        let over_ground = nalgebra::Vector2::new(s.heading_rad.cos(), s.heading_rad.sin())
            * s.surge_mps
            + self.current.at(pos);
        let along = super::vehicle::wrap_angle(
            over_ground.y.atan2(over_ground.x) - self.tracker.heading_rad(),
        );
        if !steady || along.abs() > ALONG_PATH_RAD || self.tracker.distance_to(pos) > ON_PATH_M {
            return 1;
        }
        let drift_mps = self.current.max_speed_mps();
        let travel_m = (v.max_surge_mps + drift_mps) * hold_s;
        let clear_m = travel_m + self.controller.reach_m(v);
        if !clear_m.is_finite()
            || self.tracker.straight_ahead_m() < clear_m
            || (self.goal - pos).norm() < clear_m + p.goal_tolerance_m
            || self.field.clearance_at_least_m(pos, clear_m) < clear_m
            || self.t_s + hold_s > p.max_time_s - 1e-9
            || self
                .pending_static
                .first()
                .is_some_and(|e| e.at_s <= self.t_s + hold_s + 1e-9)
        {
            return 1;
        }
        // No obstacle, present or still to come, can close to within reach
        // during the hold and the encounter horizon after it.
        let window_s = hold_s + p.encounter_horizon_s;
        let near = self.obstacles.iter().any(|o| {
            let at = o.position_at(self.t_s.max(o.appear_at_s));
            let gap_m = (at - pos).norm() - o.radius_m - v.radius_m;
            gap_m < (v.max_surge_mps + drift_mps + o.speed_mps()) * window_s + clear_m
        });
        if near {
            return 1;
        }
        let here = self.current.at(pos);
        let same = [0.5, 1.0].iter().all(|f| {
            let q = self.tracker.lookahead(travel_m * f);
            (self.current.at(q) - here).norm() < SAME_CURRENT_MPS
        });
        if same {
            ticks
        } else {
            1
        }
    }
}
