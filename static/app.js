// auv-planner mission viewer: draws the grid, the planners' paths and a
// live DWA session; talks to the REST API and the WebSocket of this server.
// The page's input, loading, and start-up; each section of the viewer is a
// module of its own.

import { $, S, canvas, escapeHtml, status, problemText, unreachableText } from "./state.js";
import { firstFree, rebuildImage, setCell } from "./grid.js";
import { renderPlannerChoice, setPlanners } from "./planners.js";
import { courseDeg, draw, fitView, resize, toCell, toScreen } from "./draw.js";
import { drawPlots, headingSeries } from "./plots.js";
import { api } from "./api.js";
import { plan, planRequest, renderMetrics } from "./planning.js";
import { endSession, lastEncounters, missionRequest, running, send, simulate, togglePause } from "./session.js";
import { eventsCsv, exportCsv, exportEvents, exportJson, missionRecord, trajectoryCsv } from "./export.js";
import { fieldOf } from "./currents.js";
import { addZonePoint, cellAtGeo, chartForm, clearChart, clearZones, closeZone, decode, describePoint, exportRoute, geoAt, setChart, setLoadedZones } from "./chart.js";

/** Fastest moving obstacle the viewer sends, m/s (the server refuses faster ones). */
const MAX_OBSTACLE_SPEED_MPS = 10;
/** m/s of obstacle velocity per metre of drag. */
const DRAG_MPS_PER_M = 0.25;

/** Shows a new grid, and clears everything that belonged to the old one;
 * `chart` is what the server decoded of a ROS map or a bathymetry. */
function setGrid(rows, start, goal, resolution = 1, chart = null) {
  if (chart) setChart(chart.decoded, chart.name, chart.kind); else clearChart();
  S.painted = new Set();
  $("export-geojson").disabled = true; $("export-qgc").disabled = true;
  S.height = rows.length;
  S.width = rows[0].length;
  S.resolution = resolution;
  S.blocked = new Uint8Array(S.width * S.height);
  rows.forEach((row, y) => {
    for (let x = 0; x < S.width; x++) S.blocked[y * S.width + x] = "@OTW#".includes(row[x]) ? 1 : 0;
  });
  S.start = start; S.goal = goal; S.plan = null;
  S.band.clearance_m = 0; S.band.version++;
  endSession({ clear: true });
  drawPlots();
  rebuildImage();
  fitView();
  renderMetrics();
  draw();
}

// ---------- input ----------
const mode = () => document.querySelector("input[name=mode]:checked").value;
const inside = (cell) => cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height;
const blockedAt = (cell) => !!S.blocked[cell.y * S.width + cell.x];

canvas.addEventListener("mousedown", (ev) => {
  canvas.focus();
  $("hint").hidden = true;
  const c = toCell(ev), cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  const m = mode();
  if (m === "pan") { S.panning = { x: ev.clientX, y: ev.clientY, ox: S.view.ox, oy: S.view.oy }; return; }
  if (!inside(cell)) return;
  if (m === "start" || m === "goal") {
    if (blockedAt(cell)) { status(`(${cell.x}, ${cell.y}) is a blocked cell: the ${m} must be on a free one.`, true); return; }
    S[m] = cell; S.plan = null; renderMetrics(); draw(); status(`${m === "start" ? "Start" : "Goal"} set to (${cell.x}, ${cell.y}).`);
    return;
  }
  if (m === "paint" || m === "erase") { S.painting = m === "paint"; setCell(cell.x, cell.y, S.painting); S.plan = null; draw(); return; }
  if (m === "static") {
    if (!running()) { status("Start a simulation first: static obstacles are dropped into a running mission.", true); return; }
    send({ type: "add_static", cells: [cell] });
    return;
  }
  if (m === "zone") { addZonePoint(c); draw(); return; }
  if (m === "inject") {
    if (!running()) { status("Start a simulation first: moving obstacles join a running mission.", true); return; }
    S.drag = { from: c, to: c, velocity: { x: 0, y: 0 }, capped: false };
  }
});

