// The metamorph workbench (the paper's §4 GUI, Fig. 9): open two models, pick corresponding vertices,
// run the morph with live progress, look at every stage and play the result. It talks to
// `metamorph serve` (engine/serve/server.hpp); the data-testid attributes are the automation contract
// of the README.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const el = (id) => document.getElementById(id);

// ---- server answers ---------------------------------------------------------------------------------

async function api(path, init) {
  const res = await fetch(path, init);
  const type = res.headers.get('Content-Type') || '';
  if (!res.ok) {
    const body = type.includes('json') ? await res.json() : { error: `HTTP ${res.status}` };
    throw new Error(body.error || `HTTP ${res.status}`);
  }
  if (type.includes('json')) return res.json();
  return res.arrayBuffer();
}

// mesh_blob (engine/serve/workbench.hpp): uint32 V, F, M; float32 positions; uint32 faces; uint32 map.
function parseMesh(buf) {
  const [nv, nf, nm] = new Uint32Array(buf, 0, 3);
  const positions = new Float32Array(buf, 12, 3 * nv);
  const faces = new Uint32Array(buf, 12 + 12 * nv, 3 * nf);
  const map = new Uint32Array(buf, 12 + 12 * nv + 12 * nf, nm);
  return { positions, faces, map };
}

function geometryOf(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(mesh.positions, 3));
  g.setIndex(new THREE.BufferAttribute(mesh.faces, 1));
  g.computeVertexNormals();
  g.computeBoundingSphere();
  return g;
}

// ---- a canvas with a scene, orbit controls and render-on-demand ------------------------------------

class View {
  constructor(canvas) {
    this.canvas = canvas;
    // preserveDrawingBuffer: the canvas can be read back (screenshots, the blank-canvas check).
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x30343c);
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 3);
    this.camera.add(sun);
    this.scene.add(this.camera);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => this.render());
    this.content = new THREE.Group();
    this.scene.add(this.content);
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }
  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }
  set(...objects) {
    this.content.clear();
    for (const o of objects) this.content.add(o);
    this.fit();
  }
  fit(box = new THREE.Box3().setFromObject(this.content)) {
    if (box.isEmpty()) return this.render();
    const sphere = box.getBoundingSphere(new THREE.Sphere());
    this.radius = sphere.radius;
    const half = THREE.MathUtils.degToRad(this.camera.fov / 2);
    const d = sphere.radius / Math.sin(Math.min(half, Math.atan(Math.tan(half) * this.camera.aspect)));
    this.camera.position.copy(sphere.center).add(new THREE.Vector3(0, 0, d));
    this.camera.near = d / 100;
    this.camera.far = d * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(sphere.center);
    this.controls.update();
    this.render();
  }
  render() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
    });
  }
}

// ---- numbered markers --------------------------------------------------------------------------------

const labelCache = new Map();
function label(text, color) {
  const key = text + color;
  if (!labelCache.has(key)) {
    const c = document.createElement('canvas');
    c.width = c.height = 64;
    const g = c.getContext('2d');
    g.fillStyle = color;
    g.beginPath();
    g.arc(32, 32, 30, 0, 2 * Math.PI);
    g.fill();
    g.fillStyle = '#000';
    g.font = 'bold 36px sans-serif';
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText(text, 32, 34);
    labelCache.set(key, new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
  }
  return new THREE.Sprite(labelCache.get(key));
}

// Marker i at position p, sized by r: a sphere on the surface and its number above it.
function marker(i, p, r, color) {
  const g = new THREE.Group();
  const dot = new THREE.Mesh(new THREE.SphereGeometry(r, 12, 8), new THREE.MeshBasicMaterial({ color }));
  dot.position.copy(p);
  const s = label(String(i), color);
  s.position.copy(p);
  s.scale.setScalar(5 * r);
  s.renderOrder = 10;
  g.add(dot, s);
  return g;
}

// ---- state --------------------------------------------------------------------------------------------

const sides = {
  source: { view: new View(el('source-view')), model: null, color: 0xd8b48a },
  target: { view: new View(el('target-view')), model: null, color: 0x8ab8d8 },
};
const stageView = new View(el('stage-view'));
const player = new View(el('player'));
let pairs = [];     // {name, source, target}: file vertex ids, null while not picked
let moving = null;  // {index, side}: the next pick on that side moves that pair's vertex
let job = null;     // {id, events}
let morph = null;   // {mesh, targets, duration}
let t = 0, playing = false, lastTime = 0;

function setStatus(text, error = false) {
  el('status').textContent = error ? `error: ${text}` : text;
  el('status').classList.toggle('error', error);
}

function fail(e) {
  setStatus(e.message || String(e), true);
}

// ---- models -------------------------------------------------------------------------------------------

async function showModel(side, info) {
  const s = sides[side];
  const mesh = parseMesh(await api(`/api/models/${info.id}/mesh`));
  const geometry = geometryOf(mesh);
  const object = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: s.color, roughness: 0.7 }));
  const fileToVertex = new Map();
  mesh.map.forEach((f, v) => fileToVertex.set(f, v));
  s.model = { info, mesh, object, fileToVertex, markers: new THREE.Group() };
  s.view.set(object, s.model.markers);
  const warn = info.warnings.length ? ` (${info.warnings.join('; ')})` : '';
  el(`${side}-info`).textContent = `${info.name}: ${info.vertices} vertices, ${info.faces} faces, valid${warn}`;
  el(`${side}-info`).classList.remove('error');
  pairs = pairs.filter((p) => p[side] === null || fileToVertex.has(p[side]));
  refreshPairs();
  el('run').disabled = !(sides.source.model && sides.target.model);
  el('run').title = el('run').disabled ? 'open two models first' : '';
  setStatus(el('run').disabled ? 'open the other model' : 'pick feature pairs (optional), then run');
}

