//! The Dynamic Window Approach (Fox, Burgard, Thrun 1997) as the local
//! controller: each tick it samples (surge, yaw rate) commands inside the
//! window reachable from the current velocities, rolls each out with the
//! vehicle model over the horizon (then brakes along the same arc, so only
//! commands after which the vehicle can still stop survive), drops those
//! that hit a blocked cell or a moving obstacle at the matching time, and
//! commands the best by a weighted sum of normalised terms: heading to a
//! look-ahead point on the global path, clearance, speed, distance to the path.
//!
//! Long because the roll-out, its braking check and its scoring are one
//! algorithm over the tick's shared buffers (the yaw-rate profiles, the
//! moving obstacles' tracks); its parameters and cost model are in
//! `params`, the controller seam in [`super::control`].

use nalgebra::Point2;

mod params;
#[cfg(test)]
mod tests;

pub use params::{tick_cost, DwaParams};

use super::control::{ControlContext, ControlOutput, LocalController};
use super::vehicle::{self, wrap_angle, Command, VehicleParams, VehicleState};

/// The DWA controller.
#[derive(Debug, Clone)]
pub struct Dwa {
    pub params: DwaParams,
    /// The last command chosen: when none is admissible the vehicle brakes
    /// along its arc, the one the admissibility check showed stops clear.
    last: Command,
    /// This tick's moving obstacles.
    movers: Vec<Mover>,
    /// Their centres at each roll-out step, step by step.
    tracks: Vec<Point2<f64>>,
}

/// One step of a yaw-rate profile: the yaw rate and heading after it.
#[derive(Debug, Clone, Copy)]
struct Turn {
    yaw_rate_radps: f64,
    heading_rad: f64,
    cos: f64,
    sin: f64,
}

/// A moving obstacle as the roll-outs see it.
#[derive(Debug, Clone)]
struct Mover {
    /// Centre at the tick's time (extrapolated back if it appears later).
    at: Point2<f64>,
    velocity: nalgebra::Vector2<f64>,
    speed_mps: f64,
    /// The vehicle's radius plus the obstacle's, m.
    reach_m: f64,
    appear_at_s: f64,
    /// Stood on for: counts only on contact, not in the score.
    keep_course: bool,
    /// Passed by a COLREG manoeuvre: not waited for after a stop.
    passing: bool,
    /// Its reach grows so fast over the horizon: a contact whose
    /// velocity is not known yet may be going any way, m/s.
    growth_mps: f64,
}

impl Mover {
    /// The reach `after_s` from the tick (growing until the horizon).
    #[inline]
    fn reach_after_m(&self, after_s: f64, horizon_s: f64) -> f64 {
        if self.growth_mps == 0.0 {
            self.reach_m
        } else {
            self.reach_m + self.growth_mps * after_s.clamp(0.0, horizon_s)
        }
    }
}

struct Rollout {
    end: VehicleState,
    end_t_s: f64,
    static_gap_m: f64,
    dynamic_gap_m: f64,
    /// When the roll-out first touches a moving obstacle, s from now.
    contact_s: Option<f64>,
}

/// Longest braking manoeuvre the admissibility check follows, in seconds.
pub const MAX_BRAKE_S: f64 = 120.0;

impl Dwa {
    pub fn new(params: DwaParams) -> Self {
        Self {
            params,
            last: Command::default(),
            movers: Vec::new(),
            tracks: Vec::new(),
        }
    }

    /// Rolls a command out over the horizon; `None` when it hits something.
    fn rollout(&self, ctx: &ControlContext<'_>, cmd: Command) -> Option<Rollout> {
        let (mut surge, mut turns) = (Vec::new(), Vec::new());
        self.surge_profile(ctx, cmd.surge_mps, &mut surge);
        self.turn_profile(ctx, cmd.yaw_rate_radps, &mut turns);
        self.rollout_profiled(ctx, &surge, &turns)
    }

