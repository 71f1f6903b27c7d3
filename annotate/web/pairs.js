// The ground-pairs page: the same floor points clicked in two frames, checked
// against the homography fitted to all pairs (POST /api/homography), saved
// as ground_pairs.yaml (PUT /api/pairs; formats.md s.6).
'use strict';

// A pair whose transfer error under the (robust) fit exceeds this, and 3x the
// median, is shown red: the server's RANSAC inlier threshold.
const BAD_ERROR_PX = 3;

const P = {
  session: null,
  views: [null, null],
  images: [null, null],
  pairs: [],          // [ua, va, ub, vb]
  errors: null,       // transfer errors, one per pair, or null
  rms: null,
  pending: null,      // {side, point}
  selected: -1,
  drag: null,         // {pair, side}
  panning: null,
  dirty: false,
  saving: false,
  savedCount: 0,
  versions: [],         // the output file's kept versions [{id, bytes}], newest first
  restoredCount: 0,
  ready: false,
  fitVersion: 0,
  error: '',
};
const $ = (id) => document.getElementById(id);
const canvases = () => [$('view-a'), $('view-b')];

function setStatus(text, isError) {
  $('status').textContent = text;
  $('status').className = 'status' + (isError ? ' error' : '');
  if (isError) P.error = text;
}

function badRows() {
  if (!P.errors) return new Set();
  const sorted = P.errors.slice().sort((a, b) => a - b);
  const median = sorted[Math.floor(sorted.length / 2)];
  const bad = new Set();
  P.errors.forEach((e, i) => { if (e > BAD_ERROR_PX && e > 3 * median) bad.add(i); });
  return bad;
}

function render() {
  const bad = badRows();
  canvases().forEach((canvas, side) => {
    const ctx = canvas.getContext('2d');
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!P.images[side]) return;
    const view = P.views[side];
    view.drawImage(ctx, P.images[side]);
    ctx.font = '12px sans-serif';
    P.pairs.forEach((p, i) => {
      const [x, y] = view.toCanvas(p[2 * side], p[2 * side + 1]);
      ctx.strokeStyle = bad.has(i) ? '#ff4040' : i === P.selected ? '#5b93e6' : '#ffff00';
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(x, y, 5, 0, 2 * Math.PI);
      ctx.moveTo(x - 9, y); ctx.lineTo(x + 9, y); ctx.moveTo(x, y - 9); ctx.lineTo(x, y + 9);
      ctx.stroke();
      ctx.fillStyle = ctx.strokeStyle;
      ctx.fillText(String(i + 1), x + 7, y - 7);
    });
    if (P.pending && P.pending.side === side) {
      const [x, y] = view.toCanvas(P.pending.point[0], P.pending.point[1]);
      ctx.strokeStyle = '#00ffff';
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(x, y, 7, 0, 2 * Math.PI);
      ctx.stroke();
    }
  });
}

function renderTable() {
  const bad = badRows();
  const body = $('pairs').querySelector('tbody');
  body.innerHTML = '';
  P.pairs.forEach((p, i) => {
    const tr = document.createElement('tr');
    if (bad.has(i)) tr.classList.add('bad');
    if (i === P.selected) tr.classList.add('selected');
    const num = document.createElement('td');
    num.textContent = i + 1;
    tr.appendChild(num);
    for (let k = 0; k < 4; ++k) {
      const td = document.createElement('td');
      const input = document.createElement('input');
      input.type = 'number';
      input.step = '0.1';
      input.value = p[k].toFixed(1);
      input.addEventListener('change', () => {
        const v = Number(input.value);
        if (Number.isFinite(v)) { p[k] = v; changed(); } else input.value = p[k].toFixed(1);
      });
      td.appendChild(input);
      tr.appendChild(td);
    }
    const err = document.createElement('td');
    err.className = 'error';
    err.textContent = P.errors && i < P.errors.length ? P.errors[i].toFixed(2) : '–';
    tr.appendChild(err);
    const del = document.createElement('td');
    const button = document.createElement('button');
    button.textContent = '✕';
    button.title = 'delete this pair';
    button.className = 'delete';
    button.addEventListener('click', () => deletePair(i));
    del.appendChild(button);
    tr.appendChild(del);
    tr.addEventListener('click', (ev) => { if (ev.target.tagName !== 'INPUT') { P.selected = i; renderTable(); render(); } });
    body.appendChild(tr);
  });
  $('pair-count').textContent = P.pairs.length;
  $('rms').textContent = P.rms === null ? (P.pairs.length < 4 ? 'needs 4 pairs' : '…') : `rms ${P.rms.toFixed(2)} px`;
  $('pending').textContent = P.pending
    ? `point in ${P.pending.side ? 'B' : 'A'} at (${P.pending.point[0].toFixed(1)}, ${P.pending.point[1].toFixed(1)}); now click the same point in ${P.pending.side ? 'A' : 'B'}`
    : 'Click a floor point in A (left), then the same point in B (right).';
}