async function openModel(side, request) {
  el(`${side}-info`).textContent = 'reading…';
  try {
    await showModel(side, await api(...request));
  } catch (e) {
    el(`${side}-info`).textContent = e.message;
    el(`${side}-info`).classList.add('error');
    fail(e);
  }
}

function uploadModel(side, file) {
  return openModel(side, [`/api/models?name=${encodeURIComponent(file.name)}`, { method: 'POST', body: file }]);
}

for (const side of ['source', 'target']) {
  el(`${side}-file`).addEventListener('change', (e) => e.target.files[0] && uploadModel(side, e.target.files[0]));
  const canvas = el(`${side}-view`);
  canvas.addEventListener('dragover', (e) => e.preventDefault());
  canvas.addEventListener('drop', (e) => {
    e.preventDefault();
    if (e.dataTransfer.files[0]) uploadModel(side, e.dataTransfer.files[0]);
  });
  el(`${side}-root`).addEventListener('change', (e) => {
    if (e.target.value)
      openModel(side, ['/api/models/open', { method: 'POST', body: JSON.stringify({ path: e.target.value }) }]);
  });
}

// Files under --root (two levels), offered in both sides' lists.
async function listRoot() {
  const info = await api('/api/info');
  if (!info.root) return;
  const files = [];
  const walk = async (dir, depth) => {
    const { entries } = await api(`/api/files?dir=${encodeURIComponent(dir)}`);
    for (const e of entries) {
      if (e.folder && depth < 2) await walk(e.path, depth + 1);
      else if (!e.folder && !e.name.endsWith('.json')) files.push(e.path);
    }
  };
  await walk('', 0);
  for (const side of ['source', 'target']) {
    const sel = el(`${side}-root`);
    for (const f of files) sel.add(new Option(f, f));
    sel.hidden = files.length === 0;
  }
}

// ---- picking ------------------------------------------------------------------------------------------

const raycaster = new THREE.Raycaster();

function pickVertex(side, event) {
  const s = sides[side];
  if (!s.model) return null;
  const rect = s.view.canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
                                -((event.clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, s.view.camera);
  const hit = raycaster.intersectObject(s.model.object)[0];
  if (!hit) return null;
  // The vertex of the hit face nearest the hit point.
  const pos = s.model.object.geometry.attributes.position;
  let best = null, bestD = Infinity;
  for (const v of [hit.face.a, hit.face.b, hit.face.c]) {
    const d = new THREE.Vector3().fromBufferAttribute(pos, v).distanceToSquared(hit.point);
    if (d < bestD) [best, bestD] = [v, d];
  }
  return s.model.mesh.map[best];
}

function pick(side, fileId) {
  const other = side === 'source' ? 'target' : 'source';
  if (moving && moving.side === side) {
    pairs[moving.index][side] = fileId;
    moving = null;
  } else {
    const open = pairs.findIndex((p) => p[side] === null || p[other] === null);
    if (open >= 0 && pairs[open][side] === null) pairs[open][side] = fileId;      // completes it
    else if (open >= 0) pairs[open][side] = fileId;                                // re-picks its first side
    else pairs.push({ name: `feature ${pairs.length + 1}`, [side]: fileId, [other]: null });
  }
  refreshPairs();
}

for (const side of ['source', 'target']) {
  const canvas = sides[side].view.canvas;
  let down = null;
  canvas.addEventListener('pointerdown', (e) => (down = [e.clientX, e.clientY]));
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag orbits
    const v = pickVertex(side, e);
    if (v !== null) pick(side, v);
  });
}

