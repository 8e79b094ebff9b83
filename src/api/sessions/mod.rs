//! `GET /api/v1/sessions`: a WebSocket per live mission. The socket is
//! split into a writer task fed by a bounded queue and the session loop,
//! which reads client messages, paces the simulation ticks and queues the
//! server messages: states may be dropped when the client is slow (the next
//! one supersedes them), events and the summary are never dropped (the
//! session waits for room instead), so memory stays bounded either way.

use std::sync::Arc;
use std::time::Duration;

use axum::extract::ws::{close_code, CloseFrame, Message, WebSocket};
use futures_util::{SinkExt, StreamExt};
use tokio::sync::mpsc;
use tokio::time::Instant;

mod handle;
mod limits;
mod record;
mod upgrade;

pub(super) use upgrade::sessions;

use super::{until_shutdown, AppState};
use crate::missions::MissionState;
use crate::sim::Simulation;
use crate::wire::session::ServerMessage;
use limits::{Admit, ByteBudget, RateLimit};

/// At `time_scale` 0 a session computes at most this long before it looks at its socket again.
const FAST_BATCH: Duration = Duration::from_millis(5);

/// Sessions are pinged this often; a client silent for two of these is gone.
const PING_EVERY: Duration = Duration::from_secs(30);

/// How long session work waits before it tries a full compute queue again.
const POOL_RETRY: Duration = Duration::from_millis(2);

/// Messages longer than this are decoded on the compute pool.
const DECODE_ON_POOL_BYTES: usize = 64 * 1024;

/// A `state` message of the mission now.
fn state_message(sim: &Simulation) -> String {
    ServerMessage::State {
        tick: sim.tick(),
        t_s: sim.t_s(),
        vehicle: sim.current_sample(),
        mode: sim.mode(),
        obstacles: sim.obstacle_states(),
    }
    .to_json()
}

/// One session's mutable state.
struct Live {
    /// The mission's share of `--session-memory-bytes`, returned when it ends.
    memory: tokio::sync::OwnedSemaphorePermit,
    /// Where the mission's grid lies (for currents given east/north).
    location: crate::wire::Location,
    /// The mission's record in the store.
    record: record::LiveRecord,
    sim: Simulation,
    paused: bool,
    time_scale: f64,
    state_every: u32,
    /// Events already sent.
    events_sent: usize,
}

/// A queued frame and the bytes it holds.
type Queued = (Message, tokio::sync::OwnedSemaphorePermit);

struct Session {
    id: String,
    state: Arc<AppState>,
    /// Opened with the observer token: it may watch, not command.
    read_only: bool,
    tx: mpsc::Sender<Queued>,
    bytes: ByteBudget,
    live: Option<Live>,
    next_tick: Instant,
    dropped_states: u64,
    /// Tick of the last state queued, so that none is sent twice.
    last_state_tick: Option<u64>,
}

/// Why the loop should end.
struct Closed;

impl Session {
    /// Queues a frame that must not be dropped, waiting for room (in frames
    /// and in bytes).
    async fn send(&self, m: &ServerMessage) -> Result<(), Closed> {
        self.send_frame(Message::Text(m.to_json().into())).await
    }

    /// Says goodbye with a close frame (whether or not it gets through).
    async fn close(&self, code: u16, reason: impl Into<String>) {
        let frame = CloseFrame {
            code,
            reason: reason.into().into(),
        };
        let _ = self.send_frame(Message::Close(Some(frame))).await;
    }

    async fn send_frame(&self, m: Message) -> Result<(), Closed> {
        let bytes = self.bytes.permits_for(&m);
        let permit = self
            .bytes
            .room
            .clone()
            .acquire_many_owned(bytes)
            .await
            .map_err(|_| Closed)?;
        self.tx.send((m, permit)).await.map_err(|_| Closed)
    }

    fn send_state(&mut self) {
        let Some(live) = &self.live else { return };
        let (tick, text) = (live.sim.tick(), state_message(&live.sim));
        self.queue_state(tick, text);
    }

    /// Queues a state unless it was sent already; drops it when the client
    /// is slow (the next one supersedes it).
    fn queue_state(&mut self, tick: u64, text: String) {
        if self.last_state_tick == Some(tick) {
            return;
        }
        self.last_state_tick = Some(tick);
        let m = Message::Text(text.into());
        let queued = self
            .bytes
            .room
            .clone()
            .try_acquire_many_owned(self.bytes.permits_for(&m))
            .ok()
            .is_some_and(|permit| self.tx.try_send((m, permit)).is_ok());
        if !queued {
            self.dropped_states += 1;
        }
    }

