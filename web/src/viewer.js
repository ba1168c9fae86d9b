// The interactive viewer of an `asperity report` page. esbuild bundles this file with three.js
// into one script that the C++ report writer (src/render/report.cpp) inlines into the page, so
// that the page opens from disk with no network and no server.
//
// The page carries two inline blocks written by the report writer:
//   #asperity-meta  JSON: the meshes, their fields (name, unit, range, statistics), the details
//                   of each run (parameters, statistics, timings) and the colour maps.
//   #asperity-data  base64 of one gzip stream; the sections named in the meta are byte ranges
//                   of the decompressed buffer, each stored "plane-shuffled" (all first bytes of
//                   the elements, then all second bytes, ...) because gzip compresses the
//                   slowly varying high bytes much better that way:
//                     positions  uint16 x 3 per vertex, quantized over the bounding box
//                     indices    zigzag deltas of the triangle corner stream, uint32
//                     fields     uint16 per vertex, quantized over [min, max] of the field
// When everything is drawn the page sets window.asperityReady = true (the browser test waits
// for it); a failure sets window.asperityError and shows the message.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);

function fail(error) {
  const message = error && error.message ? error.message : String(error);
  window.asperityError = message;
  const box = $('error');
  box.textContent = 'The report could not be shown: ' + message;
  box.hidden = false;
  console.error(error);
}
window.addEventListener('error', (e) => fail(e.error || e.message));
window.addEventListener('unhandledrejection', (e) => fail(e.reason));

