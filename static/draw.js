// The map: the view (zoom, pan, screen to cell), and the drawing of the
// grid, the paths, the hull's band, the session's vehicle and obstacles.

import { $, S, canvas, ctx } from "./state.js";
import { bandImage } from "./grid.js";
import { COLORS, hexToRgba, pathKey, plannerColour } from "./planners.js";
import { drawCurrents } from "./currents.js";
import { bearingOfGrid, bearingText, cellOfMap, mapOfCell } from "./frame.js";
import { lengthText } from "./units.js";

export function resize() {
  const r = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(r.width * devicePixelRatio));
  canvas.height = Math.max(1, Math.round(r.height * devicePixelRatio));
  draw();
}

/** Room kept around the fitted map for the metre axes and the scale bar, CSS px. */
const MARGIN = { left: 44, top: 22, right: 12, bottom: 34 };

export function fitView() {
  if (!S.width) return;
  const k = devicePixelRatio;
  const w = canvas.width - (MARGIN.left + MARGIN.right) * k, h = canvas.height - (MARGIN.top + MARGIN.bottom) * k;
  const s = Math.max(1e-3, Math.min(w / S.width, h / S.height));
  S.view = { scale: s, ox: MARGIN.left * k + (w - s * S.width) / 2, oy: MARGIN.top * k + (h - s * S.height) / 2 };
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
  // A null breaks the line: a gap in the record is drawn as a gap.
  let pen = false;
  for (const p of points) {
    if (!p) { pen = false; continue; }
    if (pen) ctx.lineTo(p.x, p.y); else { ctx.moveTo(p.x, p.y); pen = true; }
  }
  ctx.stroke();
  ctx.setLineDash([]);
}

/** Zooms by `f` about a point on the canvas (canvas pixels); by default the view's centre. */
export function zoomBy(f, px = canvas.width / 2, py = canvas.height / 2) {
  S.view.ox = px - (px - S.view.ox) * f; S.view.oy = py - (py - S.view.oy) * f; S.view.scale *= f;
}

/** Pans the view so that a point in cell units sits at the centre of the canvas. */
export function centreOn(p) {
  S.view.ox = canvas.width / 2 - p.x * S.view.scale; S.view.oy = canvas.height / 2 - p.y * S.view.scale;
}

export const centre = (c) => ({ x: c.x + 0.5, y: c.y + 0.5 });