    /// Runs `work` on the session's mission in the compute pool (session
    /// work never runs on the async executor, so it cannot starve HTTP),
    /// waiting for room in the queue; the mission comes back with the
    /// result. `None` when there is no mission, or the work panicked (the
    /// mission is then gone, and the client is told).
    async fn on_pool<T, F>(&mut self, work: F) -> Option<T>
    where
        T: Send + 'static,
        F: FnOnce(&mut Live) -> T + Send + 'static,
    {
        let mut live = self.live.take()?;
        let job = move || {
            let out = work(&mut live);
            (live, out)
        };
        match self.state.compute.submit_waiting(job, POOL_RETRY).await {
            Ok((live, out)) => {
                self.live = Some(live);
                Some(out)
            }
            Err(lost) => {
                tracing::error!(session = %self.id, error = %lost, "session work lost");
                let _ = self
                    .error("the mission failed unexpectedly and has ended")
                    .await;
                None
            }
        }
    }

    /// Reserves `bytes` (in whole KiB) of the sessions' memory, if they fit
    /// what is left.
    fn reserve_bytes(&self, bytes: usize) -> Option<tokio::sync::OwnedSemaphorePermit> {
        let kib = u32::try_from(bytes.div_ceil(1024)).ok()?;
        self.state
            .session_memory
            .clone()
            .try_acquire_many_owned(kib)
            .ok()
    }

    async fn error(&self, message: impl Into<String>) -> Result<(), Closed> {
        self.send(&ServerMessage::Error {
            message: message.into(),
            pointer: None,
        })
        .await
    }

    /// Sends the events not sent yet, and the summary when the mission ended.
    async fn flush(&mut self) -> Result<(), Closed> {
        let Some(live) = &mut self.live else {
            return Ok(());
        };
        let new: Vec<_> = live.sim.events()[live.events_sent..].to_vec();
        live.events_sent += new.len();
        let finished = live.sim.is_finished().then(|| live.sim.summary());
        for event in new {
            self.send(&ServerMessage::Event { event }).await?;
        }
        if let Some(summary) = finished {
            self.on_pool(|live| {
                live.record
                    .end(&live.sim, &live.location, MissionState::Finished)
            })
            .await;
            self.send_state();
            self.send(&ServerMessage::Summary { summary }).await?;
            if self.dropped_states > 0 {
                tracing::debug!(session = %self.id, dropped = self.dropped_states, "states dropped for a slow client");
            }
            self.live = None;
        }
        Ok(())
    }

    /// The server is shutting down: ends the mission (its summary goes out)
    /// and says goodbye with close code 1001.
    async fn shut_down(&mut self) {
        // Stopped by the server, not by its client: interrupted.
        self.on_pool(|live| {
            live.sim.stop();
            live.record
                .end(&live.sim, &live.location, MissionState::Interrupted);
        })
        .await;
        if self.flush().await.is_ok() {
            self.close(close_code::AWAY, "the server is shutting down")
                .await;
        }
    }

    /// Runs the ticks that are due on the compute pool: one at a time
    /// scale above 0, else a batch of at most `FAST_BATCH` (ending early at
    /// an event, so that events and states keep their order).
    async fn advance(&mut self) -> Result<(), Closed> {
        let Some(batch) = self
            .on_pool(|live| {
                let started = std::time::Instant::now();
                let events_before = live.sim.events().len();
                let mut states = Vec::new();
                loop {
                    live.sim.step();
                    if live.sim.tick() % u64::from(live.state_every) == 0 {
                        states.push((live.sim.tick(), state_message(&live.sim)));
                    }
                    let done = live.sim.is_finished()
                        || live.time_scale > 0.0
                        || live.sim.events().len() > events_before
                        || started.elapsed() >= FAST_BATCH;
                    if done {
                        break;
                    }
                }
                if !live.sim.is_finished() {
                    live.record.progress(&live.sim, false, false);
                }
                (states, live.sim.sim_params().dt_s, live.time_scale)
            })
            .await
        else {
            return Ok(());
        };
        let (states, dt_s, scale) = batch;
        for (tick, text) in states {
            self.queue_state(tick, text);
        }
        // Ends the mission (self.live = None) when it finished.
        self.flush().await?;
        let now = Instant::now();
        if scale > 0.0 {
            self.next_tick += Duration::from_secs_f64(dt_s / scale);
            // A session that fell far behind (a stalled host) does not race to catch up.
            if self.next_tick + Duration::from_secs(1) < now {
                self.next_tick = now;
            }
        } else {
            self.next_tick = now;
        }
        Ok(())
    }

    fn ticking(&self) -> bool {
        self.live.as_ref().is_some_and(|l| !l.paused)
    }
}

