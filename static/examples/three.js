// The three.js example: an ndfshade material (a share link, an id, or the brushed metal preset)
// on a sphere and a torus from the server's builtin meshes, beside three's own
// MeshStandardMaterial floor, under a directional and a point light, through three's tone
// mapping, with orbit controls. window.threeExample.ready resolves once the first frame is drawn.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { NdfMaterial, geometryFromPackedMesh } from "/static/js/three/ndf-material.js";
import { fetchBuiltinMesh } from "/static/js/api.js";
import { DEFAULT_PARAMETERS, materialToJson } from "/static/js/material.js";
import { ndfFromRaw } from "/static/js/ndf/paint.js";
import { PRESETS } from "/static/js/ndf/presets.js";

const byId = (id) => document.getElementById(id);
const canvas = byId("view");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.toneMapping = THREE.NeutralToneMapping;
const scene = new THREE.Scene();
scene.background = new THREE.Color(0.05, 0.05, 0.06);
const camera = new THREE.PerspectiveCamera(35, 1, 0.1, 50);
camera.position.set(0, 1.4, 5.6);
const controls = new OrbitControls(camera, canvas);
controls.target.set(0, -0.2, 0);
controls.update();

const key = new THREE.DirectionalLight(0xffffff, 2.5);
key.position.set(2, 3, 2.5);
const warm = new THREE.PointLight(0xffb070, 1.2);
warm.position.set(-2.5, 1.0, 1.5);
scene.add(key, warm);
const floor = new THREE.Mesh(new THREE.PlaneGeometry(12, 12), new THREE.MeshStandardMaterial({ color: 0x3a3d44, roughness: 0.8 }));
floor.rotation.x = -Math.PI / 2;
floor.position.y = -1;
scene.add(floor);

const status = (text) => { byId("status").textContent = text; };
const objects = [];
let material = null;

function draw() {
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  if (canvas.width !== width * devicePixelRatio || canvas.height !== height * devicePixelRatio) {
    renderer.setPixelRatio(devicePixelRatio);
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
  }
  renderer.render(scene, camera);
}

/** Brushed metal as material JSON: the paint panel's preset with the seed example's coefficients. */
async function presetJson() {
  const size = 128;
  const params = { ...DEFAULT_PARAMETERS, name: "brushed metal", kd: [0.02, 0.02, 0.02], f0: [0.91, 0.92, 0.92], tangentAxis: [0, 1, 0] };
  return materialToJson(params, ndfFromRaw(PRESETS.brushed_metal.make(size), size, size));
}

async function load(source) {
  status("loading…");
  const next = await NdfMaterial.load(source || (await presetJson()), { tier: byId("tier").value });
  material?.dispose();
  material = next;
  byId("shadowing").checked = Boolean(material.shadowing);
  byId("fresnel").checked = material.fresnel;
  objects.forEach((object) => { object.material = material; });
  status(`${material.params.name}`);
  draw();
}

async function meshes() {
  const specs = [["sphere", { subdivisions: 5 }, [-1.2, 0, 0]], ["torus", {}, [1.3, 0, 0]]];
  for (const [name, params, position] of specs) {
    const packed = await fetchBuiltinMesh(name, ["normal", "uv", "tangent"], params);
    const object = new THREE.Mesh(geometryFromPackedMesh(packed), new THREE.MeshBasicMaterial());
    object.position.set(...position);
    if (name === "torus") object.rotation.x = 0.9;
    scene.add(object);
    objects.push(object);
  }
}

byId("load").addEventListener("submit", (event) => {
  event.preventDefault();
  const text = byId("source").value.trim();
  load(/^[0-9a-f]{32}$/.test(text) ? `/m/${text}` : text).catch((error) => status(`could not load: ${error.message}`));
});
byId("tier").addEventListener("change", () => { if (material) { material.tier = byId("tier").value; draw(); } });
// shadowing back on is the NDF's own masking where the material has its table, else the V-groove
const switchedOn = { shadowing: () => (material.masking ? "ndf" : true), fresnel: () => true };
for (const name of ["shadowing", "fresnel"]) {
  byId(name).addEventListener("change", () => { if (material) { material[name] = byId(name).checked && switchedOn[name](); draw(); } });
}
byId("tone-map").addEventListener("change", () => { renderer.toneMapping = THREE[`${byId("tone-map").value}ToneMapping`]; draw(); });
controls.addEventListener("change", draw);
window.addEventListener("resize", draw);

const shared = new URLSearchParams(location.search).get("m");
if (shared) byId("source").value = shared;
window.threeExample = {
  ready: meshes().then(() => load(shared ? (/^[0-9a-f]{32}$/.test(shared) ? `/m/${shared}` : shared) : null)),
  renderer, scene, camera, get material() { return material; },
};
window.threeExample.ready.catch((error) => status(`could not start: ${error.message}`));
