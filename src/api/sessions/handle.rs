//! A session's client messages: decoded (large ones on the compute pool)
//! and carried out (start, pause, speed, obstacles, static cells, stop).

use tokio::time::Instant;

use super::record::LiveRecord;
use super::{Closed, Live, Session, DECODE_ON_POOL_BYTES, POOL_RETRY};
use crate::sim::Simulation;
use crate::wire::grid::endpoint;
use crate::wire::session::{decode_client, ClientMessage, ServerMessage};
use crate::wire::simulate::RunParameters;
use crate::wire::Limits;

impl Session {
    /// Replaces the running mission's current, once it is checked against
    /// the mission's grid, its tick cost fits the controller's budget and
    /// its samples fit the session memory.
    async fn set_current(
        &mut self,
        current: Option<Box<crate::wire::current::CurrentInput>>,
    ) -> Result<(), Closed> {
        let live = self.live.as_ref().expect("a mission is running");
        let field = match &current {
            None => crate::grid::current::CurrentField::none(),
            Some(c) => match c.field(
                live.sim.grid(),
                live.sim.resolution_m(),
                &live.location,
                "/current",
            ) {
                Ok(f) => f,
                Err(e) => return self.send(&ServerMessage::error(&e)).await,
            },
        };
        let dt_s = live.sim.sim_params().dt_s;
        let load = live.sim.obstacle_count() + field.cost_in_obstacles();
        if let Err(e) = crate::sim::control::check_cost(live.sim.controller(), load, dt_s) {
            return self.error(format!("this current is refused: {e}")).await;
        }
        // A larger sampled field takes more of the session memory; a
        // smaller one keeps the reservation made.
        let more_bytes = (field.samples().saturating_sub(live.sim.current().samples()))
            * crate::sim::CURRENT_SAMPLE_BYTES;
        if more_bytes > 0 {
            let Some(extra) = self.reserve_bytes(more_bytes) else {
                let total_mib = self.state.config.session_memory_bytes >> 20;
                return self
                    .error(format!(
                        "this current's {} samples need {} KiB more than the mission holds, more \
                         than the server's {total_mib} MiB for sessions has free",
                        field.samples(),
                        more_bytes.div_ceil(1024)
                    ))
                    .await;
            };
            let live = self.live.as_mut().expect("a mission is running");
            live.memory.merge(extra);
        }
        // A replan may follow: compute work.
        self.on_pool(move |live| live.sim.set_current(field)).await;
        self.flush().await
    }

    /// Decodes a message: small ones here, large ones on the compute pool.
    async fn decode(
        &self,
        text: axum::extract::ws::Utf8Bytes,
    ) -> Option<Result<ClientMessage, crate::wire::RequestError>> {
        if text.len() <= DECODE_ON_POOL_BYTES {
            return Some(decode_client(text.as_str()));
        }
        self.state
            .compute
            .submit_waiting(move || decode_client(text.as_str()), POOL_RETRY)
            .await
            .ok()
    }

