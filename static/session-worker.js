// A mission's WebSocket, off the page's main thread: here the server's
// frames are parsed, and consecutive states are gathered into columns, so
// that the page gets one message a frame however fast the server streams
// (an hour at top speed is 36 000 states in 20 s). Events, the summary and
// errors pass one by one, in their order among the states.

/** The sample's numeric fields, in the order the page's store keeps them. */
let columns = [];
let ws = null, queue = [], states = null, timer = null;

/** Most milliseconds a frame waits here before it goes to the page. */
const BATCH_MS = 16;

function take(text) {
  let m;
  try { m = JSON.parse(text); } catch { return; }
  if (m.type === "state") {
    if (!states) {
      states = { type: "states", n: 0, cols: columns.map(() => []), ticks: [], modes: [], tracks: [], last: null };
      queue.push(states);
    }
    states.n++;
    columns.forEach((c, i) => states.cols[i].push(m.vehicle[c]));
    states.ticks.push(m.tick);
    states.modes.push(m.mode);
    for (const o of m.obstacles) states.tracks.push(o.id, m.t_s, o.position_m.x, o.position_m.y);
    states.last = m; // the newest state whole: the vehicle, the obstacles, the mode
  } else {
    states = null;
    queue.push(m);
  }
  if (!timer) timer = setTimeout(flush, BATCH_MS);
}

function flush() {
  clearTimeout(timer);
  timer = null;
  if (!queue.length) return;
  const items = queue, transfer = [];
  queue = []; states = null;
  for (const it of items) {
    if (it.type !== "states") continue;
    it.cols = it.cols.map((a) => Float64Array.from(a));
    it.ticks = Float64Array.from(it.ticks);
    transfer.push(...it.cols.map((a) => a.buffer), it.ticks.buffer);
  }
  postMessage({ op: "batch", items }, transfer);
}

onmessage = (e) => {
  const m = e.data;
  if (m.op === "open") {
    columns = m.columns;
    ws = new WebSocket(m.url, m.protocols);
    ws.onopen = () => postMessage({ op: "open", protocol: ws.protocol });
    ws.onmessage = (ev) => take(ev.data);
    ws.onerror = () => {};
    ws.onclose = (ev) => { flush(); postMessage({ op: "close", code: ev.code, reason: ev.reason }); };
  } else if (m.op === "send") {
    if (ws && ws.readyState === 1) ws.send(m.text);
  } else if (m.op === "close") {
    if (ws) ws.close();
  }
};
