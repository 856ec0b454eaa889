// The report's 3D views in headless Chromium (Debian's, driven by playwright-core,
// which `.ci/install-deps` installs into tests/tools): the page opened from disk,
// each view scrolled to in turn, waited for and screenshotted; the console's errors
// and every request that is not to a file, blob or data URL (the network) recorded.
//
//     node tests/tools/report_views.js REPORT/index.html OUT_DIR [--play] [--views=N] [--page-shot=FILE]
//
// Prints `RESULT {json}`: the page's load time, when the first view was shown, and
// per view its id, state, screenshot and whether it has a closing to play (with
// --play, each such closing is played and the view screenshotted again at its end);
// --views=N visits only the first N views; --page-shot=FILE screenshots the window
// once the first view is shown.
const path = require("path");
const { chromium } = require("playwright-core");

(async () => {
  const [pagePath, out] = process.argv.slice(2);
  const play = process.argv.includes("--play");
  const option = (name) => (process.argv.find((a) => a.startsWith(`--${name}=`)) || "").split("=")[1];
  const limit = Number(option("views") || Infinity);
  const pageShot = option("page-shot");
  const browser = await chromium.launch({
    executablePath: "/usr/bin/chromium",
    args: [
      "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
    ],
  });
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
  const errors = [], network = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (!/^(file|blob|data):/.test(r.url())) network.push(r.url()); });
  const t0 = Date.now();
  await page.goto("file://" + path.resolve(pagePath), { waitUntil: "load" });
  const loadMs = Date.now() - t0;
  const views = await page.$$("div.view");
  const shots = [];
  let firstViewMs = null;
  for (let k = 0; k < Math.min(views.length, limit); k++) {
    const v = views[k];
    await v.scrollIntoViewIfNeeded();
    await page.waitForFunction((el) => ["shown", "error"].includes(el.dataset.state), v, { timeout: 90000 });
    if (k === 0) {
      firstViewMs = Date.now() - t0;
      if (pageShot) {
        await page.waitForTimeout(1500);
        await page.screenshot({ path: pageShot });
      }
    }
    const state = await v.getAttribute("data-state");
    await page.waitForTimeout(400);
    const stage = await v.$("div.stage");
    const file = path.join(out, `view-${k + 1}.png`);
    await stage.screenshot({ path: file });
    const closing = await v.$eval(".play", (b) => !b.hidden);
    const shot = { id: await v.getAttribute("data-id"), state, file, closing, shownMs: Date.now() - t0 };
    if (play && closing) {
      await v.$eval(".play", (b) => b.click());
      await page.waitForTimeout(1200);
      shot.played = path.join(out, `view-${k + 1}-played.png`);
      await stage.screenshot({ path: shot.played });
    }
    shots.push(shot);
  }
  const open = await page.$$eval("model-viewer", (m) => m.length);
  console.log("RESULT " + JSON.stringify({ loadMs, firstViewMs, views: shots, open, errors, network }));
  await browser.close();
})().catch((e) => {
  console.log("RESULT " + JSON.stringify({ fatal: String(e) }));
  process.exit(1);
});
