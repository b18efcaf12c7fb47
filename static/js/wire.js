/**
 * The server's binary wire formats (`ndfshade_core/mesh/packing.py`, `server/app.py`):
 * uint32 LE header length N, N bytes of UTF-8 JSON header, then little-endian arrays. Packed meshes
 * (`ndfshade.mesh/1`) and float images (`ndfshade.image/1`).
 */

/** Split a wire body into its JSON header and the payload bytes after it. */
export function splitWire(buffer) {
  const bytes = new Uint8Array(buffer);
  if (bytes.length < 4) throw new Error("response is too short to hold a header");
  const n = new DataView(bytes.buffer, bytes.byteOffset, 4).getUint32(0, true);
  if (4 + n > bytes.length) throw new Error("response header runs past the end of the body");
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(4, 4 + n)));
  const payload = bytes.slice(4 + n);
  return { header, payload };
}

function typedArray(payload, offset, count, Type, what) {
  if (offset % 4 !== 0 || offset + count * Type.BYTES_PER_ELEMENT > payload.byteLength) {
    throw new Error(`mesh ${what} does not fit in the payload`);
  }
  return new Type(payload.buffer, payload.byteOffset + offset, count);
}

/** Parse a packed mesh into { vertexCount, indexCount, attributes: {name: Float32Array}, indices, bounds }. */
export function parseMesh(buffer) {
  const { header, payload } = splitWire(buffer);
  if (header.format !== "ndfshade.mesh/1") throw new Error(`unexpected mesh format ${header.format}`);
  const attributes = {};
  for (const [name, spec] of Object.entries(header.attributes)) {
    attributes[name] = typedArray(payload, spec.offset, header.vertex_count * spec.components, Float32Array, name);
  }
  const indices = typedArray(payload, header.indices.offset, header.index_count, Uint32Array, "indices");
  return { vertexCount: header.vertex_count, indexCount: header.index_count, attributes, indices, bounds: header.bounds };
}

/** Parse a float image into { width, height, tier, renderMs, pixels: Float32Array H×W×4 (row 0 top) }. */
export function parseImage(buffer) {
  const { header, payload } = splitWire(buffer);
  if (header.format !== "ndfshade.image/1" || header.dtype !== "float32" || header.channels !== 4) {
    throw new Error(`unexpected image format ${header.format}/${header.dtype}`);
  }
  const count = header.width * header.height * 4;
  if (payload.byteLength < count * 4) throw new Error("image payload is truncated");
  return { width: header.width, height: header.height, tier: header.tier, renderMs: header.render_ms,
    variant: header.variant ?? null, auto: header.auto ?? null, pixels: new Float32Array(payload.buffer, payload.byteOffset, count) };
}
