//! Polygons whose edges are straight in longitude and latitude, as RFC 7946
//! draws them, brought onto a map's projection.
//!
//! A straight line in lon/lat is a curve in the transverse Mercator map
//! frame (a parallel bows towards the pole away from the central meridian:
//! by kilometres over a few degrees). Each ring is first clipped, in
//! lon/lat where its edges are straight and clipping is exact, to a window
//! around the map, so that only the part near the map is projected at all
//! (a zone may span the world); each clipped edge is then cut where its
//! projected midpoint strays from the projected chord, until every piece
//! stays within a set distance of the curve.
//!
//! Longitudes within ±180° wrap: a map across the antimeridian sees each
//! polygon and its copies 360° east and west, each clipped to the map's
//! window in longitudes unwrapped about the map's central meridian.

use super::geo::{wrap_lon, Georef, LatLon};
use crate::budget::{Budget, Stopped};

/// A position in degrees: `[lon, lat]` as GeoJSON has it.
pub type LonLat = [f64; 2];

/// Most points the projected zones of one request may hold after being
/// cut to follow their curves (32 MiB).
pub const MAX_PROJECTED_POINTS: usize = 2_000_000;

/// Why a polygon cannot be projected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LonLatError {
    #[error(
        "following the zones' edges within {tolerance_m:.3} m on this map takes more than \
         {MAX_PROJECTED_POINTS} points: simplify the zones"
    )]
    TooDetailed { tolerance_m: f64 },
    #[error(transparent)]
    Stopped(#[from] Stopped),
}

/// A box in lon/lat, its longitudes unwrapped about a map's central
/// meridian (they may run past ±180°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub lon_min: f64,
    pub lon_max: f64,
    pub lat_min: f64,
    pub lat_max: f64,
}

/// Samples a side of the map's outline for its window.
const OUTLINE_SAMPLES: usize = 32;

impl Window {
    /// The lon/lat box of a map `width_m` × `height_m` whose south-west
    /// corner is at map-frame point `corner_m`, widened on every side by a
    /// quarter of its span and `margin_m`, so that a clipped ring's cut
    /// edges (along the window) lie well outside the map.
    pub fn around_map(
        georef: &Georef,
        corner_m: (f64, f64),
        size_m: (f64, f64),
        margin_m: f64,
    ) -> Self {
        let cm = georef.central_meridian_deg;
        let (mut w, mut e, mut s, mut n) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for k in 0..=OUTLINE_SAMPLES {
            let t = k as f64 / OUTLINE_SAMPLES as f64;
            for (x, y) in [
                (t * size_m.0, 0.0),
                (t * size_m.0, size_m.1),
                (0.0, t * size_m.1),
                (size_m.0, t * size_m.1),
            ] {
                let p = georef.to_geo(corner_m.0 + x, corner_m.1 + y);
                let lon = cm + wrap_lon(p.lon_deg - cm);
                (w, e, s, n) = (w.min(lon), e.max(lon), s.min(p.lat_deg), n.max(p.lat_deg));
            }
        }
        // Degrees of the margin: latitude's, and longitude's at the
        // window's most poleward edge (the widest there).
        let margin_lat = margin_m / 110_000.0;
        let poleward = s.abs().max(n.abs()).min(89.0);
        let margin_lon = margin_m / (111_320.0 * poleward.to_radians().cos());
        let (dlon, dlat) = ((e - w) / 4.0 + margin_lon, (n - s) / 4.0 + margin_lat);
        Self {
            lon_min: w - dlon,
            lon_max: e + dlon,
            lat_min: (s - dlat).max(-90.0),
            lat_max: (n + dlat).min(90.0),
        }
    }

    fn overlaps(&self, ring: &[LonLat]) -> bool {
        let (mut w, mut e, mut s, mut n) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in ring {
            (w, e, s, n) = (w.min(p[0]), e.max(p[0]), s.min(p[1]), n.max(p[1]));
        }
        w <= self.lon_max && e >= self.lon_min && s <= self.lat_max && n >= self.lat_min
    }
}

