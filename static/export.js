// Exports of a mission: its trajectory, events and summary.

import { S } from "./state.js";

export function download(name, type, text) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export function exportJson() {
  const s = S.session; if (!s) return;
  download("mission.json", "application/json", JSON.stringify({ trajectory: s.samples, events: s.events, summary: s.summary }, null, 2));
}

export function exportCsv() {
  const s = S.session; if (!s) return;
  const cols = ["t_s", "x_m", "y_m", "heading_rad", "surge_mps", "yaw_rate_radps", "commanded_surge_mps", "commanded_yaw_rate_radps", "planned_heading_rad", "cross_track_error_m", "mode"];
  const lines = [cols.join(",")].concat(s.samples.map((p) => cols.map((c) => p[c]).join(",")));
  lines.push("", "event_t_s,kind,obstacle_id,detail");
  for (const e of s.events) lines.push([e.t_s, e.kind, e.obstacle_id || "", JSON.stringify(e.detail || "")].join(","));
  download("mission.csv", "text/csv", lines.join("\n"));
}
