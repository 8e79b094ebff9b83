//! COLREG roles and actions (Rules 13–17): how an encounter is classified
//! from its geometry, the manoeuvre each role calls for, and the record
//! that judges, after the fact, whether the vehicle complied.
//!
//! Angles are in the simulation's grid frame (y down the rows), where a
//! heading that grows turns to starboard. A relative bearing is positive
//! to starboard.
//!
//! - **Classification**, once, when the encounter begins (Rule 13(d): a
//!   role does not change as the geometry does). `β` is the contact's
//!   bearing from our course, `α` ours from its course:
//!   - `head_on` (Rule 14): each is within [`HEAD_ON_DEG`] of the other's bow;
//!   - `overtaking` (Rule 13): we come up from more than 22.5° abaft its
//!     beam (`|α| > 112.5°`), or it has no way on (under
//!     [`UNDERWAY_MPS`]) and is kept clear of the same way;
//!   - `being_overtaken`: it comes up from more than 22.5° abaft our beam;
//!   - `crossing_give_way` (Rule 15): otherwise, with it on our starboard side;
//!   - `crossing_stand_on` (Rule 17): otherwise, with it on our port side.
//! - **Actions** (Rules 8, 14–17):
//!   - head-on: a turn to starboard of at least [`ColregParams::min_turn_deg`]
//!     that passes port to port with the pass distance; where none has
//!     room among the static obstacles, a smaller one (down to
//!     [`HEAD_ON_NARROW_DEG`]), else the route shifted to starboard as far
//!     as there is room (Rule 9);
//!   - give-way: a starboard turn of at least `min_turn_deg`, or else a
//!     slowdown (a stop first, then to a quarter or half of the speed:
//!     the plainest first), whose straight course passes the
//!     pass distance clear and never crosses ahead of the contact (its
//!     course line is crossed, if at all, after it has passed);
//!   - stand-on and being overtaken: course and speed are kept (the route
//!     is followed as planned) until the contact's action is plainly not
//!     enough: its closest approach on present courses is under the
//!     safety distance and comes within [`ColregParams::stand_on_tcpa_s`]
//!     (Rule 17(a)(ii)); then the vehicle acts on its own, a crossing
//!     stand-on never turning to port (Rule 17(c));
//!   - overtaking: the vehicle keeps out of the way, passing on the side
//!     with more room (the path offset of the paper's overtaking case).
//!   - A manoeuvre is held until resuming the route is clear: the route's
//!     course passes the pass distance clear and does not cross ahead of
//!     a vessel given way to, or the contact draws away.
//!
//! Long because every rule's geometry (roles, crossing ahead, port to
//! port, the stand-on trigger, the choice of a manoeuvre) is here with
//! its tests, so that the rules can be read in one place.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use super::obstacles::analyse;
use super::vehicle::wrap_angle;

/// Each vessel within this of the other's bow is head-on, degrees.
pub const HEAD_ON_DEG: f64 = 15.0;
/// More than 22.5° abaft the beam: the overtaking sector's edge, degrees.
pub const ABAFT_DEG: f64 = 112.5;
/// Smallest turn tried for a head-on vessel where a larger one has no
/// room, degrees.
pub const HEAD_ON_NARROW_DEG: f64 = 10.0;
/// Degrees a give-way or head-on turn is aimed past the minimum.
pub const TURN_SPARE_DEG: f64 = 5.0;
/// A contact slower than this has no course to classify by, m/s.
pub const UNDERWAY_MPS: f64 = 0.05;

/// A vessel's role in an encounter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    HeadOn,
    /// We overtake it.
    Overtaking,
    BeingOvertaken,
    /// It is on our starboard side: we give way.
    CrossingGiveWay,
    /// It is on our port side: we stand on.
    CrossingStandOn,
}

