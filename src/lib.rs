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
//! Three layers, each using only the ones below it (`tests/integration/layout.rs`
//! checks that no module imports another that imports it back):
//!
//! **The core** (synchronous, deterministic, no HTTP, no JSON documents):
//!
//! - [`grid`]: cells, the grid and its input forms (rows, occupancy,
//!   MovingAI maps, ROS `map_server` maps and their PGM/PNG images), the
//!   map frame, connected components, conservative line of sight, the
//!   hull's configuration space, the distance field, the bit rows and
//!   columns of block-based scans.
//! - [`plan`]: the [`plan::GlobalPlanner`] trait and the one registry of
//!   planners (classic A*, improved A*, Jump Point Search, Theta*: a new
//!   planner is its own file plus a line in that list), planner names,
//!   options, budgets and outcomes, the shared grid search and dense search
//!   memory, smoothing and metrics.
//! - [`sim`]: the mission simulation over any global planner and any
//!   [`sim::control::LocalController`] (the DWA by default): the vehicle
//!   model, path tracking, moving obstacles and encounter analysis, the
//!   engine, replanning and stall recovery, and the run's record.
//! - [`presets`]: built-in maps (the paper-style 20×20 and 30×30 grids).
//!
//! **The wire** ([`wire`]): what clients send and get back, shared by the
//! HTTP API and the command line. Request and response types, validation
//! with JSON pointers to bad fields, the scenario catalogue (resolved into
//! full requests in a step of its own, before validation) and the session
//! protocol.
//!
//! **The front ends and tools**:
//!
//! - [`api`]: the axum router, problem+json errors, configuration, WebSocket
//!   sessions, the connection bounds, the process's edges and `serve`. The
//!   only module that knows about HTTP.
//! - [`pool`]: the bounded compute pool the API runs plans and missions on.
//! - [`scen`]: MovingAI `.scen` files and the benchmark runner behind
//!   `auv-planner scen`.
//! - [`suite`]: generated mission suites (cluttered maps from a fixed seed)
//!   and their rates, behind `auv-planner evaluate`.
//! - [`tables`]: the command line's paper and mission tables.
//!
//! The binary (`main.rs`) parses arguments and prints what the library
//! returns.

pub mod api;
pub mod budget;
pub mod grid;
pub mod missions;
pub mod plan;
pub mod pool;
pub mod presets;
pub mod scen;
pub mod sim;
pub mod suite;
pub mod tables;
pub mod wire;
