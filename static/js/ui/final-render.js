// @ts-check
/**
 * The final render: the current material, scene and view path traced on the server
 * (POST /api/jobs/pathtraced) at the view's shape and the chosen longest side, shown beside the
 * live view with the job's progress (bar, phrase, time left) and a cancel button while it runs,
 * then as an image to compare with the view and download (PNG as shown, float EXR and .npy).
 */

import { byId } from "./dom.js";
import { cancelJob, fetchJob, startPathtraced } from "../api.js";

export const FINAL_SIDE = 256;
export const MAX_DEPTH = 8;
const POLL_MS = 250;
const ENDED = ["done", "failed", "cancelled"];

/**
 * @typedef {{ id: string, state: string, progress: number, phrase: string, eta_s: number | null,
 *   result?: { png: string, exr: string, npy: string }, error?: { message: string, field: string | null },
 *   width?: number, height?: number, render_ms?: number, spp?: number }} JobStatus
 */

/** `[width, height]` of the view's shape with the longest side `side` (each at least 8). */
export function finalSize([width, height], side = FINAL_SIDE) {
  const k = side / Math.max(width, height, 1);
  return [Math.max(8, Math.round(width * k)), Math.max(8, Math.round(height * k))];
}

/** "12 s left", "3 min left", or "" when no estimate yet. */
export function etaText(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "";
  return seconds < 90 ? `${Math.max(1, Math.round(seconds))} s left` : `${Math.round(seconds / 60)} min left`;
}

export class FinalRender {
  /** @param {any} editor the Editor: `materialJson()`, `sceneJson(w, h)`, `canvasSize()`, `render.toneMap` */
  constructor(editor) {
    this.editor = editor;
    this.slot = byId("final-render");
    this.bar = /** @type {HTMLProgressElement} */ (byId("final-render-progress"));
    this.phrase = byId("final-render-phrase");
    this.image = /** @type {HTMLImageElement} */ (byId("final-render-image"));
    this.cancelButton = /** @type {HTMLButtonElement} */ (byId("final-render-cancel"));
    this.startButton = /** @type {HTMLButtonElement} */ (byId("final-render-start"));
    this.spp = /** @type {HTMLSelectElement} */ (byId("final-render-spp"));
    this.side = /** @type {HTMLSelectElement} */ (byId("final-render-size"));
    this.downloads = byId("final-render-downloads");
    /** @type {string | null} */
    this.jobId = null;
    this.startButton.addEventListener("click", () => this.start());
    this.cancelButton.addEventListener("click", () => this.cancel());
    byId("final-render-close").addEventListener("click", () => this.close());
  }

  /** Start (or join) the job for what the view shows now, and follow it to its end. */
  async start() {
    const [width, height] = finalSize(this.editor.canvasSize(), Number(this.side.value));
    const body = {
      material: await this.editor.materialJson(),
      scene: this.editor.sceneJson(width, height),
      size: [width, height],
      spp: Number(this.spp.value),
      max_depth: MAX_DEPTH,
      tone_map: this.editor.render.toneMap,
    };
    this.slot.hidden = false;
    this.downloads.hidden = true;
    this.phrase.textContent = "starting…";
    this.bar.value = 0;
    /** @type {JobStatus} */
    let status;
    try {
      status = await startPathtraced(body);
    } catch (error) {
      this.phrase.textContent = `not started: ${error.message}`;
      return;
    }
    this.jobId = status.id;
    await this.follow(status);
  }

  /** Show `status` and poll until the job has ended (or another job replaced it here). */
  async follow(status) {
    const id = status.id;
    this.show(status);
    while (!ENDED.includes(status.state) && this.jobId === id) {
      await new Promise((resolve) => setTimeout(resolve, POLL_MS));
      try {
        status = await fetchJob(id);
      } catch (error) {
        this.phrase.textContent = `lost track of the render: ${error.message}`;
        this.startButton.disabled = false;
        return;
      }
      if (this.jobId === id) this.show(status);
    }
  }

  /** @param {JobStatus} status */
  show(status) {
    const running = !ENDED.includes(status.state);
    this.slot.dataset.state = status.state;
    this.startButton.disabled = running;
    this.cancelButton.hidden = !running;
    this.bar.hidden = !running;
    this.bar.value = status.progress;
    if (status.state === "done" && status.result) {
      const seconds = status.render_ms === undefined ? "" : ` in ${(status.render_ms / 1000).toFixed(1)} s`;
      this.phrase.textContent = `${status.width}×${status.height}, ${status.spp} samples per pixel, path traced${seconds}`;
      this.image.src = status.result.png;
      this.image.hidden = false;
      this.setDownloads(status.result);
    } else if (status.state === "failed") {
      const field = status.error?.field ? `${status.error.field}: ` : "";
      this.phrase.textContent = `failed: ${field}${status.error?.message ?? "unknown error"}`;
    } else if (status.state === "cancelled") {
      this.phrase.textContent = "cancelled";
    } else {
      const eta = etaText(status.eta_s);
      this.phrase.textContent = [status.phrase, eta].filter(Boolean).join(" · ");
    }
  }

  /** @param {{ png: string, exr: string, npy: string }} result */
  setDownloads(result) {
    const name = (this.editor.params?.name || "material").replace(/[^\w.-]+/g, "_");
    for (const [kind, url] of Object.entries(result)) {
      const link = /** @type {HTMLAnchorElement} */ (byId(`final-render-${kind}`));
      link.href = url;
      link.download = `${name}-pathtraced.${kind}`;
    }
    this.downloads.hidden = false;
  }

  /** Cancel the running job; the panel shows it once the server says it stopped. */
  async cancel() {
    if (!this.jobId) return;
    this.cancelButton.disabled = true;
    try {
      this.show(await cancelJob(this.jobId));
    } catch (error) {
      this.phrase.textContent = `cancel failed: ${error.message}`;
    } finally {
      this.cancelButton.disabled = false;
    }
  }

  /** Hide the panel (a running job goes on; starting again joins it). */
  close() {
    this.slot.hidden = true;
  }
}