impl Role {
    pub const ALL: [Role; 5] = [
        Role::HeadOn,
        Role::Overtaking,
        Role::BeingOvertaken,
        Role::CrossingGiveWay,
        Role::CrossingStandOn,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Role::HeadOn => "head_on",
            Role::Overtaking => "overtaking",
            Role::BeingOvertaken => "being_overtaken",
            Role::CrossingGiveWay => "crossing_give_way",
            Role::CrossingStandOn => "crossing_stand_on",
        }
    }

    /// Whether the vehicle keeps its course and speed at first.
    pub fn stands_on(self) -> bool {
        matches!(self, Role::CrossingStandOn | Role::BeingOvertaken)
    }
}

/// What the vehicle did about an encounter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Turned to starboard onto a new course.
    TurnStarboard,
    /// Turned to port onto a new course (only when being overtaken).
    TurnPort,
    /// Slowed down (or stopped) on its course.
    Slow,
    /// Kept its course and speed.
    StandOn,
    /// Passed on the route shifted to one side (overtaking, or a head-on
    /// encounter with no room to turn).
    PassOffset,
    /// Left to the DWA's avoidance: no manoeuvre of the rule had room
    /// among the static obstacles.
    Avoid,
}

/// COLREG settings of a run; every field has a documented default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ColregParams {
    /// Whether the vehicle acts by its role; `false`: the DWA avoids every
    /// contact alike (roles are still reported and judged).
    pub enabled: bool,
    /// Smallest course alteration that counts as readily apparent
    /// (Rule 8(b)), degrees.
    pub min_turn_deg: f64,
    /// Largest course alteration tried, degrees.
    pub max_turn_deg: f64,
    /// A manoeuvre's straight course must pass this far beyond the
    /// safety distance (surface to surface), m.
    pub pass_margin_m: f64,
    /// A stand-on vessel acts once the closest approach on present
    /// courses is under the safety distance and this close in time, s.
    pub stand_on_tcpa_s: f64,
}

impl Default for ColregParams {
    fn default() -> Self {
        Self {
            enabled: true,
            min_turn_deg: 30.0,
            max_turn_deg: 90.0,
            pass_margin_m: 1.0,
            stand_on_tcpa_s: 15.0,
        }
    }
}

impl ColregParams {
    /// The first field out of its range, and its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        for (name, v, lo, hi) in [
            ("min_turn_deg", self.min_turn_deg, 0.0, 90.0),
            ("max_turn_deg", self.max_turn_deg, 0.0, 180.0),
            ("pass_margin_m", self.pass_margin_m, 0.0, 100.0),
            ("stand_on_tcpa_s", self.stand_on_tcpa_s, 0.0, 600.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err((name, v));
            }
        }
        if self.max_turn_deg < self.min_turn_deg {
            return Err(("max_turn_deg", self.max_turn_deg));
        }
        Ok(())
    }
}

/// A vessel's motion at one instant: where it is and its velocity over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub position: Point2<f64>,
    pub velocity: Vector2<f64>,
}

impl Motion {
    /// Course over ground, or `fallback` when (nearly) still.
    pub fn course_rad(&self, fallback: f64) -> f64 {
        if self.velocity.norm() > UNDERWAY_MPS {
            self.velocity.y.atan2(self.velocity.x)
        } else {
            fallback
        }
    }
}

/// The contact's bearing from our course, positive to starboard, rad.
pub fn relative_bearing_rad(own: &Motion, own_course_rad: f64, at: Point2<f64>) -> f64 {
    let r = at - own.position;
    wrap_angle(r.y.atan2(r.x) - own_course_rad)
}

