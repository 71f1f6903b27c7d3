// The labelling page: one label value per pixel (0 unlabelled, 1 floor,
// 2.. obstacle instance ids; formats.md s.2), edited with a polygon tool,
// brush, eraser and fill, saved through PUT /api/frames/<i>/label as raw
// bytes (the server writes the PNG).
'use strict';

const MAX_UNDO = 40;

const S = {
  session: null,
  index: 0,
  width: 0,
  height: 0,
  image: null,
  label: null,          // Uint8Array width*height
  overlay: null,        // canvas width x height with the label colours
  overlayCtx: null,
  overlayData: null,
  view: null,
  tool: 'polygon',
  cls: 'floor',
  obstacleId: 2,
  brushSize: 20,
  opacity: 0.5,
  undo: [],
  redo: [],
  dirty: false,
  polygon: [],          // points of the polygon being drawn
  lastPolygon: null,    // {points, before, value}: the last closed polygon, editable
  dragVertex: -1,
  stroke: null,         // brush/eraser stroke in progress: last point
  panning: null,
  spaceDown: false,
  saving: false,
  savedCount: 0,
  versions: [],         // this frame's kept versions [{id, bytes}], newest first
  restoredCount: 0,
  ready: false,
  error: '',
};

const $ = (id) => document.getElementById(id);

function classValue() {
  if (S.cls === 'floor') return 1;
  if (S.cls === 'unlabelled') return 0;
  return S.obstacleId;
}

function setStatus(text, isError) {
  const el = $('status');
  el.textContent = text;
  el.className = 'status' + (isError ? ' error' : '');
  if (isError) S.error = text;
}

// ---- label buffer and overlay ----

function updateOverlay(x0, y0, x1, y1) {
  x0 = Math.max(0, Math.floor(x0)); y0 = Math.max(0, Math.floor(y0));
  x1 = Math.min(S.width - 1, Math.ceil(x1)); y1 = Math.min(S.height - 1, Math.ceil(y1));
  if (x1 < x0 || y1 < y0) return;
  const d = S.overlayData.data;
  for (let y = y0; y <= y1; ++y) {
    for (let x = x0; x <= x1; ++x) {
      const i = y * S.width + x;
      const c = labelColour(S.label[i]);
      const o = i * 4;
      if (c) { d[o] = c[0]; d[o + 1] = c[1]; d[o + 2] = c[2]; d[o + 3] = 255; } else { d[o + 3] = 0; }
    }
  }
  S.overlayCtx.putImageData(S.overlayData, 0, 0, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}
function updateOverlayAll() { updateOverlay(0, 0, S.width - 1, S.height - 1); updateCounts(); }

function updateCounts() {
  let floor = 0, obstacle = 0;
  for (let i = 0; i < S.label.length; ++i) {
    if (S.label[i] === 1) ++floor; else if (S.label[i] > 1) ++obstacle;
  }
  $('count-floor').textContent = floor;
  $('count-obstacle').textContent = obstacle;
}

function markDirty() {
  S.dirty = true;
  $('save').classList.add('dirty');
  $('save').textContent = 'Save *';
}
function markClean() {
  S.dirty = false;
  $('save').classList.remove('dirty');
  $('save').textContent = 'Save';
}

function pushUndo() {
  S.undo.push(S.label.slice());
  if (S.undo.length > MAX_UNDO) S.undo.shift();
  S.redo = [];
  updateUndoButtons();
}
function undo() {
  if (!S.undo.length) return;
  S.redo.push(S.label);
  S.label = S.undo.pop();
  S.lastPolygon = null;
  afterBulkChange();
}
function redo() {
  if (!S.redo.length) return;
  S.undo.push(S.label);
  S.label = S.redo.pop();
  S.lastPolygon = null;
  afterBulkChange();
}
function afterBulkChange() {
  updateOverlayAll();
  markDirty();
  updateUndoButtons();
  render();
}
function updateUndoButtons() {
  $('undo').disabled = !S.undo.length;
  $('redo').disabled = !S.redo.length;
}

// Same rule as annotate/label_polygons.cc: pixel centres inside by even-odd,
// edges half-open in y, spans ceil(xa) <= x < ceil(xb).
function rasterizePolygon(points, value, label) {
  const n = points.length;
  if (n < 3) return;
  let minY = Infinity, maxY = -Infinity;
  for (const p of points) { minY = Math.min(minY, p[1]); maxY = Math.max(maxY, p[1]); }
  const y0 = Math.max(0, Math.ceil(minY)), y1 = Math.min(S.height - 1, Math.floor(maxY));
  const xs = [];
  for (let y = y0; y <= y1; ++y) {
    xs.length = 0;
    for (let i = 0; i < n; ++i) {
      const a = points[i], b = points[(i + 1) % n];
      if ((a[1] <= y && b[1] > y) || (b[1] <= y && a[1] > y)) xs.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
    }
    xs.sort((p, q) => p - q);
    for (let k = 0; k + 1 < xs.length; k += 2) {
      const xa = Math.max(0, Math.ceil(xs[k])), xb = Math.min(S.width, Math.ceil(xs[k + 1]));
      label.fill(value, y * S.width + xa, y * S.width + Math.max(xa, xb));
    }
  }
}

function bounds(points, pad) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const p of points) { x0 = Math.min(x0, p[0]); y0 = Math.min(y0, p[1]); x1 = Math.max(x1, p[0]); y1 = Math.max(y1, p[1]); }
  return [x0 - pad, y0 - pad, x1 + pad, y1 + pad];
}

