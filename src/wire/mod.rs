//! The wire layer: what clients send and get back, between the pure core
//! (grid → plan → sim) and its two front ends (the HTTP API and the command
//! line).
//!
//! - [`error`]: request errors with a kind and a JSON pointer to the bad
//!   field, and the decoding of JSON documents that classifies them.
//! - [`grid`]: the grid forms, cells and grid summaries as clients give and
//!   get them.
//! - [`current`]: current fields as clients give them.
//! - [`decode`]: a grid form decoded for clients that draw it.
//! - [`endpoint`]: starts and goals as cells, metres or positions.
//! - [`location`]: map frames and georeferences as responses report them.
//! - [`options`]: planner options and their validation.
//! - [`plan`]: the plan request and response and their validation.
//! - [`export`]: plans as GeoJSON and as QGroundControl missions.
//! - [`planners`]: the registered planners as clients see them.
//! - [`obstacles`]: moving obstacles and static cells as clients give them.
//! - [`simulate`](mod@simulate): the simulation request, its validation into a
//!   [`crate::sim::SimSetup`], and the simulation response.
//! - [`scenarios`]: the catalogue of built-in missions, and their
//!   resolution into full requests, a step of its own before validation.
//! - [`session`]: the WebSocket session protocol, decoded in one pass.
//! - [`zones`]: no-go zones as GeoJSON polygons.
//!
//! Nothing in the core depends on this module.

pub mod current;
pub mod decode;
pub mod endpoint;
pub mod error;
pub mod export;
pub mod files;
pub mod grid;
pub mod limits;
pub mod location;
pub(crate) mod objects;
pub mod obstacles;
pub mod openapi;
pub mod options;
pub mod plan;
pub mod planners;
pub mod scenarios;
pub mod session;
pub mod simulate;
pub mod zones;

pub use error::{decode_json, decode_json_seed, encode_json, ErrorKind, Limits, RequestError};
pub use grid::{
    BathymetryInput, CellInput, EndpointInput, GeoPoint, GeorefInput, GridInput, GridSummary,
    Location, OccupancyInput, PointM, RosMapInput,
};
pub use plan::{plan_json, OptionsInput, PlanRequest, PlanResponse, ValidatedPlan};
pub use simulate::{RunParameters, SimRequest, SimResponse};

use crate::plan::Budget;
use crate::sim::Simulation;

/// Decodes, validates and runs a simulation request to its end.
pub fn simulate_json(
    body: &[u8],
    limits: &Limits,
    max_obstacles: usize,
    budget: &Budget,
) -> Result<SimResponse, RequestError> {
    simulate(decode_json(body)?, limits, max_obstacles, budget)
}

/// Resolves its scenario, validates and runs a simulation request to its end.
pub fn simulate(
    request: SimRequest,
    limits: &Limits,
    max_obstacles: usize,
    budget: &Budget,
) -> Result<SimResponse, RequestError> {
    simulate_run(request, limits, max_obstacles, budget).map(|run| run.response)
}

/// A simulation run to its end, with what its mission record keeps.
#[derive(Debug)]
pub struct SimRun {
    pub response: SimResponse,
    /// The request as run: its scenario resolved into it.
    pub request: SimRequest,
    pub map: simulate::MapSummary,
}

/// [`simulate()`], keeping the request as run and the map's summary.
pub fn simulate_run(
    request: SimRequest,
    limits: &Limits,
    max_obstacles: usize,
    budget: &Budget,
) -> Result<SimRun, RequestError> {
    let scenario = request.scenario.clone();
    let resolved = scenarios::resolve(request)?;
    let (setup, location) = resolved
        .clone()
        .validate_located(limits, max_obstacles, budget)?;
    let parameters = RunParameters::of(&setup);
    let grid = GridSummary::located(&setup.grid, &location);
    let (start, goal) = (setup.start, setup.goal);
    let mut sim = Simulation::new_within(setup, budget)?;
    sim.run_within(budget)?;
    let summary = sim.summary();
    let map = simulate::MapSummary {
        scenario,
        grid: grid.clone(),
        resolution_m: sim.resolution_m(),
        start,
        goal,
    };
    let response = SimResponse {
        mission_id: None,
        reached_goal: summary.reached_goal,
        collided: summary.collided,
        grid,
        plan: plan::PlanResult::located(sim.plan().clone(), &location, start, goal, budget)?,
        parameters,
        trajectory: sim
            .trajectory()
            .iter()
            .map(|s| simulate::TrajectoryPoint::located(*s, &location))
            .collect(),
        events: sim.events().to_vec(),
        summary,
    };
    Ok(SimRun {
        response,
        request: resolved,
        map,
    })
}