async function refit() {
  const version = ++P.fitVersion;
  if (P.pairs.length < 4) { P.errors = null; P.rms = null; return; }
  try {
    const fit = await fetchJson('/api/homography', {method: 'POST', headers: {'Content-Type': 'application/json'},
                                                    body: JSON.stringify({pairs: P.pairs})});
    if (version !== P.fitVersion) return;
    P.errors = fit.errors;
    P.rms = fit.rms;
  } catch (e) {
    if (version !== P.fitVersion) return;
    P.errors = null;
    P.rms = null;
    setStatus('fit: ' + e.message, true);
  }
}

async function changed() {
  P.dirty = true;
  $('save').textContent = 'Save *';
  P.errors = null;
  P.rms = null;
  renderTable();
  render();
  await refit();
  renderTable();
  render();
}

function deletePair(i) {
  P.pairs.splice(i, 1);
  P.selected = -1;
  changed();
}

async function save() {
  if (P.saving) return;
  P.saving = true;
  setStatus('saving…');
  try {
    const r = await fetchJson('/api/pairs', {method: 'PUT', headers: {'Content-Type': 'application/json'},
                                             body: JSON.stringify({pairs: P.pairs})});
    P.dirty = false;
    P.savedCount++;
    $('save').textContent = 'Save';
    setStatus(`saved ${r.count} pairs to ${r.saved}`);
    await loadVersions();
  } catch (e) {
    setStatus('save failed: ' + e.message, true);
  } finally {
    P.saving = false;
  }
}

// The versions of the output file the server kept before each save.
async function loadVersions() {
  const body = await fetchJson('/api/pairs/history');
  P.versions = body.versions;
  fillVersionList($('version-list'), P.versions);
  $('restore').disabled = P.versions.length === 0;
}

// Puts the chosen version back on the server (it keeps the current file first) and shows it.
async function restoreVersion(id) {
  id = id || $('version-list').value;
  if (!id) return;
  try {
    const r = await fetchJson(`/api/pairs/history/${encodeURIComponent(id)}/restore`, {method: 'POST'});
    const existing = await fetchJson('/api/pairs');
    P.pairs = existing.pairs;
    P.dirty = false;
    P.restoredCount++;
    await refit();
    renderTable();
    render();
    await loadVersions();
    setStatus(`restored the version of ${r.restored}`);
  } catch (e) {
    setStatus('restore failed: ' + e.message, true);
  }
}

function nearPoint(side, cx, cy) {
  const view = P.views[side];
  for (let i = P.pairs.length - 1; i >= 0; --i) {
    const [x, y] = view.toCanvas(P.pairs[i][2 * side], P.pairs[i][2 * side + 1]);
    if (Math.hypot(x - cx, y - cy) <= 7) return i;
  }
  return -1;
}

function onPointerDown(side, ev) {
  if (!P.ready) return;
  const view = P.views[side];
  const [cx, cy] = view.eventPoint(ev);
  if (ev.button === 1 || ev.button === 2) { P.panning = {side, at: [cx, cy]}; ev.preventDefault(); return; }
  if (ev.button !== 0) return;
  const hit = nearPoint(side, cx, cy);
  if (hit >= 0 && !P.pending) { P.drag = {pair: hit, side}; P.selected = hit; renderTable(); render(); return; }
  const [u, v] = view.toImage(cx, cy);
  if (u < -0.5 || v < -0.5 || u > view.width - 0.5 || v > view.height - 0.5) return;
  if (!P.pending || P.pending.side === side) {
    P.pending = {side, point: [u, v]};
    renderTable();
    render();
    return;
  }
  const a = side === 1 ? P.pending.point : [u, v];
  const b = side === 1 ? [u, v] : P.pending.point;
  P.pending = null;
  P.pairs.push([a[0], a[1], b[0], b[1]]);
  P.selected = P.pairs.length - 1;
  changed();
}

