//! The contact picture: what the controller knows of each moving obstacle
//! at each tick, from its simulated sensor or a client's track updates,
//! through the contact estimator ([`super::estimate`]).
//!
//! An obstacle without sensing (its own or the run's) is seen as it is,
//! every tick: the constant-velocity form keeps its old behaviour exactly.
//! A sensed obstacle is seen only through the estimate made from its
//! fixes; before its first fix, or once none has come for
//! [`super::estimate::EstimatorParams::drop_after_s`], it is not seen.
//!
//! A client's track update (a session's `update_obstacle`) is a fix too.
//! The simulation knows such a contact only from its reports: from the
//! update on, the obstacle's own motion (what collisions and separations
//! are measured against) is the latest report moved on at the reported
//! velocity, or at the estimated one for a fix without velocity.

use nalgebra::{Point2, Vector2};

use super::control::Contact;
use super::estimate::{Fix, Kalman, Sensing, Sensor};
use super::obstacles::{MovingObstacle, Xy};
use super::Simulation;

/// Updates waiting for the next tick, at most (a paused session's).
pub const MAX_PENDING_UPDATES: usize = 1024;
/// Oldest a track update's `at_s` may be, s before now.
pub const MAX_UPDATE_AGE_S: f64 = 60.0;

/// How the controller learns of one obstacle.
#[derive(Debug, Clone)]
pub(super) struct Tracked {
    sensor: Option<Sensor>,
    filter: Option<Kalman>,
    /// Fed by a client's track updates.
    reported: bool,
}

impl Tracked {
    /// The picture of obstacle number `member` of a run.
    pub(super) fn new(o: &MovingObstacle, member: usize, run: Option<Sensing>) -> Self {
        Self {
            sensor: o
                .sensing
                .or(run)
                .map(|s| Sensor::new(s, member as u64, o.first_s())),
            filter: None,
            reported: false,
        }
    }

    /// A sensor of an obstacle added mid-run fixes it from now on.
    pub(super) fn not_before(&mut self, t_s: f64) {
        if let Some(s) = self.sensor.as_mut() {
            s.next_s = s.next_s.max(t_s);
        }
    }

    fn estimated(&self) -> bool {
        self.sensor.is_some() || self.reported
    }
}

/// A track update from a client: a fix of one contact.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackUpdate {
    pub id: String,
    /// Grid frame, m.
    pub position_m: Point2<f64>,
    /// Grid frame, m/s; `None`: a fix without velocity (a sonar's).
    pub velocity_mps: Option<Vector2<f64>>,
    /// When the fix was taken; `None`: at the next tick.
    pub at_s: Option<f64>,
}

/// Why an update is refused: the field at fault and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UpdateRefused {
    pub field: &'static str,
    pub detail: String,
}

/// An obstacle's contact as clients are told it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactView {
    pub estimate: super::estimate::Estimate,
    /// The safety distance's widening, m.
    pub uncertainty_m: f64,
    pub fixes: u32,
    pub last_fix_s: f64,
    /// Whether the obstacle's motion is the client's reports.
    pub reported: bool,
}

impl Simulation {
    /// Queues a client's track update of a contact; it takes effect at the
    /// next tick, the obstacle keeping its id, its encounter and its history.
    pub fn update_obstacle(&mut self, update: TrackUpdate) -> Result<(), UpdateRefused> {
        let Some(i) = self.obstacles.iter().position(|o| o.id == update.id) else {
            return Err(UpdateRefused {
                field: "id",
                detail: format!("no obstacle with id {:?}", update.id),
            });
        };
        if self.pending_updates.len() >= MAX_PENDING_UPDATES {
            return Err(UpdateRefused {
                field: "",
                detail: format!(
                    "{MAX_PENDING_UPDATES} track updates already wait for the next tick \
                     (the mission is paused?)"
                ),
            });
        }
        let now = self.t_s;
        if let Some(at) = update.at_s {
            let last = self
                .pending_updates
                .iter()
                .filter(|u| u.id == update.id)
                .filter_map(|u| u.at_s)
                .chain(
                    self.tracked[i]
                        .filter
                        .as_ref()
                        .filter(|_| self.tracked[i].reported)
                        .map(Kalman::last_fix_s),
                )
                .fold(f64::NEG_INFINITY, f64::max);
            let refused = if !at.is_finite() || at > now + 1e-9 {
                Some(format!("at_s {at} is after the mission's time {now} s: a fix cannot come from the future"))
            } else if at < now - MAX_UPDATE_AGE_S {
                Some(format!(
                    "at_s {at} is more than {MAX_UPDATE_AGE_S} s before the mission's time {now} s"
                ))
            } else if at < last {
                Some(format!(
                    "at_s {at} is before this contact's last update at {last} s: updates come in time order"
                ))
            } else {
                None
            };
            if let Some(detail) = refused {
                return Err(UpdateRefused {
                    field: "at_s",
                    detail,
                });
            }
        }
        self.pending_updates.push(update);
        Ok(())
    }

