// auv-planner mission viewer: draws the grid, the planners' paths and a
// live DWA session; talks to the REST API and the WebSocket of this server.
// The page's input, loading, and start-up; each section of the viewer is a
// module of its own.

import { $, S, canvas, status, problemText } from "./state.js";
import { firstFree, parseMovingAi, rebuildImage, setCell } from "./grid.js";
import { renderPlannerChoice, setPlanners } from "./planners.js";
import { draw, fitView, resize, toCell } from "./draw.js";
import { drawPlots } from "./plots.js";
import { api } from "./api.js";
import { plan, renderMetrics } from "./planning.js";
import { endSession, send, simulate, togglePause } from "./session.js";
import { exportCsv, exportJson } from "./export.js";

function setGrid(rows, start, goal, resolution = 1) {
  S.height = rows.length;
  S.width = rows[0].length;
  S.resolution = resolution;
  S.blocked = new Uint8Array(S.width * S.height);
  rows.forEach((row, y) => {
    for (let x = 0; x < S.width; x++) S.blocked[y * S.width + x] = "@OTW#".includes(row[x]) ? 1 : 0;
  });
  S.start = start; S.goal = goal; S.plan = null;
  S.band.clearance = 0; S.band.dirty = true;
  endSession();
  rebuildImage();
  fitView();
  renderMetrics();
  draw();
}

// ---------- input ----------
const mode = () => document.querySelector("input[name=mode]:checked").value;

canvas.addEventListener("mousedown", (ev) => {
  const c = toCell(ev), cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  const inside = cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height;
  const m = mode();
  if (m === "pan") { S.panning = { x: ev.clientX, y: ev.clientY, ox: S.view.ox, oy: S.view.oy }; return; }
  if (!inside) return;
  if (m === "start" || m === "goal") { S[m] = cell; S.plan = null; renderMetrics(); draw(); return; }
  if (m === "paint" || m === "erase") { S.painting = m === "paint"; setCell(cell.x, cell.y, S.painting); S.plan = null; draw(); return; }
  if (m === "static") {
    if (!S.session || S.session.summary) { status("Start a simulation first: static obstacles are dropped into a running mission.", true); return; }
    send({ type: "add_static", cells: [cell] });
    return;
  }
  if (m === "inject") {
    if (!S.session || S.session.summary) { status("Start a simulation first: moving obstacles join a running mission.", true); return; }
    S.drag = { from: c, to: c };
  }
});

canvas.addEventListener("mousemove", (ev) => {
  const c = toCell(ev);
  const cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  $("cursor").textContent = cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height
    ? `cell (${cell.x}, ${cell.y}) · ${(c.x * S.resolution).toFixed(2)}, ${(c.y * S.resolution).toFixed(2)} m` : "cell –";
  if (S.panning) {
    S.view.ox = S.panning.ox + (ev.clientX - S.panning.x) * devicePixelRatio;
    S.view.oy = S.panning.oy + (ev.clientY - S.panning.y) * devicePixelRatio;
    draw();
  } else if (S.painting !== undefined && ev.buttons === 1) {
    setCell(cell.x, cell.y, S.painting); draw();
  } else if (S.drag) {
    S.drag.to = c; draw();
  }
});

let obstacleCount = 0;
window.addEventListener("mouseup", () => {
  S.panning = null;
  S.painting = undefined;
  if (S.drag) {
    const { from, to } = S.drag;
    S.drag = null;
    // 1 cell of drag = 0.25 m/s.
    const r = S.resolution;
    send({
      type: "add_obstacle", id: `user-${++obstacleCount}`,
      position_m: { x: from.x * r, y: from.y * r },
      velocity_mps: { x: (to.x - from.x) * 0.25 * r, y: (to.y - from.y) * 0.25 * r },
      radius_m: 0.5 * r,
    });
    draw();
  }
});

canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * devicePixelRatio, py = (ev.clientY - r.top) * devicePixelRatio;
  const f = Math.exp(-ev.deltaY * 0.0015);
  S.view.ox = px - (px - S.view.ox) * f; S.view.oy = py - (py - S.view.oy) * f; S.view.scale *= f;
  draw();
}, { passive: false });

