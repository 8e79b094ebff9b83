//! WebSocket client frames: decoded or refused with an error; never a panic.
#![no_main]

use auv_planner::wire::session::decode_client;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    if let Err(e) = decode_client(text) {
        assert!(!e.detail.is_empty());
        assert!(e.pointer.is_empty() || e.pointer.starts_with('/'), "{e:?}");
    }
});
