//! The DWA's parameters, their defaults and bounds, and its cost model.

use serde::{Deserialize, Serialize};

/// DWA parameters; every field has a documented default and can be overridden per run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DwaParams {
    /// Roll-out horizon, s.
    pub horizon_s: f64,
    /// Integration step of the roll-outs, s.
    pub rollout_dt_s: f64,
    /// The window holds the velocities reachable within this time, s.
    pub window_s: f64,
    /// Surge samples across the window (at least 2).
    pub surge_samples: u32,
    /// Yaw-rate samples across the window (at least 2).
    pub yaw_rate_samples: u32,
    /// Longest distance along the global path from a roll-out's end to its
    /// look-ahead point, m. The look-ahead shrinks with speed (see
    /// `lookahead_time_s`) so that slow manoeuvres in tight places aim close.
    pub lookahead_m: f64,
    /// Shortest look-ahead distance, m.
    pub min_lookahead_m: f64,
    /// Look-ahead distance per unit of speed, s (`clamp(u·t, min, max)`).
    pub lookahead_time_s: f64,
    /// Gap kept from moving obstacles (surface to surface); closer roll-outs are penalised, m.
    pub safety_distance_m: f64,
    /// Gap kept from blocked cells beyond the hull radius; closer roll-outs are dropped, m.
    pub static_margin_m: f64,
    /// Static gaps (beyond the margin) above this score full clearance, m.
    pub static_clearance_cap_m: f64,
    /// Moving-obstacle gaps beyond the safety distance above this score full clearance, m.
    pub dynamic_clearance_cap_m: f64,
    /// Distances to the path above this score zero on the path term, m.
    pub path_distance_cap_m: f64,
    pub heading_weight: f64,
    pub clearance_weight: f64,
    pub speed_weight: f64,
    pub path_weight: f64,
    /// Weight of the progress along the global path a roll-out makes.
    pub progress_weight: f64,
    /// Progress along the path above this scores full, m.
    pub progress_cap_m: f64,
    /// A stop is safe only if no moving obstacle reaches the stopped
    /// vehicle within this long after it, s.
    pub stop_dwell_s: f64,
    /// The speed target at each corner of the path is the speed whose
    /// turning circle at the largest yaw rate cuts the corner by this much, m.
    pub corner_cut_m: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        Self {
            horizon_s: 3.0,
            rollout_dt_s: 0.25,
            window_s: 1.0,
            surge_samples: 7,
            yaw_rate_samples: 15,
            lookahead_m: 2.0,
            min_lookahead_m: 0.5,
            lookahead_time_s: 2.0,
            safety_distance_m: 0.5,
            static_margin_m: 0.03,
            static_clearance_cap_m: 0.15,
            dynamic_clearance_cap_m: 0.3,
            path_distance_cap_m: 1.0,
            heading_weight: 1.0,
            clearance_weight: 0.8,
            speed_weight: 0.8,
            path_weight: 1.0,
            progress_weight: 0.5,
            progress_cap_m: 0.5,
            stop_dwell_s: 5.0,
            corner_cut_m: 0.3,
        }
    }
}

impl DwaParams {
    /// Steps of one roll-out over the horizon.
    pub fn rollout_steps(&self) -> usize {
        (self.horizon_s / self.rollout_dt_s).ceil() as usize
    }

    /// Names the first parameter out of its range.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let positive = [
            ("horizon_s", self.horizon_s, 60.0),
            ("rollout_dt_s", self.rollout_dt_s, 10.0),
            ("window_s", self.window_s, 60.0),
            ("lookahead_m", self.lookahead_m, 1.0e4),
            ("min_lookahead_m", self.min_lookahead_m, 1.0e4),
            ("lookahead_time_s", self.lookahead_time_s, 1.0e3),
            ("static_clearance_cap_m", self.static_clearance_cap_m, 1.0e4),
            (
                "dynamic_clearance_cap_m",
                self.dynamic_clearance_cap_m,
                1.0e4,
            ),
            ("path_distance_cap_m", self.path_distance_cap_m, 1.0e4),
            ("corner_cut_m", self.corner_cut_m, 1.0e4),
            ("progress_cap_m", self.progress_cap_m, 1.0e4),
        ];
        if let Some((name, v, _)) = positive
            .into_iter()
            .find(|&(_, v, hi)| !(v.is_finite() && v > 0.0 && v <= hi))
        {
            return Err((name, v));
        }
        if self.horizon_s / self.rollout_dt_s > 600.0 {
            return Err(("rollout_dt_s", self.rollout_dt_s));
        }
        let non_negative = [
            ("safety_distance_m", self.safety_distance_m),
            ("static_margin_m", self.static_margin_m),
            ("heading_weight", self.heading_weight),
            ("clearance_weight", self.clearance_weight),
            ("speed_weight", self.speed_weight),
            ("path_weight", self.path_weight),
            ("progress_weight", self.progress_weight),
        ];
        if let Some((name, v)) = non_negative
            .into_iter()
            .find(|&(_, v)| !(v.is_finite() && (0.0..=1.0e4).contains(&v)))
        {
            return Err((name, v));
        }
        if !(self.stop_dwell_s.is_finite() && (0.0..=60.0).contains(&self.stop_dwell_s)) {
            return Err(("stop_dwell_s", self.stop_dwell_s));
        }
        for (name, n) in [
            ("surge_samples", self.surge_samples),
            ("yaw_rate_samples", self.yaw_rate_samples),
        ] {
            if !(2..=101).contains(&n) {
                return Err((name, f64::from(n)));
            }
        }
        Ok(())
    }
}

/// The cost model of one controller tick: roll-out steps evaluated, each
/// against the blocked cells and every moving obstacle, i.e. `surge_samples
/// × yaw_rate_samples × ⌈horizon_s / rollout_dt_s⌉ × (1 + obstacles)`
/// (about 4 ns each on one core of the reference machine). The default
/// controller costs 1260 × (1 + obstacles).
pub fn tick_cost(params: &DwaParams, obstacles: usize) -> u64 {
    let steps = params.rollout_steps() as u64;
    u64::from(params.surge_samples)
        * u64::from(params.yaw_rate_samples)
        * steps
        * (1 + obstacles as u64)
}
