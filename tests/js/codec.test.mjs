// PNG codec round trips, the material JSON codec and the binary wire formats.
import { test } from "node:test";
import assert from "node:assert/strict";
import { encodePng, decodePng, PngError } from "../../static/js/png.js";
import { materialToJson, materialFromJson, DEFAULT_PARAMETERS, fromBase64, toBase64 } from "../../static/js/material.js";
import { blankNdf, Stroke } from "../../static/js/ndf/paint.js";
import { parseMesh, parseImage } from "../../static/js/wire.js";
import { displayValues, psnr, meanAbsRgb, hexToLinear, linearToHex } from "../../static/js/colour.js";

test("16-bit RGB PNG round-trips exactly", async () => {
  const samples = Uint16Array.from({ length: 5 * 3 * 3 }, (_, k) => (k * 2741) % 65536);
  const png = await encodePng(5, 3, 3, 16, samples);
  const back = await decodePng(png);
  assert.deepEqual([back.width, back.height, back.channels, back.maxValue], [5, 3, 3, 65535]);
  assert.deepEqual(back.samples, samples);
});

test("bad PNGs give readable errors", async () => {
  await assert.rejects(decodePng(new Uint8Array([1, 2, 3, 4, 5, 6, 7, 8, 9])), (e) => e instanceof PngError && /not a PNG/.test(e.message));
  const png = await encodePng(4, 4, 1, 8, new Uint8Array(16));
  await assert.rejects(decodePng(png.subarray(0, 40)), PngError);
});

test("material JSON round-trips parameters and texels", async () => {
  const ndf = blankNdf(16);
  new Stroke(ndf, { radius: 0.3, hardness: 0.3, opacity: 0.7, colour: [1, 0.4, 0.2] }).lineTo(0.1, 0.2);
  const params = { ...DEFAULT_PARAMETERS, name: "<b>satin</b>", ks: [0.5, 0.6, 0.7], fresnel: false, normalize: "per-channel" };
  const json = await materialToJson(params, ndf);
  assert.equal(json.format, "ndfshade.material/1");
  assert.match(json.ndf.image, /^data:image\/png;base64,/);
  assert.equal(json.diffuse_texture, null);
  const back = await materialFromJson(JSON.parse(JSON.stringify(json)));
  assert.deepEqual(back.params, { ...params, ka: [0, 0, 0], kd: [0.2, 0.2, 0.2], f0: [0.04, 0.04, 0.04], tangentAxis: [-1, 0, 0] });
  assert.deepEqual(back.ndf.texels, ndf.texels);
  await assert.rejects(materialFromJson({ format: "other" }), /format/);
});

test("base64 helpers are inverse", () => {
  const bytes = Uint8Array.from({ length: 70000 }, (_, k) => (k * 31) & 255);
  assert.deepEqual(fromBase64(toBase64(bytes)), bytes);
});

function wire(header, payload) {
  const h = new TextEncoder().encode(JSON.stringify(header));
  const out = new Uint8Array(4 + h.length + payload.byteLength);
  new DataView(out.buffer).setUint32(0, h.length, true);
  out.set(h, 4);
  out.set(new Uint8Array(payload), 4 + h.length);
  return out.buffer;
}

test("packed meshes parse into typed arrays at their offsets", () => {
  const payload = new ArrayBuffer(3 * 12 + 3 * 12 + 12);
  new Float32Array(payload, 0, 9).set([0, 0, 0, 1, 0, 0, 0, 1, 0]);
  new Float32Array(payload, 36, 9).set([0, 0, 1, 0, 0, 1, 0, 0, 1]);
  new Uint32Array(payload, 72, 3).set([0, 1, 2]);
  const mesh = parseMesh(wire({ format: "ndfshade.mesh/1", vertex_count: 3, index_count: 3,
    attributes: { position: { offset: 0, components: 3, type: "float32" }, normal: { offset: 36, components: 3, type: "float32" } },
    indices: { offset: 72, type: "uint32" }, bounds: { centre: [0.3, 0.3, 0], radius: 0.8 } }, payload));
  assert.deepEqual(Array.from(mesh.attributes.normal.subarray(6)), [0, 0, 1]);
  assert.deepEqual(Array.from(mesh.indices), [0, 1, 2]);
  assert.throws(() => parseMesh(wire({ format: "ndfshade.mesh/1", vertex_count: 30, index_count: 3,
    attributes: { position: { offset: 0, components: 3 } }, indices: { offset: 72 } }, payload)), /does not fit/);
});

test("float images parse and display values/PSNR behave", () => {
  const payload = new Float32Array([0.5, 0.25, 2, 1, 0, 0, 0, 0]).buffer;
  const img = parseImage(wire({ format: "ndfshade.image/1", width: 2, height: 1, channels: 4, dtype: "float32", tier: "reference", render_ms: 3 }, payload));
  assert.equal(img.pixels[2], 2);
  const d = displayValues(img.pixels, 0);
  assert.ok(Math.abs(d[2] - 1) < 1e-12);
  assert.ok(Math.abs(d[0] - 0.7353569830524495) < 1e-12);
  assert.equal(psnr(d, d), Infinity);
  const off = d.map((v) => v + 0.01);
  assert.ok(Math.abs(psnr(off, d) - 40) < 1e-9);
  assert.ok(Math.abs(meanAbsRgb(img.pixels, new Float32Array(8)) - (0.5 + 0.25 + 2) / 6) < 1e-7);
  assert.equal(linearToHex(hexToLinear("#3a7fc0")), "#3a7fc0");
});

test("ndf.isotropy travels only when it is not the default", async () => {
  const ndf = blankNdf(8);
  const plain = await materialToJson({ ...DEFAULT_PARAMETERS }, ndf);
  assert.equal("isotropy" in plain.ndf, false);
  const forced = await materialToJson({ ...DEFAULT_PARAMETERS, isotropy: "anisotropic" }, ndf);
  assert.equal(forced.ndf.isotropy, "anisotropic");
  assert.equal((await materialFromJson(forced)).params.isotropy, "anisotropic");
  assert.equal((await materialFromJson(plain)).params.isotropy, "auto");
});
