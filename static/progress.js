// A mission's progress along the route it flies: the leg it is on (legs
// run between the route's turns), the distance left along the route from
// the vehicle's nearest point on it, the share done, and the time to go
// at the speed it has made good over the last 10 s of simulated time.

import { S } from "./state.js";
import { durationText, lengthText } from "./units.js";

/** The route's turns in grid-frame metres (cell centres; points on a straight run dropped). */
function turns(path) {
  const r = S.resolution, pts = path.map((c) => ({ x: (c.x + 0.5) * r, y: (c.y + 0.5) * r }));
  return pts.filter((p, i) => {
    if (i === 0 || i === pts.length - 1) return true;
    const a = pts[i - 1], b = pts[i + 1];
    return Math.abs((p.x - a.x) * (b.y - p.y) - (p.y - a.y) * (b.x - p.x)) > 1e-9;
  });
}

/** Where `v` (grid metres) is along `pts`: its leg, and the distance left to the end. */
export function along(pts, v) {
  let best = { d: Infinity, leg: 0, t: 0 };
  for (let i = 0; i + 1 < pts.length; i++) {
    const a = pts[i], b = pts[i + 1], dx = b.x - a.x, dy = b.y - a.y, L2 = dx * dx + dy * dy;
    const t = L2 > 0 ? Math.min(1, Math.max(0, ((v.x - a.x) * dx + (v.y - a.y) * dy) / L2)) : 0;
    const d = Math.hypot(v.x - (a.x + t * dx), v.y - (a.y + t * dy));
    if (d < best.d - 1e-9) best = { d, leg: i, t };
  }
  let left = 0;
  for (let i = best.leg; i + 1 < pts.length; i++) {
    const seg = Math.hypot(pts[i + 1].x - pts[i].x, pts[i + 1].y - pts[i].y);
    left += i === best.leg ? seg * (1 - best.t) : seg;
  }
  return { leg: best.leg, legs: Math.max(1, pts.length - 1), left_m: left };
}

/** The progress line of a session, or "" before it has a route and a state. */
export function progressText(s) {
  const route = s.replans.length ? s.replans[s.replans.length - 1] : s.plan && s.plan.found ? s.plan.path : null;
  if (!route || !s.vehicle || s.samples.length === 0) return "";
  if (s.routeOf !== route) { s.routeOf = route; s.routeTurns = turns(route); }
  const a = along(s.routeTurns, { x: s.vehicle.x_m, y: s.vehicle.y_m });
  const done = s.travelled_m || 0;
  const share = done + a.left_m > 0 ? (100 * done) / (done + a.left_m) : 100;
  // Speed made good over the last 10 s of simulated time.
  const st = s.samples, n = st.length - 1;
  let j = n;
  while (j > 0 && st.col("t_s", n) - st.col("t_s", j) < 10) j--;
  const dt = st.col("t_s", n) - st.col("t_s", j);
  const made = dt > 0 ? Math.hypot(st.col("x_m", n) - st.col("x_m", j), st.col("y_m", n) - st.col("y_m", j)) / dt : 0;
  const eta = made > 0.01 ? durationText(a.left_m / made) : "–";
  const ended = s.summary ? (s.summary.reached_goal ? " · arrived" : " · ended") : "";
  return `leg ${a.leg + 1} of ${a.legs} · ${lengthText(a.left_m)} to go · ${share.toFixed(0)} % done · ETA ${eta}${ended}`;
}
