//! The JSON body of a simulation (`POST /api/v1/simulate` and a session's
//! `start` message) and its validation into a [`SimSetup`], with JSON
//! pointers to bad fields.
//!
//! Long because validation walks every field of a mission in document
//! order (grid, endpoints, vehicle, controller, planner options, obstacles,
//! events, timing, current), one check after another, each with its pointer.

use serde::{Deserialize, Serialize};

use super::error::{check_range, ErrorKind, Limits, RequestError};
use super::grid::{endpoint, EndpointInput, GeoPoint, GridInput, GridSummary, Location};
use super::obstacles::{validate_obstacle, ObstacleInput, StaticEventInput};
use super::plan::PlanResult;
use super::plan::{OptionsInput, MAX_CLEARANCE_CELLS};
use crate::plan::{Budget, PlannerKind};
use crate::sim::colreg::ColregParams;
use crate::sim::dwa::DwaParams;
use crate::sim::estimate::{EstimatorParams, Sensing};
use crate::sim::obstacles::MovingObstacle;
use crate::sim::vehicle::VehicleParams;
use crate::sim::{
    SimEvent, SimParams, SimSetup, SimSummary, StaticEvent, TrajectorySample,
    DEFAULT_CLEARANCE_WEIGHT, DEFAULT_SAFETY_MARGIN_M,
};

/// Longest simulated mission accepted offline, s (about 111 h: a chart-scale
/// transit; its deadline bounds the work it may take).
pub const MAX_MISSION_S: f64 = 400_000.0;
/// Longest live mission (a session), s.
pub const MAX_LIVE_MISSION_S: f64 = 3600.0;
/// Most ticks one run may take (`max_time_s / dt_s`).
pub const MAX_TICKS: f64 = 4_000_000.0;
/// Longest `hold_s`, s.
pub const MAX_HOLD_S: f64 = 60.0;
/// Most trajectory samples one simulation answer holds (about 30 MB of JSON).
pub const MAX_SAMPLES: f64 = 100_000.0;
/// Most recoveries one run may try (each replans once or twice).
pub const MAX_RECOVERIES: u32 = 20;
/// A simulation request: a full setup, or a built-in `scenario` with any of
/// the other fields overriding it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimRequest {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub grid: Option<GridInput>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub start: Option<EndpointInput>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub goal: Option<EndpointInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
    /// No-go zones, blocked before planning (as in a plan request).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_go: Option<super::zones::NoGoInput>,
    /// The water's motion (default: still): the vehicle drifts with it.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub current: Option<super::current::CurrentInput>,
    /// Initial heading; default: along the first segment of the plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_heading_rad: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub vehicle: Option<VehicleParams>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub dwa: Option<DwaParams>,
    /// The global planner of the first plan and every replan (default
    /// `improved_astar`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerKind>,
    /// Options of the plans; `clearance_m` defaults to the hull
    /// radius plus the DWA static margin.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub options: Option<OptionsInput>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional_list"
    )]
    pub obstacles: Option<Vec<ObstacleInput>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional_list"
    )]
    pub static_events: Option<Vec<StaticEventInput>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_time_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_tolerance_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encounter_horizon_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_every: Option<u32>,
    /// Stall when progress along the path stays under `stall_progress_m` this long, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_time_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_progress_m: Option<f64>,
    /// Recoveries tried before the run ends `stalled`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_recoveries: Option<u32>,
    /// Longest the controller's command is held while nothing is near, s
    /// (offline runs only; default 0: asked every tick).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_s: Option<f64>,
    /// How every obstacle without its own `sensing` is sensed (default:
    /// the controller sees them as they are).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub sensing: Option<Sensing>,
    /// The contact estimator's noise settings.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub estimator: Option<EstimatorParams>,
    /// The COLREG behaviour's settings.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::objects::optional"
    )]
    pub colreg: Option<ColregParams>,
}

fn invalid(pointer: impl Into<String>, detail: impl Into<String>) -> RequestError {
    RequestError::new(ErrorKind::InvalidOption, pointer, detail)
}

