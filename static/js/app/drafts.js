/**
 * Named drafts in IndexedDB: each draft is one record (material parameters, NDF texels,
 * diffuse image bytes, scene, view, render options and the undo history) plus a small
 * entry in a list store for the drafts menu. Which draft a tab edits is kept in
 * sessionStorage, so a reload continues it; a tab holds a Web Lock on its draft while it edits
 * it, so another tab (a second `/`, a duplicated tab) never picks the same draft and
 * overwrites it.
 */

const DB_NAME = "ndfshade";
const DB_VERSION = 1;
const TAB_KEY = "ndfshade.draft";
let dbPromise = null;

function database() {
  dbPromise ??= new Promise((resolve, reject) => {
    const request = indexedDB.open(DB_NAME, DB_VERSION);
    request.onupgradeneeded = () => {
      request.result.createObjectStore("drafts", { keyPath: "id" });
      request.result.createObjectStore("list", { keyPath: "id" });
    };
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error);
  });
  return dbPromise;
}

function done(transaction) {
  return new Promise((resolve, reject) => {
    transaction.oncomplete = () => resolve();
    transaction.onerror = () => reject(transaction.error);
    transaction.onabort = () => reject(transaction.error ?? new Error("draft storage aborted"));
  });
}

const result = (request) => new Promise((resolve, reject) => {
  request.onsuccess = () => resolve(request.result);
  request.onerror = () => reject(request.error);
});

/** A fresh draft id. */
export const newDraftId = () => crypto.randomUUID();

/** Store a whole draft record ({ id, name, openedFrom, edited, ... }); stamps `updated`. */
export async function putDraft(record) {
  const db = await database();
  const transaction = db.transaction(["drafts", "list"], "readwrite");
  const updated = Date.now();
  transaction.objectStore("drafts").put({ ...record, updated });
  transaction.objectStore("list").put({
    id: record.id, name: record.name, openedFrom: record.openedFrom ?? null, edited: Boolean(record.edited), updated,
  });
  await done(transaction);
}

/** A draft opened from a share link and never edited: only a copy of what the server keeps. */
export const isUntouchedLink = (entry) => Boolean(entry.openedFrom) && entry.edited === false;

/**
 * Delete the untouched link drafts (`isUntouchedLink`) no tab is showing, but `keep`: a link
 * visited and left as it was is not kept past the visit. Returns how many went.
 */
export async function pruneUntouchedLinks(keep) {
  let pruned = 0;
  for (const entry of await listDrafts()) {
    if (entry.id === keep || !isUntouchedLink(entry) || !(await claimDraft(entry.id))) continue;
    await deleteDraft(entry.id);
    releaseDraft(entry.id);
    pruned++;
  }
  return pruned;
}

/** Remove a draft (record and list entry). */
export async function deleteDraft(id) {
  const db = await database();
  const transaction = db.transaction(["drafts", "list"], "readwrite");
  transaction.objectStore("drafts").delete(id);
  transaction.objectStore("list").delete(id);
  await done(transaction);
}

/** The draft with this id, or null. */
export async function getDraft(id) {
  const db = await database();
  return (await result(db.transaction("drafts").objectStore("drafts").get(id))) ?? null;
}

/** All drafts' list entries { id, name, openedFrom, updated }, newest first. */
export async function listDrafts() {
  const db = await database();
  const entries = await result(db.transaction("list").objectStore("list").getAll());
  return entries.sort((a, b) => b.updated - a.updated);
}

/** The draft this tab edits (survives reloads of the tab), or null. */
export const tabDraftId = () => sessionStorage.getItem(TAB_KEY);
export const setTabDraftId = (id) => sessionStorage.setItem(TAB_KEY, id);

const releases = new Map();

/**
 * Hold the lock of draft `id` for this page (until `releaseDraft` or the page goes away);
 * false when another tab holds it. Without Web Locks every claim succeeds.
 */
export function claimDraft(id) {
  if (releases.has(id)) return Promise.resolve(true);
  if (!navigator.locks) return Promise.resolve(true);
  return new Promise((resolve) => {
    navigator.locks.request(`ndfshade.draft:${id}`, { ifAvailable: true }, (lock) => {
      if (!lock) {
        resolve(false);
        return undefined;
      }
      resolve(true);
      return new Promise((release) => releases.set(id, release));
    });
  });
}

/** Let go of draft `id` (another tab may then open it). */
export function releaseDraft(id) {
  releases.get(id)?.();
  releases.delete(id);
}
