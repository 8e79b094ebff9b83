//! Ocean currents: the water's velocity over ground at any point, m/s, in
//! the grid frame (`x` along the columns, `y` down the rows, like every
//! simulation velocity).
//!
//! Three forms: a uniform current; a field sampled at cell centres of its
//! own grid and interpolated bilinearly; and a Rankine vortex (solid-body
//! rotation inside its core, speed falling as `1/r` outside), an analytic
//! field for demonstrations and tests.

use nalgebra::{Point2, Vector2};

/// Fastest current a field may hold, m/s: the fastest ocean currents (the
/// Gulf Stream's core, tidal races) run at 2–3 m/s; 5 m/s leaves room for
/// tests and refuses units mistaken for knots or cm/s.
pub const MAX_CURRENT_MPS: f64 = 5.0;

/// A current field.
#[derive(Debug, Clone, PartialEq)]
pub enum CurrentField {
    /// The same current everywhere.
    Uniform(Vector2<f64>),
    /// Samples at the centres of `width × height` cells of `resolution_m`,
    /// row-major from row 0; between centres bilinear, beyond the outer
    /// centres the nearest edge value.
    Sampled {
        width: usize,
        height: usize,
        resolution_m: f64,
        x: Vec<f64>,
        y: Vec<f64>,
    },
    /// A Rankine vortex round `center_m`: speed `max_speed_mps · r / core`
    /// within the core, `max_speed_mps · core / r` outside.
    Vortex {
        center_m: Point2<f64>,
        max_speed_mps: f64,
        core_radius_m: f64,
        /// Clockwise as drawn (row 0 at the top), else counter-clockwise.
        clockwise: bool,
    },
}

impl CurrentField {
    /// The still water.
    pub fn none() -> Self {
        Self::Uniform(Vector2::zeros())
    }

    /// Whether this is the still water (a uniform zero current): O(1), for
    /// the controller's inner loops. A sampled field of zeros is a current.
    pub fn is_still(&self) -> bool {
        matches!(self, Self::Uniform(c) if c.x == 0.0 && c.y == 0.0)
    }

    /// Whether the current is the same everywhere (so a straight line is
    /// the fastest way between two points).
    pub fn is_uniform(&self) -> bool {
        matches!(self, Self::Uniform(_))
    }

    /// The current at a point, m/s.
    pub fn at(&self, p: Point2<f64>) -> Vector2<f64> {
        match self {
            Self::Uniform(c) => *c,
            Self::Sampled {
                width,
                height,
                resolution_m,
                x,
                y,
            } => {
                // Cell-centre coordinates, clamped to the outer centres.
                let fx = (p.x / resolution_m - 0.5).clamp(0.0, (*width - 1) as f64);
                let fy = (p.y / resolution_m - 0.5).clamp(0.0, (*height - 1) as f64);
                // Both are at least 0 (or NaN, which truncates to 0), so
                // truncation is the floor, without a call to `floor`.
                let (c0, r0) = (fx as usize, fy as usize);
                let (c1, r1) = ((c0 + 1).min(width - 1), (r0 + 1).min(height - 1));
                let (tx, ty) = (fx - c0 as f64, fy - r0 as f64);
                let lerp = |v: &[f64]| {
                    let top = v[r0 * width + c0] * (1.0 - tx) + v[r0 * width + c1] * tx;
                    let bottom = v[r1 * width + c0] * (1.0 - tx) + v[r1 * width + c1] * tx;
                    top * (1.0 - ty) + bottom * ty
                };
                Vector2::new(lerp(x), lerp(y))
            }
            Self::Vortex {
                center_m,
                max_speed_mps,
                core_radius_m,
                clockwise,
            } => {
                let d = p - center_m;
                let r = d.norm();
                if r == 0.0 {
                    return Vector2::zeros();
                }
                let speed = if r < *core_radius_m {
                    max_speed_mps * r / core_radius_m
                } else {
                    max_speed_mps * core_radius_m / r
                };
                // With y down, (−dy, dx) turns clockwise on the screen.
                let tangent = Vector2::new(-d.y, d.x) / r;
                tangent * if *clockwise { speed } else { -speed }
            }
        }
    }

    /// What the field adds to a controller tick's cost, in moving obstacles
    /// as `tick_cost` counts them (each as much again as the roll-outs
    /// themselves): a current is sampled along every roll-out, which
    /// costs about the roll-outs again (measured in `benches/simulation.rs`:
    /// a DWA step without obstacles takes 30 µs in still water and 57 µs in
    /// a sampled current; an obstacle adds 2.6 µs, so the count is
    /// conservative for obstacles and about even for a current); still
    /// water adds nothing.
    pub fn cost_in_obstacles(&self) -> usize {
        usize::from(!self.is_still())
    }

    /// The samples a sampled field holds (0 for the analytic ones).
    pub fn samples(&self) -> usize {
        match self {
            Self::Sampled { x, .. } => x.len(),
            _ => 0,
        }
    }

    /// The fastest current anywhere in the field, m/s (O(samples) for a
    /// sampled field).
    pub fn max_speed_mps(&self) -> f64 {
        match self {
            Self::Uniform(c) => c.norm(),
            // Bilinear interpolation is a convex combination of four
            // samples, so no point is faster than the fastest sample.
            Self::Sampled { x, y, .. } => {
                x.iter().zip(y).fold(0.0f64, |m, (a, b)| m.max(a.hypot(*b)))
            }
            Self::Vortex { max_speed_mps, .. } => *max_speed_mps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_field_is_bilinear_between_centres_and_flat_beyond() {
        // 2 × 2 cells of 10 m: x = column index, y = 2 · row index.
        let f = CurrentField::Sampled {
            width: 2,
            height: 2,
            resolution_m: 10.0,
            x: vec![0.0, 1.0, 0.0, 1.0],
            y: vec![0.0, 0.0, 2.0, 2.0],
        };
        // Centres at (5, 5), (15, 5), (5, 15), (15, 15).
        assert_eq!(f.at(Point2::new(5.0, 5.0)), Vector2::new(0.0, 0.0));
        assert_eq!(f.at(Point2::new(10.0, 10.0)), Vector2::new(0.5, 1.0));
        assert_eq!(f.at(Point2::new(12.5, 7.5)), Vector2::new(0.75, 0.5));
        // Beyond the outer centres: the edge's value.
        assert_eq!(f.at(Point2::new(0.0, 20.0)), Vector2::new(0.0, 2.0));
    }

    #[test]
    fn a_rankine_vortex_turns_as_drawn() {
        let f = CurrentField::Vortex {
            center_m: Point2::new(50.0, 50.0),
            max_speed_mps: 0.8,
            core_radius_m: 10.0,
            clockwise: true,
        };
        // East of the centre, clockwise on a y-down screen is downwards (+y).
        let v = f.at(Point2::new(55.0, 50.0));
        assert!((v - Vector2::new(0.0, 0.4)).norm() < 1e-12, "{v}");
        // At the core's edge, the full speed; at 4 cores, a quarter of it.
        assert!((f.at(Point2::new(50.0, 40.0)).norm() - 0.8).abs() < 1e-12);
        assert!((f.at(Point2::new(90.0, 50.0)).norm() - 0.2).abs() < 1e-12);
        // North of the centre (smaller y), clockwise runs east (+x).
        assert!(f.at(Point2::new(50.0, 40.0)).x > 0.0);
        assert_eq!(f.max_speed_mps(), 0.8);
        assert_eq!(f.at(Point2::new(50.0, 50.0)), Vector2::zeros());
    }
}
