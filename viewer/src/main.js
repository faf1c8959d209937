// The dextrack replay viewer: the hand and object of recorded rollouts, the reference as a
// translucent ghost, a timeline, play/pause and speed, orbit controls (drag: rotate, wheel: zoom,
// right drag: pan), per-frame errors as a plot under the timeline (click it to go to a frame); a
// second sequence (of the same run or of another run: another method) can be shown beside the first. Reads the JSON that
// `dextrack view` embeds (core/viewer.cpp documents it); bundled with three.js at build time, so
// the page needs no network.
import * as THREE from 'three';
import { ConvexGeometry } from 'three/examples/jsm/geometries/ConvexGeometry.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const errors = [];
window.addEventListener('error', (e) => errors.push(String(e.message || e)));
const consoleError = console.error;
console.error = (...args) => { errors.push(args.join(' ')); consoleError(...args); };

const data = JSON.parse(document.getElementById('dextrack-data').textContent);
const GEOM = { SPHERE: 1, BOX: 2, CAPSULE: 3, CYLINDER: 4, CONVEX_MESH: 5 };
const $ = (id) => document.getElementById(id);

function fail(message) {
  $('status').textContent = message;
  $('status').className = 'error';
  document.title = 'dextrack viewer: ' + message;
  throw new Error(message);
}
if (!data.sequences || data.sequences.length === 0) fail('no sequences in this run (nothing to show)');

// --- three.js scene ---------------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const view = $('view');
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f0);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 10);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(0.6, -0.8, 1.5);
scene.add(sun);
const controls = new OrbitControls(camera, renderer.domElement);
controls.addEventListener('change', () => renderer.render(scene, camera));
const table = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), new THREE.MeshLambertMaterial({ color: 0xd9d2c5 }));
table.position.z = data.table_height;
scene.add(table);

function geometryOf(g) {
  const [a, b, c] = g.size;
  let geometry;
  switch (g.type) {
    case GEOM.SPHERE: return new THREE.SphereGeometry(a, 20, 14);
    case GEOM.BOX: return new THREE.BoxGeometry(2 * a, 2 * b, 2 * c);
    case GEOM.CAPSULE: geometry = new THREE.CapsuleGeometry(a, 2 * b, 6, 16); break;
    case GEOM.CYLINDER: geometry = new THREE.CylinderGeometry(a, a, 2 * b, 20); break;
    case GEOM.CONVEX_MESH: {
      const points = [];
      for (let i = 0; i < g.mesh.length; i += 3) points.push(new THREE.Vector3(g.mesh[i], g.mesh[i + 1], g.mesh[i + 2]));
      return new ConvexGeometry(points);
    }
    default: fail('unknown geometry type ' + g.type);
  }
  geometry.rotateX(Math.PI / 2);  // three.js capsules and cylinders run along y, ours along z
  return geometry;
}

// One body of geoms; `ghost` makes it translucent.
function makeBody(geoms, color, ghost) {
  const group = new THREE.Group();
  const material = new THREE.MeshLambertMaterial({ color, transparent: ghost, opacity: ghost ? 0.28 : 1, depthWrite: !ghost });
  for (const g of geoms) {
    const mesh = new THREE.Mesh(geometryOf(g), material);
    mesh.position.set(...g.pos);
    mesh.quaternion.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);
    group.add(mesh);
  }
  return group;
}

// A sequence on screen: achieved hand and object, and their ghosts, offset along x.
class Shown {
  constructor(sequence, offset) {
    this.s = sequence;
    this.root = new THREE.Group();
    this.root.position.x = offset;
    this.run = data.runs[sequence.run];
    this.hand = this.run.hand_bodies.map((geoms) => makeBody(geoms, 0x3b5b92, false));
    this.ghost = this.run.hand_bodies.map((geoms) => makeBody(geoms, 0x2e9b5f, true));
    this.object = makeBody(sequence.object_geoms, 0xd9822b, false);
    this.objectGhost = makeBody(sequence.object_geoms, 0x2e9b5f, true);
    for (const b of [...this.hand, ...this.ghost, this.object, this.objectGhost]) this.root.add(b);
    scene.add(this.root);
  }
  dispose() { scene.remove(this.root); }
  frames() { return this.s.frames; }
  show(t) {
    t = Math.min(t, this.s.frames - 1);
    const place = (body, poses, i) => {
      body.position.set(poses[7 * i], poses[7 * i + 1], poses[7 * i + 2]);
      body.quaternion.set(poses[7 * i + 4], poses[7 * i + 5], poses[7 * i + 6], poses[7 * i + 3]);
    };
    const B = this.run.hand_bodies.length;
    for (let b = 0; b < B; ++b) {
      place(this.hand[b], this.s.achieved.bodies, t * B + b);
      place(this.ghost[b], this.s.reference.bodies, t * B + b);
    }
    place(this.object, this.s.achieved.object, t);
    place(this.objectGhost, this.s.reference.object, t);
  }
}

