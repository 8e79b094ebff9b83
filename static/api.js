// The API, with the token when the server wants one.

import { $ } from "./state.js";
import { alive, lost } from "./link.js";

// A server started with a token answers /api/ requests without it with 401;
// the viewer then asks for the token once, keeps it for this tab only
// (sessionStorage) and sends it as a bearer header, and on the WebSocket as
// the subprotocol `auv-planner.bearer.<token>` (browsers cannot set headers
// on a WebSocket).
const TOKEN_KEY = "auv-planner-token";

function askToken(why) {
  const dialog = $("token-dialog");
  $("token-why").textContent = why;
  $("token").value = "";
  return new Promise((resolve) => {
    dialog.onclose = () => {
      const token = dialog.returnValue === "ok" ? $("token").value.trim() : "";
      if (token) sessionStorage.setItem(TOKEN_KEY, token);
      resolve(token);
    };
    dialog.showModal();
  });
}

export async function api(url, options = {}) {
  for (let attempt = 0; ; attempt++) {
    const token = sessionStorage.getItem(TOKEN_KEY);
    const headers = { ...(options.headers || {}) };
    if (token) headers.authorization = `Bearer ${token}`;
    let res;
    try {
      res = await fetch(url, { ...options, headers });
    } catch (e) {
      lost();
      throw e;
    }
    alive();
    if (res.status !== 401 || attempt >= 3) return res;
    sessionStorage.removeItem(TOKEN_KEY);
    const why = token ? "The server refused that token. Enter it again." : "Enter the access token you were given for this planning service.";
    if (!(await askToken(why))) return res;
  }
}

export function sessionProtocols() {
  const token = sessionStorage.getItem(TOKEN_KEY);
  return token ? ["auv-planner", `auv-planner.bearer.${token}`] : [];
}
