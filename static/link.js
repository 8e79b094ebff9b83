// The link to the server, as the page knows it: live, lost since a time,
// or reconnecting (with backoff, by itself). What failed while the link
// was down is retried once it is back. The header shows the state, so the
// page never passes off an old value as current.

const $ = (id) => document.getElementById(id);

/** Seconds between tries while the server cannot be reached: 1, 2, 4… up to 30. */
const BACKOFF_S = [1, 2, 4, 8, 16, 30];
/** Seconds between checks while the link is live and idle. */
const HEARTBEAT_S = 5;

const L = { state: "live", since: null, tries: 0, timer: null, pending: new Map(), onChange: [] };
export const link = L;

function show(text) {
  const el = $("link");
  el.dataset.state = L.state;
  el.textContent = text;
  for (const f of L.onChange) f(L.state);
}

const clock = (d) => d.toLocaleTimeString([], { hour12: false });

/**
 * The server could not be reached doing `what`; `retry` (keyed by `key`,
 * so that one thing is retried once) runs when it is back.
 */
export function lost(key = null, retry = null) {
  if (key && retry) L.pending.set(key, retry);
  if (L.state === "live") {
    L.state = "lost"; L.since = new Date(); L.tries = 0;
    schedule();
  }
}

function schedule() {
  clearTimeout(L.timer);
  const wait = BACKOFF_S[Math.min(L.tries, BACKOFF_S.length - 1)];
  let left = wait;
  const tick = () => {
    if (L.state === "live") return;
    show(`● link lost since ${clock(L.since)} · reconnecting in ${left} s`);
    if (left-- <= 0) { probe(); return; }
    L.timer = setTimeout(tick, 1000);
  };
  L.state = "reconnecting";
  tick();
}

async function probe() {
  show(`● link lost since ${clock(L.since)} · reconnecting…`);
  let up = false;
  try { up = (await fetch("/healthz", { cache: "no-store" })).ok; } catch { up = false; }
  if (!up) { L.tries++; schedule(); return; }
  alive();
}

function heartbeat() {
  clearTimeout(L.timer);
  L.timer = setTimeout(async () => {
    if (L.state !== "live") return;
    try {
      if (!(await fetch("/healthz", { cache: "no-store" })).ok) throw new Error("down");
      heartbeat();
    } catch { lost(); }
  }, HEARTBEAT_S * 1000);
}

/** The server answered: the link is live (and the heartbeat runs). */
export function alive() {
  const was = L.state;
  L.state = "live"; L.since = null;
  show("● live");
  heartbeat();
  if (was !== "live") {
    const retries = [...L.pending.values()];
    L.pending.clear();
    for (const r of retries) r();
  }
}
