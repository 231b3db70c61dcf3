#!/usr/bin/env node
// Render toonvec's exports in real players inside one headless Chromium session.
//
//   node render.js JOB.json
//
// JOB.json: {"width": W, "height": H, "scale": 2, "items": [ITEM, ...]}
//   {"kind": "lottie", "file": "a.json", "frames": [0, 20], "out": "dir/a"}
//       lottie-web (svg renderer) loaded from node_modules; goToAndStop(frame, true)
//   {"kind": "svg", "file": "a.svg", "times": [0, 0.66], "out": "dir/b"}
//       the SVG opened as a document; pauseAnimations() + setCurrentTime(t)
//   {"kind": "img", "file": "a.svg", "waits": [200, 900], "out": "dir/c"}
//       the SVG inside <img> on an HTML page; screenshots after real waits (ms)
// Each capture is written as OUT_<index>.png at scale x the canvas size, with a
// transparent background. Prints {"written": [...], "errors": [...]} on stdout.
// Nothing is fetched from the network: every request that is not file: or data:
// is aborted.
"use strict";

const fs = require("fs");
const path = require("path");
const { fileUrl, run, twoFrames } = require("./browser");

async function shoot(page, job, out, index, written) {
  const file = `${out}_${index}.png`;
  await page.screenshot({
    path: file,
    omitBackground: true,
    clip: { x: 0, y: 0, width: job.width, height: job.height },
  });
  written.push(file);
}

async function renderLottie(page, job, item, written) {
  const lottiePath = require.resolve("lottie-web/build/player/lottie.min.js");
  const html = path.join(path.dirname(item.out), "lottie-page.html");
  fs.writeFileSync(
    html,
    `<!doctype html><html><head><style>html,body{margin:0;background:transparent}` +
      `#c{width:${job.width}px;height:${job.height}px}</style></head>` +
      `<body><div id="c"></div><script src="${fileUrl(lottiePath)}"></script></body></html>`
  );
  await page.goto(fileUrl(html));
  const data = fs.readFileSync(item.file, "utf8");
  await page.evaluate(
    (text) =>
      new Promise((done, fail) => {
        const anim = lottie.loadAnimation({
          container: document.getElementById("c"),
          renderer: "svg",
          loop: false,
          autoplay: false,
          animationData: JSON.parse(text),
        });
        window.__anim = anim;
        anim.addEventListener("DOMLoaded", () => done());
        anim.addEventListener("data_failed", () => fail(new Error("lottie-web: data_failed")));
      }),
    data
  );
  for (let k = 0; k < item.frames.length; k++) {
    await page.evaluate((f) => window.__anim.goToAndStop(f, true), item.frames[k]);
    await twoFrames(page);
    await shoot(page, job, item.out, k, written);
  }
  await page.evaluate(() => window.__anim.destroy());
}

async function renderSvg(page, job, item, written) {
  await page.goto(fileUrl(item.file));
  for (let k = 0; k < item.times.length; k++) {
    await page.evaluate((t) => {
      const svg = document.documentElement;
      svg.pauseAnimations();
      svg.setCurrentTime(t);
    }, item.times[k]);
    await twoFrames(page);
    await shoot(page, job, item.out, k, written);
  }
}

async function renderImg(page, job, item, written) {
  const html = path.join(path.dirname(item.out), "img-page.html");
  fs.writeFileSync(
    html,
    `<!doctype html><html><head><style>html,body{margin:0;background:transparent}img{display:block}</style></head>` +
      `<body><img id="i" width="${job.width}" height="${job.height}" src="${fileUrl(item.file)}"></body></html>`
  );
  await page.goto(fileUrl(html));
  await page.waitForFunction(() => document.getElementById("i").complete);
  let waited = 0;
  for (let k = 0; k < item.waits.length; k++) {
    await page.waitForTimeout(Math.max(0, item.waits[k] - waited));
    waited = item.waits[k];
    await shoot(page, job, item.out, k, written);
  }
}

const job = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const renderers = { lottie: renderLottie, svg: renderSvg, img: renderImg };
run({ viewport: { width: job.width, height: job.height }, deviceScaleFactor: job.scale || 2 }, [], async (page) => {
  const written = [];
  for (const item of job.items) {
    const render = renderers[item.kind];
    if (!render) throw new Error(`unknown item kind ${item.kind}`);
    await render(page, job, item, written);
  }
  return { written };
});