    pub(super) async fn handle(
        &mut self,
        text: axum::extract::ws::Utf8Bytes,
    ) -> Result<(), Closed> {
        let message = match self.decode(text).await {
            Some(Ok(m)) => m,
            Some(Err(e)) => return self.send(&ServerMessage::error(&e)).await,
            None => return self.error("the message could not be decoded").await,
        };
        if self.read_only {
            return self
                .send(&ServerMessage::Error {
                    message: format!(
                        "this session was opened with the observer token: it may watch, not \
                         command (`{}` refused)",
                        message.kind()
                    ),
                    pointer: Some("/type".into()),
                })
                .await;
        }
        let config = &self.state.config;
        match message {
            ClientMessage::Start {
                request,
                time_scale,
                state_every,
            } => {
                if self.live.is_some() {
                    return self
                        .error("a mission is already running in this session; send stop first")
                        .await;
                }
                let limits = Limits {
                    max_cells: config.max_grid_cells,
                };
                let max_obstacles = config.max_obstacles;
                // Setting up (the first plan) has the plan deadline.
                let budget = crate::plan::Budget::unlimited()
                    .with_deadline(std::time::Instant::now(), config.plan_deadline());
                let (store, replica) = (self.state.missions.clone(), self.state.replica.clone());
                let submitted = self.state.compute.submit(move || {
                    let scenario = request.scenario.clone();
                    let resolved = crate::wire::scenarios::resolve(*request)?;
                    resolved.check_live()?;
                    let (setup, location) =
                        resolved
                            .clone()
                            .validate_located(&limits, max_obstacles, &budget)?;
                    let parameters = RunParameters::of(&setup);
                    let map = crate::missions::MapSummary {
                        scenario,
                        grid: crate::wire::GridSummary::located(&setup.grid, &location),
                        resolution_m: setup.resolution_m,
                        start: setup.start,
                        goal: setup.goal,
                    };
                    let sim = Simulation::new_within(setup, &budget)?;
                    let record =
                        LiveRecord::new(store, &replica, resolved, parameters.clone(), map);
                    Ok::<_, crate::wire::RequestError>((parameters, sim, location, record))
                });
                let built = match submitted {
                    Ok(answer) => answer.await,
                    Err(full) => {
                        return self
                            .error(format!("{full}; send start again shortly"))
                            .await
                    }
                };
                let (parameters, sim, location, record) = match built {
                    Ok(Ok(pair)) => pair,
                    Ok(Err(e)) => return self.send(&ServerMessage::error(&e)).await,
                    Err(_) => return self.error("the mission could not be set up").await,
                };
                // The record's copy of the request counts too.
                let bound_bytes = sim.memory_bound_bytes() + record.held_bytes();
                let Some(memory) = self.reserve_bytes(bound_bytes) else {
                    let bound_mib = bound_bytes.div_ceil(1 << 20);
                    let left_mib = self.state.session_memory.available_permits() / 1024;
                    let total_mib = config.session_memory_bytes >> 20;
                    return self
                        .error(format!(
                            "this mission may hold up to {bound_mib} MiB (its map, plan, \
                             trajectory and record), more than the {left_mib} MiB of the server's {total_mib} \
                             MiB for sessions still free; start it on a smaller map or with a \
                             shorter max_time_s, or once other missions have ended"
                        ))
                        .await;
                };
                let grid = crate::wire::GridSummary::of(sim.grid());
                self.send(&ServerMessage::Session {
                    id: self.id.clone(),
                    mission_id: record.info.id.clone(),
                    grid,
                    plan: Box::new(sim.plan().clone()),
                    parameters: Box::new(parameters),
                    time_scale,
                    state_every,
                })
                .await?;
                self.live = Some(Live {
                    memory,
                    location,
                    record,
                    sim,
                    paused: false,
                    time_scale,
                    state_every,
                    events_sent: 0,
                });
                self.on_pool(|live| live.record.start()).await;
                self.last_state_tick = None;
                self.next_tick = Instant::now();
                self.send_state();
                self.flush().await
            }
            _ if self.live.is_none() => self.error("no mission is running; send start first").await,
            ClientMessage::AddObstacle {
                mut obstacle,
                appear_now,
            } => {
                let live = self.live.as_mut().expect("checked above");
                if live.sim.obstacle_count() >= config.max_obstacles {
                    let limit = config.max_obstacles;
                    return self
                        .error(format!(
                            "this session already has {limit} moving obstacles, the limit"
                        ))
                        .await;
                }
                let dt_s = live.sim.sim_params().dt_s;
                let obstacles =
                    live.sim.obstacle_count() + 1 + live.sim.current().cost_in_obstacles();
                if let Err(e) =
                    crate::sim::control::check_cost(live.sim.controller(), obstacles, dt_s)
                {
                    return self.error(format!("this obstacle is refused: {e}")).await;
                }
                if appear_now {
                    obstacle.appear_at_s = live.sim.t_s();
                }
                match live.sim.add_obstacle(obstacle) {
                    Ok(()) => self.flush().await,
                    Err(e) => self.error(e).await,
                }
            }
            ClientMessage::UpdateObstacle { update } => {
                let live = self.live.as_mut().expect("checked above");
                let update = match update.to_sim(&live.location) {
                    Ok(u) => u,
                    Err(e) => return self.send(&ServerMessage::error(&e)).await,
                };
                match live.sim.update_obstacle(update) {
                    Ok(()) => Ok(()),
                    Err(refused) => {
                        let e = crate::wire::RequestError::new(
                            crate::wire::ErrorKind::InvalidOption,
                            if refused.field.is_empty() {
                                String::new()
                            } else {
                                format!("/{}", refused.field)
                            },
                            refused.detail,
                        );
                        self.send(&ServerMessage::error(&e)).await
                    }
                }
            }
            ClientMessage::RemoveObstacle { id } => {
                let live = self.live.as_mut().expect("checked above");
                match live.sim.remove_obstacle(&id) {
                    Ok(()) => self.flush().await,
                    Err(e) => self.error(e).await,
                }
            }
            ClientMessage::AddStatic { cells } => {
                let live = self.live.as_mut().expect("checked above");
                let checked: Result<Vec<_>, _> = cells
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| endpoint(live.sim.grid(), c, &format!("/cells/{i}")))
                    .collect();
                match checked {
                    Ok(cells) => {
                        // A distance field and maybe a replan: compute work.
                        self.on_pool(move |live| live.sim.add_static(cells)).await;
                        self.flush().await
                    }
                    Err(e) => self.send(&ServerMessage::error(&e)).await,
                }
            }
            ClientMessage::SetCurrent { current } => self.set_current(current).await,
            ClientMessage::Pause => {
                self.on_pool(|live| {
                    live.paused = true;
                    live.record.progress(&live.sim, true, true);
                })
                .await;
                Ok(())
            }
            ClientMessage::Resume => {
                self.on_pool(|live| {
                    live.paused = false;
                    live.record.progress(&live.sim, false, true);
                })
                .await;
                self.next_tick = Instant::now();
                Ok(())
            }
            ClientMessage::SetTimeScale { time_scale } => {
                self.live.as_mut().expect("checked above").time_scale = time_scale;
                self.next_tick = Instant::now();
                Ok(())
            }
            ClientMessage::Stop => {
                self.live.as_mut().expect("checked above").sim.stop();
                self.flush().await
            }
        }
    }
}
