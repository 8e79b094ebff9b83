//! The JSON plan request and response, shared by `POST /api/v1/plan` and
//! `auv-planner plan`, and their validation. Every error carries a JSON
//! pointer to the offending field of the request.

use serde::{Deserialize, Serialize};

use super::error::{decode_json, ErrorKind, Limits, RequestError};
use super::grid::{
    EndpointInput, EndpointSummary, GeoPoint, GridInput, GridSummary, Location, PointM, Resolved,
};
use crate::grid::geo::{self, LatLon};
use crate::grid::{Cell, Grid};
use crate::plan::{
    Budget, PlanError, PlanOptions, PlanOutcome, PlanProblem, PlannerKind, Stopped, Workspace,
};

pub use super::grid::MAX_RESOLUTION_M;
pub use super::options::{OptionsInput, MAX_CLEARANCE_CELLS, MAX_CLEARANCE_WEIGHT};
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
    /// Cell side in metres (default 1; a ROS map, a bathymetry or a `georef` gives its own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
    /// No-go zones (GeoJSON: `[lon, lat]` on georeferenced grids, map-frame
    /// metres otherwise), blocked before planning.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_go: Option<super::zones::NoGoInput>,
    /// Planners to run, in this order (default: both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planners: Option<Vec<PlannerKind>>,
    #[serde(default, deserialize_with = "super::objects::one")]
    pub options: OptionsInput,
    /// The water's motion (default: still), for travel times and the time objective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<super::current::CurrentInput>,
}

/// The response to a plan request.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanResponse {
    pub grid: GridSummary,
    /// The start and goal as planned.
    pub start: EndpointSummary,
    pub goal: EndpointSummary,
    pub results: Vec<PlanResult>,
    /// The zones' outer rings `[lon, lat]` on the Earth: the exports' geofence (not in the JSON).
    #[serde(skip)]
    pub fence: Vec<Vec<[f64; 2]>>,
}

/// One planner's result: its outcome, and its path in map-frame metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    #[serde(flatten)]
    pub outcome: PlanOutcome,
    /// The waypoints of `path` (cell centres) in map-frame metres: the ROS
    /// map frame for ROS maps, east/north of the south-west corner otherwise.
    pub path_m: Vec<PointM>,
    /// On georeferenced grids: the waypoints' positions, and the lengths.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<GeoPath>,
}

/// A path on the Earth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoPath {
    /// The waypoints of `path`, WGS-84.
    pub path_geo: Vec<GeoPoint>,
    /// The path's length on the WGS-84 ellipsoid (the sum of its legs'
    /// geodesics), m.
    pub geodesic_length_m: f64,
    /// The geodesic distance from start to goal on the WGS-84 ellipsoid (the
    /// ellipsoid's great circle), m: no path is shorter.
    pub great_circle_m: f64,
}

impl PlanResult {
    /// An outcome with its path in map-frame metres and, on georeferenced grids, on the Earth.
    pub fn located(
        outcome: PlanOutcome,
        location: &Location,
        start: Cell,
        goal: Cell,
        budget: &Budget,
    ) -> Result<Self, RequestError> {
        let stopped = |s| RequestError::stopped_in(LOCATING, s);
        let path_m =
            map_within(&outcome.path, budget, |&c| location.point_m(c)).map_err(stopped)?;
        let geo = match &location.georef {
            None => None,
            Some(georef) => {
                let geo_of = |p: PointM| georef.to_geo(p.x_m, p.y_m);
                let points = map_within(&path_m, budget, |&p| geo_of(p)).map_err(stopped)?;
                Some(GeoPath {
                    geodesic_length_m: geodesic_length_within(&points, budget).map_err(stopped)?,
                    great_circle_m: geo::geodesic_m(
                        geo_of(location.point_m(start)),
                        geo_of(location.point_m(goal)),
                    ),
                    path_geo: points.into_iter().map(GeoPoint::from).collect(),
                })
            }
        };
        Ok(Self {
            outcome,
            path_m,
            geo,
        })
    }
}

/// The stage of an answer that puts its paths in map and Earth coordinates.
const LOCATING: &str = "putting the paths in map and Earth coordinates";