async function decodePayload() {
  const text = $('asperity-data').textContent.trim();
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

// Undoes the plane shuffle of `count` elements of `size` bytes starting at `section.offset`.
function unshuffle(buffer, section, size) {
  const count = section.length / size;
  const out = new Uint8Array(section.length);
  const src = buffer.subarray(section.offset, section.offset + section.length);
  for (let b = 0; b < size; ++b) {
    const plane = src.subarray(b * count, (b + 1) * count);
    for (let i = 0; i < count; ++i) out[i * size + b] = plane[i];
  }
  return out.buffer;
}

function buildGeometry(buffer, mesh) {
  const q = new Uint16Array(unshuffle(buffer, mesh.positions, 2));
  const n = mesh.vertices;
  const lo = mesh.bbox_min;
  const hi = mesh.bbox_max;
  const centre = [0, 1, 2].map((k) => 0.5 * (lo[k] + hi[k]));
  const step = [0, 1, 2].map((k) => (hi[k] - lo[k]) / 65535);
  const positions = new Float32Array(3 * n);
  for (let i = 0; i < n; ++i)
    for (let k = 0; k < 3; ++k) positions[3 * i + k] = lo[k] + q[3 * i + k] * step[k] - centre[k];

  const zz = new Uint32Array(unshuffle(buffer, mesh.indices, 4));
  const index = new Uint32Array(zz.length);
  let previous = 0;
  for (let i = 0; i < zz.length; ++i) {
    const z = zz[i];
    const delta = (z >>> 1) ^ -(z & 1);
    previous = (previous + delta) | 0;
    index[i] = previous;
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeVertexNormals();
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
  geometry.computeBoundingSphere();
  return geometry;
}

function fieldValues(buffer, field) {
  const q = new Uint16Array(unshuffle(buffer, field.data, 2));
  const values = new Float32Array(q.length);
  const step = (field.max - field.min) / 65535;
  for (let i = 0; i < q.length; ++i) values[i] = field.min + q[i] * step;
  return values;
}

// The colour maps come as sRGB bytes (the same tables as the PNG pictures); three.js shades
// in linear light, so the vertex colours are converted once per table.
function linearTable(srgb) {
  const table = new Float32Array(srgb.length);
  for (let i = 0; i < srgb.length; ++i) {
    const c = srgb[i] / 255;
    table[i] = c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
  }
  return table;
}

function format(v) {
  if (typeof v !== 'number') return String(v);
  if (!isFinite(v)) return String(v);
  if (v === 0) return '0';
  if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(3);
  return Number(v.toPrecision(4)).toString();
}

// A nested JSON object as rows "a.b.c | value".
function detailRows(object, prefix, rows) {
  for (const [key, value] of Object.entries(object)) {
    const name = prefix ? prefix + '.' + key : key;
    if (value !== null && typeof value === 'object' && !Array.isArray(value))
      detailRows(value, name, rows);
    else rows.push([name, Array.isArray(value) ? value.map(format).join(', ') : format(value)]);
  }
  return rows;
}

function fillTable(table, rows) {
  table.replaceChildren();
  for (const [k, v] of rows) {
    const tr = table.insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = v;
  }
}

function setOptions(select, names, keep) {
  select.replaceChildren(...names.map((n) => new Option(n, n)));
  if (names.includes(keep)) select.value = keep;
  select.parentElement.hidden = names.length < 2 && select.dataset.hideSingle === '1';
}

async function main() {
  const meta = JSON.parse($('asperity-meta').textContent);
  const buffer = await decodePayload();
  const tables = {};
  for (const [name, srgb] of Object.entries(meta.colormaps)) tables[name] = linearTable(srgb);

  const viewport = $('viewport');
  const canvas = $('view');
  let renderer = null;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    throw new Error('WebGL is not available in this browser (' + e.message + ')');
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xffffff, 1);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(30, 1, 0.001, 1000);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a8a, 1.6));
  const light = new THREE.DirectionalLight(0xffffff, 1.8);
  light.position.set(0.4, 0.6, 1);
  camera.add(light);
  scene.add(camera);
  const material = new THREE.MeshPhongMaterial({
    vertexColors: true,
    shininess: 30,
    specular: 0x1a1a1a,
    side: THREE.DoubleSide,
  });
  const controls = new OrbitControls(camera, canvas);
  controls.enableDamping = false;

  const state = { mesh: null, object: null, values: null, field: null, radius: 1 };
  const cache = new Map(); // mesh index -> geometry, field name -> values

  function draw() {
    renderer.render(scene, camera);
  }
  controls.addEventListener('change', draw);

  function resize() {
    const w = Math.max(1, viewport.clientWidth);
    const h = Math.max(1, viewport.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    draw();
  }
  new ResizeObserver(resize).observe(viewport);

  const directions = {
    front: [[0, 0, 1], [0, 1, 0]],
    back: [[0, 0, -1], [0, 1, 0]],
    left: [[-1, 0, 0], [0, 1, 0]],
    right: [[1, 0, 0], [0, 1, 0]],
    top: [[0, 1, 0], [0, 0, -1]],
    iso: [[1, 1, 1], [0, 1, 0]],
  };
  function look(view) {
    const [toward, up] = directions[view];
    const d = new THREE.Vector3(...toward).normalize();
    const distance = state.radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.08;
    camera.up.set(...up);
    camera.position.copy(d.multiplyScalar(distance));
    camera.near = distance / 100;
    camera.far = distance * 10;
    camera.updateProjectionMatrix();
    controls.target.set(0, 0, 0);
    controls.update();
    draw();
  }
  for (const view of Object.keys(directions)) {
    const b = document.createElement('button');
    b.textContent = view;
    b.addEventListener('click', () => look(view));
    $('views').append(b);
  }

  // Field names like "roughness_0.02" group into one field with a choice of eps.
  function groups(mesh) {
    const out = new Map();
    for (const f of mesh.fields) {
      const base = f.scale === null ? f.name : f.base;
      if (!out.has(base)) out.set(base, []);
      out.get(base).push(f);
    }
    return out;
  }

  function currentRange() {
    const f = state.field;
    if ($('range-mode').value === 'auto') return [f.auto_low, f.auto_high];
    if ($('range-mode').value === 'full') return [f.min, f.max];
    const lo = parseFloat($('range-low').value);
    const hi = parseFloat($('range-high').value);
    return isFinite(lo) && isFinite(hi) && lo < hi ? [lo, hi] : [f.auto_low, f.auto_high];
  }

  function recolour() {
    const [lo, hi] = currentRange();
    const table = tables[$('colormap').value];
    const levels = table.length / 3;
    const colours = state.object.geometry.getAttribute('color');
    const c = colours.array;
    const v = state.values;
    const scale = hi > lo ? (levels - 1) / (hi - lo) : 0;
    for (let i = 0; i < v.length; ++i) {
      let t = Math.round((v[i] - lo) * scale);
      t = t < 0 ? 0 : t >= levels ? levels - 1 : t;
      c[3 * i] = table[3 * t];
      c[3 * i + 1] = table[3 * t + 1];
      c[3 * i + 2] = table[3 * t + 2];
    }
    colours.needsUpdate = true;
    drawColourBar(lo, hi, meta.colormaps[$('colormap').value]);
    drawHistogram(lo, hi, meta.colormaps[$('colormap').value]);
    draw();
  }

  function drawColourBar(lo, hi, srgb) {
    const bar = $('colourbar');
    const g = bar.getContext('2d');
    const levels = srgb.length / 3;
    for (let x = 0; x < bar.width; ++x) {
      const t = Math.round((x / (bar.width - 1)) * (levels - 1));
      g.fillStyle = `rgb(${srgb[3 * t]},${srgb[3 * t + 1]},${srgb[3 * t + 2]})`;
      g.fillRect(x, 0, 1, bar.height);
    }
    const unit = state.field.unit ? ' ' + state.field.unit : '';
    $('bar-low').textContent = format(lo);
    $('bar-mid').textContent = format(0.5 * (lo + hi));
    $('bar-high').textContent = format(hi) + unit;
  }

  function drawHistogram(lo, hi, srgb) {
    const canvas2 = $('histogram');
    const g = canvas2.getContext('2d');
    const bins = 60;
    const counts = new Float64Array(bins);
    let below = 0;
    let above = 0;
    const v = state.values;
    const width = (hi - lo) / bins;
    for (let i = 0; i < v.length; ++i) {
      if (v[i] < lo) ++below;
      else if (v[i] > hi) ++above;
      else counts[Math.min(bins - 1, Math.floor((v[i] - lo) / width))] += 1;
    }
    const log = $('histogram-log').checked;
    const tr = (c) => (log ? Math.log10(1 + c) : c);
    const top = Math.max(1, ...Array.from(counts, tr));
    g.clearRect(0, 0, canvas2.width, canvas2.height);
    const levels = srgb.length / 3;
    const bw = canvas2.width / bins;
    for (let b = 0; b < bins; ++b) {
      const t = Math.round(((b + 0.5) / bins) * (levels - 1));
      g.fillStyle = `rgb(${srgb[3 * t]},${srgb[3 * t + 1]},${srgb[3 * t + 2]})`;
      const h = (tr(counts[b]) / top) * (canvas2.height - 2);
      g.fillRect(b * bw, canvas2.height - h, Math.max(1, bw - 1), h);
    }
    $('histogram-note').textContent =
      `${bins} bins over [${format(lo)}, ${format(hi)}]` +
      (below ? `; ${below} below` : '') +
      (above ? `; ${above} above` : '') +
      ` (${v.length} vertices)`;
  }

  function showField() {
    const mesh = state.mesh;
    const grouped = groups(mesh);
    const list = grouped.get($('field').value) || [...grouped.values()][0];
    const f = list.length > 1 ? list.find((x) => String(x.scale) === $('scale').value) || list[0] : list[0];
    state.field = f;
    const key = meta.meshes.indexOf(mesh) + '/' + f.name;
    if (!cache.has(key)) cache.set(key, fieldValues(buffer, f));
    state.values = cache.get(key);
    if ($('range-mode').value !== 'custom') {
      const [lo, hi] = currentRange();
      $('range-low').value = format(lo);
      $('range-high').value = format(hi);
    }
    fillTable($('stats'), Object.entries(f.statistics).map(([k, v]) => [k, format(v)]));
    $('field-caption').textContent =
      f.name + (f.unit ? ' (' + f.unit + ')' : '') + (f.scale !== null ? ', \u03b5 = ' + f.scale + ' L' : '');
    recolour();
  }

  function showScales() {
    const grouped = groups(state.mesh);
    const list = grouped.get($('field').value) || [];
    const scales = list.filter((f) => f.scale !== null).map((f) => String(f.scale));
    setOptions($('scale'), scales, $('scale').value);
    $('scale').parentElement.hidden = scales.length < 2;
    showField();
  }

  function showMesh(index) {
    const mesh = meta.meshes[index];
    state.mesh = mesh;
    if (!cache.has(index)) cache.set(index, buildGeometry(buffer, mesh));
    const geometry = cache.get(index);
    if (state.object) scene.remove(state.object);
    state.object = new THREE.Mesh(geometry, material);
    scene.add(state.object);
    state.radius = geometry.boundingSphere.radius || 1;
    setOptions($('field'), [...groups(mesh).keys()], $('field').value);
    fillTable($('mesh-info'), [
      ['file', mesh.name],
      ['vertices', String(mesh.vertices)],
      ['faces', String(mesh.faces)],
      ['L (largest bounding-box side)', format(mesh.L)],
    ]);
    let rows = [];
    if (mesh.details) {
      try {
        rows = detailRows(JSON.parse(mesh.details), '', []);
      } catch (e) {
        rows = [['(the run\'s JSON could not be read)', e.message]];
      }
    }
    fillTable($('details'), rows);
    $('details-box').hidden = !mesh.details;
    look('front');
    showScales();
  }

  setOptions($('mesh'), meta.meshes.map((m) => m.name), null);
  $('mesh').parentElement.hidden = meta.meshes.length < 2;
  setOptions($('colormap'), Object.keys(meta.colormaps), meta.colormap);
  $('mesh').addEventListener('change', () => showMesh($('mesh').selectedIndex));
  $('field').addEventListener('change', showScales);
  $('scale').addEventListener('change', showField);
  $('colormap').addEventListener('change', recolour);
  $('histogram-log').addEventListener('change', recolour);
  $('range-mode').addEventListener('change', () => {
    $('range-custom').hidden = $('range-mode').value !== 'custom';
    showField();
  });
  for (const id of ['range-low', 'range-high']) $(id).addEventListener('change', recolour);

  showMesh(0);
  resize();
  // Ready once a frame with the mesh has been drawn.
  requestAnimationFrame(() => {
    draw();
    window.asperityReady = true;
    document.documentElement.dataset.ready = '1';
  });
}

main().catch(fail);
