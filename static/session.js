// A live mission over the WebSocket: starting it, its messages, the log,
// the summary, and the controls the client sends. The session keeps the
// request it started with and every change the client made (obstacles
// injected, static cells dropped), so that its export replays.

import { $, S, status, say, pushBounded } from "./state.js";
import { rows, setCell } from "./grid.js";
import { scheduleDraw } from "./plots.js";
import { api, sessionProtocols } from "./api.js";
import { gridBody, noGoBody } from "./chart.js";

/**
 * Most entries a session keeps of its trail, samples and obstacle tracks
 * (an hour at 10 Hz is 36 000 states): past them the older half thins out.
 */
export const MAX_TRAIL_POINTS = 20000;
export const MAX_SAMPLES = 20000;
export const MAX_OBSTACLE_TRACK_POINTS = 50000;

/**
 * Whether the page told the user to press Start again once the token was
 * set: said once, so that a second refusal is explained by what else it is.
 */
let askedToRetryWithToken = false;

/** Fields of a scenario body the live mission takes over. */
const CARRIED = ["vehicle", "dwa", "options", "obstacles", "static_events", "start_heading_rad", "max_time_s",
  "goal_tolerance_m", "encounter_horizon_s", "stall_time_s", "stall_progress_m", "max_recoveries", "planner", "current"];

/** Puts the controls and the badge back to "no mission running". */
function controlsIdle() {
  for (const id of ["pause", "stop"]) $(id).disabled = true;
  $("pause").firstChild.textContent = "Pause ";
  $("paused-banner").hidden = true;
  $("map-pane").classList.remove("paused");
}

/** Ends the mission on screen (and its socket), and clears what showed it. */
export function endSession({ clear = false } = {}) {
  const s = S.session;
  if (s && s.ws && s.ws.readyState <= 1) { s.closing = true; s.ws.close(); }
  S.session = null;
  controlsIdle();
  if (clear) {
    $("log").innerHTML = "";
    $("summary").querySelector("tbody").innerHTML = "";
    $("mode-badge").textContent = "";
    for (const id of ["export-json", "export-csv", "export-events"]) $(id).disabled = true;
  }
}

/** The simulation request of what is on screen: the scenario's fields, the inputs on top. */
export function missionRequest() {
  const sc = S.scenario || {};
  const body = { ...gridBody(rows()), start: S.start, goal: S.goal };
  const noGo = noGoBody();
  if (noGo) body.no_go = noGo;
  for (const k of CARRIED) if (sc[k] !== undefined && sc[k] !== null) body[k] = structuredClone(sc[k]);
  if ($("objective").value === "time" || (body.options && body.options.objective)) {
    body.options = { ...(body.options || {}), objective: $("objective").value };
  }
  const maxTime = Number($("max-time").value);
  if (maxTime > 0) body.max_time_s = maxTime;
  const radius = Number($("vehicle-radius").value);
  if ($("vehicle-radius").value !== "" && radius > 0) body.vehicle = { ...(body.vehicle || {}), radius_m: radius };
  return body;
}

