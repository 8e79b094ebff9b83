//! Which contacts are threats now, their COLREG roles and the manoeuvres
//! those call for (see [`super::colreg`]). Threats are found on the
//! contacts (what the controller knows); `judge` measures each encounter
//! on the obstacles' true motion (what happened).
//!
//! Long because the encounter's life (its start and role, the stand-on
//! trigger, a manoeuvre reached, renewed and ended, the room a manoeuvre
//! needs among the static obstacles) is one state machine over the
//! simulation's contacts.

use nalgebra::Vector2;

use super::colreg::{
    self, can_resume, choose, classify, Action, Choice, Manoeuvre, Motion, Role, Trigger,
};
use super::control::Contact;
use super::obstacles::{analyse, EncounterKind};
use super::record::EventKind;
use super::vehicle::wrap_angle;
use super::Simulation;

/// A manoeuvre is renewed at most this often, s.
const RENEW_AFTER_S: f64 = 2.0;
/// A manoeuvre's course must keep this beyond the hull and the static
/// margin from blocked cells, m ...
const ROOM_MARGIN_M: f64 = 0.2;
/// ... until this long after the closest approach ...
const ROOM_AFTER_S: f64 = 2.0;
/// ... but no farther than this, m, checked this often, m.
const ROOM_MAX_M: f64 = 12.0;
const ROOM_STEP_M: f64 = 0.5;
/// An encounter ends once it has been over this long, s.
const END_AFTER_S: f64 = 1.0;
/// A manoeuvre's course counts as reached within this, rad (2°).
const REACHED_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// Where an encounter stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Phase {
    /// Keeping course and speed (a stand-on vessel before its trigger).
    Standing,
    /// Flying a manoeuvre.
    Acting(Choice),
    /// Back on the route, the contact not yet past.
    Resumed,
    /// Passing on a route offset, or left to the DWA (COLREG off).
    Passing,
}

/// An encounter being avoided, and its record so far.
#[derive(Debug, Clone)]
pub(super) struct ActiveEncounter {
    pub(super) id: String,
    /// Path offset this encounter asks for (overtaking), m.
    pub(super) offset_m: f64,
    pub(super) role: Role,
    pub(super) phase: Phase,
    pub(super) action: Action,
    /// The centre distance a manoeuvre must keep from it, m.
    pub(super) need_m: f64,
    /// Whether the manoeuvre's course (or speed) was reached.
    pub(super) reached: bool,
    /// When its phase or action last changed (or, back on the route, a
    /// fresh manoeuvre was last tried for it), s.
    pub(super) changed_s: f64,
    pub(super) start_s: f64,
    pub(super) start_heading_rad: f64,
    pub(super) start_surge_mps: f64,
    pub(super) triggered_s: Option<f64>,
    pub(super) min_separation_m: f64,
    pub(super) cpa_s: f64,
    pub(super) port_at_cpa: bool,
    /// The last tick its vessel was there, s.
    pub(super) last_seen_s: f64,
    pub(super) crossed_ahead: bool,
    /// Our signed side of its course line at the last tick.
    pub(super) line_side: Option<f64>,
    pub(super) max_starboard_rad: f64,
    pub(super) min_surge_mps: f64,
    /// The route's speed as the vehicle can follow it, m/s.
    pub(super) route_mps: f64,
    /// Fastest since the start, m/s.
    pub(super) max_surge_mps: f64,
    /// Cross-track error at the start, m.
    pub(super) start_cte_m: f64,
    /// Whether course and speed were kept until the trigger (stand-on).
    pub(super) held: bool,
    /// Why not, or what excused it.
    pub(super) held_detail: Option<String>,
    /// Since when it has been over (receding, or far off), s.
    pub(super) over_since_s: Option<f64>,
}

impl Simulation {
    /// Our motion over ground now, and our course.
    fn own_motion(&self) -> (Motion, f64) {
        let p = self.state.position();
        let own = Motion {
            position: p,
            velocity: self.state.velocity() + self.current.at(p),
        };
        let course = own.course_rad(self.state.heading_rad);
        (own, course)
    }

    /// Our motion if we resumed the route now: towards its look-ahead at
    /// the route's speed.
    fn resume_motion(&self) -> Motion {
        let p = self.state.position();
        let to = self.tracker.lookahead(2.0) - p;
        let dir = if to.norm() > 1e-6 {
            to / to.norm()
        } else {
            Vector2::new(self.state.heading_rad.cos(), self.state.heading_rad.sin())
        };
        Motion {
            position: p,
            velocity: dir * self.cruise_mps.max(0.5 * self.vehicle.max_surge_mps),
        }
    }

