/**
 * The drafts menu and the New and delete buttons: lists the drafts in this browser (newest
 * first), switches to another (after saving this one), starts new ones, deletes this one
 * (after asking) and continues with the newest draft no other tab edits, or a new one. The list refreshes
 * after every save, so renamed drafts show their new name.
 */

import { byId, el } from "./dom.js";
import { deleteDraft, isUntouchedLink, listDrafts, releaseDraft } from "../app/drafts.js";

const time = (ms) => new Date(ms).toLocaleString(undefined, { month: "short", day: "numeric", hour: "2-digit", minute: "2-digit" });

/** The menu: one's own drafts (and edited remixes of links), then the links opened and left as they were, under their own heading. */
export async function refreshDraftsMenu(editor) {
  const menu = byId("drafts");
  const drafts = await listDrafts();
  const option = (d) => new Option(`${d.name}${d.openedFrom ? " (link)" : ""} · edited ${time(d.updated)}`, d.id);
  const links = drafts.filter(isUntouchedLink);
  const own = drafts.filter((d) => !isUntouchedLink(d)).map(option);
  const group = el("optgroup", { label: "opened links (not edited)" });
  group.append(...links.map(option));
  menu.replaceChildren(...own, ...(links.length ? [group] : []));
  if (editor.draftId) menu.value = editor.draftId;
}

/** Wire the menu; `fresh(editor)` puts a new material into the editor. */
export function bindDraftsMenu(editor, fresh) {
  const menu = byId("drafts");
  menu.addEventListener("change", async () => {
    const id = menu.value;
    await editor.saveDraft();
    if (!(await editor.openDraft(id))) editor.showError("That draft is open in another tab (or was removed): switch to that tab, or start a New draft here.");
    else editor.status(`draft “${editor.params.name}”`);
    await refreshDraftsMenu(editor);
  });
  byId("new-draft").addEventListener("click", async () => {
    await editor.saveDraft();
    // the new id first: an autosave during `fresh` then lands in the new draft, never the old one
    await editor.startDraft();
    await fresh(editor);
    await editor.saveDraft();
    editor.status("new draft");
    await refreshDraftsMenu(editor);
  });
  byId("delete-draft").addEventListener("click", async () => {
    const id = editor.draftId;
    if (!id || !window.confirm(`Delete the draft “${editor.params.name}” from this browser? Its undo history goes with it; shared links stay on the server.`)) return;
    clearTimeout(editor.saveTimer);
    await editor.savePromise;
    editor.draftId = null;
    await deleteDraft(id);
    releaseDraft(id);
    let opened = false;
    for (const draft of await listDrafts()) if ((opened = await editor.openDraft(draft.id))) break;
    if (!opened) {
      await fresh(editor);
      await editor.startDraft();
    }
    editor.status("draft deleted");
    await refreshDraftsMenu(editor);
  });
  window.addEventListener("ndfshade-saved", () => refreshDraftsMenu(editor));
}