    /// Appends the surge after each roll-out step under a surge command.
    fn surge_profile(&self, ctx: &ControlContext<'_>, cmd_mps: f64, out: &mut Vec<f64>) {
        let dt = self.params.rollout_dt_s;
        let mut u = ctx.state.surge_mps;
        for _ in 0..self.params.rollout_steps() {
            u = vehicle::surge_step(ctx.vehicle, u, cmd_mps, dt);
            out.push(u);
        }
    }

    /// Appends the yaw rate and heading after each roll-out step under a
    /// yaw-rate command.
    fn turn_profile(&self, ctx: &ControlContext<'_>, cmd_radps: f64, out: &mut Vec<Turn>) {
        let dt = self.params.rollout_dt_s;
        let (mut r, mut h) = (ctx.state.yaw_rate_radps, ctx.state.heading_rad);
        for _ in 0..self.params.rollout_steps() {
            r = vehicle::yaw_rate_step(ctx.vehicle, r, cmd_radps, dt);
            h = vehicle::wrap_angle(h + r * dt);
            out.push(Turn {
                yaw_rate_radps: r,
                heading_rad: h,
                cos: h.cos(),
                sin: h.sin(),
            });
        }
    }

    /// The roll-out of a command from its surge and yaw profiles: the
    /// vehicle model's two responses do not depend on each other, so each is
    /// integrated once per sampled value and the poses follow from them
    /// exactly as [`vehicle::step`] computes them.
    fn rollout_profiled(
        &self,
        ctx: &ControlContext<'_>,
        surge: &[f64],
        turns: &[Turn],
    ) -> Option<Rollout> {
        let dt = self.params.rollout_dt_s;
        let (mut x, mut y) = (ctx.state.x_m, ctx.state.y_m);
        let mut u_before = ctx.state.surge_mps;
        let mut static_gap = f64::INFINITY;
        let mut dynamic_gap = f64::INFINITY;
        let mut tau = ctx.t_s;
        let mut contact_s = None;
        let still = ctx.current.is_still();
        let mut c = nalgebra::Vector2::zeros();
        let every = ((CURRENT_SAMPLE_S / dt).round() as usize).max(1);
        for (k, (&u, t)) in surge.iter().zip(turns).enumerate() {
            // The water carries the vehicle: sampled where a step starts,
            // every half second of the roll-out (the vehicle moves under a
            // metre between two samples; a roll-out is the hot loop).
            if !still && k % every == 0 {
                c = ctx.current.at(Point2::new(x, y));
            }
            x += (u * t.cos + c.x) * dt;
            y += (u * t.sin + c.y) * dt;
            tau += dt;
            let (gap, dyn_gap) =
                self.gaps(ctx, Point2::new(x, y), u_before.max(u), tau, dt, Some(k))?;
            u_before = u;
            static_gap = static_gap.min(gap);
            dynamic_gap = dynamic_gap.min(dyn_gap);
            if dyn_gap <= 0.0 && contact_s.is_none() {
                contact_s = Some(tau - ctx.t_s);
            }
        }
        let last = turns.last().copied().unwrap_or(Turn {
            yaw_rate_radps: ctx.state.yaw_rate_radps,
            heading_rad: ctx.state.heading_rad,
            cos: 1.0,
            sin: 0.0,
        });
        Some(Rollout {
            end: VehicleState {
                x_m: x,
                y_m: y,
                heading_rad: last.heading_rad,
                surge_mps: surge.last().copied().unwrap_or(ctx.state.surge_mps),
                yaw_rate_radps: last.yaw_rate_radps,
            },
            end_t_s: tau,
            static_gap_m: static_gap,
            dynamic_gap_m: dynamic_gap,
            contact_s,
        })
    }

