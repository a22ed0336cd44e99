// The page of `vdbmarch view`: an orbit camera and the controls, sent to /render as query
// parameters (viewer/params.h). While the view moves the page asks for a reduced image
// (div=2) and, once it rests, for the full one. Every number is sent as JavaScript writes it
// (the shortest text that reads back as the same double), so the server renders exactly the
// camera shown here and the saved command reproduces it.
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const client = 'p' + Math.random().toString(36).slice(2, 10) + Date.now().toString(36);
// Requests in flight at most: the one rendering, the one queued behind it, and a newer one
// that takes the queued one's place (the server answers the replaced one at once).
const kMaxInFlight = 3;
const kPreviewDiv = 2;
const kRestMs = 120;

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const ctx = canvas.getContext('2d');

let info = null;
let home = null;  // the grid's default view
let view = null;  // {eye, lookat, up}
let sent = 0, shown = 0, inFlight = 0, frames = 0, previews = 0;
let wanted = null;  // the divisor of a frame not sent yet for lack of a free slot
let restTimer = null;
let shownDiv = 0;

function headers() {
  return token ? {'X-Vdbmarch-Token': token} : {};
}

// --- small vector maths --------------------------------------------------------------------
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) =>
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const len = (a) => Math.sqrt(dot(a, a));
const norm = (a) => mul(a, 1 / len(a));
// Rodrigues: v rotated by `angle` radians about the unit axis k.
function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1 - c)));
}
function axes() {
  const forward = norm(sub(view.lookat, view.eye));
  const right = norm(cross(forward, view.up));
  return {forward, right, up: cross(right, forward)};
}

// --- camera --------------------------------------------------------------------------------
function orbit(yaw, pitch) {
  const k = norm(view.up);
  let offset = rotate(sub(view.eye, view.lookat), k, yaw);
  const right = norm(cross(mul(offset, -1), k));
  const pitched = rotate(offset, right, pitch);
  // Never up to the up axis, where the camera's orientation is undefined.
  if (Math.abs(dot(norm(pitched), k)) < 0.995) offset = pitched;
  view.eye = add(view.lookat, offset);
}
function pan(dx, dy) {
  const a = axes();
  const dist = len(sub(view.eye, view.lookat));
  const perPixel = 2 * dist * Math.tan(fov() * Math.PI / 360) / canvas.clientWidth;
  const move = add(mul(a.right, -dx * perPixel), mul(a.up, dy * perPixel));
  view.eye = add(view.eye, move);
  view.lookat = add(view.lookat, move);
}
function zoom(factor) {
  const offset = sub(view.eye, view.lookat);
  const minDist = 1e-3 * len(sub(info.bounds[1], info.bounds[0]));
  view.eye = add(view.lookat, mul(offset, Math.max(factor, minDist / len(offset))));
}
// Looks at the centre along an axis (sign -1: from the negative side), from the same distance.
function lookAlong(axis, sign) {
  const dir = [0, 0, 0];
  dir[axis] = sign;
  const dist = len(sub(view.eye, view.lookat));
  if (Math.abs(dot(norm(view.up), dir)) > 0.99) view.up = axis === 2 ? [0, 1, 0] : [0, 0, 1];
  view.lookat = home.lookat.slice();
  view.eye = add(view.lookat, mul(dir, dist));
}
// W/S, A/D, Q/E: camera and point looked at step forward/back, left/right, down/up along the
// camera's axes, a tenth of the distance between them a press.
function move(key) {
  const a = axes();
  const step = 0.1 * len(sub(view.eye, view.lookat));
  const dir = {w: a.forward, s: mul(a.forward, -1), a: mul(a.right, -1), d: a.right,
               q: mul(a.up, -1), e: a.up}[key];
  view.eye = add(view.eye, mul(dir, step));
  view.lookat = add(view.lookat, mul(dir, step));
}
function fov() {
  return Number($('fov').value) || 44.8;
}

