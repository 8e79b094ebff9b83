// The map's input: the mouse by edit mode (pan, start, goal, paint, erase,
// moving and static obstacles, zones, select, ruler), the wheel, and the
// keyboard (shortcuts, arrows to pan, + and − to zoom about the centre, a
// keyboard cursor that does what a click does).

import { $, S, canvas, status } from "./state.js";
import { centreOn, draw, fitView, rulerText, toCell, zoomBy } from "./draw.js";
import { plan, renderMetrics } from "./planning.js";
import { lastEncounters, running, send, togglePause } from "./session.js";
import { addZonePoint, closeZone, describePoint } from "./chart.js";
import { beginCornerDrag, beginStroke, changeZones, cornerAt, deleteSelectedZone, dragCorner, endCornerDrag, endStroke, paint, redo, selectZone, showEndpoints, undo, zoneAt } from "./edit.js";
import { bearingOfGrid, bearingText } from "./frame.js";

/** m/s of obstacle velocity per metre of drag. */
const DRAG_MPS_PER_M = 0.25;

const mode = () => document.querySelector("input[name=mode]:checked").value;
const inside = (cell) => cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height;
const blockedAt = (cell) => !!S.blocked[cell.y * S.width + cell.x];

/** The velocity a drag gives (0.25 m/s a metre of drag), capped at the server's fastest. */
function dragVelocity(from, to) {
  const r = S.resolution, max = (S.limits && S.limits.max_obstacle_speed_mps) || 10;
  let v = { x: (to.x - from.x) * r * DRAG_MPS_PER_M, y: (to.y - from.y) * r * DRAG_MPS_PER_M };
  const speed = Math.hypot(v.x, v.y), capped = speed > max;
  if (capped) v = { x: (v.x / speed) * max, y: (v.y / speed) * max };
  return { v, capped };
}

/** The moving obstacle drawn at a point of the canvas (CSS pixels from its corner), if any. */
function obstacleAt(px, py) {
  const k = devicePixelRatio;
  return (S.drawnObstacles || []).find((o) => {
    const { x, y } = o.onScreen ? o.screen : o.edge || o.screen;
    return Math.hypot(px * k - x, py * k - y) <= Math.max(o.radius * S.view.scale, 10 * k);
  });
}

/** The moving obstacle under the mouse, if any: its id, speed, course and closest approach. */
function obstacleTip(ev) {
  const r = canvas.getBoundingClientRect();
  const hit = obstacleAt(ev.clientX - r.left, ev.clientY - r.top);
  const tip = $("tip");
  if (!hit || !S.session) { tip.hidden = true; return; }
  const v = hit.velocity_mps, cpa = lastEncounters(S.session)[hit.id];
  tip.textContent = `${hit.id}\nspeed ${Math.hypot(v.x, v.y).toFixed(2)} m/s, course ${bearingText(bearingOfGrid(v))}\n` +
    (cpa ? `closest approach ${cpa.cpa_distance_m.toFixed(2)} m, ${cpa.cpa_time_s.toFixed(1)} s after t = ${cpa.t_s.toFixed(1)} s` : "no encounter predicted");
  tip.style.left = `${ev.clientX - r.left + 14}px`; tip.style.top = `${ev.clientY - r.top + 14}px`;
  tip.hidden = false;
}

/** Selects a moving obstacle (null: none), and wakes the Remove button. */
function selectObstacle(id) {
  S.selectedObstacle = id;
  $("remove-obstacle").disabled = !id;
  if (id) status(`Obstacle ${id} selected: Remove obstacle (or Delete) takes it out of the mission.`);
}

export function removeSelectedObstacle() {
  const id = S.selectedObstacle;
  if (!id) return false;
  if (!send({ type: "remove_obstacle", id })) { status("The mission is not running: there is nothing to remove the obstacle from.", true); return false; }
  selectObstacle(null);
  status(`Removing obstacle ${id}…`);
  return true;
}