pub(super) async fn run(socket: WebSocket, state: Arc<AppState>, id: String, read_only: bool) {
    let (mut sink, mut stream) = socket.split();
    let (tx, mut rx) = mpsc::channel::<Queued>(state.config.session_queue_frames.max(1));
    let write_timeout = Duration::from_millis(state.config.write_timeout_ms.max(1));
    let writer_id = id.clone();
    let writer = tokio::spawn(async move {
        while let Some((m, permit)) = rx.recv().await {
            let closing = matches!(m, Message::Close(_));
            // A client that does not take a frame in time is let go: what it
            // has queued is freed with the queue.
            match tokio::time::timeout(write_timeout, sink.send(m)).await {
                Ok(Ok(())) => {}
                Ok(Err(_)) => break,
                Err(_) => {
                    tracing::info!(session = %writer_id, "client not reading: closing the session");
                    break;
                }
            }
            drop(permit);
            if closing {
                break;
            }
        }
        drop(rx);
        let _ = tokio::time::timeout(write_timeout, sink.close()).await;
    });
    let mut limit = RateLimit::new(state.config.max_messages_per_s);
    let mut shutdown = state.shutdown.subscribe();
    let bytes = ByteBudget::new(state.config.session_queue_bytes);
    let mut session = Session {
        id,
        state,
        read_only,
        tx,
        bytes,
        live: None,
        next_tick: Instant::now(),
        dropped_states: 0,
        last_state_tick: None,
    };
    let idle_timeout = Duration::from_millis(session.state.config.session_idle_timeout_ms.max(1));
    // The last message from the client, and the last frame of any kind (pongs too).
    let (mut last_message, mut last_heard) = (Instant::now(), Instant::now());
    let mut ping = tokio::time::interval_at(Instant::now() + PING_EVERY, PING_EVERY);
    loop {
        let due = session.next_tick;
        let ticking = session.ticking();
        let idle_at = last_message + idle_timeout;
        let outcome = tokio::select! {
            incoming = stream.next() => {
                if let Some(Ok(m)) = &incoming {
                    last_heard = Instant::now();
                    if matches!(m, Message::Text(_) | Message::Binary(_)) {
                        last_message = last_heard;
                    }
                }
                match incoming {
                    None | Some(Ok(Message::Close(_))) => break,
                    Some(Err(e)) => {
                        // A message over the limit (or a broken frame): say so, then close.
                        let what = e.to_string().to_ascii_lowercase();
                        tracing::debug!(session = %session.id, error = %e, "unreadable message");
                        let (code, reason) = if what.contains("too long") || what.contains("too big") || what.contains("limit") {
                            (close_code::SIZE, format!("message larger than {} bytes", session.state.config.max_body_bytes))
                        } else {
                            (close_code::PROTOCOL, "unreadable WebSocket frame".to_string())
                        };
                        session.close(code, reason).await;
                        break;
                    }
                    Some(Ok(m @ (Message::Text(_) | Message::Binary(_)))) => match limit.admit() {
                        Admit::Yes => match m {
                            Message::Text(text) => session.handle(text).await,
                            _ => session.error("binary frames are not understood; send JSON text frames").await,
                        },
                        Admit::Warn => {
                            session.state.metrics.record_shed(super::observe::Shed::RateLimited);
                            let per_s = session.state.config.max_messages_per_s;
                            session.error(format!("too many messages: at most {per_s} per second; this one and the next are ignored until the rate drops")).await
                        }
                        Admit::Ignore => {
                            session.state.metrics.record_shed(super::observe::Shed::RateLimited);
                            Ok(())
                        }
                        Admit::Disconnect => {
                            session.close(close_code::POLICY, "message rate limit exceeded").await;
                            break;
                        }
                    },
                    Some(Ok(_)) => Ok(()), // ping and pong are answered by the library
                }
            }
            () = tokio::time::sleep_until(due), if ticking => session.advance().await,
            () = tokio::time::sleep_until(idle_at), if !ticking => {
                // Nothing running and nothing said: the session's memory goes back.
                let secs = idle_timeout.as_secs_f64();
                session.close(close_code::NORMAL, format!("idle for {secs} s with no mission running")).await;
                break;
            }
            _ = ping.tick() => {
                if last_heard.elapsed() > 2 * PING_EVERY {
                    session.close(close_code::AWAY, "no answer to pings").await;
                    break;
                }
                session.send_frame(Message::Ping(Vec::new().into())).await
            }
            () = until_shutdown(&mut shutdown) => {
                session.shut_down().await;
                break;
            }
        };
        if outcome.is_err() {
            break;
        }
    }
    // The client went away with the mission still running: it ends here.
    session
        .on_pool(|live| {
            live.record
                .end(&live.sim, &live.location, MissionState::Abandoned)
        })
        .await;
    drop(session);
    let _ = writer.await;
}