/** The velocity a drag gives (0.25 m/s a metre of drag), capped at the bound. */
function dragVelocity(from, to) {
  const r = S.resolution; // metres a cell
  let v = { x: (to.x - from.x) * r * DRAG_MPS_PER_M, y: (to.y - from.y) * r * DRAG_MPS_PER_M };
  const speed = Math.hypot(v.x, v.y), capped = speed > MAX_OBSTACLE_SPEED_MPS;
  if (capped) v = { x: (v.x / speed) * MAX_OBSTACLE_SPEED_MPS, y: (v.y / speed) * MAX_OBSTACLE_SPEED_MPS };
  return { v, capped };
}

/** The moving obstacle under the mouse, if any: its id, speed, course and closest approach. */
function obstacleTip(ev) {
  const r = canvas.getBoundingClientRect(), k = devicePixelRatio;
  const px = (ev.clientX - r.left) * k, py = (ev.clientY - r.top) * k;
  const hit = (S.drawnObstacles || []).find((o) => {
    const { x, y } = o.onScreen ? o.screen : o.edge || o.screen;
    return Math.hypot(px - x, py - y) <= Math.max(o.radius * S.view.scale, 10 * k);
  });
  const tip = $("tip");
  if (!hit || !S.session) { tip.hidden = true; return; }
  const v = hit.velocity_mps, cpa = lastEncounters(S.session)[hit.id];
  tip.textContent = `${hit.id}\nspeed ${Math.hypot(v.x, v.y).toFixed(2)} m/s, course ${courseDeg(v).toFixed(0)}°\n` +
    (cpa ? `closest approach ${cpa.cpa_distance_m.toFixed(2)} m, ${cpa.cpa_time_s.toFixed(1)} s after t = ${cpa.t_s.toFixed(1)} s` : "no encounter predicted");
  tip.style.left = `${ev.clientX - r.left + 14}px`; tip.style.top = `${ev.clientY - r.top + 14}px`;
  tip.hidden = false;
}

