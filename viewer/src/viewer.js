// pgcad model viewer: the three.js scene, shared by the page (main.js) and the
// notebook widget (widget.js).  See main.js for the configuration and the metadata
// contract.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

export const MATERIAL = 'material';
const NONE = '(none)';
const PALETTE = [
  '#4e79a7', '#f28e2b', '#e15759', '#76b7b2', '#59a14f', '#edc948', '#b07aa1',
  '#ff9da7', '#9c755f', '#bab0ac', '#1f77b4', '#ff7f0e', '#2ca02c', '#d62728',
  '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf',
];
const NONE_COLOR = '#d0d0d0';
const LEGEND_MAX = 24;

/** The page's own layout: the viewer fills the window. */
export const PAGE_CSS = `
html, body { margin: 0; padding: 0; height: 100%; overflow: hidden; }
#pgcad-root { position: fixed; inset: 0; }
`;

/** Inside a notebook widget (a shadow root): the viewer fills its box. */
export const WIDGET_CSS = `
:host { display: block; }
#pgcad-root { position: relative; width: 100%; overflow: hidden; border: 1px solid #ccc;
  border-radius: 4px; box-sizing: border-box; }
`;

/** The panels, the same in the page and in the widget (ids are per page or shadow root). */
export const CSS = `
#pgcad-root { font: 13px/1.35 system-ui, sans-serif; color: #222; }
#pgcad-root canvas { display: block; width: 100%; height: 100%; outline: none; }
.pgcad-panel { position: absolute; background: rgba(255,255,255,0.92); border: 1px solid #ccc;
  border-radius: 6px; padding: 8px 10px; box-shadow: 0 1px 4px rgba(0,0,0,0.15);
  max-height: calc(100% - 40px); overflow: auto; }
#pgcad-controls { top: 10px; left: 10px; max-width: 260px; }
#pgcad-info { top: 10px; right: 10px; width: 280px; }
#pgcad-legend { bottom: 10px; left: 10px; max-width: 300px; max-height: 45%; }
#pgcad-status { position: absolute; bottom: 10px; right: 10px; color: #555; font-size: 12px; }
.pgcad-panel h3 { margin: 0 0 6px; font-size: 13px; }
.pgcad-label { border-top: 1px solid #ddd; padding-top: 4px; margin-top: 4px; }
.pgcad-label table { border-collapse: collapse; width: 100%; table-layout: fixed; }
.pgcad-label col.k { width: 40%; }
.pgcad-label td { padding: 1px 4px; vertical-align: top; word-break: break-all; }
.pgcad-label td.k { color: #555; white-space: nowrap; word-break: normal; }
.pgcad-swatch { display: inline-block; width: 12px; height: 12px; border: 1px solid #888;
  margin-right: 6px; vertical-align: -2px; }
.pgcad-hidden { display: none !important; }
.pgcad-error { color: #b00020; }
`;

/** The configuration's defaults (see main.js). */
export const DEFAULTS = Object.freeze({
  modelUrl: null, modelBase64: null, modelBuffer: null, camera: null, colorBy: MATERIAL,
  ui: true, background: '#eef0f3', environment: 'auto', batch: 'auto', embedded: false,
});

/** window.PGCAD_CONFIG over the defaults, overridden by the page's query parameters. */
export function readConfig() {
  const cfg = Object.assign({}, DEFAULTS, window.PGCAD_CONFIG || {});
  const q = new URLSearchParams(window.location.search);
  if (q.has('model')) cfg.modelUrl = q.get('model');
  if (q.has('colorBy')) cfg.colorBy = q.get('colorBy');
  if (q.has('ui')) cfg.ui = !['0', 'false', 'no'].includes(q.get('ui'));
  if (q.has('background')) cfg.background = q.get('background');
  if (q.has('environment')) cfg.environment = q.get('environment');
  if (q.has('batch')) cfg.batch = q.get('batch');
  if (q.has('camera')) {
    const [azimuth, elevation, distance] = q.get('camera').split(',').map(Number);
    cfg.camera = { azimuth, elevation, distance };
  }
  return cfg;
}

/** Record the time of a startup step in window.pgcadTimings (ms since navigation). */
export function mark(name) {
  (window.pgcadTimings = window.pgcadTimings || []).push([name, Math.round(performance.now())]);
}

export function el(tag, attrs = {}, text = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== null) e.textContent = text;
  return e;
}

function formatValue(v) {
  if (typeof v === 'string') return v;
  return JSON.stringify(v);
}