export function simulate() {
  if (!S.width) return;
  endSession({ clear: true });
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/v1/sessions`, sessionProtocols());
  const request = missionRequest();
  const s = {
    ws, request, plan: null, parameters: null, trail: [], samples: [], events: [], obstacles: [], replans: [],
    injected: [], dropped: [], obstacleTrack: [], vehicle: null, radius: 0.4, paused: false, summary: null, closing: false, userStopped: false, t_s: 0,
    states: 0, // state messages received
  };
  S.session = s;
  ws.onopen = () => {
    ws.send(JSON.stringify({ type: "start", ...request, time_scale: Number($("speed").value) }));
    status("Session started.");
  };
  ws.onmessage = (m) => onServerMessage(s, JSON.parse(m.data));
  ws.onerror = () => {};
  ws.onclose = async (ev) => {
    if (S.session !== s || s.closing) return;
    controlsIdle();
    if (ev.code === 1001) {
      // The server is going away: it said so, and sent the summary first.
      status(`The server is shutting down: it stopped the mission at t = ${s.t_s.toFixed(1)} s. Retry when it is back.`, true, simulate);
      return;
    }
    if (s.summary) return;
    if (!s.id) {
      // Refused before it began: say why when the token is wrong or the server is full.
      try {
        if ((await api("/api/v1/presets")).ok && sessionProtocols().length && !askedToRetryWithToken) {
          askedToRetryWithToken = true;
          status("The server needs the token for sessions too; it is set now. Press Start again.", true);
          return;
        }
        const r = await (await fetch("/readyz")).json();
        if (r.sessions_active >= r.sessions_max) {
          status(`The server is running its maximum of ${r.sessions_max} sessions; try again when one ends.`, true, simulate);
          return;
        }
      } catch { /* the server is gone: the message below says so */ }
      status("Cannot reach the server to start a mission: it may be stopped or the network is down.", true, simulate);
      return;
    }
    const why = ev.reason ? ` (${ev.reason})` : "";
    status(`The connection to the server was lost at t = ${s.t_s.toFixed(1)} s${why}: the server stopped or the network failed. The mission did not finish.`, true, simulate);
  };
  $("pause").disabled = false; $("stop").disabled = false;
  $("hint").hidden = true;
}

export function logLine(kind, text) {
  const li = document.createElement("li");
  li.className = kind; li.textContent = text;
  const log = $("log");
  log.appendChild(li);
  log.scrollTop = log.scrollHeight; // not scrollIntoView: that would scroll the whole panel
}

export function describeEvent(e) {
  const t = `${e.t_s.toFixed(1)} s`;
  switch (e.kind) {
    case "encounter": {
      const x = e.encounter;
      const type = { head_on: "head-on", overtaking: "overtaking", crossing: "crossing (lateral)" }[x.kind];
      return `${t} encounter with ${e.obstacle_id}: ${type} from ${say(x.side)}, closest ${x.cpa_distance_m.toFixed(2)} m in ${x.cpa_time_s.toFixed(1)} s`;
    }
    case "replanned": return `${t} replanned: ${e.detail}`;
    case "goal_reached": return `${t} goal reached`;
    case "collision": return `${t} collision: ${e.detail}`;
    default: return `${t} ${say(e.kind)}${e.obstacle_id ? " " + e.obstacle_id : ""}${e.detail ? " (" + e.detail + ")" : ""}`;
  }
}

/** The closest approach last predicted for each obstacle, by id. */
export function lastEncounters(s) {
  const out = {};
  for (const e of s.events) if (e.kind === "encounter" && e.obstacle_id) out[e.obstacle_id] = { t_s: e.t_s, ...e.encounter };
  return out;
}

/** Warns when the planned route cannot be covered in the mission's time at full speed. */
function timeBudgetWarning(s) {
  const p = s.parameters, plan = s.plan;
  if (!p || !plan || !plan.found) return null;
  const need_s = plan.metrics.path_length_m / p.vehicle.max_surge_mps;
  if (need_s <= p.sim.max_time_s) return null;
  return `The route is ${plan.metrics.path_length_m.toFixed(0)} m: at ${p.vehicle.max_surge_mps} m/s it needs at least ${need_s.toFixed(0)} s, ` +
    `more than the mission's ${p.sim.max_time_s} s, so it will time out. Raise Max time.`;
}

