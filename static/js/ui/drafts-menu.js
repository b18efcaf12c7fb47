/**
 * The drafts menu and the New button: lists the drafts in this browser (newest first),
 * switches to another (after saving this one) and starts new ones. The list refreshes
 * after every save, so renamed drafts show their new name.
 */

import { byId } from "./dom.js";
import { listDrafts } from "../app/drafts.js";

const time = (ms) => new Date(ms).toLocaleString(undefined, { month: "short", day: "numeric", hour: "2-digit", minute: "2-digit" });

export async function refreshDraftsMenu(editor) {
  const menu = byId("drafts");
  const drafts = await listDrafts();
  menu.replaceChildren(...drafts.map((d) => new Option(`${d.name}${d.openedFrom ? " (link)" : ""} · ${time(d.updated)}`, d.id)));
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
    await fresh(editor);
    await editor.startDraft();
    editor.status("new draft");
    await refreshDraftsMenu(editor);
  });
  window.addEventListener("ndfshade-saved", () => refreshDraftsMenu(editor));
}
