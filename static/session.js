// A live mission over the WebSocket: starting it, its messages, the log,
// the summary, and the controls the client sends. The session keeps the
// request it started with and every change the client made (obstacles
// injected, static cells dropped), so that its export replays.
//
// The page follows the server: a mission is "starting" until the server's
// `session` frame says it runs (the controls wake up then), "running"
// until its summary, and "ended" after. A start the server refuses ends it
// on the spot: nothing of it stays on screen.

import { $, S, outOfBounds, pushBounded, status, say } from "./state.js";
import { renderMetrics } from "./planning.js";
import { rows, setCell } from "./grid.js";
import { scheduleDraw } from "./plots.js";
import { api, sessionProtocols } from "./api.js";
import { gridBody, noGoBody } from "./chart.js";
import { COLUMNS, SampleStore, trailPush } from "./samples.js";
import { SessionSocket } from "./socket.js";
import { lost } from "./link.js";
import { alert } from "./alerts.js";
import { durationText, lengthText } from "./units.js";

/** Most obstacle track points kept (past it the older half thins out). */
export const MAX_OBSTACLE_TRACK_POINTS = 50000;

/**
 * Whether the page told the user to press Start again once the token was
 * set: said once, so that a second refusal is explained by what else it is.
 */
let askedToRetryWithToken = false;

/** Fields of a scenario body the live mission takes over. */
const CARRIED = ["vehicle", "dwa", "options", "obstacles", "static_events", "start_heading_rad", "max_time_s",
  "goal_tolerance_m", "encounter_horizon_s", "stall_time_s", "stall_progress_m", "max_recoveries", "planner", "current",
  "sensing", "estimator", "colreg"];

/** Sets the controls for the mission's phase: Pause and Stop only while the server runs it. */
function controls(phase) {
  const on = phase === "running";
  $("pause").disabled = !on; $("stop").disabled = !on;
  if (!on) {
    $("pause").firstChild.textContent = "Pause ";
    $("paused-banner").hidden = true;
    $("map-pane").classList.remove("paused");
  }
}

