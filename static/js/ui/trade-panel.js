/**
 * The trade panel: for the current scene, each tier's frame time on this device beside its
 * error against the server's float64 reference of the same view, so the user sees what
 * speed costs in accuracy for *their* mesh and material; which tier `auto` chose for the scene
 * (app/auto-tier.js) with its predicted and, once measured, actual error and what the next-better
 * tier costs; which terms the view's shader leaves out because they are exact no-ops here; and,
 * under an environment, the sample count's trade and the prefiltered method's (ui/env-trade.js).
 */

import { byId, el, fmt } from "./dom.js";
import { createFloatTarget } from "../gl/context.js";
import { timeFrames, timeFramesGpu } from "../gl/timer.js";
import { TIERS } from "../gl/variant.js";
import { displayValues, meanAbsRgb, psnr } from "../colour.js";
import { renderOnServer } from "../api.js";
import { choiceError } from "../app/auto-tier.js";
import { ENV_ERROR_SIDE, PREFILTERED, envTradeCaption, envTradeChart, measureEnvTrade } from "./env-trade.js";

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
  const drawn = editor.selection().variant;
  const sampled = drawn.envSamples > 0 || drawn.envPrefiltered;  // the environment's specular term is lit
  // the view auto decides on; under a sampled environment a smaller one (its reference costs pixels × NDF blocks)
  const [ew, eh] = sampled ? shrink(editor.autoTier.size(), ENV_ERROR_SIDE) : editor.autoTier.size();
  const reference = await renderOnServer({
    scene: editor.sceneJson(ew, eh), material: await editor.materialJson(), tier: "reference",
    clamp_s: editor.render.clampS, vertex_ndf_coords: false,
  });
  const refDisplay = displayValues(reference.pixels, editor.scene.exposure);
  const rows = TIERS.map((tier) => {
    const pixels = editor.renderFloat(ew, eh, tier);
    return { tier, ms: times[tier], psnr: psnr(displayValues(pixels, editor.scene.exposure), refDisplay), meanAbs: meanAbsRgb(pixels, reference.pixels) };
  });
  const env = sampled ? { tier: editor.tier(), current: drawn.envPrefiltered ? PREFILTERED : drawn.envSamples,
    points: measureEnvTrade(editor, editor.tier(), refDisplay, [ew, eh], [width, height]) } : null;
  // auto's decision for this very view (ndfshade_core/render/auto.py), the one the editor draws with
  const key = editor.autoTier.key();
  const auto = await editor.autoTier.current();
  return { rows, auto, key, env, frameSize: [width, height], errorSize: [ew, eh], referenceMs: reference.renderMs, timing };
}

/** `size` scaled so its longest side is at most `side`. */
function shrink([width, height], side) {
  const k = Math.min(1, side / Math.max(width, height));
  return [Math.max(8, Math.round(width * k)), Math.max(8, Math.round(height * k))];
}

export class TradePanel {
  constructor(editor) {
    this.editor = editor;
    this.button = byId("measure");
    this.button.addEventListener("click", () => this.measure());
    this.explained = null;
    this.measured = null;
    editor.onFrame(() => this.explain());
    window.addEventListener("ndfshade-auto-decided", () => this.showAuto());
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

  show(result) {
    this.measured = result;
    this.showAuto();
  }

  /** The table and the auto line: auto's current choice marked; times and measured errors while they are of this scene. */
  showAuto() {
    const auto = this.editor.autoTier.choice;
    const fresh = this.measured && this.measured.key === this.editor.autoTier.decidedKey;
    const rows = fresh ? this.measured.rows : [];
    byId("trade-table").tBodies[0].replaceChildren(...rows.map((row) => {
      const tr = el("tr");
      const chosen = auto && auto.tier === row.tier;
      if (chosen) tr.className = "auto-choice";
      tr.append(el("td", {}, chosen ? `${row.tier} ← auto` : row.tier), el("td", {}, `${fmt(row.ms, 3)} ms`),
        el("td", {}, Number.isFinite(row.psnr) ? `${fmt(row.psnr, 3)} dB` : "exact"), el("td", {}, fmt(row.meanAbs, 3)));
      return tr;
    }));
    byId("auto-explain").textContent = !auto ? "" : fresh ? autoSummary(auto, rows) : autoPrediction(auto);
    const figure = byId("env-trade");
    const env = fresh ? this.measured.env : null;
    figure.hidden = !env;
    figure.replaceChildren(...(env ? [envTradeChart(env), envTradeCaption(env, this.measured.errorSize, this.measured.frameSize)] : []));
  }
}

/** auto's choice before it is measured here: the predicted (or confirmed) error of it and of the next-better tier. */
export function autoPrediction(auto) {
  const next = TIERS[TIERS.indexOf(auto.tier) + 1];
  return [`auto (${auto.budget_db} dB budget): ${auto.tier}`, choiceError(auto, auto.tier),
    next ? `next-better ${next}: ${choiceError(auto, next)} (measure for its cost here)` : "the most accurate GL tier"].join(" · ") +
    `. ${auto.reason}`;
}

/**
 * One line on auto's choice: budget, predicted and measured error, what the next-better tier
 * costs here, and in words when the error measured here misses the budget, by how much.
 */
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
  return `${parts.join(" · ")}. ${budgetVerdict(auto, row, next)}${auto.reason}`;
}

/** "" when `row` (auto's tier, measured here) meets the budget; else how far short it falls and how the next-better tier fares. */
export function budgetVerdict(auto, row, next) {
  if (!(Number.isFinite(row.psnr) && row.psnr < auto.budget_db)) return "";
  const measuredDb = (r) => (Number.isFinite(r.psnr) ? `${fmt(r.psnr, 3)} dB` : "exact");
  const fallback = !next ? "no GL tier is more accurate"
    : `${next.tier} measures ${measuredDb(next)} here, ${!Number.isFinite(next.psnr) || next.psnr >= auto.budget_db ? "within" : "also short of"} the budget`;
  return `Budget missed as measured here: ${auto.tier} is ${fmt(auto.budget_db - row.psnr, 3)} dB short of ${auto.budget_db} dB; ${fallback}. `;
}