impl SimRequest {
    /// This request on top of a base (the scenario's): present fields win.
    pub(crate) fn over(self, base: SimRequest) -> SimRequest {
        SimRequest {
            scenario: None,
            grid: self.grid.or(base.grid),
            start: self.start.or(base.start),
            goal: self.goal.or(base.goal),
            resolution_m: self.resolution_m.or(base.resolution_m),
            no_go: self.no_go.or(base.no_go),
            current: self.current.or(base.current),
            start_heading_rad: self.start_heading_rad.or(base.start_heading_rad),
            vehicle: self.vehicle.or(base.vehicle),
            dwa: self.dwa.or(base.dwa),
            planner: self.planner.or(base.planner),
            options: self.options.or(base.options),
            obstacles: self.obstacles.or(base.obstacles),
            static_events: self.static_events.or(base.static_events),
            dt_s: self.dt_s.or(base.dt_s),
            max_time_s: self.max_time_s.or(base.max_time_s),
            goal_tolerance_m: self.goal_tolerance_m.or(base.goal_tolerance_m),
            encounter_horizon_s: self.encounter_horizon_s.or(base.encounter_horizon_s),
            sample_every: self.sample_every.or(base.sample_every),
            stall_time_s: self.stall_time_s.or(base.stall_time_s),
            stall_progress_m: self.stall_progress_m.or(base.stall_progress_m),
            max_recoveries: self.max_recoveries.or(base.max_recoveries),
            hold_s: self.hold_s.or(base.hold_s),
            sensing: self.sensing.or(base.sensing),
            estimator: self.estimator.or(base.estimator),
            colreg: self.colreg.or(base.colreg),
        }
    }

    /// What a live mission (a session) may not ask beyond an offline one:
    /// longer than [`MAX_LIVE_MISSION_S`], or holds (a live mission takes
    /// commands every tick).
    pub fn check_live(&self) -> Result<(), RequestError> {
        if self.max_time_s.is_some_and(|t| t > MAX_LIVE_MISSION_S) {
            return Err(invalid(
                "/max_time_s",
                format!(
                    "a live mission lasts at most {MAX_LIVE_MISSION_S} s; longer transits run \
                     offline (POST /api/v1/simulate, up to {MAX_MISSION_S} s, with hold_s)"
                ),
            ));
        }
        if self.hold_s.is_some_and(|h| h != 0.0) {
            return Err(invalid(
                "/hold_s",
                "hold_s is for offline simulations: a live mission asks its controller every tick",
            ));
        }
        Ok(())
    }

    /// Validates every field of a full request (a scenario's already
    /// resolved: see [`super::scenarios::resolve`]).
    pub fn validate(self, limits: &Limits, max_obstacles: usize) -> Result<SimSetup, RequestError> {
        self.validate_located(limits, max_obstacles, &Budget::unlimited())
            .map(|(setup, _)| setup)
    }

