/**
 * The environment's sample-count trade in the trade panel: for a scene lit by an environment,
 * the drawn tier at N = 1, 4, 16, 64, 256 and, when the view holds the prefiltered build of the
 * lobe it draws, `prefiltered` — frame time on this device against PSNR against the server's
 * float64 reference of the same small view (the one the tier table measures with) — as a small
 * chart with a log time axis and what the view draws now marked.
 */

import { el, fmt } from "./dom.js";
import { createFloatTarget, readFloatTarget } from "../gl/context.js";
import { timeFrames } from "../gl/timer.js";
import { displayValues, psnr } from "../colour.js";

export const CHART_SAMPLES = [1, 4, 16, 64, 256];
/** The chart's `n` of the prefiltered method's point. */
export const PREFILTERED = "prefiltered";
export const ENV_ERROR_SIDE = 32;   // the reference's quadrature costs pixels × NDF blocks (docs/environment.md, "Environment lighting")
const CHART_FRAMES = 1;             // timed frames per N after a warm-up (N = 256 in software GL takes seconds)
const SVG = "http://www.w3.org/2000/svg";
const W = 280, H = 150, PAD = { left: 38, right: 26, top: 10, bottom: 30 };

/**
 * Time and measure `tier` at each N of CHART_SAMPLES, and prefiltered where the view holds the
 * current lobe's build: [{ n, ms, psnr }]. `refDisplay` is the reference's display values at
 * `errorSize`; frames are timed at `frameSize`.
 */
export function measureEnvTrade(editor, tier, refDisplay, errorSize, frameSize) {
  const base = editor.frameSpec(tier);
  const methods = CHART_SAMPLES.map((n) => [n, { ...base.variant, envSamples: n, envPrefiltered: false }]);
  if (editor.prefilter.isCurrent(base)) methods.push([PREFILTERED, { ...base.variant, envSamples: 0, envPrefiltered: true }]);
  return methods.map(([n, variant]) => measureMethod(editor, { ...base, variant }, n, refDisplay, errorSize, frameSize));
}

/** { n, ms, psnr } of one frame spec: its image at `errorSize` against the reference, its time at `frameSize`. */
function measureMethod(editor, spec, n, refDisplay, errorSize, frameSize) {
  const gl = editor.gl;
  const small = createFloatTarget(gl, ...errorSize);
  let pixels;
  try {
    editor.renderer.draw(small, spec);
    pixels = readFloatTarget(gl, small);
  } finally {
    small.dispose();
  }
  const frame = createFloatTarget(gl, ...frameSize);
  let ms;
  try {
    ms = timeFrames(gl, () => editor.renderer.draw(frame, spec), CHART_FRAMES);
  } finally {
    frame.dispose();
  }
  return { n, ms, psnr: psnr(displayValues(pixels, editor.scene.exposure), refDisplay) };
}

function svg(tag, attributes, text = null) {
  const node = document.createElementNS(SVG, tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, String(value));
  if (text !== null) node.textContent = text;
  return node;
}

/** The chart of `trade` ({ tier, points, current }) as an SVG element: PSNR up, log10 time right. */
export function envTradeChart(trade) {
  const points = trade.points.filter((p) => Number.isFinite(p.psnr) && p.ms > 0);
  const logs = points.map((p) => Math.log10(p.ms));
  const dbs = points.map((p) => p.psnr);
  const [x0, x1] = [Math.floor(Math.min(...logs)), Math.ceil(Math.max(...logs) + 1e-9)];
  const [y0, y1] = [Math.floor(Math.min(...dbs) / 5) * 5, Math.ceil(Math.max(...dbs) / 5) * 5 + (Math.max(...dbs) % 5 === 0 ? 5 : 0)];
  const x = (v) => PAD.left + ((v - x0) / Math.max(1e-9, x1 - x0)) * (W - PAD.left - PAD.right);
  const y = (v) => H - PAD.bottom - ((v - y0) / Math.max(1e-9, y1 - y0)) * (H - PAD.top - PAD.bottom);
  const chart = svg("svg", { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: "img",
    "aria-label": `${trade.tier} tier: PSNR against frame time for N = ${trade.points.map((p) => p.n).join(", ")}` });
  chart.append(svg("rect", { x: PAD.left, y: PAD.top, width: W - PAD.left - PAD.right, height: H - PAD.top - PAD.bottom, class: "frame" }));
  for (let k = x0; k <= x1; k++) {
    chart.append(svg("line", { x1: x(k), x2: x(k), y1: PAD.top, y2: H - PAD.bottom, class: "grid" }),
      svg("text", { x: x(k), y: H - PAD.bottom + 12, "text-anchor": "middle" }, `${fmt(10 ** k, 1)} ms`));
  }
  for (let v = y0; v <= y1; v += 5) {
    chart.append(svg("line", { x1: PAD.left, x2: W - PAD.right, y1: y(v), y2: y(v), class: "grid" }),
      svg("text", { x: PAD.left - 4, y: y(v) + 3, "text-anchor": "end" }, `${v}`));
  }
  chart.append(svg("text", { x: (PAD.left + W - PAD.right) / 2, y: H - 4, "text-anchor": "middle" }, "frame time (log)"),
    svg("text", { x: 10, y: PAD.top + (H - PAD.top - PAD.bottom) / 2, "text-anchor": "middle",
      transform: `rotate(-90 10 ${PAD.top + (H - PAD.top - PAD.bottom) / 2})` }, "PSNR dB"));
  const sampled = points.filter((p) => p.n !== PREFILTERED);
  chart.append(svg("polyline", { points: sampled.map((p) => `${x(Math.log10(p.ms))},${y(p.psnr)}`).join(" "), class: "trend" }));
  for (const p of points) {
    const current = p.n === trade.current;
    const prefiltered = p.n === PREFILTERED;
    const [cx, cy] = [x(Math.log10(p.ms)), y(p.psnr)];
    const name = prefiltered ? "prefiltered" : `N=${p.n}`;
    const group = svg("g", { class: `${prefiltered ? "point prefiltered" : "point"}${current ? " current" : ""}`, "data-n": p.n });
    const r = current ? 5 : 3;
    group.append(prefiltered ? svg("rect", { x: cx - r, y: cy - r, width: 2 * r, height: 2 * r }) : svg("circle", { cx, cy, r }),
      svg("text", { x: cx + 6, y: cy - 5 }, current ? `${name} (now)` : name),
      svg("title", {}, `${prefiltered ? "prefiltered" : `N = ${p.n}`}: ${fmt(p.ms, 3)} ms, ${fmt(p.psnr, 3)} dB`));
    chart.append(group);
  }
  return chart;
}

/** The chart's caption: what was measured and where. */
export function envTradeCaption(trade, errorSize, frameSize) {
  return el("figcaption", {}, `Environment samples N, ${trade.tier} tier: PSNR against the reference at ${errorSize.join("×")}, ` +
    `frame time at ${frameSize.join("×")} (one frame after a warm-up); the square is the prefiltered method, when the view holds `
    + `its build. Ringed: what the view draws now (${trade.current === PREFILTERED ? "prefiltered" : `N = ${trade.current}`}).`);
}