    fn contact_motion(c: &Contact) -> Motion {
        Motion {
            position: c.position_m,
            velocity: c.velocity_mps,
        }
    }

    /// The centre distance under which a contact's closest approach is a
    /// risk of collision: both hulls, the controller's safety distance and
    /// the estimate's widening, m.
    fn risk_limit_m(&self, c: &Contact) -> f64 {
        self.vehicle.radius_m + c.radius_m + self.controller.safety_distance_m() + c.uncertainty_m
    }

    /// The centre distance a manoeuvre must keep from a contact: its risk
    /// distance and the pass margin, m.
    fn pass_need_m(&self, c: &Contact) -> f64 {
        self.risk_limit_m(c) + self.params.colreg.pass_margin_m
    }

    pub(super) fn update_encounters(&mut self) {
        let (own, course) = self.own_motion();
        let horizon = self.params.encounter_horizon_s;
        let colreg = self.params.colreg;
        let mut started = Vec::new();
        let mut cleared = Vec::new();
        let mut ending = Vec::new();
        let seen: Vec<Contact> = self
            .contacts
            .iter()
            .filter(|c| c.appear_at_s <= self.t_s)
            .copied()
            .collect();
        for c in &seen {
            let id = &self.obstacles[c.obstacle].id;
            let e = analyse(
                own.position,
                own.velocity,
                self.state.heading_rad,
                c.position_m,
                c.velocity_mps,
            );
            let limit = self.risk_limit_m(c);
            let threat = colreg::risk(e.cpa_distance_m, e.cpa_time_s, limit, horizon);
            let current = self.active_encounters.iter().find(|a| &a.id == id);
            let active = current.is_some();
            // Hysteresis: an encounter ends once the obstacle recedes (or is
            // far off), not as soon as the avoidance makes the miss safe;
            // one a COLREG manoeuvre is flown for, only once it recedes.
            let manoeuvred =
                current.is_some_and(|a| matches!(a.phase, Phase::Acting(_) | Phase::Resumed));
            let over = e.cpa_time_s <= 0.0
                || e.cpa_time_s > if manoeuvred { 2.0 * horizon } else { horizon }
                || (!manoeuvred && e.cpa_distance_m > 2.0 * limit);
            if threat && !active {
                started.push((c.obstacle, *c, e, limit));
            } else if active {
                ending.push((id.clone(), over));
            }
        }
        // An encounter ends once it has been over for END_AFTER_S: a
        // closest approach whose time flips about zero (a vehicle slowed
        // right down, a noisy track) keeps one encounter, not a new one
        // every few ticks.
        for (id, over) in ending {
            let Some(a) = self.active_encounters.iter_mut().find(|a| a.id == id) else {
                continue;
            };
            if !over {
                a.over_since_s = None;
            } else if self.t_s - *a.over_since_s.get_or_insert(self.t_s) >= END_AFTER_S - 1e-9 {
                cleared.push(id);
            }
        }
        // Encounters whose contact is no longer seen (removed, gone, dropped).
        for a in &self.active_encounters {
            let still = seen.iter().any(|c| self.obstacles[c.obstacle].id == a.id);
            if !still && !cleared.contains(&a.id) {
                cleared.push(a.id.clone());
            }
        }
        let was_avoiding = !self.active_encounters.is_empty();
        let any_started = !started.is_empty();
        for (i, c, e, limit) in started {
            let contact = Self::contact_motion(&c);
            let role = classify(&own, course, &contact);
            let need_m = self.pass_need_m(&c);
            let trigger = Trigger {
                cpa_m: e.cpa_distance_m,
                tcpa_s: e.cpa_time_s,
                range_m: (c.position_m - own.position).norm(),
                bearing_deg: colreg::relative_bearing_rad(&own, course, c.position_m).to_degrees(),
            };
            let (phase, action, offset_m, detail) = if !colreg.enabled {
                let offset_m = match e.kind {
                    EncounterKind::Crossing => 0.0,
                    kind => self.avoidance_offset(kind, limit),
                };
                (Phase::Passing, Action::PassOffset, offset_m, None)
            } else {
                match role {
                    Role::HeadOn | Role::CrossingGiveWay => {
                        match self.choose(role, &c, need_m) {
                            Some(choice) => (
                                Phase::Acting(choice),
                                choice.action,
                                0.0,
                                Some(describe(&choice)),
                            ),
                            // No room to turn: the paper's offset for a
                            // head-on vessel, the DWA for a crossing one.
                            // (Rule 9), and half speed to let it by.
                            None if role == Role::HeadOn => {
                                let half = Choice {
                                    action: Action::PassOffset,
                                    manoeuvre: Manoeuvre {
                                        course_rad: None,
                                        speed_mps: Some(0.5 * self.state.surge_mps),
                                    },
                                    predicted_cpa_m: e.cpa_distance_m,
                                    compliant: false,
                                    turn_deg: 0.0,
                                };
                                (
                                    Phase::Acting(half),
                                    Action::PassOffset,
                                    self.head_on_offset(&c, limit),
                                    None,
                                )
                            }
                            None => (
                                Phase::Passing,
                                Action::Avoid,
                                0.0,
                                Some("no room for the rule's manoeuvre: avoiding".into()),
                            ),
                        }
                    }
                    Role::CrossingStandOn | Role::BeingOvertaken => (
                        Phase::Standing,
                        Action::StandOn,
                        0.0,
                        Some("standing on: keeping course and speed".to_string()),
                    ),
                    Role::Overtaking => {
                        let offset_m = self.avoidance_offset(EncounterKind::Overtaking, limit);
                        (Phase::Passing, Action::PassOffset, offset_m, None)
                    }
                }
            };
            let detail = detail.or_else(|| {
                (offset_m != 0.0).then(|| {
                    format!(
                        "passing {:.2} m to {}",
                        offset_m.abs(),
                        if offset_m > 0.0 { "starboard" } else { "port" }
                    )
                })
            });
            let id = self.obstacles[i].id.clone();
            self.encounters += 1;
            self.active_encounters.push(ActiveEncounter {
                id: id.clone(),
                offset_m,
                role,
                phase,
                action,
                need_m,
                reached: false,
                changed_s: self.t_s,
                start_s: self.t_s,
                start_heading_rad: self.state.heading_rad,
                // A vehicle still speeding up compares with the route's speed.
                start_surge_mps: self.state.surge_mps.max(self.cruise_mps),
                triggered_s: None,
                min_separation_m: f64::INFINITY,
                cpa_s: self.t_s,
                port_at_cpa: false,
                last_seen_s: self.t_s,
                crossed_ahead: false,
                line_side: None,
                max_starboard_rad: 0.0,
                min_surge_mps: self.state.surge_mps,
                route_mps: self.state.surge_mps,
                max_surge_mps: self.state.surge_mps,
                start_cte_m: self.tracker.distance_to(own.position),
                held: true,
                held_detail: None,
                over_since_s: None,
            });
            let ev = self.event(EventKind::Encounter);
            ev.obstacle_id = Some(id);
            ev.encounter = Some(e);
            ev.role = Some(role);
            ev.action = Some(action);
            ev.trigger = Some(trigger);
            ev.detail = detail;
        }
        if any_started {
            // Measured from their first tick.
            self.observe_encounters(self.t_s);
        }
        for id in &cleared {
            if let Some(k) = self.active_encounters.iter().position(|a| &a.id == id) {
                let a = self.active_encounters.remove(k);
                let record = self.judge(a, true);
                self.colreg_records.push(record);
            }
        }
        if colreg.enabled {
            self.advance_phases(&seen);
        }
        let avoiding = !self.active_encounters.is_empty();
        if avoiding && !was_avoiding {
            self.event(EventKind::AvoidanceStarted);
        } else if was_avoiding && !avoiding {
            self.event(EventKind::AvoidanceCleared);
        }
    }