function base64ToArrayBuffer(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

/**
 * A merged mesh (pgcad.io.gltf.write(..., merge=True)) holds many shapes as features: its
 * node extras say {"pgcad": {"features": {count, propertyTable, id, type, labels}}}, each
 * corner carries its feature id (_FEATURE_ID_0) and the EXT_structural_metadata property
 * table holds each feature's id, type and label list (JSON). Split such a node back into
 * one child per shape (userData.pgcad as for a node per shape), so that picking, colouring
 * and batching treat both layouts alike. The writer keeps a feature's triangles and
 * corners contiguous within a primitive, so each run of one feature id is one slice.
 * Nodes of GPU instances (extras {"pgcad": {"instances": {...}}}) join the same shapes:
 * each instance's _FEATURE_ID_0 names the feature it belongs to.
 */
async function expandFeatures(gltf) {
  const json = gltf.parser && gltf.parser.json;
  const meta = json && json.extensions && json.extensions.EXT_structural_metadata;
  const merged = [];
  const instanced = [];
  (gltf.scene || gltf.scenes[0]).traverse((o) => {
    const p = pgcadOf(o);
    if (p && p.features && typeof p.features === 'object') merged.push(o);
    const q = o.userData ? o.userData.pgcad : null;
    if (q && typeof q === 'object' && q.instances && typeof q.instances === 'object') {
      instanced.push(o);
    }
  });
  if ((!merged.length && !instanced.length) || !meta) return;
  const decoder = new TextDecoder();
  const view = async (i) => {
    const buf = await gltf.parser.getDependency('bufferView', i);
    return new Uint8Array(buf);
  };
  // the shapes of each property table: one group per feature, made on first use
  const tables = new Map();
  const tableOf = async (index, spec) => {
    if (tables.has(index)) return tables.get(index);
    const table = meta.propertyTables[index];
    const strings = async (name) => {
      const prop = table.properties[name];
      if (!prop) return new Array(table.count).fill('');
      const values = await view(prop.values);
      const raw = await view(prop.stringOffsets);
      const Offs = { UINT8: Uint8Array, UINT16: Uint16Array, UINT32: Uint32Array }[
        prop.stringOffsetType || 'UINT32'];
      const offs = new Offs(raw.buffer, raw.byteOffset, table.count + 1);
      const out = new Array(table.count);
      for (let i = 0; i < table.count; i++) out[i] = decoder.decode(values.subarray(offs[i], offs[i + 1]));
      return out;
    };
    const ids = await strings(spec.id || 'id');
    const types = await strings(spec.type || 'type');
    const labels = await strings(spec.labels || 'pgcad_labels');
    const groups = new Array(table.count);
    const groupOf = (f) => {
      if (!groups[f]) {
        let labs = [];
        try { labs = JSON.parse(labels[f] || '[]'); } catch (e) { labs = []; }
        const g = new THREE.Group();
        g.name = ids[f];
        g.userData.pgcad = { id: ids[f], type: types[f], labels: Array.isArray(labs) ? labs : [] };
        groups[f] = g;
      }
      return groups[f];
    };
    const t = { ids, groups, groupOf, holder: null };
    tables.set(index, t);
    return t;
  };
  for (const obj of merged) {
    const spec = obj.userData.pgcad.features;
    const t = await tableOf(spec.propertyTable || 0, spec);
    const { ids, groupOf } = t;
    // A one-primitive mesh node is loaded as the Mesh itself: hold the shapes in a group
    // put in its place.
    let holder = obj;
    if (obj.isMesh) {
      holder = new THREE.Group();
      holder.name = obj.name;
      holder.position.copy(obj.position);
      holder.quaternion.copy(obj.quaternion);
      holder.scale.copy(obj.scale);
      obj.parent.add(holder);
    }
    t.holder = t.holder || holder;
    const meshes = [];
    obj.traverse((o) => { if (o.isMesh) meshes.push(o); });
    for (const m of meshes) {
      const geo = m.geometry;
      const fid = geo.getAttribute('_feature_id_0');
      const index = geo.index;
      if (!fid || !index) continue;
      const idx = index.array;
      const names = Object.keys(geo.attributes).filter((k) => k !== '_feature_id_0');
      let t0 = 0;
      while (t0 < idx.length) {
        const f = fid.getX(idx[t0]);
        let t1 = t0 + 3;
        while (t1 < idx.length && fid.getX(idx[t1]) === f) t1 += 3;
        let v0 = Infinity;
        let v1 = -1;
        for (let t = t0; t < t1; t++) { v0 = Math.min(v0, idx[t]); v1 = Math.max(v1, idx[t]); }
        const sub = new THREE.BufferGeometry();
        for (const k of names) {
          const a = geo.attributes[k];
          const data = new a.array.constructor(a.count * a.itemSize === a.array.length
            ? a.array.subarray(v0 * a.itemSize, (v1 + 1) * a.itemSize)
            : Array.from({ length: (v1 + 1 - v0) * a.itemSize },
              (_, j) => a.getComponent(v0 + Math.floor(j / a.itemSize), j % a.itemSize)));
          sub.setAttribute(k, new THREE.BufferAttribute(data, a.itemSize, a.normalized));
        }
        const local = new (v1 - v0 < 65536 ? Uint16Array : Uint32Array)(t1 - t0);
        for (let t = t0; t < t1; t++) local[t - t0] = idx[t] - v0;
        sub.setIndex(new THREE.BufferAttribute(local, 1));
        const part = new THREE.Mesh(sub, m.material);
        if (m !== obj) {
          part.position.copy(m.position);
          part.quaternion.copy(m.quaternion);
          part.scale.copy(m.scale);
        }
        part.name = ids[f];
        groupOf(f).add(part);
        t0 = t1;
      }
      if (m !== obj) m.removeFromParent();
      geo.dispose();
    }
    delete obj.userData.pgcad;
    if (obj.isMesh) obj.removeFromParent();
  }
  // GPU instances (EXT_mesh_gpu_instancing with EXT_instance_features, the writer's
  // placed copies): each instance becomes a mesh of its feature's shape sharing the
  // prototype's geometry, so that picking, colouring and batching see it as any other
  // part (batching bakes them into a few draw calls, as for the rest of the model).
  for (const obj of instanced) {
    const spec = obj.userData.pgcad.instances;
    const imeshes = [];
    obj.traverse((o) => { if (o.isInstancedMesh) imeshes.push(o); });
    const fidOf = imeshes.length ? imeshes[0].geometry.getAttribute('_FEATURE_ID_0') : null;
    if (!fidOf) continue;  // no feature ids: left as drawn by three.js
    const t = await tableOf(spec.propertyTable || 0, spec);
    const parent = t.holder || obj.parent;
    obj.updateMatrix();
    const m4 = new THREE.Matrix4();
    for (const im of imeshes) {
      const src = im.geometry;
      const geo = new THREE.BufferGeometry();
      for (const k of Object.keys(src.attributes)) {
        if (!src.attributes[k].isInstancedBufferAttribute) geo.setAttribute(k, src.attributes[k]);
      }
      if (src.index) geo.setIndex(src.index);
      const base = obj === im ? obj.matrix : new THREE.Matrix4().multiplyMatrices(obj.matrix, im.matrix);
      for (let i = 0; i < im.count; i++) {
        im.getMatrixAt(i, m4);
        const part = new THREE.Mesh(geo, im.material);
        part.applyMatrix4(new THREE.Matrix4().multiplyMatrices(base, m4));
        const f = fidOf.getX(i);
        part.name = t.ids[f];
        t.groupOf(f).add(part);
      }
    }
    delete obj.userData.pgcad;
    obj.removeFromParent();
    t.parent = parent;
  }
  for (const t of tables.values()) {
    const holder = t.holder || t.parent;
    for (const g of t.groups) if (g) holder.add(g);
  }
}

/** The pgcad metadata of an object: its own, or null. */
function pgcadOf(obj) {
  const p = obj && obj.userData ? obj.userData.pgcad : undefined;
  // the scene's extras ({origin, crs}) are pgcad metadata too, but not a shape
  return p && typeof p === 'object' && ('id' in p || 'labels' in p || 'features' in p) ? p : null;
}

/** Walk up from `obj` to the first object carrying userData.pgcad. */
function shapeOf(obj) {
  for (let o = obj; o; o = o.parent) if (pgcadOf(o)) return o;
  return null;
}

function labelsOf(shape) {
  const p = pgcadOf(shape);
  return p && Array.isArray(p.labels) ? p.labels.filter((l) => l && typeof l === 'object') : [];
}

/** Value of key K for a shape: from the last of its labels that has K, else undefined. */
function ownValue(shape, key) {
  const labels = labelsOf(shape);
  for (let i = labels.length - 1; i >= 0; i--) {
    if (Object.prototype.hasOwnProperty.call(labels[i], key)) return formatValue(labels[i][key]);
  }
  return undefined;
}

/** Value of K for a mesh: its innermost shape having K (groups label their contents). */
function valueForMesh(mesh, key) {
  for (let s = shapeOf(mesh); s; s = shapeOf(s.parent)) {
    const v = ownValue(s, key);
    if (v !== undefined) return v;
  }
  return NONE;
}

function sortValues(values) {
  const nums = values.every((v) => v === NONE || (v !== '' && !Number.isNaN(Number(v))));
  return values.sort((a, b) => {
    if (a === NONE) return 1;
    if (b === NONE) return -1;
    return nums ? Number(a) - Number(b) : a.localeCompare(b);
  });
}

function paletteColor(i) {
  if (i < PALETTE.length) return new THREE.Color(PALETTE[i]);
  const c = new THREE.Color();
  c.setHSL(((i * 0.618033988749895) % 1 + 1) % 1, 0.55, 0.55);
  return c;
}

function isSoftwareGL(renderer) {
  const gl = renderer.getContext();
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  return /swiftshader|llvmpipe|software/i.test(name);
}

/**
 * A soft studio for image-based lighting: a sky-to-ground gradient and a few bright
 * panels, unlit materials only (RoomEnvironment's lit materials take seconds to
 * compile on SwiftShader, the software WebGL of headless renders).
 */
function studioEnvironment() {
  const scene = new THREE.Scene();
  const sky = new THREE.SphereGeometry(50, 32, 16);
  const pos = sky.attributes.position;
  const colors = new Float32Array(pos.count * 3);
  const top = new THREE.Color(1.0, 1.0, 1.0);
  const horizon = new THREE.Color(0.62, 0.64, 0.68);
  const ground = new THREE.Color(0.22, 0.22, 0.24);
  const c = new THREE.Color();
  for (let i = 0; i < pos.count; i++) {
    const t = pos.getY(i) / 50;
    if (t >= 0) c.lerpColors(horizon, top, Math.sqrt(t));
    else c.lerpColors(horizon, ground, Math.min(1, -t * 3));
    colors.set([c.r, c.g, c.b], i * 3);
  }
  sky.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  scene.add(new THREE.Mesh(sky, new THREE.MeshBasicMaterial({
    vertexColors: true, side: THREE.BackSide })));
  const panels = [
    [[0, 40, 0], 30, 4.0],      // overhead softbox
    [[30, 18, 25], 14, 3.0],    // key
    [[-32, 12, -20], 12, 1.5],  // fill
  ];
  for (const [[x, y, z], size, power] of panels) {
    const m = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
      new THREE.MeshBasicMaterial({ color: new THREE.Color(power, power, power),
        side: THREE.DoubleSide }));
    m.position.set(x, y, z);
    m.lookAt(0, 0, 0);
    scene.add(m);
  }
  return scene;
}

