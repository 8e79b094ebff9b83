//! Each encounter's COLREG record, measured on the obstacles' true motion
//! as the run goes and judged when it ends (see [`super::colreg`] for the
//! rules and [`super::colreg::ColregRecord`] for the record).

use nalgebra::Vector2;

use super::colreg::{self, Check, ColregRecord, Role};
use super::encounters::{ActiveEncounter, Phase};
use super::vehicle::wrap_angle;
use super::Simulation;

/// A stand-on vessel keeps its route within this cross-track error, m.
pub const STAND_ON_XTE_M: f64 = 1.0;
/// ... and at least this fraction of the speed its route asks for.
pub const STAND_ON_SPEED_FRACTION: f64 = 0.8;

impl Simulation {
    /// Measures each active encounter that started at or after `since_s`
    /// on the true tracks at this tick.
    pub(super) fn observe_encounters(&mut self, since_s: f64) {
        let pos = self.state.position();
        let heading = self.state.heading_rad;
        // Encounters a manoeuvre is flown for, or the route rejoined after one.
        let acting_for: Vec<String> = self
            .active_encounters
            .iter()
            .filter(|a| matches!(a.phase, Phase::Acting(_) | Phase::Resumed))
            .map(|a| a.id.clone())
            .collect();
        let cte = self.tracker.distance_to(pos);
        let (surge, cruise, t) = (self.state.surge_mps, self.cruise_mps, self.t_s);
        // The route's speed as the vehicle can follow it: after a slowdown
        // for a corner it comes back no faster than half the acceleration.
        let ramp_mps = 0.5 * self.vehicle.max_surge_accel_mps2 * self.params.dt_s;
        let radius = self.vehicle.radius_m;
        for a in self
            .active_encounters
            .iter_mut()
            .filter(|a| a.start_s >= since_s)
        {
            let Some(o) = self.obstacles.iter().find(|o| o.id == a.id) else {
                continue;
            };
            if !o.present(t) {
                continue;
            }
            a.last_seen_s = t;
            let at = o.position_at(t);
            let r = at - pos;
            let sep = r.norm() - radius - o.radius_m;
            if sep < a.min_separation_m {
                a.min_separation_m = sep;
                a.cpa_s = t;
                a.port_at_cpa = Vector2::new(heading.cos(), heading.sin()).perp(&r) < 0.0;
            }
            let v = o.velocity_at(t);
            if v.norm() > colreg::UNDERWAY_MPS {
                let dir = v / v.norm();
                let rel = pos - at;
                let side = dir.perp(&rel);
                if let Some(before) = a.line_side {
                    if before * side < 0.0 && dir.dot(&rel) > 0.0 {
                        a.crossed_ahead = true;
                    }
                }
                a.line_side = Some(side);
            }
            a.max_starboard_rad = a
                .max_starboard_rad
                .max(wrap_angle(heading - a.start_heading_rad));
            a.min_surge_mps = a.min_surge_mps.min(surge);
            if a.role.stands_on() && a.triggered_s.is_none() && a.held {
                a.route_mps = cruise.min(a.route_mps + ramp_mps);
                a.max_surge_mps = a.max_surge_mps.max(surge);
                // A slowdown of the vehicle's own, not one its route asks.
                let slow =
                    surge < STAND_ON_SPEED_FRACTION * a.route_mps.min(a.max_surge_mps) - 0.02;
                // Off the route by more than it was at the start.
                if cte > a.start_cte_m.max(0.0) + STAND_ON_XTE_M || slow {
                    let why = if slow {
                        format!("slowed to {surge:.2} m/s at t = {t:.1} s")
                    } else {
                        format!("left the route by {cte:.2} m at t = {t:.1} s")
                    };
                    match acting_for.iter().find(|id| **id != a.id) {
                        // Rule 2: a manoeuvre for another vessel excuses it.
                        Some(other) => {
                            a.held_detail
                                .get_or_insert(format!("{why}, manoeuvring for {other:?}"));
                        }
                        None => {
                            a.held = false;
                            a.held_detail = Some(why);
                        }
                    }
                }
            }
        }
    }

    /// The COLREG report so far: the ended encounters, then those still
    /// active as they stand.
    pub(super) fn colreg_report(&self) -> Vec<ColregRecord> {
        let mut report = self.colreg_records.clone();
        report.extend(
            self.active_encounters
                .iter()
                .map(|a| self.judge(a.clone(), false)),
        );
        report
    }

