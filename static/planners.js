// The planners the server offers: their names, colours and legend entries,
// and the checkboxes that choose them.

import { $, S, escapeHtml } from "./state.js";

export const COLORS = { astar: "#f5b700", improved_astar: "#c04cfd", raw: "#5bc0eb", trail: "#3ddc97", obstacle: "#ff5964" };
// Planners beyond the paper's two take these colours in registry order.
const PLANNER_PALETTE = ["#ff70a6", "#00a6a6", "#e07a00", "#6a4c93", "#2a9d8f"];
// The server's planners (`GET /api/v1/planners`): name, description, default, optimal.
export let PLANNERS = [
  { name: "astar", description: "classic A*", default: true },
  { name: "improved_astar", description: "improved A*", default: true },
];
const PLANNER_LABELS = { astar: "classic A*", improved_astar: "improved A*", jps: "JPS", theta_star: "Theta*" };
export const plannerLabel = (name) => PLANNER_LABELS[name] || name;
export function plannerColour(name) {
  if (COLORS[name]) return COLORS[name];
  const others = PLANNERS.map((p) => p.name).filter((n) => !(n in COLORS));
  const i = Math.max(0, others.indexOf(name));
  return PLANNER_PALETTE[i % PLANNER_PALETTE.length];
}
export const hexToRgba = (hex, a) => `rgba(${[1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16)).join(",")},${a})`;

/** Checkboxes for the planners, the paper's two ticked. */
export function renderPlannerChoice() {
  $("planners").innerHTML = PLANNERS.map((p) =>
    `<label title="${escapeHtml(p.description)}"><input type="checkbox" data-planner="${escapeHtml(p.name)}"${p.default ? " checked" : ""}>` +
    `<i class="sw" style="background:${plannerColour(p.name)}"></i>${escapeHtml(plannerLabel(p.name))}</label>`).join("");
}

export function chosenPlanners() {
  return [...$("planners").querySelectorAll("input[data-planner]")].filter((i) => i.checked && !i.disabled).map((i) => i.dataset.planner);
}

/** What the inputs ask of the planners, as the options the server's planners may refuse. */
function asked() {
  const out = [];
  if ($("objective").value === "time" && S.current && S.current.max > 0) out.push("objective");
  if (Number($("hull-radius").value) > 0) out.push("vehicle_radius_m");
  if (Number($("hull-margin").value) > 0) out.push("safety_margin_m");
  return out;
}

/**
 * Turns off the planners that refuse what the inputs ask (the server says
 * which in `refuses`), with the server's words as their tooltip; the
 * others plan. A planner comes back ticked as it was once allowed again.
 */
export function refreshPlannerChoice() {
  const want = asked();
  for (const input of $("planners").querySelectorAll("input[data-planner]")) {
    const p = PLANNERS.find((x) => x.name === input.dataset.planner);
    const refusal = ((p && p.refuses) || []).find((r) => want.includes(r.option));
    const label = input.closest("label");
    input.disabled = !!refusal;
    label.classList.toggle("refused", !!refusal);
    label.title = refusal ? `Off for these options: ${refusal.detail}` : (p && p.description) || "";
  }
}

/** Legend entries for the planners on screen. */
export function renderPlannerLegend() {
  const names = S.plan ? S.plan.results.map((r) => r.planner) : ["astar", "improved_astar"];
  $("legend-planners").innerHTML = names.map((n) =>
    `<span data-planner="${n}"><i class="sw" style="background:${plannerColour(n)}"></i>${plannerLabel(n)}</span>`).join("");
  // The expanded cells' swatch: a band of each planner's colour, as drawn.
  const stops = names.map((n, i) => `${hexToRgba(plannerColour(n), 0.45)} ${(i * 100) / names.length}% ${((i + 1) * 100) / names.length}%`);
  const swatch = document.querySelector("#legend-expanded .sw");
  if (swatch) swatch.style.background = `linear-gradient(90deg, ${stops.join(", ")})`;
}


/** Takes the server's list of planners (`GET /api/v1/planners`). */
export function setPlanners(list) {
  PLANNERS = list;
}

/** A path as a key that is the same for the same line on the map: the
 * cells where it turns (points on a straight run between them dropped). */
export function pathKey(path) {
  const turns = path.filter((c, i) => {
    if (i === 0 || i === path.length - 1) return true;
    const a = path[i - 1], b = path[i + 1];
    return (c.x - a.x) * (b.y - c.y) !== (c.y - a.y) * (b.x - c.x) || (c.x - a.x) * (b.x - c.x) + (c.y - a.y) * (b.y - c.y) < 0;
  });
  return turns.map((c) => `${c.x},${c.y}`).join(" ");
}