/// How many points are converted (or geodesic legs measured: about 2 µs
/// each) between two looks at the budget.
const POINTS_PER_BUDGET_CHECK: usize = 4096;

/// `items` mapped by `f`, looking at the budget every few thousand.
fn map_within<T, U>(items: &[T], budget: &Budget, f: impl Fn(&T) -> U) -> Result<Vec<U>, Stopped> {
    let mut out = Vec::with_capacity(items.len());
    for chunk in items.chunks(POINTS_PER_BUDGET_CHECK) {
        budget.check(0)?;
        out.extend(chunk.iter().map(&f));
    }
    Ok(out)
}

/// [`geo::geodesic_length_m`], looking at the budget every few thousand legs.
fn geodesic_length_within(points: &[LatLon], budget: &Budget) -> Result<f64, Stopped> {
    let mut sum_m = 0.0;
    for from in (0..points.len()).step_by(POINTS_PER_BUDGET_CHECK) {
        budget.check(0)?;
        // Consecutive pieces share their end point: every leg once.
        let to = (from + POINTS_PER_BUDGET_CHECK + 1).min(points.len());
        sum_m += geo::geodesic_length_m(&points[from..to]);
    }
    Ok(sum_m)
}

impl std::ops::Deref for PlanResult {
    type Target = PlanOutcome;

    fn deref(&self) -> &PlanOutcome {
        &self.outcome
    }
}

/// Most points one plan answer lists, over all its planners: each path
/// point once as a cell, once in metres and once in lat/lon on
/// georeferenced grids, each raw-path and expanded cell once. At most
/// about 60 MB of JSON (20 to 30 bytes a point).
pub const MAX_RESPONSE_POINTS: usize = 2_000_000;

/// A request checked and turned into core types, ready to plan.
#[derive(Debug, Clone)]
pub struct ValidatedPlan {
    pub grid: Grid,
    /// Where the grid lies in its map frame, and on the Earth.
    pub location: Location,
    pub start: Cell,
    pub goal: Cell,
    /// How far `endpoint_tolerance_m` moved the start and the goal, m.
    pub moved_m: (f64, f64),
    pub resolution_m: f64,
    pub planners: Vec<PlannerKind>,
    pub options: PlanOptions,
}

impl PlanRequest {
    /// Validates every field, in document order.
    pub fn validate(&self, limits: &Limits) -> Result<ValidatedPlan, RequestError> {
        self.validate_within(limits, &Budget::unlimited())
    }