/** What a click does at point `c` (cell units), in the current edit mode. */
function act(c, ev = null) {
  const cell = { x: Math.floor(c.x), y: Math.floor(c.y) }, m = mode();
  if (m === "pan") { if (ev) S.panning = { x: ev.clientX, y: ev.clientY, ox: S.view.ox, oy: S.view.oy }; return; }
  if (m === "ruler") { S.ruler = { from: c, to: c }; S.measuring = !!ev; $("ruler-readout").textContent = rulerText(S.ruler); return; }
  if (m === "select") {
    const r = canvas.getBoundingClientRect();
    const hit = ev ? obstacleAt(ev.clientX - r.left, ev.clientY - r.top) : null;
    if (hit) { selectObstacle(hit.id); selectZone(null); return; }
    selectObstacle(null);
    const corner = cornerAt(c);
    if (corner !== null && ev) { beginCornerDrag(corner); return; }
    const z = zoneAt(c);
    selectZone(z);
    if (z === null) status("Nothing selected: click inside a no-go zone or on a moving obstacle.");
    return;
  }
  if (!inside(cell)) return;
  if (m === "start" || m === "goal") {
    if (blockedAt(cell)) { status(`(${cell.x}, ${cell.y}) is a blocked cell: the ${m} must be on a free one.`, true); return; }
    S[m] = cell; S.plan = null; renderMetrics(); showEndpoints(); status(`${m === "start" ? "Start" : "Goal"} set to (${cell.x}, ${cell.y}).`);
    return;
  }
  if (m === "paint" || m === "erase") {
    beginStroke(m === "paint"); paint(cell.x, cell.y); S.plan = null;
    if (!ev) endStroke(); else S.painting = m === "paint";
    return;
  }
  if (m === "static") {
    if (!running()) { status("Start a simulation first: static obstacles are dropped into a running mission.", true); return; }
    send({ type: "add_static", cells: [cell] });
    return;
  }
  if (m === "zone") { addZonePoint(c); return; }
  if (m === "inject") {
    if (!running()) { status("Start a simulation first: moving obstacles join a running mission.", true); return; }
    if (ev) S.drag = { from: c, to: c, velocity: { x: 0, y: 0 }, capped: false };
  }
}

/** Closes the zone being drawn, as one edit. */
function finishZone() {
  changeZones("drew a zone", () => closeZone());
  renderMetrics();
}

let obstacleCount = 0;

