// Planning: the request from what is on screen, the inputs bounded by the
// server's limits, the metrics table (a column per planner, each compared
// with a chosen baseline), and which route an export takes.

import { $, S, outOfBounds, status, problemText, say, unreachable } from "./state.js";
import { rows } from "./grid.js";
import { draw } from "./draw.js";
import { chosenPlanners, pathKey, plannerLabel, renderPlannerLegend } from "./planners.js";
import { api } from "./api.js";
import { gridBody, noGoBody } from "./chart.js";
import { alert } from "./alerts.js";
import { durationText, energyText, lengthText } from "./units.js";

/** The plan request for what is on screen. */
export function planRequest(planners = chosenPlanners()) {
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const body = {
    ...gridBody(rows()), start: S.start, goal: S.goal, planners,
    options: {
      return_expanded: $("show-expanded").checked,
      vehicle_radius_m: radius, safety_margin_m: margin, objective: $("objective").value,
    },
  };
  // Classic A*'s own option goes only with classic A*.
  if (planners.includes("astar")) body.options.allow_corner_cutting = $("corner").checked;
  const noGo = noGoBody();
  if (noGo) body.no_go = noGo;
  if (S.current && S.scenario && S.scenario.current) body.current = S.scenario.current;
  return body;
}

/**
 * Bounds the inputs by the server's limits (`GET /api/v1/limits`): the
 * hull and margin together by its largest clearance at this map's cell
 * size, the mission's time by its longest mission.
 */
export function applyLimits() {
  const L = S.limits;
  if (!L) return;
  const maxClear = L.max_clearance_cells * S.resolution;
  const why = `the server plans for a hull and margin of at most ${L.max_clearance_cells} cells together: ${+maxClear.toFixed(3)} m on this map`;
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  for (const [id, other] of [["hull-radius", margin], ["hull-margin", radius]]) {
    $(id).max = String(Math.max(0, maxClear - other));
    $(id).dataset.why = why;
  }
  $("vehicle-radius").max = String(maxClear);
  $("vehicle-radius").dataset.why = `the server plans for a hull of at most ${L.max_clearance_cells} cells: ${+maxClear.toFixed(3)} m on this map`;
  // Live missions are shorter than offline ones: Start says so past the live bound.
  $("max-time").max = String(L.max_offline_mission_s);
  $("max-time").dataset.why = `the server's longest offline simulation is ${durationText(L.max_offline_mission_s)}`;
}