    /// Applies the track updates queued since the last tick.
    pub(super) fn apply_updates(&mut self) {
        let params = self.params.estimator;
        for u in std::mem::take(&mut self.pending_updates) {
            let Some(i) = self.obstacles.iter().position(|o| o.id == u.id) else {
                continue; // removed since
            };
            let at = u.at_s.unwrap_or(self.t_s).min(self.t_s);
            let fix = Fix {
                t_s: at,
                position_m: u.position_m,
                position_sigma_m: params.position_sigma_m,
                velocity: u.velocity_mps.map(|v| (v, params.velocity_sigma_mps)),
            };
            let (o, tr) = (&mut self.obstacles[i], &mut self.tracked[i]);
            match tr.filter.as_mut().filter(|_| tr.reported) {
                Some(k) => {
                    k.update(&fix, &params);
                }
                None => {
                    // The first report: what was known of it (its given
                    // motion, or its sensor's estimate) is the prior velocity.
                    let prior = match &tr.filter {
                        Some(k) => k.estimate(at, &params).velocity_mps,
                        None => o.velocity_at(at),
                    };
                    tr.filter = Some(Kalman::start(&fix, prior, params.initial_speed_sigma_mps));
                }
            }
            tr.reported = true;
            tr.sensor = None;
            let k = tr.filter.as_ref().expect("just set");
            let v = u
                .velocity_mps
                .unwrap_or_else(|| k.estimate(at, &params).velocity_mps);
            o.track.clear();
            o.hold_at_end = false;
            o.position_m = Xy::from(u.position_m);
            o.velocity_mps = Xy::from(v);
            o.appear_at_s = at;
        }
    }

    /// Takes the sensors' fixes due by now and makes this tick's contacts.
    pub(super) fn refresh_contacts(&mut self) {
        let t = self.t_s;
        let params = self.params.estimator;
        self.contacts.clear();
        for (i, (o, tr)) in self.obstacles.iter().zip(&mut self.tracked).enumerate() {
            if let Some(sensor) = tr.sensor.as_mut() {
                while sensor.next_s <= t + 1e-9 {
                    let at = sensor.next_s;
                    if !o.present(at) {
                        // Nothing there to see.
                        sensor.next_s += sensor.sensing.period_s;
                        continue;
                    }
                    if let Some(fix) = sensor.fix(o.position_at(at), o.velocity_at(at)) {
                        match tr.filter.as_mut() {
                            Some(k) => {
                                k.update(&fix, &params);
                            }
                            None => {
                                tr.filter = Some(Kalman::start(
                                    &fix,
                                    Vector2::zeros(),
                                    params.initial_speed_sigma_mps,
                                ))
                            }
                        }
                    }
                }
            }
            let contact = if tr.estimated() {
                let Some(k) = tr.filter.as_ref() else {
                    continue;
                };
                if t - k.last_fix_s() > params.drop_after_s {
                    continue;
                }
                let e = k.estimate(t, &params);
                Contact {
                    obstacle: i,
                    position_m: e.position_m,
                    velocity_mps: e.velocity_mps,
                    radius_m: o.radius_m,
                    uncertainty_m: params.widening_m(&e),
                    speed_doubt_mps: if k.velocity_known() {
                        0.0
                    } else {
                        params.unknown_speed_mps()
                    },
                    appear_at_s: t,
                    keep_course: false,
                    passing: false,
                }
            } else if o.track.is_empty() {
                // Known, and known ahead of its appearance.
                Contact {
                    obstacle: i,
                    position_m: o.position_at(t),
                    velocity_mps: o.velocity(),
                    radius_m: o.radius_m,
                    uncertainty_m: 0.0,
                    speed_doubt_mps: 0.0,
                    appear_at_s: o.appear_at_s,
                    keep_course: false,
                    passing: false,
                }
            } else if o.present(t) {
                // Known as it is now, never its track ahead.
                Contact {
                    obstacle: i,
                    position_m: o.position_at(t),
                    velocity_mps: o.velocity_at(t),
                    radius_m: o.radius_m,
                    uncertainty_m: 0.0,
                    speed_doubt_mps: 0.0,
                    appear_at_s: t,
                    keep_course: false,
                    passing: false,
                }
            } else {
                continue;
            };
            self.contacts.push(contact);
        }
    }

    /// The estimated contact of obstacle `i`, if it is estimated and seen now.
    pub fn contact_view(&self, i: usize) -> Option<ContactView> {
        let tr = self.tracked.get(i)?;
        if !tr.estimated() {
            return None;
        }
        let k = tr.filter.as_ref()?;
        let params = &self.params.estimator;
        if self.t_s - k.last_fix_s() > params.drop_after_s {
            return None;
        }
        let estimate = k.estimate(self.t_s, params);
        Some(ContactView {
            estimate,
            uncertainty_m: params.widening_m(&estimate),
            fixes: k.fixes,
            last_fix_s: k.last_fix_s(),
            reported: tr.reported,
        })
    }
}
