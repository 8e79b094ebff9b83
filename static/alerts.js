// Alerts: what an operator must not miss (collisions, stalls, encounters,
// refusals, a lost link), listed until acknowledged, newest first, with a
// count of those not yet seen in the panel's heading.

const $ = (id) => document.getElementById(id);

/** Most alerts listed; past it the oldest acknowledged go first, then the oldest. */
const MAX_ALERTS = 200;

const KINDS = { collision: "Collision", stall: "Stall", encounter: "Encounter", refused: "Refused", link: "Link lost" };

let next = 1;
export const alerts = [];

export function alert(kind, text) {
  alerts.unshift({ id: next++, kind, text, at: new Date(), acknowledged: false });
  while (alerts.length > MAX_ALERTS) {
    const i = alerts.findLastIndex((a) => a.acknowledged);
    alerts.splice(i >= 0 ? i : alerts.length - 1, 1);
  }
  render();
}

export function acknowledge(id) {
  for (const a of alerts) if (id === undefined || a.id === id) a.acknowledged = true;
  render();
}

function render() {
  const list = $("alerts");
  if (!list) return;
  const open = alerts.filter((a) => !a.acknowledged).length;
  $("alert-count").textContent = open ? `${open} to acknowledge` : "none open";
  $("alert-count").dataset.open = String(open);
  $("ack-all").disabled = open === 0;
  list.replaceChildren(...alerts.map((a) => {
    const li = document.createElement("li");
    li.className = `alert ${a.kind}${a.acknowledged ? " acknowledged" : ""}`;
    li.dataset.alert = String(a.id);
    const text = document.createElement("span");
    text.textContent = `${a.at.toLocaleTimeString([], { hour12: false })} ${KINDS[a.kind] || a.kind}: ${a.text}`;
    li.append(text);
    if (!a.acknowledged) {
      const b = document.createElement("button");
      b.type = "button"; b.textContent = "Acknowledge";
      b.setAttribute("aria-label", `Acknowledge: ${KINDS[a.kind] || a.kind}`);
      b.onclick = () => acknowledge(a.id);
      li.append(" ", b);
    }
    return li;
  }));
}

export function initAlerts() {
  $("ack-all").onclick = () => acknowledge();
  render();
}