    /// The role's manoeuvre, among those with room (see [`colreg::choose`]).
    fn choose(&self, role: Role, c: &Contact, need_m: f64) -> Option<Choice> {
        let s = self.situation(c, need_m);
        let (_, tcpa) = colreg::cpa(&s.own, &s.contact);
        let keep_m = self.vehicle.radius_m + self.controller.static_margin_m() + ROOM_MARGIN_M;
        let room = |course: f64, speed: f64| {
            // The course, flown until well past the closest approach.
            let reach = (speed * (tcpa + ROOM_AFTER_S)).clamp(0.0, ROOM_MAX_M);
            let dir = Vector2::new(course.cos(), course.sin());
            let steps = (reach / ROOM_STEP_M).ceil() as usize;
            (1..=steps).all(|k| {
                let p = s.own.position + dir * (reach * k as f64 / steps as f64);
                self.field.clearance_m(p) >= keep_m
            })
        };
        choose(role, &s, &self.params.colreg, &room)
    }

    fn situation(&self, c: &Contact, need_m: f64) -> colreg::Situation {
        let (own, course) = self.own_motion();
        colreg::Situation {
            own,
            course_rad: course,
            cruise_mps: self.vehicle.max_surge_mps,
            speed_mps: self.state.surge_mps,
            contact: Self::contact_motion(c),
            need_m,
            others: self
                .contacts
                .iter()
                .filter(|o| o.obstacle != c.obstacle && o.appear_at_s <= self.t_s)
                .map(|o| (Self::contact_motion(o), self.pass_need_m(o)))
                .collect(),
        }
    }

