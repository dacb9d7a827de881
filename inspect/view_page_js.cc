// The viewer page's style sheet, error hook and player script (inspect/view_page.h). The
// script reads the JSON of <script id="clip-data"> (inspect/view.cc: ViewDataJson), decodes
// the base64 quantised arrays, and draws on 2D canvases with its own perspective projection
// (no WebGL: headless browsers without a GPU have none). World: metres, Y up.
#include "inspect/view_page.h"

namespace mocapforge::inspect {

const char kViewPageStyle[] = R"CSS(
body { font-family: DejaVu Sans, Liberation Sans, Arial, Helvetica, sans-serif; margin: 10px 12px; color: #222;
       background: #ffffff; }
header h1 { font-size: 18px; margin: 0 0 2px 0; }
header .info { font-size: 12.5px; color: #444; margin: 0 0 6px 0; }
#stage { width: 100%; }
canvas { display: block; }
#view { border: 1px solid #c8ccd0; cursor: grab; touch-action: none; }
#timeline { border: 1px solid #c8ccd0; border-top: none; cursor: pointer; touch-action: none; }
#controls { display: flex; align-items: center; gap: 12px; font-size: 13px; padding: 5px 0; }
#controls button { width: 64px; }
#scrub { flex: 1; }
#counter { font-variant-numeric: tabular-nums; min-width: 190px; }
.help { font-size: 11.5px; color: #555; margin: 4px 0; }
#errors { color: #b00020; background: #fff0f0; padding: 4px; }
)CSS";

const char kViewPageErrorHook[] = R"JS(
window.viewErrors = [];
function viewError(message) {
  window.viewErrors.push(String(message));
  var el = document.getElementById('errors');
  if (el) { el.hidden = false; el.textContent = window.viewErrors.join('\n'); }
}
window.onerror = function (message, source, line, column) {
  viewError('error: ' + message + ' (line ' + line + ', column ' + column + ')');
};
window.addEventListener('unhandledrejection', function (e) { viewError('unhandled rejection: ' + e.reason); });
(function () {
  var original = console.error;
  console.error = function () {
    viewError('console.error: ' + Array.prototype.join.call(arguments, ' '));
    return original.apply(console, arguments);
  };
})();
document.addEventListener('DOMContentLoaded', function () {
  var el = document.getElementById('errors');
  if (el && window.viewErrors.length) { el.hidden = false; el.textContent = window.viewErrors.join('\n'); }
});
)JS";

const char kViewPageScript[] = R"JS(
'use strict';
(function () {
const D = JSON.parse(document.getElementById('clip-data').textContent);
const F = D.frames, J = D.joints.length, STEP = D.trajectory_step;
const BG = [238, 242, 245];
const BG_CSS = 'rgb(' + BG.join(',') + ')';
const SIDE = ['#2b2b2b', '#1f5fae', '#d1495b'];
const GAIT_COLOUR = ['#bdbdbd', '#8cc084', '#f5a65b', '#b48ecf', '#c9a27e'];
const CONTACT_NAME = ['L heel', 'L toe', 'R heel', 'R toe'];

// ---- data ----
function bytes(b64) {
  const s = atob(b64), u = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
  return u;
}
function int16(b64, lo, hi) {
  const u = bytes(b64), n = u.length >> 1, out = new Float32Array(n), span = hi > lo ? hi - lo : 1;
  for (let i = 0; i < n; ++i) {
    let q = u[2 * i] | (u[2 * i + 1] << 8);
    if (q >= 32768) q -= 65536;
    out[i] = lo + (q + 32767) * span / 65534;
  }
  return out;
}
const PX = int16(D.x_i16, D.box_lo[0], D.box_hi[0]);
const PY = int16(D.y_i16, D.box_lo[1], D.box_hi[1]);
const PZ = int16(D.z_i16, D.box_lo[2], D.box_hi[2]);
const ROOT_X = int16(D.root_x_i16, D.box_lo[0], D.box_hi[0]);
const ROOT_Z = int16(D.root_z_i16, D.box_lo[2], D.box_hi[2]);
const FACING = int16(D.facing_i16, -Math.PI, Math.PI);
const CONTACTS = bytes(D.contacts_u8), PHASE = bytes(D.phase_u8);
const GAITS = D.gait.map(function (g) { return { name: g.name, cls: bytes(g.classes_u8) }; });
if (PX.length !== F * J || ROOT_X.length !== F || CONTACTS.length !== F) throw new Error('clip data sizes do not match');

const T = D.terrain, M = T.map;
let MAP = null;
if (M) {
  const u = bytes(M.heights_u16), range = M.hi > M.lo ? M.hi - M.lo : 1;
  MAP = new Float32Array(M.width * M.depth);
  for (let i = 0; i < MAP.length; ++i) {
    const q = u[2 * i] | (u[2 * i + 1] << 8);
    MAP[i] = q === 65535 ? NaN : M.lo + q * range / 65534;
  }
}
function mapAt(ix, iz) {
  if (ix < 0 || iz < 0 || ix >= M.width || iz >= M.depth) return NaN;
  return MAP[iz * M.width + ix];
}
// Terrain height under (x, z): bilinear over the finite map samples, else the plane.
function groundAt(x, z) {
  if (!MAP) return T.floor_m;
  const fx = (x - M.origin_x) / M.cell_m, fz = (z - M.origin_z) / M.cell_m;
  const x0 = Math.floor(fx), z0 = Math.floor(fz), tx = fx - x0, tz = fz - z0;
  let sum = 0, weight = 0;
  const corners = [[0, 0, (1 - tx) * (1 - tz)], [1, 0, tx * (1 - tz)], [0, 1, (1 - tx) * tz], [1, 1, tx * tz]];
  for (const c of corners) {
    const h = mapAt(x0 + c[0], z0 + c[1]);
    if (Number.isFinite(h)) { sum += h * c[2]; weight += c[2]; }
  }
  return weight > 1e-6 ? sum / weight : T.floor_m;
}

// ---- camera ----
const view = document.getElementById('view'), ctx = view.getContext('2d');
const timeline = document.getElementById('timeline'), tctx = timeline.getContext('2d');
const cam = { yaw: FACING[0] + 1.1, pitch: 0.35, dist: 4.2, fov: 50 * Math.PI / 180 };
let W = view.width, H = view.height, eye, fwd, right, up, focal;
function setCamera(target) {
  const cp = Math.cos(cam.pitch);
  eye = [target[0] + cam.dist * cp * Math.sin(cam.yaw), target[1] + cam.dist * Math.sin(cam.pitch),
         target[2] + cam.dist * cp * Math.cos(cam.yaw)];
  fwd = [target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]];
  const n = Math.hypot(fwd[0], fwd[1], fwd[2]);
  fwd = fwd.map(function (v) { return v / n; });
  right = [-fwd[2], 0, fwd[0]];  // fwd x (0, 1, 0)
  const r = Math.hypot(right[0], right[2]) || 1;
  right = [right[0] / r, 0, right[2] / r];
  up = [right[1] * fwd[2] - right[2] * fwd[1], right[2] * fwd[0] - right[0] * fwd[2], right[0] * fwd[1] - right[1] * fwd[0]];
  focal = 0.5 * H / Math.tan(0.5 * cam.fov);
}
// World point -> [x, y, depth] in canvas pixels, or null behind the near plane.
function project(x, y, z) {
  const dx = x - eye[0], dy = y - eye[1], dz = z - eye[2];
  const d = dx * fwd[0] + dy * fwd[1] + dz * fwd[2];
  if (d < 0.1) return null;
  return [0.5 * W + focal * (dx * right[0] + dz * right[2]) / d,
          0.5 * H - focal * (dx * up[0] + dy * up[1] + dz * up[2]) / d, d];
}

// ---- terrain ----
const RAMP = [[0.00, 0x9c, 0xc9, 0xa6], [0.30, 0xd3, 0xe6, 0xb4], [0.55, 0xf3, 0xe3, 0xa6], [0.80, 0xdc, 0xb5, 0x84],
              [1.00, 0xb0, 0x84, 0x62]];
function ramp(t) {
  t = Math.min(1, Math.max(0, t));
  let k = 0;
  while (k < 3 && t > RAMP[k + 1][0]) ++k;
  const u = (t - RAMP[k][0]) / (RAMP[k + 1][0] - RAMP[k][0]);
  return [1, 2, 3].map(function (c) { return RAMP[k][c] + u * (RAMP[k + 1][c] - RAMP[k][c]); });
}
const LIGHT = (function () { const l = [0.45, 1.0, 0.3], n = Math.hypot(l[0], l[1], l[2]); return l.map(function (v) { return v / n; }); })();
function shadeColour(rgb, normal, depth) {
  const lambert = Math.max(0, normal[0] * LIGHT[0] + normal[1] * LIGHT[1] + normal[2] * LIGHT[2]);
  const s = 0.6 + 0.4 * lambert, fog = Math.min(0.75, Math.max(0, (depth - 7) / 14));
  const c = rgb.map(function (v, i) { return Math.round((v * s) * (1 - fog) + BG[i] * fog); });
  return 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
}
// Quads of the terrain around the target, far to near: [corners (4 projected points), colour].
function terrainQuads(target, radius) {
  const quads = [];
  const push = function (xs, zs, hs, rgb) {
    const p = [];
    for (let k = 0; k < 4; ++k) {
      const q = project(xs[k], hs[k], zs[k]);
      if (!q) return;
      p.push(q);
    }
    const cs = Math.hypot(xs[1] - xs[0], zs[1] - zs[0]) || 1;
    const gx = (hs[1] - hs[0] + hs[2] - hs[3]) / (2 * cs), gz = (hs[3] - hs[0] + hs[2] - hs[1]) / (2 * cs);
    const n = Math.hypot(gx, 1, gz), depth = 0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2]);
    quads.push([p, shadeColour(rgb, [-gx / n, 1 / n, -gz / n], depth), depth]);
  };
  if (MAP) {
    const stride = Math.max(1, Math.ceil(2 * radius / M.cell_m / 64)), cs = M.cell_m;
    const lo = M.lo, range = M.hi > M.lo ? M.hi - M.lo : 1;
    const i0 = Math.max(0, Math.floor((target[0] - radius - M.origin_x) / cs / stride) * stride);
    const k0 = Math.max(0, Math.floor((target[2] - radius - M.origin_z) / cs / stride) * stride);
    for (let iz = k0; iz + stride < M.depth && M.origin_z + iz * cs < target[2] + radius; iz += stride) {
      for (let ix = i0; ix + stride < M.width && M.origin_x + ix * cs < target[0] + radius; ix += stride) {
        const hs = [mapAt(ix, iz), mapAt(ix + stride, iz), mapAt(ix + stride, iz + stride), mapAt(ix, iz + stride)];
        if (!hs.every(Number.isFinite)) continue;
        const x0 = M.origin_x + ix * cs, z0 = M.origin_z + iz * cs, x1 = x0 + stride * cs, z1 = z0 + stride * cs;
        if (Math.hypot(0.5 * (x0 + x1) - target[0], 0.5 * (z0 + z1) - target[2]) > radius) continue;
        push([x0, x1, x1, x0], [z0, z0, z1, z1], hs, ramp((0.25 * (hs[0] + hs[1] + hs[2] + hs[3]) - lo) / range));
      }
    }
  } else {
    const tile = 0.5, h = T.floor_m;
    const a0 = Math.floor((target[0] - radius) / tile), a1 = Math.ceil((target[0] + radius) / tile);
    const b0 = Math.floor((target[2] - radius) / tile), b1 = Math.ceil((target[2] + radius) / tile);
    for (let b = b0; b < b1; ++b) {
      for (let a = a0; a < a1; ++a) {
        const x0 = a * tile, z0 = b * tile, x1 = x0 + tile, z1 = z0 + tile;
        if (Math.hypot(x0 + 0.5 * tile - target[0], z0 + 0.5 * tile - target[2]) > radius) continue;
        push([x0, x1, x1, x0], [z0, z0, z1, z1], [h, h, h, h], (a + b) % 2 === 0 ? [222, 226, 229] : [200, 206, 211]);
      }
    }
  }
  quads.sort(function (p, q) { return q[2] - p[2]; });
  return quads;
}
function drawTerrain(target) {
  const quads = terrainQuads(target, 8);
  ctx.lineWidth = 0.6;
  for (const q of quads) {
    const p = q[0];
    ctx.beginPath();
    ctx.moveTo(p[0][0], p[0][1]);
    for (let k = 1; k < 4; ++k) ctx.lineTo(p[k][0], p[k][1]);
    ctx.closePath();
    ctx.fillStyle = q[1];
    ctx.strokeStyle = q[1];
    ctx.fill();
    ctx.stroke();
  }
  return quads.length;
}

// ---- the 3D view of one frame ----
function jointPoint(f, j) { const i = f * J + j; return [PX[i], PY[i], PZ[i]]; }
function line(a, b, colour, width) {
  if (!a || !b) return false;
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.moveTo(a[0], a[1]);
  ctx.lineTo(b[0], b[1]);
  ctx.stroke();
  return true;
}
function disc(p, r, fill, stroke, width) {
  if (!p) return false;
  ctx.beginPath();
  ctx.arc(p[0], p[1], r, 0, 2 * Math.PI);
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = width || 1; ctx.stroke(); }
  return true;
}
function arrow(a, b, colour) {
  if (!line(a, b, colour, 2)) return;
  const dx = b[0] - a[0], dy = b[1] - a[1], n = Math.hypot(dx, dy);
  if (n < 1) return;
  const ux = dx / n, uy = dy / n, s = Math.min(7, 0.6 * n);
  ctx.fillStyle = colour;
  ctx.beginPath();
  ctx.moveTo(b[0], b[1]);
  ctx.lineTo(b[0] - s * ux - 0.55 * s * uy, b[1] - s * uy + 0.55 * s * ux);
  ctx.lineTo(b[0] - s * ux + 0.55 * s * uy, b[1] - s * uy - 0.55 * s * ux);
  ctx.closePath();
  ctx.fill();
}
function drawTrajectory(f) {
  let drawn = 0, previous = null;
  for (let s = 0; s < 12; ++s) {
    const k = Math.min(F - 1, Math.max(0, f + (s - 6) * STEP));
    const x = ROOT_X[k], z = ROOT_Z[k], a = FACING[k], y = groundAt(x, z) + 0.02;
    const p = project(x, y, z);
    const colour = s < 6 ? '#00897b' : s === 6 ? '#111111' : '#e76f51';
    if (previous && p) line(previous, p, 'rgba(40,40,40,0.45)', 1.2);
    arrow(p, project(x + 0.3 * Math.sin(a), y, z + 0.3 * Math.cos(a)), colour);
    if (disc(p, s === 6 ? 5 : 3.5, colour, '#ffffff', 1)) ++drawn;
    previous = p;
  }
  return drawn;
}
function drawSkeleton(f) {
  const P = [], S = [];
  for (let j = 0; j < J; ++j) {
    const q = jointPoint(f, j);
    P.push(project(q[0], q[1], q[2]));
    S.push(project(q[0], groundAt(q[0], q[2]) + 0.005, q[2]));
  }
  ctx.lineCap = 'round';
  for (let j = 0; j < J; ++j) if (D.parents[j] >= 0) line(S[D.parents[j]], S[j], 'rgba(0,0,0,0.16)', 4);
  let bones = 0;
  for (let j = 0; j < J; ++j) {
    if (D.parents[j] >= 0 && line(P[D.parents[j]], P[j], SIDE[D.side[j]], 3.5)) ++bones;
  }
  for (let j = 0; j < J; ++j) disc(P[j], 2.2, '#444444');
  let lit = 0;
  for (let c = 0; c < 4; ++c) {
    const p = P[D.contact_joints[c]];
    if ((CONTACTS[f] >> c) & 1) {
      if (disc(p, 7.5, '#ffc107', '#8a5a00', 2)) ++lit;
    } else {
      disc(p, 4.5, '#ffffff', '#888888', 1.5);
    }
  }
  return { bones: bones, lit: lit };
}
function gaitName(g, f) { return D.gait_classes[GAITS[g].cls[f]]; }
function drawFrame(f) {
  ctx.fillStyle = BG_CSS;
  ctx.fillRect(0, 0, W, H);
  const rx = ROOT_X[f], rz = ROOT_Z[f];
  setCamera([rx, groundAt(rx, rz) + 0.9, rz]);
  const cells = drawTerrain([rx, 0, rz]);
  const samples = drawTrajectory(f);
  const sk = drawSkeleton(f);
  ctx.fillStyle = '#222222';
  ctx.font = '13px DejaVu Sans, Arial, sans-serif';
  let down = [];
  for (let c = 0; c < 4; ++c) if ((CONTACTS[f] >> c) & 1) down.push(CONTACT_NAME[c]);
  ctx.fillText('frame ' + f + ' of ' + (F - 1) + '   t = ' + (f / D.fps).toFixed(2) + ' s   gait: ' + gaitName(0, f) +
               '   phase ' + (PHASE[f] / 256).toFixed(2) + '   contacts: ' + (down.length ? down.join(', ') : 'none'), 10, 20);
  ctx.fillStyle = '#555555';
  ctx.fillText(T.mode === 'floor' ? 'flat floor estimate' : T.mode + ' terrain, variant ' + T.variant + ' of ' + T.variants, 10, 38);
  return { cells: cells, samples: samples, bones: sk.bones, lit: sk.lit };
}

