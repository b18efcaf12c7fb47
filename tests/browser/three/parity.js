// Renders an editor scene (its sceneJson and materialJson) with three.js and NdfMaterial into a
// float render target and returns the linear RGBA pixels (row 0 at the top, base64 float32), for
// tests/browser/test_three_material.py to compare with the editor's own float render.
import * as THREE from "three";
import { NdfMaterial, geometryFromPackedMesh } from "/static/js/three/ndf-material.js";
import { fetchBuiltinMesh } from "/static/js/api.js";
import { clipPlanes } from "/static/js/math.js";

const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById("c"), antialias: false });

function base64(bytes) {
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(text);
}

// `moved`: the mesh's geometry is stored in an object space (the inverse of a rotation and a
// translation) and the Mesh carries that transform, so the world-space mesh is the editor's.
// `switchToNdfMasking`: the material is loaded as it is, then switched with `useNdfMasking` (what
// setting the property alone answered comes back as `refused`).
window.threeRender = async (sceneJson, materialJson, { moved = false, switchToNdfMasking = false, ...options }, width, height) => {
  const { builtin, ...params } = sceneJson.mesh;
  const axis = (materialJson.tangent?.axis ?? [-1, 0, 0]).join(",");
  const packed = await fetchBuiltinMesh(builtin, ["normal", "uv", "tangent"], { ...params, tangent_axis: axis });
  const material = await NdfMaterial.load(materialJson, options);
  let refused = null;
  if (switchToNdfMasking) {
    try {
      material.shadowing = "ndf";
    } catch (error) {
      refused = error.message;
    }
    await material.useNdfMasking();
  }
  const scene = new THREE.Scene();
  const geometry = geometryFromPackedMesh(packed);
  const mesh = new THREE.Mesh(geometry, material);
  if (moved) {
    const transform = new THREE.Matrix4().makeRotationAxis(new THREE.Vector3(1, 2, 3).normalize(), 0.7).setPosition(0.3, -0.2, 0.5);
    geometry.applyMatrix4(transform.clone().invert());
    mesh.applyMatrix4(transform);
  }
  scene.add(mesh);
  for (const light of sceneJson.lights) {
    const colour = new THREE.Color().setRGB(...light.color, THREE.LinearSRGBColorSpace);
    const three = light.type === "point" ? new THREE.PointLight(colour, light.intensity, 0, 0) : new THREE.DirectionalLight(colour, light.intensity);
    three.position.set(...(light.type === "point" ? light.position : light.direction));
    scene.add(three);
  }
  const { eye, target, up, yfov_deg: yfov } = sceneJson.camera;
  const [near, far] = clipPlanes(eye, packed.bounds.centre, packed.bounds.radius);
  const camera = new THREE.PerspectiveCamera(yfov, width / height, near, far);
  camera.position.set(...eye);
  camera.up.set(...up);
  camera.lookAt(...target);
  camera.updateMatrixWorld();
  const output = new THREE.WebGLRenderTarget(width, height, { type: THREE.FloatType, format: THREE.RGBAFormat });
  renderer.setRenderTarget(output);
  renderer.setClearColor(new THREE.Color().setRGB(...sceneJson.background, THREE.LinearSRGBColorSpace), 0);
  renderer.clear();
  renderer.render(scene, camera);
  const pixels = new Float32Array(width * height * 4);
  renderer.readRenderTargetPixels(output, 0, 0, width, height, pixels);
  renderer.setRenderTarget(null);
  const flipped = new Float32Array(pixels.length);
  for (let row = 0; row < height; row++) flipped.set(pixels.subarray((height - 1 - row) * width * 4, (height - row) * width * 4), row * width * 4);
  const variant = material.lastVariant;
  material.dispose();
  output.dispose();
  return { pixels: base64(new Uint8Array(flipped.buffer)), variant, refused };
};
window.harnessReady = true;
