//! A mission's trajectory as CSV: one row a tick, a header naming each
//! column with its unit.

use std::fmt::Write;

use crate::wire::simulate::TrajectoryPoint;

/// The header row.
pub const HEADER: &str = "t_s,x_m,y_m,heading_rad,surge_mps,yaw_rate_radps,commanded_surge_mps,\
                          commanded_yaw_rate_radps,planned_heading_rad,cross_track_error_m,mode,\
                          lat,lon";

/// The trajectory as CSV (`lat` and `lon` empty off georeferenced grids).
pub fn trajectory_csv(points: &[TrajectoryPoint]) -> String {
    let mut out = String::with_capacity(64 + points.len() * 120);
    out.push_str(HEADER);
    out.push('\n');
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
    for p in points {
        let s = &p.sample;
        let mode = serde_json::to_value(s.mode)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.t_s,
            s.x_m,
            s.y_m,
            s.heading_rad,
            s.surge_mps,
            s.yaw_rate_radps,
            s.commanded_surge_mps,
            s.commanded_yaw_rate_radps,
            s.planned_heading_rad,
            s.cross_track_error_m,
            mode,
            opt(p.lat),
            opt(p.lon),
        );
    }
    out
}