document.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
  const key = ev.key.toLowerCase();
  if (key === "p") plan();
  else if (key === "s") simulate();
  else if (key === " ") { ev.preventDefault(); togglePause(); }
  else if (key === "0") { fitView(); draw(); }
  else if (key === "+" || key === "=") { S.view.scale *= 1.25; draw(); }
  else if (key === "-") { S.view.scale /= 1.25; draw(); }
});

// ---------- loading ----------
async function loadScenario(id) {
  status(`Loading ${id}…`);
  const res = await api(`/api/v1/scenarios/${encodeURIComponent(id)}`);
  if (!res.ok) { status(await problemText(res), true); return; }
  const body = await res.json();
  S.scenario = body;
  setGrid(body.grid.rows, body.start, body.goal, body.resolution_m || 1);
  status(`Loaded ${id}: ${S.width}×${S.height}.`);
}

/** Shows a plan or simulation request body: its grid, start, goal, and the rest for the next run. */
function loadRequest(body) {
  let r = body.grid && body.grid.rows;
  if (!r && body.grid && body.grid.movingai) r = parseMovingAi(body.grid.movingai);
  if (!r && body.grid && body.grid.occupancy) {
    const o = body.grid.occupancy, th = o.occupied_threshold || 65;
    r = [];
    for (let y = 0; y < o.height; y++) {
      let row = "";
      for (let x = 0; x < o.width; x++) { const v = o.data[y * o.width + x]; row += (v === -1 ? !o.unknown_is_free : v >= th) ? "@" : "."; }
      r.push(row);
    }
  }
  if (!r) throw new Error("the JSON has no grid (rows, occupancy or movingai)");
  S.scenario = body;
  setGrid(r, body.start, body.goal, body.resolution_m || 1);
}

async function loadFile(file) {
  const text = await file.text();
  try {
    if (file.name.endsWith(".map") || text.startsWith("type ")) {
      const r = parseMovingAi(text);
      S.scenario = null;
      setGrid(r, null, null);
      S.start = firstFree(false); S.goal = firstFree(true);
      draw();
      status(`Loaded ${file.name}: ${S.width}×${S.height}. Set start and goal, then plan.`);
      return;
    }
    loadRequest(JSON.parse(text));
    status(`Loaded ${file.name}.`);
  } catch (e) {
    status(`Cannot read ${file.name}: ${e.message}`, true);
  }
}

async function init() {
  window.addEventListener("resize", () => { resize(); fitView(); draw(); drawPlots(); });
  $("plan").onclick = plan;
  $("simulate").onclick = simulate;
  $("pause").onclick = togglePause;
  $("stop").onclick = () => send({ type: "stop" });
  $("speed").onchange = () => send({ type: "set_time_scale", time_scale: Number($("speed").value) });
  $("show-raw").onchange = draw;
  $("show-band").onchange = draw;
  // The cells come with a plan: plan again when they are asked for.
  $("show-expanded").onchange = () => (S.plan && $("show-expanded").checked ? plan() : draw());
  $("export-json").onclick = exportJson;
  $("export-csv").onclick = exportCsv;
  $("load-scenario").onclick = () => loadScenario($("scenario").value);
  $("file").onchange = (ev) => ev.target.files[0] && loadFile(ev.target.files[0]);
  resize();
  renderPlannerChoice();
  try {
    const listed = await api("/api/v1/planners");
    if (listed.ok) { setPlanners((await listed.json()).planners); renderPlannerChoice(); }
  } catch (e) { /* the scenarios request below reports a server that cannot be reached */ }
  try {
    const res = await api("/api/v1/scenarios");
    if (!res.ok) throw new Error(await problemText(res));
    const { scenarios } = await res.json();
    $("scenario").innerHTML = scenarios.map((s) => `<option value="${s.id}" title="${s.description}">${s.id}</option>`).join("");
    await loadScenario(scenarios[1] ? scenarios[1].id : scenarios[0].id);
    $("scenario").value = S.scenario ? (scenarios[1] || scenarios[0]).id : "";
  } catch (e) {
    status(`Cannot reach the server: ${e.message}`, true);
  }
}

window.viewer = { S, plan, simulate, loadScenario, loadFile, loadRequest, redraw: draw };
init();