// --- requests ------------------------------------------------------------------------------
function query(div) {
  const q = new URLSearchParams();
  q.set('client', client);
  q.set('grid', $('grid').value);
  q.set('res', $('res').value);
  q.set('div', String(div));
  q.set('eye', view.eye.join(','));
  q.set('lookat', view.lookat.join(','));
  q.set('up', view.up.join(','));
  q.set('fov', $('fov').value);
  q.set('transfer', $('transfer').value);
  if ($('tflo').value !== '' || $('tfhi').value !== '') {
    const lo = $('tflo').value !== '' ? $('tflo').value : String(info.range[0]);
    const hi = $('tfhi').value !== '' ? $('tfhi').value : String(info.range[1]);
    q.set('tfrange', lo + ',' + hi);
  }
  q.set('density', $('density').value);
  q.set('filter', $('filter').value);
  q.set('shading', $('shading').value);
  if ($('mode').value !== 'auto') q.set('mode', $('mode').value);
  if ($('isovalue').value !== '') q.set('isovalue', $('isovalue').value);
  q.set('step', $('step').value);
  return q;
}

function showError(text) {
  $('error').textContent = text;
  $('error').hidden = !text;
}

function updateState() {
  const idle = inFlight === 0 && wanted === null && restTimer === null;
  canvas.dataset.state = idle && shownDiv === 1 ? 'idle' : 'busy';
}

function request(div) {
  if (!view) return;
  if (inFlight >= kMaxInFlight) {
    wanted = wanted === null ? div : Math.min(wanted, div);
    updateState();
    return;
  }
  const id = ++sent;
  const q = query(div);
  const camera = view.eye.join(',');
  const started = performance.now();
  inFlight++;
  updateState();
  fetch('/render?' + q.toString(), {headers: headers(), cache: 'no-store'})
      .then(async (r) => {
        if (r.status === 204) return;  // a newer request of this page took its place
        if (!r.ok) {
          if (id > shown) showError(r.status + ': ' + (await r.text()));
          return;
        }
        const stats = JSON.parse(r.headers.get('X-Vdbmarch-Stats'));
        const bitmap = await createImageBitmap(await r.blob());
        if (id < shown) return;  // an older frame that arrived after a newer one
        shown = id;
        shownDiv = div;
        ctx.imageSmoothingEnabled = true;
        ctx.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
        frames++;
        canvas.dataset.frames = String(frames);
        if (div > 1) canvas.dataset.previews = String(++previews);
        canvas.dataset.camera = camera;
        showError('');
        showStats(stats, performance.now() - started);
      })
      .catch((e) => showError(String(e)))
      .finally(() => {
        inFlight--;
        if (wanted !== null) {
          const next = wanted;
          wanted = null;
          request(next);
        }
        updateState();
      });
}

// A reduced frame now, the full one once nothing has moved for kRestMs.
function moved() {
  request(kPreviewDiv);
  clearTimeout(restTimer);
  restTimer = setTimeout(() => {
    restTimer = null;
    request(1);
  }, kRestMs);
  updateState();
}

function full() {
  clearTimeout(restTimer);
  restTimer = null;
  request(1);
}

const mb = (b) => (b / 1048576).toFixed(1) + ' MB';
function showStats(s, roundTrip) {
  const rows = [
    ['image', s.width + ' x ' + s.height + (s.div > 1 ? ' (1/' + s.div + ')' : '')],
    ['frame', (1000 * s.seconds).toFixed(1) + ' ms'],
    ['kernels', (1000 * s.kernelSeconds).toFixed(1) + ' ms'],
    ['round trip', roundTrip.toFixed(0) + ' ms'],
    ['path', s.path],
    ['samples', (s.samples / 1e6).toFixed(2) + ' M'],
    ['bricks rendered', s.bricksRendered],
    ['bricks uploaded', s.bricksUploaded + ' (' + mb(s.bytesUploaded) + ')'],
    ['bricks resident, reused', s.bricksReused],
    ['device pool', mb(s.peakPoolBytes) + ' of ' + mb(s.deviceBudgetBytes)],
  ];
  const body = $('stats').tBodies[0];
  body.replaceChildren(...rows.map(([k, v]) => {
    const tr = document.createElement('tr');
    for (const text of [k, String(v)]) {
      const td = document.createElement('td');
      td.textContent = text;
      tr.appendChild(td);
    }
    return tr;
  }));
}

// --- setup ---------------------------------------------------------------------------------
function fill(select, names, chosen) {
  select.replaceChildren(...names.map((n) => {
    const o = document.createElement('option');
    o.textContent = n;
    o.selected = n === chosen;
    return o;
  }));
}

