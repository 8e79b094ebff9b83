// A live mission over the WebSocket: starting it, its messages, the log,
// the summary, and the controls the client sends.

import { $, S, status } from "./state.js";
import { rows, setCell } from "./grid.js";
import { scheduleDraw } from "./plots.js";
import { api, sessionProtocols } from "./api.js";

export function endSession() {
  const s = S.session;
  if (s && s.ws && s.ws.readyState <= 1) { s.closing = true; s.ws.close(); }
  S.session = null;
  for (const id of ["pause", "stop"]) $(id).disabled = true;
}

export function simulate() {
  if (!S.width) return;
  endSession();
  $("log").innerHTML = ""; $("summary").querySelector("tbody").innerHTML = "";
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/v1/sessions`, sessionProtocols());
  const s = { ws, plan: null, trail: [], samples: [], events: [], obstacles: [], replans: [], vehicle: null, radius: 0.4, paused: false, summary: null, closing: false };
  S.session = s;
  ws.onopen = () => {
    const sc = S.scenario || {};
    const body = {
      type: "start", grid: { rows: rows() }, start: S.start, goal: S.goal, resolution_m: S.resolution,
      time_scale: Number($("speed").value),
    };
    for (const k of ["vehicle", "dwa", "options", "obstacles", "static_events", "start_heading_rad", "max_time_s",
      "goal_tolerance_m", "encounter_horizon_s", "stall_time_s", "stall_progress_m", "max_recoveries"]) if (sc[k] !== undefined) body[k] = sc[k];
    ws.send(JSON.stringify(body));
    status("Session started.");
  };
  ws.onmessage = (m) => onServerMessage(s, JSON.parse(m.data));
  ws.onerror = () => {};
  ws.onclose = async (ev) => {
    if (S.session !== s || s.closing || s.summary) return;
    for (const id of ["pause", "stop"]) $(id).disabled = true;
    if (!s.id) {
      // Refused before it began: say why when the token is wrong or the server is full.
      try {
        if ((await api("/api/v1/presets")).ok && sessionProtocols().length && !s.retried) {
          status("The server needs the token for sessions too; it is set now. Press Start again.", true);
          return;
        }
        const r = await (await fetch("/readyz")).json();
        if (r.sessions_active >= r.sessions_max) {
          status(`The server is running its maximum of ${r.sessions_max} sessions; try again when one ends.`, true);
          return;
        }
      } catch { /* the server is gone: the message below says so */ }
    }
    const why = ev.reason ? `: ${ev.reason}` : "";
    status(`The connection to the server was lost${why}. Press Start to run again.`, true);
  };
  $("pause").disabled = false; $("stop").disabled = false; $("pause").firstChild.textContent = "Pause ";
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
      return `${t} encounter with ${e.obstacle_id}: ${type} from ${x.side}, closest ${x.cpa_distance_m.toFixed(2)} m in ${x.cpa_time_s.toFixed(1)} s`;
    }
    case "replanned": return `${t} replanned: ${e.detail}`;
    case "goal_reached": return `${t} goal reached`;
    case "collision": return `${t} collision: ${e.detail}`;
    default: return `${t} ${e.kind.replace(/_/g, " ")}${e.obstacle_id ? " " + e.obstacle_id : ""}${e.detail ? " (" + e.detail + ")" : ""}`;
  }
}

export function onServerMessage(s, m) {
  if (S.session !== s) return;
  switch (m.type) {
    case "session":
      s.radius = m.parameters.vehicle.radius_m;
      s.plan = m.plan;
      s.id = m.id;
      // The session plans for its vehicle: show that hull's band.
      S.band.clearance = m.parameters.plan_required_clearance_m / S.resolution;
      status(m.plan.found ? `Session ${m.id}: planned ${m.plan.metrics.path_length_m.toFixed(2)} m for a hull of ${s.radius} m.`
        : `Session ${m.id}: no path${m.plan.no_path ? ": " + m.plan.no_path.detail : ""}.`, !m.plan.found);
      scheduleDraw();
      break;
    case "state":
      s.vehicle = m.vehicle; s.obstacles = m.obstacles;
      s.trail.push({ x: m.vehicle.x_m, y: m.vehicle.y_m });
      s.samples.push(m.vehicle);
      $("mode-badge").textContent = `t = ${m.t_s.toFixed(1)} s · ${m.mode} · ${m.vehicle.surge_mps.toFixed(2)} m/s`;
      scheduleDraw();
      break;
    case "event":
      s.events.push(m.event);
      if (m.event.replan) s.replans.push(m.event.replan.path);
      if (m.event.cells) for (const c of m.event.cells) if (m.event.kind === "static_added") setCell(c.x, c.y, true);
      logLine(m.event.kind, describeEvent(m.event));
      break;
    case "summary":
      s.summary = m.summary;
      renderSummary(m.summary);
      for (const id of ["pause", "stop"]) $(id).disabled = true;
      {
        // Why it ended, in the words of the event that ended it.
        const end = m.summary.end_reason;
        const ev = s.events.filter((e) => e.kind === end).pop();
        const words = { no_path: "No path", stalled: "Stalled", collision: "Collision", timeout: "Timed out", stopped: "Stopped" }[end] || end;
        status(m.summary.reached_goal ? "Goal reached." : `Mission ended. ${words}${ev && ev.detail ? ": " + ev.detail : ""}.`,
          !m.summary.reached_goal && end !== "stopped");
      }
      scheduleDraw();
      break;
    case "error":
      logLine("error", `error: ${m.message}${m.pointer ? " (at " + m.pointer + ")" : ""}`);
      status(m.message, true);
      break;
  }
  $("export-json").disabled = $("export-csv").disabled = s.samples.length === 0;
}

export function renderSummary(sum) {
  const rowsDef = [
    ["Total time (s)", sum.total_time_s.toFixed(2)],
    ["Distance travelled (m)", sum.distance_travelled_m.toFixed(2)],
    ["Expanded nodes", sum.expanded_nodes],
    ["Turning points", sum.turning_points],
    ["Turning angle (°)", sum.turning_angle_deg.toFixed(2)],
    ["Planning time (ms)", sum.planning_time_ms.toFixed(3)],
    ["Min clearance (m)", sum.min_clearance_m.toFixed(2)],
    ["Max cross-track error (m)", sum.max_cross_track_error_m.toFixed(2)],
    ["Encounters", sum.encounters], ["Replans", sum.replans],
    ["Outcome", sum.end_reason],
  ];
  $("summary").querySelector("tbody").innerHTML = rowsDef.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
}

export function send(msg) {
  const s = S.session;
  if (s && s.ws.readyState === 1) s.ws.send(JSON.stringify(msg));
}

export function togglePause() {
  const s = S.session;
  if (!s || s.summary) return;
  s.paused = !s.paused;
  send({ type: s.paused ? "pause" : "resume" });
  $("pause").firstChild.textContent = s.paused ? "Resume " : "Pause ";
}
