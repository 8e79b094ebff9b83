// The water's motion on the map: a request's or scenario's `current`
// evaluated here as the server does (uniform; cell-centred samples,
// bilinear, flat beyond the outer centres; a Rankine vortex), drawn as
// arrows thinned to the zoom and coloured by speed, with a colour scale.

import { $, S, ctx } from "./state.js";

/** A field `{at(xm, ym) → [x, y] m/s, max}` from a request's `current`, or null. */
export function fieldOf(current) {
  if (!current) return null;
  // East/north components: grid x is east, grid y is south.
  const x = (v) => (v.x !== undefined && v.x !== null ? v.x : v.east);
  const y = (v) => (v.y !== undefined && v.y !== null ? v.y : -v.north);
  if (current.uniform) {
    const c = [x(current.uniform), y(current.uniform)];
    return { at: () => c, max: Math.hypot(c[0], c[1]) };
  }
  if (current.grid) {
    const g = current.grid;
    const gx = g.x || g.east, gy = g.y || (g.north && g.north.map((n) => -n));
    if (!gx || !gy) return null;
    let max = 0;
    for (let i = 0; i < gx.length; i++) max = Math.max(max, Math.hypot(gx[i], gy[i]));
    const at = (xm, ym) => {
      const fx = Math.min(Math.max(xm / g.resolution_m - 0.5, 0), g.width - 1);
      const fy = Math.min(Math.max(ym / g.resolution_m - 0.5, 0), g.height - 1);
      const c0 = Math.floor(fx), r0 = Math.floor(fy);
      const c1 = Math.min(c0 + 1, g.width - 1), r1 = Math.min(r0 + 1, g.height - 1);
      const tx = fx - c0, ty = fy - r0;
      const lerp = (v) => {
        const top = v[r0 * g.width + c0] * (1 - tx) + v[r0 * g.width + c1] * tx;
        const bottom = v[r1 * g.width + c0] * (1 - tx) + v[r1 * g.width + c1] * tx;
        return top * (1 - ty) + bottom * ty;
      };
      return [lerp(gx), lerp(gy)];
    };
    return { at, max };
  }
  if (current.vortex) {
    const v = current.vortex, sign = v.clockwise === false ? -1 : 1;
    const at = (xm, ym) => {
      const dx = xm - v.center_m.x, dy = ym - v.center_m.y, r = Math.hypot(dx, dy);
      if (r === 0) return [0, 0];
      const speed = r < v.core_radius_m ? v.max_speed_mps * r / v.core_radius_m : v.max_speed_mps * v.core_radius_m / r;
      return [(-dy / r) * speed * sign, (dx / r) * speed * sign];
    };
    return { at, max: v.max_speed_mps };
  }
  return null;
}

/** The speed colour ramp, slow to fast: teal, yellow, red. */
const RAMP = [[40, 180, 200], [250, 220, 60], [240, 70, 60]];

/** The colour of a speed as a fraction `t` of the field's fastest. */
export function speedColour(t) {
  const u = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(u)), f = u - i;
  const c = RAMP[i].map((a, k) => Math.round(a + (RAMP[i + 1][k] - a) * f));
  return `rgb(${c.join(",")})`;
}

/** Screen pixels between two arrows, whatever the zoom. */
const ARROW_SPACING_PX = 36;

/** The arrows' lattice at this zoom: a step in cells (so that arrows stay about 36 px apart). */
export function arrowStepCells() {
  return Math.max(1, Math.ceil((ARROW_SPACING_PX * devicePixelRatio) / S.view.scale));
}

/** Draws the current's arrows over the map (in cell units; call with the map's transform). */
export function drawCurrents() {
  const f = S.current;
  renderCurrentBar();
  if (!f || !$("show-current").checked || f.max <= 0) return;
  const step = arrowStepCells(), r = S.resolution;
  const lw = 1.5 / S.view.scale;
  S.drawnArrows = 0;
  ctx.save();
  ctx.beginPath(); ctx.rect(0, 0, S.width, S.height); ctx.clip();
  for (let cy = step / 2; cy < S.height; cy += step) {
    for (let cx = step / 2; cx < S.width; cx += step) {
      const [vx, vy] = f.at(cx * r, cy * r);
      const speed = Math.hypot(vx, vy);
      if (speed < 1e-9) continue;
      const len = 0.8 * step * (speed / f.max);
      const ux = vx / speed, uy = vy / speed;
      const x0 = cx - ux * len / 2, y0 = cy - uy * len / 2, x1 = cx + ux * len / 2, y1 = cy + uy * len / 2;
      const head = Math.min(len * 0.4, 0.3 * step);
      ctx.strokeStyle = speedColour(speed / f.max); ctx.lineWidth = lw;
      ctx.beginPath();
      ctx.moveTo(x0, y0); ctx.lineTo(x1, y1);
      ctx.moveTo(x1 - head * (ux - uy * 0.5), y1 - head * (uy + ux * 0.5));
      ctx.lineTo(x1, y1);
      ctx.lineTo(x1 - head * (ux + uy * 0.5), y1 - head * (uy - ux * 0.5));
      ctx.stroke();
      S.drawnArrows++;
    }
  }
  ctx.restore();
}

/** The speed colour scale under the map, shown while a current is loaded. */
function renderCurrentBar() {
  const bar = $("current-bar");
  const f = S.current;
  if (!f) { bar.hidden = true; return; }
  bar.hidden = false;
  const stops = [0, 0.25, 0.5, 0.75, 1].map((t) => `${speedColour(t)} ${t * 100}%`);
  $("current-ramp").style.background = `linear-gradient(to right, ${stops.join(", ")})`;
  $("current-max").textContent = `${f.max.toFixed(2)} m/s`;
}