async function loadGrid(name) {
  const q = new URLSearchParams({grid: name});
  const r = await fetch('/info?' + q.toString(), {headers: headers(), cache: 'no-store'});
  if (!r.ok) throw new Error(r.status + ': ' + (await r.text()));
  info = await r.json();
  home = {eye: info.camera.eye, lookat: info.camera.lookat, up: info.camera.up};
  view = {eye: home.eye.slice(), lookat: home.lookat.slice(), up: home.up.slice()};
  $('tflo').placeholder = String(info.range[0]);
  $('tfhi').placeholder = String(info.range[1]);
}

function resize() {
  const [w, h] = $('res').value.split('x').map(Number);
  canvas.width = w;
  canvas.height = h;
}

async function start() {
  try {
    const r = await fetch('/info', {headers: headers(), cache: 'no-store'});
    if (!r.ok) throw new Error(r.status + ': ' + (await r.text()));
    const first = await r.json();
    fill($('grid'), first.grids, first.grid);
    fill($('transfer'), first.presets.concat(first.transferFiles), first.defaults.transfer);
    fill($('filter'), first.filters, first.defaults.filter);
    $('file').textContent = first.file;
    $('device').textContent = first.device;
    $('save').disabled = !first.save;
    if (!first.save) $('save').title = 'start the viewer with --save-dir to save';
    await loadGrid(first.grid);
    resize();
    full();
  } catch (e) {
    showError(String(e));
  }
}

let drag = null;
canvas.addEventListener('pointerdown', (e) => {
  canvas.setPointerCapture(e.pointerId);
  canvas.focus();
  drag = {x: e.clientX, y: e.clientY, pan: e.shiftKey};
});
canvas.addEventListener('pointermove', (e) => {
  if (!drag || !view) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  if (drag.pan || e.shiftKey) pan(dx, dy);
  else orbit(-dx * 0.01, -dy * 0.01);
  moved();
});
const endDrag = () => {
  if (!drag) return;
  drag = null;
  full();
};
canvas.addEventListener('pointerup', endDrag);
canvas.addEventListener('pointercancel', endDrag);
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  if (!view) return;
  zoom(Math.exp(e.deltaY * 0.0015));
  moved();
}, {passive: false});
canvas.addEventListener('keydown', (e) => {
  if (!view) return;
  const k = e.key.toLowerCase();
  const step = Math.PI / 12;
  if (k === 'r') view = {eye: home.eye.slice(), lookat: home.lookat.slice(), up: home.up.slice()};
  else if (k === 'x' || k === 'y' || k === 'z') lookAlong('xyz'.indexOf(k), e.shiftKey ? -1 : 1);
  else if (e.key === 'ArrowLeft') orbit(-step, 0);
  else if (e.key === 'ArrowRight') orbit(step, 0);
  else if (e.key === 'ArrowUp') orbit(0, step);
  else if (e.key === 'ArrowDown') orbit(0, -step);
  else if ('wasdqe'.includes(k) && k.length === 1) move(k);
  else if (k === '+' || k === '=') zoom(1 / 1.25);
  else if (k === '-') zoom(1.25);
  else return;
  e.preventDefault();
  full();
});
$('reset').addEventListener('click', () => {
  view = {eye: home.eye.slice(), lookat: home.lookat.slice(), up: home.up.slice()};
  full();
});
$('res').addEventListener('change', () => {
  resize();
  full();
});
$('grid').addEventListener('change', async () => {
  try {
    await loadGrid($('grid').value);
    full();
  } catch (e) {
    showError(String(e));
  }
});
for (const id of ['transfer', 'tflo', 'tfhi', 'density', 'filter', 'shading', 'mode', 'isovalue',
                  'step', 'fov']) {
  $(id).addEventListener('change', full);
}
$('controls').addEventListener('submit', (e) => e.preventDefault());

$('save').addEventListener('click', async () => {
  $('save').disabled = true;
  try {
    const r = await fetch('/save?' + query(1).toString(),
                          {method: 'POST', headers: headers(), cache: 'no-store'});
    if (!r.ok) throw new Error(r.status + ': ' + (await r.text()));
    const saved = await r.json();
    $('savedexr').textContent = saved.exr;
    $('savedpng').textContent = saved.png;
    $('command').textContent = saved.command;
    $('saved').hidden = false;
    showError('');
  } catch (e) {
    showError(String(e));
  } finally {
    $('save').disabled = false;
  }
});

start();
