/**
 * The gallery page (`/gallery`): shared materials newest first as cards — thumbnail, name,
 * lineage (the parent's link, the remix count) — a page at a time from `GET /api/materials`, the next page behind "more" (the
 * server's opaque cursor). All text goes in through textContent.
 */

import { listMaterials } from "./api.js";
import { byId, el } from "./ui/dom.js";

const PAGE_SIZE = 24;

/** The card's second line: "remix of <parent> · 3 remixes · date" (the parent as a link of its own). */
function metaLine(material) {
  const line = el("p", { className: "meta" });
  if (material.parent) {
    line.append("remix of ", el("a", { href: `/m/${material.parent.id}`, title: "Open the material this one was remixed from" }, material.parent.name), " · ");
  }
  if (material.remixes) line.append(`${material.remixes} remix${material.remixes === 1 ? "" : "es"} · `);
  line.append(new Date(material.created * 1000).toLocaleDateString());
  return line;
}

function card(material) {
  const link = el("a", { href: material.url, title: `Open ${material.name} in the editor` });
  link.append(el("img", { src: material.thumbnail_url, alt: `${material.name} on a sphere`, loading: "lazy", width: 256, height: 256 }),
    el("span", { className: "name" }, material.name));
  const item = el("li", { className: "card" });
  item.dataset.id = material.id;
  item.append(link, metaLine(material));
  return item;
}

async function boot() {
  const list = byId("gallery");
  const more = byId("more");
  const status = byId("gallery-status");
  let cursor = null;
  const load = async () => {
    more.disabled = true;
    try {
      const page = await listMaterials(cursor, PAGE_SIZE);
      list.append(...page.materials.map(card));
      cursor = page.next_cursor;
      more.hidden = !cursor;
      status.textContent = list.children.length ? "" : "Nothing has been shared yet: paint a material and press Share.";
    } catch (error) {
      status.textContent = `The gallery could not be loaded: ${error.message}`;
    } finally {
      more.disabled = false;
      document.documentElement.dataset.loaded = String(list.children.length);
      window.dispatchEvent(new CustomEvent("ndfshade-gallery-page", { detail: { shown: list.children.length } }));
    }
  };
  more.addEventListener("click", load);
  await load();
}

boot();