// ---- timeline ----
const TL = { left: 128, top: 6, band: 16, bar: 9, gap: 3, bottom: 0 };
let timelineBase = null;
function tlX(f) { return TL.left + (timeline.width - TL.left - 10) * f / Math.max(F - 1, 1); }
function runs(value) {  // [begin, end, value] of equal value(f)
  const out = [];
  let b = 0;
  for (let f = 1; f <= F; ++f) {
    if (f === F || value(f) !== value(b)) { out.push([b, f, value(b)]); b = f; }
  }
  return out;
}
function drawTimelineBase() {
  const c = document.createElement('canvas');
  c.width = timeline.width;
  c.height = timeline.height;
  const g = c.getContext('2d');
  g.fillStyle = '#ffffff';
  g.fillRect(0, 0, c.width, c.height);
  g.font = '11px DejaVu Sans, Arial, sans-serif';
  g.textBaseline = 'middle';
  let y = TL.top;
  const label = function (text, yy) { g.fillStyle = '#333333'; g.textAlign = 'right'; g.fillText(text, TL.left - 6, yy); };
  for (let k = 0; k < GAITS.length; ++k) {
    label('gait ' + GAITS[k].name, y + TL.band / 2);
    for (const r of runs(function (f) { return GAITS[k].cls[f]; })) {
      const a = tlX(r[0]), b = tlX(r[1]);
      g.fillStyle = GAIT_COLOUR[r[2]];
      g.fillRect(a, y, Math.max(b - a, 1), TL.band);
      if (b - a > 34) { g.fillStyle = '#333333'; g.textAlign = 'center'; g.fillText(D.gait_classes[r[2]], 0.5 * (a + b), y + TL.band / 2); }
    }
    y += TL.band + TL.gap;
  }
  y += 2;
  for (let c4 = 0; c4 < 4; ++c4) {
    label(CONTACT_NAME[c4], y + TL.bar / 2);
    g.fillStyle = '#f1f1f1';
    g.fillRect(TL.left, y, tlX(F - 1) - TL.left, TL.bar);
    for (const r of runs(function (f) { return (CONTACTS[f] >> c4) & 1; })) {
      if (!r[2]) continue;
      g.fillStyle = c4 < 2 ? '#1f5fae' : '#d1495b';
      g.fillRect(tlX(r[0]), y, Math.max(tlX(r[1]) - tlX(r[0]), 1), TL.bar);
    }
    y += TL.bar + TL.gap;
  }
  y += 2;
  const ph = 28;
  label('phase', y + ph / 2);
  g.strokeStyle = '#dddddd';
  g.strokeRect(TL.left, y, tlX(F - 1) - TL.left, ph);
  g.fillStyle = '#6a4c93';  // one dot per frame: phase need not be smooth (standing frames)
  for (let f = 0; f < F; ++f) g.fillRect(tlX(f) - 0.75, y + ph - 1 - (ph - 2) * PHASE[f] / 256 - 0.75, 1.5, 1.5);
  const bottom = y + ph;
  TL.bottom = bottom;
  g.setLineDash([4, 3]);
  g.strokeStyle = '#555555';
  g.lineWidth = 1;
  for (const s of T.segments) {
    if (s.begin <= 0) continue;
    g.beginPath();
    g.moveTo(tlX(s.begin) + 0.5, TL.top);
    g.lineTo(tlX(s.begin) + 0.5, bottom);
    g.stroke();
  }
  g.setLineDash([]);
  y = bottom + 10;
  g.fillStyle = '#333333';
  g.textAlign = 'center';
  const seconds = (F - 1) / D.fps, tick = seconds > 40 ? 5 : seconds > 12 ? 2 : seconds > 4 ? 1 : 0.5;
  for (let t = 0; t <= seconds + 1e-9; t += tick) {
    const px = tlX(t * D.fps);
    g.fillRect(px, bottom, 1, 4);
    g.fillText(t.toFixed(tick < 1 ? 1 : 0) + ' s', px, y);
  }
  let lx = TL.left;
  g.textAlign = 'left';
  y += 15;
  for (let k = 0; k < 5; ++k) {
    g.fillStyle = GAIT_COLOUR[k];
    g.fillRect(lx, y - 5, 12, 10);
    g.fillStyle = '#333333';
    g.fillText(D.gait_classes[k], lx + 16, y);
    lx += 70;
  }
  if (T.segments.length > 1) g.fillText('dashed: terrain segment boundaries', lx + 10, y);
  timelineBase = c;
}
function drawTimeline(f) {
  if (!timelineBase || timelineBase.width !== timeline.width || timelineBase.height !== timeline.height) drawTimelineBase();
  tctx.drawImage(timelineBase, 0, 0);
  const x = tlX(f);
  tctx.fillStyle = '#e00000';
  tctx.fillRect(x - 1, 0, 2, TL.bottom + 2);
}

