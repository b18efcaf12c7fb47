/**
 * The editor's `auto` tier: which GL tier meets the error budget for the scene on screen,
 * decided by the server (`POST /api/auto`, ndfshade_core/render/auto.py: float64 prediction, a
 * small reference render where the prediction is close) and decided again when the scene
 * changes — mesh, lights, material or NDF, camera, exposure — once the changes pause
 * (DEBOUNCE_MS), never per frame. Until the first answer the view draws `pixel`.
 */

import { decideTier } from "../api.js";

export const AUTO_BUDGET_DB = 40;
export const DECISION_SIDE = 160;   // longest side of the view the server judges (the trade panel's error image)
const DEBOUNCE_MS = 400;
const FALLBACK_TIER = "pixel";
const FLOAT32_DB = 130;             // ndfshade_core/render/auto.py FLOAT32_DB: no GL tier is predicted above it      // the most accurate GL tier, drawn until auto has an answer

export class AutoTier {
  constructor(editor) {
    this.editor = editor;
    this.choice = null;        // the server's AutoChoice JSON for `decidedKey`
    this.decidedKey = null;
    this.error = null;
    this.requests = 0;         // decisions asked for (tests: re-decided on a scene change, not per frame)
    this.timer = null;
    this.scheduledKey = null;
    this.inFlight = null;      // { key, promise }
    this.pauseMs = DEBOUNCE_MS;  // how long changes must pause before a decision
    editor.onFrame(() => this.watch());
  }

  /** The tier the view draws in while the render tier is `auto`. */
  tier() { return this.choice?.tier ?? FALLBACK_TIER; }

  /** The environment sample count auto chose for the scene (null: no sampled environment, or no answer yet). */
  envSamples() { return this.choice?.env_samples ?? null; }

  /** The size of the decision's view: the canvas's shape, longest side DECISION_SIDE. */
  size() {
    const [width, height] = this.editor.canvasSize();
    const k = DECISION_SIDE / Math.max(width, height);
    return [Math.max(8, Math.round(width * k)), Math.max(8, Math.round(height * k))];
  }

  /** Everything the decision depends on, as one string (cheap: no image encoding). */
  key() {
    const e = this.editor;
    return JSON.stringify([e.sceneJson(...this.size()), e.params, e.ndfVersion, e.ndf.width, e.ndf.height,
      Boolean(e.diffuse), e.render.clampS]);
  }

  /**
   * After each frame: a scene that differs from the decided one is decided again once changes pause.
   * Not while a mesh loads: a new mesh is framed anew when it arrives, which changes the view decided on.
   */
  watch() {
    if (this.editor.render.tier !== "auto" || !this.editor.renderer.mesh || this.editor.meshLoad) return;
    const key = this.key();
    if (key === this.decidedKey || key === this.inFlight?.key) return;
    if (key !== this.scheduledKey) {
      clearTimeout(this.timer);
      this.scheduledKey = key;
      this.timer = setTimeout(() => this.decide(), this.pauseMs);
    }
  }

  /** True while a change waits for its decision (scheduled or asked). */
  get pending() { return this.scheduledKey !== null || this.inFlight !== null; }

  /** Decide now for the current state (skipping the pause); resolves to the choice (null on failure). */
  async decide() {
    clearTimeout(this.timer);
    this.scheduledKey = null;
    const key = this.key();
    if (key === this.decidedKey) return this.choice;
    if (this.inFlight?.key === key) return this.inFlight.promise;
    const e = this.editor;
    e.updateNdf();
    if (e.ndfError) {  // an empty NDF: nothing to decide, and the server would refuse the material
      Object.assign(this, { choice: null, decidedKey: key, error: e.ndfError });
      window.dispatchEvent(new CustomEvent("ndfshade-auto-decided", { detail: { choice: null, error: this.error } }));
      e.invalidate();
      return null;
    }
    this.requests += 1;
    const promise = (async () => {
      try {
        const choice = await decideTier({ scene: e.sceneJson(...this.size()), material: await e.materialJson(),
          budget_db: AUTO_BUDGET_DB, clamp_s: e.render.clampS });
        if (this.inFlight?.key === key) Object.assign(this, { choice, decidedKey: key, error: null });
        return choice;
      } catch (error) {
        if (this.inFlight?.key === key) Object.assign(this, { choice: null, decidedKey: key, error: error.message });
        return null;
      } finally {
        if (this.inFlight?.key === key) this.inFlight = null;
        window.dispatchEvent(new CustomEvent("ndfshade-auto-decided", { detail: { choice: this.choice, error: this.error } }));
        e.invalidate();
      }
    })();
    this.inFlight = { key, promise };
    return promise;
  }

  /** The decision for the state as it is now: the current one, or a fresh one. */
  async current() {
    return this.key() === this.decidedKey ? this.choice : this.decide();
  }

  /**
   * One line for the tier control: what auto chose, its error against the budget, and under
   * a sampled environment the N the view really draws with (`drawnSamples`, the variant's:
   * the samples menu's value unless that is `auto`), with that N's predicted error; drawn
   * prefiltered (`drawnPrefiltered`), that method's predicted error and whether it meets the budget.
   */
  describe(drawnSamples = 0, drawnPrefiltered = false) {
    if (this.error) return `auto could not decide (${this.error}); drawing ${FALLBACK_TIER}`;
    if (!this.choice) return `auto: deciding… (drawing ${FALLBACK_TIER})`;
    const c = this.choice;
    const again = this.pending ? " · re-deciding…" : "";
    if (drawnPrefiltered && (c.env_method === "prefiltered" || c.env_db?.[`${c.tier}@prefiltered`] != null)) {
      const db = c.env_db?.[`${c.tier}@prefiltered`];
      const error = db == null ? "error not predicted" : `predicted ${db.toFixed(1)} dB`;
      if (c.env_method === "prefiltered") return `auto → ${c.tier}, prefiltered: ${error}, budget ${c.budget_db} dB${again}`;
      return `auto → ${c.tier}, drawn prefiltered (the method menu): ${error}, under the budget ${c.budget_db} dB; `
        + `auto would sample N = ${c.env_samples}${again}`;
    }
    if (c.env_samples != null && drawnSamples > 0) {
      const error = (n) => {
        const db = c.env_db?.[`${c.tier}@${n}`];
        return db == null ? "error not predicted" : `predicted ${db.toFixed(1)} dB`;
      };
      if (drawnSamples === c.env_samples) return `auto → ${c.tier}, N = ${drawnSamples}: ${error(drawnSamples)}, budget ${c.budget_db} dB${again}`;
      return `auto → ${c.tier}, drawn with N = ${drawnSamples} (the samples menu): ${error(drawnSamples)}; `
        + `auto's N = ${c.env_samples}: ${error(c.env_samples)}, budget ${c.budget_db} dB${again}`;
    }
    return `auto → ${c.tier}: ${choiceError(c, c.tier)}, budget ${c.budget_db} dB${again}`;
  }
}

/** "measured 62.1 dB" / "predicted 75.3 dB" / "exact" for one tier of an AutoChoice JSON (null dB: exact). */
export function choiceError(choice, tier) {
  const measured = tier in choice.measured_db;
  const db = measured ? choice.measured_db[tier] : choice.predicted_db[tier];
  if (db === undefined) return "not predicted";
  if (!measured && db >= FLOAT32_DB) return `predicted ≥ ${FLOAT32_DB} dB (float32)`;
  return `${measured ? "measured" : "predicted"} ${db === null ? "exact" : `${db.toFixed(1)} dB`}`;
}
