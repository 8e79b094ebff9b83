// What the browser tests share: the real server on a free loopback port,
// headless Chromium, and reading the page's canvas and downloads.

import { spawn } from "node:child_process";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

export const root = join(dirname(fileURLToPath(import.meta.url)), "..", "..");

/**
 * Starts the server on `addr` (port 0: a free one) and reads the address it
 * bound from its log.
 */
export function startServer(extra = [], addr = "127.0.0.1:0") {
  const bin = process.env.AUV_PLANNER_BIN || join(root, "target", "debug", "auv-planner");
  const child = spawn(bin, ["serve", "--addr", addr, ...extra], { env: { ...process.env, NO_COLOR: "1", RUST_LOG: "info" } });
  return new Promise((resolve, reject) => {
    let log = "";
    const timer = setTimeout(() => reject(new Error(`the server did not start:\n${log}`)), 15000);
    const onData = (chunk) => {
      log += chunk.toString();
      const m = log.replace(/\x1b\[[0-9;]*m/g, "").match(/listening addr=(127\.0\.0\.1:\d+)/);
      if (m) { clearTimeout(timer); resolve({ child, base: `http://${m[1]}` }); }
    };
    child.stdout.on("data", onData);
    child.stderr.on("data", onData);
    child.on("exit", (code) => reject(new Error(`the server exited with ${code}:\n${log}`)));
  });
}

/** Headless Chromium, with the heap measurable (`performance.memory`, `window.gc()`). */
export function launchBrowser() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--enable-precise-memory-info", "--js-flags=--expose-gc"],
  });
}

/** A new page on the viewer at `at`, once it has loaded its first scenario; page errors are collected. */
export async function viewerPage(browser, at, viewport = { width: 1280, height: 800 }) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(at + "/");
  await page.waitForFunction(() => window.viewer && window.viewer.S.width > 0, null, { timeout: 15000 });
  return { page, errors };
}

/** The RGB of the map canvas at a cell centre. */
export async function pixelAtCell(page, x, y) {
  return page.evaluate(([cx, cy]) => {
    const { S } = window.viewer;
    const c = document.getElementById("map");
    const px = Math.round(S.view.ox + (cx + 0.5) * S.view.scale), py = Math.round(S.view.oy + (cy + 0.5) * S.view.scale);
    return Array.from(c.getContext("2d").getImageData(px, py, 1, 1).data.slice(0, 3));
  }, [x, y]);
}

/** All the text of a readable stream (a download). */
export async function streamText(stream) {
  const chunks = [];
  for await (const c of stream) chunks.push(c);
  return Buffer.concat(chunks).toString("utf8");
}

export const near = (rgb, hex) => {
  const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  return rgb.every((v, i) => Math.abs(v - want[i]) <= 40);
};

