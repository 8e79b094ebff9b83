//! Which moving obstacles are threats now, and the side and offset to pass
//! a head-on or overtaken one.

use super::obstacles::{analyse, EncounterKind};
use super::record::EventKind;
use super::Simulation;

/// An encounter being avoided.
#[derive(Debug, Clone)]
pub(super) struct ActiveEncounter {
    pub(super) id: String,
    /// Path offset this encounter asks for (0 for crossings, which the DWA
    /// handles by slowing or steering), m.
    pub(super) offset_m: f64,
}

impl Simulation {
    pub(super) fn update_encounters(&mut self) {
        // Velocities over ground: the vehicle's through the water plus the
        // current it drifts in (obstacles' are given over ground).
        let p_a = self.state.position();
        let (v_a, heading) = (
            self.state.velocity() + self.current.at(p_a),
            self.state.heading_rad,
        );
        let horizon = self.params.encounter_horizon_s;
        let safety = self.controller.safety_distance_m();
        let mut started = Vec::new();
        let mut cleared = Vec::new();
        for o in self.obstacles.iter().filter(|o| o.present(self.t_s)) {
            let e = analyse(p_a, v_a, heading, o.position_at(self.t_s), o.velocity());
            let limit = self.vehicle.radius_m + o.radius_m + safety;
            let threat = e.cpa_distance_m < limit && e.cpa_time_s <= horizon && e.cpa_time_s > 0.0;
            let active = self.active_encounters.iter().any(|a| a.id == o.id);
            // Hysteresis: an encounter ends once the obstacle recedes (or is
            // far off), not as soon as the avoidance makes the miss safe.
            let over =
                e.cpa_time_s <= 0.0 || e.cpa_time_s > horizon || e.cpa_distance_m > 2.0 * limit;
            if threat && !active {
                let offset_m = match e.kind {
                    EncounterKind::Crossing => 0.0,
                    kind => self.avoidance_offset(kind, limit),
                };
                started.push((o.id.clone(), e, offset_m));
            } else if active && over {
                cleared.push(o.id.clone());
            }
        }
        let was_avoiding = !self.active_encounters.is_empty();
        for (id, e, offset_m) in started {
            self.encounters += 1;
            self.active_encounters.push(ActiveEncounter {
                id: id.clone(),
                offset_m,
            });
            let ev = self.event(EventKind::Encounter);
            ev.obstacle_id = Some(id);
            ev.encounter = Some(e);
            if offset_m != 0.0 {
                ev.detail = Some(format!(
                    "passing {:.2} m to {}",
                    offset_m.abs(),
                    if offset_m > 0.0 { "starboard" } else { "port" }
                ));
            }
        }
        self.active_encounters.retain(|a| !cleared.contains(&a.id));
        let avoiding = !self.active_encounters.is_empty();
        if avoiding && !was_avoiding {
            self.event(EventKind::AvoidanceStarted);
        } else if was_avoiding && !avoiding {
            self.event(EventKind::AvoidanceCleared);
        }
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