/** Ends the mission on screen (and its socket), and clears what showed it. */
export function endSession({ clear = false } = {}) {
  const s = S.session;
  if (s && s.ws && s.ws.readyState <= 1) { s.closing = true; s.ws.close(); }
  S.session = null;
  controls("idle");
  if (clear) {
    $("log").innerHTML = "";
    $("summary").querySelector("tbody").innerHTML = "";
    $("mode-badge").textContent = "";
    $("progress").textContent = "";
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
  const live = S.limits ? S.limits.max_mission_s : Infinity;
  const bad = outOfBounds(["max-time", "vehicle-radius"]) || (Number($("max-time").value) > live
    ? `A live mission lasts at most ${durationText(live)}; Max time is ${durationText(Number($("max-time").value))}: Run offline simulates it on the server at once.` : null);
  if (bad) { status(bad, true); alert("refused", bad); return; }
  endSession({ clear: true });
  if (S.plan) { S.plan.stale = true; renderMetrics(); } // the mission plans its own route: the last plan is not what it flies
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new SessionSocket(`${proto}://${location.host}/api/v1/sessions`, sessionProtocols());
  const request = missionRequest();
  const s = {
    ws, request, phase: "starting", plan: null, parameters: null, trail: [], samples: new SampleStore(), events: [], obstacles: [], replans: [],
    injected: [], dropped: [], obstacleTrack: [], vehicle: null, radius: 0.4, paused: false, summary: null, closing: false, userStopped: false, t_s: 0,
    states: 0, // state messages received
    stateEvery: 1, mode: null,
  };
  S.session = s;
  ws.onopen = () => {
    ws.send(JSON.stringify({ type: "start", ...request, time_scale: Number($("speed").value) }));
    status("Starting the mission…");
  };
  ws.onmessage = (m) => onServerMessage(s, m);
  ws.onclose = async (ev) => {
    if (S.session !== s || s.closing) return;
    const phase = s.phase;
    s.phase = "ended";
    controls("ended");
    if (ev.code === 1001) {
      // The server is going away: it said so, and sent the summary first.
      status(`The server is shutting down: it stopped the mission at t = ${durationText(s.t_s)}. Start again when it is back.`, true, simulate);
      return;
    }
    if (s.summary) return;
    if (phase === "starting") {
      S.session = null;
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
    // The link died mid-mission: what the page last saw is no longer so.
    lost();
    $("mode-badge").textContent = `link lost at t = ${durationText(s.t_s)}: the mission's state is unknown`;
    $("mode-badge").dataset.state = "lost";
    s.vehicleLost = true;
    const why = ev.reason ? ` (${ev.reason})` : "";
    const text = `The connection to the server was lost at t = ${durationText(s.t_s)}${why}: the server stopped or the network failed. The mission did not finish.`;
    status(text, true, simulate);
    alert("link", text);
    scheduleDraw();
  };
  controls("starting");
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
  const t = durationText(e.t_s);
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
  const live = S.limits ? S.limits.max_mission_s : 3600;
  const then = need_s <= live ? "Raise Max time." : `A live mission lasts at most ${durationText(live)}: ` +
    "raise Max time and Run offline.";
  return `The route is ${lengthText(plan.metrics.path_length_m)}: at ${p.vehicle.max_surge_mps} m/s it needs at least ${durationText(need_s)}, ` +
    `more than the mission's ${durationText(p.sim.max_time_s)}, so it will time out. ${then}`;
}

/** Events an operator is alerted to, beyond the log. */
const ALERTED = { collision: "collision", stalled: "stall", encounter: "encounter", replan_failed: "refused", no_path: "refused" };

export function onServerMessage(s, m) {
  if (S.session !== s) return;
  switch (m.type) {
    case "session": {
      askedToRetryWithToken = false;
      s.phase = "running";
      s.radius = m.parameters.vehicle.radius_m;
      s.plan = m.plan;
      s.parameters = m.parameters;
      s.stateEvery = m.state_every || 1;
      s.id = m.id;
      controls("running");
      // The session plans for its vehicle: show that hull's band.
      S.band.clearance_m = m.parameters.plan_required_clearance_m;
      const warning = timeBudgetWarning(s);
      if (!m.plan.found) status(`Session ${m.id}: no path${m.plan.no_path ? ": " + m.plan.no_path.detail : ""}.`, true);
      else if (warning) status(warning, true);
      else status(`Session ${m.id}: planned ${lengthText(m.plan.metrics.path_length_m)} for a hull of ${s.radius} m.`);
      scheduleDraw();
      break;
    }
    case "states": {
      // Consecutive states, in columns (the worker gathered them).
      const v = {};
      for (let i = 0; i < m.n; i++) {
        COLUMNS.forEach((c, j) => { v[c] = m.cols[j][i]; });
        v.mode = m.modes[i];
        const tick = m.ticks[i];
        const gap = s.samples.lastTick !== null && tick - s.samples.lastTick > s.stateEvery;
        if (s.samples.length) {
          const n = s.samples.length - 1;
          s.travelled_m = (s.travelled_m || 0) + Math.hypot(v.x_m - s.samples.col("x_m", n), v.y_m - s.samples.col("y_m", n));
        }
        s.samples.push(v, tick, s.stateEvery);
        trailPush(s.trail, { x: v.x_m / S.resolution, y: v.y_m / S.resolution }, gap);
      }
      for (let i = 0; i < m.tracks.length; i += 4) {
        pushBounded(s.obstacleTrack, { id: m.tracks[i], t_s: m.tracks[i + 1], x_m: m.tracks[i + 2], y_m: m.tracks[i + 3] }, MAX_OBSTACLE_TRACK_POINTS);
      }
      const last = m.last;
      s.vehicle = last.vehicle; s.obstacles = last.obstacles; s.t_s = last.t_s; s.mode = last.mode; s.states += m.n;
      scheduleDraw();
      break;
    }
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
      if (e.kind === "obstacle_removed") {
        const o = s.injected.find((x) => x.id === e.obstacle_id && x.remove_at_s === undefined);
        if (o) o.remove_at_s = e.t_s;
      }
      const text = describeEvent(e);
      logLine(e.kind, text);
      if (ALERTED[e.kind]) alert(ALERTED[e.kind], text);
      break;
    }
    case "summary": {
      s.summary = m.summary;
      s.phase = "ended";
      renderSummary(m.summary);
      controls("ended");
      // Why it ended, in the words of the event that ended it.
      const end = m.summary.end_reason;
      const ev = s.events.filter((e) => e.kind === end).pop();
      const missing = s.samples.missing();
      const gaps = missing ? ` The page fell behind and the server dropped ${missing} of its states: the trail and the trajectory exports have ${s.samples.gaps.length} gap${s.samples.gaps.length > 1 ? "s" : ""}, marked.` : "";
      if (m.summary.reached_goal) status(`Goal reached.${gaps}`, !!missing);
      else if (end === "stopped" && !s.userStopped) status(`The server stopped the mission at t = ${durationText(m.summary.total_time_s)}.${gaps}`, true, simulate);
      else if (end === "stopped") status(`Stopped at t = ${durationText(m.summary.total_time_s)}.${gaps}`, !!missing);
      else status(`Mission ended: ${say(end)}${ev && ev.detail ? ": " + ev.detail : ""}.${gaps}`, true);
      scheduleDraw();
      break;
    }
    case "error":
      logLine("error", `error: ${m.message}${m.pointer ? " (at " + m.pointer + ")" : ""}`);
      status(m.message, true);
      alert("refused", m.message);
      if (s.phase === "starting") {
        // The server refused the start: there is no mission.
        endSession();
        $("mode-badge").textContent = "";
      }
      break;
  }
  const empty = s.samples.length === 0;
  if (s.exportsEmpty !== empty) {
    s.exportsEmpty = empty;
    for (const id of ["export-json", "export-csv", "export-events"]) $(id).disabled = empty;
  }
}


export function renderSummary(sum) {
  const rowsDef = [
    ["Total time", durationText(sum.total_time_s, 2)],
    ["Distance travelled", lengthText(sum.distance_travelled_m)],
    ["Energy used (kJ)", sum.energy_used_kj.toFixed(2)],
    ["Expanded nodes", sum.expanded_nodes],
    ["Turning points", sum.turning_points],
    ["Turning angle (°)", sum.turning_angle_deg.toFixed(2)],
    ["Planning time (ms)", sum.planning_time_ms.toFixed(3)],
    ["Min clearance", lengthText(sum.min_clearance_m)],
    ["Max cross-track error", lengthText(sum.max_cross_track_error_m)],
    ["Encounters", sum.encounters], ["Replans", sum.replans],
    ["Outcome", say(sum.end_reason)],
  ];
  $("summary").querySelector("tbody").innerHTML = rowsDef.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
  renderColreg(sum.colreg || []);
}

/** The COLREG report: one row an encounter, its role, action, closest approach and the rules it failed. */
export function renderColreg(records) {
  const table = $("colreg");
  table.hidden = records.length === 0;
  const esc = (t) => String(t).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  table.querySelector("tbody").innerHTML = records.map((r) => {
    const failed = r.checks.filter((c) => !c.passed).map((c) => `rule ${c.rule}: ${c.detail}`);
    return `<tr class="${r.complied ? "ok" : "failed"}"><td>${esc(r.obstacle_id)}</td><td>${say(r.role)}</td>` +
      `<td>${say(r.action)}</td><td>${lengthText(r.min_separation_m)}</td>` +
      `<td>${r.complied ? "yes" : "no"}</td>` +
      `<td>${esc(failed.concat(r.not_judged ? [`not judged: ${r.not_judged}`] : []).join("; "))}</td></tr>`;
  }).join("");
}

export function send(msg) {
  const s = S.session;
  if (!s || s.phase !== "running" || s.ws.readyState !== 1) return false;
  if (msg.type === "stop") s.userStopped = true;
  if (msg.type === "add_obstacle") s.injected.push({ ...msg, type: undefined, appear_at_s: null });
  if (msg.type === "add_static") s.dropped.push({ cells: msg.cells, at_s: null, applied: [] });
  s.ws.send(JSON.stringify(msg));
  return true;
}

export function togglePause() {
  const s = S.session;
  if (!s || s.phase !== "running") return;
  // The page shows paused only once the server has been told.
  if (!send({ type: s.paused ? "resume" : "pause" })) return;
  s.paused = !s.paused;
  $("pause").firstChild.textContent = s.paused ? "Resume " : "Pause ";
  $("paused-banner").hidden = !s.paused;
  $("map-pane").classList.toggle("paused", s.paused);
}

/** Whether a mission is running (the server said it started, and it has not ended). */
export const running = () => !!(S.session && S.session.phase === "running" && S.session.ws.readyState === 1);