const BATCH_ATTRIBUTES = new Set(['position', 'normal', 'uv', 'uv1', 'uv2', 'color']);

/** Attribute signature of a mesh that can be merged into a batch, or null. */
function batchSignature(mesh) {
  if (!mesh.isMesh || mesh.isSkinnedMesh || mesh.isInstancedMesh || mesh.isBatchedMesh) return null;
  if (Array.isArray(mesh.material)) return null;
  const g = mesh.geometry;
  if (!g || !g.attributes.position || Object.keys(g.morphAttributes).length) return null;
  if (mesh.matrixWorld.determinant() <= 0) return null;
  const names = Object.keys(g.attributes).sort();
  if (!names.every((n) => BATCH_ATTRIBUTES.has(n))) return null;
  return names.map((n) => `${n}${g.attributes[n].itemSize}`).join(',');
}

/** Merge meshes (same attributes) into one geometry in world coordinates. */
function mergeMeshes(meshes) {
  const names = Object.keys(meshes[0].geometry.attributes);
  let vertices = 0;
  let indices = 0;
  for (const m of meshes) {
    const g = m.geometry;
    vertices += g.attributes.position.count;
    indices += g.index ? g.index.count : g.attributes.position.count;
  }
  const out = {};
  for (const n of names) {
    out[n] = new Float32Array(vertices * meshes[0].geometry.attributes[n].itemSize);
  }
  const index = new Uint32Array(indices);
  const v = new THREE.Vector3();
  const normalMatrix = new THREE.Matrix3();
  let vo = 0;
  let io = 0;
  for (const m of meshes) {
    const g = m.geometry;
    const count = g.attributes.position.count;
    normalMatrix.getNormalMatrix(m.matrixWorld);
    for (const n of names) {
      const a = g.attributes[n];
      const dst = out[n];
      const k = a.itemSize;
      for (let i = 0; i < count; i++) {
        if (n === 'position' || n === 'normal') {
          v.fromBufferAttribute(a, i);
          if (n === 'position') v.applyMatrix4(m.matrixWorld);
          else v.applyMatrix3(normalMatrix).normalize();
          dst[(vo + i) * 3] = v.x;
          dst[(vo + i) * 3 + 1] = v.y;
          dst[(vo + i) * 3 + 2] = v.z;
        } else {
          for (let c = 0; c < k; c++) dst[(vo + i) * k + c] = a.getComponent(i, c);
        }
      }
    }
    if (g.index) {
      for (let i = 0; i < g.index.count; i++) index[io + i] = g.index.getX(i) + vo;
      io += g.index.count;
    } else {
      for (let i = 0; i < count; i++) index[io + i] = vo + i;
      io += count;
    }
    vo += count;
  }
  const geometry = new THREE.BufferGeometry();
  for (const n of names) {
    geometry.setAttribute(n, new THREE.BufferAttribute(out[n], meshes[0].geometry.attributes[n].itemSize));
  }
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeBoundingSphere();
  return geometry;
}

