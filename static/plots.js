// The tracking curves of a session against time: heading (planned and
// actual, unwrapped so that ±π is one line), cross-track error, and surge
// and yaw rate on scales of their own, in the map frame (angles
// counter-clockwise from east). Axes carry ticks, units and a zero line;
// series labels sit in a strip above the curves; gaps in the record are
// shaded. Long missions are drawn from decimated series, a few times a
// second.

import { $, S } from "./state.js";
import { draw } from "./draw.js";
import { COLORS } from "./planners.js";

const FONT_PX = 12;
const INK = "#9fb3c8", GRID = "#27415c", ZERO = "#5b7a99";

/**
 * Unwraps an angle series (rad): each value is moved by a multiple of 2π
 * to within π of the one before, so that a heading crossing ±π stays
 * continuous. `near`, when given, is a series the first value starts near.
 */
export function unwrap(values, near) {
  const out = [];
  const twoPi = 2 * Math.PI;
  values.forEach((v, i) => {
    const prev = i ? out[i - 1] : near !== undefined ? near : v;
    out.push(v + twoPi * Math.round((prev - v) / twoPi));
  });
  return out;
}

/** The heading series as plotted: actual unwrapped, planned unwrapped and kept beside it. */
export function headingSeries(samples) {
  const actual = unwrap(samples.map((p) => p.heading_rad));
  const planned = [];
  samples.forEach((p, i) => {
    // Each planned value is taken within π of the actual heading then, so
    // the two lines stay comparable through any number of turns.
    const v = p.planned_heading_rad, twoPi = 2 * Math.PI;
    planned.push(v + twoPi * Math.round((actual[i] - v) / twoPi));
  });
  return { actual, planned };
}

/** Round tick values for the range [lo, hi]: about `n` of them. */
function ticks(lo, hi, n) {
  const step0 = (hi - lo) / Math.max(n, 1);
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((s) => s >= step0) || 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(Math.abs(v) < 1e-12 ? 0 : v);
  return { values: out, step };
}

const fmt = (v, step) => v.toFixed(Math.max(0, -Math.floor(Math.log10(step))));

/**
 * Draws series against time on canvas `id`. Each series: { values, color,
 * label, axis } with axis 0 (left) or 1 (right); `axes` gives each axis's
 * unit. An empty plot says so.
 */
function plot(id, times, series, axes, gaps = null) {
  const c = $(id), g = c.getContext("2d");
  fit(c);
  const k = devicePixelRatio;
  g.fillStyle = "#071018"; g.fillRect(0, 0, c.width, c.height);
  g.font = `${FONT_PX * k}px sans-serif`; g.textBaseline = "middle";
  if (times.length < 2) {
    g.fillStyle = INK; g.textAlign = "center";
    g.fillText("waiting for data", c.width / 2, c.height / 2);
    c.dataset.state = "empty";
    return;
  }
  c.dataset.state = "drawn";
  const left = 46 * k, right = (axes.length > 1 ? 46 : 10) * k, top = 20 * k, bottom = 18 * k;
  const w = c.width - left - right, h = c.height - top - bottom;
  const t0 = times[0], t1 = times[times.length - 1];
  const X = (t) => left + ((t - t0) / Math.max(t1 - t0, 1e-9)) * w;
  const scales = axes.map((unit, a) => {
    let lo = 0, hi = 0; // the zero line is always in range
    for (const s of series) if (s.axis === a) for (const v of s.values) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
    const pad = (hi - lo) * 0.05;
    return { unit, lo: lo - pad, hi: hi + pad };
  });
  const Y = (a, v) => top + h - ((v - scales[a].lo) / (scales[a].hi - scales[a].lo)) * h;
  // Time axis.
  g.strokeStyle = GRID; g.lineWidth = 1; g.fillStyle = INK; g.textAlign = "center";
  const tt = ticks(t0, t1, Math.max(2, Math.floor(w / (70 * k))));
  for (const t of tt.values) {
    g.beginPath(); g.moveTo(X(t), top); g.lineTo(X(t), top + h); g.stroke();
    g.fillText(`${fmt(t, tt.step)} s`, X(t), c.height - bottom / 2);
  }
  // Value axes, each with its ticks and unit, and the zero line.
  scales.forEach((sc, a) => {
    const yt = ticks(sc.lo, sc.hi, Math.max(2, Math.floor(h / (28 * k))));
    g.textAlign = a === 0 ? "right" : "left";
    const x = a === 0 ? left - 4 * k : left + w + 4 * k;
    for (const v of yt.values) {
      if (a === 0) { g.strokeStyle = GRID; g.beginPath(); g.moveTo(left, Y(a, v)); g.lineTo(left + w, Y(a, v)); g.stroke(); }
      g.fillStyle = axes.length > 1 ? series.find((s) => s.axis === a).color : INK;
      g.fillText(fmt(v, yt.step), x, Y(a, v));
    }
    g.strokeStyle = ZERO; g.lineWidth = 1.5 * k;
    if (a === 0) { g.beginPath(); g.moveTo(left, Y(a, 0)); g.lineTo(left + w, Y(a, 0)); g.stroke(); }
    g.fillStyle = INK; g.textAlign = a === 0 ? "left" : "right";
    g.fillText(sc.unit, a === 0 ? 2 * k : c.width - 2 * k, top / 2);
  });
  // The curves, clipped to the plot area; where states are missing, a
  // hatched band and no line across it.
  g.save(); g.beginPath(); g.rect(left, top, w, h); g.clip();
  for (const gap of gaps || []) {
    g.fillStyle = "rgba(255,89,100,0.25)";
    g.fillRect(X(gap.after_t_s), top, Math.max(1, X(gap.before_t_s) - X(gap.after_t_s)), h);
  }
  const G = gaps || [];
  for (const s of series) {
    g.strokeStyle = s.color; g.lineWidth = 1.5 * k; g.beginPath();
    let gi = 0; // gaps are in time order: walk them with the samples
    s.values.forEach((v, i) => {
      let broken = false;
      if (i) {
        while (gi < G.length && G[gi].before_t_s < times[i - 1]) gi++;
        broken = gi < G.length && times[i - 1] <= G[gi].after_t_s && times[i] >= G[gi].before_t_s;
      }
      if (i && !broken) g.lineTo(X(times[i]), Y(s.axis, v)); else g.moveTo(X(times[i]), Y(s.axis, v));
    });
    g.stroke();
  }
  g.restore();
  c.dataset.gaps = String((gaps || []).length);
  // Labels in the strip above the curves.
  let lx = left + 40 * k;
  g.textAlign = "left";
  for (const s of series) {
    g.fillStyle = s.color; g.fillRect(lx, top / 2 - 2 * k, 12 * k, 4 * k);
    g.fillText(s.label, lx + 16 * k, top / 2);
    lx += g.measureText(s.label).width + 30 * k;
  }
}

