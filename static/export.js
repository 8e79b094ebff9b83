// Exports of a mission.
//
// - JSON: a complete record. `request` is a simulation request with the
//   obstacles injected and the static cells dropped during the run (at the
//   times the server applied them), so `POST /api/v1/simulate` with it, or
//   opening the file here, runs the same mission again; `plan`,
//   `parameters`, `trajectory`, `obstacle_tracks`, `events` and `summary`
//   are what happened.
// - Trajectory CSV: one row a sample.
// - Events CSV: one row an event, with the encounter's details and the
//   static cells.
// Numbers in the recorded parts are rounded to 6 decimals (1 µm, 1 µs,
// 1 µrad); the request keeps its numbers exactly.
//
// Positions and headings in the recorded parts are in the map frame, as the
// page shows them, and every export says so (`frames` in the JSON, a
// `frame` column in the CSV files); the request stays in the API's frame so
// that it replays. States the server dropped for a page that fell behind
// are listed as gaps (`gaps` in the JSON, `states_missing_before` in the
// trajectory CSV): an export is complete, or says where it is not.

import { S, round6 } from "./state.js";
import { GRID_FRAME, MAP_FRAME, mapOfGrid, mapSample } from "./frame.js";
import { download } from "./chart.js";

/** Rounds every number of a JSON value to 6 decimals. */
function rounded(value) {
  return JSON.parse(JSON.stringify(value, (_, v) => round6(v)));
}

/** The request that replays the mission: the one it started with, plus the client's changes. */
export function replayRequest(s) {
  const request = structuredClone(s.request);
  const added = s.injected.filter((o) => o.appear_at_s !== null).map((o) => ({
    id: o.id, position_m: o.position_m, velocity_mps: o.velocity_mps, radius_m: o.radius_m, appear_at_s: o.appear_at_s,
  }));
  if (added.length) request.obstacles = [...(request.obstacles || []), ...added];
  const dropped = s.dropped
    .filter((d) => d.at_s !== null && d.applied.length)
    .map((d) => ({ at_s: d.at_s, cells: d.applied }));
  if (dropped.length) request.static_events = [...(request.static_events || []), ...dropped];
  return request;
}

/** An event with its position in the map frame. */
function mapEvent(e) {
  if (!e.position_m) return e;
  const m = mapOfGrid(e.position_m.x, e.position_m.y);
  return { ...e, position_m: { x: m.x_m, y: m.y_m } };
}

/** The whole mission as one JSON document. */
export function missionRecord(s) {
  const tracks = {};
  for (const { id, x_m, y_m, ...p } of s.obstacleTrack) (tracks[id] ||= []).push({ ...p, ...mapOfGrid(x_m, y_m) });
  const removed = s.injected.filter((o) => o.remove_at_s !== undefined).map((o) => ({ id: o.id, removed_at_s: o.remove_at_s }));
  return {
    format: "auv-planner mission record 2",
    frames: {
      request: GRID_FRAME, plan: "cells (column, row) and path_m in the map frame, as the API answers",
      trajectory: MAP_FRAME, obstacle_tracks: MAP_FRAME, events: MAP_FRAME,
    },
    request: replayRequest(s),
    // Obstacles taken out during the run: a request cannot say so, so a replay keeps them.
    not_replayed: removed,
    complete: s.samples.gaps.length === 0 && !s.samples.thinned,
    gaps: rounded(s.samples.gaps),
    thinned: s.samples.thinned,
    plan: rounded(s.plan),
    parameters: s.parameters,
    trajectory: rounded(s.samples.all().map(mapSample)),
    obstacle_tracks: rounded(tracks),
    events: rounded(s.events.map(mapEvent)),
    summary: rounded(s.summary),
  };
}

const TRAJECTORY = ["t_s", "x_m", "y_m", "heading_rad", "course_deg", "surge_mps", "yaw_rate_radps", "commanded_surge_mps",
  "commanded_yaw_rate_radps", "planned_heading_rad", "cross_track_error_m", "mode", "states_missing_before", "frame"];
const EVENTS = ["t_s", "kind", "obstacle_id", "x_m", "y_m", "encounter_kind", "encounter_side", "cpa_time_s",
  "cpa_distance_m", "cells", "detail", "frame"];

/** A CSV field: quoted when it holds a comma, a quote or a line break. */
const field = (v) => {
  const text = v === null || v === undefined ? "" : String(round6(v));
  return /[",\n\r]/.test(text) ? `"${text.replace(/"/g, '""')}"` : text;
};
const csv = (header, rows) => [header, ...rows].map((r) => r.map(field).join(",")).join("\n") + "\n";

export function trajectoryCsv(s) {
  const st = s.samples, missing = new Map(st.gaps.map((g) => [g.before_t_s, g.missing]));
  const rowsOut = [];
  for (let i = 0; i < st.length; i++) {
    const p = { ...mapSample(st.at(i)), frame: "map" };
    p.states_missing_before = missing.get(p.t_s) || 0;
    rowsOut.push(TRAJECTORY.map((c) => p[c]));
  }
  return csv(TRAJECTORY, rowsOut);
}

export function eventsCsv(s) {
  return csv(EVENTS, s.events.map((e) => {
    const x = e.encounter || {}, m = e.position_m ? mapOfGrid(e.position_m.x, e.position_m.y) : {};
    return [e.t_s, e.kind, e.obstacle_id, m.x_m, m.y_m,
      x.kind, x.side, x.cpa_time_s, x.cpa_distance_m,
      e.cells ? e.cells.map((c) => `${c.x}:${c.y}`).join(" ") : "", e.detail, "map"];
  }));
}

export function exportJson() {
  const s = S.session; if (!s) return;
  download("mission.json", JSON.stringify(missionRecord(s), null, 2), "application/json");
}

export function exportCsv() {
  const s = S.session; if (!s) return;
  download("mission-trajectory.csv", trajectoryCsv(s), "text/csv");
}

export function exportEvents() {
  const s = S.session; if (!s) return;
  download("mission-events.csv", eventsCsv(s), "text/csv");
}
