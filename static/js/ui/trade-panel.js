/**
 * The trade panel: for the current scene, each tier's frame time on this device beside its
 * error against the server's float64 reference of the same view, so the user sees what
 * speed costs in accuracy for *their* mesh and material, and which terms the view's shader
 * leaves out because they are exact no-ops for this scene.
 */

import { byId, el, fmt } from "./dom.js";
import { createFloatTarget } from "../gl/context.js";
import { timeFrames, timeFramesGpu } from "../gl/timer.js";
import { TIERS } from "../gl/variant.js";
import { displayValues, meanAbsRgb, psnr } from "../colour.js";
import { renderOnServer } from "../api.js";

const ERROR_SIDE = 160;
export const AUTO_BUDGET_DB = 40;

/** Measure every tier: { tier, ms, psnr, meanAbs } rows plus the sizes used. */
export async function measureTiers(editor) {
  const gl = editor.gl;
  const [width, height] = editor.canvasSize();
  const target = createFloatTarget(gl, width, height);
  const times = {};
  const ext = editor.timer.ext;
  let timing = ext ? "GPU timer query" : "wall, one-pixel read-back";
  try {
    for (const tier of TIERS) {
      const spec = editor.frameSpec(tier);
      const draw = () => editor.renderer.draw(target, spec);
      const gpu = ext ? await timeFramesGpu(gl, ext, draw, 5) : null;
      if (ext && gpu === null) timing = "wall, one-pixel read-back (GPU timer was disjoint)";
      times[tier] = gpu ?? timeFrames(gl, draw, 5);
    }
  } finally {
    target.dispose();
  }
  const k = ERROR_SIDE / Math.max(width, height);
  const ew = Math.max(8, Math.round(width * k));
  const eh = Math.max(8, Math.round(height * k));
  const reference = await renderOnServer({
    scene: editor.sceneJson(ew, eh), material: await editor.materialJson(), tier: "reference",
    clamp_s: editor.render.clampS, vertex_ndf_coords: false,
  });
  const refDisplay = displayValues(reference.pixels, editor.scene.exposure);
  const rows = TIERS.map((tier) => {
    const pixels = editor.renderFloat(ew, eh, tier);
    return { tier, ms: times[tier], psnr: psnr(displayValues(pixels, editor.scene.exposure), refDisplay), meanAbs: meanAbsRgb(pixels, reference.pixels) };
  });
  // The server's auto tier (ndfshade_core/auto.py) for the same view: its choice and prediction.
  const auto = (await renderOnServer({
    scene: editor.sceneJson(ew, eh), material: await editor.materialJson(), tier: "auto", budget_db: AUTO_BUDGET_DB,
    clamp_s: editor.render.clampS, vertex_ndf_coords: false, env_samples: editor.render.envSamples,
  })).auto;
  return { rows, auto, frameSize: [width, height], errorSize: [ew, eh], referenceMs: reference.renderMs, timing };
}

export class TradePanel {
  constructor(editor) {
    this.editor = editor;
    this.button = byId("measure");
    this.button.addEventListener("click", () => this.measure());
    this.explained = null;
    editor.onFrame(() => this.explain());
  }

  /** List why the current view's variant left terms out (gl/variant.js `eliminate`), when that changes. */
  explain() {
    const reasons = this.editor.selection().reasons;
    const text = reasons.join("\n");
    if (text === this.explained) return;
    this.explained = text;
    byId("variant-explain").replaceChildren(...(reasons.length ? reasons : ["none: every term contributes"]).map((r) => el("li", {}, r)));
  }

  async measure() {
    this.button.disabled = true;
    this.editor.status("measuring tiers…");
    try {
      const result = await measureTiers(this.editor);
      this.show(result);
      this.editor.status(`measured at ${result.frameSize.join("×")} (${result.timing}); errors at ${result.errorSize.join("×")} vs reference (${fmt(result.referenceMs, 3)} ms on the server)`);
      return result;
    } catch (error) {
      this.editor.showError(`Measuring failed: ${error.message}`);
      this.editor.status("");
      return null;
    } finally {
      this.button.disabled = false;
    }
  }

  show({ rows, auto }) {
    byId("trade-table").tBodies[0].replaceChildren(...rows.map((row) => {
      const tr = el("tr");
      const chosen = auto && auto.tier === row.tier;
      if (chosen) tr.className = "auto-choice";
      tr.append(el("td", {}, chosen ? `${row.tier} ← auto` : row.tier), el("td", {}, `${fmt(row.ms, 3)} ms`),
        el("td", {}, Number.isFinite(row.psnr) ? `${fmt(row.psnr, 3)} dB` : "exact"), el("td", {}, fmt(row.meanAbs, 3)));
      return tr;
    }));
    byId("auto-explain").textContent = auto ? autoSummary(auto, rows) : "";
  }
}

/** One line on auto's choice: budget, predicted and measured error, what the next-better tier costs here. */
export function autoSummary(auto, rows) {
  const row = rows.find((r) => r.tier === auto.tier);
  const predicted = auto.predicted_db[auto.tier];
  const confirmed = auto.measured_db[auto.tier];
  const next = rows[rows.indexOf(row) + 1];
  const parts = [`auto (${auto.budget_db} dB budget): ${auto.tier}`,
    predicted == null ? "no prediction" : `predicted ${fmt(predicted, 3)} dB`,
    ...(confirmed == null ? [] : [`confirmed ${fmt(confirmed, 3)} dB at 64 px`]),
    `measured here ${Number.isFinite(row.psnr) ? `${fmt(row.psnr, 3)} dB` : "exact"}`,
    next ? `next-better ${next.tier}: ${fmt(next.ms, 3)} ms (${fmt(next.ms / row.ms, 3)}×)` : "the most accurate GL tier"];
  return `${parts.join(" · ")}. ${auto.reason}`;
}