    /// Static and moving-obstacle gaps at `pos` and time `tau`, reached at
    /// speeds up to `u_mps` over the last `dt_s` (roll-out step `step`, if it
    /// is one); `None` on a static hit (a moving obstacle's gap is 0 or less
    /// on contact).
    ///
    /// The static check holds between the samples too: the clearance is
    /// 1-Lipschitz and every point of the arc since the last sample lies
    /// within half its length of one of its ends, so a sample that keeps the
    /// margin plus half the distance covered since the last one (both ends
    /// are checked) keeps the margin all along.
    #[inline]
    fn gaps(
        &self,
        ctx: &ControlContext<'_>,
        pos: Point2<f64>,
        u_mps: f64,
        tau: f64,
        dt_s: f64,
        step: Option<usize>,
    ) -> Option<(f64, f64)> {
        let p = &self.params;
        let v = ctx.vehicle;
        let half_step_m = 0.5 * dt_s * u_mps;
        // Clearances above this change nothing: admissible, full score.
        let enough_m = v.radius_m + p.static_margin_m + half_step_m + p.static_clearance_cap_m;
        let gap = ctx.field.clearance_at_least_m(pos, enough_m) - v.radius_m;
        if gap < p.static_margin_m + half_step_m {
            return None;
        }
        // Likewise for moving obstacles, with the relative speed: the gap
        // over the whole step is at least this.
        // Gaps above `enough` score full: no square root for those.
        let enough = p.safety_distance_m + p.dynamic_clearance_cap_m;
        let u = u_mps;
        let mut dyn_gap = f64::INFINITY;
        if self.movers.is_empty() {
            return Some((gap, dyn_gap));
        }
        let n = self.movers.len();
        let track = step.map(|k| &self.tracks[k * n..(k + 1) * n]);
        let half_dt = 0.5 * dt_s;
        for (j, m) in self.movers.iter().enumerate() {
            if tau < m.appear_at_s {
                continue;
            }
            let at = match track {
                Some(t) => t[j],
                None => m.at + m.velocity * (tau - ctx.t_s),
            };
            let reach = m.reach_after_m(tau - ctx.t_s, p.horizon_s)
                + half_dt * (u + m.speed_mps + m.growth_mps);
            let (dx, dy) = (pos.x - at.x, pos.y - at.y);
            let d2 = dx * dx + dy * dy;
            let far = reach + enough;
            let d = if d2 < far * far {
                d2.sqrt() - reach
            } else {
                enough
            };
            if m.keep_course && d > 0.0 {
                continue;
            }
            if d < dyn_gap {
                dyn_gap = d;
            }
        }
        Some((gap, dyn_gap))
    }

    /// Takes this tick's moving obstacles, as the controller knows them:
    /// an uncertain contact's reach is widened by its uncertainty.
    fn see(&mut self, ctx: &ControlContext<'_>) {
        self.movers.clear();
        self.movers.extend(ctx.contacts.iter().map(|c| Mover {
            at: c.position_m,
            velocity: c.velocity_mps,
            speed_mps: c.velocity_mps.norm(),
            reach_m: ctx.vehicle.radius_m + c.radius_m + c.uncertainty_m,
            appear_at_s: c.appear_at_s,
            keep_course: c.keep_course,
            passing: c.passing,
            growth_mps: c.speed_doubt_mps,
        }));
        // Where each is at each roll-out step (the same for every command).
        let p = &self.params;
        let steps = p.rollout_steps();
        self.tracks.clear();
        let mut tau = ctx.t_s;
        for _ in 0..steps {
            tau += p.rollout_dt_s;
            self.tracks.extend(
                self.movers
                    .iter()
                    .map(|m| m.at + m.velocity * (tau - ctx.t_s)),
            );
        }
    }

    /// Whether a command is admissible: its roll-out hits nothing and the
    /// vehicle can still stop clear after it.
    fn admits(&mut self, ctx: &ControlContext<'_>, cmd: Command) -> bool {
        self.see(ctx);
        self.rollout(ctx, cmd)
            .is_some_and(|r| r.contact_s.is_none() && self.stop(ctx, &r, cmd) == Some(None))
    }