canvas.addEventListener("mousemove", (ev) => {
  const c = toCell(ev);
  const cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  $("cursor").textContent = inside(cell) ? describePoint(c) : "cell –";
  obstacleTip(ev);
  if (S.panning) {
    S.view.ox = S.panning.ox + (ev.clientX - S.panning.x) * devicePixelRatio;
    S.view.oy = S.panning.oy + (ev.clientY - S.panning.y) * devicePixelRatio;
    draw();
  } else if (S.painting !== undefined && ev.buttons === 1) {
    setCell(cell.x, cell.y, S.painting); draw();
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

let obstacleCount = 0;
window.addEventListener("mouseup", () => {
  S.panning = null;
  S.painting = undefined;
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
  closeZone(); renderMetrics(); draw();
});

canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * devicePixelRatio, py = (ev.clientY - r.top) * devicePixelRatio;
  const f = Math.exp(-ev.deltaY * 0.0015);
  S.view.ox = px - (px - S.view.ox) * f; S.view.oy = py - (py - S.view.oy) * f; S.view.scale *= f;
  draw();
}, { passive: false });

/** S while a mission runs asks first: the second S within 3 s restarts it. */
let restartAskedAt = -Infinity;
function startOrConfirm() {
  if (!running()) { simulate(); return; }
  const now = performance.now();
  if (now - restartAskedAt < 3000) { restartAskedAt = -Infinity; simulate(); return; }
  restartAskedAt = now;
  status("A mission is running: press S again within 3 s to restart it (its progress is lost).", true);
}

// Shortcuts work wherever the focus is, except while typing: a click on an
// edit mode, a checkbox or a select must not take Space away from pausing.
document.addEventListener("keydown", (ev) => {
  const t = ev.target;
  const typing = (t.tagName === "INPUT" && !["radio", "checkbox", "button", "file"].includes(t.type)) || t.tagName === "TEXTAREA";
  if (typing || ev.ctrlKey || ev.metaKey || ev.altKey || $("token-dialog").open) return;
  const key = ev.key.toLowerCase();
  if (S.zoneDraft && (key === "enter" || key === "escape")) {
    ev.preventDefault();
    if (key === "enter") { closeZone(); renderMetrics(); } else { S.zoneDraft = null; status("No-go zone dropped."); }
    draw();
    return;
  }
  const act = {
    p: () => plan(),
    s: () => startOrConfirm(),
    " ": () => togglePause(),
    0: () => { fitView(); draw(); },
    "+": () => { S.view.scale *= 1.25; draw(); },
    "=": () => { S.view.scale *= 1.25; draw(); },
    "-": () => { S.view.scale /= 1.25; draw(); },
  }[key];
  if (!act) return;
  if (t.tagName === "SELECT" && key !== " " && key !== "s" && key !== "p") return; // keep the select's own keys
  ev.preventDefault();
  act();
}, true);

// ---------- loading ----------
/** Loads a scenario; called again for the same id it reloads it. */
async function loadScenario(id) {
  status(`Loading ${id}…`);
  let res;
  try {
    res = await api(`/api/v1/scenarios/${encodeURIComponent(id)}`);
  } catch {
    status(unreachableText(`load ${id}`), true, () => loadScenario(id));
    return;
  }
  if (!res.ok) { status(await problemText(res), true); return; }
  const body = await res.json();
  S.scenario = body;
  setCurrent(body);
  setGrid(body.grid.rows, body.start, body.goal, body.resolution_m || 1);
  $("max-time").value = body.max_time_s || 600;
  $("vehicle-radius").value = "";
  selectScenario(id);
  status(`Loaded ${id}: ${S.width}×${S.height}.`);
}

/** Takes a body's current (and its objective) for drawing and planning. */
function setCurrent(body) {
  S.current = fieldOf(body && body.current);
  const objective = body && body.options && body.options.objective;
  $("objective").value = objective === "time" ? "time" : "distance";
}

/** Shows `id` in the picker; a file's name gets an entry of its own. */
function selectScenario(id, label) {
  const sel = $("scenario");
  sel.querySelectorAll("option[data-file]").forEach((o) => o.remove());
  if (label) {
    const o = document.createElement("option");
    o.value = ""; o.dataset.file = "1"; o.textContent = label;
    sel.prepend(o);
    sel.value = "";
  } else sel.value = id;
}

/**
 * Shows a plan or simulation request body, or an exported mission record.
 * A grid given as rows is shown as it is; any other form (MovingAI text, an
 * occupancy grid) is decoded by the server, as it plans on it.
 */
async function loadRequest(body) {
  if (body && body.request && body.format) body = body.request; // an exported mission
  let r = body.grid && body.grid.rows;
  if (!r && body.grid && (body.grid.movingai || body.grid.occupancy)) {
    const decoded = await decode(body.grid, "the request's grid");
    if (!decoded) return false;
    r = decoded.rows;
  }
  if (!r) throw new Error("the JSON has no grid (rows, occupancy or movingai)");
  S.scenario = body;
  setCurrent(body);
  setGrid(r, body.start, body.goal, body.resolution_m || 1);
  setLoadedZones(body.no_go);
  draw();
  $("max-time").value = body.max_time_s || 600;
  return true;
}

/** Opens a chart (a bathymetry, or a ROS map's YAML and image) through the server. */
async function loadChart(form, name, kind, start = null, goal = null) {
  const decoded = await decode(form, name);
  if (!decoded) return false;
  S.scenario = null;
  setCurrent(null);
  setGrid(decoded.rows, null, null, decoded.resolution_m, { decoded, name, kind });
  // Endpoints given as positions land on the cell under them.
  const place = (e) => {
    if (!e || !e.geo) return e;
    const p = cellAtGeo(e.geo.lat, e.geo.lon);
    const c = { x: Math.floor(p.x), y: Math.floor(p.y) };
    return c.x >= 0 && c.y >= 0 && c.x < S.width && c.y < S.height ? c : null;
  };
  S.start = place(start) || firstFree(false); S.goal = place(goal) || firstFree(true);
  draw();
  selectScenario("", name);
  const where = decoded.georef ? ` on the Earth (transverse Mercator, ${decoded.resolution_m} m cells)` : ` (${decoded.resolution_m} m cells)`;
  status(`Loaded ${name}: ${S.width}×${S.height}${where}. Set start and goal, then plan.`);
  return true;
}

async function loadFile(fileOrFiles) {
  const files = fileOrFiles instanceof File ? [fileOrFiles] : Array.from(fileOrFiles);
  const file = files[0];
  const formats = "a MovingAI .map file, a ROS map (.yaml with its image), a bathymetry (.asc), a plan or simulation request (.json), or a mission exported from here (.json)";
  try {
    const chart = await chartForm(files);
    if (chart) { await loadChart(chart.form, chart.name, chart.kind); return; }
    const text = await file.text();
    if (file.name.endsWith(".map") || text.startsWith("type ")) {
      const decoded = await decode({ movingai: text }, file.name);
      if (!decoded) return;
      S.scenario = null;
      setGrid(decoded.rows, null, null);
      S.start = firstFree(false); S.goal = firstFree(true);
      draw();
      selectScenario("", file.name);
      status(`Loaded ${file.name}: ${S.width}×${S.height}. Set start and goal, then plan.`);
      return;
    }
    let body;
    try { body = JSON.parse(text); } catch { throw new Error(`it is neither JSON nor a map; open ${formats}`); }
    const request = body && body.request && body.format ? body.request : body;
    const g = request && request.grid;
    if (g && (g.bathymetry || g.ros_map || g.georef)) {
      // A chart's request: the server decodes its grid; cell endpoints are kept.
      const cell = (e) => {
        if (e && Number.isInteger(e.x) && Number.isInteger(e.y)) return { x: e.x, y: e.y };
        return e && Number.isFinite(e.lat) && Number.isFinite(e.lon) ? { geo: e } : null;
      };
      if (await loadChart(g, file.name, g.bathymetry ? "bathymetry" : "request", cell(request.start), cell(request.goal))) {
        setLoadedZones(request.no_go);
        draw();
      }
      return;
    }
    if (!(await loadRequest(body))) return;
    selectScenario("", file.name);
    status(`Loaded ${file.name}.`);
  } catch (e) {
    status(`Cannot read ${file.name}: ${e.message}`, true);
  }
}

window.addEventListener("resize", () => { resize(); fitView(); draw(); drawPlots(); });

async function init() {
  $("plan").onclick = () => { $("hint").hidden = true; plan(); };
  $("simulate").onclick = startOrConfirm;
  $("pause").onclick = togglePause;
  $("stop").onclick = () => send({ type: "stop" });
  $("speed").onchange = () => send({ type: "set_time_scale", time_scale: Number($("speed").value) });
  for (const id of ["show-raw", "show-band", "show-plan", "show-trail", "show-current"]) $(id).onchange = draw;
  // The cells come with a plan: plan again when they are asked for.
  $("show-expanded").onchange = () => (S.plan && $("show-expanded").checked ? plan() : draw());
  $("export-json").onclick = exportJson;
  $("export-csv").onclick = exportCsv;
  $("export-events").onclick = exportEvents;
  $("load-scenario").onclick = () => $("scenario").value && loadScenario($("scenario").value);
  $("scenario").onchange = () => $("scenario").value && loadScenario($("scenario").value);
  $("file").onchange = (ev) => ev.target.files.length && loadFile(ev.target.files);
  $("clear-zones").onclick = () => { clearZones(); renderMetrics(); draw(); };
  $("export-geojson").onclick = () => exportRoute("geojson", planRequest());
  $("export-qgc").onclick = () => {
    const depth = Number($("qgc-depth").value) || 0;
    exportRoute("qgc", planRequest(), depth > 0 ? `&depth_m=${depth}` : "");
  };
  resize();
  drawPlots();
  renderPlannerChoice();
  if (!localStorage.getItem("auv-planner-seen")) {
    $("hint").hidden = false;
    localStorage.setItem("auv-planner-seen", "1");
  }
  try {
    const listed = await api("/api/v1/planners");
    if (listed.ok) { setPlanners((await listed.json()).planners); renderPlannerChoice(); }
  } catch { /* the scenarios request below reports a server that cannot be reached */ }
  try {
    const res = await api("/api/v1/scenarios");
    if (!res.ok) throw new Error(await problemText(res));
    const { scenarios } = await res.json();
    $("scenario").innerHTML = scenarios.map((s) =>
      `<option value="${escapeHtml(s.id)}" title="${escapeHtml(s.description)}">${escapeHtml(s.id)}</option>`).join("");
    await loadScenario(scenarios[1] ? scenarios[1].id : scenarios[0].id);
  } catch (e) {
    status(e instanceof TypeError ? unreachableText("load the scenarios") : `Cannot load the scenarios: ${e.message}`, true, init);
  }
}

window.viewer = {
  S, plan, simulate, loadScenario, loadFile, loadRequest, redraw: draw, toScreen, geoAt, cellAtGeo, planRequest,
  headingSeries, missionRecord, missionRequest, trajectoryCsv, eventsCsv,
};
init();