export function marker(c, color, label) {
  const p = centre(c);
  ctx.fillStyle = color;
  ctx.beginPath(); ctx.arc(p.x, p.y, Math.max(0.45, 5 / S.view.scale), 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = "#000"; ctx.font = `${Math.max(0.6, 9 / S.view.scale)}px sans-serif`;
  ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.fillText(label, p.x, p.y);
}

/**
 * What the static layer shows: when none of it changed, the frame blits the
 * layer and draws only what moves (the trail, the vehicle, the obstacles,
 * the markers and what the mouse is doing), so a mission streaming states
 * costs a blit and a few paths a frame, not a full redraw.
 */
let layer = null, layerKey = null;
const ids = new WeakMap();
let nextId = 1;
const idOf = (o) => (o && typeof o === "object" ? (ids.get(o) || (ids.set(o, nextId++), ids.get(o))) : String(o));

function staticKey() {
  const v = S.view, s = S.session, b = S.band;
  const boxes = ["show-band", "show-expanded", "show-plan", "show-raw", "show-current"].map((id) => +$(id).checked).join("");
  return [canvas.width, canvas.height, v.scale, v.ox, v.oy, S.imageVersion, idOf(S.image), boxes, b.builtFor, b.clearance_m,
    idOf(S.plan), S.plan && S.plan.stale, idOf(S.current), JSON.stringify(S.zones), S.selectedZone, JSON.stringify(S.zoneDraft),
    idOf(S.loadedZoneRings), s ? idOf(s.plan) : 0, s ? s.replans.length : 0].join("|");
}

export function draw() {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  if (!S.image) { ctx.fillStyle = "#071018"; ctx.fillRect(0, 0, canvas.width, canvas.height); return; }
  const key = staticKey();
  if (key !== layerKey || !layer) {
    drawStatic();
    if (!layer) layer = document.createElement("canvas");
    if (layer.width !== canvas.width || layer.height !== canvas.height) { layer.width = canvas.width; layer.height = canvas.height; }
    const g = layer.getContext("2d");
    g.setTransform(1, 0, 0, 1, 0, 0); g.clearRect(0, 0, layer.width, layer.height); g.drawImage(canvas, 0, 0);
    layerKey = key;
  } else {
    ctx.drawImage(layer, 0, 0);
  }
  const v = S.view;
  ctx.setTransform(v.scale, 0, 0, v.scale, v.ox, v.oy);
  drawDynamic();
}

/** The map, the band, the currents, the zones, the plans, the mission's routes and the axes. */
function drawStatic() {
  ctx.fillStyle = "#071018"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  const v = S.view;
  ctx.setTransform(v.scale, 0, 0, v.scale, v.ox, v.oy);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(S.image, 0, 0);
  const band = $("show-band").checked ? bandImage(draw) : null;
  if (band) ctx.drawImage(band, 0, 0, S.width, S.height);
  drawCurrents();
  drawZones();
  const w = 3;
  if (S.plan && $("show-expanded").checked) {
    // Expanded cells, translucent in each planner's colour (improved on top).
    for (const r of S.plan.results) {
      if (!r.expanded) continue;
      ctx.fillStyle = hexToRgba(plannerColour(r.planner), r.planner === "astar" ? 0.28 : 0.35);
      for (const c of r.expanded) ctx.fillRect(c.x, c.y, 1, 1);
    }
  }
  const showPlan = $("show-plan").checked;
  if (S.plan && showPlan) {
    // A plan made before the mission started is not what the vehicle flies:
    // it stays, faint and dashed, for comparison ("earlier plan" in the legend).
    const stale = !!S.plan.stale;
    const drawn = [];
    for (const r of S.plan.results) {
      if (!r.found) continue;
      if ($("show-raw").checked && !stale) polyline(r.raw_path.map(centre), RAW_INK, 2, [4, 3]);
      // A path the same as one drawn already is dashed over it, so both show.
      const key = pathKey(r.path);
      if (stale) polyline(r.path.map(centre), hexToRgba(plannerColour(r.planner), 0.4), 1.5, [2, 4]);
      else polyline(r.path.map(centre), plannerColour(r.planner), w, drawn.includes(key) ? [7, 7] : []);
      drawn.push(key);
    }
  }
  $("legend-stale").hidden = !(S.plan && S.plan.stale && showPlan);
  const s = S.session;
  S.drawnRoute = null;
  if (s) {
    // The route the mission flies is its latest plan, drawn prominent; earlier ones stay faint.
    const routes = [...(s.plan && s.plan.found ? [s.plan.path] : []), ...s.replans];
    // In the colour of the planner the session plans with.
    const colour = plannerColour(s.plan ? s.plan.planner : "improved_astar");
    if (showPlan) routes.slice(0, -1).forEach((p) => polyline(p.map(centre), hexToRgba(colour, 0.45), 1.5, [3, 3]));
    if (showPlan && routes.length) polyline(routes[routes.length - 1].map(centre), colour, 3.5);
    if (routes.length) S.drawnRoute = { planner: s.plan.planner, path: routes[routes.length - 1] };
  }
  // The narrowest place of the widest route when the hull does not fit.
  for (const r of S.plan ? S.plan.results : []) {
    if (r.no_path && r.no_path.narrowest) {
      const c = centre(r.no_path.narrowest);
      ctx.strokeStyle = COLORS.obstacle; ctx.lineWidth = 3 / S.view.scale;
      ctx.beginPath(); ctx.arc(c.x, c.y, Math.max(0.8, 8 / S.view.scale), 0, 2 * Math.PI); ctx.stroke();
    }
  }
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  drawAxes();
}

/**
 * The controller's estimate of a contact: its centre, its velocity, and
 * the 2σ ellipse of its position (dashed), all in the grid frame the
 * server sends (y down the rows, as the canvas).
 */
function drawEstimate(e, k) {
  const c = { x: e.position_m.x * k, y: e.position_m.y * k };
  ctx.save();
  ctx.strokeStyle = "#ffd166"; ctx.lineWidth = 2 / S.view.scale; ctx.setLineDash([5 / S.view.scale, 3 / S.view.scale]);
  ctx.beginPath();
  ctx.ellipse(c.x, c.y, Math.max(2 * e.sigma_major_m * k, 0.05), Math.max(2 * e.sigma_minor_m * k, 0.05), e.sigma_angle_rad, 0, 2 * Math.PI);
  ctx.stroke(); ctx.setLineDash([]);
  ctx.fillStyle = "#ffd166"; ctx.beginPath(); ctx.arc(c.x, c.y, 2.5 / S.view.scale, 0, 2 * Math.PI); ctx.fill();
  ctx.restore();
  polyline([c, { x: c.x + e.velocity_mps.x * k * 3, y: c.y + e.velocity_mps.y * k * 3 }], "#ffd166", 1.5);
}

/** What moves: the trail, the obstacles, stalls, the vehicle, the markers, and the mouse's and keyboard's marks. */
function drawDynamic() {
  const s = S.session;
  S.drawnObstacles = [];
  if (s) {
    const k = 1 / S.resolution; // metres to cells
    if ($("show-trail").checked) polyline(s.trail, COLORS.trail, 2.5);
    for (const o of s.obstacles) {
      const p = { x: o.position_m.x * k, y: o.position_m.y * k };
      ctx.fillStyle = "rgba(255,89,100,0.75)";
      ctx.beginPath(); ctx.arc(p.x, p.y, o.radius_m * k, 0, 2 * Math.PI); ctx.fill();
      polyline([p, { x: p.x + o.velocity_mps.x * k * 3, y: p.y + o.velocity_mps.y * k * 3 }], COLORS.obstacle, 2);
      if (o.estimate) drawEstimate(o.estimate, k);
      S.drawnObstacles.push({ id: o.id, role: o.role, cell: p, radius: o.radius_m * k, screen: toScreen(p), velocity_mps: o.velocity_mps });
      if (S.selectedObstacle === o.id) {
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2 / S.view.scale; ctx.setLineDash([3 / S.view.scale, 2 / S.view.scale]);
        ctx.beginPath(); ctx.arc(p.x, p.y, o.radius_m * k + 4 / S.view.scale, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
      }
    }
    // Where the vehicle stalled, numbered as in the log.
    let n = 0;
    for (const e of s.events) {
      if (e.kind !== "stalled" || !e.position_m) continue;
      stallMarker({ x: e.position_m.x * k, y: e.position_m.y * k }, String(++n));
    }
    if (s.vehicle) drawVehicle(s.vehicle, s.radius * k, k, !!s.vehicleLost);
  }
  if (S.drag) polyline([S.drag.from, S.drag.to], COLORS.obstacle, 2, [3, 2]);
  if (S.start) marker(S.start, "#3ddc97", "S");
  if (S.goal) marker(S.goal, "#ff9f1c", "G");
  if (S.ruler) polyline([S.ruler.from, S.ruler.to], "#ffffff", 2, [6, 3]);
  if (S.kbd) {
    const c = centre(S.kbd), h = Math.max(0.7, 10 / S.view.scale);
    polyline([{ x: c.x - h, y: c.y }, { x: c.x + h, y: c.y }], "#5bc0eb", 2);
    polyline([{ x: c.x, y: c.y - h }, { x: c.x, y: c.y + h }], "#5bc0eb", 2);
  }
  // Screen-space overlays: grid lines and metre axes, the scale bar,
  // obstacle labels and markers at the edge for obstacles out of view.
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  drawObstacleLabels();
  if (S.drag) dragLabel();
  if (S.ruler) rulerLabel();
}

/** A ruler's distance and bearing, beside its far end. */
export function rulerText(r) {
  const a = mapOfCell(r.from), b = mapOfCell(r.to);
  const d = Math.hypot(b.x_m - a.x_m, b.y_m - a.y_m);
  const bearing = ((Math.atan2(b.x_m - a.x_m, b.y_m - a.y_m) * 180) / Math.PI + 360) % 360;
  return `${lengthText(d)}, bearing ${bearingText(bearing)}`;
}

function rulerLabel() {
  const k = devicePixelRatio, p = toScreen(S.ruler.to), text = rulerText(S.ruler);
  ctx.font = `${12 * k}px sans-serif`; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
  ctx.fillStyle = "#000c"; ctx.fillRect(p.x + 8 * k, p.y - 20 * k, ctx.measureText(text).width + 8 * k, 18 * k);
  ctx.fillStyle = "#ffffff"; ctx.fillText(text, p.x + 12 * k, p.y - 4 * k);
}

/** The no-go zones, and the one being drawn. */
function drawZones() {
  (S.zones || []).forEach((ring, z) => {
    const selected = S.selectedZone === z;
    ctx.lineWidth = (selected ? 3.5 : 2) / S.view.scale;
    ctx.beginPath();
    ring.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
    ctx.closePath();
    ctx.fillStyle = selected ? "rgba(255,60,80,0.45)" : "rgba(255,60,80,0.3)"; ctx.fill();
    ctx.strokeStyle = selected ? "#ffffff" : "#ff3c50"; ctx.stroke();
    if (selected) {
      // Its corners, to drag.
      ctx.fillStyle = "#ffffff";
      for (const p of ring) ctx.fillRect(p.x - 4 / S.view.scale, p.y - 4 / S.view.scale, 8 / S.view.scale, 8 / S.view.scale);
    }
  });
  ctx.lineWidth = 2 / S.view.scale;
  // A loaded request's zones: each ring outlined (holes too), filled even-odd.
  const loaded = S.loadedZoneRings || [];
  if (loaded.length) {
    ctx.beginPath();
    for (const ring of loaded) ring.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
    ctx.fillStyle = "rgba(255,60,80,0.3)"; ctx.fill("evenodd");
    ctx.strokeStyle = "#ff3c50"; ctx.stroke();
  }
  const d = S.zoneDraft;
  if (d && d.length) {
    polyline(d.length > 1 ? d : [d[0], d[0]], "#ff3c50", 2, [5, 4]);
    ctx.fillStyle = "#ff3c50";
    for (const p of d) { ctx.beginPath(); ctx.arc(p.x, p.y, 3 / S.view.scale, 0, 2 * Math.PI); ctx.fill(); }
  }
}

/** A length for a label: metres, or kilometres from 1 km. */
export const lengthLabel = (m) => (m >= 1000 ? `${+(m / 1000).toFixed(3)} km` : `${+m.toFixed(3)} m`);

const tickLabel = (m, step) => (step >= 1000 ? `${+(m / 1000).toFixed(3)}` : `${+m.toFixed(3)}`);

/** Dark dashes for the raw search paths: readable on the pale free cells. */
const RAW_INK = "#1b4f8a";

/** A point in cells on the screen, in canvas pixels. */
export const toScreen = (p) => ({ x: S.view.ox + p.x * S.view.scale, y: S.view.oy + p.y * S.view.scale });

/** A round step in metres that is about `px` canvas pixels long. */
function niceMetres(px) {
  const m = (px / S.view.scale) * S.resolution;
  const mag = 10 ** Math.floor(Math.log10(m));
  return [1, 2, 5, 10].map((f) => f * mag).find((v) => v >= m);
}

function drawAxes() {
  const k = devicePixelRatio, v = S.view;
  ctx.font = `${12 * k}px sans-serif`;
  // Grid lines on the cells once they are large enough to tell apart.
  if (v.scale >= 14 * k) {
    ctx.strokeStyle = "rgba(13,27,42,0.25)"; ctx.lineWidth = 1;
    ctx.beginPath();
    const x0 = Math.max(0, Math.floor(-v.ox / v.scale)), x1 = Math.min(S.width, Math.ceil((canvas.width - v.ox) / v.scale));
    const y0 = Math.max(0, Math.floor(-v.oy / v.scale)), y1 = Math.min(S.height, Math.ceil((canvas.height - v.oy) / v.scale));
    for (let x = x0; x <= x1; x++) { ctx.moveTo(v.ox + x * v.scale, v.oy + y0 * v.scale); ctx.lineTo(v.ox + x * v.scale, v.oy + y1 * v.scale); }
    for (let y = y0; y <= y1; y++) { ctx.moveTo(v.ox + x0 * v.scale, v.oy + y * v.scale); ctx.lineTo(v.ox + x1 * v.scale, v.oy + y * v.scale); }
    ctx.stroke();
  }
  // Map-frame metre ticks along the top (x, east) and left (y, north) edges.
  const step = niceMetres(80 * k), o = mapOfCell({ x: 0, y: S.height }); // the origin corner, map frame
  ctx.fillStyle = "#9fb3c8"; ctx.strokeStyle = "#9fb3c8"; ctx.lineWidth = 1;
  ctx.textAlign = "center"; ctx.textBaseline = "bottom";
  const top = Math.max(14 * k, v.oy), left = Math.max(4 * k, v.ox);
  const x1m = o.x_m + S.width * S.resolution, y1m = o.y_m + S.height * S.resolution;
  const xTicks = [], yTicks = [];
  for (let xm = Math.ceil(o.x_m / step - 1e-9) * step; xm <= x1m + 1e-9; xm += step) {
    const sx = v.ox + cellOfMap({ x_m: xm, y_m: 0 }).x * v.scale;
    if (sx < left || sx > canvas.width - 4 * k) continue;
    ctx.beginPath(); ctx.moveTo(sx, top); ctx.lineTo(sx, top - 4 * k); ctx.stroke();
    ctx.fillText(tickLabel(xm, step), sx, top - 4 * k);
    xTicks.push({ m: xm, px: sx });
  }
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (let ym = Math.ceil(o.y_m / step - 1e-9) * step; ym <= y1m + 1e-9; ym += step) {
    const sy = v.oy + cellOfMap({ x_m: o.x_m, y_m: ym }).y * v.scale;
    if (sy < top + 14 * k || sy > canvas.height - 4 * k) continue;
    ctx.beginPath(); ctx.moveTo(left, sy); ctx.lineTo(left + 4 * k, sy); ctx.stroke();
    ctx.fillText(tickLabel(ym, step), left - 2 * k, sy);
    yTicks.push({ m: ym, px: sy });
  }
  // The axes' names, in the margin under the map: the map frame's, in its unit.
  const unit = step >= 1000 ? "km" : "m";
  const names = `axes: x east, y north, ${unit} (map frame)`;
  ctx.textAlign = "left"; ctx.textBaseline = "bottom"; ctx.fillStyle = "#e6edf3";
  ctx.fillText(names, 6 * k, canvas.height - 8 * k);
  S.axes = { step_m: step, frame: "map", names, xTicks, yTicks };
  // The scale bar, bottom right.
  const bar = step * v.scale / S.resolution, bx = canvas.width - bar - 14 * k, by = canvas.height - 12 * k;
  ctx.fillStyle = "#000a"; ctx.fillRect(bx - 6 * k, by - 18 * k, bar + 12 * k, 24 * k);
  ctx.fillStyle = "#e6edf3"; ctx.fillRect(bx, by - 3 * k, bar, 3 * k);
  ctx.textAlign = "center"; ctx.textBaseline = "bottom";
  ctx.fillText(lengthLabel(step), bx + bar / 2, by - 4 * k);
  S.scaleBar = { metres: step, pixels: bar };
}

/** Obstacle ids beside them, and an arrow at the edge for those out of view. */
function drawObstacleLabels() {
  const k = devicePixelRatio, pad = 16 * k;
  ctx.font = `bold ${12 * k}px sans-serif`; ctx.textBaseline = "middle";
  for (const o of S.drawnObstacles) {
    const { x, y } = o.screen;
    const inside = x >= 0 && y >= 0 && x <= canvas.width && y <= canvas.height;
    o.onScreen = inside;
    if (inside) {
      ctx.textAlign = "left"; ctx.fillStyle = "#000b";
      const label = o.role ? `${o.id} · ${o.role.replace(/_/g, " ")}` : o.id;
      const tw = ctx.measureText(label).width, r = o.radius * S.view.scale;
      ctx.fillRect(x + r + 3 * k, y - 8 * k, tw + 6 * k, 16 * k);
      ctx.fillStyle = "#ff8a93"; ctx.fillText(label, x + r + 6 * k, y);
      continue;
    }
    // Clamp to the edge and point towards it.
    const cx = canvas.width / 2, cy = canvas.height / 2;
    const t = Math.min((cx - pad) / Math.abs(x - cx || 1e-9), (cy - pad) / Math.abs(y - cy || 1e-9));
    const ex = cx + (x - cx) * t, ey = cy + (y - cy) * t, a = Math.atan2(y - cy, x - cx);
    o.edge = { x: ex, y: ey };
    ctx.save(); ctx.translate(ex, ey); ctx.rotate(a);
    ctx.fillStyle = COLORS.obstacle; ctx.beginPath(); ctx.moveTo(10 * k, 0); ctx.lineTo(-6 * k, 7 * k); ctx.lineTo(-6 * k, -7 * k); ctx.closePath(); ctx.fill();
    ctx.restore();
    ctx.fillStyle = "#ff8a93"; ctx.textAlign = x > cx ? "right" : "left";
    ctx.fillText(`${o.id} ${(Math.hypot(x - ex, y - ey) / S.view.scale * S.resolution).toFixed(0)} m`, ex + (x > cx ? -14 * k : 14 * k), ey + (y > cy ? -12 * k : 12 * k));
  }
}

/** While dragging a moving obstacle: its speed and course. */
function dragLabel() {
  const k = devicePixelRatio, p = toScreen(S.drag.to), v = S.drag.velocity;
  if (!v) return;
  ctx.font = `${12 * k}px sans-serif`; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
  const text = `${Math.hypot(v.x, v.y).toFixed(2)} m/s, course ${bearingText(bearingOfGrid(v))}${S.drag.capped ? " (capped)" : ""}`;
  ctx.fillStyle = "#000b"; ctx.fillRect(p.x + 8 * k, p.y - 20 * k, ctx.measureText(text).width + 8 * k, 18 * k);
  ctx.fillStyle = "#ff8a93"; ctx.fillText(text, p.x + 12 * k, p.y - 4 * k);
}


export function stallMarker(p, label) {
  const h = Math.max(0.9, 12 / S.view.scale);
  ctx.fillStyle = "#ff9f1c"; ctx.strokeStyle = "#0d1b2a"; ctx.lineWidth = 1.5 / S.view.scale;
  ctx.beginPath(); ctx.moveTo(p.x, p.y - h); ctx.lineTo(p.x + h * 0.9, p.y + h * 0.6); ctx.lineTo(p.x - h * 0.9, p.y + h * 0.6); ctx.closePath();
  ctx.fill(); ctx.stroke();
  ctx.fillStyle = "#000"; ctx.font = `${h * 0.8}px sans-serif`; ctx.textAlign = "center"; ctx.textBaseline = "middle";
  ctx.fillText(label, p.x, p.y + h * 0.15);
}

/** The vehicle; `lost`: where it was last seen, hollow and grey (the link is down). */
export function drawVehicle(veh, radius, k, lost = false) {
  const x = veh.x_m * k, y = veh.y_m * k, h = veh.heading_rad;
  ctx.strokeStyle = "rgba(61,220,151,0.8)"; ctx.lineWidth = 1.5 / S.view.scale; ctx.setLineDash([3 / S.view.scale, 2 / S.view.scale]);
  ctx.beginPath(); ctx.arc(x, y, radius, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
  // At least 14 screen pixels long, so the vehicle stays visible when zoomed out.
  const L = Math.max(radius * 1.4, 14 / S.view.scale), W = L * 0.55;
  ctx.save(); ctx.translate(x, y); ctx.rotate(h);
  ctx.fillStyle = lost ? "rgba(160,170,180,0.35)" : "#ffffff"; ctx.strokeStyle = lost ? "#a0aab4" : "#0d1b2a"; ctx.lineWidth = 2 / S.view.scale;
  if (lost) ctx.setLineDash([3 / S.view.scale, 3 / S.view.scale]);
  ctx.beginPath(); ctx.moveTo(L, 0); ctx.lineTo(-L * 0.7, W); ctx.lineTo(-L * 0.4, 0); ctx.lineTo(-L * 0.7, -W); ctx.closePath();
  ctx.fill(); ctx.stroke(); ctx.setLineDash([]); ctx.restore();
}