function closePolygon() {
  if (S.polygon.length < 3) { setStatus('a polygon needs at least 3 points'); return; }
  pushUndo();
  const before = S.label.slice();
  const value = classValue();
  rasterizePolygon(S.polygon, value, S.label);
  S.lastPolygon = {points: S.polygon, before, value};
  S.polygon = [];
  updateOverlay(...bounds(S.lastPolygon.points, 1));
  updateCounts();
  markDirty();
  render();
}

function redrawLastPolygon(oldPoints) {
  const lp = S.lastPolygon;
  const b0 = bounds(oldPoints, 1), b1 = bounds(lp.points, 1);
  S.label.set(lp.before);
  rasterizePolygon(lp.points, lp.value, S.label);
  updateOverlay(Math.min(b0[0], b1[0]), Math.min(b0[1], b1[1]), Math.max(b0[2], b1[2]), Math.max(b0[3], b1[3]));
  markDirty();
}

function stamp(u, v, value) {
  const r = S.brushSize / 2;
  const x0 = Math.max(0, Math.ceil(u - r)), x1 = Math.min(S.width - 1, Math.floor(u + r));
  const y0 = Math.max(0, Math.ceil(v - r)), y1 = Math.min(S.height - 1, Math.floor(v + r));
  for (let y = y0; y <= y1; ++y) {
    for (let x = x0; x <= x1; ++x) {
      if ((x - u) * (x - u) + (y - v) * (y - v) <= r * r) S.label[y * S.width + x] = value;
    }
  }
  updateOverlay(x0, y0, x1, y1);
}
function strokeTo(u, v, value) {
  const [pu, pv] = S.stroke;
  const dist = Math.hypot(u - pu, v - pv);
  const step = Math.max(0.5, S.brushSize / 4);
  const n = Math.max(1, Math.ceil(dist / step));
  for (let k = 1; k <= n; ++k) stamp(pu + (u - pu) * k / n, pv + (v - pv) * k / n, value);
  S.stroke = [u, v];
}

// 4-connected flood fill of the region of equal values at (x, y).
function floodFill(x, y, value) {
  const w = S.width, h = S.height;
  const start = y * w + x;
  const target = S.label[start];
  if (target === value) return false;
  const stack = new Int32Array(w * h);
  let top = 0;
  stack[top++] = start;
  S.label[start] = value;
  while (top > 0) {
    const i = stack[--top];
    const px = i % w, py = (i - px) / w;
    if (px > 0 && S.label[i - 1] === target) { S.label[i - 1] = value; stack[top++] = i - 1; }
    if (px < w - 1 && S.label[i + 1] === target) { S.label[i + 1] = value; stack[top++] = i + 1; }
    if (py > 0 && S.label[i - w] === target) { S.label[i - w] = value; stack[top++] = i - w; }
    if (py < h - 1 && S.label[i + w] === target) { S.label[i + w] = value; stack[top++] = i + w; }
  }
  return true;
}

