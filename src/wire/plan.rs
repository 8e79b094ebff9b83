//! The JSON plan request and response, shared by `POST /api/v1/plan` and
//! `auv-planner plan`, and their validation. Every error carries a JSON
//! pointer to the offending field of the request.

use serde::{Deserialize, Serialize};

use super::error::{check_range, decode_json, ErrorKind, Limits, RequestError};
use super::grid::{resolution, EndpointInput, GridInput, GridSummary};
use crate::grid::frame::MapFrame;
use crate::grid::{Cell, Grid};
use crate::plan::{
    AStarOptions, Budget, Heuristic, ImprovedOptions, PlanError, PlanOptions, PlanOutcome,
    PlanProblem, PlannerKind, Workspace, DEFAULT_MIN_OBSTACLE_RATE,
};

pub use super::grid::MAX_RESOLUTION_M;
/// Largest accepted smoothing clearance, in cells (`clearance_m / resolution_m`);
/// it bounds the cost of each line-of-sight check.
pub const MAX_CLEARANCE_CELLS: f64 = 32.0;
/// Largest accepted `heuristic_weight`.
pub const MAX_HEURISTIC_WEIGHT: f64 = 1000.0;
/// A plan request.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    #[serde(deserialize_with = "super::objects::one")]
    pub grid: GridInput,
    #[serde(deserialize_with = "super::objects::one")]
    pub start: EndpointInput,
    #[serde(deserialize_with = "super::objects::one")]
    pub goal: EndpointInput,
    /// Cell side in metres (default 1; a ROS map's comes from its YAML).
    #[serde(default = "default_resolution_m")]
    pub resolution_m: f64,
    /// Planners to run, in this order (default: both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planners: Option<Vec<PlannerKind>>,
    #[serde(default, deserialize_with = "super::objects::one")]
    pub options: OptionsInput,
}

fn default_resolution_m() -> f64 {
    1.0
}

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
}

/// Largest soft clearance cost weight.
pub const MAX_CLEARANCE_WEIGHT: f64 = 100.0;

/// The response to a plan request.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanResponse {
    pub grid: GridSummary,
    pub results: Vec<PlanResult>,
}

/// One planner's result: its outcome, and its path in map-frame metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    #[serde(flatten)]
    pub outcome: PlanOutcome,
    /// The waypoints of `path` (cell centres) in map-frame metres: the ROS
    /// map frame for ROS maps, east/north of the south-west corner otherwise.
    pub path_m: Vec<PointM>,
}

impl std::ops::Deref for PlanResult {
    type Target = PlanOutcome;

    fn deref(&self) -> &PlanOutcome {
        &self.outcome
    }
}

/// A point in map-frame metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointM {
    pub x_m: f64,
    pub y_m: f64,
}

/// Most cells one plan answer lists (paths, raw paths and expanded cells
/// of all its planners): about 45 MB of JSON.
pub const MAX_RESPONSE_CELLS: usize = 2_000_000;

