/**
 * The files of one mesh upload as `{ name, file }` parts, from the picker or a drop (folders read
 * whole), so a .gltf travels with the .bin and images it names. Names keep the folder path the
 * browser gives (`scan/model.gltf`, `scan/model.bin`): the server finds a glTF's files relative to
 * the mesh file's folder.
 */

export const MESH_FILE = /\.(obj|ply|stl|off|glb|gltf)$/i;

/** The picker's selection as parts (a folder chosen with `webkitdirectory` keeps its relative paths). */
export function pickedParts(fileList) {
  return [...fileList].map((file) => ({ name: file.webkitRelativePath || file.name, file }));
}

/**
 * What was dropped, as parts: each dropped folder read recursively. The entries are taken from the
 * event at once (a DataTransfer empties after the handler's first await); without entries (a
 * synthetic drop) its files are used.
 */
export async function droppedParts(dataTransfer) {
  const entries = [...(dataTransfer.items ?? [])].map((item) => item.webkitGetAsEntry?.()).filter(Boolean);
  if (!entries.length) return pickedParts(dataTransfer.files ?? []);
  const parts = [];
  for (const entry of entries) await collect(entry, parts);
  return parts;
}

async function collect(entry, parts) {
  if (entry.isFile) {
    const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
    parts.push({ name: entry.fullPath.replace(/^\/+/, ""), file });
  } else if (entry.isDirectory) {
    const reader = entry.createReader();
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (!batch.length) break; // readEntries answers in batches until an empty one
      for (const child of batch) await collect(child, parts);
    }
  }
}

/** The display name of an upload: its mesh file's name, else its first file's. */
export function meshPartName(parts) {
  const mesh = parts.find((part) => MESH_FILE.test(part.name)) ?? parts[0];
  return mesh.name.split("/").pop();
}