function nextFreeObstacleId() {
  let max = 1;
  for (let i = 0; i < S.label.length; ++i) if (S.label[i] > max) max = S.label[i];
  return Math.min(255, Math.max(2, max + 1));
}

// ---- drawing ----

function render() {
  const canvas = $('view');
  const ctx = canvas.getContext('2d');
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!S.image) return;
  S.view.drawImage(ctx, S.image);
  ctx.globalAlpha = S.opacity;
  ctx.imageSmoothingEnabled = false;
  S.view.drawImage(ctx, S.overlay);
  ctx.globalAlpha = 1;
  const drawPath = (points, closed, colour) => {
    if (!points.length) return;
    ctx.strokeStyle = colour;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    points.forEach((p, i) => { const [x, y] = S.view.toCanvas(p[0], p[1]); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
    if (closed) ctx.closePath();
    ctx.stroke();
    ctx.fillStyle = colour;
    for (const p of points) { const [x, y] = S.view.toCanvas(p[0], p[1]); ctx.fillRect(x - 3, y - 3, 6, 6); }
  };
  if (S.lastPolygon && S.tool === 'polygon') drawPath(S.lastPolygon.points, true, '#ffffff');
  drawPath(S.polygon, false, '#ffff00');
}

function updateToolbar() {
  document.querySelectorAll('#tools button').forEach((b) => b.classList.toggle('active', b.dataset.tool === S.tool));
  document.querySelectorAll('#classes button').forEach((b) => b.classList.toggle('active', b.dataset.class === S.cls));
  $('obstacle-id').textContent = S.obstacleId;
  const c = labelColour(S.obstacleId);
  $('obstacle-swatch').style.background = `rgb(${c[0]},${c[1]},${c[2]})`;
  $('brush-size').value = S.brushSize;
  $('brush-size-value').textContent = S.brushSize;
  $('opacity').value = Math.round(S.opacity * 100);
  $('opacity-value').textContent = Math.round(S.opacity * 100);
}

function setTool(tool) {
  if (tool !== 'polygon') S.polygon = [];
  S.tool = tool;
  updateToolbar();
  render();
}

// ---- frames ----

function updateProgress() {
  const frames = S.session.frames;
  const labelled = frames.filter((f) => f.labelled).length;
  $('progress').textContent = labelled + '/' + frames.length;
  const f = frames[S.index];
  $('frame-name').textContent = `${f.sequence} ${f.name} (${S.index + 1}/${frames.length})${f.labelled ? ' ✓' : ''}`;
  $('prev').disabled = S.index === 0;
  $('next').disabled = S.index === frames.length - 1;
}

async function fetchLabel(index) {
  const res = await fetch(`/api/frames/${index}/label`);
  if (res.status === 404) return null;
  if (!res.ok) throw new Error(`label of frame ${index}: ${res.status} ${await res.text()}`);
  return new Uint8Array(await res.arrayBuffer());
}

async function loadFrame(index) {
  S.ready = false;
  setStatus('loading…');
  const f = S.session.frames[index];
  const [image, label] = await Promise.all([loadImage(`/api/frames/${index}/image`), fetchLabel(index)]);
  const sizeChanged = f.width !== S.width || f.height !== S.height;
  S.index = index;
  S.width = f.width;
  S.height = f.height;
  S.image = image;
  S.label = label && label.length === f.width * f.height ? label : new Uint8Array(f.width * f.height);
  if (sizeChanged || !S.overlay) {
    S.overlay = document.createElement('canvas');
    S.overlay.width = f.width;
    S.overlay.height = f.height;
    S.overlayCtx = S.overlay.getContext('2d');
    S.overlayData = S.overlayCtx.createImageData(f.width, f.height);
    S.view = new ImageView($('view'), f.width, f.height);
    fitCanvasToBox($('view'));
    S.view.fit();
  }
  S.undo = [];
  S.redo = [];
  S.polygon = [];
  S.lastPolygon = null;
  updateOverlayAll();
  markClean();
  updateUndoButtons();
  updateProgress();
  history.replaceState(null, '', '#frame=' + index);
  setStatus(label ? 'loaded saved label' : 'no label yet');
  render();
  await loadHistory();
  S.ready = true;
}

// ---- saved versions (the server keeps each label before it is replaced) ----

async function loadHistory() {
  const body = await fetchJson(`/api/frames/${S.index}/history`);
  S.versions = body.versions;
  fillVersionList($('version-list'), S.versions);
  $('history-count').textContent = S.versions.length;
  $('history-max').textContent = S.session.history_versions;
  $('restore').disabled = S.versions.length === 0;
}

// Restores version `id` (default: the one chosen in the list) on the server,
// then shows it. Unsaved edits are not lost: they are saved (and so kept) first.
async function restoreVersion(id) {
  id = id || $('version-list').value;
  if (!id) return;
  try {
    if (S.dirty) await save();
    const body = await fetchJson(`/api/frames/${S.index}/history/${encodeURIComponent(id)}/restore`, {method: 'POST'});
    S.restoredCount++;
    await loadFrame(S.index);
    setStatus('restored the version of ' + body.restored);
  } catch (e) {
    setStatus('restore failed: ' + e.message, true);
  }
}

async function save() {
  if (S.saving) return;
  S.saving = true;
  setStatus('saving…');
  try {
    const body = await fetchJson(`/api/frames/${S.index}/label`, {
      method: 'PUT', headers: {'Content-Type': 'application/octet-stream'}, body: S.label});
    S.session.frames[S.index].labelled = true;
    S.savedCount++;
    markClean();
    updateProgress();
    setStatus('saved ' + body.saved);
    await loadHistory();
  } catch (e) {
    setStatus('save failed: ' + e.message, true);
    throw e;
  } finally {
    S.saving = false;
  }
}

async function go(index) {
  if (index < 0 || index >= S.session.frames.length || index === S.index && S.ready) return;
  try {
    if (S.dirty) await save();
    await loadFrame(index);
  } catch (e) {
    setStatus(e.message, true);
  }
}

// The nearest earlier labelled frame of the same sequence.
async function copyPrevious() {
  const frames = S.session.frames;
  const seq = frames[S.index].sequence;
  for (let i = S.index - 1; i >= 0 && frames[i].sequence === seq; --i) {
    if (!frames[i].labelled) continue;
    const label = await fetchLabel(i);
    if (!label || label.length !== S.label.length) continue;
    pushUndo();
    S.label = label;
    S.lastPolygon = null;
    afterBulkChange();
    setStatus('copied labels of ' + frames[i].name);
    return;
  }
  setStatus('no earlier labelled frame in this sequence');
}

// ---- input ----

function imagePoint(ev) { return S.view.toImage(...S.view.eventPoint(ev)); }

function nearVertex(points, ev) {
  const [cx, cy] = S.view.eventPoint(ev);
  for (let i = 0; i < points.length; ++i) {
    const [x, y] = S.view.toCanvas(points[i][0], points[i][1]);
    if (Math.hypot(x - cx, y - cy) <= 7) return i;
  }
  return -1;
}

function insideImage(u, v) { return u > -0.5 && v > -0.5 && u < S.width - 0.5 && v < S.height - 0.5; }

function onPointerDown(ev) {
  if (!S.ready) return;
  $('view').focus();
  const [cx, cy] = S.view.eventPoint(ev);
  if (ev.button === 1 || ev.button === 2 || S.tool === 'pan' || S.spaceDown) {
    S.panning = [cx, cy];
    ev.preventDefault();
    return;
  }
  if (ev.button !== 0) return;
  const [u, v] = imagePoint(ev);
  if (S.tool === 'polygon') {
    if (S.polygon.length === 0 && S.lastPolygon) {
      const k = nearVertex(S.lastPolygon.points, ev);
      if (k >= 0) { S.dragVertex = k; return; }
    }
    if (S.polygon.length >= 3 && nearVertex([S.polygon[0]], ev) === 0) { closePolygon(); return; }
    if (!insideImage(u, v)) return;
    S.polygon.push([u, v]);
    render();
    return;
  }
  if (!insideImage(u, v)) return;
  const x = Math.round(u), y = Math.round(v);
  if (S.tool === 'brush' || S.tool === 'eraser') {
    pushUndo();
    S.lastPolygon = null;
    S.stroke = [u, v];
    stamp(u, v, S.tool === 'eraser' ? 0 : classValue());
    markDirty();
    render();
  } else if (S.tool === 'fill') {
    const before = S.label.slice();
    if (floodFill(x, y, classValue())) {
      S.undo.push(before);
      if (S.undo.length > MAX_UNDO) S.undo.shift();
      S.redo = [];
      S.lastPolygon = null;
      afterBulkChange();
    }
  } else if (S.tool === 'pick') {
    const value = S.label[y * S.width + x];
    if (value === 0) S.cls = 'unlabelled';
    else if (value === 1) S.cls = 'floor';
    else { S.cls = 'obstacle'; S.obstacleId = value; }
    updateToolbar();
  }
}

function onPointerMove(ev) {
  if (!S.ready) return;
  const [cx, cy] = S.view.eventPoint(ev);
  if (S.panning) {
    S.view.pan(cx - S.panning[0], cy - S.panning[1]);
    S.panning = [cx, cy];
    render();
    return;
  }
  if (S.dragVertex >= 0) {
    const old = S.lastPolygon.points.map((p) => p.slice());
    S.lastPolygon.points[S.dragVertex] = imagePoint(ev);
    redrawLastPolygon(old);
    render();
    return;
  }
  if (S.stroke) {
    const [u, v] = imagePoint(ev);
    strokeTo(u, v, S.tool === 'eraser' ? 0 : classValue());
    render();
  }
}

function onPointerUp() {
  if (S.dragVertex >= 0) updateCounts();
  if (S.stroke) updateCounts();
  S.panning = null;
  S.dragVertex = -1;
  S.stroke = null;
}

function onWheel(ev) {
  if (!S.ready) return;
  ev.preventDefault();
  const [cx, cy] = S.view.eventPoint(ev);
  S.view.zoomAt(cx, cy, ev.deltaY < 0 ? 1.2 : 1 / 1.2);
  render();
}

function zoomCentre(factor) {
  const c = $('view');
  S.view.zoomAt(c.width / 2, c.height / 2, factor);
  render();
}

function setOpacity(value) {
  S.opacity = Math.min(1, Math.max(0, value));
  updateToolbar();
  render();
}

function onKeyDown(ev) {
  if (isTyping(ev) || !S.ready) return;
  const key = ev.key;
  const ctrl = ev.ctrlKey || ev.metaKey;
  let handled = true;
  if (ctrl && (key === 'z' || key === 'Z')) { if (ev.shiftKey) redo(); else undo(); }
  else if (ctrl && (key === 'y' || key === 'Y')) redo();
  else if (ctrl && (key === 's' || key === 'S')) save().catch(() => {});
  else if (ctrl) handled = false;
  else if (key === 'p' || key === 'P') setTool('polygon');
  else if (key === 'b' || key === 'B') setTool('brush');
  else if (key === 'e' || key === 'E') setTool('eraser');
  else if (key === 'f' || key === 'F') setTool('fill');
  else if (key === 'k' || key === 'K') setTool('pick');
  else if (key === 'h' || key === 'H') setTool('pan');
  else if (key === '1') { S.cls = 'floor'; updateToolbar(); }
  else if (key === '2') { S.cls = 'obstacle'; updateToolbar(); }
  else if (key === '0') { S.cls = 'unlabelled'; updateToolbar(); }
  else if (key === 'n' || key === 'N') { S.obstacleId = nextFreeObstacleId(); S.cls = 'obstacle'; updateToolbar(); }
  else if (key === '[') { S.brushSize = Math.max(1, Math.round(S.brushSize / 1.25)); updateToolbar(); }
  else if (key === ']') { S.brushSize = Math.min(200, Math.round(S.brushSize * 1.25) + 1); updateToolbar(); }
  else if (key === 'Enter') closePolygon();
  else if (key === 'Escape') { S.polygon = []; render(); }
  else if (key === 'Backspace') { S.polygon.pop(); render(); }
  else if (key === 's' || key === 'S') save().catch(() => {});
  else if (key === 'ArrowLeft' || key === 'a' || key === 'A') go(S.index - 1);
  else if (key === 'ArrowRight' || key === 'd' || key === 'D') go(S.index + 1);
  else if (key === 'c' || key === 'C') copyPrevious();
  else if (key === '+' || key === '=') zoomCentre(1.25);
  else if (key === '-' || key === '_') zoomCentre(1 / 1.25);
  else if (key === 'r' || key === 'R') { S.view.fit(); render(); }
  else if (key === ',') setOpacity(S.opacity - 0.1);
  else if (key === '.') setOpacity(S.opacity + 0.1);
  else if (key === ' ') S.spaceDown = true;
  else handled = false;
  if (handled) ev.preventDefault();
}

function bindUi() {
  const canvas = $('view');
  canvas.addEventListener('pointerdown', onPointerDown);
  window.addEventListener('pointermove', onPointerMove);
  window.addEventListener('pointerup', onPointerUp);
  canvas.addEventListener('wheel', onWheel, {passive: false});
  canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());
  window.addEventListener('keydown', onKeyDown);
  window.addEventListener('keyup', (ev) => { if (ev.key === ' ') S.spaceDown = false; });
  window.addEventListener('resize', () => { if (S.view && fitCanvasToBox(canvas)) { S.view.fit(); render(); } });
  window.addEventListener('beforeunload', (ev) => { if (S.dirty) { ev.preventDefault(); ev.returnValue = ''; } });
  document.querySelectorAll('#tools button').forEach((b) => b.addEventListener('click', () => setTool(b.dataset.tool)));
  document.querySelectorAll('#classes button').forEach((b) => b.addEventListener('click', () => { S.cls = b.dataset.class; updateToolbar(); }));
  $('new-instance').addEventListener('click', () => { S.obstacleId = nextFreeObstacleId(); S.cls = 'obstacle'; updateToolbar(); });
  $('brush-size').addEventListener('input', (ev) => { S.brushSize = Number(ev.target.value); updateToolbar(); });
  $('opacity').addEventListener('input', (ev) => setOpacity(Number(ev.target.value) / 100));
  $('zoom-in').addEventListener('click', () => zoomCentre(1.25));
  $('zoom-out').addEventListener('click', () => zoomCentre(1 / 1.25));
  $('zoom-fit').addEventListener('click', () => { S.view.fit(); render(); });
  $('undo').addEventListener('click', undo);
  $('redo').addEventListener('click', redo);
  $('copy-prev').addEventListener('click', copyPrevious);
  $('save').addEventListener('click', () => save().catch(() => {}));
  $('restore').addEventListener('click', () => restoreVersion());
  $('prev').addEventListener('click', () => go(S.index - 1));
  $('next').addEventListener('click', () => go(S.index + 1));
}

