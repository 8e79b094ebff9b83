// The page's side of a mission's WebSocket, which lives in a worker
// (session-worker.js): the WebSocket's own interface (readyState, send,
// close, onopen, onmessage, onclose), with the server's frames already
// parsed and consecutive states gathered into one `states` message.

import { COLUMNS } from "./samples.js";

export class SessionSocket {
  constructor(url, protocols) {
    this.readyState = 0;
    this.protocol = "";
    this.onopen = null; this.onmessage = null; this.onclose = null;
    this.worker = new Worker("/static/session-worker.js");
    this.worker.onmessage = (e) => {
      const m = e.data;
      if (m.op === "open") { this.readyState = 1; this.protocol = m.protocol; if (this.onopen) this.onopen(); }
      else if (m.op === "batch") { for (const item of m.items) if (this.onmessage) this.onmessage(item); }
      else if (m.op === "close") {
        this.readyState = 3;
        this.worker.terminate();
        if (this.onclose) this.onclose({ code: m.code, reason: m.reason });
      }
    };
    this.worker.postMessage({ op: "open", url, protocols, columns: COLUMNS });
  }

  send(text) {
    if (this.readyState === 1) this.worker.postMessage({ op: "send", text });
  }

  close() {
    if (this.readyState >= 2) return;
    this.readyState = 2;
    this.worker.postMessage({ op: "close" });
  }
}