    /// Whether resuming the route (`resume`) makes no other contact than
    /// `except` a threat that holding the present motion (`own`) does not:
    /// a manoeuvre does not end by turning into another vessel's way.
    fn resume_threatens_none(
        &self,
        own: &Motion,
        resume: &Motion,
        except: usize,
        seen: &[Contact],
    ) -> bool {
        let horizon = self.params.encounter_horizon_s;
        seen.iter().filter(|o| o.obstacle != except).all(|o| {
            let m = Self::contact_motion(o);
            let limit = self.risk_limit_m(o);
            let threat = |us: &Motion| {
                let (d, t) = colreg::cpa(us, &m);
                colreg::risk(d, t, limit, horizon)
            };
            !threat(resume) || threat(own)
        })
    }

    /// Stand-on triggers, manoeuvres reached, renewed or ended.
    fn advance_phases(&mut self, seen: &[Contact]) {
        let (own, course) = self.own_motion();
        let resume = self.resume_motion();
        let colreg = self.params.colreg;
        for k in 0..self.active_encounters.len() {
            let a = &self.active_encounters[k];
            let Some(c) = seen
                .iter()
                .find(|c| self.obstacles[c.obstacle].id == a.id)
                .copied()
            else {
                continue;
            };
            let contact = Self::contact_motion(&c);
            let (role, need_m, changed_s) = (a.role, a.need_m, a.changed_s);
            let limit = self.risk_limit_m(&c);
            let mut note: Option<(Action, Trigger, String)> = None;
            let trigger_now = |d: f64, t: f64| Trigger {
                cpa_m: d,
                tcpa_s: t,
                range_m: (c.position_m - own.position).norm(),
                bearing_deg: colreg::relative_bearing_rad(&own, course, c.position_m).to_degrees(),
            };
            let phase = match a.phase {
                Phase::Standing => {
                    match colreg::stand_on_triggered(&own, &contact, limit, &colreg) {
                        Some((d, t)) => {
                            let why = format!(
                                "the other vessel's action is not enough (closest approach \
                                 {d:.2} m in {t:.1} s)"
                            );
                            match self.choose(role, &c, need_m) {
                                Some(choice) => {
                                    note = Some((
                                        choice.action,
                                        trigger_now(d, t),
                                        format!("{why}: {}", describe(&choice)),
                                    ));
                                    Phase::Acting(choice)
                                }
                                None => {
                                    note = Some((
                                        Action::Avoid,
                                        trigger_now(d, t),
                                        format!("{why}: no room for a manoeuvre, avoiding"),
                                    ));
                                    Phase::Passing
                                }
                            }
                        }
                        None => Phase::Standing,
                    }
                }
                Phase::Acting(choice) => {
                    let reached = a.reached
                        || match (choice.manoeuvre.course_rad, choice.manoeuvre.speed_mps) {
                            (Some(c), _) => {
                                wrap_angle(c - self.state.heading_rad).abs() <= REACHED_RAD
                            }
                            (None, Some(u)) => self.state.surge_mps <= u + 0.01,
                            (None, None) => true,
                        };
                    self.active_encounters[k].reached = reached;
                    if reached
                        && can_resume(role, &own, &resume, &contact, need_m)
                        && self.resume_threatens_none(&own, &resume, c.obstacle, seen)
                    {
                        let (d, t) = colreg::cpa(&resume, &contact);
                        note = Some((
                            choice.action,
                            trigger_now(d, t),
                            "clear: resuming the route".to_string(),
                        ));
                        Phase::Resumed
                    } else {
                        // Renewed when the contact's estimate makes it fall short.
                        let flying = Motion {
                            position: own.position,
                            velocity: match choice.manoeuvre.course_rad {
                                Some(h) => {
                                    Vector2::new(h.cos(), h.sin())
                                        * choice
                                            .manoeuvre
                                            .speed_mps
                                            .unwrap_or(self.vehicle.max_surge_mps)
                                }
                                None => {
                                    own.velocity
                                        .try_normalize(1e-9)
                                        .unwrap_or_else(Vector2::zeros)
                                        * choice.manoeuvre.speed_mps.unwrap_or(0.0)
                                }
                            },
                        };
                        let (d, _) = colreg::cpa(&flying, &contact);
                        let due = self.t_s - changed_s >= RENEW_AFTER_S - 1e-9;
                        let renewed = (d < limit && due)
                            .then(|| self.choose(role, &c, need_m))
                            .flatten();
                        if let Some(mut renewed) = renewed {
                            if renewed.action == choice.action
                                && renewed.manoeuvre == choice.manoeuvre
                            {
                                Phase::Acting(choice)
                            } else {
                                renewed.turn_deg = renewed.turn_deg.max(choice.turn_deg);
                                self.active_encounters[k].reached = false;
                                let (d2, t2) = colreg::cpa(&own, &contact);
                                note = Some((
                                    renewed.action,
                                    trigger_now(d2, t2),
                                    format!("renewed: {}", describe(&renewed)),
                                ));
                                Phase::Acting(renewed)
                            }
                        } else {
                            Phase::Acting(choice)
                        }
                    }
                }
                // Back on the route, the contact is a threat again (it
                // turned, or its estimate moved): the rule's manoeuvre,
                // chosen afresh, if one meets the rule and the distance
                // (else the DWA's avoidance goes on).
                Phase::Resumed => {
                    let (d, t) = colreg::cpa(&own, &contact);
                    let due = self.t_s - changed_s >= RENEW_AFTER_S - 1e-9;
                    let threat = matches!(role, Role::HeadOn | Role::CrossingGiveWay)
                        && colreg::risk(d, t, limit, self.params.encounter_horizon_s);
                    match (threat && due)
                        .then(|| self.choose(role, &c, need_m))
                        .flatten()
                        .filter(|choice| choice.compliant)
                    {
                        Some(choice) => {
                            self.active_encounters[k].reached = false;
                            note = Some((
                                choice.action,
                                trigger_now(d, t),
                                format!("a threat again: {}", describe(&choice)),
                            ));
                            Phase::Acting(choice)
                        }
                        None => {
                            // Tried: the next try in RENEW_AFTER_S.
                            if threat && due {
                                self.active_encounters[k].changed_s = self.t_s;
                            }
                            Phase::Resumed
                        }
                    }
                }
                other => other,
            };
            let a = &mut self.active_encounters[k];
            a.phase = phase;
            if let Some((action, trigger, detail)) = note {
                a.changed_s = self.t_s;
                if a.role.stands_on() && a.triggered_s.is_none() {
                    a.triggered_s = Some(self.t_s);
                }
                a.action = action;
                let id = a.id.clone();
                let ev = self.event(EventKind::ColregAction);
                ev.obstacle_id = Some(id);
                ev.role = Some(role);
                ev.action = Some(action);
                ev.trigger = Some(trigger);
                ev.detail = Some(detail);
            }
        }
    }

