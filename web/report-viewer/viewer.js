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

// Places the camera so that the model (its robust box) fills the view, seen
// from where the run's first camera was, upright by the cameras' mean up;
// without poses, obliquely from above with up guessed from the box.
function fitCamera(camera, box) {
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 1e-6);
  // The cameras' up (model.js, from the run's poses) when there is one.
  const given = window.V2M_MODEL_UP;
  const up = Array.isArray(given) && given.length === 3 ? new THREE.Vector3(...given).normalize() : upAxisOf(size);
  // The first camera's side (model.js) when there is one, else obliquely from above.
  const eye = window.V2M_MODEL_EYE;
  let direction = Array.isArray(eye) && eye.length === 3 ? new THREE.Vector3(...eye).sub(centre) : null;
  if (!direction || !(direction.length() > 0)) {
    const axis = Math.abs(up.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
    const side = axis.sub(up.clone().multiplyScalar(axis.dot(up))).normalize();
    direction = side.multiplyScalar(-1).add(up.clone().multiplyScalar(0.8));
  }
  direction.normalize();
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
  return centre;
}

// The box of the model without its stray triangles: per axis, the 1st to the
// 99th percentile of (at most 200 000 evenly strided) vertex positions. A few
// outlying triangles — a dense reconstruction has some — would otherwise
// leave the model a speck in the middle of the view.
function robustBoxOf(object) {
  const positions = [];
  object.updateMatrixWorld(true);
  object.traverse((node) => {
    if (node.isMesh && node.geometry && node.geometry.attributes.position) positions.push(node);
  });
  let count = 0;
  for (const mesh of positions) count += mesh.geometry.attributes.position.count;
  const stride = Math.max(1, Math.ceil(count / 200000));
  const axes = [[], [], []];
  const v = new THREE.Vector3();
  for (const mesh of positions) {
    const attribute = mesh.geometry.attributes.position;
    for (let i = 0; i < attribute.count; i += stride) {
      v.fromBufferAttribute(attribute, i).applyMatrix4(mesh.matrixWorld);
      axes[0].push(v.x);
      axes[1].push(v.y);
      axes[2].push(v.z);
    }
  }
  const full = new THREE.Box3().setFromObject(object);
  if (axes[0].length < 100) return full;
  const quantile = (values, q) => values[Math.min(values.length - 1, Math.floor(q * (values.length - 1)))];
  for (const a of axes) a.sort((x, y) => x - y);
  return new THREE.Box3(new THREE.Vector3(quantile(axes[0], 0.01), quantile(axes[1], 0.01), quantile(axes[2], 0.01)),
                        new THREE.Vector3(quantile(axes[0], 0.99), quantile(axes[1], 0.99), quantile(axes[2], 0.99)));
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
  const render = () => {
    sun.position.copy(camera.position);
    renderer.render(scene, camera);
  };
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
      if (new THREE.Box3().setFromObject(gltf.scene).isEmpty()) return onError(new Error('the model has no geometry'));
      const centre = fitCamera(camera, robustBoxOf(gltf.scene));
      // Made after camera.up is set: OrbitControls fixes its up at construction.
      const controls = new OrbitControls(camera, canvas);
      controls.target.copy(centre);
      controls.update();
      controls.addEventListener('change', render);
      render();
      setStatus('ready');
    }, onError);
  } catch (error) {
    onError(error);
  }
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
