//! Planner options as clients give them, and their validation into the
//! core's [`PlanOptions`].

use serde::{Deserialize, Serialize};

use super::error::{check_range, ErrorKind, RequestError};
use super::grid::MAX_TOLERANCE_CELLS;
use crate::plan::travel::{Objective, PowerModel, DEFAULT_CRUISE_SPEED_MPS};
use crate::plan::{
    AStarOptions, Heuristic, ImprovedOptions, PlanOptions, PlannerKind, DEFAULT_MIN_OBSTACLE_RATE,
};

/// Largest accepted smoothing clearance, in cells (`clearance_m / resolution_m`);
/// it bounds the cost of each line-of-sight check.
pub const MAX_CLEARANCE_CELLS: f64 = 32.0;
/// Largest accepted `heuristic_weight`.
pub const MAX_HEURISTIC_WEIGHT: f64 = 1000.0;

/// Planner options; every field optional, `null` meaning the default.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsInput {
    #[serde(default)]
    pub heuristic: Option<Heuristic>,
    #[serde(default)]
    pub allow_corner_cutting: Option<bool>,
    #[serde(default)]
    pub smoothing: Option<bool>,
    #[serde(default)]
    pub heuristic_weight: Option<f64>,
    #[serde(default)]
    pub min_obstacle_rate: Option<f64>,
    #[serde(default)]
    pub clearance_m: Option<f64>,
    /// Also return the expanded cells of each planner.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub return_expanded: Option<bool>,
    /// Plan for a round hull of this radius, m (default 0: a point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_radius_m: Option<f64>,
    /// Clearance beyond the hull's radius, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_margin_m: Option<f64>,
    /// Soft clearance cost weight (default 0: off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_weight: Option<f64>,
    /// Distance over which the soft cost falls to zero, m (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance_decay_m: Option<f64>,
    /// A start or goal on a blocked cell moves to the nearest free cell
    /// centre within this distance, m (default 0: it is refused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endpoint_tolerance_m: Option<f64>,
    /// What the planners minimise (default `distance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<Objective>,
    /// Speed through the water for travel times, m/s (default 1; a
    /// simulation's is its vehicle's `max_surge_mps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cruise_speed_mps: Option<f64>,
    /// Hotel load for energies, W (a simulation's is its vehicle's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hotel_power_w: Option<f64>,
    /// Propulsion power at 1 m/s for energies, W (a simulation's is its
    /// vehicle's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_power_w_at_1mps: Option<f64>,
}

/// Fastest accepted cruise speed, m/s (an AUV cruises at 1–2.5 m/s).
pub const MAX_CRUISE_SPEED_MPS: f64 = 10.0;
/// Slowest `cruise_speed_mps`: 1 cm/s (slower, the times of a large map
/// stop meaning anything: a 1200 km crossing already takes four years).
pub const MIN_CRUISE_SPEED_MPS: f64 = 0.01;
/// Largest accepted power of the power model, W.
pub const MAX_POWER_W: f64 = 1.0e4;

/// Largest soft clearance cost weight.
pub const MAX_CLEARANCE_WEIGHT: f64 = 100.0;

impl OptionsInput {
    /// The validated `endpoint_tolerance_m`, at most
    /// [`MAX_TOLERANCE_CELLS`] cells.
    pub fn endpoint_tolerance_m(&self, resolution_m: f64) -> Result<f64, RequestError> {
        let max_m = MAX_TOLERANCE_CELLS * resolution_m;
        self.endpoint_tolerance_m
            .map(|t| check_range(t, "/options/endpoint_tolerance_m", 0.0, max_m, true))
            .transpose()
            .map(|t| t.unwrap_or(0.0))
    }

