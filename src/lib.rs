//! # auv-planner
//!
//! Path planning for autonomous underwater vehicles after "Deep-Sea A*+":
//! classic A* and the paper's improved A* (weighted evaluation `1 − ln P`,
//! five search directions, no corner cutting, Floyd smoothing) on occupancy
//! grids, and a Dynamic Window Approach controller that follows the plan on
//! a simulated AUV among moving obstacles; served over REST and WebSocket.
//!
//! ## Layout
//!
//! - [`grid`]: cells, the grid and its three input forms, connected
//!   components, conservative line of sight, the bit rows and columns of
//!   block-based scans.
//! - [`plan`]: the [`plan::GlobalPlanner`] trait and the one registry of
//!   planners (classic A*, improved A*, Jump Point Search: a new planner is
//!   its own file plus a line in that list), the shared grid search, dense
//!   search memory, smoothing and metrics.
//! - [`request`]: the JSON request and response of a plan (shared by the REST
//!   API and the command line), validation with JSON pointers to bad fields.
//! - [`presets`]: built-in maps (the paper-style 20×20 and 30×30 grids).
//! - [`scen`]: MovingAI `.scen` files and the benchmark runner behind
//!   `auv-planner scen`.
//! - [`sim`]: the mission simulation: vehicle model, distance field, the DWA
//!   controller, path tracking, moving obstacles and encounter analysis,
//!   replanning, scenarios, the simulation request and the session protocol.
//! - [`suite`]: generated mission suites (cluttered maps from a fixed seed)
//!   and their rates, behind `auv-planner evaluate`.
//! - [`api`]: the axum router, problem+json errors, configuration, WebSocket
//!   sessions, the connection bounds and `serve`. The only module that knows
//!   about HTTP.
//!
//! The core (`grid`, `plan`, `request`, `presets`, `scen`, `sim`) is
//! synchronous, deterministic and free of HTTP.

pub mod api;
pub mod grid;
pub mod plan;
pub mod pool;
pub mod presets;
pub mod scen;
pub mod sim;
pub mod suite;
pub mod tables;
pub mod wire;