// ---- measurement for tests: written into #status when paused ----
const status = document.getElementById('status');
function countAndHash(c) {
  const img = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0, h = 0x811c9dc5;
  const bg = c === view ? BG : [255, 255, 255];
  for (let i = 0; i < img.length; i += 4) {
    if (img[i] !== bg[0] || img[i + 1] !== bg[1] || img[i + 2] !== bg[2]) ++n;
    h = Math.imul(h ^ (img[i] | (img[i + 1] << 8) | (img[i + 2] << 16)), 16777619);
  }
  return [n, (h >>> 0).toString(16)];
}
function measure(info) {
  const v = countAndHash(view), t = countAndHash(timeline);
  status.dataset.frame = String(frame);
  status.dataset.nonbg = String(v[0]);
  status.dataset.hash = v[1];
  status.dataset.pixels = String(view.width * view.height);
  status.dataset.timelineNonbg = String(t[0]);
  status.dataset.lit = String(info.lit);
  status.dataset.contacts = String(CONTACTS[frame]);
  status.dataset.samples = String(info.samples);
  status.dataset.bones = String(info.bones);
  status.dataset.cells = String(info.cells);
  status.dataset.drawMs = info.ms.toFixed(1);
  const r = view.getBoundingClientRect();
  status.dataset.rect = [r.left, r.top, r.width, r.height].map(Math.round).join(',');
  status.dataset.ready = '1';
}