/// The role of an encounter between us (`own`, on course `own_course_rad`)
/// and a contact.
pub fn classify(own: &Motion, own_course_rad: f64, contact: &Motion) -> Role {
    let beta = relative_bearing_rad(own, own_course_rad, contact.position).to_degrees();
    if contact.velocity.norm() <= UNDERWAY_MPS {
        return Role::Overtaking;
    }
    let their = contact.course_rad(0.0);
    let r = own.position - contact.position;
    let alpha = wrap_angle(r.y.atan2(r.x) - their).to_degrees();
    if beta.abs() <= HEAD_ON_DEG && alpha.abs() <= HEAD_ON_DEG {
        Role::HeadOn
    } else if alpha.abs() > ABAFT_DEG {
        Role::Overtaking
    } else if beta.abs() > ABAFT_DEG {
        Role::BeingOvertaken
    } else if beta > 0.0 {
        Role::CrossingGiveWay
    } else {
        Role::CrossingStandOn
    }
}

/// Closest approach (centre distance, m) and its time (s, 0 if receding)
/// of two constant motions.
pub fn cpa(own: &Motion, contact: &Motion) -> (f64, f64) {
    let e = analyse(
        own.position,
        own.velocity,
        0.0,
        contact.position,
        contact.velocity,
    );
    (e.cpa_distance_m, e.cpa_time_s)
}

/// Whether our straight course crosses the contact's course line ahead of
/// it: we reach the crossing point first.
pub fn crosses_ahead(own: &Motion, contact: &Motion) -> bool {
    let (a, b) = (own.velocity, contact.velocity);
    if a.norm() <= UNDERWAY_MPS || b.norm() <= UNDERWAY_MPS {
        return false;
    }
    // Parallel courses never cross (within about 0.06°).
    if a.perp(&b).abs() <= 1e-3 * a.norm() * b.norm() {
        return false;
    }
    let e = analyse(
        own.position,
        own.velocity,
        0.0,
        contact.position,
        contact.velocity,
    );
    match (e.t1_s, e.t2_s) {
        (Some(t1), Some(t2)) => t1 < t2,
        _ => false,
    }
}

/// Whether the contact is on our port side at the closest approach of two
/// constant motions, relative to our course `own_course_rad`.
pub fn port_at_cpa(own: &Motion, own_course_rad: f64, contact: &Motion) -> bool {
    let (_, t) = cpa(own, contact);
    let us = own.position + own.velocity * t;
    let them = contact.position + contact.velocity * t;
    let r = them - us;
    let heading = Vector2::new(own_course_rad.cos(), own_course_rad.sin());
    heading.perp(&r) < 0.0
}

/// A manoeuvre the controller flies: a course to hold and a speed not to
/// exceed (either may be free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manoeuvre {
    pub course_rad: Option<f64>,
    pub speed_mps: Option<f64>,
}

/// A chosen manoeuvre with what it was chosen on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    pub action: Action,
    pub manoeuvre: Manoeuvre,
    /// The predicted closest approach flying it, centre to centre, m.
    pub predicted_cpa_m: f64,
    /// Whether it meets every condition of the role (else it is the best
    /// of those tried).
    pub compliant: bool,
    /// The course alteration, degrees (positive to starboard).
    pub turn_deg: f64,
}

/// What a manoeuvre is chosen from.
#[derive(Debug, Clone)]
pub struct Situation {
    pub own: Motion,
    /// Our course now, rad.
    pub course_rad: f64,
    /// The speed a turn is flown at, m/s.
    pub cruise_mps: f64,
    /// Our speed now: a slowdown is a fraction of it, m/s.
    pub speed_mps: f64,
    pub contact: Motion,
    /// The centre distance the manoeuvre must keep, m.
    pub need_m: f64,
    /// Every other contact, with the centre distance to keep from it: a
    /// manoeuvre for one vessel must not run into another.
    pub others: Vec<(Motion, f64)>,
}

impl Situation {
    fn on(&self, course_rad: f64, speed_mps: f64) -> Motion {
        Motion {
            position: self.own.position,
            velocity: Vector2::new(course_rad.cos(), course_rad.sin()) * speed_mps,
        }
    }
}

