// The tracking curves of a session: heading, surge and yaw rate over time.

import { $, S } from "./state.js";
import { draw } from "./draw.js";
import { COLORS } from "./planners.js";

export function plot(id, series, unit) {
  const c = $(id), g = c.getContext("2d");
  const r = c.getBoundingClientRect();
  c.width = Math.round(r.width * devicePixelRatio); c.height = Math.round(r.height * devicePixelRatio);
  g.fillStyle = "#071018"; g.fillRect(0, 0, c.width, c.height);
  const s = S.session;
  if (!s || s.samples.length < 2) return;
  const t0 = s.samples[0].t_s, t1 = s.samples[s.samples.length - 1].t_s;
  let lo = Infinity, hi = -Infinity;
  for (const { get } of series) for (const p of s.samples) { const v = get(p); lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (hi - lo < 1e-6) { hi += 0.5; lo -= 0.5; }
  const X = (t) => 30 + ((t - t0) / Math.max(t1 - t0, 1e-9)) * (c.width - 36), Y = (v) => c.height - 14 - ((v - lo) / (hi - lo)) * (c.height - 24);
  g.font = `${10 * devicePixelRatio}px sans-serif`; g.fillStyle = "#9fb3c8";
  g.fillText(`${hi.toFixed(2)} ${unit}`, 2, 12 * devicePixelRatio); g.fillText(`${lo.toFixed(2)}`, 2, c.height - 16);
  g.fillText(`${t1.toFixed(0)} s`, c.width - 40 * devicePixelRatio, c.height - 2);
  series.forEach(({ get, color, label }, i) => {
    g.strokeStyle = color; g.lineWidth = 1.5 * devicePixelRatio; g.beginPath();
    s.samples.forEach((p, k) => (k ? g.lineTo(X(p.t_s), Y(get(p))) : g.moveTo(X(p.t_s), Y(get(p)))));
    g.stroke(); g.fillStyle = color; g.fillText(label, 60 * devicePixelRatio + i * 90 * devicePixelRatio, 12 * devicePixelRatio);
  });
}

export function drawPlots() {
  plot("heading-plot", [
    { get: (p) => p.planned_heading_rad, color: COLORS.improved_astar, label: "planned heading" },
    { get: (p) => p.heading_rad, color: COLORS.trail, label: "actual heading" },
  ], "rad");
  plot("speed-plot", [
    { get: (p) => p.surge_mps, color: COLORS.raw, label: "surge (m/s)" },
    { get: (p) => p.yaw_rate_radps, color: COLORS.astar, label: "yaw rate (rad/s)" },
  ], "");
}

let drawPending = false;
export function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); drawPlots(); });
}