/**
 * The viewer in `root` (an element sized by its container).  `cfg` as readConfig()
 * returns it; `cfg.embedded` (the notebook widget) follows the root's own size instead
 * of the window's and sets no window-wide state but the Escape key; dispose() frees it.
 */
export class Viewer {
  constructor(root, cfg) {
    this.cfg = cfg;
    this.root = root;
    this.model = null;
    this.shapes = [];
    this.meshes = [];
    this.originalMaterials = new Map();
    this.colorBy = MATERIAL;
    this.legend = [];
    this.selected = null;
    const unit = [];
    for (const x of [-1, 1]) for (const y of [-1, 1]) for (const z of [-1, 1]) {
      unit.push(new THREE.Vector3(x, y, z));
    }
    this.frame = { center: new THREE.Vector3(), radius: Math.sqrt(3), corners: unit };

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.toneMapping = THREE.NeutralToneMapping;
    root.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(cfg.background);
    mark('renderer');
    // Image-based lighting for PBR materials, except on software WebGL (SwiftShader:
    // headless renders), where the environment-mapped shaders take many seconds to
    // compile; there the lights alone shade the model.
    let envSize = cfg.environment === 'auto' ? (isSoftwareGL(this.renderer) ? 0 : 128)
      : Number(cfg.environment) || 0;
    if (cfg.environment === true) envSize = 128;
    this.hasEnvironment = envSize > 0;
    if (envSize > 0) {
      const pmrem = new THREE.PMREMGenerator(this.renderer);
      const studio = studioEnvironment();
      this.scene.environment = pmrem.fromScene(studio, 0.04, 0.1, 100,
        { size: envSize }).texture;
      studio.traverse((o) => { if (o.isMesh) { o.geometry.dispose(); o.material.dispose(); } });
      pmrem.dispose();
      this.scene.environmentIntensity = 0.5;
      mark('environment');
    }
    const env = this.hasEnvironment;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, env ? 0.4 : 1.5));
    this.sun = new THREE.DirectionalLight(0xffffff, env ? 1.3 : 1.4);
    this.fill = new THREE.DirectionalLight(0xdde6ff, env ? 0.25 : 0.6);
    this.scene.add(this.sun, this.sun.target, this.fill, this.fill.target);

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    this.raycaster = new THREE.Raycaster();
    this.selectionBox = null;

    this.buildUI();
    this.resize();
    this.onResize = () => this.resize();
    if (cfg.embedded && typeof ResizeObserver !== 'undefined') {
      this.resizeObserver = new ResizeObserver(this.onResize);
      this.resizeObserver.observe(root);
    } else {
      window.addEventListener('resize', this.onResize);
    }
    this.bindPicking();
  }

  /** Free the WebGL context and the listeners (the widget's view is removed). */
  dispose() {
    this.disposed = true;
    if (this.resizeObserver) this.resizeObserver.disconnect();
    window.removeEventListener('resize', this.onResize);
    window.removeEventListener('keydown', this.onKey);
    this.controls.dispose();
    if (this.model) {
      this.model.traverse((o) => { if (o.isMesh) o.geometry.dispose(); });
    }
    this.rebuildBatches(false);
    this.renderer.dispose();
    this.renderer.forceContextLoss();
    this.renderer.domElement.remove();
  }

  // ---- user interface -------------------------------------------------------------

  buildUI() {
    const ui = this.cfg.ui;
    const hide = ui ? '' : ' pgcad-hidden';
    this.controlsPanel = el('div', { id: 'pgcad-controls', class: 'pgcad-panel' + hide });
    const lab = el('label', { for: 'pgcad-colorby' }, 'Colour by ');
    this.select = el('select', { id: 'pgcad-colorby' });
    this.select.appendChild(el('option', { value: MATERIAL }, MATERIAL));
    this.select.addEventListener('change', () => this.setColorBy(this.select.value));
    this.resetButton = el('button', { id: 'pgcad-reset', type: 'button', title: 'Reset view' },
      'Reset view');
    this.resetButton.addEventListener('click', () => this.setCamera(this.cfg.camera));
    this.controlsPanel.append(lab, this.select, ' ', this.resetButton);

    this.info = el('div', { id: 'pgcad-info', class: 'pgcad-panel' + hide });
    this.info.appendChild(el('div', { class: 'pgcad-hint' }, 'Click a shape to see its labels.'));
    this.legendPanel = el('div', { id: 'pgcad-legend', class: 'pgcad-panel pgcad-hidden' });
    this.status = el('div', { id: 'pgcad-status', class: ui ? '' : 'pgcad-hidden' },
      'Loading…');
    this.root.append(this.controlsPanel, this.info, this.legendPanel, this.status);
  }

  setStatus(text, error = false) {
    this.status.textContent = text;
    this.status.classList.toggle('pgcad-error', error);
  }

  showInfo(shape) {
    const info = this.info;
    info.replaceChildren();
    if (!shape) {
      info.appendChild(el('div', { class: 'pgcad-hint' }, 'Click a shape to see its labels.'));
      return;
    }
    const p = pgcadOf(shape);
    const title = el('h3', {}, `${p.type || 'shape'} ${p.id !== undefined ? p.id : ''}`.trim());
    info.appendChild(title);
    if (shape.name) info.appendChild(el('div', { class: 'pgcad-name' }, shape.name));
    const labels = labelsOf(shape);
    if (labels.length === 0) info.appendChild(el('div', { class: 'pgcad-hint' }, 'No labels.'));
    labels.forEach((label, i) => {
      const box = el('div', { class: 'pgcad-label' });
      box.appendChild(el('div', { class: 'pgcad-hint' }, `label ${i + 1}`));
      const table = el('table');
      const cols = el('colgroup');
      cols.append(el('col', { class: 'k' }), el('col'));
      table.appendChild(cols);
      for (const [k, v] of Object.entries(label)) {
        const tr = el('tr');
        tr.append(el('td', { class: 'k' }, k), el('td', { class: 'v' }, formatValue(v)));
        table.appendChild(tr);
      }
      box.appendChild(table);
      info.appendChild(box);
    });
    // Enclosing shapes (e.g. the building a face belongs to), innermost first.
    const parents = [];
    for (let s = shapeOf(shape.parent); s; s = shapeOf(s.parent)) parents.push(s);
    if (parents.length) {
      const box = el('div', { class: 'pgcad-label pgcad-parents' });
      box.appendChild(el('div', { class: 'pgcad-hint' }, 'inside'));
      for (const s of parents) {
        const ps = pgcadOf(s);
        const row = el('div', {}, `${ps.type || 'shape'} ${ps.id ?? ''}`.trim());
        row.style.cursor = 'pointer';
        row.addEventListener('click', () => this.select_(s));
        box.appendChild(row);
      }
      info.appendChild(box);
    }
  }

  showLegend() {
    const panel = this.legendPanel;
    panel.replaceChildren();
    if (this.colorBy === MATERIAL || !this.cfg.ui) {
      panel.classList.add('pgcad-hidden');
      return;
    }
    panel.classList.remove('pgcad-hidden');
    panel.appendChild(el('h3', {}, this.colorBy));
    this.legend.slice(0, LEGEND_MAX).forEach(({ value, color, count }) => {
      const row = el('div', { class: 'pgcad-legend-row' });
      const sw = el('span', { class: 'pgcad-swatch' });
      sw.style.background = '#' + color.getHexString();
      row.append(sw, `${value} (${count})`);
      panel.appendChild(row);
    });
    if (this.legend.length > LEGEND_MAX) {
      panel.appendChild(el('div', { class: 'pgcad-hint' },
        `… ${this.legend.length - LEGEND_MAX} more values`));
    }
  }

  // ---- model ----------------------------------------------------------------------

  async load() {
    const loader = new GLTFLoader();
    let gltf;
    if (this.cfg.modelBuffer) {
      gltf = await loader.parseAsync(this.cfg.modelBuffer, '');
    } else if (this.cfg.modelBase64) {
      const data = base64ToArrayBuffer(this.cfg.modelBase64);
      gltf = await loader.parseAsync(data, '');
    } else if (this.cfg.modelUrl) {
      mark('fetch');
      const response = await fetch(this.cfg.modelUrl);
      if (!response.ok) throw new Error(`${this.cfg.modelUrl}: HTTP ${response.status}`);
      const data = await response.arrayBuffer();
      mark('fetched');
      const base = this.cfg.modelUrl.replace(/[^/]*$/, '');
      gltf = await loader.parseAsync(data, base);
    } else {
      throw new Error('no model given (set PGCAD_CONFIG.modelUrl or ?model=URL)');
    }
    mark('loaded');
    await expandFeatures(gltf);
    this.setModel(gltf.scene || gltf.scenes[0]);
  }

  setModel(model) {
    this.model = model;
    this.scene.add(model);
    model.updateMatrixWorld(true);
    this.shapes = [];
    this.meshes = [];
    model.traverse((o) => {
      if (pgcadOf(o)) this.shapes.push(o);
      if (o.isMesh) {
        this.meshes.push(o);
        this.originalMaterials.set(o, o.material);
      }
    });
    const keys = new Set();
    for (const s of this.shapes) for (const l of labelsOf(s)) for (const k of Object.keys(l)) {
      keys.add(k);
    }
    this.labelKeys = [...keys].sort();
    // Many meshes: draw merged batches (one per material) and pick on the hidden originals.
    const b = String(this.cfg.batch);
    this.batching = b === 'auto' ? this.meshes.length > 100 : ['1', 'true', 'yes'].includes(b);
    this.rebuildBatches();
    for (const k of this.labelKeys) this.select.appendChild(el('option', { value: k }, k));

    const box = new THREE.Box3().setFromObject(model);
    if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
    const center = box.getCenter(new THREE.Vector3());
    const corners = [];
    for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y]) {
      for (const z of [box.min.z, box.max.z]) corners.push(new THREE.Vector3(x, y, z).sub(center));
    }
    const radius = Math.max(box.getBoundingSphere(new THREE.Sphere()).radius, 1e-6);
    this.frame = { center, radius, corners };
    this.setCamera(this.cfg.camera);
    const n = this.shapes.length;
    this.setStatus(`${n} shape${n === 1 ? '' : 's'}, ${this.meshes.length} meshes`);
  }

  /** Distance along unit vector `dir` (centre to camera) at which the model's box fits. */
  fitDistance(dir) {
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const margin = 1.08;
    const tanV = Math.tan(fov / 2) / margin;
    const tanH = tanV * this.camera.aspect;
    const up = Math.abs(dir.y) > 0.999 ? new THREE.Vector3(0, 0, -1) : new THREE.Vector3(0, 1, 0);
    const right = new THREE.Vector3().crossVectors(up, dir).normalize();
    const camUp = new THREE.Vector3().crossVectors(dir, right);
    let d = 0;
    for (const p of this.frame.corners) {
      const depth = p.dot(dir);
      d = Math.max(d, Math.abs(p.dot(right)) / tanH + depth, Math.abs(p.dot(camUp)) / tanV + depth);
    }
    return Math.max(d, this.frame.radius * 0.1);
  }

  /** Place the camera: azimuth/elevation in degrees, distance as a factor of the framing. */
  setCamera(cam) {
    const c = Object.assign({ azimuth: 45, elevation: 30, distance: 1 }, cam || {});
    const az = THREE.MathUtils.degToRad(Number(c.azimuth));
    const elv = THREE.MathUtils.degToRad(Math.max(-89.9, Math.min(89.9, Number(c.elevation))));
    const { center, radius } = this.frame;
    const dir = new THREE.Vector3(Math.sin(az) * Math.cos(elv), Math.sin(elv),
      Math.cos(az) * Math.cos(elv));
    const d = this.fitDistance(dir) * (Number(c.distance) || 1);
    this.camera.position.copy(center).addScaledVector(dir, d);
    this.updateClipping();
    this.controls.target.copy(center);
    this.controls.maxDistance = (d + radius) * 10;
    this.controls.update();
    // Key light from above, over the viewer's left shoulder; a cool fill from behind.
    const sunDir = new THREE.Vector3(Math.sin(az - 0.45), 1.4, Math.cos(az - 0.45)).normalize();
    this.sun.position.copy(center).addScaledVector(sunDir, radius * 4);
    this.sun.target.position.copy(center);
    const fillDir = new THREE.Vector3(-Math.sin(az - 0.45), 0.5, -Math.cos(az - 0.45)).normalize();
    this.fill.position.copy(center).addScaledVector(fillDir, radius * 4);
    this.fill.target.position.copy(center);
    this.requestRender();
  }

  /** Near and far planes around the model for the camera's current distance. */
  updateClipping() {
    const { center, radius } = this.frame;
    const d = this.camera.position.distanceTo(center);
    const near = Math.max(d - radius * 1.5, d / 2000, radius / 1e5);
    const far = (d + radius) * 4;
    if (Math.abs(near - this.camera.near) > 1e-9 * near || Math.abs(far - this.camera.far) > 1e-9 * far) {
      this.camera.near = near;
      this.camera.far = far;
      this.camera.updateProjectionMatrix();
    }
  }

  /** Current camera as {azimuth, elevation, distance} (the inverse of setCamera). */
  getCamera() {
    const off = this.camera.position.clone().sub(this.controls.target);
    const d = off.length();
    return {
      azimuth: THREE.MathUtils.radToDeg(Math.atan2(off.x, off.z)),
      elevation: THREE.MathUtils.radToDeg(Math.asin(off.y / d)),
      distance: d / this.fitDistance(off.clone().normalize()),
    };
  }

  // ---- batches ------------------------------------------------------------------------

  rebuildBatches(build = true) {
    if (this.batchGroup) {
      this.scene.remove(this.batchGroup);
      this.batchGroup.traverse((o) => { if (o.isMesh) o.geometry.dispose(); });
      this.batchGroup = null;
    }
    if (!this.batching || !build) return;
    const groups = new Map();
    for (const m of this.meshes) {
      const sig = batchSignature(m);
      if (sig === null) continue;
      const key = `${m.material.uuid}|${sig}`;
      if (!groups.has(key)) groups.set(key, []);
      groups.get(key).push(m);
    }
    this.batchGroup = new THREE.Group();
    this.batchGroup.name = 'pgcad-batches';
    for (const meshes of groups.values()) {
      const batch = new THREE.Mesh(mergeMeshes(meshes), meshes[0].material);
      batch.userData.pgcadBatch = meshes.length;
      this.batchGroup.add(batch);
      for (const m of meshes) m.visible = false;
    }
    this.scene.add(this.batchGroup);
  }

  // ---- colour by label --------------------------------------------------------------

  setColorBy(key) {
    if (!key || (key !== MATERIAL && !this.labelKeys.includes(key))) key = MATERIAL;
    this.colorBy = key;
    this.select.value = key;
    if (key === MATERIAL) {
      for (const [mesh, mat] of this.originalMaterials) mesh.material = mat;
      this.legend = [];
    } else {
      const byMesh = this.meshes.map((m) => [m, valueForMesh(m, key)]);
      // Count shapes (a shape's meshes count once) for the legend.
      const seen = new Map();
      for (const [m, v] of byMesh) {
        if (!seen.has(v)) seen.set(v, new Set());
        seen.get(v).add(shapeOf(m) || m);
      }
      const counts = new Map([...seen].map(([v, set]) => [v, set.size]));
      const values = sortValues([...counts.keys()]);
      const mats = new Map();
      let i = 0;
      this.legend = values.map((value) => {
        const color = value === NONE ? new THREE.Color(NONE_COLOR) : paletteColor(i++);
        mats.set(value, new THREE.MeshStandardMaterial({
          color, roughness: 0.75, metalness: 0.0, side: THREE.DoubleSide,
        }));
        return { value, color, count: counts.get(value) };
      });
      for (const [m, v] of byMesh) m.material = mats.get(v);
    }
    this.rebuildBatches();
    this.showLegend();
    this.requestRender();
    return this.legend.map(({ value, color, count }) => (
      { value, color: '#' + color.getHexString(), count }));
  }

  // ---- picking --------------------------------------------------------------------

  bindPicking() {
    const canvas = this.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    canvas.addEventListener('pointerup', (e) => {
      if (!down) return;
      const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
      down = null;
      if (moved < 5 && e.button === 0) this.pickAt(e.clientX, e.clientY);
    });
    // Double-click a shape: orbit around it.  Escape: clear the selection.
    canvas.addEventListener('dblclick', (e) => {
      const hit = this.pickAt(e.clientX, e.clientY);
      if (hit && this.selected) this.focus(this.selected);
    });
    this.onKey = (e) => {
      if (e.key === 'Escape') this.select_(null);
    };
    window.addEventListener('keydown', this.onKey);
  }

  /** Pick the shape under client coordinates (x, y); shows it in the panel. */
  pickAt(x, y) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - rect.left) / rect.width) * 2 - 1,
      -((y - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hits = this.model ? this.raycaster.intersectObject(this.model, true) : [];
    let shape = null;
    for (const h of hits) {
      if (!h.object.visible && !this.batching) continue;
      shape = shapeOf(h.object);
      if (shape) break;
    }
    this.select_(shape);
    return shape ? this.describe(shape) : null;
  }

  /** Orbit around `shape`: move the target to its centre, keeping the view direction. */
  focus(shape) {
    const c = new THREE.Box3().setFromObject(shape).getCenter(new THREE.Vector3());
    const offset = this.camera.position.clone().sub(this.controls.target);
    this.controls.target.copy(c);
    this.camera.position.copy(c).add(offset);
    this.controls.update();
    this.requestRender();
  }

  select_(shape) {
    this.selected = shape;
    if (this.selectionBox) {
      this.scene.remove(this.selectionBox);
      this.selectionBox.dispose();
      this.selectionBox = null;
    }
    if (shape) {
      this.selectionBox = new THREE.BoxHelper(shape, 0xff00aa);
      this.scene.add(this.selectionBox);
    }
    this.showInfo(shape);
    this.requestRender();
  }

  describe(shape) {
    const p = pgcadOf(shape);
    return { id: p.id, type: p.type, labels: labelsOf(shape), name: shape.name };
  }

  /** Client coordinates of the centre of shape `id`'s bounding box (for tests/tools). */
  screenPositionOf(id) {
    const shape = this.shapes.find((s) => String(pgcadOf(s).id) === String(id));
    if (!shape) return null;
    const c = new THREE.Box3().setFromObject(shape).getCenter(new THREE.Vector3());
    c.project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + (c.x + 1) / 2 * rect.width, y: rect.top + (1 - c.y) / 2 * rect.height };
  }

  // ---- rendering ------------------------------------------------------------------

  resize() {
    const w = this.root.clientWidth || window.innerWidth;
    const h = this.root.clientHeight || window.innerHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    this.dirty = true;
    if (this.pending || this.disposed) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      if (this.dirty) this.render();
    });
  }

  render() {
    if (!this.rendered) { this.rendered = true; mark('first-frame'); }
    this.dirty = false;
    this.updateClipping();
    if (this.selectionBox) this.selectionBox.update();
    this.renderer.render(this.scene, this.camera);
    if (this.cfg.ui && this.model) {
      const c = this.getCamera();
      this.status.title = `camera: ${c.azimuth.toFixed(0)} ${c.elevation.toFixed(0)} `
        + `${c.distance.toFixed(2)} (pgcad render --camera)`;
    }
  }

  /** The canvas as a PNG data URL (drawn first if anything changed since the last frame). */
  snapshot() {
    if (this.dirty || !this.rendered) this.render();
    return this.renderer.domElement.toDataURL('image/png');
  }
}