/// The manoeuvre of a role that acts at once (head-on, give-way), or of a
/// stand-on vessel once triggered. `room(course, speed)` says whether a
/// straight course has room among the static obstacles; `None` when no
/// option has.
pub fn choose(
    role: Role,
    s: &Situation,
    params: &ColregParams,
    room: &dyn Fn(f64, f64) -> bool,
) -> Option<Choice> {
    let mut options: Vec<(Action, f64, Option<f64>)> = Vec::new();
    let step = 5.0;
    let turns = |lo: f64, hi: f64| {
        let n = ((hi - lo) / step).floor() as usize;
        (0..=n).map(move |k| lo + step * k as f64)
    };
    let slows = [0.0, 0.25, 0.5];
    match role {
        Role::HeadOn | Role::CrossingGiveWay => {
            // Aimed a little past the minimum, so that the turn as flown
            // (within a few degrees of its course) still makes it.
            let lo = (params.min_turn_deg + TURN_SPARE_DEG).min(params.max_turn_deg);
            for d in turns(lo, params.max_turn_deg.max(lo)) {
                options.push((Action::TurnStarboard, d, None));
            }
            // Head-on in narrow water (Rule 9), where a large turn has no
            // room: a smaller one to starboard still passes port to port.
            if role == Role::HeadOn {
                for d in turns(HEAD_ON_NARROW_DEG, lo - step) {
                    options.push((Action::TurnStarboard, d, None));
                }
            }
            if role == Role::CrossingGiveWay {
                for f in slows {
                    options.push((Action::Slow, 0.0, Some(f * s.speed_mps)));
                }
            }
        }
        Role::CrossingStandOn => {
            for d in turns(params.min_turn_deg, params.max_turn_deg.max(120.0)) {
                options.push((Action::TurnStarboard, d, None));
            }
            for f in slows {
                options.push((Action::Slow, 0.0, Some(f * s.speed_mps)));
            }
        }
        Role::BeingOvertaken | Role::Overtaking => {
            for d in turns(params.min_turn_deg, params.max_turn_deg) {
                options.push((Action::TurnStarboard, d, None));
                options.push((Action::TurnPort, -d, None));
            }
            for f in slows {
                options.push((Action::Slow, 0.0, Some(f * s.speed_mps)));
            }
        }
    }
    // The first that meets the role's condition and keeps every vessel's
    // distance; failing that, the one that meets the condition with the
    // most to spare (or the least short), then the most to spare.
    let mut best: Option<(bool, f64, Choice)> = None;
    for (action, turn_deg, speed) in options {
        let course = wrap_angle(s.course_rad + turn_deg.to_radians());
        if !room(course, speed.unwrap_or(s.cruise_mps)) {
            continue;
        }
        let own = s.on(course, speed.unwrap_or(s.cruise_mps));
        let (d, _) = cpa(&own, &s.contact);
        // The miss relative to what each vessel needs: the worst of them.
        let spare = s
            .others
            .iter()
            .map(|(m, need)| cpa(&own, m).0 - need)
            .fold(d - s.need_m, f64::min);
        let condition = match role {
            Role::CrossingGiveWay => !crosses_ahead(&own, &s.contact),
            Role::HeadOn => port_at_cpa(&own, course, &s.contact),
            _ => true,
        };
        let choice = Choice {
            action,
            manoeuvre: Manoeuvre {
                course_rad: (action != Action::Slow).then_some(course),
                speed_mps: speed,
            },
            predicted_cpa_m: d,
            compliant: spare >= 0.0 && condition,
            turn_deg,
        };
        if choice.compliant {
            return Some(choice);
        }
        if best.is_none_or(|(c, bd, _)| (condition, spare) > (c, bd)) {
            best = Some((condition, spare, choice));
        }
    }
    best.map(|(_, _, c)| c)
}

