//! The braking check's wait at rest, and the contacts a COLREG manoeuvre
//! is flown to pass.

use nalgebra::{Point2, Vector2};

use super::{Dwa, DwaParams};
use crate::grid::current::CurrentField;
use crate::grid::Grid;
use crate::sim::control::{Contact, ControlContext, LocalController};
use crate::sim::field::DistanceField;
use crate::sim::path::PathTracker;
use crate::sim::vehicle::{Command, VehicleParams, VehicleState};

/// Whether holding course at full speed is admissible with one contact
/// coming down the line x = `line_x_m` at 1.5 m/s, on y = 10.5 after
/// `arrives_s`.
fn straight_on_admitted(line_x_m: f64, arrives_s: f64, passing: bool) -> bool {
    let grid = Grid::from_rows_str(&[".".repeat(60).as_str(); 21]).unwrap();
    let field = DistanceField::new(&grid, 1.0);
    let path = PathTracker::new(vec![Point2::new(2.5, 10.5), Point2::new(57.5, 10.5)]);
    let vehicle = VehicleParams::default();
    let state = VehicleState {
        x_m: 12.0,
        y_m: 10.5,
        heading_rad: 0.0,
        surge_mps: vehicle.max_surge_mps,
        yaw_rate_radps: 0.0,
    };
    let speed_mps = 1.5;
    let contact = Contact {
        obstacle: 0,
        position_m: Point2::new(line_x_m, 10.5 - speed_mps * arrives_s),
        velocity_mps: Vector2::new(0.0, speed_mps),
        radius_m: 0.5,
        uncertainty_m: 0.0,
        speed_doubt_mps: 0.0,
        appear_at_s: 0.0,
        keep_course: false,
        passing,
    };
    let ctx = ControlContext {
        t_s: 0.0,
        state: &state,
        vehicle: &vehicle,
        field: &field,
        path: &path,
        contacts: std::slice::from_ref(&contact),
        current: &CurrentField::none(),
        goal: Point2::new(57.5, 10.5),
        lateral_offset_m: 0.0,
        manoeuvre: None,
    };
    let command = Command {
        surge_mps: vehicle.max_surge_mps,
        yaw_rate_radps: 0.0,
    };
    Dwa::new(DwaParams::default()).admissible(&ctx, command)
}

/// When a contact coming down a line through the place where the
/// vehicle waits at rest gets there: after the roll-out and the braking
/// (the longest it can take), half-way through the wait, s.
fn during_the_wait_s() -> f64 {
    let (p, v) = (DwaParams::default(), VehicleParams::default());
    let braking_s = v.max_surge_mps / v.max_surge_accel_mps2 + 2.0 * v.surge_time_constant_s;
    p.horizon_s + braking_s + 0.5 * p.stop_dwell_s
}

/// Where the vehicle holding course at full speed from x = 12 m waits at
/// rest after braking, m: the middle of the lines on which a contact
/// arriving during the wait makes the command inadmissible.
fn stop_x_m() -> f64 {
    let at = during_the_wait_s();
    let barred: Vec<f64> = (0..400)
        .map(|k| 12.0 + 0.05 * f64::from(k))
        .filter(|&x| !straight_on_admitted(x, at, false))
        .collect();
    assert!(!barred.is_empty(), "no line meets the stop");
    0.5 * (barred[0] + barred[barred.len() - 1])
}

#[test]
fn a_stop_in_the_way_of_a_crossing_contact_is_no_way_out_unless_a_manoeuvre_passes_it() {
    let stop_x = stop_x_m();
    // Past the roll-out's 3 m, and short of it plus the braking distance.
    assert!((15.0..19.0).contains(&stop_x), "stops at x = {stop_x}");
    let at = during_the_wait_s();
    assert!(!straight_on_admitted(stop_x, at, false));
    // Flying a manoeuvre chosen to pass it, the wait does not count it.
    assert!(straight_on_admitted(stop_x, at, true));
    // Arriving after the wait, it never counted.
    let after = at + DwaParams::default().stop_dwell_s;
    assert!(straight_on_admitted(stop_x, after, false));
}

#[test]
fn a_contact_passed_by_a_manoeuvre_still_bars_a_roll_out_that_meets_it() {
    // It crosses the vehicle's line a metre and a half ahead, now: no
    // flag makes running into it admissible.
    assert!(!straight_on_admitted(13.5, 0.7, true));
    assert!(!straight_on_admitted(13.5, 0.7, false));
}
