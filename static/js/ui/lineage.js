/**
 * The share page's lineage line: the material this one was remixed from (a link to its page)
 * and how many remixes of it are shared, from the boot data the server put in `/m/{id}`.
 */

import { byId, el } from "./dom.js";

/** Fill #lineage from the boot block's `lineage` ({ parent: {id, name} | null, remixes }); hidden without it. */
export function showLineage() {
  const target = byId("lineage");
  let lineage = null;
  try {
    lineage = JSON.parse(document.getElementById("ndfshade-boot")?.textContent ?? "null")?.lineage ?? null;
  } catch {
    lineage = null;
  }
  if (!lineage) return;
  const parts = [];
  if (lineage.parent) {
    parts.push(document.createTextNode("remix of "),
      el("a", { id: "lineage-parent", href: `/m/${lineage.parent.id}`, title: "Open the material this one was remixed from" }, lineage.parent.name));
  }
  const count = Number(lineage.remixes) || 0;
  if (parts.length) parts.push(document.createTextNode(" · "));
  parts.push(el("span", { id: "lineage-remixes", title: "Shared materials remixed from this one" }, `${count} remix${count === 1 ? "" : "es"}`));
  target.replaceChildren(...parts);
  target.hidden = false;
}