    /// Brakes along the arc of `cmd` after a roll-out, then waits at rest
    /// for `stop_dwell_s`: `None` when braking hits a blocked cell, else
    /// when the vehicle first touches a moving obstacle (s from now), if it
    /// does. A command is admissible when its roll-out and its stop touch
    /// nothing (the DWA's "admissible velocities"; the dwell makes a stop in
    /// front of an oncoming obstacle no safe stop, unless a COLREG
    /// manoeuvre is flown to pass it: see [`super::control::Contact::passing`]).
    fn stop(&self, ctx: &ControlContext<'_>, r: &Rollout, cmd: Command) -> Option<Option<f64>> {
        let p = &self.params;
        let v = ctx.vehicle;
        let brake = Command {
            surge_mps: 0.0,
            yaw_rate_radps: cmd.yaw_rate_radps,
        };
        // Braking from full speed takes about max_surge / max_accel plus the lag.
        let dt = p.rollout_dt_s;
        // Bounded: a vehicle that needs longer than MAX_BRAKE_S to stop (a
        // huge lag or a tiny deceleration) is checked over that long, so
        // that no parameter can make one tick arbitrarily expensive.
        let steps = ((v.max_surge_mps / v.max_surge_accel_mps2 + 2.0 * v.surge_time_constant_s)
            .min(MAX_BRAKE_S)
            / dt)
            .ceil() as usize;
        let (mut s, mut tau) = (r.end, r.end_t_s);
        let mut contact = None;
        for _ in 0..steps {
            if s.surge_mps <= 1e-3 {
                break;
            }
            let before = s;
            // Stopping in a current the vehicle can stem means holding
            // station against it; one faster than the vehicle carries it.
            let c = ctx.current.at(s.position());
            let drift = if c.norm() < v.max_surge_mps {
                nalgebra::Vector2::zeros()
            } else {
                c
            };
            s = vehicle::step_in(v, &s, brake, dt, drift);
            tau += dt;
            let u = before.surge_mps.max(s.surge_mps);
            let (_, dyn_gap) = self.gaps(ctx, s.position(), u, tau, dt, None)?;
            if dyn_gap <= 0.0 && contact.is_none() {
                contact = Some(tau - ctx.t_s);
            }
        }
        if contact.is_none() && !self.movers.is_empty() {
            let at = s.position();
            let dwell_steps = (p.stop_dwell_s / dt).ceil() as usize;
            contact = (1..=dwell_steps)
                .map(|k| tau + k as f64 * dt)
                .find(|&t| {
                    self.movers
                        .iter()
                        .filter(|m| t >= m.appear_at_s && !m.passing)
                        .any(|m| {
                            let reach = m.reach_after_m(t - ctx.t_s, p.horizon_s)
                                + 0.5 * dt * (m.speed_mps + m.growth_mps);
                            (at - (m.at + m.velocity * (t - ctx.t_s))).norm_squared()
                                <= reach * reach
                        })
                })
                .map(|t| t - ctx.t_s);
        }
        Some(contact)
    }
}

/// In a current, the command that holds the vehicle where it is: bow
/// into the water's motion, surge stemming the part of it along the bow.
/// `None` in still water, where braking is what holds it.
pub fn hold_station(ctx: &ControlContext<'_>) -> Option<Command> {
    if ctx.current.is_still() {
        return None;
    }
    let upstream = -ctx.current.at(ctx.state.position());
    if upstream.norm() < 1e-6 {
        return None;
    }
    let v = ctx.vehicle;
    let h = ctx.state.heading_rad;
    let error = wrap_angle(upstream.y.atan2(upstream.x) - h);
    Some(Command {
        surge_mps: (upstream.x * h.cos() + upstream.y * h.sin()).clamp(0.0, v.max_surge_mps),
        yaw_rate_radps: (2.0 * error).clamp(-v.max_yaw_rate_radps, v.max_yaw_rate_radps),
    })
}

impl LocalController for Dwa {
    fn admissible(&mut self, ctx: &ControlContext<'_>, command: Command) -> bool {
        self.admits(ctx, command)
    }

    fn static_margin_m(&self) -> f64 {
        self.params.static_margin_m
    }

    fn safety_distance_m(&self) -> f64 {
        self.params.safety_distance_m
    }

    fn tick_cost(&self, obstacles: usize) -> u64 {
        tick_cost(&self.params, obstacles)
    }