    /// Validated core options; `resolution_m` is needed to bound the clearance.
    pub fn to_options(&self, resolution_m: f64) -> Result<PlanOptions, RequestError> {
        let heuristic_weight = self
            .heuristic_weight
            .map(|w| {
                check_range(
                    w,
                    "/options/heuristic_weight",
                    0.0,
                    MAX_HEURISTIC_WEIGHT,
                    true,
                )
            })
            .transpose()?;
        let min_obstacle_rate = self
            .min_obstacle_rate
            .map(|p| check_range(p, "/options/min_obstacle_rate", 0.0, 1.0, false))
            .transpose()?
            .unwrap_or(DEFAULT_MIN_OBSTACLE_RATE);
        // Distances in metres, bounded by 32 cells at this resolution.
        let max_m = MAX_CLEARANCE_CELLS * resolution_m;
        let metres = |value: Option<f64>, name: &str, default: f64, lo_inclusive: bool| {
            value
                .map(|v| check_range(v, &format!("/options/{name}"), 0.0, max_m, lo_inclusive))
                .transpose()
                .map(|v| v.unwrap_or(default))
        };
        let clearance_m = metres(self.clearance_m, "clearance_m", 0.0, true)?;
        let vehicle_radius_m = metres(self.vehicle_radius_m, "vehicle_radius_m", 0.0, true)?;
        let safety_margin_m = metres(self.safety_margin_m, "safety_margin_m", 0.0, true)?;
        if vehicle_radius_m + safety_margin_m > max_m {
            return Err(RequestError::new(
                ErrorKind::InvalidOption,
                "/options/safety_margin_m",
                format!(
                    "vehicle_radius_m + safety_margin_m must be at most {MAX_CLEARANCE_CELLS} \
                     cells ({max_m} m at this resolution), got {}",
                    vehicle_radius_m + safety_margin_m
                ),
            ));
        }
        let clearance_weight = self
            .clearance_weight
            .map(|w| {
                check_range(
                    w,
                    "/options/clearance_weight",
                    0.0,
                    MAX_CLEARANCE_WEIGHT,
                    true,
                )
            })
            .transpose()?
            .unwrap_or(0.0);
        let clearance_decay_m = metres(
            self.clearance_decay_m,
            "clearance_decay_m",
            crate::plan::DEFAULT_CLEARANCE_DECAY_M.min(max_m),
            false,
        )?;
        let cruise_speed_mps = self
            .cruise_speed_mps
            .map(|v| {
                check_range(
                    v,
                    "/options/cruise_speed_mps",
                    MIN_CRUISE_SPEED_MPS,
                    MAX_CRUISE_SPEED_MPS,
                    true,
                )
            })
            .transpose()?
            .unwrap_or(DEFAULT_CRUISE_SPEED_MPS);
        let watts = |value: Option<f64>, name: &str, default: f64| {
            value
                .map(|w| check_range(w, &format!("/options/{name}"), 0.0, MAX_POWER_W, true))
                .transpose()
                .map(|w| w.unwrap_or(default))
        };
        let defaults = PowerModel::default();
        let power = PowerModel {
            hotel_power_w: watts(self.hotel_power_w, "hotel_power_w", defaults.hotel_power_w)?,
            drag_power_w_at_1mps: watts(
                self.drag_power_w_at_1mps,
                "drag_power_w_at_1mps",
                defaults.drag_power_w_at_1mps,
            )?,
        };
        Ok(PlanOptions {
            objective: self.objective.unwrap_or_default(),
            current: None,
            cruise_speed_mps,
            power,
            vehicle_radius_m,
            safety_margin_m,
            clearance_weight,
            clearance_decay_m,
            heuristic: self.heuristic.unwrap_or_default(),
            smoothing: self.smoothing,
            clearance_m,
            return_expanded: self.return_expanded.unwrap_or(false),
            astar: AStarOptions {
                allow_corner_cutting: self.allow_corner_cutting.unwrap_or(false),
            },
            improved: ImprovedOptions {
                heuristic_weight,
                min_obstacle_rate,
            },
        })
    }

    /// Checks that every planner's own option this request sets (to other
    /// than its default) belongs to one of the `planners` it runs: an option
    /// no planner reads is a mistake, not a no-op.
    pub fn check_owners(&self, planners: &[PlannerKind]) -> Result<(), RequestError> {
        let given = [
            (
                "allow_corner_cutting",
                self.allow_corner_cutting == Some(true),
            ),
            ("heuristic_weight", self.heuristic_weight.is_some()),
            ("min_obstacle_rate", self.min_obstacle_rate.is_some()),
        ];
        for (name, _) in given.iter().filter(|(_, set)| *set) {
            let owned = |k: &PlannerKind| k.planner().own_options().contains(name);
            if planners.iter().any(owned) {
                continue;
            }
            let owners: Vec<String> = PlannerKind::all()
                .filter(owned)
                .map(|k| k.to_string())
                .collect();
            let runs: Vec<String> = planners.iter().map(|k| k.to_string()).collect();
            return Err(RequestError::new(
                ErrorKind::InvalidOption,
                format!("/options/{name}"),
                format!(
                    "{name} is an option of {}, which this request does not run (it runs {})",
                    owners.join(" and "),
                    runs.join(", ")
                ),
            ));
        }
        Ok(())
    }
}
