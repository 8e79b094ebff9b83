// Editing the mission by hand: undo and redo of painting and zones, a
// zone selected to move its corners or delete it, and start and goal typed
// as positions (lat/lon on a chart on the Earth, map-frame metres
// otherwise).

import { $, S, status } from "./state.js";
import { setCell } from "./grid.js";
import { cellAtGeo, geoAt } from "./chart.js";
import { cellOfMap, mapOfCell } from "./frame.js";

/** Most edits kept to undo. */
const MAX_HISTORY = 200;
const H = { done: [], undone: [] };

function buttons() {
  $("undo").disabled = H.done.length === 0;
  $("redo").disabled = H.undone.length === 0;
  $("delete-zone").disabled = S.selectedZone === null || S.selectedZone === undefined;
}

/** Records an edit `{what, undo(), redo()}` that has just been done. */
export function record(edit) {
  H.done.push(edit);
  if (H.done.length > MAX_HISTORY) H.done.shift();
  H.undone = [];
  buttons();
}

/** Forgets every edit (a new map). */
export function forget() {
  H.done = []; H.undone = []; S.selectedZone = null; S.cornerDrag = null;
  buttons();
}

export function undo() {
  const e = H.done.pop();
  if (!e) { status("Nothing to undo."); return false; }
  e.undo(); H.undone.push(e); S.plan = null; S.selectedZone = null;
  status(`Undone: ${e.what}.`);
  buttons();
  return true;
}

export function redo() {
  const e = H.undone.pop();
  if (!e) { status("Nothing to redo."); return false; }
  e.redo(); H.done.push(e); S.plan = null; S.selectedZone = null;
  status(`Redone: ${e.what}.`);
  buttons();
  return true;
}

// ---------- painting ----------
let stroke = null;

/** Starts a stroke of painting (`blocked` true) or erasing. */
export function beginStroke(blocked) { stroke = { blocked, before: new Map() }; }

/** Paints a cell in the stroke. */
export function paint(x, y) {
  if (!stroke || x < 0 || y < 0 || x >= S.width || y >= S.height) return;
  const i = y * S.width + x;
  if (!stroke.before.has(i)) stroke.before.set(i, S.blocked[i] === 1);
  setCell(x, y, stroke.blocked);
}

/** Ends the stroke; one undo takes it back whole. */
export function endStroke() {
  const st = stroke;
  stroke = null;
  if (!st) return;
  const changed = [...st.before].filter(([, was]) => was !== st.blocked);
  if (!changed.length) return;
  const apply = (blocked) => (entries) => { for (const [i, was] of entries) setCell(i % S.width, Math.floor(i / S.width), blocked === null ? was : blocked); };
  record({
    what: `${st.blocked ? "painted" : "erased"} ${changed.length} cell${changed.length > 1 ? "s" : ""}`,
    undo: () => apply(null)(changed),
    redo: () => apply(st.blocked)(changed),
  });
}

// ---------- zones ----------
const copy = (zones) => zones.map((ring) => ring.map((p) => ({ ...p })));

/** Changes the zones with `change()` as one edit. */
export function changeZones(what, change) {
  const before = copy(S.zones);
  const done = change();
  if (done === false) return false;
  const after = copy(S.zones);
  record({ what, undo: () => { S.zones = copy(before); }, redo: () => { S.zones = copy(after); } });
  return true;
}

/** Whether `p` (cell units) is inside `ring`. */
function inside(ring, p) {
  let c = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const a = ring[i], b = ring[j];
    if ((a.y > p.y) !== (b.y > p.y) && p.x < ((b.x - a.x) * (p.y - a.y)) / (b.y - a.y) + a.x) c = !c;
  }
  return c;
}

/** The index of the topmost zone under `p`, or null. */
export function zoneAt(p) {
  for (let z = S.zones.length - 1; z >= 0; z--) if (inside(S.zones[z], p)) return z;
  return null;
}

/** The corner of the selected zone within 8 screen pixels of `p`, or null. */
export function cornerAt(p) {
  const ring = S.zones[S.selectedZone];
  if (!ring) return null;
  const reach = (8 * devicePixelRatio) / S.view.scale;
  const i = ring.findIndex((c) => Math.hypot(c.x - p.x, c.y - p.y) <= reach);
  return i >= 0 ? i : null;
}

