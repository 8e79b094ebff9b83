//! Mission records. Every offline `/simulate` run and every live session
//! gets an id and a record: the request as run (its scenario resolved,
//! every default filled in), the events, the summary and the trajectory.
//! Records are kept in a [`MissionStore`] (see [`store`]); the HTTP side
//! only lists, reads and deletes them.

use serde::{Deserialize, Serialize};

use crate::sim::record::{EndReason, SimEvent, SimSummary};
pub use crate::wire::simulate::MapSummary;
use crate::wire::simulate::{RunParameters, SimRequest, TrajectoryPoint};

pub mod csv;
pub mod store;

pub use store::{ListQuery, MemoryStore, MissionStore, Page, StoreError};

/// How a mission was run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionKind {
    /// `POST /api/v1/simulate`: run to its end in one request.
    Offline,
    /// A WebSocket session.
    Live,
}

/// Where a mission stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissionState {
    Running,
    Paused,
    /// Ran to its end: the summary says how.
    Finished,
    /// Its process ended (a restart, a crash) while it ran.
    Interrupted,
    /// Its controlling client went away and did not come back in time.
    Abandoned,
}

impl MissionState {
    pub const ALL: [MissionState; 5] = [
        MissionState::Running,
        MissionState::Paused,
        MissionState::Finished,
        MissionState::Interrupted,
        MissionState::Abandoned,
    ];

    /// Whether the mission is still being run.
    pub fn is_live(self) -> bool {
        matches!(self, MissionState::Running | MissionState::Paused)
    }

    pub fn name(self) -> &'static str {
        match self {
            MissionState::Running => "running",
            MissionState::Paused => "paused",
            MissionState::Finished => "finished",
            MissionState::Interrupted => "interrupted",
            MissionState::Abandoned => "abandoned",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A mission as listed: what it is and where it stands.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionInfo {
    pub id: String,
    pub kind: MissionKind,
    pub state: MissionState,
    pub map: MapSummary,
    /// Simulated time reached, s.
    pub sim_t_s: f64,
    /// When it started, ms since the Unix epoch.
    pub started_unix_ms: u64,
    /// When it ended, ms since the Unix epoch (absent while it runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended_unix_ms: Option<u64>,
    /// How it ended (absent while it runs, and for an interrupted or
    /// abandoned mission that never ended on its own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<EndReason>,
    /// The server process that runs or ran it (`--replica`).
    pub replica: String,
    /// Events recorded so far.
    pub events: u64,
}

/// A mission's record.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MissionRecord {
    #[serde(flatten)]
    pub info: MissionInfo,
    /// The request as run: its scenario resolved into it.
    pub request: SimRequest,
    /// Every setting the run used, defaults filled in.
    pub parameters: RunParameters,
    pub event_log: Vec<SimEvent>,
    /// Absent until the mission ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<SimSummary>,
    /// Every tick's sample (a live mission's once it ends).
    pub trajectory: Vec<TrajectoryPoint>,
}

impl MissionRecord {
    /// The record of an offline run that ended (`response` is its answer).
    pub fn offline(
        replica: &str,
        (started_unix_ms, ended_unix_ms): (u64, u64),
        request: SimRequest,
        map: MapSummary,
        response: crate::wire::simulate::SimResponse,
    ) -> Self {
        let summary = response.summary;
        Self {
            info: MissionInfo {
                id: response
                    .mission_id
                    .unwrap_or_else(|| new_id(started_unix_ms)),
                kind: MissionKind::Offline,
                state: MissionState::Finished,
                map,
                sim_t_s: summary.total_time_s,
                started_unix_ms,
                ended_unix_ms: Some(ended_unix_ms),
                outcome: summary.end_reason,
                replica: replica.to_string(),
                events: response.events.len() as u64,
            },
            request,
            parameters: response.parameters,
            event_log: response.events,
            summary: Some(summary),
            trajectory: response.trajectory,
        }
    }

    /// The record with its trajectory thinned to at most `max_points`
    /// samples, evenly spaced, the first and the last kept.
    pub fn downsampled(mut self, max_points: usize) -> Self {
        self.trajectory = downsample(std::mem::take(&mut self.trajectory), max_points);
        self
    }
}

/// At most `max_points` of `points` (at least 2 when there are 2), evenly
/// spaced, the first and the last kept.
pub fn downsample<T>(points: Vec<T>, max_points: usize) -> Vec<T> {
    let n = points.len();
    let keep = max_points.max(2);
    if n <= keep {
        return points;
    }
    // Indices round(k (n − 1) / (keep − 1)) for k in 0..keep: strictly
    // increasing since n > keep.
    let mut wanted = (0..keep)
        .map(|k| ((k as f64) * (n - 1) as f64 / (keep - 1) as f64).round() as usize)
        .peekable();
    points
        .into_iter()
        .enumerate()
        .filter_map(|(i, p)| {
            if wanted.peek() == Some(&i) {
                wanted.next();
                Some(p)
            } else {
                None
            }
        })
        .collect()
}

/// A new mission id: the start time and 64 random bits, so that ids from
/// several replicas and restarts never collide. `m-` and 28 hex digits,
/// sorted by start time.
pub fn new_id(started_unix_ms: u64) -> String {
    let mut random = [0u8; 8];
    // No randomness from the system is a broken host; the time and a
    // process-wide counter still keep this process's ids apart.
    if getrandom::fill(&mut random).is_err() {
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        random = COUNTER
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
            .to_be_bytes();
    }
    format!(
        "m-{started_unix_ms:012x}{:016x}",
        u64::from_be_bytes(random)
    )
}

/// Now, in ms since the Unix epoch.
pub fn unix_ms_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_keeps_the_ends_and_spaces_evenly() {
        let v: Vec<u32> = (0..101).collect();
        assert_eq!(downsample(v.clone(), 5), vec![0, 25, 50, 75, 100]);
        assert_eq!(downsample(v.clone(), 101), v);
        assert_eq!(downsample(v.clone(), 1000), v);
        assert_eq!(downsample(v, 0), vec![0, 100]);
        assert_eq!(downsample(vec![7u32], 1), vec![7]);
    }

    #[test]
    fn ids_are_distinct_and_sort_by_start_time() {
        let a = new_id(1_000);
        let b = new_id(1_000);
        let c = new_id(2_000);
        assert_ne!(a, b);
        assert!(a < c && b < c);
        assert_eq!(a.len(), 2 + 12 + 16);
    }

    #[test]
    fn states_parse_their_names() {
        for s in MissionState::ALL {
            assert_eq!(MissionState::parse(s.name()), Some(s));
        }
        assert_eq!(MissionState::parse("done"), None);
    }
}
