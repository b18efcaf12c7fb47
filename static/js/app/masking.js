/**
 * The editor's `"shadowing": "ndf"`: the painted NDF's G1 table (θ = 0…90°; for an anisotropic NDF
 * 91 rows by azimuth), which the server computes (`POST /api/masking`, ndfshade_core/ndf/masking.py
 * `g1_table`, `g1_table_by_azimuth`) and the GL tiers read as the `u_g1` uniform array or the
 * `u_g1_table` texture (static/shaders/model.glsl `ndfMasking`, `ndfMaskingByAzimuth`); asked for
 * again once the NDF stops changing. While a table is missing or stale the view draws the
 * V-groove G and says so. `flipped` is the A/B view: the other masking, in the view only.
 */

import { maskingTable } from "../api.js";
import { maskingTableOf } from "../gl/masking-table.js";

const DELAY_MS = 400;

export class NdfMasking {
  constructor(editor) {
    this.editor = editor;
    this.table = null;       // { key, g1 } of the last answer: g1 by θ, or rows by azimuth (anisotropic NDF)
    this.askedKey = null;
    this.timer = null;
    this.error = null;       // why the table of `failedKey` could not be had
    this.failedKey = null;
    this.flipped = false;
  }

  /** What the table depends on: the bitmap and its normalization. */
  key() { return `${this.editor.ndfVersion}|${this.editor.ndf.width}x${this.editor.ndf.height}|${this.editor.params.normalize}`; }

  /** The masking the view shows: "ndf" or "vgroove" (the material's, or the other one while flipped). */
  shown() {
    const own = this.editor.params.shadowing === "ndf" ? "ndf" : "vgroove";
    return this.flipped ? (own === "ndf" ? "vgroove" : "ndf") : own;
  }

  /** The G1 table for the current NDF (by θ, or rows by azimuth) when the view shows NDF masking and it is ready, else null. */
  current() {
    if (!this.editor.params.shadowing || this.shown() !== "ndf") return null;
    const key = this.key();
    if (this.table?.key === key) return this.table.g1;
    if (this.askedKey !== key) this.ask(key);
    return null;
  }

  /** The material's own G1 table when it asks for NDF masking and the table is current (whatever the A/B view shows), else null. */
  materialTable() {
    if (this.editor.params.shadowing !== "ndf") return null;
    const key = this.key();
    if (this.table?.key === key) return this.table.g1;
    if (this.askedKey !== key) this.ask(key);
    return null;
  }

  /** True while the view wants NDF masking and draws the V-groove G for lack of a current table. */
  get pending() {
    const key = this.key();
    return Boolean(this.editor.params.shadowing) && this.shown() === "ndf" && this.table?.key !== key && this.failedKey !== key;
  }

  ask(key) {
    this.askedKey = key;
    clearTimeout(this.timer);
    this.timer = setTimeout(async () => {
      try {
        const answer = await maskingTable(await this.editor.materialJson());
        if (this.askedKey === key) Object.assign(this, { table: { key, g1: maskingTableOf(answer) }, error: null, failedKey: null });
      } catch (error) {
        if (this.askedKey === key) Object.assign(this, { error: error.message, failedKey: key });
      }
      window.dispatchEvent(new CustomEvent("ndfshade-masking", { detail: { key, error: this.error } }));
      this.editor.invalidate();
    }, DELAY_MS);
  }

  /** One line for the material panel: which G the view shows. */
  describe() {
    if (!this.editor.params.shadowing) return "G = 1";
    const shown = this.shown() === "ndf" ? "masking from the NDF" : "V-groove";
    if (this.failedKey === this.key() && this.shown() === "ndf") return `NDF masking unavailable (${this.error}); showing V-groove`;
    return `${this.flipped ? "A/B: showing " : "showing "}${shown}${this.pending ? " (table on its way; V-groove until then)" : ""}`;
  }
}
