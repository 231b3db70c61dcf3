#!/usr/bin/env node
// Play toonvec's .lottie in dotlottie-web (LottieFiles' player: thorvg compiled to WASM) inside
// headless Chromium, on the docs' own page (docs/examples/recolour.html), and capture frames.
//
//   node dotlottie.js JOB.json
//
// JOB.json: {"width": 512, "height": 512, "scale": 2, "page": "docs/examples/recolour.html",
//            "items": [{"file": "talk.lottie", "steps": [{"frame": 0}, {"frame": 0, "click": "greyscale"}],
//                       "out": "dir/a"}]}
// The page is served as http://toonvec.test/ with the item's file as its talk.lottie, and the
// player's script and WASM, which the page names on jsDelivr, come from tests/js/node_modules:
// nothing is fetched from the network (every other request is aborted and counted as an error).
// A step's "click" presses the page's button[data-theme=...] (the page switches theme with the
// player's own setTheme); then the player is paused on "frame" and the canvas captured as
// OUT_<index>.png at scale x the canvas size. Prints {"written", "themes", "errors"} on stdout.
"use strict";

const fs = require("fs");
const path = require("path");
const { run, twoFrames } = require("./browser");

const DIST = path.join(__dirname, "node_modules", "@lottiefiles", "dotlottie-web", "dist") + "/";
const CDN = "https://cdn.jsdelivr.net/npm/@lottiefiles/dotlottie-web@";
const ORIGIN = "http://toonvec.test/";
const TYPES = { ".js": "text/javascript", ".wasm": "application/wasm", ".html": "text/html", ".lottie": "application/zip" };

// The page's origin is not the CDN's: a module script and its WASM fetched across origins need CORS.
function serve(route, file) {
  const contentType = TYPES[path.extname(file)] || "application/octet-stream";
  return route.fulfill({ path: file, contentType, headers: { "Access-Control-Allow-Origin": "*" } });
}

async function playItem(page, job, item, written, themes) {
  await page.goto(ORIGIN + path.basename(job.page));
  await page.waitForFunction(() => window.player && window.player.isLoaded, null, { timeout: 60000 });
  await page.evaluate(() => window.player.pause());
  for (let k = 0; k < item.steps.length; k++) {
    const step = item.steps[k];
    if (step.click) await page.click(`button[data-theme="${step.click}"]`);
    await page.evaluate((f) => window.player.setFrame(f), step.frame);
    await twoFrames(page);
    await twoFrames(page);
    themes.push(await page.evaluate(() => window.player.activeThemeId || null));
    const file = `${item.out}_${k}.png`;
    await page.screenshot({ path: file, omitBackground: true, clip: { x: 0, y: 0, width: job.width, height: job.height } });
    written.push(file);
  }
}

const job = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const pageFile = path.resolve(job.page);
const viewport = { width: job.width, height: job.height + 80 };
run({ viewport, deviceScaleFactor: job.scale || 2 }, [], async (page) => {
  const written = [];
  const themes = [];
  let current = null;
  await page.route(CDN + "**", (route) => {
    const name = new URL(route.request().url()).pathname.split("/dist/")[1];
    return serve(route, DIST + name);
  });
  await page.route(ORIGIN + "**", (route) => {
    const name = new URL(route.request().url()).pathname.slice(1);
    if (name === path.basename(pageFile)) return serve(route, pageFile);
    if (name === "talk.lottie") return serve(route, current.file);
    return route.fulfill({ status: 404, body: "not here" });
  });
  for (const item of job.items) {
    current = item;
    await playItem(page, job, item, written, themes);
  }
  return { written, themes };
});