impl OptionsInput {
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
        Ok(PlanOptions {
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

/// A request checked and turned into core types, ready to plan.
#[derive(Debug, Clone)]
pub struct ValidatedPlan {
    pub grid: Grid,
    /// Where the grid lies in its map frame.
    pub frame: MapFrame,
    pub start: Cell,
    pub goal: Cell,
    pub resolution_m: f64,
    pub planners: Vec<PlannerKind>,
    pub options: PlanOptions,
}

impl PlanRequest {
    /// Validates every field, in document order.
    pub fn validate(&self, limits: &Limits) -> Result<ValidatedPlan, RequestError> {
        let built = self.grid.build_framed(limits)?;
        let grid = built.grid;
        let resolution_m = resolution(self.resolution_m, built.frame.as_ref())?;
        let frame = built
            .frame
            .unwrap_or_else(|| MapFrame::south_west(resolution_m, grid.height()));
        let start = self.start.resolve(&grid, &frame, "/start")?;
        let goal = self.goal.resolve(&grid, &frame, "/goal")?;
        let planners = match &self.planners {
            None => PlannerKind::PAPER.to_vec(),
            Some(list) if list.is_empty() => {
                return Err(RequestError::new(
                    ErrorKind::InvalidOption,
                    "/planners",
                    "planners must not be empty",
                ));
            }
            Some(list) => {
                for (i, p) in list.iter().enumerate() {
                    if list[..i].contains(p) {
                        return Err(RequestError::new(
                            ErrorKind::InvalidOption,
                            format!("/planners/{i}"),
                            format!("planner `{}` is listed twice", p.as_str()),
                        ));
                    }
                }
                list.clone()
            }
        };
        let options = self.options.to_options(resolution_m)?;
        self.options.check_owners(&planners)?;
        for kind in &planners {
            kind.planner().check(&options).map_err(|u| {
                RequestError::new(
                    ErrorKind::InvalidOption,
                    format!("/options/{}", u.option),
                    u.detail,
                )
            })?;
        }
        for (cell, pointer) in [(start, "/start"), (goal, "/goal")] {
            if !grid.is_free(cell) {
                return Err(RequestError::new(
                    ErrorKind::InvalidEndpoint,
                    pointer,
                    format!("{} {cell} is on a blocked cell", &pointer[1..]),
                ));
            }
        }
        Ok(ValidatedPlan {
            grid,
            frame,
            start,
            goal,
            resolution_m,
            planners,
            options,
        })
    }
}

impl ValidatedPlan {
    /// Runs every requested planner on the same grid.
    pub fn run(&self, ws: &mut Workspace, budget: &Budget) -> Result<PlanResponse, RequestError> {
        let problem = PlanProblem::new(
            &self.grid,
            self.start,
            self.goal,
            self.resolution_m,
            &self.options,
        )
        .map_err(|e| RequestError::new(ErrorKind::InvalidEndpoint, "", e.to_string()))?;
        let mut results = Vec::with_capacity(self.planners.len());
        for kind in &self.planners {
            match kind.planner().plan(&problem, ws, budget) {
                Ok(outcome) => results.push(PlanResult {
                    path_m: outcome
                        .path
                        .iter()
                        .map(|c| {
                            let (x_m, y_m) = self.frame.point_of(c.x, c.y);
                            PointM { x_m, y_m }
                        })
                        .collect(),
                    outcome,
                }),
                Err(PlanError::Stopped(s)) => return Err(s.into()),
                Err(e) => {
                    return Err(RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        "",
                        e.to_string(),
                    ))
                }
            }
        }
        let cells: usize = results
            .iter()
            .map(|r| r.path.len() + r.raw_path.len() + r.expanded.as_ref().map_or(0, Vec::len))
            .sum();
        if cells > MAX_RESPONSE_CELLS {
            return Err(RequestError::new(
                ErrorKind::ResponseTooLarge,
                if self.options.return_expanded {
                    "/options/return_expanded"
                } else {
                    ""
                },
                format!(
                    "the answer would list {cells} cells (paths, raw paths{}), more than the \
                     limit of {MAX_RESPONSE_CELLS}: {}",
                    if self.options.return_expanded {
                        " and expanded cells"
                    } else {
                        ""
                    },
                    if self.options.return_expanded {
                        "plan without return_expanded, or with one planner"
                    } else {
                        "plan with one planner, or on a smaller map"
                    }
                ),
            ));
        }
        Ok(PlanResponse {
            grid: GridSummary::of(&self.grid),
            results,
        })
    }
}

/// Decodes, validates and plans a JSON request body in one go.
pub fn plan_json(
    body: &[u8],
    limits: &Limits,
    ws: &mut Workspace,
    budget: &Budget,
) -> Result<PlanResponse, RequestError> {
    let request: PlanRequest = decode_json(body)?;
    request.validate(limits)?.run(ws, budget)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: Limits = Limits { max_cells: 1 << 20 };

    fn err(body: &str) -> RequestError {
        plan_json(
            body.as_bytes(),
            &LIMITS,
            &mut Workspace::new(),
            &Budget::unlimited(),
        )
        .unwrap_err()
    }

    #[test]
    fn the_documented_example_plans() {
        let body = r#"{"grid": {"rows": ["....@", "....."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 1}}"#;
        let r = plan_json(
            body.as_bytes(),
            &LIMITS,
            &mut Workspace::new(),
            &Budget::unlimited(),
        )
        .unwrap();
        assert_eq!((r.grid.width, r.grid.height), (5, 2));
        assert!((r.grid.obstacle_rate - 0.1).abs() < 1e-12);
        assert_eq!(r.results.len(), 2);
        let a = &r.results[0];
        assert_eq!(a.planner, PlannerKind::ASTAR);
        assert!(a.found);
        assert!((a.metrics.raw_path_length_m - (3.0 + 2f64.sqrt())).abs() < 1e-9);
        assert_eq!(a.path.first(), Some(&Cell::new(0, 0)));
        assert_eq!(a.path.last(), Some(&Cell::new(4, 1)));
    }

    #[test]
    fn errors_point_at_the_field() {
        let e = err(
            r#"{"grid": {"rows": ["...", ".."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 1}}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidGrid, "/grid/rows/1")
        );
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 3, "y": 0}, "goal": {"x": 1, "y": 0}}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidEndpoint, "/start")
        );
        let e = err(
            r#"{"grid": {"rows": ["..@"]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidEndpoint, "/goal")
        );
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "planners": ["astar", "dstar"]}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidBody, "/planners/1")
        );
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "options": {"smoothnig": true}}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidBody, "/options/smoothnig")
        );
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "resolution_m": 1e999}"#,
        );
        assert_eq!(e.kind, ErrorKind::InvalidOption);
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}, "resolution_m": 0}"#,
        );
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidOption, "/resolution_m")
        );
        let e = err(
            r#"{"grid": {"rows": ["..."]}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}"#,
        );
        assert_eq!(e.kind, ErrorKind::Malformed);
        let e = err(r#"{"grid": {}, "start": {"x": 0, "y": 0}, "goal": {"x": 2, "y": 0}}"#);
        assert_eq!(
            (e.kind, e.pointer.as_str()),
            (ErrorKind::InvalidGrid, "/grid")
        );
        let e = err(r#"{"grid": {"rows": ["..."]}, "goal": {"x": 2, "y": 0}}"#);
        assert_eq!(e.kind, ErrorKind::InvalidBody);
        assert!(e.detail.contains("start"), "{}", e.detail);
    }
}