// --- UI ----------------------------------------------------------------------------------------
const first = $('sequence'), second = $('beside');
data.sequences.forEach((s, i) => {
  const run = data.runs.length > 1 ? `${data.runs[s.run].controller}: ` : '';
  const label = `${run}${s.name} (${s.split}${s.success ? ', success' : ''})`;
  first.add(new Option(label, i));
  second.add(new Option(label, i));
});
let shown = [];
let frame = 0, playing = true, last = performance.now(), clock = 0;
// viewer.html#sequence=NAME (the report's links) opens on that sequence.
if (location.hash.startsWith('#sequence=')) {
  const name = decodeURIComponent(location.hash.slice(10));
  const i = data.sequences.findIndex((s) => s.name === name);
  if (i < 0) fail(`sequence ${name} is not in this viewer (dextrack view RUN_DIR --sequences ${name})`);
  first.value = i;
}

function select() {
  for (const s of shown) s.dispose();
  shown = [new Shown(data.sequences[+first.value], 0)];
  document.title = `dextrack viewer: ${data.sequences[+first.value].name}`;
  if (second.value !== '') shown.push(new Shown(data.sequences[+second.value], 0.45));
  const T = Math.max(...shown.map((s) => s.frames()));
  $('timeline').max = T - 1;
  frame = Math.min(frame, T - 1);
  const center = new THREE.Vector3(shown.length > 1 ? 0.22 : 0, 0, data.table_height + 0.08);
  camera.position.set(center.x + 0.55, center.y - 0.75, center.z + 0.45);
  camera.lookAt(center);
  controls.target.copy(center);
  controls.update();
  setFrame(frame);
}

// --- the per-frame error plot: object position error (cm, solid) and rotation error (deg / 10,
// dashed) of each shown sequence, the current frame as a vertical line ---------------------------
const plot = $('plot');
const COLORS = ['#3b5b92', '#c0392b'];
function drawPlot() {
  const w = (plot.width = plot.clientWidth || 960), h = plot.height;
  const g = plot.getContext('2d');
  g.fillStyle = '#fafaf7';
  g.fillRect(0, 0, w, h);
  const T = +$('timeline').max + 1;
  let top = 1;
  for (const s of shown) for (let i = 0; i < s.s.frames; ++i) top = Math.max(top, s.s.errors.object_cm[i], s.s.errors.rotation_deg[i] / 10);
  const x = (t) => 40 + (w - 50) * t / Math.max(1, T - 1), y = (v) => h - 14 - (h - 22) * v / top;
  g.strokeStyle = '#bbb';
  g.beginPath(); g.moveTo(40, y(0)); g.lineTo(w - 10, y(0)); g.stroke();
  g.fillStyle = '#666';
  g.font = '10px sans-serif';
  g.fillText(`${top.toFixed(0)} cm`, 2, y(top) + 8);
  g.fillText('0', 28, y(0));
  g.fillText('object cm (solid), rotation deg/10 (dashed)', 48, 10);
  shown.forEach((s, k) => {
    for (const [series, scale, dash] of [[s.s.errors.object_cm, 1, []], [s.s.errors.rotation_deg, 0.1, [4, 3]]]) {
      g.strokeStyle = COLORS[k % COLORS.length];
      g.setLineDash(dash);
      g.beginPath();
      for (let i = 0; i < s.s.frames; ++i) (i ? g.lineTo : g.moveTo).call(g, x(i), y(series[i] * scale));
      g.stroke();
    }
  });
  g.setLineDash([]);
  g.strokeStyle = '#222';
  g.beginPath(); g.moveTo(x(frame), 12); g.lineTo(x(frame), h - 14); g.stroke();
}
plot.onclick = (e) => {
  const w = plot.clientWidth || 960, T = +$('timeline').max + 1;
  setFrame(Math.max(0, Math.min(T - 1, Math.round((e.offsetX - 40) / (w - 50) * (T - 1)))));
};