export async function plan() {
  if (!S.width) return;
  for (const [name, c] of [["start", S.start], ["goal", S.goal]]) {
    if (c && S.blocked[c.y * S.width + c.x]) { status(`The ${name} (${c.x}, ${c.y}) is on a blocked cell: move it to a free one.`, true); return; }
  }
  const bad = outOfBounds(["hull-radius", "hull-margin"]);
  if (bad) { status(bad, true); alert("refused", bad); return; }
  status("Planning…");
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const planners = chosenPlanners();
  if (!planners.length) { status("Choose at least one planner the chosen options allow.", true); return; }
  const body = planRequest(planners);
  let res;
  try {
    res = await api("/api/v1/plan", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  } catch {
    unreachable("plan", plan);
    return;
  }
  if (!res.ok) { const text = await problemText(res); status(text, true); alert("refused", text); return; }
  S.plan = await res.json();
  const onEarth = !!(S.chart && S.chart.georef) && S.plan.results.some((r) => r.found);
  $("export-geojson").disabled = !onEarth;
  $("export-qgc").disabled = !onEarth;
  S.band.clearance_m = radius + margin;
  renderMetrics();
  draw();
  const missing = S.plan.results.find((r) => !r.found);
  const hull = radius + margin > 0 ? ` for a hull of ${radius} m + ${margin} m margin` : "";
  const paper = planners.length === 2 && planners.includes("astar") && planners.includes("improved_astar");
  const which = paper ? "both planners" : planners.map(plannerLabel).join(", ");
  status(missing ? `No path${hull}: ${missing.no_path ? missing.no_path.detail : "start and goal are not connected"}.`
    : `Planned with ${which}${hull}.`, !!missing);
}

/** The metrics rows: label, key, how a value reads, and whether lower is better (planning times vary: no verdict). */
const ROWS = [
  ["Expanded nodes", "expanded_nodes", (v) => v.toFixed(0), true],
  ["Path length", "path_length_m", (v) => lengthText(v), true],
  ["Turning points", "turning_points", (v) => v.toFixed(0), true],
  ["Turning angle (°)", "turning_angle_deg", (v) => v.toFixed(2), true],
  // At the cruise speed in the current (null: no headway on some leg).
  ["Travel time", "travel_time_s", (v) => durationText(v), true],
  ["Energy", "energy_kj", (v) => energyText(v), true],
  ["Planning time (ms)", "planning_time_ms", (v) => v.toFixed(3), false],
];

/** The planner the others are compared with: the chosen one, else classic A*, else the first. */
function baselineOf(results) {
  const found = results.filter((r) => r.found).map((r) => r.planner);
  const chosen = $("baseline").value;
  if (found.includes(chosen)) return chosen;
  return found.includes("astar") ? "astar" : found[0];
}

/** One column per planner in the answer; each compared with the baseline
 * (its change in % under its value) when both found a path. A planner
 * without a path says so, and why. */
export function renderMetrics() {
  renderPlannerLegend();
  renderExportChoice();
  const table = $("metrics");
  const tbody = table.querySelector("tbody");
  tbody.innerHTML = "";
  const old = table.querySelector("caption");
  if (old) old.remove();
  if (!S.plan) {
    table.querySelector("thead").innerHTML = "";
    $("baseline-label").hidden = true;
    tbody.innerHTML = '<tr><td>Press Plan (P) to compare the planners on this map.</td></tr>';
    return;
  }
  const results = S.plan.results;
  const found = results.filter((r) => r.found);
  const base = found.length > 1 ? baselineOf(results) : null;
  const select = $("baseline");
  $("baseline-label").hidden = !base;
  if (base) {
    select.innerHTML = found.map((r) => `<option value="${r.planner}">${plannerLabel(r.planner)}</option>`).join("");
    select.value = base;
  }
  const baseResult = results.find((r) => r.planner === base);
  table.querySelector("thead").innerHTML = "<tr><th></th>" +
    results.map((r) => `<th data-planner="${r.planner}">${plannerLabel(r.planner)}${r.planner === base ? '<span class="change">baseline</span>' : ""}</th>`).join("") + "</tr>";
  ROWS.forEach(([label, key, text, judged], row) => {
    const tr = document.createElement("tr");
    tr.dataset.metric = key;
    let html = `<td>${label}</td>`;
    for (const r of results) {
      if (r.found) {
        const v = r.metrics[key];
        let change = "";
        const b = baseResult && baseResult.metrics[key];
        if (base && r.planner !== base && v !== null && b !== null && b !== undefined) {
          const pct = b === 0 ? 0 : ((v - b) / b) * 100;
          const verdict = !judged ? "" : pct < 0 ? "better" : pct > 0 ? "worse" : "";
          change = `<span class="change ${verdict}" title="${plannerLabel(r.planner)} against ${plannerLabel(base)}">${pct > 0 ? "+" : ""}${pct.toFixed(1)} %</span>`;
        }
        html += `<td data-planner="${r.planner}" data-value="${v === null ? "" : v}">${v === null ? "no headway" : text(v)}${change}</td>`;
      } else if (row === 0) {
        const why = r.no_path ? `${say(r.no_path.reason)}: ${r.no_path.detail}` : "start and goal are not connected";
        html += `<td class="nopath" data-planner="${r.planner}" rowspan="${ROWS.length}">no path (${why})</td>`;
      }
    }
    tr.innerHTML = html;
    tbody.appendChild(tr);
  });
  const notes = [];
  if (S.plan.stale) notes.push("This plan was made before the mission started: the mission flies its own route, drawn bold; this one is faint.");
  // Planners that found the very same path: one line would hide the other.
  found.forEach((r, i) => found.slice(i + 1).forEach((q) => {
    if (pathKey(r.path) === pathKey(q.path)) notes.push(`${plannerLabel(r.planner)} and ${plannerLabel(q.planner)} found the same path (drawn dashed over each other).`);
  }));
  if (notes.length) {
    const caption = document.createElement("caption");
    caption.id = "same-path";
    caption.textContent = notes.join(" ");
    table.appendChild(caption);
  }
}

/** The routes an export may take: each planner's that found one, and the running mission's. */
export function renderExportChoice() {
  const select = $("export-route");
  const was = select.value;
  const options = (S.plan ? S.plan.results.filter((r) => r.found) : []).map((r) => [r.planner, plannerLabel(r.planner)]);
  const s = S.session;
  if (s && s.plan && s.plan.found) options.unshift(["session", `the mission's (${plannerLabel(s.plan.planner)})`]);
  select.innerHTML = options.map(([v, t]) => `<option value="${v}">${t}</option>`).join("");
  const names = options.map(([v]) => v);
  select.value = names.includes(was) ? was : names.includes("session") ? "session" : names.includes("improved_astar") ? "improved_astar" : names[0] || "";
}

/**
 * The plan request of the route chosen for export: one planner's plan, or
 * the mission's (its planner, for its hull and margin as the session planned).
 */
export function exportRequest() {
  const choice = $("export-route").value;
  const s = S.session;
  if (choice === "session" && s && s.parameters) {
    const body = planRequest([s.plan.planner]);
    body.options.vehicle_radius_m = s.parameters.vehicle.radius_m;
    body.options.safety_margin_m = s.parameters.plan_safety_margin_m;
    body.options.clearance_weight = s.parameters.plan_clearance_weight;
    body.options.clearance_m = s.parameters.plan_clearance_m;
    return body;
  }
  return planRequest(choice ? [choice] : chosenPlanners());
}