export function selectZone(z) {
  S.selectedZone = z;
  buttons();
  if (z !== null) status(`No-go zone ${z + 1} of ${S.zones.length} selected: drag its corners to move them; Delete removes it.`);
}

/** Starts dragging corner `i` of the selected zone. */
export function beginCornerDrag(i) { S.cornerDrag = { zone: S.selectedZone, corner: i, before: copy(S.zones) }; }

export function dragCorner(p) {
  const d = S.cornerDrag;
  if (d) S.zones[d.zone][d.corner] = { x: p.x, y: p.y };
}

export function endCornerDrag() {
  const d = S.cornerDrag;
  S.cornerDrag = null;
  if (!d) return;
  const before = d.before, after = copy(S.zones);
  record({ what: `moved a corner of zone ${d.zone + 1}`, undo: () => { S.zones = copy(before); }, redo: () => { S.zones = copy(after); } });
  S.plan = null;
}

export function deleteSelectedZone() {
  const z = S.selectedZone;
  if (z === null || z === undefined || !S.zones[z]) return false;
  changeZones(`deleted zone ${z + 1}`, () => { S.zones.splice(z, 1); });
  S.selectedZone = null; S.plan = null;
  buttons();
  status(`No-go zone ${z + 1} deleted (Undo brings it back).`);
  return true;
}

// ---------- typed endpoints ----------
/** A position as typed, in the form the map takes: "lat, lon" on the Earth, "x, y" map metres otherwise. */
export function parsePosition(text) {
  const m = String(text).trim().match(/^(-?\d+(?:\.\d+)?)\s*°?\s*([NSEW])?\s*[,; ]\s*(-?\d+(?:\.\d+)?)\s*°?\s*([NSEW])?\s*(m)?$/i);
  if (!m) return null;
  let a = Number(m[1]), b = Number(m[3]);
  if (/[SW]/i.test(m[2] || "")) a = -a;
  if (/[SW]/i.test(m[4] || "")) b = -b;
  if (S.chart && S.chart.lattice) return cellAtGeo(a, b);
  return cellOfMap({ x_m: a, y_m: b });
}

/** An endpoint as the typed field shows it. */
export function positionText(cell) {
  if (!cell) return "";
  const c = { x: cell.x + 0.5, y: cell.y + 0.5 }, g = geoAt(c);
  if (g) return `${g.lat.toFixed(5)}, ${g.lon.toFixed(5)}`;
  const m = mapOfCell(c);
  return `${m.x_m.toFixed(2)}, ${m.y_m.toFixed(2)}`;
}

/** Shows the endpoints in the typed fields, in the map's form. */
export function showEndpoints() {
  const geo = !!(S.chart && S.chart.lattice);
  for (const [id, c] of [["start-at", S.start], ["goal-at", S.goal]]) {
    $(id).value = positionText(c);
    $(id).placeholder = geo ? "lat, lon" : "x, y m";
    $(id).setAttribute("aria-label", `${id === "start-at" ? "start" : "goal"} position, ${geo ? "latitude and longitude in degrees" : "x east and y north in metres"}`);
  }
}

/** Sets start and goal from the typed fields; says what is wrong with either. */
export function setTypedEndpoints() {
  const out = {};
  for (const [id, which] of [["start-at", "start"], ["goal-at", "goal"]]) {
    const text = $(id).value;
    const form = S.chart && S.chart.lattice ? "lat, lon in degrees (37.9, 23.6)" : "x, y in metres of the map frame (12.5, 4)";
    const p = parsePosition(text);
    if (!p) { status(`The ${which} "${text}" is not a position: type ${form}.`, true); return false; }
    const cell = { x: Math.floor(p.x), y: Math.floor(p.y) };
    if (cell.x < 0 || cell.y < 0 || cell.x >= S.width || cell.y >= S.height) { status(`The ${which} "${text}" is off the map.`, true); return false; }
    if (S.blocked[cell.y * S.width + cell.x]) { status(`The ${which} "${text}" is on a blocked cell: choose a free one.`, true); return false; }
    out[which] = cell;
  }
  S.start = out.start; S.goal = out.goal; S.plan = null;
  status(`Start and goal set: cells (${out.start.x}, ${out.start.y}) and (${out.goal.x}, ${out.goal.y}).`);
  showEndpoints();
  return true;
}