// ---- player ----
const play = document.getElementById('play'), speed = document.getElementById('speed');
const scrub = document.getElementById('scrub'), counter = document.getElementById('counter');
let frame = 0, playing = false, position = 0, last = null;
function draw() {
  const started = performance.now();
  const info = drawFrame(frame);
  info.ms = performance.now() - started;
  drawTimeline(frame);
  counter.textContent = 'frame ' + frame + ' / ' + (F - 1) + '  ·  ' + (frame / D.fps).toFixed(2) + ' s';
  if (!playing) measure(info);
}
function setFrame(n) {
  frame = Math.min(F - 1, Math.max(0, Math.round(Number(n) || 0)));
  position = frame;
  scrub.value = String(frame);
  draw();
}
function tick(ts) {
  if (!playing) return;
  if (last !== null) {
    position += (ts - last) / 1000 * D.fps * Number(speed.value);
    if (position > F - 1) position = 0;
  }
  last = ts;
  const n = Math.floor(position);
  if (n !== frame) { frame = n; scrub.value = String(n); draw(); }
  requestAnimationFrame(tick);
}
function setPlaying(on) {
  playing = on;
  play.textContent = on ? 'Pause' : 'Play';
  last = null;
  position = frame;
  if (on) requestAnimationFrame(tick); else draw();
}
play.addEventListener('click', function () { setPlaying(!playing); });
scrub.addEventListener('input', function () { if (playing) setPlaying(false); setFrame(scrub.value); });
document.addEventListener('keydown', function (e) {
  if (e.target && e.target.tagName === 'SELECT') return;
  if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
  if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
    e.preventDefault();
    if (playing) setPlaying(false);
    setFrame(frame + (e.key === 'ArrowRight' ? 1 : -1));
  }
});
let drag = null;
view.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY]; view.setPointerCapture(e.pointerId); });
view.addEventListener('pointerup', function () { drag = null; });
view.addEventListener('pointermove', function (e) {
  if (!drag) return;
  cam.yaw -= (e.clientX - drag[0]) * 0.008;
  cam.pitch = Math.min(1.5, Math.max(0.03, cam.pitch + (e.clientY - drag[1]) * 0.006));
  drag = [e.clientX, e.clientY];
  if (!playing) draw();
});
view.addEventListener('wheel', function (e) {
  e.preventDefault();
  cam.dist = Math.min(40, Math.max(1.2, cam.dist * Math.exp(e.deltaY * 0.0015)));
  if (!playing) draw();
}, { passive: false });
let seeking = false;
function seek(e) {
  const r = timeline.getBoundingClientRect();
  const x = (e.clientX - r.left) * timeline.width / r.width;
  setFrame((x - TL.left) / (timeline.width - TL.left - 10) * (F - 1));
}
timeline.addEventListener('pointerdown', function (e) {
  seeking = true;
  timeline.setPointerCapture(e.pointerId);
  if (playing) setPlaying(false);
  seek(e);
});
timeline.addEventListener('pointermove', function (e) { if (seeking) seek(e); });
timeline.addEventListener('pointerup', function () { seeking = false; });
function resize() {
  const width = Math.max(640, Math.min(1800, document.getElementById('stage').clientWidth - 2));
  if (width !== view.width) { view.width = width; timeline.width = width; }
  const rows = TL.top + GAITS.length * (TL.band + TL.gap) + 2 + 4 * (TL.bar + TL.gap) + 2 + 28 + 40;
  if (timeline.height !== rows) timeline.height = rows;
  W = view.width;
  H = view.height;
}
window.addEventListener('resize', function () { resize(); draw(); });
function fromHash() {
  const value = function (key) {
    const m = new RegExp('(?:^#|&)' + key + '=(-?[0-9.]+)').exec(location.hash);
    return m ? Number(m[1]) : NaN;
  };
  if (Number.isFinite(value('dist'))) cam.dist = Math.min(40, Math.max(1.2, value('dist')));
  if (Number.isFinite(value('yaw'))) cam.yaw = value('yaw') * Math.PI / 180;
  if (Number.isFinite(value('pitch'))) cam.pitch = Math.min(1.5, Math.max(0.03, value('pitch') * Math.PI / 180));
  const m = /(?:^#|&)frame=(\d+)/.exec(location.hash);
  if (!m) return false;
  if (playing) setPlaying(false);
  setFrame(m[1]);
  return true;
}
window.addEventListener('hashchange', fromHash);
resize();
if (!fromHash()) { setFrame(0); setPlaying(true); }
})();
)JS";

}  // namespace mocapforge::inspect