    /// [`SimRequest::validate`] within the request's budget, with where the
    /// grid lies.
    pub fn validate_located(
        self,
        limits: &Limits,
        max_obstacles: usize,
        budget: &Budget,
    ) -> Result<(SimSetup, Location), RequestError> {
        let request = self;
        if let Some(name) = &request.scenario {
            return Err(RequestError::new(
                ErrorKind::InvalidOption,
                "/scenario",
                format!("scenario {name:?} was not resolved before validation"),
            ));
        }
        let missing = |field: &str| {
            RequestError::new(
                ErrorKind::InvalidBody,
                "",
                format!("missing field `{field}` (or give a `scenario`)"),
            )
        };
        let located = request
            .grid
            .as_ref()
            .ok_or_else(|| missing("grid"))?
            .locate(limits, request.resolution_m, budget)?;
        let (mut grid, location, resolution_m) =
            (located.grid, located.location, located.resolution_m);
        if let Some(no_go) = &request.no_go {
            super::zones::burn_into(&mut grid, no_go, &location, budget)?;
        }
        let tolerance_m = request
            .options
            .as_ref()
            .map_or(Ok(0.0), |o| o.endpoint_tolerance_m(resolution_m))?;
        let start = request
            .start
            .ok_or_else(|| missing("start"))?
            .resolve(&grid, &location, "/start", tolerance_m)?
            .cell;
        let goal = request
            .goal
            .ok_or_else(|| missing("goal"))?
            .resolve(&grid, &location, "/goal", tolerance_m)?
            .cell;
        let start_heading_rad = request
            .start_heading_rad
            .map(|h| check_range(h, "/start_heading_rad", -1.0e3, 1.0e3, true))
            .transpose()?;
        let vehicle = request.vehicle.unwrap_or_default();
        vehicle.validate().map_err(|(name, v)| {
            invalid(
                format!("/vehicle/{name}"),
                format!("{name} must be a positive finite number up to 1e4, got {v}"),
            )
        })?;
        let dwa = request.dwa.unwrap_or_default();
        dwa.validate().map_err(|(name, v)| {
            invalid(
                format!("/dwa/{name}"),
                format!("{name} is out of range: {v}"),
            )
        })?;
        if let Some(sensing) = &request.sensing {
            super::obstacles::validate_sensing(sensing, "/sensing")?;
        }
        let estimator = request.estimator.unwrap_or_default();
        estimator.validate().map_err(|(name, v)| {
            invalid(
                format!("/estimator/{name}"),
                format!("{name} is out of range: {v}"),
            )
        })?;
        let colreg = request.colreg.unwrap_or_default();
        colreg.validate().map_err(|(name, v)| {
            invalid(
                format!("/colreg/{name}"),
                format!("{name} is out of range: {v}"),
            )
        })?;
        let options_input = request.options.clone().unwrap_or_default();
        // Options a simulation takes from its vehicle instead: the option,
        // what the vehicle has instead, the vehicle's field.
        let vehicle_owns = [
            (
                options_input.vehicle_radius_m.is_some(),
                "vehicle_radius_m",
                "plans for its vehicle's own hull",
                "radius_m",
            ),
            (
                options_input.cruise_speed_mps.is_some(),
                "cruise_speed_mps",
                "plans with its vehicle's own max_surge_mps",
                "max_surge_mps",
            ),
            (
                options_input.hotel_power_w.is_some(),
                "hotel_power_w",
                "plans with its vehicle's own hotel_power_w",
                "hotel_power_w",
            ),
            (
                options_input.drag_power_w_at_1mps.is_some(),
                "drag_power_w_at_1mps",
                "plans with its vehicle's own drag_power_w_at_1mps",
                "drag_power_w_at_1mps",
            ),
        ];
        if let Some((_, option, what, own)) = vehicle_owns.iter().find(|owned| owned.0) {
            return Err(invalid(
                format!("/options/{option}"),
                format!("a simulation {what}: set /vehicle/{own} instead"),
            ));
        }
        let current = super::current::field_of(&request.current, &grid, resolution_m, &location)?;
        let mut plan_options = options_input.to_options(resolution_m)?;
        plan_options.vehicle_radius_m = vehicle.radius_m;
        plan_options.cruise_speed_mps = vehicle.max_surge_mps;
        plan_options.power = vehicle.power();
        if !current.is_still() {
            plan_options.current = Some(std::sync::Arc::new(current.clone()));
        }
        if options_input.safety_margin_m.is_none() {
            plan_options.safety_margin_m = DEFAULT_SAFETY_MARGIN_M;
        }
        let planner = request.planner.unwrap_or(PlannerKind::IMPROVED_ASTAR);
        // The default soft clearance cost, for planners that have one.
        if options_input.clearance_weight.is_none() {
            plan_options.clearance_weight = DEFAULT_CLEARANCE_WEIGHT;
            if planner.planner().check(&plan_options).is_err() {
                plan_options.clearance_weight = 0.0;
            }
        }
        let max_m = MAX_CLEARANCE_CELLS * resolution_m;
        if plan_options.required_clearance_m() > max_m {
            return Err(invalid(
                "/vehicle/radius_m",
                format!(
                    "the hull's radius plus the safety margin ({} m) must be at most {} cells \
                     ({max_m} m at this resolution)",
                    plan_options.required_clearance_m(),
                    MAX_CLEARANCE_CELLS
                ),
            ));
        }
        if options_input.clearance_m.is_none() {
            plan_options.clearance_m =
                (vehicle.radius_m + dwa.static_margin_m).min(MAX_CLEARANCE_CELLS * resolution_m);
        }
        OptionsInput::check_owners(&plan_options, &[planner])?;
        planner.planner().check(&plan_options).map_err(|u| {
            let pointer = match u.option {
                "vehicle_radius_m" => "/vehicle/radius_m".to_string(),
                option => format!("/options/{option}"),
            };
            invalid(pointer, format!("{} (planner {planner})", u.detail))
        })?;
        let obstacles = request.obstacles.unwrap_or_default();
        if obstacles.len() > max_obstacles {
            return Err(invalid(
                "/obstacles",
                format!(
                    "{} moving obstacles, more than the limit of {max_obstacles}",
                    obstacles.len()
                ),
            ));
        }
        for (i, o) in obstacles.iter().enumerate() {
            validate_obstacle(o, &format!("/obstacles/{i}"))?;
            if obstacles[..i].iter().any(|p| p.id == o.id) {
                return Err(invalid(
                    format!("/obstacles/{i}/id"),
                    format!("obstacle id {:?} is used twice", o.id),
                ));
            }
        }
        let mut static_events = Vec::new();
        for (i, e) in request.static_events.unwrap_or_default().iter().enumerate() {
            check_range(
                e.at_s,
                &format!("/static_events/{i}/at_s"),
                0.0,
                MAX_MISSION_S,
                true,
            )?;
            let cells = e
                .cells
                .iter()
                .enumerate()
                .map(|(j, &c)| endpoint(&grid, c, &format!("/static_events/{i}/cells/{j}")))
                .collect::<Result<Vec<_>, _>>()?;
            static_events.push(StaticEvent {
                at_s: e.at_s,
                cells,
            });
        }
        let defaults = SimParams::default();
        let dt_s = check_range(
            request.dt_s.unwrap_or(defaults.dt_s),
            "/dt_s",
            0.01,
            1.0,
            true,
        )?;
        let max_time_s = check_range(
            request.max_time_s.unwrap_or(defaults.max_time_s),
            "/max_time_s",
            0.0,
            MAX_MISSION_S,
            false,
        )?;
        let load = obstacles.len() + current.cost_in_obstacles();
        crate::sim::control::check_cost(&crate::sim::dwa::Dwa::new(dwa), load, dt_s)
            .map_err(|e| invalid("/dwa", e))?;
        if max_time_s / dt_s > MAX_TICKS {
            return Err(invalid(
                "/max_time_s",
                format!("max_time_s / dt_s must be at most {MAX_TICKS} ticks"),
            ));
        }
        let goal_tolerance_m = check_range(
            request
                .goal_tolerance_m
                .unwrap_or(defaults.goal_tolerance_m),
            "/goal_tolerance_m",
            0.0,
            1.0e3,
            false,
        )?;
        let encounter_horizon_s = check_range(
            request
                .encounter_horizon_s
                .unwrap_or(defaults.encounter_horizon_s),
            "/encounter_horizon_s",
            0.0,
            600.0,
            false,
        )?;
        let sample_every = request.sample_every.unwrap_or(defaults.sample_every);
        if !(1..=100_000).contains(&sample_every) {
            return Err(invalid(
                "/sample_every",
                "sample_every must be within 1..=100000",
            ));
        }
        let samples = max_time_s / dt_s / f64::from(sample_every);
        if samples > MAX_SAMPLES {
            return Err(invalid(
                "/sample_every",
                format!(
                    "the trajectory could hold {samples:.0} samples (max_time_s / dt_s / \
                     sample_every), more than the limit of {MAX_SAMPLES}: sample every {} ticks \
                     or more",
                    (max_time_s / dt_s / MAX_SAMPLES).ceil()
                ),
            ));
        }
        let stall_time_s = check_range(
            request.stall_time_s.unwrap_or(defaults.stall_time_s),
            "/stall_time_s",
            0.0,
            MAX_MISSION_S,
            false,
        )?;
        let stall_progress_m = check_range(
            request
                .stall_progress_m
                .unwrap_or(defaults.stall_progress_m),
            "/stall_progress_m",
            0.0,
            1.0e3,
            false,
        )?;
        let hold_s = check_range(
            request.hold_s.unwrap_or(defaults.hold_s),
            "/hold_s",
            0.0,
            MAX_HOLD_S,
            true,
        )?;
        let max_recoveries = request.max_recoveries.unwrap_or(defaults.max_recoveries);
        if max_recoveries > MAX_RECOVERIES {
            return Err(invalid(
                "/max_recoveries",
                format!("max_recoveries must be within 0..={MAX_RECOVERIES}"),
            ));
        }
        let setup = SimSetup {
            current,
            grid,
            start,
            goal,
            resolution_m,
            start_heading_rad,
            vehicle,
            dwa,
            planner,
            plan_options,
            obstacles: obstacles.into_iter().map(MovingObstacle::from).collect(),
            static_events,
            params: SimParams {
                dt_s,
                max_time_s,
                goal_tolerance_m,
                encounter_horizon_s,
                sample_every,
                stall_time_s,
                stall_progress_m,
                max_recoveries,
                hold_s,
                sensing: request.sensing,
                estimator,
                colreg,
            },
        };
        Ok((setup, location))
    }
}

