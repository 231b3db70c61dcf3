// What the player scripts (render.js, media.js) share: headless Chromium on a page that may
// fetch nothing from the network, with the page's errors collected.
"use strict";

const path = require("path");
const { chromium } = require("playwright-core");

const CHROMIUM = process.env.TOONVEC_CHROMIUM || "/usr/bin/chromium";
const ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--no-first-run",
];

const fileUrl = (file) => "file://" + path.resolve(file);

async function twoFrames(page) {
  await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
}

// Run `body(page)` on one page of a fresh browser (`context`: Playwright's context options,
// `args`: Chromium flags beyond ARGS) and print {...what body returns, errors} on stdout.
// Every request that is not file: or data: is aborted and counted as an error, as are the
// page's uncaught exceptions and console errors. A failure is a stack on stderr, exit 1.
function run(context, args, body) {
  const errors = [];
  const session = async () => {
    const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: [...ARGS, ...args] });
    try {
      const ctx = await browser.newContext(context);
      await ctx.route("**/*", (route) => {
        const url = route.request().url();
        if (url.startsWith("file:") || url.startsWith("data:")) return route.continue();
        errors.push(`blocked network request ${url}`);
        return route.abort();
      });
      const page = await ctx.newPage();
      page.on("pageerror", (e) => errors.push(`page error: ${e.message}`));
      page.on("console", (m) => {
        if (m.type() === "error") errors.push(`console: ${m.text()}`);
      });
      return await body(page);
    } finally {
      await browser.close();
    }
  };
  session().then(
    (result) => process.stdout.write(JSON.stringify({ ...result, errors }) + "\n"),
    (e) => {
      process.stderr.write(String((e && e.stack) || e) + "\n");
      process.exit(1);
    },
  );
}

module.exports = { fileUrl, run, twoFrames };
