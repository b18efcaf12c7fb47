// The baseline a web developer would use instead of ndfshade: three.js MeshStandardMaterial
// (or, under an environment, MeshPhysicalMaterial with a PMREM) on the same mesh (same packed buffers from the ndfshade server), camera and resolution,
// one directional light, no antialiasing, each frame waited for by a one-pixel read-back
// (gl.finish() returns early in Chromium's software GL), as the editor's benchmark does.
import * as THREE from "./node_modules/three/build/three.module.js";

function fromBase64(text) {
  const s = atob(text);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

/** Parse the ndfshade.mesh/1 wire format (uint32 header length, JSON header, arrays). */
function parseMesh(bytes) {
  const n = new DataView(bytes.buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(4, 4 + n)));
  const payload = bytes.slice(4 + n).buffer;
  const attr = (name) => new Float32Array(payload, header.attributes[name].offset, header.vertex_count * header.attributes[name].components);
  return { position: attr("position"), normal: attr("normal"), indices: new Uint32Array(payload, header.indices.offset, header.index_count), bounds: header.bounds };
}

const canvas = document.getElementById("c");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: "high-performance" });
renderer.setPixelRatio(1);
renderer.setSize(1280, 720, false);
const gl = renderer.getContext();
const sync = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));

let current = null;

window.threeBench = {
  /** Build the scene for a mesh (base64 of its ndfshade.mesh/1 bytes) and draw it once. */
  load(meshBase64) {
    if (current) {
      current.geometry.dispose();
      current.material.dispose();
    }
    const mesh = parseMesh(fromBase64(meshBase64));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(mesh.position, 3));
    geometry.setAttribute("normal", new THREE.BufferAttribute(mesh.normal, 3));
    geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
    const scene = new THREE.Scene();
    const material = new THREE.MeshStandardMaterial({ color: 0x333333, roughness: 0.35, metalness: 0.6 });
    scene.add(new THREE.Mesh(geometry, material));
    const light = new THREE.DirectionalLight(0xffffff, 2);
    light.position.set(1, 1, 1);
    scene.add(light);
    const { centre, radius } = mesh.bounds;
    const camera = new THREE.PerspectiveCamera(30, 1280 / 720, radius * 2.9, radius * 5.1);
    camera.position.set(centre[0], centre[1], centre[2] + 4 * radius);
    camera.lookAt(centre[0], centre[1], centre[2]);
    current = { geometry, material, scene, camera };
    renderer.render(scene, camera);
    sync();
  },
  /**
   * Light the loaded mesh by an environment as well as the light: MeshPhysicalMaterial of GGX
   * `roughness` (three.js: α = roughness²) with a PMREM of the radiance (base64 of the
   * ndfshade.image/1 bytes the editor fetches: uint32 header length, JSON header, float32
   * H×W×3), no background. Returns the ms of building the PMREM (paid once).
   */
  useEnvironment(radianceBase64, roughness) {
    const bytes = fromBase64(radianceBase64);
    const n = new DataView(bytes.buffer).getUint32(0, true);
    const header = JSON.parse(new TextDecoder().decode(bytes.subarray(4, 4 + n)));
    const rgb = new Float32Array(bytes.slice(4 + n).buffer, 0, header.width * header.height * 3);
    const rgba = new Float32Array(header.width * header.height * 4);
    // row 0 of the wire format is +Y; three.js' equirect row 0 is v = 0 (−Y): flip the rows. (Its u
    // turns the panorama about +Y against ndfshade's mapping, which changes nothing in the cost.)
    const { width, height } = header;
    for (let i = 0; i < height; i++) {
      for (let j = 0; j < width; j++) {
        const from = 3 * (i * width + j);
        rgba.set([rgb[from], rgb[from + 1], rgb[from + 2], 1], 4 * ((height - 1 - i) * width + j));
      }
    }
    const equirect = new THREE.DataTexture(rgba, header.width, header.height, THREE.RGBAFormat, THREE.FloatType);
    equirect.mapping = THREE.EquirectangularReflectionMapping;
    equirect.colorSpace = THREE.LinearSRGBColorSpace;
    equirect.magFilter = equirect.minFilter = THREE.LinearFilter;
    equirect.needsUpdate = true;
    const start = performance.now();
    const generator = new THREE.PMREMGenerator(renderer);
    const pmrem = generator.fromEquirectangular(equirect);
    sync();
    const buildMs = performance.now() - start;
    generator.dispose();
    equirect.dispose();
    current.scene.environment = pmrem.texture;
    current.material.dispose();
    current.material = new THREE.MeshPhysicalMaterial({ color: 0x333333, roughness, metalness: 0.6 });
    current.scene.children.find((o) => o.isMesh).material = current.material;
    renderer.render(current.scene, current.camera);
    sync();
    return buildMs;
  },
  /** Median ms of `frames` waited-for renders of the loaded scene. */
  time(frames = 3) {
    const times = [];
    for (let k = 0; k < frames; k++) {
      const start = performance.now();
      renderer.render(current.scene, current.camera);
      sync();
      times.push(performance.now() - start);
    }
    times.sort((a, b) => a - b);
    return times[Math.floor(times.length / 2)];
  },
};
window.threeReady = true;
