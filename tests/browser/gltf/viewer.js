// Loads .glb exports with three.js' own GLTFLoader and draws them in a row under a key and a
// fill light and a room environment (three's RoomEnvironment), so that what any glTF viewer
// would show can be looked at. window.viewGlbs(urls) resolves to what the loader made of each and
// the drawn canvas as a PNG data URL (read here, so the picture never waits on a compositor frame).
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { RoomEnvironment } from "three/addons/environments/RoomEnvironment.js";

const canvas = document.getElementById("c");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.toneMapping = THREE.NeutralToneMapping;

window.viewGlbs = async (urls, labels) => {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0.12, 0.12, 0.13);
  scene.environment = new THREE.PMREMGenerator(renderer).fromScene(new RoomEnvironment(), 0.04).texture;
  scene.environmentIntensity = 0.5;
  const key = new THREE.DirectionalLight(0xffffff, 2.5);
  key.position.set(1, 1.2, 1.4);
  const fill = new THREE.DirectionalLight(0xd9e6ff, 0.6);
  fill.position.set(-1.2, 0.2, 0.6);
  scene.add(key, fill);
  const loader = new GLTFLoader();
  const found = [];
  for (const [i, url] of urls.entries()) {
    const gltf = await loader.loadAsync(url);
    const mesh = gltf.scene.getObjectByProperty("type", "Mesh");
    mesh.position.x = (i - (urls.length - 1) / 2) * 2.3;
    scene.add(gltf.scene);
    const m = mesh.material;
    found.push({ label: labels[i], type: m.type, roughness: m.roughness, metalness: m.metalness,
                 anisotropy: m.anisotropy ?? 0, anisotropyRotation: m.anisotropyRotation ?? 0,
                 specularIntensity: m.specularIntensity, color: m.color.toArray(), hasMap: !!m.map,
                 attributes: Object.keys(mesh.geometry.attributes).sort(), extras: m.userData.ndfshade ?? null });
  }
  const camera = new THREE.PerspectiveCamera(24, canvas.width / canvas.height, 0.1, 100);
  camera.position.set(0, 0, 10);
  renderer.render(scene, camera);
  return { found, png: canvas.toDataURL("image/png") };
};
window.viewerReady = true;
