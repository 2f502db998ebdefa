// The 3D viewer of video2mesh's report.html, bundled by esbuild into one
// classic script (report/viewer.js): Chromium blocks ES modules and fetch()
// from file:// pages, so nothing here loads anything. The model arrives as
// base64 in the global V2M_MODEL_GLB_BASE64 (set by report/model.js) and is
// parsed in memory with GLTFLoader.parse.
//
// The canvas keeps its drawing buffer (preserveDrawingBuffer) so that a
// screenshot shows the model. window.V2M_VIEWER_STATUS tells a test (or a
// person in the console) where the viewer got to: "loading", "ready" after
// the first frame with the model, or "error: ...".
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

function setStatus(status) {
  window.V2M_VIEWER_STATUS = status;
  const element = document.getElementById('viewer-status');
  if (element) element.textContent = status === 'ready' ? '' : status;
}

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes.buffer;
}

// The up axis: glTF says +y, but video2mesh writes scene coordinates, and
// aerial scenes (the synthetic flights) are z-up. The thinnest side of the
// bounding box is taken as up, which is right for both a city block and a
// standing object seen from around.
function upAxisOf(size) {
  if (size.z <= size.x && size.z <= size.y) return new THREE.Vector3(0, 0, 1);
  if (size.x <= size.y) return new THREE.Vector3(1, 0, 0);
  return new THREE.Vector3(0, 1, 0);
}

// Places the camera so that the bounding sphere of the model fills the view,
// looking down on it obliquely from the side of the up axis.
function fitCamera(camera, controls, box) {
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 1e-6);
  const up = upAxisOf(size);
  const side = Math.abs(up.x) > 0.5 ? new THREE.Vector3(0, 1, 0) : new THREE.Vector3(1, 0, 0);
  const direction = side.clone().multiplyScalar(-1).add(up.clone().multiplyScalar(0.8)).normalize();
  const fov = THREE.MathUtils.degToRad(camera.fov);
  const distance = radius / Math.sin(Math.min(fov, fov * camera.aspect) / 2);
  camera.up.copy(up);
  // The bounding sphere fits any model but leaves a flat scene small: the
  // distance is then refined until the box's corners span 90 % of the view.
  let fitted = distance;
  for (let pass = 0; pass < 4; ++pass) {
    placeCamera(camera, centre, direction, fitted);
    let extent = 0;
    for (const corner of boxCorners(box)) {
      const p = corner.project(camera);
      extent = Math.max(extent, Math.abs(p.x), Math.abs(p.y));
    }
    if (!(extent > 0) || !Number.isFinite(extent)) break;
    fitted = Math.min(distance, fitted * extent / 0.9);
  }
  placeCamera(camera, centre, direction, fitted);
  controls.target.copy(centre);
  controls.update();
}

function placeCamera(camera, centre, direction, distance) {
  camera.position.copy(centre).addScaledVector(direction, distance);
  camera.lookAt(centre);
  camera.near = distance / 100;
  camera.far = distance * 10;
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld();
}

function boxCorners(box) {
  const corners = [];
  for (const x of [box.min.x, box.max.x])
    for (const y of [box.min.y, box.max.y])
      for (const z of [box.min.z, box.max.z]) corners.push(new THREE.Vector3(x, y, z));
  return corners;
}

function start() {
  const canvas = document.getElementById('viewer-canvas');
  if (!canvas) return;
  setStatus('loading');
  if (typeof window.V2M_MODEL_GLB_BASE64 !== 'string') {
    setStatus('error: no model (model.js did not set V2M_MODEL_GLB_BASE64)');
    console.error(window.V2M_VIEWER_STATUS);
    return;
  }
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdde3ea);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(45, canvas.clientWidth / canvas.clientHeight, 0.1, 1000);
  const controls = new OrbitControls(camera, canvas);
  const render = () => {
    sun.position.copy(camera.position);
    renderer.render(scene, camera);
  };
  controls.addEventListener('change', render);
  window.addEventListener('resize', () => {
    camera.aspect = canvas.clientWidth / canvas.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
    render();
  });
  const onError = (error) => {
    setStatus('error: ' + (error && error.message ? error.message : String(error)));
    console.error('video2mesh viewer:', error);
  };
  try {
    new GLTFLoader().parse(decodeBase64(window.V2M_MODEL_GLB_BASE64), '', (gltf) => {
      scene.add(gltf.scene);
      const box = new THREE.Box3().setFromObject(gltf.scene);
      if (box.isEmpty()) return onError(new Error('the model has no geometry'));
      fitCamera(camera, controls, box);
      render();
      setStatus('ready');
    }, onError);
  } catch (error) {
    onError(error);
  }
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
