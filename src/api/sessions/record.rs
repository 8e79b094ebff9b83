//! A live session's mission record: put in the store when the mission
//! starts, its progress (state, simulated time, new events) recorded at
//! most every [`PROGRESS_EVERY`] and at every event, and the whole record
//! (summary and trajectory) put when it ends. Every store call runs on
//! the compute pool, never on the async executor.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::missions::{
    self, MapSummary, MissionInfo, MissionKind, MissionRecord, MissionState, MissionStore,
};
use crate::sim::Simulation;
use crate::wire::simulate::{RunParameters, SimRequest, TrajectoryPoint};
use crate::wire::Location;

/// A live mission's progress reaches the store at least this often.
pub const PROGRESS_EVERY: Duration = Duration::from_secs(1);

/// What a live session keeps of its record.
#[derive(Debug)]
pub struct LiveRecord {
    store: Arc<dyn MissionStore>,
    pub info: MissionInfo,
    /// Put again, whole, when the mission ends.
    request: SimRequest,
    parameters: RunParameters,
    /// About what `request` holds in memory (its JSON's size), bytes.
    request_bytes: usize,
    /// Events already in the store.
    recorded: usize,
    last_progress: Instant,
    /// The whole record was put as the mission ended.
    ended: bool,
}

impl LiveRecord {
    /// The record of a mission that starts now (put by [`Self::start`]).
    pub fn new(
        store: Arc<dyn MissionStore>,
        replica: &str,
        request: SimRequest,
        parameters: RunParameters,
        map: MapSummary,
    ) -> Self {
        let started = missions::unix_ms_now();
        let info = MissionInfo {
            id: missions::new_id(started),
            kind: MissionKind::Live,
            state: MissionState::Running,
            map,
            sim_t_s: 0.0,
            started_unix_ms: started,
            ended_unix_ms: None,
            outcome: None,
            replica: replica.to_string(),
            events: 0,
        };
        let request_bytes = serde_json::to_vec(&request).map_or(0, |v| v.len());
        Self {
            store,
            info,
            request,
            parameters,
            request_bytes,
            recorded: 0,
            last_progress: Instant::now(),
            ended: false,
        }
    }

    /// What the record keeps in memory while the mission runs, bytes: the
    /// request it puts again at the end.
    pub fn held_bytes(&self) -> usize {
        self.request_bytes
    }

    /// Puts the record as the mission starts: its request, no events yet.
    pub fn start(&mut self) {
        let record = MissionRecord {
            info: self.info.clone(),
            request: self.request.clone(),
            parameters: self.parameters.clone(),
            event_log: Vec::new(),
            summary: None,
            trajectory: Vec::new(),
        };
        if let Err(e) = self.store.put(record) {
            tracing::warn!(mission = %self.info.id, error = %e, "mission record not kept");
        }
        self.last_progress = Instant::now();
    }

    /// Records where the mission stands, when there are new events or
    /// [`PROGRESS_EVERY`] has passed (`force` records anyway).
    pub fn progress(&mut self, sim: &Simulation, paused: bool, force: bool) {
        if self.ended {
            return;
        }
        let events = sim.events();
        let due =
            force || events.len() > self.recorded || self.last_progress.elapsed() >= PROGRESS_EVERY;
        if !due {
            return;
        }
        self.info.state = if paused {
            MissionState::Paused
        } else {
            MissionState::Running
        };
        self.info.sim_t_s = sim.t_s();
        self.info.events = events.len() as u64;
        match self.store.progress(&self.info, &events[self.recorded..]) {
            Ok(()) => self.recorded = events.len(),
            Err(e) => {
                tracing::debug!(mission = %self.info.id, error = %e, "mission progress not kept")
            }
        }
        self.last_progress = Instant::now();
    }

    /// Puts the whole record of a mission that ended, once: `finished`
    /// when it ran to its end, else `state` (its client gone, the server
    /// stopping).
    pub fn end(&mut self, sim: &Simulation, location: &Location, state: MissionState) {
        if self.ended {
            return;
        }
        self.ended = true;
        let summary = sim.summary();
        self.info.state = state;
        self.info.sim_t_s = sim.t_s();
        self.info.events = sim.events().len() as u64;
        self.info.ended_unix_ms = Some(missions::unix_ms_now());
        self.info.outcome = summary.end_reason;
        let record = MissionRecord {
            info: self.info.clone(),
            request: self.request.clone(),
            parameters: self.parameters.clone(),
            event_log: sim.events().to_vec(),
            summary: Some(summary),
            trajectory: sim
                .trajectory()
                .iter()
                .map(|s| TrajectoryPoint::located(*s, location))
                .collect(),
        };
        if let Err(e) = self.store.put(record) {
            tracing::warn!(mission = %self.info.id, error = %e, "mission record not kept");
        }
        self.recorded = sim.events().len();
    }
}