export function initInput(startOrConfirm) {
  canvas.addEventListener("mousedown", (ev) => {
    canvas.focus();
    $("hint").hidden = true;
    act(toCell(ev), ev);
    draw();
  });

  canvas.addEventListener("mousemove", (ev) => {
    const c = toCell(ev);
    const cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
    $("cursor").textContent = inside(cell) ? describePoint(c) : "cell –";
    obstacleTip(ev);
    if (S.panning) {
      S.view.ox = S.panning.ox + (ev.clientX - S.panning.x) * devicePixelRatio;
      S.view.oy = S.panning.oy + (ev.clientY - S.panning.y) * devicePixelRatio;
      if (S.follow) { S.follow = false; $("follow").checked = false; status("Follow is off: the map was panned."); }
      draw();
    } else if (S.painting !== undefined && ev.buttons === 1) {
      paint(cell.x, cell.y); draw();
    } else if (S.cornerDrag && ev.buttons === 1) {
      dragCorner(c); draw();
    } else if (S.measuring && ev.buttons === 1) {
      S.ruler.to = c; $("ruler-readout").textContent = rulerText(S.ruler); draw();
    } else if (S.drag) {
      S.drag.to = c;
      const { v, capped } = dragVelocity(S.drag.from, c);
      S.drag.velocity = v; S.drag.capped = capped;
      draw();
    }
  });

  canvas.addEventListener("mouseleave", () => {
    $("cursor").textContent = "cell –";
    $("tip").hidden = true;
  });

  window.addEventListener("mouseup", () => {
    S.panning = null; S.measuring = false;
    if (S.painting !== undefined) { S.painting = undefined; endStroke(); }
    if (S.cornerDrag) { endCornerDrag(); renderMetrics(); draw(); }
    if (S.drag) {
      const { from, to } = S.drag;
      S.drag = null;
      const r = S.resolution, { v } = dragVelocity(from, to);
      send({
        type: "add_obstacle", id: `user-${++obstacleCount}`,
        position_m: { x: from.x * r, y: from.y * r }, velocity_mps: v, radius_m: 0.5 * r,
      });
      draw();
    }
  });

  canvas.addEventListener("dblclick", () => {
    if (mode() !== "zone" || !S.zoneDraft) return;
    // The double-click's two presses each added the same corner.
    const d = S.zoneDraft;
    while (d.length > 1 && Math.hypot(d[d.length - 1].x - d[d.length - 2].x, d[d.length - 1].y - d[d.length - 2].y) < 1e-6) d.pop();
    finishZone(); draw();
  });

  canvas.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    const r = canvas.getBoundingClientRect();
    zoomBy(Math.exp(-ev.deltaY * 0.0015), (ev.clientX - r.left) * devicePixelRatio, (ev.clientY - r.top) * devicePixelRatio);
    draw();
  }, { passive: false });

  // Shortcuts work wherever the focus is, except while typing: a click on an
  // edit mode, a checkbox or a select must not take Space away from pausing.
  document.addEventListener("keydown", (ev) => {
    const t = ev.target;
    const typing = (t.tagName === "INPUT" && !["radio", "checkbox", "button", "file"].includes(t.type)) || t.tagName === "TEXTAREA";
    if (typing || ev.metaKey || ev.altKey || $("token-dialog").open) return;
    const key = ev.key.length === 1 ? ev.key.toLowerCase() : ev.key;
    if (ev.ctrlKey) {
      const edit = { z: undo, y: redo }[key];
      if (edit) { ev.preventDefault(); edit(); draw(); }
      return;
    }
    const pan = { ArrowLeft: [1, 0], ArrowRight: [-1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[key];
    if (pan && t.tagName === "INPUT" && t.type === "radio") return; // the radio group's own arrows
    if (pan && S.kbd) {
      // The keyboard cursor moves a cell (Shift: ten).
      const n = ev.shiftKey ? 10 : 1;
      S.kbd = { x: Math.min(S.width - 1, Math.max(0, S.kbd.x - pan[0] * n)), y: Math.min(S.height - 1, Math.max(0, S.kbd.y - pan[1] * n)) };
      $("cursor").textContent = describePoint({ x: S.kbd.x + 0.5, y: S.kbd.y + 0.5 });
      ev.preventDefault(); draw();
      return;
    }
    if (pan) {
      const step = 60 * devicePixelRatio;
      S.view.ox += pan[0] * step; S.view.oy += pan[1] * step;
      ev.preventDefault(); draw();
      return;
    }
    if (S.kbd && key === "Enter") {
      ev.preventDefault();
      act({ x: S.kbd.x + 0.5, y: S.kbd.y + 0.5 });
      draw();
      return;
    }
    if (S.zoneDraft && (key === "Enter" || key === "Escape" || (key === "z" && S.kbd))) {
      ev.preventDefault();
      if (key === "Escape") { S.zoneDraft = null; status("No-go zone dropped."); } else finishZone();
      draw();
      return;
    }
    if (key === "Escape" && (S.kbd || S.ruler)) { S.kbd = null; S.ruler = null; $("ruler-readout").textContent = ""; draw(); return; }
    if ((key === "Delete" || key === "Backspace") && (S.selectedZone !== null && S.selectedZone !== undefined || S.selectedObstacle)) {
      ev.preventDefault();
      if (S.selectedObstacle) removeSelectedObstacle(); else { deleteSelectedZone(); renderMetrics(); }
      draw();
      return;
    }
    const actions = {
      p: () => plan(),
      s: () => startOrConfirm(),
      " ": () => togglePause(),
      f: () => { $("follow").checked = !$("follow").checked; $("follow").onchange(); },
      k: () => {
        S.kbd = S.kbd ? null : S.start ? { ...S.start } : { x: Math.floor(S.width / 2), y: Math.floor(S.height / 2) };
        status(S.kbd ? "Keyboard cursor: arrows move it (Shift: 10 cells), Enter does what a click does in the chosen edit mode, Z closes a zone, Esc or K hides it." : "Keyboard cursor hidden.");
        if (S.kbd) $("cursor").textContent = describePoint({ x: S.kbd.x + 0.5, y: S.kbd.y + 0.5 });
        draw();
      },
      0: () => { fitView(); draw(); },
      "+": () => { zoomBy(1.25); draw(); },
      "=": () => { zoomBy(1.25); draw(); },
      "-": () => { zoomBy(1 / 1.25); draw(); },
    }[key];
    if (!actions) return;
    if (t.tagName === "SELECT" && key !== " " && key !== "s" && key !== "p") return; // keep the select's own keys
    ev.preventDefault();
    actions();
  }, true);

  $("follow").onchange = () => {
    S.follow = $("follow").checked;
    if (S.follow && S.session && S.session.vehicle) centreOnVehicle();
    draw();
  };
  $("undo").onclick = () => { undo(); renderMetrics(); draw(); };
  $("redo").onclick = () => { redo(); renderMetrics(); draw(); };
  $("delete-zone").onclick = () => { deleteSelectedZone(); renderMetrics(); draw(); };
  $("remove-obstacle").onclick = () => { removeSelectedObstacle(); draw(); };
}

/** Keeps the vehicle at the centre of the map (follow mode). */
export function centreOnVehicle() {
  const v = S.session && S.session.vehicle;
  if (v) centreOn({ x: v.x_m / S.resolution, y: v.y_m / S.resolution });
}

