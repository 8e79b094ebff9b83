// The map: the view (zoom, pan, screen to cell), and the drawing of the
// grid, the paths, the hull's band, the session's vehicle and obstacles.

import { $, S, canvas, ctx } from "./state.js";
import { bandImage } from "./grid.js";
import { COLORS, hexToRgba, plannerColour } from "./planners.js";

export function resize() {
  const r = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(r.width * devicePixelRatio));
  canvas.height = Math.max(1, Math.round(r.height * devicePixelRatio));
  draw();
}

export function fitView() {
  if (!S.width) return;
  const s = Math.min(canvas.width / S.width, canvas.height / S.height) * 0.95;
  S.view = { scale: s, ox: (canvas.width - s * S.width) / 2, oy: (canvas.height - s * S.height) / 2 };
}

export function toCell(ev) {
  const r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * devicePixelRatio, py = (ev.clientY - r.top) * devicePixelRatio;
  return { x: (px - S.view.ox) / S.view.scale, y: (py - S.view.oy) / S.view.scale };
}

export function polyline(points, color, width, dash = []) {
  if (points.length < 2) return;
  ctx.strokeStyle = color; ctx.lineWidth = width / S.view.scale; ctx.setLineDash(dash.map((d) => d / S.view.scale));
  ctx.beginPath();
  points.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
  ctx.stroke();
  ctx.setLineDash([]);
}

export const centre = (c) => ({ x: c.x + 0.5, y: c.y + 0.5 });

export function marker(c, color, label) {
  const p = centre(c);
  ctx.fillStyle = color;
  ctx.beginPath(); ctx.arc(p.x, p.y, Math.max(0.45, 5 / S.view.scale), 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = "#000"; ctx.font = `${Math.max(0.6, 9 / S.view.scale)}px sans-serif`;
  ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.fillText(label, p.x, p.y);
}

export function draw() {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = "#071018"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!S.image) return;
  const v = S.view;
  ctx.setTransform(v.scale, 0, 0, v.scale, v.ox, v.oy);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(S.image, 0, 0);
  const band = $("show-band").checked ? bandImage() : null;
  if (band) ctx.drawImage(band, 0, 0, S.width, S.height);
  const w = 3;
  if (S.plan && $("show-expanded").checked) {
    // Expanded cells, translucent in each planner's colour (improved on top).
    for (const r of S.plan.results) {
      if (!r.expanded) continue;
      ctx.fillStyle = hexToRgba(plannerColour(r.planner), r.planner === "astar" ? 0.28 : 0.35);
      for (const c of r.expanded) ctx.fillRect(c.x, c.y, 1, 1);
    }
  }
  if (S.plan) {
    for (const r of S.plan.results) {
      if ($("show-raw").checked) polyline(r.raw_path.map(centre), COLORS.raw, 1.5, [4, 3]);
      polyline(r.path.map(centre), plannerColour(r.planner), w);
    }
  }
  const s = S.session;
  if (s) {
    const k = 1 / S.resolution; // metres to cells
    // The session's own plan, unless the planners' comparison is shown.
    if (s.plan && !S.plan) polyline(s.plan.path.map(centre), COLORS.improved_astar, 2);
    for (const p of s.replans) polyline(p.map(centre), COLORS.improved_astar, 1.5, [2, 2]);
    polyline(s.trail.map((p) => ({ x: p.x * k, y: p.y * k })), COLORS.trail, 2.5);
    for (const o of s.obstacles) {
      const p = { x: o.position_m.x * k, y: o.position_m.y * k };
      ctx.fillStyle = "rgba(255,89,100,0.75)";
      ctx.beginPath(); ctx.arc(p.x, p.y, o.radius_m * k, 0, 2 * Math.PI); ctx.fill();
      polyline([p, { x: p.x + o.velocity_mps.x * k * 3, y: p.y + o.velocity_mps.y * k * 3 }], COLORS.obstacle, 2);
    }
    // Where the vehicle stalled, numbered as in the log.
    let n = 0;
    for (const e of s.events) {
      if (e.kind !== "stalled" || !e.position_m) continue;
      stallMarker({ x: e.position_m.x * k, y: e.position_m.y * k }, String(++n));
    }
    if (s.vehicle) drawVehicle(s.vehicle, s.radius * k, k);
  }
  // The narrowest place of the widest route when the hull does not fit.
  for (const r of S.plan ? S.plan.results : []) {
    if (r.no_path && r.no_path.narrowest) {
      const c = centre(r.no_path.narrowest);
      ctx.strokeStyle = COLORS.obstacle; ctx.lineWidth = 3 / S.view.scale;
      ctx.beginPath(); ctx.arc(c.x, c.y, Math.max(0.8, 8 / S.view.scale), 0, 2 * Math.PI); ctx.stroke();
    }
  }
  if (S.drag) polyline([S.drag.from, S.drag.to], COLORS.obstacle, 2, [3, 2]);
  if (S.start) marker(S.start, "#3ddc97", "S");
  if (S.goal) marker(S.goal, "#ff9f1c", "G");
}

export function stallMarker(p, label) {
  const h = Math.max(0.9, 12 / S.view.scale);
  ctx.fillStyle = "#ff9f1c"; ctx.strokeStyle = "#0d1b2a"; ctx.lineWidth = 1.5 / S.view.scale;
  ctx.beginPath(); ctx.moveTo(p.x, p.y - h); ctx.lineTo(p.x + h * 0.9, p.y + h * 0.6); ctx.lineTo(p.x - h * 0.9, p.y + h * 0.6); ctx.closePath();
  ctx.fill(); ctx.stroke();
  ctx.fillStyle = "#000"; ctx.font = `${h * 0.8}px sans-serif`; ctx.textAlign = "center"; ctx.textBaseline = "middle";
  ctx.fillText(label, p.x, p.y + h * 0.15);
}

export function drawVehicle(veh, radius, k) {
  const x = veh.x_m * k, y = veh.y_m * k, h = veh.heading_rad;
  ctx.strokeStyle = "rgba(61,220,151,0.8)"; ctx.lineWidth = 1.5 / S.view.scale; ctx.setLineDash([3 / S.view.scale, 2 / S.view.scale]);
  ctx.beginPath(); ctx.arc(x, y, radius, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
  // At least 14 screen pixels long, so the vehicle stays visible when zoomed out.
  const L = Math.max(radius * 1.4, 14 / S.view.scale), W = L * 0.55;
  ctx.save(); ctx.translate(x, y); ctx.rotate(h);
  ctx.fillStyle = "#ffffff"; ctx.strokeStyle = "#0d1b2a"; ctx.lineWidth = 2 / S.view.scale;
  ctx.beginPath(); ctx.moveTo(L, 0); ctx.lineTo(-L * 0.7, W); ctx.lineTo(-L * 0.4, 0); ctx.lineTo(-L * 0.7, -W); ctx.closePath();
  ctx.fill(); ctx.stroke(); ctx.restore();
}