/** Canvas pixels of a plot's curve area: the buckets a series is decimated to. */
const BUCKETS = 400;

/** Sizes a canvas to its box (only when that changed: a resize clears and reallocates it). */
function fit(c) {
  const r = c.getBoundingClientRect(), k = devicePixelRatio;
  const w = Math.max(1, Math.round(r.width * k)), h = Math.max(1, Math.round(r.height * k));
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
}

export function drawPlots() {
  const s = S.session;
  const st = s ? s.samples : null;
  const n = st ? st.length : 0;
  // Decimated: in each of BUCKETS columns the first, the lowest and the
  // highest sample of the series that matters most, so a spike still shows.
  const pick = (name) => (n ? st.decimated(name, BUCKETS) : []);
  const values = (idx, name, sign = 1) => idx.map((i) => sign * st.col(name, i));
  const times = (idx) => idx.map((i) => st.col("t_s", i));
  // Headings and the yaw rate in the map frame: counter-clockwise from east.
  let idx = pick("heading_unwrapped_rad");
  plot("heading-plot", times(idx), [
    { values: values(idx, "planned_unwrapped_rad", -1), color: COLORS.improved_astar, label: "planned heading", axis: 0 },
    { values: values(idx, "heading_unwrapped_rad", -1), color: COLORS.trail, label: "actual heading", axis: 0 },
  ], ["rad"], st && st.gaps);
  idx = pick("cross_track_error_m");
  plot("cte-plot", times(idx), [
    { values: values(idx, "cross_track_error_m"), color: COLORS.obstacle, label: "cross-track error", axis: 0 },
  ], ["m"], st && st.gaps);
  idx = pick("yaw_rate_radps");
  plot("speed-plot", times(idx), [
    { values: values(idx, "surge_mps"), color: COLORS.raw, label: "surge", axis: 0 },
    { values: values(idx, "yaw_rate_radps", -1), color: COLORS.astar, label: "yaw rate", axis: 1 },
  ], ["m/s", "rad/s"], st && st.gaps);
}

/** Plots are redrawn at most this often while states pour in, ms. */
const PLOT_EVERY_MS = 250;
let drawPending = false, lastPlots = -Infinity;
const frameHooks = [];

/** Runs `f` once a frame, after the map is drawn (the badge, the progress line). */
export function onFrame(f) { frameHooks.push(f); }

export function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame((now) => {
    drawPending = false;
    draw();
    for (const f of frameHooks) f();
    const s = S.session;
    // Plots at most 4 times a second, and once more at the end.
    if (now - lastPlots >= PLOT_EVERY_MS || !s || s.summary) { lastPlots = now; drawPlots(); }
    else if (!plotTimer) plotTimer = setTimeout(() => { plotTimer = null; scheduleDraw(); }, PLOT_EVERY_MS);
  });
}
let plotTimer = null;