    /// Whether a COLREG manoeuvre is being flown.
    pub(super) fn acting(&self) -> bool {
        self.active_encounters
            .iter()
            .any(|a| matches!(a.phase, Phase::Acting(_)))
    }

    /// Marks the contacts the vehicle stands on for: the controller does
    /// not score their clearance (Rule 17: course and speed are kept), but
    /// still never admits a command that meets one. And those a rule's
    /// manoeuvre is flown to pass, chosen as meeting the rule and the
    /// distance: a stop in their way is not the way out, flying on is (a
    /// head-on turn to starboard crosses the other's line ahead of it, and
    /// a stop there would wait for it).
    pub(super) fn mark_contacts(&mut self) {
        for c in &mut self.contacts {
            let id = &self.obstacles[c.obstacle].id;
            let phase = self
                .active_encounters
                .iter()
                .find(|a| &a.id == id)
                .map(|a| a.phase);
            c.keep_course = phase == Some(Phase::Standing);
            c.passing = matches!(phase, Some(Phase::Acting(choice)) if choice.compliant);
        }
    }

    /// The manoeuvre to fly now: the most urgent one being flown.
    pub(super) fn manoeuvre(&self) -> Option<Manoeuvre> {
        let mut speed: Option<f64> = None;
        let mut course = None;
        for a in &self.active_encounters {
            if let Phase::Acting(c) = a.phase {
                if let Some(u) = c.manoeuvre.speed_mps {
                    speed = Some(speed.map_or(u, |s: f64| s.min(u)));
                }
                // The largest turn wins: it clears the others' needs too, as a rule.
                if let Some(h) = c.manoeuvre.course_rad {
                    let turn = c.turn_deg.abs();
                    if course.is_none_or(|(t, _)| turn > t) {
                        course = Some((turn, h));
                    }
                }
            }
        }
        (speed.is_some() || course.is_some()).then_some(Manoeuvre {
            course_rad: course.map(|(_, h)| h),
            speed_mps: speed,
        })
    }