    /// Closes every encounter still active (the run ended).
    pub(super) fn close_encounters(&mut self) {
        for a in std::mem::take(&mut self.active_encounters) {
            let record = self.judge(a, true);
            self.colreg_records.push(record);
        }
    }

    /// An encounter's record, its checks judged: `ended`, or as it stands.
    pub(super) fn judge(&self, a: ActiveEncounter, ended: bool) -> ColregRecord {
        let mut checks = Vec::new();
        let min_turn = self.params.colreg.min_turn_deg;
        let turned_deg = a.max_starboard_rad.to_degrees();
        let fraction = if a.start_surge_mps > 1e-3 {
            a.min_surge_mps / a.start_surge_mps
        } else {
            1.0
        };
        // A head-on vessel gone (its track ended, or it was removed), or
        // an encounter over, while the range was still closing: it never
        // passed, and there is no side to judge.
        let gone = self
            .obstacles
            .iter()
            .find(|o| o.id == a.id)
            .is_none_or(|o| !o.present(self.t_s));
        let seen = a.min_separation_m.is_finite();
        let not_judged = if !seen {
            // Only its track's estimate was there: a contact kept after its
            // vessel had gone, or reported where none was.
            Some(
                "its vessel was not there during the encounter, only its track: nothing to judge"
                    .into(),
            )
        } else {
            // Closest at its last tick: the range was still closing when it
            // ended, or when its vessel went.
            (a.role == Role::HeadOn && a.cpa_s >= a.last_seen_s - 1e-9).then(|| {
                let t = a.last_seen_s;
                if gone {
                    format!("gone at t = {t:.1} s before the closest approach: no pass to judge")
                } else if ended {
                    format!(
                        "ended at t = {t:.1} s before the closest approach (the risk was \
                         gone, the range still closing): no pass to judge"
                    )
                } else {
                    "not passed yet: the range is still closing".to_string()
                }
            })
        };
        match a.role {
            _ if !seen => {}
            Role::HeadOn if not_judged.is_some() => {}
            Role::HeadOn => checks.push(Check {
                rule: "14".into(),
                passed: a.port_at_cpa,
                detail: format!(
                    "passed {} to port",
                    if a.port_at_cpa { "port" } else { "starboard" }
                ),
            }),
            Role::CrossingGiveWay => {
                checks.push(Check {
                    rule: "15".into(),
                    passed: !a.crossed_ahead,
                    detail: if a.crossed_ahead {
                        "crossed ahead of the vessel given way to".into()
                    } else {
                        "did not cross ahead".into()
                    },
                });
                let plain = turned_deg >= min_turn - 0.5 || fraction <= 0.5 + 0.02;
                checks.push(Check {
                    rule: "16".into(),
                    passed: plain,
                    detail: format!(
                        "turned {turned_deg:.0}° to starboard, slowed to {:.0} % of its speed",
                        100.0 * fraction
                    ),
                });
            }
            Role::CrossingStandOn | Role::BeingOvertaken => checks.push(Check {
                rule: "17".into(),
                passed: a.held,
                detail: match (&a.held_detail, a.triggered_s) {
                    (Some(d), _) if !a.held => format!("did not stand on: {d}"),
                    (Some(d), _) => format!("kept course and speed, but {d}"),
                    (None, Some(t)) => {
                        format!("kept course and speed until acting at t = {t:.1} s")
                    }
                    (None, None) => "kept course and speed".into(),
                },
            }),
            Role::Overtaking => {}
        }
        if seen {
            checks.push(Check {
                rule: "8".into(),
                passed: a.min_separation_m >= 0.0,
                detail: format!(
                    "closest approach {:.2} m surface to surface",
                    a.min_separation_m
                ),
            });
        }
        ColregRecord {
            complied: checks.iter().all(|c| c.passed),
            obstacle_id: a.id,
            role: a.role,
            action: a.action,
            start_s: a.start_s,
            end_s: self.t_s,
            triggered_s: a.triggered_s,
            min_separation_m: seen.then_some(a.min_separation_m),
            cpa_s: seen.then_some(a.cpa_s),
            max_starboard_turn_deg: turned_deg,
            min_speed_fraction: fraction,
            checks,
            not_judged,
        }
    }
}
