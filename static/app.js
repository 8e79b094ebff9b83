// auv-planner mission viewer: draws the grid, the planners' paths and a
// live DWA session; talks to the REST API and the WebSocket of this server.
// The page's input, loading, and start-up; each section of the viewer is a
// module of its own.

import { $, S, escapeHtml, status, problemText, unreachable } from "./state.js";
import { firstFree, rebuildImage } from "./grid.js";
import { refreshPlannerChoice, renderPlannerChoice, setPlanners } from "./planners.js";
import { draw, fitView, resize, toScreen } from "./draw.js";
import { drawPlots, headingSeries, onFrame } from "./plots.js";
import { api } from "./api.js";
import { applyLimits, exportRequest, plan, planRequest, renderMetrics } from "./planning.js";
import { endSession, missionRequest, running, send, simulate, togglePause } from "./session.js";
import { eventsCsv, exportCsv, exportEvents, exportJson, missionRecord, trajectoryCsv } from "./export.js";
import { fieldOf } from "./currents.js";
import { cellAtGeo, chartForm, clearChart, clearZones, decode, exportRoute, geoAt, setChart, setLoadedZones } from "./chart.js";
import { changeZones, forget, setTypedEndpoints, showEndpoints } from "./edit.js";
import { centreOnVehicle, initInput } from "./input.js";
import { progressText } from "./progress.js";
import { runOffline } from "./offline.js";
import { initAlerts } from "./alerts.js";
import { durationText } from "./units.js";
import { say } from "./state.js";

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
  forget();
  applyLimits();
  endSession({ clear: true });
  drawPlots();
  rebuildImage();
  fitView();
  renderMetrics();
  showEndpoints();
  refreshPlannerChoice();
  draw();
}

/** S while a mission runs asks first: the second S within 3 s restarts it. */
let restartAskedAt = -Infinity;
function startOrConfirm() {
  if (!running()) { simulate(); return; }
  const now = performance.now();
  if (now - restartAskedAt < 3000) { restartAskedAt = -Infinity; simulate(); return; }
  restartAskedAt = now;
  status("A mission is running: press S again within 3 s to restart it (its progress is lost).", true);
}

// ---------- loading ----------
/** Loads a scenario; called again for the same id it reloads it. */
async function loadScenario(id) {
  status(`Loading ${id}…`);
  let res;
  try {
    res = await api(`/api/v1/scenarios/${encodeURIComponent(id)}`);
  } catch {
    unreachable(`load ${id}`, () => loadScenario(id));
    selectScenario(S.loadedId, S.loadedLabel); // the picker shows what is loaded, not what failed
    return;
  }
  if (!res.ok) { status(await problemText(res), true); selectScenario(S.loadedId, S.loadedLabel); return; }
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
  refreshPlannerChoice();
}

/** Shows `id` in the picker; a file's name gets an entry of its own. */
function selectScenario(id, label) {
  S.loadedId = id; S.loadedLabel = label;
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
  showEndpoints();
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
      showEndpoints();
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

/** Each frame: the mode badge and the progress line, and the view on the vehicle when following it. */
let lastText = -Infinity;
function everyFrame() {
  const s = S.session;
  if (!s || !s.vehicle) return;
  // Text a person reads: four times a second is enough, and the end at once.
  const now = performance.now();
  if (now - lastText < 250 && !s.summary && !s.vehicleLost) return;
  lastText = now;
  if (s.phase === "running" && !s.vehicleLost) {
    $("mode-badge").dataset.state = "live";
    $("mode-badge").textContent = `t = ${durationText(s.t_s)} · ${s.paused ? "paused" : say(s.mode)} · ${s.vehicle.surge_mps.toFixed(2)} m/s`;
  } else if (s.summary) {
    $("mode-badge").dataset.state = "ended";
    $("mode-badge").textContent = `ended at t = ${durationText(s.summary.total_time_s)} · ${say(s.summary.end_reason)}`;
  }
  $("progress").textContent = s.vehicleLost ? "" : progressText(s);
}

/** Fetches the server's bounds and applies them to the inputs. */
async function fetchLimits() {
  try {
    const res = await api("/api/v1/limits");
    if (res.ok) { S.limits = await res.json(); applyLimits(); }
  } catch { /* unreachable: the scenarios request says so */ }
}

async function init() {
  initInput(startOrConfirm);
  initAlerts();
  onFrame(() => { if (S.follow) centreOnVehicle(); });
  onFrame(everyFrame);
  $("plan").onclick = () => { $("hint").hidden = true; plan(); };
  $("simulate").onclick = startOrConfirm;
  $("run-offline").onclick = runOffline;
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
  $("clear-zones").onclick = () => { changeZones("cleared the zones", () => clearZones()); renderMetrics(); draw(); };
  $("export-geojson").onclick = () => exportRoute("geojson", planRequest());
  $("export-qgc").onclick = () => {
    const depth = Number($("qgc-depth").value) || 0;
    exportRoute("qgc", exportRequest(), depth > 0 ? `&depth_m=${depth}` : "");
  };
  $("baseline").onchange = renderMetrics;
  $("set-endpoints").onclick = () => { if (setTypedEndpoints()) { renderMetrics(); draw(); } };
  for (const id of ["start-at", "goal-at"]) $(id).onkeydown = (ev) => { if (ev.key === "Enter") $("set-endpoints").click(); };
  for (const id of ["objective", "hull-radius", "hull-margin"]) $(id).addEventListener("input", () => { refreshPlannerChoice(); applyLimits(); });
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
  await fetchLimits();
  try {
    const res = await api("/api/v1/scenarios");
    if (!res.ok) throw new Error(await problemText(res));
    const { scenarios } = await res.json();
    $("scenario").innerHTML = scenarios.map((s) =>
      `<option value="${escapeHtml(s.id)}" title="${escapeHtml(s.description)}">${escapeHtml(s.id)}</option>`).join("");
    await loadScenario(scenarios[1] ? scenarios[1].id : scenarios[0].id);
  } catch (e) {
    if (e instanceof TypeError) unreachable("load the scenarios", init);
    else status(`Cannot load the scenarios: ${e.message}`, true, init);
  }
}

window.viewer = {
  S, plan, simulate, loadScenario, loadFile, loadRequest, redraw: draw, toScreen, geoAt, cellAtGeo, planRequest,
  headingSeries, missionRecord, missionRequest, trajectoryCsv, eventsCsv, send, running, togglePause,
};
init();
