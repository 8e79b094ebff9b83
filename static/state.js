// The viewer's shared state: the page's elements, everything it shows (S),
// and the status line.

import { lost } from "./link.js";

export const $ = (id) => document.getElementById(id);
export const canvas = $("map");
export const ctx = canvas.getContext("2d");

/** Everything the page shows. */
export const S = {
  width: 0, height: 0, resolution: 1,
  blocked: null,          // Uint8Array, 1 = blocked
  start: null, goal: null, // {x, y} cells
  scenario: null,         // the loaded scenario body (obstacles, static events...)
  plan: null,             // the last /plan response
  view: { scale: 10, ox: 0, oy: 0 },
  session: null,          // live session state
  image: null,            // offscreen canvas with one pixel per cell
  // The hull's no-go band: the clearance it is for (m), the grid's version
  // (one more each edit), the key it was built and last asked for.
  band: { clearance_m: 0, version: 0, builtFor: null, asked: null, image: null, pixels: 0, ppc: 1 },
  chart: null,            // a decoded ROS map or bathymetry: georef, lattice, depths
  zones: [],              // no-go zones: rings of points in cell units
  zoneDraft: null,        // the zone being drawn
  painted: new Set(),     // cells painted blocked by hand (drawn dark on a chart)
  current: null,          // the loaded current: {at(x_m, y_m) → [x, y] m/s, max}
  loadedNoGo: null,       // the no_go of a loaded request, sent on as it came
  loadedZoneRings: [],    // its rings in cell units, drawn
  painting: undefined,    // while the mouse paints: true to block, false to erase
  panning: null,          // while the mouse pans: where it started {x, y, ox, oy}
  drag: null,             // while an obstacle is dragged in: {from, to, velocity, capped}
  drawnObstacles: [],     // the moving obstacles as last drawn, for the tooltip
  drawnArrows: 0,         // current arrows in the last drawing
  scaleBar: null,         // the scale bar as last drawn
};

/** Escapes text for an HTML attribute or element (server text, names). */
export const escapeHtml = (text) => String(text).replace(/[&<>"']/g, (c) =>
  ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);

/**
 * Appends `item` to `list`, keeping it under `max` entries: past it, every
 * other entry of the older half goes, so old history thins out while the
 * recent stays whole (amortised O(1) a push). Each entry keeps its own
 * time, so a thinned list still plots and exports truthfully.
 */
export function pushBounded(list, item, max) {
  list.push(item);
  if (list.length <= max) return;
  const half = list.length >> 1;
  let w = 0;
  for (let i = 0; i < half; i += 2) list[w++] = list[i];
  for (let i = half; i < list.length; i++) list[w++] = list[i];
  list.length = w;
}

// ---------- status and errors ----------
/** Shows a status line; with `retry`, a Retry button that runs it. */
export function status(text, isError = false, retry = null) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", isError);
  const button = $("retry");
  button.hidden = !retry;
  button.onclick = retry ? () => { button.hidden = true; retry(); } : null;
}

/** The words for the server's codes (event kinds, end reasons, modes). */
const WORDS = {
  goal_reached: "goal reached", no_path: "no path", timeout: "timed out", collision: "collision",
  stalled: "stalled", stopped: "stopped", encounter: "encounter", avoidance_started: "avoiding",
  avoidance_cleared: "avoidance over", static_added: "static obstacle added", replanned: "replanned",
  replan_failed: "replan failed", obstacle_added: "obstacle added", obstacle_removed: "obstacle removed",
  recovery_started: "recovery started", too_narrow: "too narrow for the hull", unreachable: "unreachable",
  head_on: "head-on", overtaking: "overtaking", crossing: "crossing", tracking: "tracking", avoiding: "avoiding",
  blocked: "blocked", recovering: "recovering", port: "port", starboard: "starboard",
  current_too_strong: "the current is too strong", current_changed: "current changed",
};
export const say = (code) => (code == null ? "" : WORDS[code] || String(code).replace(/_/g, " "));

/** A fetch failure (the server is down or unreachable) in plain words. */
export const unreachableText = (what) =>
  `Cannot reach the server to ${what}: it may be stopped or the network is down.`;

/** Says the server could not be reached to do `what`, and retries `retry` once it is back. */
export function unreachable(what, retry) {
  status(`${unreachableText(what)} The page tries again by itself once it is back.`, true, retry);
  lost(what, retry);
}

/** Rounds a number for exports and display (6 decimals; integers stay). */
export const round6 = (v) => (typeof v === "number" && Number.isFinite(v) ? Math.round(v * 1e6) / 1e6 : v);

/** Turns a failed response into plain words (problem+json detail). */
export async function problemText(res) {
  try {
    const p = await res.json();
    const where = p.pointer ? ` (at ${p.pointer})` : "";
    return `${p.title || res.statusText}: ${p.detail || ""}${where}`;
  } catch {
    return `${res.status} ${res.statusText}`;
  }
}

/** The first input of `ids` whose value is out of its bounds, in words; null when all are in. */
export function outOfBounds(ids) {
  for (const id of ids) {
    const el = $(id);
    // Bounds only: a value between steps is fine.
    if (el.value === "" || !(el.validity.rangeOverflow || el.validity.rangeUnderflow)) continue;
    const name = el.closest("label").firstChild.textContent.trim();
    const lo = el.min !== "" ? Number(el.min) : null, hi = el.max !== "" ? Number(el.max) : null;
    const range = lo !== null && hi !== null ? `from ${lo} to ${+hi.toFixed(3)}` : hi !== null ? `at most ${+hi.toFixed(3)}` : `at least ${lo}`;
    return `${name} must be ${range}${el.dataset.why ? ` (${el.dataset.why})` : ""}; it is ${el.value}.`;
  }
  return null;
}