export function onServerMessage(s, m) {
  if (S.session !== s) return;
  switch (m.type) {
    case "session": {
      askedToRetryWithToken = false;
      s.radius = m.parameters.vehicle.radius_m;
      s.plan = m.plan;
      s.parameters = m.parameters;
      s.id = m.id;
      // The session plans for its vehicle: show that hull's band.
      S.band.clearance_m = m.parameters.plan_required_clearance_m;
      const warning = timeBudgetWarning(s);
      if (!m.plan.found) status(`Session ${m.id}: no path${m.plan.no_path ? ": " + m.plan.no_path.detail : ""}.`, true);
      else if (warning) status(warning, true);
      else status(`Session ${m.id}: planned ${m.plan.metrics.path_length_m.toFixed(2)} m for a hull of ${s.radius} m.`);
      scheduleDraw();
      break;
    }
    case "state":
      s.vehicle = m.vehicle; s.obstacles = m.obstacles; s.t_s = m.t_s; s.states++;
      pushBounded(s.trail, { x: m.vehicle.x_m, y: m.vehicle.y_m }, MAX_TRAIL_POINTS);
      pushBounded(s.samples, m.vehicle, MAX_SAMPLES);
      for (const o of m.obstacles) {
        pushBounded(s.obstacleTrack, { id: o.id, t_s: m.t_s, x_m: o.position_m.x, y_m: o.position_m.y }, MAX_OBSTACLE_TRACK_POINTS);
      }
      $("mode-badge").textContent = `t = ${m.t_s.toFixed(1)} s · ${say(m.mode)} · ${m.vehicle.surge_mps.toFixed(2)} m/s${s.paused ? " · paused" : ""}`;
      scheduleDraw();
      break;
    case "event": {
      const e = m.event;
      s.events.push(e);
      s.t_s = Math.max(s.t_s, e.t_s);
      if (e.replan) s.replans.push(e.replan.path);
      if (e.kind === "static_added" && e.cells) {
        for (const c of e.cells) setCell(c.x, c.y, true);
        // The client's own drop (not a scheduled event): its cells, applied now.
        const key = (c) => `${c.x},${c.y}`;
        const d = s.dropped.find((x) => x.at_s === null && e.cells.every((c) => x.cells.some((y) => key(y) === key(c))));
        if (d) { d.at_s = e.t_s; d.applied = e.cells; }
      }
      if (e.kind === "obstacle_added") {
        // The server placed it at this time: that is when it appears in a replay.
        const o = s.injected.find((x) => x.id === e.obstacle_id);
        if (o) o.appear_at_s = e.t_s;
      }
      logLine(e.kind, describeEvent(e));
      break;
    }
    case "summary": {
      s.summary = m.summary;
      renderSummary(m.summary);
      controlsIdle();
      // Why it ended, in the words of the event that ended it.
      const end = m.summary.end_reason;
      const ev = s.events.filter((e) => e.kind === end).pop();
      $("mode-badge").textContent = `ended at t = ${m.summary.total_time_s.toFixed(1)} s · ${say(end)}`;
      if (m.summary.reached_goal) status("Goal reached.");
      else if (end === "stopped" && !s.userStopped) status(`The server stopped the mission at t = ${m.summary.total_time_s.toFixed(1)} s.`, true, simulate);
      else if (end === "stopped") status(`Stopped at t = ${m.summary.total_time_s.toFixed(1)} s.`);
      else status(`Mission ended: ${say(end)}${ev && ev.detail ? ": " + ev.detail : ""}.`, true);
      scheduleDraw();
      break;
    }
    case "error":
      logLine("error", `error: ${m.message}${m.pointer ? " (at " + m.pointer + ")" : ""}`);
      status(m.message, true);
      break;
  }
  for (const id of ["export-json", "export-csv", "export-events"]) $(id).disabled = s.samples.length === 0;
}

export function renderSummary(sum) {
  const rowsDef = [
    ["Total time (s)", sum.total_time_s.toFixed(2)],
    ["Distance travelled (m)", sum.distance_travelled_m.toFixed(2)],
    ["Energy used (kJ)", sum.energy_used_kj.toFixed(2)],
    ["Expanded nodes", sum.expanded_nodes],
    ["Turning points", sum.turning_points],
    ["Turning angle (°)", sum.turning_angle_deg.toFixed(2)],
    ["Planning time (ms)", sum.planning_time_ms.toFixed(3)],
    ["Min clearance (m)", sum.min_clearance_m.toFixed(2)],
    ["Max cross-track error (m)", sum.max_cross_track_error_m.toFixed(2)],
    ["Encounters", sum.encounters], ["Replans", sum.replans],
    ["Outcome", say(sum.end_reason)],
  ];
  $("summary").querySelector("tbody").innerHTML = rowsDef.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
}

export function send(msg) {
  const s = S.session;
  if (!s || s.ws.readyState !== 1) return false;
  if (msg.type === "stop") s.userStopped = true;
  if (msg.type === "add_obstacle") s.injected.push({ ...msg, type: undefined, appear_at_s: null });
  if (msg.type === "add_static") s.dropped.push({ cells: msg.cells, at_s: null, applied: [] });
  s.ws.send(JSON.stringify(msg));
  return true;
}

export function togglePause() {
  const s = S.session;
  if (!s || s.summary) return;
  // The page shows paused only once the server has been told.
  if (!send({ type: s.paused ? "resume" : "pause" })) return;
  s.paused = !s.paused;
  $("pause").firstChild.textContent = s.paused ? "Resume " : "Pause ";
  $("paused-banner").hidden = !s.paused;
  $("map-pane").classList.toggle("paused", s.paused);
  if (s.paused) $("mode-badge").textContent = `t = ${s.t_s.toFixed(1)} s · paused`;
}

/** Whether a mission is running (started, not ended). */
export const running = () => !!(S.session && !S.session.summary && S.session.ws.readyState <= 1);