function onPointerMove(ev) {
  if (P.panning) {
    const view = P.views[P.panning.side];
    const [cx, cy] = view.eventPoint(ev);
    view.pan(cx - P.panning.at[0], cy - P.panning.at[1]);
    P.panning.at = [cx, cy];
    render();
  } else if (P.drag) {
    const view = P.views[P.drag.side];
    const [u, v] = view.toImage(...view.eventPoint(ev));
    const p = P.pairs[P.drag.pair];
    p[2 * P.drag.side] = Math.min(view.width - 0.5, Math.max(-0.5, u));
    p[2 * P.drag.side + 1] = Math.min(view.height - 0.5, Math.max(-0.5, v));
    P.drag.moved = true;
    render();
  }
}

function onPointerUp() {
  if (P.drag && P.drag.moved) changed();
  P.drag = null;
  P.panning = null;
}

function onKeyDown(ev) {
  if (isTyping(ev) || !P.ready) return;
  const ctrl = ev.ctrlKey || ev.metaKey;
  let handled = true;
  if ((ctrl && (ev.key === 's' || ev.key === 'S')) || (!ctrl && (ev.key === 's' || ev.key === 'S'))) save();
  else if (ctrl && (ev.key === 'z' || ev.key === 'Z')) { if (P.pairs.length) deletePair(P.pairs.length - 1); }
  else if (ev.key === 'Escape') { P.pending = null; renderTable(); render(); }
  else if (ev.key === 'Delete' && P.selected >= 0) deletePair(P.selected);
  else if (ev.key === 'r' || ev.key === 'R') { P.views.forEach((v) => v.fit()); render(); }
  else handled = false;
  if (handled) ev.preventDefault();
}

window.orgPairs = {
  get ready() { return P.ready; },
  get pairs() { return P.pairs.map((p) => p.slice()); },
  get errors() { return P.errors ? P.errors.slice() : null; },
  get rms() { return P.rms; },
  get pending() { return P.pending; },
  get versions() { return P.versions.map((v) => v.id); },
  get restoredCount() { return P.restoredCount; },
  get saving() { return P.saving; },
  get savedCount() { return P.savedCount; },
  get error() { return P.error; },
  imageToClient(side, u, v) { return P.views[side].toClient(u, v); },
};

async function main() {
  try {
    P.session = await fetchJson('/api/session');
    const frames = P.session.frames;
    $('frames').textContent = `${frames[0].sequence}: A = ${frames[0].name}, B = ${frames[1].name}`;
    $('caption-a').textContent = 'A: ' + frames[0].name;
    $('caption-b').textContent = 'B: ' + frames[1].name;
    P.images = await Promise.all([loadImage('/api/frames/0/image'), loadImage('/api/frames/1/image')]);
    canvases().forEach((canvas, side) => {
      fitCanvasToBox(canvas);
      P.views[side] = new ImageView(canvas, frames[side].width, frames[side].height);
      P.views[side].fit();
      canvas.addEventListener('pointerdown', (ev) => onPointerDown(side, ev));
      canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());
      canvas.addEventListener('wheel', (ev) => {
        ev.preventDefault();
        const [cx, cy] = P.views[side].eventPoint(ev);
        P.views[side].zoomAt(cx, cy, ev.deltaY < 0 ? 1.2 : 1 / 1.2);
        render();
      }, {passive: false});
    });
    window.addEventListener('pointermove', onPointerMove);
    window.addEventListener('pointerup', onPointerUp);
    window.addEventListener('keydown', onKeyDown);
    window.addEventListener('resize', () => {
      canvases().forEach((c, side) => { if (fitCanvasToBox(c)) P.views[side].fit(); });
      render();
    });
    $('save').addEventListener('click', save);
    $('restore').addEventListener('click', () => restoreVersion());
    await loadVersions();
    const existing = await fetchJson('/api/pairs');
    P.pairs = existing.pairs;
    await refit();
    setStatus(existing.note || (P.pairs.length ? `loaded ${P.pairs.length} pairs from ${existing.output}` : 'output: ' + existing.output));
    renderTable();
    render();
    P.ready = true;
  } catch (e) {
    setStatus(e.message, true);
  }
}
main();
