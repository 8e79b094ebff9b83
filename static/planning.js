// Planning: the request from what is on screen, and the metrics table with
// a column per planner in the answer.

import { $, S, status, problemText } from "./state.js";
import { rows } from "./grid.js";
import { draw } from "./draw.js";
import { chosenPlanners, plannerLabel, renderPlannerLegend } from "./planners.js";
import { api } from "./api.js";

export async function plan() {
  if (!S.width) return;
  status("Planning…");
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const planners = chosenPlanners();
  if (!planners.length) { status("Choose at least one planner.", true); return; }
  const body = {
    grid: { rows: rows() }, start: S.start, goal: S.goal, resolution_m: S.resolution, planners,
    options: {
      allow_corner_cutting: $("corner").checked, return_expanded: $("show-expanded").checked,
      vehicle_radius_m: radius, safety_margin_m: margin,
    },
  };
  const res = await api("/api/v1/plan", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!res.ok) { status(await problemText(res), true); return; }
  S.plan = await res.json();
  S.band.clearance = (radius + margin) / S.resolution;
  renderMetrics();
  draw();
  const missing = S.plan.results.find((r) => !r.found);
  const hull = radius + margin > 0 ? ` for a hull of ${radius} m + ${margin} m margin` : "";
  const paper = planners.length === 2 && planners.includes("astar") && planners.includes("improved_astar");
  const which = paper ? "both planners" : planners.map(plannerLabel).join(", ");
  status(missing ? `No path${hull}: ${missing.no_path ? missing.no_path.detail : "start and goal are not connected"}.`
    : `Planned with ${which}${hull}.`, !!missing);
}

/** One column per planner in the answer, and the change of the last
 * against the first (the paper's improved A* against classic A*). */
export function renderMetrics() {
  renderPlannerLegend();
  const table = $("metrics");
  const tbody = table.querySelector("tbody");
  tbody.innerHTML = "";
  if (!S.plan) return;
  const results = S.plan.results.filter((r) => r.found);
  table.querySelector("thead").innerHTML = "<tr><th></th>" +
    results.map((r) => `<th data-planner="${r.planner}">${plannerLabel(r.planner)}</th>`).join("") +
    (results.length > 1 ? "<th>change</th>" : "") + "</tr>";
  if (!results.length) return;
  const rowsDef = [
    ["Expanded nodes", "expanded_nodes", 0],
    ["Path length (m)", "path_length_m", 2],
    ["Turning points", "turning_points", 0],
    ["Turning angle (°)", "turning_angle_deg", 2],
    ["Planning time (ms)", "planning_time_ms", 3],
  ];
  const first = results[0], last = results[results.length - 1];
  for (const [label, key, d] of rowsDef) {
    const tr = document.createElement("tr");
    tr.dataset.metric = key;
    let html = `<td>${label}</td>` + results.map((r) => `<td data-planner="${r.planner}">${r.metrics[key].toFixed(d)}</td>`).join("");
    if (results.length > 1) {
      const x = first.metrics[key], y = last.metrics[key];
      const change = x === 0 ? 0 : ((y - x) / x) * 100;
      html += `<td class="${change < 0 ? "better" : change > 0 ? "worse" : ""}" title="${plannerLabel(last.planner)} against ${plannerLabel(first.planner)}">${change > 0 ? "+" : ""}${change.toFixed(1)} %</td>`;
    }
    tr.innerHTML = html;
    tbody.appendChild(tr);
  }
}