export function nextFrame() {
  return new Promise((resolve) => requestAnimationFrame(() => resolve()));
}

/** The small API of a viewer, as window.pgcadViewer (page) or element.pgcadViewer (widget). */
export function viewerApi(viewer) {
  return {
    viewer,
    THREE,
    labelKeys: () => viewer.labelKeys || [],
    setColorBy: (key) => viewer.setColorBy(key),
    legend: () => viewer.legend.map(({ value, color, count }) => (
      { value, color: '#' + color.getHexString(), count })),
    setCamera: (cam) => viewer.setCamera(cam),
    getCamera: () => viewer.getCamera(),
    pickAt: (x, y) => viewer.pickAt(x, y),
    screenPositionOf: (id) => viewer.screenPositionOf(id),
    shapes: () => viewer.shapes.map((s) => viewer.describe(s)),
    snapshot: () => viewer.snapshot(),
  };
}

/** Load the model, colour it as configured and draw it; resolves once drawn. */
export async function loadAndDraw(viewer) {
  await viewer.load();
  const cfg = viewer.cfg;
  if (cfg.colorBy && cfg.colorBy !== MATERIAL) viewer.setColorBy(cfg.colorBy);
  mark('model');
  viewer.render();
  mark('rendered');
  await nextFrame();
  await nextFrame();
  mark('ready');
}