/// Whether a manoeuvre can end: flying `resume` (the route's course at
/// cruise speed) keeps `need_m` and, for a vessel given way to, does not
/// cross ahead of it, for a head-on one still passes port to port; or the
/// contact draws away on `now`.
pub fn can_resume(
    role: Role,
    now: &Motion,
    resume: &Motion,
    contact: &Motion,
    need_m: f64,
) -> bool {
    let (_, t_now) = cpa(now, contact);
    if t_now <= 0.0 {
        return true;
    }
    let (d, _) = cpa(resume, contact);
    let course = resume.course_rad(0.0);
    d >= need_m
        && match role {
            Role::CrossingGiveWay => !crosses_ahead(resume, contact),
            Role::HeadOn => port_at_cpa(resume, course, contact),
            _ => true,
        }
}

/// The trigger of a stand-on vessel (Rule 17(a)(ii)): the closest
/// approach on present courses under `limit_m`, within `stand_on_tcpa_s`.
pub fn stand_on_triggered(
    own: &Motion,
    contact: &Motion,
    limit_m: f64,
    params: &ColregParams,
) -> Option<(f64, f64)> {
    let (d, t) = cpa(own, contact);
    risk(d, t, limit_m, params.stand_on_tcpa_s).then_some((d, t))
}

/// Whether a closest approach of `cpa_m` (centre to centre), `tcpa_s`
/// from now, is a risk of collision: under `limit_m`, still to come, and
/// within `horizon_s`.
pub fn risk(cpa_m: f64, tcpa_s: f64, limit_m: f64, horizon_s: f64) -> bool {
    cpa_m < limit_m && tcpa_s > 0.0 && tcpa_s <= horizon_s
}

/// The values an encounter's role or action was decided on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trigger {
    /// Closest approach on present courses, centre to centre, m.
    pub cpa_m: f64,
    /// Time to it, s.
    pub tcpa_s: f64,
    /// Distance now, centre to centre, m.
    pub range_m: f64,
    /// The contact's bearing from our course, degrees, positive to starboard.
    pub bearing_deg: f64,
}

/// One check of an encounter's compliance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    pub rule: String,
    pub passed: bool,
    pub detail: String,
}

