//! `GET /api/v1/limits`: the bounds this server holds requests to, so that
//! a client can bound its inputs by them instead of learning each one from
//! a refusal.

use serde::Serialize;

/// The bounds of requests and sessions on this server.
#[derive(Debug, Clone, Serialize)]
pub struct Limits {
    /// Largest grid, cells.
    pub max_grid_cells: u64,
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Most moving obstacles in one simulation or session.
    pub max_obstacles: usize,
    /// Fastest moving obstacle, m/s.
    pub max_obstacle_speed_mps: f64,
    /// Most points of a moving obstacle's track.
    pub max_track_points: usize,
    /// Oldest a track update's `at_s` may be, s before the mission's time.
    pub max_update_age_s: f64,
    /// Track updates a session holds for its next tick (a paused one's).
    pub max_pending_updates: usize,
    /// Largest hull radius plus safety margin, in cells of the grid
    /// (`max_clearance_cells · resolution_m` metres).
    pub max_clearance_cells: f64,
    /// Longest live mission (a session), s.
    pub max_mission_s: f64,
    /// Longest offline simulation (`POST /api/v1/simulate`), s.
    pub max_offline_mission_s: f64,
    /// Most simulation ticks of one run (`max_time_s / dt_s`).
    pub max_ticks: f64,
    /// Live sessions at once.
    pub max_sessions: usize,
    /// Client messages a session accepts per second.
    pub max_messages_per_s: u32,
    /// Deadline of a plan request, ms.
    pub plan_deadline_ms: u64,
    /// Deadline of an offline simulation, ms.
    pub simulate_deadline_ms: u64,
}

/// The bounds a server's configuration sets; the rest are the wire's own.
#[derive(Debug, Clone, Copy)]
pub struct Configured {
    pub max_grid_cells: u64,
    pub max_body_bytes: usize,
    pub max_obstacles: usize,
    pub max_sessions: usize,
    pub max_messages_per_s: u32,
    pub plan_deadline_ms: u64,
    pub simulate_deadline_ms: u64,
}

impl Limits {
    pub fn of(c: Configured) -> Self {
        Self {
            max_grid_cells: c.max_grid_cells,
            max_body_bytes: c.max_body_bytes,
            max_obstacles: c.max_obstacles,
            max_obstacle_speed_mps: super::obstacles::MAX_OBSTACLE_SPEED_MPS,
            max_track_points: super::obstacles::MAX_TRACK_POINTS,
            max_update_age_s: crate::sim::MAX_UPDATE_AGE_S,
            max_pending_updates: crate::sim::MAX_PENDING_UPDATES,
            max_clearance_cells: super::options::MAX_CLEARANCE_CELLS,
            max_mission_s: super::simulate::MAX_LIVE_MISSION_S,
            max_offline_mission_s: super::simulate::MAX_MISSION_S,
            max_ticks: super::simulate::MAX_TICKS,
            max_sessions: c.max_sessions,
            max_messages_per_s: c.max_messages_per_s,
            plan_deadline_ms: c.plan_deadline_ms,
            simulate_deadline_ms: c.simulate_deadline_ms,
        }
    }
}