/// The parameters a run used, defaults filled in.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunParameters {
    /// The global planner of the first plan and every replan.
    pub planner: PlannerKind,
    pub vehicle: VehicleParams,
    pub dwa: DwaParams,
    pub sim: SimParams,
    /// Smoothing clearance of the global plan, m.
    pub plan_clearance_m: f64,
    /// Clearance the plan keeps for the hull (radius + safety margin), m.
    pub plan_required_clearance_m: f64,
    pub plan_safety_margin_m: f64,
    pub plan_clearance_weight: f64,
}

/// What a mission was run on, in brief.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapSummary {
    /// The built-in scenario it was started from, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    pub grid: GridSummary,
    pub resolution_m: f64,
    pub start: crate::grid::Cell,
    pub goal: crate::grid::Cell,
}

/// The answer to `POST /api/v1/simulate`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimResponse {
    /// The run's mission record (`GET /api/v1/missions/{id}`), when the
    /// server kept one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission_id: Option<String>,
    pub reached_goal: bool,
    pub collided: bool,
    pub grid: GridSummary,
    /// The first plan (same shape as in `/api/v1/plan`).
    pub plan: PlanResult,
    pub parameters: RunParameters,
    pub trajectory: Vec<TrajectoryPoint>,
    pub events: Vec<SimEvent>,
    pub summary: SimSummary,
}

/// A trajectory sample, with its position on georeferenced grids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryPoint {
    #[serde(flatten)]
    pub sample: TrajectorySample,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
}

impl std::ops::Deref for TrajectoryPoint {
    type Target = TrajectorySample;

    fn deref(&self) -> &TrajectorySample {
        &self.sample
    }
}

impl TrajectoryPoint {
    /// A sample, placed on the Earth when `location` is georeferenced.
    pub fn located(sample: TrajectorySample, location: &Location) -> Self {
        let geo: Option<GeoPoint> = location.geo_of(location.point_of_sim(sample.x_m, sample.y_m));
        Self {
            sample,
            lat: geo.map(|g| g.lat),
            lon: geo.map(|g| g.lon),
        }
    }
}

impl RunParameters {
    pub fn of(setup: &SimSetup) -> Self {
        Self {
            planner: setup.planner,
            vehicle: setup.vehicle,
            dwa: setup.dwa,
            sim: setup.params,
            plan_clearance_m: setup.plan_options.clearance_m,
            plan_required_clearance_m: setup.plan_options.required_clearance_m(),
            plan_safety_margin_m: setup.plan_options.safety_margin_m,
            plan_clearance_weight: setup.plan_options.clearance_weight,
        }
    }
}
