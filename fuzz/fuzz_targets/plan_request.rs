//! `POST /api/v1/plan` bodies: decoded, validated and planned, or refused
//! with an error that points into the body; never a panic.
#![no_main]

use std::time::{Duration, Instant};

use auv_planner::plan::{Budget, Workspace};
use auv_planner::wire::{plan_json, Limits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|body: &[u8]| {
    let limits = Limits { max_cells: 1 << 14 };
    let budget = Budget::unlimited().with_deadline(Instant::now(), Duration::from_secs(1));
    match plan_json(body, &limits, &mut Workspace::new(), &budget) {
        Ok(response) => {
            assert!(!response.results.is_empty());
            serde_json::to_vec(&response).expect("responses serialise");
        }
        Err(e) => assert!(e.pointer.is_empty() || e.pointer.starts_with('/'), "{e:?}"),
    }
});