    /// [`PlanRequest::validate`] within the request's budget: decoding the
    /// grid and burning its zones stop when it runs out.
    pub fn validate_within(
        &self,
        limits: &Limits,
        budget: &Budget,
    ) -> Result<ValidatedPlan, RequestError> {
        let located = self.grid.locate(limits, self.resolution_m, budget)?;
        let (mut grid, location, resolution_m) =
            (located.grid, located.location, located.resolution_m);
        if let Some(no_go) = &self.no_go {
            super::zones::burn_into(&mut grid, no_go, &location, budget)?;
        }
        let tolerance_m = self.options.endpoint_tolerance_m(resolution_m)?;
        let start = self
            .start
            .resolve(&grid, &location, "/start", tolerance_m)?;
        let goal = self.goal.resolve(&grid, &location, "/goal", tolerance_m)?;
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
        let mut options = self.options.to_options(resolution_m)?;
        if self.current.is_some() {
            let field = super::current::field_of(&self.current, &grid, resolution_m, &location)?;
            options.current = Some(std::sync::Arc::new(field));
        }
        OptionsInput::check_owners(&options, &planners)?;
        for kind in &planners {
            kind.planner().check(&options)?;
        }
        Ok(ValidatedPlan {
            grid,
            location,
            start: start.cell,
            goal: goal.cell,
            moved_m: (start.moved_m, goal.moved_m),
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
        let mut outcomes = Vec::with_capacity(self.planners.len());
        for kind in &self.planners {
            match kind.planner().plan(&problem, ws, budget) {
                Ok(outcome) => outcomes.push(outcome),
                Err(PlanError::Stopped(s)) => return Err(s.into()),
                Err(PlanError::Unsupported(u)) => return Err(u.into()),
                Err(e) => {
                    return Err(RequestError::new(
                        ErrorKind::InvalidEndpoint,
                        "",
                        e.to_string(),
                    ))
                }
            }
        }
        // Counted before the paths are placed, which is work too.
        let georeferenced = self.location.georef.is_some();
        let forms = 2 + usize::from(georeferenced);
        let points: usize = outcomes
            .iter()
            .map(|r| {
                r.path.len() * forms + r.raw_path.len() + r.expanded.as_ref().map_or(0, Vec::len)
            })
            .sum();
        if points > MAX_RESPONSE_POINTS {
            return Err(RequestError::new(
                ErrorKind::ResponseTooLarge,
                if self.options.return_expanded {
                    "/options/return_expanded"
                } else {
                    ""
                },
                format!(
                    "the answer would list {points} points (paths in cells, metres{}, raw \
                     paths{}), more than the limit of {MAX_RESPONSE_POINTS}: {}",
                    if georeferenced { " and lat/lon" } else { "" },
                    if self.options.return_expanded {
                        " and expanded cells"
                    } else {
                        ""
                    },
                    if self.options.return_expanded {
                        "plan without return_expanded, or with one planner"
                    } else if self.planners.len() > 1 {
                        "plan with one planner, or on a smaller map"
                    } else {
                        "plan with smoothing, or on a smaller map"
                    }
                ),
            ));
        }
        let results = outcomes
            .into_iter()
            .map(|outcome| {
                PlanResult::located(outcome, &self.location, self.start, self.goal, budget)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let summary =
            |cell, moved_m| EndpointSummary::of(Resolved { cell, moved_m }, &self.location);
        Ok(PlanResponse {
            grid: GridSummary::located(&self.grid, &self.location),
            start: summary(self.start, self.moved_m.0),
            goal: summary(self.goal, self.moved_m.1),
            results,
            fence: Vec::new(),
        })
    }
}

impl PlanRequest {
    /// A built-in preset as a ready-to-send request: its rows, start, goal
    /// and cell size, every planner and option at its default.
    pub fn of_preset(p: &crate::presets::Preset) -> Self {
        Self {
            grid: GridInput {
                rows: Some(p.rows.iter().map(|r| r.to_string()).collect()),
                ..GridInput::default()
            },
            start: p.start.into(),
            goal: p.goal.into(),
            resolution_m: Some(p.resolution_m),
            no_go: None,
            planners: None,
            options: OptionsInput::default(),
            current: None,
        }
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
    let mut response = request.validate_within(limits, budget)?.run(ws, budget)?;
    if let (Some(no_go), Some(_)) = (&request.no_go, &response.grid.georef) {
        response.fence = no_go.outer_rings()?;
    }
    Ok(response)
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
    fn a_spent_budget_stops_placing_the_paths_on_the_earth() {
        let body = serde_json::json!({
            "grid": {"rows": [".".repeat(5000)],
                     "georef": {"origin": {"lat": 36.6, "lon": -122.2}, "resolution_m": 10}},
            "start": {"x": 0, "y": 0}, "goal": {"x": 4999, "y": 0}, "planners": ["astar"]});
        let plan = decode_json::<PlanRequest>(body.to_string().as_bytes())
            .unwrap()
            .validate(&LIMITS)
            .unwrap();
        let answer = plan
            .run(&mut Workspace::new(), &Budget::unlimited())
            .unwrap();
        let outcome = answer.results[0].outcome.clone();
        // Unsmoothed: every cell of the row, more than one piece of points.
        assert_eq!(outcome.path.len(), 5000);
        let place = |budget: &Budget| {
            PlanResult::located(
                outcome.clone(),
                &plan.location,
                plan.start,
                plan.goal,
                budget,
            )
        };
        assert_eq!(
            place(&Budget::unlimited()).unwrap(),
            answer.results[0],
            "placed whole, as in the answer"
        );
        let spent = Budget::unlimited().with_cancel_flag(std::sync::Arc::new(true.into()));
        let e = place(&spent).unwrap_err();
        assert_eq!(
            (e.kind, e.detail.as_str()),
            (
                ErrorKind::Cancelled,
                "the request was cancelled while putting the paths in map and Earth coordinates"
            )
        );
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
