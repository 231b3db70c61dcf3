#!/usr/bin/env node
// Play toonvec's MP4 previews and web pages in headless Chromium and report what happened.
//
//   node media.js JOB.json
//
// JOB.json: {"items": [ITEM, ...]}
//   {"kind": "video", "file": "a.mp4"}
//       a <video> on a page: canPlayType, readyState once loaded, currentTime after playing,
//       the decoded audio and video byte counts (Chromium's webkit*DecodedByteCount)
//   {"kind": "page", "file": "a.html", "seeks": [0.5, 1.2], "out": "dir/a"}
//       a page written by toonvec: the audio element, the drawing's time while playing, after
//       a pause, after each seek (a screenshot OUT_<k>.png each) and at the end
// Each state reports the SVG's getCurrentTime() (svgTime), the page's player time
// (window.toonvec.time(), playerTime) and the audio's. Prints {"results": [...], "errors": [...]}.
// Nothing is fetched from the network: every request that is not file: or data: is aborted.
"use strict";

const fs = require("fs");
const path = require("path");
const { fileUrl, run, twoFrames } = require("./browser");

async function playVideo(page, item) {
  const html = path.join(path.dirname(path.resolve(item.file)), "video-page.html");
  fs.writeFileSync(html, "<!doctype html><video id='v' preload='auto' muted></video>");
  await page.goto(fileUrl(html));
  return page.evaluate(async (src) => {
    const v = document.getElementById("v");
    const can = v.canPlayType('video/mp4; codecs="avc1.640028, mp4a.40.2"');
    const failed = new Promise((_, fail) => v.addEventListener("error", () => fail(new Error(`media error ${v.error.code}: ${v.error.message}`))));
    const ready = new Promise((done) => v.addEventListener("canplaythrough", done, { once: true }));
    v.src = src;
    try {
      await Promise.race([ready, failed, new Promise((_, f) => setTimeout(() => f(new Error("not ready in 20 s")), 20000))]);
      const readyState = v.readyState;
      await Promise.race([v.play(), failed]);
      await new Promise((done) => setTimeout(done, 800));
      v.pause();
      return { can, readyState, currentTime: v.currentTime, duration: v.duration, width: v.videoWidth,
               height: v.videoHeight, audioBytes: v.webkitAudioDecodedByteCount, videoBytes: v.webkitVideoDecodedByteCount };
    } catch (e) {
      return { can, error: String(e), readyState: v.readyState };
    }
  }, fileUrl(item.file));
}

async function playPage(page, item) {
  await page.goto(fileUrl(item.file));
  const state = (name) => page.evaluate((name) => {
    const a = document.getElementById("toonvec-audio");
    const svg = document.querySelector("#toonvec-player svg");
    return { name, svgTime: svg && svg.getCurrentTime ? svg.getCurrentTime() : null,
             playerTime: window.toonvec ? window.toonvec.time() : null, audio: a ? a.currentTime : null,
             paused: a ? a.paused : null, svgPaused: svg && svg.animationsPaused ? svg.animationsPaused() : null };
  }, name);
  const out = { kind: "page", hasSvg: await page.evaluate(() => !!document.querySelector("#toonvec-player svg")) };
  const info = await page.evaluate(async () => {
    const a = document.getElementById("toonvec-audio");
    if (!a) return { hasAudio: false };
    if (a.readyState < 4) {
      await Promise.race([new Promise((done) => a.addEventListener("canplaythrough", done, { once: true })),
                          new Promise((done) => setTimeout(done, 20000))]);
    }
    return { hasAudio: true, src: a.getAttribute("src").slice(0, 40), duration: a.duration, readyState: a.readyState };
  });
  Object.assign(out, info);
  out.states = [await state("loaded")];
  if (!info.hasAudio) {
    await page.waitForTimeout(500);
    out.states.push(await state("later"));
    return out;
  }
  await page.evaluate(() => document.getElementById("toonvec-audio").play());
  await page.waitForTimeout(700);
  out.states.push(await state("playing"));
  await page.evaluate(() => document.getElementById("toonvec-audio").pause());
  await twoFrames(page);
  out.states.push(await state("paused"));
  await page.waitForTimeout(400);
  out.states.push(await state("still paused"));
  for (let k = 0; k < (item.seeks || []).length; k++) {
    await page.evaluate((t) => new Promise((done) => {
      const a = document.getElementById("toonvec-audio");
      a.addEventListener("seeked", done, { once: true });
      a.currentTime = t;
    }), item.seeks[k]);
    await twoFrames(page);
    out.states.push(await state(`seek ${item.seeks[k]}`));
    await page.screenshot({ path: `${item.out}_${k}.png` });
  }
  await page.evaluate(() => new Promise((done, fail) => {
    const a = document.getElementById("toonvec-audio");
    a.addEventListener("ended", done, { once: true });
    setTimeout(() => fail(new Error("the audio did not end")), 10000);
    a.currentTime = Math.max(0, a.duration - 0.3);
    a.play();
  }));
  await twoFrames(page);
  out.states.push(await state("ended"));
  return out;
}

const job = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
run({ viewport: { width: 800, height: 700 } }, ["--autoplay-policy=no-user-gesture-required"], async (page) => {
  const results = [];
  for (const item of job.items) {
    results.push(item.kind === "video" ? await playVideo(page, item) : await playPage(page, item));
  }
  return { results };
});