function setFrame(t) {
  frame = t;
  $('timeline').value = t;
  for (const s of shown) s.show(t);
  const s = shown[0].s, i = Math.min(t, s.frames - 1), names = shown[0].run.fingertips;
  const tips = s.errors.fingertips_mm.slice(i * names.length, (i + 1) * names.length);
  $('readout').textContent =
    `frame ${t} / ${s.frames - 1}  (${(t / data.fps).toFixed(2)} s)   object ${s.errors.object_cm[i].toFixed(1)} cm, ` +
    `${s.errors.rotation_deg[i].toFixed(1)} deg   fingertips ` +
    tips.map((v, k) => `${names[k]} ${v.toFixed(0)} mm`).join(', ') + `   contacts ${s.contacts[i]}`;
  $('contacts-source').textContent = s.contacts_source;
  drawPlot();
  renderer.render(scene, camera);
}

function resize() {
  const w = view.clientWidth || 960, h = view.clientHeight || 600;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  renderer.render(scene, camera);
}

first.onchange = second.onchange = select;
$('timeline').oninput = (e) => setFrame(+e.target.value);
$('play').onclick = () => { playing = !playing; $('play').textContent = playing ? 'pause' : 'play'; };
window.addEventListener('resize', resize);
$('title').textContent = data.runs.map((r) => `${r.dir} — ${r.controller}, ${r.hand}`).join('; ');
select();
resize();

function tick(now) {
  const dt = (now - last) / 1000;
  last = now;
  if (playing) {
    clock += dt * data.fps * +$('speed').value;
    const step = Math.floor(clock);
    clock -= step;
    if (step > 0) setFrame((frame + step) % (+$('timeline').max + 1));
  }
  requestAnimationFrame(tick);
}

// --- self-test (viewer.html#selftest): the timeline moves the hand, and the picture changes ------
function pixels() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight, out = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, out);
  return out;
}
if (location.hash === '#selftest') {
  playing = false;
  const s = shown[0];
  setFrame(0);
  const before = pixels(), palm0 = s.hand[0].getWorldPosition(new THREE.Vector3());
  let distinct = 0;
  for (let i = 0; i < before.length; i += 4) if (before[i] !== before[0] || before[i + 1] !== before[1]) ++distinct;
  setFrame(s.frames() - 1);
  const after = pixels(), palm1 = s.hand[0].getWorldPosition(new THREE.Vector3());
  let changed = 0;
  for (let i = 0; i < before.length; ++i) if (before[i] !== after[i]) ++changed;
  const moved = palm0.distanceTo(palm1) * 1000;
  // Orbit: turning the camera about the target through the controls changes the picture.
  const offset = camera.position.clone().sub(controls.target).applyAxisAngle(new THREE.Vector3(0, 0, 1), 1.0);
  camera.position.copy(controls.target).add(offset);
  controls.update();
  const turned = pixels();
  let orbited = 0;
  for (let i = 0; i < after.length; ++i) if (after[i] !== turned[i]) ++orbited;
  // The plot is drawn: pixels other than its background.
  const p = plot.getContext('2d').getImageData(0, 0, plot.width, plot.height).data;
  let plotted = 0;
  for (let i = 0; i < p.length; i += 4) if (p[i] !== 0xfa || p[i + 1] !== 0xfa || p[i + 2] !== 0xf7) ++plotted;
  const ok = errors.length === 0 && moved > 1 && changed > 0 && distinct > 0 && orbited > 0 && plotted > 100;
  document.title = `SELFTEST ${ok ? 'PASS' : 'FAIL'} moved=${moved.toFixed(1)}mm changed=${changed} ` +
    `nonblank=${distinct} orbited=${orbited} plotted=${plotted} errors=${errors.length}${errors.length ? ': ' + errors.join(' | ') : ''}`;
} else {
  requestAnimationFrame(tick);
}
