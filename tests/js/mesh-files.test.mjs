// The parts of a mesh upload: picked files keep their relative paths, dropped folders are read whole.
import { test } from "node:test";
import assert from "node:assert/strict";
import { droppedParts, meshPartName, pickedParts } from "../../static/js/ui/mesh-files.js";

/** A stand-in for the browser's FileSystemEntry tree: folders answer readEntries in batches of two, then []. */
function fileEntry(path) {
  return { isFile: true, isDirectory: false, fullPath: path, file: (done) => done(new File([path], path.split("/").pop())) };
}
function folderEntry(path, children) {
  return {
    isFile: false,
    isDirectory: true,
    fullPath: path,
    createReader() {
      let next = 0;
      return { readEntries: (done) => { done(children.slice(next, next + 2)); next += 2; } };
    },
  };
}
const itemOf = (entry) => ({ webkitGetAsEntry: () => entry });

test("a dropped folder is read recursively, every batch, names keeping the folder path", async () => {
  const scan = folderEntry("/scan", [fileEntry("/scan/model.gltf"), fileEntry("/scan/model.bin"), folderEntry("/scan/textures", [fileEntry("/scan/textures/albedo.png")])]);
  const parts = await droppedParts({ items: [itemOf(scan)], files: [] });
  assert.deepEqual(parts.map((part) => part.name), ["scan/model.gltf", "scan/model.bin", "scan/textures/albedo.png"]);
  assert.equal(await parts[1].file.text(), "/scan/model.bin");
  assert.equal(meshPartName(parts), "model.gltf");
});

test("dropped files side by side, and a drop without entries, become parts", async () => {
  const side = await droppedParts({ items: [itemOf(fileEntry("/a.bin")), itemOf(fileEntry("/a.gltf"))], files: [] });
  assert.deepEqual(side.map((part) => part.name), ["a.bin", "a.gltf"]);
  assert.equal(meshPartName(side), "a.gltf", "the mesh file names the upload, whatever its place");
  const plain = await droppedParts({ items: [{ webkitGetAsEntry: () => null }], files: [new File(["x"], "quad.obj")] });
  assert.deepEqual(plain.map((part) => part.name), ["quad.obj"]);
});

test("picked files keep the relative path a folder pick gives them", () => {
  const picked = new File(["x"], "model.bin");
  Object.defineProperty(picked, "webkitRelativePath", { value: "scan/model.bin" });
  assert.deepEqual(pickedParts([picked, new File(["y"], "model.gltf")]).map((part) => part.name), ["scan/model.bin", "model.gltf"]);
});
