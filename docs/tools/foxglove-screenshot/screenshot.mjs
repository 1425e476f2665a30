// Opens a tracksim MCAP recording with docs/foxglove-layout.json in the open-source Foxglove Studio
// (the web bundle inside @foxglove/studio-base 1.48.0) in headless Chromium, seeks to a time and
// takes a screenshot. See README.md.
//
//   node screenshot.mjs --mcap /tmp/paper.mcap [--layout ../../foxglove-layout.json]
//        [--out ../../img/foxglove-layout.png] [--time END|SECONDS] [--width 1600] [--height 900]
//        [--chromium /usr/bin/chromium] [--keep-open]
import { createReadStream, readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { dirname, extname, join, normalize, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";

import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const { values: args } = parseArgs({
  options: {
    mcap: { type: "string" },
    layout: { type: "string", default: join(here, "../../foxglove-layout.json") },
    out: { type: "string", default: join(here, "../../img/foxglove-layout.png") },
    time: { type: "string", default: "end" },
    width: { type: "string", default: "1600" },
    height: { type: "string", default: "900" },
    chromium: { type: "string", default: "/usr/bin/chromium" },
    settle: { type: "string", default: "25" },
    "keep-open": { type: "boolean", default: false },
    // Print the data source's problem list (schemas Studio cannot read, …) and exit 1 if any.
    problems: { type: "boolean", default: false },
  },
});
if (!args.mcap) {
  console.error("usage: node screenshot.mjs --mcap RUN.mcap [--layout L.json] [--out OUT.png] [--time end|SECONDS]");
  process.exit(2);
}

const mcapPath = resolve(args.mcap);
const layoutPath = resolve(args.layout);
const modules = join(here, "node_modules");
const roots = {
  "/react/": join(modules, "react/umd"),
  "/react-dom/": join(modules, "react-dom/umd"),
  "/studio/": join(modules, "@foxglove/studio-base/assets"),
};
const types = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".json": "application/json",
  ".wasm": "application/wasm",
  ".png": "image/png",
  ".ttf": "font/ttf",
  ".mcap": "application/octet-stream",
};

function fileFor(pathname) {
  if (pathname === "/" || pathname === "/index.html") return join(here, "index.html");
  if (pathname === "/host.js") return join(here, "host.js");
  if (pathname === "/layout.json") return layoutPath;
  if (pathname === "/data/recording.mcap") return mcapPath;
  for (const [prefix, dir] of Object.entries(roots)) {
    if (pathname.startsWith(prefix)) {
      const file = normalize(join(dir, pathname.slice(prefix.length)));
      if (file.startsWith(dir)) return file;
    }
  }
  return undefined;
}

// A static server on loopback with HTTP Range requests (the remote-file data source reads the MCAP
// in ranges).
const server = createServer((req, res) => {
  const url = new URL(req.url, "http://localhost");
  const file = fileFor(decodeURIComponent(url.pathname));
  let size;
  try {
    size = file && statSync(file).isFile() ? statSync(file).size : undefined;
  } catch {
    size = undefined;
  }
  if (size == undefined) {
    console.log(`404 ${req.url}`);
    res.writeHead(404).end();
    return;
  }
  const headers = {
    "Content-Type": types[extname(file)] ?? "application/octet-stream",
    "Accept-Ranges": "bytes",
    "Access-Control-Allow-Origin": "*",
    "Cache-Control": "no-store",
  };
  const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
  if (range) {
    let start = range[1] === "" ? size - Number(range[2]) : Number(range[1]);
    let end = range[1] === "" || range[2] === "" ? size - 1 : Math.min(Number(range[2]), size - 1);
    if (!(start >= 0 && start <= end)) {
      res.writeHead(416, { "Content-Range": `bytes */${size}` }).end();
      return;
    }
    res.writeHead(206, { ...headers, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
    if (req.method === "HEAD") return res.end();
    createReadStream(file, { start, end }).pipe(res);
    return;
  }
  res.writeHead(200, { ...headers, "Content-Length": size });
  if (req.method === "HEAD") return res.end();
  createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}`;

// The end of the recording, from the MCAP footer's summary (Statistics record: message_end_time).
function recordingEndNs(path) {
  const buf = readFileSync(path);
  // Footer: opcode 0x02, length 20, summary_start u64, summary_offset_start u64, crc u32; then magic (8).
  const footer = buf.length - 8 - 29;
  const summaryStart = Number(buf.readBigUInt64LE(footer + 9));
  for (let at = summaryStart; at < footer; ) {
    const op = buf[at];
    const len = Number(buf.readBigUInt64LE(at + 1));
    if (op === 0x0b) {
      // Statistics: message_count u64, schema_count u16, channel_count u32, attachment_count u32,
      // metadata_count u32, chunk_count u32, message_start_time u64, message_end_time u64, ...
      return buf.readBigUInt64LE(at + 9 + 8 + 2 + 4 + 4 + 4 + 4 + 8);
    }
    at += 9 + len;
  }
  throw new Error("no Statistics record in the MCAP summary");
}
const timeNs = args.time === "end" ? recordingEndNs(mcapPath) : BigInt(Math.round(Number(args.time) * 1e9));
const seconds = timeNs / 1_000_000_000n;
const nanos = String(timeNs % 1_000_000_000n).padStart(9, "0");
const rfc3339 = new Date(Number(seconds) * 1000).toISOString().replace(/\.\d{3}Z$/, `.${nanos}Z`);

const page_url = new URL(base + "/");
page_url.searchParams.set("ds", "remote-file");
page_url.searchParams.set("ds.url", `${base}/data/recording.mcap`);
page_url.searchParams.set("layoutId", "tracksim");
page_url.searchParams.set("time", rfc3339);
console.log(`serving on ${base}; opening ${page_url.href}`);

const browser = await chromium.launch({
  executablePath: args.chromium,
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    // WebGL for the 3D panel without a GPU: SwiftShader.
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
  ],
});
const page = await browser.newPage({ viewport: { width: Number(args.width), height: Number(args.height) } });
page.on("console", (msg) => {
  if (process.env.FG_VERBOSE || ["error", "warning"].includes(msg.type())) console.log(`[browser ${msg.type()}] ${msg.text()}`);
});
page.on("pageerror", (err) => console.log(`[browser pageerror] ${err.message}`));
await page.goto(page_url.href, { waitUntil: "load" });
// Wait for the panels and for the recording to be opened, then tidy the window for the picture:
// collapse the sidebar (the data source's topic list) and dismiss the 3D panel's first-use hint.
await page.waitForSelector(".mosaic", { timeout: 60_000 });
await page.getByText("/data/recording.mcap").first().waitFor({ timeout: 60_000 });
const openTab = page.locator("[data-sidebar-key].Mui-selected");
if ((await openTab.count()) > 0) await openTab.first().click();
const hint = page.locator("text=Open settings to configure topics and layers.");
if ((await hint.count()) > 0) {
  await hint.locator("xpath=..").locator("button").first().click().catch(() => {});
}
// The plots fill in as the player preloads the whole file in the background; give it time.
await page.waitForTimeout(Number(args.settle) * 1000);
let problemCount = 0;
if (args.problems) {
  // The data source tab (first in the sidebar) lists them; open it unless it is open.
  if ((await page.getByText("Problems").count()) === 0) {
    await page.locator("[data-sidebar-key]").first().click();
  }
  await page.getByText("Problems").first().click();
  await page.waitForTimeout(1000);
  if ((await page.getByText("No problems found").count()) > 0) {
    console.log("problems: none");
  } else {
    const items = await page.locator("text=/^Error|^Warning/").allInnerTexts();
    problemCount = Math.max(items.length, 1);
    for (const item of items) console.log(`problem: ${item}`);
  }
} else {
  await page.screenshot({ path: args.out });
  console.log(`wrote ${args.out} (time ${rfc3339})`);
}
if (!args["keep-open"]) {
  await browser.close();
  server.close();
}
if (problemCount > 0) process.exitCode = 1;
