// Shared pieces of the annotation pages: the zoom/pan view of an image on a
// canvas, fetch helpers and the label colours. Plain JS, no build step.
'use strict';

// The command prints URL/?token=T; the server answered this page with the
// secret as an HttpOnly cookie, so the token leaves the address bar (and the
// history, bookmarks and Referer headers) at once.
(function dropTokenFromAddress() {
  const params = new URLSearchParams(location.search);
  if (!params.has('token')) return;
  params.delete('token');
  const rest = params.toString();
  history.replaceState(null, '', location.pathname + (rest ? '?' + rest : '') + location.hash);
})();

// Maps image pixel coordinates (pixel centres at integers, formats.md s.1)
// to canvas coordinates: canvas = (u + 0.5) * scale + offset.
class ImageView {
  constructor(canvas, width, height) {
    this.canvas = canvas;
    this.width = width;
    this.height = height;
    this.scale = 1;
    this.ox = 0;
    this.oy = 0;
  }
  // Whole image visible, centred.
  fit() {
    const cw = this.canvas.width, ch = this.canvas.height;
    this.scale = Math.min(cw / this.width, ch / this.height);
    this.ox = (cw - this.width * this.scale) / 2;
    this.oy = (ch - this.height * this.scale) / 2;
  }
  toImage(cx, cy) {
    return [(cx - this.ox) / this.scale - 0.5, (cy - this.oy) / this.scale - 0.5];
  }
  toCanvas(u, v) {
    return [(u + 0.5) * this.scale + this.ox, (v + 0.5) * this.scale + this.oy];
  }
  // Zooms by `factor` keeping canvas point (cx, cy) fixed.
  zoomAt(cx, cy, factor) {
    const s = Math.min(64, Math.max(0.05, this.scale * factor));
    const f = s / this.scale;
    this.ox = cx - (cx - this.ox) * f;
    this.oy = cy - (cy - this.oy) * f;
    this.scale = s;
  }
  pan(dx, dy) {
    this.ox += dx;
    this.oy += dy;
  }
  // Canvas coordinates of a mouse event.
  eventPoint(ev) {
    const r = this.canvas.getBoundingClientRect();
    return [(ev.clientX - r.left) * this.canvas.width / r.width, (ev.clientY - r.top) * this.canvas.height / r.height];
  }
  // Client (viewport) coordinates of an image point, for tests and tooltips.
  toClient(u, v) {
    const r = this.canvas.getBoundingClientRect();
    const [cx, cy] = this.toCanvas(u, v);
    return [r.left + cx * r.width / this.canvas.width, r.top + cy * r.height / this.canvas.height];
  }
  drawImage(ctx, source) {
    ctx.imageSmoothingEnabled = this.scale < 1;
    ctx.drawImage(source, this.ox, this.oy, this.width * this.scale, this.height * this.scale);
  }
}

// Resizes a canvas's backing store to its displayed size.
function fitCanvasToBox(canvas) {
  const r = canvas.getBoundingClientRect();
  const w = Math.max(1, Math.round(r.width)), h = Math.max(1, Math.round(r.height));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
    return true;
  }
  return false;
}

async function fetchJson(url, options) {
  const res = await fetch(url, options);
  const text = await res.text();
  let body = null;
  try { body = text ? JSON.parse(text) : null; } catch (e) { body = {error: text}; }
  if (!res.ok) throw new Error((body && body.error) || (res.status + ' ' + res.statusText));
  return body;
}

// Fills a <select> with kept versions [{id, bytes}] (newest first):
// "20261220T114501.123456Z" is shown as "2026-12-20 11:45:01 UTC (1234 B)".
function fillVersionList(select, versions) {
  select.textContent = '';
  for (const v of versions) {
    const option = document.createElement('option');
    option.value = v.id;
    const m = /^(\d{4})(\d\d)(\d\d)T(\d\d)(\d\d)(\d\d)/.exec(v.id);
    option.textContent = (m ? `${m[1]}-${m[2]}-${m[3]} ${m[4]}:${m[5]}:${m[6]} UTC` : v.id) + ` (${v.bytes} B)`;
    select.appendChild(option);
  }
}

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error('cannot load ' + url));
    img.src = url;
  });
}

// RGB of a label value: 0 none, 1 floor green, obstacles from a palette without green.
const OBSTACLE_PALETTE = [
  [230, 25, 75], [255, 140, 0], [0, 130, 200], [145, 30, 180], [240, 50, 230], [255, 225, 25],
  [128, 0, 0], [0, 0, 128], [170, 110, 40], [70, 240, 240], [250, 190, 212], [128, 128, 0]];
function labelColour(value) {
  if (value === 0) return null;
  if (value === 1) return [0, 200, 70];
  return OBSTACLE_PALETTE[(value - 2) % OBSTACLE_PALETTE.length];
}

function isTyping(ev) {
  const t = ev.target;
  return t && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT') && t.type !== 'range';
}