    /// A head-on vessel with no room to turn for (Rule 9: keep to the
    /// starboard side of a narrow channel): the route shifted to
    /// starboard far enough to pass it port to port, or as far as the
    /// room allows; never to port.
    fn head_on_offset(&self, c: &Contact, limit_m: f64) -> f64 {
        let (own, _) = self.own_motion();
        let (_, tcpa) = colreg::cpa(&own, &Self::contact_motion(c));
        let s = self.tracker.progress_m() + own.velocity.norm() * tcpa;
        let (p, n) = (self.tracker.point_at(s), self.tracker.normal_at(s));
        // Where its track passes our route then, positive to starboard.
        let lateral = n.dot(&(c.position_at(self.t_s, self.t_s + tcpa) - p));
        let wanted = (lateral + limit_m + 0.3).max(0.0);
        let keep = self.vehicle.radius_m + self.controller.static_margin_m() + ROOM_MARGIN_M;
        let probe = self.tracker.progress_m() + 3.0;
        let (q, m) = (self.tracker.point_at(probe), self.tracker.normal_at(probe));
        let fits = |o: f64| {
            self.field.clearance_m(q + m * o) >= keep && self.field.clearance_m(p + n * o) >= keep
        };
        (0..=20)
            .map(|k| wanted * f64::from(20 - k) / 20.0)
            .find(|&o| fits(o))
            .unwrap_or(0.0)
    }

    /// The side to pass a head-on or overtaken obstacle: starboard for
    /// head-on (as ships do) unless that side is blocked; for overtaking the
    /// side with more room a few metres ahead.
    pub(super) fn avoidance_offset(&self, kind: EncounterKind, limit_m: f64) -> f64 {
        // Abreast, the surface gap is then the safety distance plus 0.3 m.
        let offset = limit_m + 0.3;
        let s = self.tracker.progress_m() + 3.0;
        let (p, n) = (self.tracker.point_at(s), self.tracker.normal_at(s));
        let room = |side: f64| self.field.clearance_m(p + n * (offset * side));
        let (starboard, port) = (room(1.0), room(-1.0));
        let side = match kind {
            EncounterKind::HeadOn if starboard > self.vehicle.radius_m || starboard >= port => 1.0,
            EncounterKind::HeadOn => -1.0,
            _ if starboard >= port => 1.0,
            _ => -1.0,
        };
        side * offset
    }
}

/// An action in words, for events.
fn describe(c: &Choice) -> String {
    let how = match (c.action, c.manoeuvre.speed_mps) {
        (Action::TurnStarboard, _) => format!("turning {:.0}° to starboard", c.turn_deg),
        (Action::TurnPort, _) => format!("turning {:.0}° to port", -c.turn_deg),
        (Action::Slow, Some(u)) if u <= 1e-9 => "stopping".to_string(),
        (Action::Slow, Some(u)) => format!("slowing to {u:.2} m/s"),
        (action, _) => format!("{action:?}"),
    };
    if c.compliant {
        format!("{how}, to pass {:.2} m clear", c.predicted_cpa_m)
    } else {
        format!(
            "{how}: no manoeuvre tried meets the rule and the pass distance; this one passes {:.2} m",
            c.predicted_cpa_m
        )
    }
}
