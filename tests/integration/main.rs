//! The integration tests, in one binary (one link of the library and its
//! dependencies instead of one per file). Each module is one area; run one
//! with `cargo test --test integration <module>::`.

mod common;

mod abuse;
mod any_angle;
mod api;
mod auth;
mod benchmarks;
mod charts;
mod cli;
mod contract_words;
mod currents;
mod deploy;
mod docs;
mod holds;
mod hull;
mod layout;
mod live_traffic;
mod mission_records;
mod missions;
mod movingai;
mod observe;
mod planners;
mod ros;
mod sessions;
mod shutdown;
mod simulate_api;
mod simulation;
mod soak;
mod time_objective;
mod traffic;
mod zones;