/// `ring` clipped to `window` (Sutherland–Hodgman, one side at a time):
/// the ring of the part of its inside within the window, closed, or empty.
/// Parts outside are replaced by runs along the window's sides, which the
/// window's margin keeps off the map.
pub fn clip(ring: &[LonLat], window: &Window) -> Vec<LonLat> {
    // Each side as (axis, bound, keep the side >= bound?).
    let sides = [
        (0, window.lon_min, true),
        (0, window.lon_max, false),
        (1, window.lat_min, true),
        (1, window.lat_max, false),
    ];
    let mut points: Vec<LonLat> = ring.to_vec();
    if points.len() > 1 && points.first() == points.last() {
        points.pop();
    }
    for (axis, bound, keep_above) in sides {
        if points.is_empty() {
            break;
        }
        let inside = |p: &LonLat| {
            if keep_above {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let mut out = Vec::with_capacity(points.len() + 4);
        for i in 0..points.len() {
            let (a, b) = (points[i], points[(i + 1) % points.len()]);
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                let mut p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                p[axis] = bound;
                out.push(p);
            }
        }
        points = out;
    }
    if points.len() < 3 {
        return Vec::new();
    }
    points.push(points[0]);
    points
}

/// The rings of a polygon as the map sees them: each copy of the polygon
/// (itself, and 360° east and west) that reaches the window, its rings
/// clipped to it. A copy whose outer ring misses the window is left out.
pub fn near_map(rings: &[Vec<LonLat>], window: &Window) -> Vec<Vec<Vec<LonLat>>> {
    let mut copies = Vec::new();
    for shift in [-360.0, 0.0, 360.0] {
        let moved: Vec<Vec<LonLat>> = rings
            .iter()
            .map(|r| r.iter().map(|p| [p[0] + shift, p[1]]).collect())
            .collect();
        if !moved.first().is_some_and(|outer| window.overlaps(outer)) {
            continue;
        }
        let outer = clip(&moved[0], window);
        if outer.is_empty() {
            continue;
        }
        let mut clipped = vec![outer];
        clipped.extend(
            moved[1..]
                .iter()
                .map(|hole| clip(hole, window))
                .filter(|hole| !hole.is_empty()),
        );
        copies.push(clipped);
    }
    copies
}

/// Deepest cutting of one edge: 2^24 pieces.
const MAX_DEPTH: u32 = 24;

/// A closed ring of lon/lat-straight edges in map-frame metres, each edge
/// cut until its pieces stay within `tolerance_m` of its curve: an edge is
/// halved (in lon/lat) while its projected midpoint lies farther than half
/// the tolerance from the projected chord. `points` counts the points made
/// so far over a request, against [`MAX_PROJECTED_POINTS`].
pub fn project_ring(
    ring: &[LonLat],
    georef: &Georef,
    tolerance_m: f64,
    points: &mut usize,
    budget: &Budget,
) -> Result<Vec<(f64, f64)>, LonLatError> {
    let project = |p: LonLat| georef.to_map(LatLon::new(p[1], wrap_lon(p[0])));
    let mut out = Vec::with_capacity(ring.len());
    let Some(&first) = ring.first() else {
        return Ok(out);
    };
    out.push(project(first));
    // A stack of pieces still to look at, the nearest last: each end in
    // lon/lat and projected, and how many halvings made it.
    type Piece = (LonLat, (f64, f64), LonLat, (f64, f64), u32);
    let mut stack: Vec<Piece> = Vec::new();
    for w in ring.windows(2) {
        budget.check(0)?;
        let (a, b) = (w[0], w[1]);
        stack.push((a, *out.last().expect("a first point"), b, project(b), 0));
        while let Some((a, pa, b, pb, depth)) = stack.pop() {
            let m = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            let pm = project(m);
            if depth < MAX_DEPTH && off_chord_m(pa, pb, pm) > tolerance_m / 2.0 {
                // The far half waits under the near one.
                stack.push((m, pm, b, pb, depth + 1));
                stack.push((a, pa, m, pm, depth + 1));
                continue;
            }
            out.push(pb);
            *points += 1;
            if *points > MAX_PROJECTED_POINTS {
                return Err(LonLatError::TooDetailed { tolerance_m });
            }
            if *points % 4096 == 0 {
                budget.check(0)?;
            }
        }
    }
    Ok(out)
}

/// How far `p` lies from the segment `a`–`b`, m.
fn off_chord_m(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(w: f64, s: f64, e: f64, n: f64) -> Vec<LonLat> {
        vec![[w, s], [e, s], [e, n], [w, n], [w, s]]
    }

    #[test]
    fn clipping_keeps_the_inside_within_the_window() {
        let window = Window {
            lon_min: 0.0,
            lon_max: 1.0,
            lat_min: 0.0,
            lat_max: 1.0,
        };
        // A strip across the window: its middle third of latitudes.
        let clipped = clip(&square(-5.0, 0.25, 5.0, 0.75), &window);
        assert_eq!(clipped, square(0.0, 0.25, 1.0, 0.75));
        // Wholly outside: nothing; wholly around: the window itself.
        assert!(clip(&square(2.0, 2.0, 3.0, 3.0), &window).is_empty());
        let around = clip(&square(-170.0, -80.0, 170.0, 80.0), &window);
        assert_eq!(
            around,
            vec![[1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]
        );
    }

    #[test]
    fn a_map_across_the_antimeridian_sees_the_copy_east_of_it() {
        // The map's window in longitudes unwrapped about 180°.
        let window = Window {
            lon_min: 179.0,
            lon_max: 181.0,
            lat_min: -1.0,
            lat_max: 1.0,
        };
        // A zone just west of the antimeridian, given in negative longitudes.
        let zone = vec![square(-179.5, -0.5, -179.0, 0.5)];
        let copies = near_map(&zone, &window);
        assert_eq!(copies, vec![vec![square(180.5, -0.5, 181.0, 0.5)]]);
    }

    /// The largest distance, on the ellipsoid, from points along the
    /// lon/lat line `a`–`b` to the projected polyline `line`: each sample's
    /// nearest point on the polyline (in the map frame) taken back to
    /// lon/lat and measured with geographiclib's geodesic, which shares no
    /// code with the projection.
    fn worst_distance_m(a: LonLat, b: LonLat, line: &[(f64, f64)], georef: &Georef) -> f64 {
        use geographiclib_rs::{Geodesic, InverseGeodesic};
        let g = Geodesic::wgs84();
        let mut worst: f64 = 0.0;
        for k in 0..=2000 {
            let t = f64::from(k) / 2000.0;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let (x, y) = georef.to_map(LatLon::new(p[1], wrap_lon(p[0])));
            let nearest = line
                .windows(2)
                .map(|w| {
                    let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                    let len2 = dx * dx + dy * dy;
                    let s = if len2 > 0.0 {
                        (((x - w[0].0) * dx + (y - w[0].1) * dy) / len2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (w[0].0 + s * dx, w[0].1 + s * dy)
                })
                .min_by(|m, n| {
                    let d = |q: &(f64, f64)| (q.0 - x).hypot(q.1 - y);
                    d(m).total_cmp(&d(n))
                })
                .expect("a polyline");
            let back = georef.to_geo(nearest.0, nearest.1);
            let d: f64 = g.inverse(p[1], p[0], back.lat_deg, back.lon_deg);
            worst = worst.max(d);
        }
        worst
    }

    #[test]
    fn projected_edges_stay_within_a_tenth_of_a_cell_of_their_lon_lat_lines() {
        // A map of 2048 cells of 100 m round (36.6°, 0°), and edges of a
        // zone near it: along a parallel, slanting, and along a meridian.
        let resolution_m = 100.0;
        let georef = Georef::from_south_west(
            LatLon::new(36.5, -1.1),
            (0.0, 0.0),
            204_800.0,
            204_800.0,
            None,
        )
        .unwrap();
        let tolerance_m = 0.1 * resolution_m;
        for (a, b) in [
            ([-1.5, 36.7], [1.5, 36.7]),
            ([-1.4, 36.3], [1.3, 38.6]),
            ([0.4, 36.2], [0.4, 38.7]),
        ] {
            let mut points = 0;
            let line = project_ring(
                &[a, b],
                &georef,
                tolerance_m,
                &mut points,
                &Budget::unlimited(),
            )
            .unwrap();
            let worst = worst_distance_m(a, b, &line, &georef);
            // The chord alone, for scale: what drawing the edge straight in
            // the projection would be off by.
            let chord = [line[0], *line.last().unwrap()];
            let chord_worst = worst_distance_m(a, b, &chord, &georef);
            eprintln!(
                "{a:?}–{b:?}: {} pieces, {worst:.3} m off (the chord: {chord_worst:.0} m)",
                line.len() - 1
            );
            assert!(worst <= tolerance_m, "{worst} m");
            assert_eq!(points, line.len() - 1);
        }
        // Along a parallel the chord is far off: the case that needs cutting.
        let mut points = 0;
        let (a, b) = ([-1.5, 36.7], [1.5, 36.7]);
        let line = project_ring(
            &[a, b],
            &georef,
            tolerance_m,
            &mut points,
            &Budget::unlimited(),
        )
        .unwrap();
        let chord_worst = worst_distance_m(a, b, &[line[0], *line.last().unwrap()], &georef);
        assert!(chord_worst > 100.0, "{chord_worst}");
    }
}