// For tests and the console: read-only views of the state.
window.orgLabels = {
  get ready() { return S.ready; },
  get index() { return S.index; },
  get dirty() { return S.dirty; },
  get saving() { return S.saving; },
  get savedCount() { return S.savedCount; },
  get error() { return S.error; },
  get versions() { return S.versions.map((v) => v.id); },
  get restoredCount() { return S.restoredCount; },
  restore(id) { return restoreVersion(id); },
  get tool() { return S.tool; },
  get undoDepth() { return S.undo.length; },
  get redoDepth() { return S.redo.length; },
  pixel(u, v) { return S.label[v * S.width + u]; },
  count(value) { let n = 0; for (let i = 0; i < S.label.length; ++i) if (S.label[i] === value) ++n; return n; },
  imageToClient(u, v) { return S.view.toClient(u, v); },
};

async function main() {
  bindUi();
  updateToolbar();
  try {
    S.session = await fetchJson('/api/session');
    const m = /frame=(\d+)/.exec(location.hash);
    let start = m ? Number(m[1]) : S.session.frames.findIndex((f) => !f.labelled);
    if (!(start >= 0 && start < S.session.frames.length)) start = 0;
    await loadFrame(start);
  } catch (e) {
    setStatus(e.message, true);
  }
}
main();
