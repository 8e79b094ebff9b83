// A mission run offline (POST /api/v1/simulate): for transits longer than
// a live mission may last (a chart's hundreds of kilometres), with the
// controller's command held while nothing is near (`hold_s`). The answer
// is shown as a mission that has ended: its route, trail, log, summary,
// plots and exports, as a live one's.

import { $, S, outOfBounds, problemText, status, unreachable } from "./state.js";
import { api } from "./api.js";
import { endSession, logLine, describeEvent, missionRequest, renderSummary } from "./session.js";
import { SampleStore, trailPush } from "./samples.js";
import { scheduleDraw } from "./plots.js";
import { renderMetrics } from "./planning.js";
import { durationText, lengthText } from "./units.js";

/** Longest hold of an offline run, s: the one that makes a 296 km transit take seconds. */
const HOLD_S = 60;
/** Most samples an offline run sends back (its `sample_every` is set to keep within them). */
const OFFLINE_SAMPLES = 20000;

export async function runOffline() {
  if (!S.width) return;
  const bad = outOfBounds(["max-time", "vehicle-radius"]);
  if (bad) { status(bad, true); return; }
  const request = missionRequest();
  const dt = request.dt_s || 0.1, maxTime = request.max_time_s || 600;
  request.hold_s = HOLD_S;
  request.sample_every = Math.max(1, Math.ceil(maxTime / dt / OFFLINE_SAMPLES));
  endSession({ clear: true });
  if (S.plan) { S.plan.stale = true; renderMetrics(); }
  status(`Simulating ${durationText(maxTime)} offline (the controller's command held up to ${HOLD_S} s while nothing is near)…`);
  $("run-offline").disabled = true;
  let res;
  try {
    res = await api("/api/v1/simulate", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(request) });
  } catch {
    $("run-offline").disabled = false;
    unreachable("simulate offline", runOffline);
    return;
  }
  $("run-offline").disabled = false;
  if (!res.ok) { status(`Cannot simulate offline: ${await problemText(res)}`, true); return; }
  const answer = await res.json();
  show(request, answer);
}

/** Shows an offline answer as an ended mission. */
function show(request, a) {
  const every = request.sample_every;
  const s = {
    ws: { readyState: 3, close() {}, send() {} }, request, phase: "ended", offline: true, plan: a.plan, parameters: a.parameters,
    trail: [], samples: new SampleStore(), events: a.events, obstacles: [], replans: [], injected: [], dropped: [],
    obstacleTrack: [], vehicle: null, radius: a.parameters.vehicle.radius_m, paused: false, summary: a.summary,
    closing: true, userStopped: false, t_s: a.summary.total_time_s, states: a.trajectory.length, stateEvery: every, mode: null,
  };
  const dt = a.parameters.sim.dt_s;
  let last = null;
  for (const p of a.trajectory) {
    const tick = Math.round(p.t_s / dt);
    if (last) s.travelled_m = (s.travelled_m || 0) + Math.hypot(p.x_m - last.x_m, p.y_m - last.y_m);
    s.samples.push(p, tick, every);
    trailPush(s.trail, { x: p.x_m / S.resolution, y: p.y_m / S.resolution }, false);
    last = p;
  }
  for (const e of a.events) if (e.replan) s.replans.push(e.replan.path);
  s.vehicle = last; s.mode = last && last.mode;
  S.session = s;
  S.band.clearance_m = a.parameters.plan_required_clearance_m;
  for (const e of a.events) logLine(e.kind, describeEvent(e));
  renderSummary(a.summary);
  for (const id of ["export-json", "export-csv", "export-events"]) $(id).disabled = s.samples.length === 0;
  const held = a.summary.held_ticks, ticks = Math.round(a.summary.total_time_s / dt);
  const end = a.summary.reached_goal ? "reached the goal" : `ended: ${a.summary.end_reason.replace(/_/g, " ")}`;
  status(`Offline: ${end} after ${durationText(a.summary.total_time_s)} and ${lengthText(a.summary.distance_travelled_m)} ` +
    `(${ticks ? Math.round((100 * held) / ticks) : 0} % of the ticks on held commands).`, !a.summary.reached_goal);
  scheduleDraw();
}