    fn reach_m(&self, v: &VehicleParams) -> f64 {
        // The roll-outs' reach over the window and the horizon, the
        // look-ahead beyond it, and the clearance it scores beyond the hull.
        let p = &self.params;
        v.max_surge_mps * (p.window_s + p.horizon_s)
            + p.lookahead_m
            + v.radius_m
            + p.static_margin_m
            + p.static_clearance_cap_m.max(p.path_distance_cap_m)
    }

    fn compute(&mut self, ctx: &ControlContext<'_>) -> ControlOutput {
        self.see(ctx);
        let p = self.params;
        let v = ctx.vehicle;
        let s = ctx.state;
        let lookahead = ctx.path.lookahead(p.lookahead_m);
        let goal_distance = (ctx.goal - s.position()).norm();
        // Slow down for the goal (the speed from which the vehicle stops
        // there) and for the corners ahead (the speed whose turning circle
        // at the largest yaw rate cuts a corner by at most corner_cut_m),
        // braking at half the deceleration.
        let brake = |d: f64| v.max_surge_accel_mps2 * d;
        let braking_m = v.max_surge_mps * v.max_surge_mps / v.max_surge_accel_mps2;
        let target_speed = ctx
            .path
            .corners_ahead(braking_m)
            .map(|(d, turn)| {
                let half = 0.5 * turn.min(std::f64::consts::FRAC_PI_2 * 1.999);
                let radius_m = p.corner_cut_m / (1.0 / half.cos() - 1.0).max(1e-9);
                let corner_speed = radius_m * v.max_yaw_rate_radps;
                (corner_speed * corner_speed + brake(d)).sqrt()
            })
            .fold(v.max_surge_mps.min(brake(goal_distance).sqrt()), f64::min);
        let cruise_mps = target_speed;
        // A manoeuvre's speed is a ceiling on the route's.
        let manoeuvre = ctx.manoeuvre;
        let target_speed = manoeuvre
            .and_then(|m| m.speed_mps)
            .map_or(target_speed, |cap| target_speed.min(cap));
        // Slowing for a corner or the goal, the target is a speed over
        // ground along the track: through the water, that is more against
        // a head current and less with a following one. Cruising, it is
        // the full speed through the water.
        let target_speed = if ctx.current.is_still() || target_speed >= v.max_surge_mps {
            target_speed
        } else {
            let along = lookahead - s.position();
            let along = if along.norm() > 1e-9 {
                along / along.norm()
            } else {
                nalgebra::Vector2::new(s.heading_rad.cos(), s.heading_rad.sin())
            };
            (target_speed - ctx.current.at(s.position()).dot(&along)).clamp(0.0, v.max_surge_mps)
        };

        let (u_lo, u_hi) = (
            (s.surge_mps - v.max_surge_accel_mps2 * p.window_s).max(0.0),
            (s.surge_mps + v.max_surge_accel_mps2 * p.window_s).min(v.max_surge_mps),
        );
        let (r_lo, r_hi) = (
            (s.yaw_rate_radps - v.max_yaw_accel_radps2 * p.window_s).max(-v.max_yaw_rate_radps),
            (s.yaw_rate_radps + v.max_yaw_accel_radps2 * p.window_s).min(v.max_yaw_rate_radps),
        );
        // Clearance scores against what the global path itself keeps over
        // the stretch the roll-outs can reach: where the plan passes a
        // corner with a small gap, keeping that gap scores full, so that
        // the clearance term cannot make standing still better than
        // following the plan through a narrow place.
        let reach_m = v.max_surge_mps * p.horizon_s + p.lookahead_m;
        let path_gap_m = ctx.path.clearance_ahead_m(reach_m) - v.radius_m;
        let clearance_cap_m = (path_gap_m - p.static_margin_m)
            .min(p.static_clearance_cap_m)
            .max(p.static_clearance_cap_m.min(1e-3));
        let lerp =
            |lo: f64, hi: f64, i: u32, n: u32| lo + (hi - lo) * f64::from(i) / f64::from(n - 1);

        let mut candidates: Vec<(f64, Command, Rollout)> =
            Vec::with_capacity((p.surge_samples * p.yaw_rate_samples) as usize);
        let mut admissible = 0;
        // Roll-outs that meet a moving obstacle: the way out when nothing is admissible.
        let mut escapes: Vec<(Command, Rollout)> = Vec::new();
        // Each sampled surge and yaw rate is integrated once.
        let steps = self.params.rollout_steps();
        let (mut surges, mut turns) = (Vec::new(), Vec::new());
        for i in 0..p.surge_samples {
            self.surge_profile(ctx, lerp(u_lo, u_hi, i, p.surge_samples), &mut surges);
        }
        let mut yaw_rates: Vec<f64> = (0..p.yaw_rate_samples)
            .map(|j| lerp(r_lo, r_hi, j, p.yaw_rate_samples))
            .collect();
        // In a current, the turn onto the crab heading that makes good the
        // look-ahead's bearing at full speed: the even samples straddle it,
        // and a vehicle holding a bow between them would slow down to make
        // its course good instead of turning onto it.
        // On a manoeuvre's course, the turn that ends on it over the
        // horizon instead: between two even samples the vehicle would hold
        // a few degrees off it. (Either is one sample more than the cost
        // model counts, as a current's crab sample always was.)
        let steer_rate = manoeuvre
            .and_then(|m| m.course_rad)
            .map(|c| wrap_angle(c - s.heading_rad) / p.horizon_s);
        if let Some(rate) = steer_rate.or_else(|| crab_yaw_rate(ctx, lookahead, p.horizon_s)) {
            yaw_rates.push(rate.clamp(r_lo, r_hi));
        }
        for &rate in &yaw_rates {
            self.turn_profile(ctx, rate, &mut turns);
        }
        for i in 0..p.surge_samples {
            for (j, &yaw_rate_radps) in yaw_rates.iter().enumerate() {
                let cmd = Command {
                    surge_mps: lerp(u_lo, u_hi, i, p.surge_samples),
                    yaw_rate_radps,
                };
                let i = i as usize;
                let Some(r) = self.rollout_profiled(
                    ctx,
                    &surges[i * steps..(i + 1) * steps],
                    &turns[j * steps..(j + 1) * steps],
                ) else {
                    continue;
                };
                if r.contact_s.is_some() {
                    escapes.push((cmd, r));
                    continue;
                }
                admissible += 1;
                let end = r.end.position();
                // Pure-pursuit target of the roll-out's end: the look-ahead
                // distance beyond its own projection on the path.
                let ahead = (r.end.surge_mps * p.lookahead_time_s)
                    .clamp(p.min_lookahead_m, p.lookahead_m.max(p.min_lookahead_m));
                let pursuit = ctx.path.pursuit(end, ahead, ctx.lateral_offset_m);
                let target = pursuit.target;
                let path_distance = (pursuit.lateral_m - ctx.lateral_offset_m).abs();
                // Progress along the path, saturating at its cap: it tells
                // creeping on from standing still, not fast from faster.
                let progress = ((pursuit.arc_length_m - ctx.path.progress_m()) / p.progress_cap_m)
                    .clamp(0.0, 1.0);
                let bearing = (target.y - end.y).atan2(target.x - end.x);
                // In a current the vehicle crabs: what must point at the
                // target is its course over ground, not its bow.
                let course = if ctx.current.is_still() {
                    r.end.heading_rad
                } else {
                    let over_ground = r.end.velocity() + ctx.current.at(end);
                    if over_ground.norm() > 1e-3 {
                        over_ground.y.atan2(over_ground.x)
                    } else {
                        r.end.heading_rad
                    }
                };
                // Flying a manoeuvre's course, the course is the target.
                let steer = manoeuvre.and_then(|m| m.course_rad);
                let heading = match steer {
                    Some(c) => 1.0 - wrap_angle(c - course).abs() / std::f64::consts::PI,
                    None if (target - end).norm() < 1e-9 => 1.0,
                    None => 1.0 - wrap_angle(bearing - course).abs() / std::f64::consts::PI,
                };
                // Clearance beyond what is required, saturating at its cap (a
                // wide berth is not better than enough); a moving obstacle
                // inside the safety distance costs down to -1.
                let static_term = ((r.static_gap_m - p.static_margin_m) / clearance_cap_m).min(1.0);
                let dynamic_term = ((r.dynamic_gap_m - p.safety_distance_m)
                    / p.dynamic_clearance_cap_m)
                    .clamp(-1.0, 1.0);
                let clearance = static_term.min(dynamic_term);
                let speed = 1.0 - (r.end.surge_mps - target_speed).abs() / v.max_surge_mps;
                let path = 1.0 - path_distance.min(p.path_distance_cap_m) / p.path_distance_cap_m;
                // Off the route on a manoeuvre's course, the route's terms
                // would only pull the vehicle back before it is clear.
                // Slowing for one, progress would only push it on.
                let route = if steer.is_some() { 0.0 } else { 1.0 };
                let onward = if manoeuvre.is_some() { 0.0 } else { 1.0 };
                let score = p.heading_weight * heading
                    + p.clearance_weight * clearance
                    + p.speed_weight * speed
                    + route * p.path_weight * path
                    + onward * p.progress_weight * progress;
                candidates.push((score, cmd, r));
            }
        }
        // Best first (a stable sort: ties keep sample order, so runs are
        // reproducible); the braking check runs only until one passes.
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
        let best = candidates
            .iter()
            .find(|(_, cmd, r)| self.stop(ctx, r, *cmd) == Some(None))
            .map(|(score, cmd, r)| (*score, *cmd, r.dynamic_gap_m));
        // Nothing admissible because a moving obstacle would reach the
        // vehicle whatever it does (stopping included): the command that
        // keeps clear of it longest, then with the largest gap, among those
        // that still stop clear of the blocked cells.
        let escape = || {
            let all = escapes
                .iter()
                .map(|(cmd, r)| (*cmd, r))
                .chain(candidates.iter().map(|(_, cmd, r)| (*cmd, r)));
            all.filter_map(|(cmd, r)| {
                let contact = match r.contact_s {
                    Some(c) => c,
                    None => self.stop(ctx, r, cmd)?.unwrap_or(f64::INFINITY),
                };
                Some((contact, r.dynamic_gap_m, cmd))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
            .map(|(_, gap, cmd)| (cmd, gap))
        };
        let out = match best {
            Some((_, command, gap)) => ControlOutput {
                command,
                admissible,
                chosen_dynamic_gap_m: gap,
                lookahead,
                cruise_mps,
            },
            None => match escape() {
                Some((command, gap)) => ControlOutput {
                    command,
                    admissible: 0,
                    chosen_dynamic_gap_m: gap,
                    lookahead,
                    cruise_mps,
                },
                None => ControlOutput {
                    command: hold_station(ctx).unwrap_or(Command {
                        surge_mps: 0.0,
                        yaw_rate_radps: if s.surge_mps > 1e-3 {
                            self.last.yaw_rate_radps
                        } else {
                            0.0
                        },
                    }),
                    admissible: 0,
                    chosen_dynamic_gap_m: f64::INFINITY,
                    lookahead,
                    cruise_mps,
                },
            },
        };
        self.last = out.command;
        out
    }
}

/// Roll-out time between two samples of the current, s (two steps at the
/// default 0.25 s step).
const CURRENT_SAMPLE_S: f64 = 0.5;

/// The yaw rate that turns the bow, over `horizon_s`, onto the heading
/// whose velocity through the water at full surge plus the current makes a
/// course over ground straight at `target`; `None` in still water or where
/// the current leaves no headway that way.
fn crab_yaw_rate(
    ctx: &ControlContext<'_>,
    target: nalgebra::Point2<f64>,
    horizon_s: f64,
) -> Option<f64> {
    if ctx.current.is_still() {
        return None;
    }
    let s = ctx.state;
    let to = target - s.position();
    if to.norm() < 1e-6 {
        return None;
    }
    let e = to / to.norm();
    let c = ctx.current.at(s.position());
    let v = ctx.vehicle.max_surge_mps;
    let ground = crate::plan::travel::ground_speed_mps(c, e, v)?;
    let water = e * ground - c;
    let heading = water.y.atan2(water.x);
    Some(wrap_angle(heading - s.heading_rad) / horizon_s)
}