/// An encounter's COLREG record, judged on the true tracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColregRecord {
    pub obstacle_id: String,
    pub role: Role,
    /// The action taken (the last, when it changed).
    pub action: Action,
    pub start_s: f64,
    pub end_s: f64,
    /// When a stand-on vessel acted, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triggered_s: Option<f64>,
    /// Closest true approach during the encounter, surface to surface, m
    /// (`None`: its vessel was not there at any tick of it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_separation_m: Option<f64>,
    /// Time of it, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpa_s: Option<f64>,
    /// Largest turn to starboard from the course at the start, degrees.
    pub max_starboard_turn_deg: f64,
    /// Lowest speed as a fraction of the speed at the start.
    pub min_speed_fraction: f64,
    pub checks: Vec<Check>,
    pub complied: bool,
    /// Why the role's own rule could not be judged: a head-on encounter
    /// closest at its last tick, its vessel gone or the risk over while the
    /// range was still closing (`complied` is then Rule 8's alone), or
    /// a vessel not there at all while the controller still saw its track
    /// (no check at all). Such a record counts in no compliance rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_judged: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(x: f64, y: f64, vx: f64, vy: f64) -> Motion {
        Motion {
            position: Point2::new(x, y),
            velocity: Vector2::new(vx, vy),
        }
    }

    #[test]
    fn roles_follow_rules_13_to_17() {
        // We head +x (east) at 1 m/s; +y is to starboard.
        let own = m(0.0, 0.0, 1.0, 0.0);
        let role = |c: Motion| classify(&own, 0.0, &c);
        assert_eq!(role(m(30.0, 1.0, -1.0, 0.0)), Role::HeadOn);
        // Ahead and slower on our course: we overtake.
        assert_eq!(role(m(10.0, 0.5, 0.3, 0.0)), Role::Overtaking);
        // Astern, faster, on our course: it overtakes.
        assert_eq!(role(m(-10.0, 0.5, 2.0, 0.0)), Role::BeingOvertaken);
        // From starboard (+y) crossing to port: we give way.
        assert_eq!(role(m(10.0, 10.0, 0.0, -1.0)), Role::CrossingGiveWay);
        // From port crossing to starboard: we stand on.
        assert_eq!(role(m(10.0, -10.0, 0.0, 1.0)), Role::CrossingStandOn);
        // Still: kept clear of as an overtaken vessel.
        assert_eq!(role(m(10.0, 0.0, 0.0, 0.0)), Role::Overtaking);
    }

    #[test]
    fn a_give_way_turn_is_plain_and_passes_astern() {
        // A crossing from starboard on a collision course at the same speed.
        let contact = m(10.0, 10.0, 0.0, -1.0);
        let s = Situation {
            own: m(0.0, 0.0, 1.0, 0.0),
            course_rad: 0.0,
            cruise_mps: 1.0,
            speed_mps: 1.0,
            contact,
            need_m: 2.4,
            others: Vec::new(),
        };
        let c = choose(
            Role::CrossingGiveWay,
            &s,
            &ColregParams::default(),
            &|_, _| true,
        )
        .unwrap();
        assert!(c.compliant, "{c:?}");
        assert!(c.turn_deg >= 30.0 || c.action == Action::Slow, "{c:?}");
        let own = s.on(
            c.manoeuvre.course_rad.unwrap_or(0.0),
            c.manoeuvre.speed_mps.unwrap_or(1.0),
        );
        assert!(!crosses_ahead(&own, &contact));
        assert!(cpa(&own, &contact).0 >= 2.4);
        // Holding course instead would have crossed ahead or hit it.
        let held = s.on(0.0, 1.0);
        assert!(cpa(&held, &contact).0 < 1e-9);
    }

    #[test]
    fn a_head_on_turn_passes_port_to_port() {
        // Reciprocal courses, the contact slightly to starboard: a turn
        // to starboard must still leave it on our port side.
        let contact = m(40.0, 0.5, -1.0, 0.0);
        let s = Situation {
            own: m(0.0, 0.0, 1.0, 0.0),
            course_rad: 0.0,
            cruise_mps: 1.0,
            speed_mps: 1.0,
            contact,
            need_m: 2.4,
            others: Vec::new(),
        };
        let c = choose(Role::HeadOn, &s, &ColregParams::default(), &|_, _| true).unwrap();
        assert_eq!(c.action, Action::TurnStarboard);
        assert!(c.compliant && c.turn_deg >= 30.0, "{c:?}");
        let course = c.manoeuvre.course_rad.unwrap();
        assert!(port_at_cpa(&s.on(course, 1.0), course, &contact));
    }

    #[test]
    fn crossing_ahead_is_told_from_passing_astern() {
        let contact = m(10.0, 10.0, 0.0, -1.0);
        // Fast enough to cross its line first.
        assert!(crosses_ahead(&m(0.0, 0.0, 3.0, 0.0), &contact));
        // Slow: it crosses first.
        assert!(!crosses_ahead(&m(0.0, 0.0, 0.3, 0.0), &contact));
        // Parallel to it: never crosses.
        assert!(!crosses_ahead(&m(0.0, 0.0, 0.0, -1.0), &contact));
    }

    #[test]
    fn stand_on_acts_only_when_the_miss_is_close_and_near() {
        let p = ColregParams::default();
        let own = m(0.0, 0.0, 1.0, 0.0);
        // Collision in 20 s: too early.
        assert!(stand_on_triggered(&own, &m(20.0, -20.0, 0.0, 1.0), 2.0, &p).is_none());
        // In 8 s: act.
        let (d, t) = stand_on_triggered(&own, &m(8.0, -8.0, 0.0, 1.0), 2.0, &p).unwrap();
        assert!(d < 1e-9 && (t - 8.0).abs() < 1e-9);
        // A miss by 5 m: no need.
        assert!(stand_on_triggered(&own, &m(8.0, -13.0, 0.0, 1.0), 2.0, &p).is_none());
    }
}