// ---- the pair list ------------------------------------------------------------------------------------

function complete() {
  return pairs.filter((p) => p.source !== null && p.target !== null);
}

function featuresJson() {
  return {
    source: sides.source.model?.info.name,
    target: sides.target.model?.info.name,
    pairs: complete().map((p) => ({ name: p.name, source: p.source, target: p.target })),
  };
}

function refreshMarkers() {
  for (const side of ['source', 'target']) {
    const m = sides[side].model;
    if (!m) continue;
    m.markers.clear();
    const r = m.object.geometry.boundingSphere.radius * 0.02;
    const pos = m.object.geometry.attributes.position;
    pairs.forEach((p, i) => {
      if (p[side] === null || !m.fileToVertex.has(p[side])) return;
      const at = new THREE.Vector3().fromBufferAttribute(pos, m.fileToVertex.get(p[side]));
      const incomplete = p.source === null || p.target === null;
      m.markers.add(marker(i + 1, at, r, incomplete ? '#ffb347' : '#ff4d6d'));
    });
    sides[side].view.render();
  }
}

function refreshPairs() {
  const body = el('pairs').tBodies[0];
  body.replaceChildren();
  pairs.forEach((p, i) => {
    const row = body.insertRow();
    row.className = (p.source === null || p.target === null ? 'incomplete ' : '') +
                    (moving?.index === i ? 'moving' : '');
    row.insertCell().textContent = i + 1;
    const name = document.createElement('input');
    name.value = p.name;
    name.addEventListener('change', () => (p.name = name.value));
    row.insertCell().append(name);
    for (const side of ['source', 'target']) {
      const cell = row.insertCell();
      const b = document.createElement('button');
      b.textContent = p[side] === null ? 'pick…' : `v${p[side]}`;
      b.title = `move: click the new ${side} vertex`;
      b.dataset.side = side;
      b.addEventListener('click', () => {
        moving = { index: i, side };
        refreshPairs();
      });
      cell.append(b);
    }
    const del = document.createElement('button');
    del.textContent = '×';
    del.title = 'delete this pair';
    del.addEventListener('click', () => {
      pairs.splice(i, 1);
      moving = null;
      refreshPairs();
    });
    row.insertCell().append(del);
  });
  el('pair-count').textContent = complete().length;
  el('pick-hint').textContent = moving
    ? `Click the new ${moving.side} vertex of pair ${moving.index + 1}.`
    : 'Click a vertex on the source, then its partner on the target. Drag to orbit, double-click to frame.';
  refreshMarkers();
}

el('save-features').addEventListener('click', () => {
  const blob = new Blob([JSON.stringify(featuresJson(), null, 2) + '\n'], { type: 'application/json' });
  el('save-features').href = URL.createObjectURL(blob);
});

el('clear-pairs').addEventListener('click', () => {
  pairs = [];
  moving = null;
  refreshPairs();
});

// A feature side as a file vertex id: an index, or [x, y, z] snapped to the nearest vertex (as the CLI).
function featureVertex(side, value, where) {
  const m = sides[side].model;
  if (!m) throw new Error(`${where}: open the ${side} model first`);
  if (Number.isInteger(value)) {
    if (!m.fileToVertex.has(value)) throw new Error(`${where}: ${side} vertex ${value} is not in ${m.info.name}`);
    return value;
  }
  if (Array.isArray(value) && value.length === 3 && value.every(Number.isFinite)) {
    const P = m.mesh.positions;
    let best = 0, bestD = Infinity;
    for (let v = 0; v < P.length / 3; ++v) {
      const d = (P[3 * v] - value[0]) ** 2 + (P[3 * v + 1] - value[1]) ** 2 + (P[3 * v + 2] - value[2]) ** 2;
      if (d < bestD) [best, bestD] = [v, d];
    }
    return m.mesh.map[best];
  }
  throw new Error(`${where}: ${side} must be a vertex index or [x, y, z]`);
}

