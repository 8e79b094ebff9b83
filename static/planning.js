// Planning: the request from what is on screen, and the metrics table with
// a column per planner in the answer.

import { $, S, status, problemText, say, unreachableText } from "./state.js";
import { rows } from "./grid.js";
import { draw } from "./draw.js";
import { chosenPlanners, pathKey, plannerLabel, renderPlannerLegend } from "./planners.js";
import { api } from "./api.js";
import { gridBody, noGoBody } from "./chart.js";

/** The plan request for what is on screen. */
export function planRequest(planners = chosenPlanners()) {
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const body = {
    ...gridBody(rows()), start: S.start, goal: S.goal, planners,
    options: {
      allow_corner_cutting: $("corner").checked, return_expanded: $("show-expanded").checked,
      vehicle_radius_m: radius, safety_margin_m: margin, objective: $("objective").value,
    },
  };
  const noGo = noGoBody();
  if (noGo) body.no_go = noGo;
  if (S.current && S.scenario && S.scenario.current) body.current = S.scenario.current;
  return body;
}

export async function plan() {
  if (!S.width) return;
  for (const [name, c] of [["start", S.start], ["goal", S.goal]]) {
    if (c && S.blocked[c.y * S.width + c.x]) { status(`The ${name} (${c.x}, ${c.y}) is on a blocked cell: move it to a free one.`, true); return; }
  }
  status("Planning…");
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const planners = chosenPlanners();
  if (!planners.length) { status("Choose at least one planner.", true); return; }
  const body = planRequest(planners);
  let res;
  try {
    res = await api("/api/v1/plan", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  } catch {
    status(unreachableText("plan"), true, plan);
    return;
  }
  if (!res.ok) { status(await problemText(res), true); return; }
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

/** One column per planner in the answer, and the change of the last
 * against the first (the paper's improved A* against classic A*) when both
 * found a path. A planner without a path says so, and why. */
export function renderMetrics() {
  renderPlannerLegend();
  const table = $("metrics");
  const tbody = table.querySelector("tbody");
  tbody.innerHTML = "";
  const old = table.querySelector("caption");
  if (old) old.remove();
  if (!S.plan) {
    table.querySelector("thead").innerHTML = "";
    tbody.innerHTML = '<tr><td>Press Plan (P) to compare the planners on this map.</td></tr>';
    return;
  }
  const results = S.plan.results;
  const found = results.filter((r) => r.found);
  const compare = found.length > 1 && found.length === results.length;
  table.querySelector("thead").innerHTML = "<tr><th></th>" +
    results.map((r) => `<th data-planner="${r.planner}">${plannerLabel(r.planner)}</th>`).join("") +
    (compare ? "<th>change</th>" : "") + "</tr>";
  const rowsDef = [
    ["Expanded nodes", "expanded_nodes", 0, true],
    ["Path length (m)", "path_length_m", 2, true],
    ["Turning points", "turning_points", 0, true],
    ["Turning angle (°)", "turning_angle_deg", 2, true],
    // At the cruise speed in the current (null: no headway on some leg).
    ["Travel time (s)", "travel_time_s", 1, true],
    ["Energy (kJ)", "energy_kj", 2, true],
    // Planning times vary from run to run: their change is not a verdict.
    ["Planning time (ms)", "planning_time_ms", 3, false],
  ];
  const first = results[0], last = results[results.length - 1];
  rowsDef.forEach(([label, key, d, judged], row) => {
    const tr = document.createElement("tr");
    tr.dataset.metric = key;
    let html = `<td>${label}</td>`;
    for (const r of results) {
      if (r.found) {
        const v = r.metrics[key];
        html += `<td data-planner="${r.planner}">${v === null ? "no headway" : v.toFixed(d)}</td>`;
      }
      else if (row === 0) {
        const why = r.no_path ? `${say(r.no_path.reason)}: ${r.no_path.detail}` : "start and goal are not connected";
        html += `<td class="nopath" data-planner="${r.planner}" rowspan="${rowsDef.length}">no path (${why})</td>`;
      }
    }
    if (compare && (first.metrics[key] === null || last.metrics[key] === null)) html += "<td></td>";
    else if (compare) {
      const x = first.metrics[key], y = last.metrics[key];
      const change = x === 0 ? 0 : ((y - x) / x) * 100;
      const verdict = !judged ? "" : change < 0 ? "better" : change > 0 ? "worse" : "";
      html += `<td class="${verdict}" title="${plannerLabel(last.planner)} against ${plannerLabel(first.planner)}">${change > 0 ? "+" : ""}${change.toFixed(1)} %</td>`;
    }
    tr.innerHTML = html;
    tbody.appendChild(tr);
  });
  // Planners that found the very same path: one line would hide the other.
  const same = [];
  found.forEach((r, i) => found.slice(i + 1).forEach((q) => {
    if (pathKey(r.path) === pathKey(q.path)) same.push(`${plannerLabel(r.planner)} and ${plannerLabel(q.planner)} found the same path (drawn dashed over each other).`);
  }));
  if (same.length) {
    const caption = document.createElement("caption");
    caption.id = "same-path";
    caption.textContent = same.join(" ");
    table.appendChild(caption);
  }
}
