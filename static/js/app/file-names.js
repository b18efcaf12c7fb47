/**
 * The file names of uploaded environments, by their scene name (`env:<id>`): the server stores
 * content by id only, so the browser remembers what the artist called each file (one
 * localStorage slot), and status lines and menus show "sunset.exr", not a hash.
 */

const STORAGE_KEY = "ndfshade.uploaded-names";
const KEPT = 200;  // the most recent names kept

export class FileNames {
  constructor(storage = globalThis.localStorage ?? null) {
    this.storage = storage;
    this.names = new Map();
    try {
      for (const [id, name] of JSON.parse(this.storage?.getItem(STORAGE_KEY) ?? "[]")) this.names.set(id, name);
    } catch {
      this.names.clear();  // a damaged slot only loses the names
    }
  }

  /** The file name `id` was uploaded as, or `fallback`. */
  name(id, fallback = "uploaded file") { return this.names.get(id) ?? fallback; }

  /** Every [id, name] remembered, oldest first. */
  entries() { return [...this.names]; }

  /** Remember that `id` came from the file `name`. */
  remember(id, name) {
    this.names.delete(id);
    this.names.set(id, name);
    const entries = [...this.names].slice(-KEPT);
    try {
      this.storage?.setItem(STORAGE_KEY, JSON.stringify(entries));
    } catch {
      // storage full or unavailable: the name lasts this session
    }
  }
}