el('features-file').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (!file) return;
  try {
    let j;
    try {
      j = JSON.parse(await file.text());
    } catch (err) {
      throw new Error(`${file.name}: malformed JSON (${err.message})`);
    }
    if (!Array.isArray(j.pairs)) throw new Error(`${file.name}: no "pairs" array`);
    pairs = j.pairs.map((p, i) => ({
      name: p.name ?? `feature ${i + 1}`,
      source: featureVertex('source', p.source, `${file.name}: pair ${i + 1}`),
      target: featureVertex('target', p.target, `${file.name}: pair ${i + 1}`),
    }));
    moving = null;
    refreshPairs();
    setStatus(`${pairs.length} pairs loaded from ${file.name}`);
  } catch (err) {
    fail(err);
  }
  e.target.value = '';
});

// ---- running ------------------------------------------------------------------------------------------

el('run').addEventListener('click', async () => {
  try {
    const request = {
      source: sides.source.model.info.id,
      target: sides.target.model.info.id,
      frames: Number(el('frames').value),
      interpolation: el('interpolation').value,
    };
    if (complete().length) request.features = featuresJson();
    const { id } = await api('/api/jobs', { method: 'POST', body: JSON.stringify(request) });
    el('run').disabled = true;
    el('cancel').disabled = false;
    el('downloads').hidden = true;
    setStatus('running: queued');
    const events = new EventSource(`/api/jobs/${id}/events`);
    job = { id, events };
    events.onmessage = (m) => progress(id, JSON.parse(m.data));
  } catch (e) {
    fail(e);
  }
});

el('cancel').addEventListener('click', () => job && api(`/api/jobs/${job.id}/cancel`, { method: 'POST' }).catch(fail));

async function progress(id, st) {
  if (!job || job.id !== id) return;
  el('progress').value = st.fraction;
  if (st.state === 'running') return setStatus(`running: ${st.stage} (${Math.round(100 * st.fraction)}%)`);
  job.events.close();
  el('run').disabled = false;
  el('cancel').disabled = true;
  if (st.state === 'failed') return setStatus(st.error, true);
  if (st.state === 'cancelled') return setStatus('cancelled');
  setStatus('loading the results…');
  try {
    await loadResults(id);
    setStatus('ready');
  } catch (e) {
    fail(e);
  }
}

async function loadResults(id) {
  const files = `/api/jobs/${id}/files`;
  el('download-glb').href = `${files}/morph.glb`;
  el('download-report').href = `${files}/report.json`;
  el('download-frames').href = `${files}/frames.zip`;
  el('download-frames').hidden = Number(el('frames').value) === 0;
  el('downloads').hidden = false;
  stages.cache = {};
  stages.job = id;
  el('stage').disabled = false;
  await showStage();
  const gltf = await new GLTFLoader().parseAsync(await api(`${files}/morph.glb`), '');
  let mesh = null;
  gltf.scene.traverse((o) => (o.isMesh && o.morphTargetInfluences ? (mesh = o) : null));
  if (!mesh) throw new Error('morph.glb has no morph targets');
  mesh.material = new THREE.MeshStandardMaterial({ color: 0xc9c2b8, roughness: 0.6, side: THREE.DoubleSide });
  // The bounds of the key frames themselves (three.js adds every target's box to the base box, which
  // frames the morph far too loosely).
  const g = mesh.geometry, base = g.attributes.position, box = new THREE.Box3(), p = new THREE.Vector3();
  for (let i = 0; i < base.count; ++i) box.expandByPoint(p.fromBufferAttribute(base, i));
  for (const d of g.morphAttributes.position)
    for (let i = 0; i < base.count; ++i)
      box.expandByPoint(p.fromBufferAttribute(d, i).add(new THREE.Vector3().fromBufferAttribute(base, i)));
  g.boundingBox = box;
  g.boundingSphere = box.getBoundingSphere(new THREE.Sphere());
  morph = { mesh, targets: mesh.morphTargetInfluences.length, duration: gltf.animations[0]?.duration ?? 2 };
  player.set(gltf.scene);
  el('t').disabled = el('play-pause').disabled = false;
  setT(0);
}

// ---- stage views --------------------------------------------------------------------------------------

const stages = { job: null, cache: {} };

async function stageMesh(name) {
  if (!stages.cache[name]) stages.cache[name] = parseMesh(await api(`/api/jobs/${stages.job}/view/${name}`));
  return stages.cache[name];
}

async function showStage() {
  const which = el('stage').value;
  const objects = [];
  const side = async (name, key, color, offset) => {
    const m = await stageMesh(name);
    const g = geometryOf(m);
    const wire = which === 'morph';
    const group = new THREE.Group();
    group.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color, roughness: 0.8, flatShading: true,
                                                                 polygonOffset: wire, polygonOffsetFactor: 1,
                                                                 polygonOffsetUnits: 1 })));
    // The morph mesh's edges, translucent: where it is dense they darken the surface.
    if (wire)
      group.add(new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: 0x173d1a, wireframe: true, transparent: true,
                                                                 opacity: 0.35 })));
    // The features on the spheres (their vertices are the model's, in order).
    if (key && (which === 'unwarped' || which === 'sphere')) {
      const model = sides[key].model;
      complete().forEach((p, i) => {
        const v = model.fileToVertex.get(p[key]);
        const at = new THREE.Vector3().fromBufferAttribute(g.attributes.position, v);
        group.add(marker(i + 1, at, 0.025, '#ff4d6d'));
      });
    }
    const r = g.boundingSphere.radius;
    group.position.set(offset * r * 1.1 - g.boundingSphere.center.x, -g.boundingSphere.center.y, -g.boundingSphere.center.z);
    objects.push(group);
  };
  if (which === 'morph') {
    await side('morph', null, 0x9fd3a0, 0);
  } else {
    await side(`${which}_source`, 'source', sides.source.color, -1);
    await side(`${which}_target`, 'target', sides.target.color, 1);
  }
  stageView.set(...objects);
}

el('stage').addEventListener('change', () => showStage().catch(fail));

// ---- the player ---------------------------------------------------------------------------------------

// t in [0, 1]: K - 1 targets, key k at k / (K - 1); between keys k - 1 and k the weights blend them.
function setT(value) {
  t = Math.min(1, Math.max(0, value));
  el('t').value = t;
  el('t-value').textContent = `t = ${t.toFixed(3)}`;
  if (!morph) return;
  const w = morph.mesh.morphTargetInfluences;
  w.fill(0);
  const x = t * morph.targets;
  const k = Math.min(Math.floor(x), morph.targets - 1);
  const f = x - k;
  if (k >= 1) w[k - 1] = 1 - f;
  w[k] = f;
  player.render();
}

el('t').addEventListener('input', (e) => setT(Number(e.target.value)));

// A double click frames what a view shows; on the player, the shape at the current t.
for (const v of [sides.source.view, sides.target.view, stageView])
  v.canvas.addEventListener('dblclick', () => v.fit());
player.canvas.addEventListener('dblclick', () => {
  if (!morph) return;
  const { positions } = window.metamorph.morphedPositions();
  const box = new THREE.Box3();
  for (let i = 0; i < positions.length; i += 3) box.expandByPoint(new THREE.Vector3(positions[i], positions[i + 1], positions[i + 2]));
  player.fit(box.applyMatrix4(morph.mesh.matrixWorld));
});
el('play-pause').addEventListener('click', () => {
  playing = !playing;
  el('play-pause').textContent = playing ? 'pause' : 'play';
  lastTime = performance.now();
  if (playing) requestAnimationFrame(tick);
});

let direction = 1;
function tick(now) {
  if (!playing) return;
  const dt = (now - lastTime) / 1000;
  lastTime = now;
  let next = t + (direction * dt * Number(el('speed').value)) / morph.duration;
  if (next >= 1 || next <= 0) direction = -direction;  // ping-pong
  setT(next);
  requestAnimationFrame(tick);
}

// For tests and scripts: the player's positions at the current t, as the GPU computes them.
window.metamorph = {
  morphedPositions() {
    const g = morph.mesh.geometry, w = morph.mesh.morphTargetInfluences;
    const base = g.attributes.position, out = new Float64Array(base.count * 3);
    for (let i = 0; i < base.count; ++i)
      for (let c = 0; c < 3; ++c) {
        let x = base.getComponent(i, c);
        w.forEach((wk, k) => (x += wk * g.morphAttributes.position[k].getComponent(i, c)));
        out[3 * i + c] = x;
      }
    return { positions: out, matrix: morph.mesh.matrixWorld.elements };
  },
  pairs: () => pairs.map((p) => ({ ...p })),
  // Client coordinates of a file vertex of one side's model, as its view shows it.
  screenOf(side, fileId) {
    const s = sides[side], m = s.model;
    const p = new THREE.Vector3().fromBufferAttribute(m.object.geometry.attributes.position, m.fileToVertex.get(fileId));
    p.project(s.view.camera);
    const r = s.view.canvas.getBoundingClientRect();
    return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
  },
};

listRoot().catch(fail);
refreshPairs();
