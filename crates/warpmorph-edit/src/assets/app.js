// warpmorph edit: the page. Points are pixel coordinates with pixel centres at integers; both
// panes share one view (zoom, pan) so corresponding places stay side by side.
"use strict";

const $ = (id) => document.getElementById(id);
const S = {
  kind: "points", // "points" | "grid" (nodes move, none come or go) | "lines" (pairs 2k, 2k+1 are line k's ends)
  pairs: [], // {from, a: [x, y], b: [x, y]}
  width: 0, height: 0,
  mesh: null, // {a, b, triangles, folds}
  undo: [], redo: [],
  dirty: false,
  selected: null, // {i, side}
  pending: null, // {a: [x, y], predicted: [x, y] | null}
  drag: null, // {i, side, moved, before}
  pan: null, // {x, y, ox, oy, moved, side, start}
};
const view = { zoom: 1, ox: 0, oy: 0 };
const images = { a: new Image(), b: new Image() };
const canvases = { a: $("a"), b: $("b") };

function status(text, ok) {
  const s = $("status");
  s.textContent = text;
  s.className = ok ? "ok" : "";
}

function copyPairs(p) { return p.map((q) => ({ from: q.from, a: [...q.a], b: [...q.b] })); }
function snapshot() { return copyPairs(S.pairs); }

function colour(i) { return `hsl(${(i * 137.508) % 360}, 85%, 60%)`; }

// Screen position (CSS px within the canvas) of image point (x, y), and back.
function toCanvas(x, y) { return [view.ox + (x + 0.5) * view.zoom, view.oy + (y + 0.5) * view.zoom]; }
function toImage(cx, cy) {
  let x = (cx - view.ox) / view.zoom - 0.5;
  let y = (cy - view.oy) / view.zoom - 0.5;
  // A click inside pixel (x, y) gives its centre when pixels are small on screen; zoomed in,
  // tenths of a pixel.
  const q = view.zoom <= 2 ? 1 : 10;
  x = Math.round(x * q) / q;
  y = Math.round(y * q) / q;
  return [x === 0 ? 0 : x, y === 0 ? 0 : y];
}
function eventPos(canvas, e) {
  const r = canvas.getBoundingClientRect();
  return [e.clientX - r.left, e.clientY - r.top];
}

function fit() {
  const c = canvases.a;
  const w = c.clientWidth, h = c.clientHeight;
  if (!S.width || !w || !h) return;
  view.zoom = Math.min(w / S.width, h / S.height) * 0.98;
  view.ox = (w - S.width * view.zoom) / 2;
  view.oy = (h - S.height * view.zoom) / 2;
  draw();
}

function resize() {
  const dpr = window.devicePixelRatio || 1;
  for (const c of Object.values(canvases)) {
    c.width = Math.max(1, Math.round(c.clientWidth * dpr));
    c.height = Math.max(1, Math.round(c.clientHeight * dpr));
  }
  draw();
}

function drawSide(side) {
  const c = canvases[side];
  const ctx = c.getContext("2d");
  const dpr = window.devicePixelRatio || 1;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = "#111";
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.imageSmoothingEnabled = view.zoom < 1;
  if (images[side].complete && images[side].naturalWidth) {
    ctx.drawImage(images[side], view.ox, view.oy, S.width * view.zoom, S.height * view.zoom);
  }
  const m = S.mesh;
  if (m) {
    const pts = m[side];
    const folded = new Set(m.folds.map((t) => t.join(",")));
    ctx.lineWidth = 1;
    const outline = m.edges.length === 0;
    for (const [i, j] of m.edges) {
      const [p, q] = [toCanvas(pts[i][0], pts[i][1]), toCanvas(pts[j][0], pts[j][1])];
      ctx.beginPath();
      ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]);
      ctx.strokeStyle = S.kind === "lines" ? colour(i >> 1) : "rgba(255, 255, 255, 0.7)";
      ctx.lineWidth = S.kind === "lines" ? 2.5 : 1;
      ctx.stroke();
      if (S.kind === "lines") {
        // An arrowhead at the line's end: lines have a direction.
        const a = Math.atan2(q[1] - p[1], q[0] - p[0]);
        ctx.beginPath();
        ctx.moveTo(q[0], q[1]);
        ctx.lineTo(q[0] - 10 * Math.cos(a - 0.4), q[1] - 10 * Math.sin(a - 0.4));
        ctx.lineTo(q[0] - 10 * Math.cos(a + 0.4), q[1] - 10 * Math.sin(a + 0.4));
        ctx.closePath();
        ctx.fillStyle = colour(i >> 1);
        ctx.fill();
      }
    }
    ctx.lineWidth = 1;
    for (const t of m.triangles) {
      const [p, q, r] = t.map((i) => toCanvas(pts[i][0], pts[i][1]));
      ctx.beginPath();
      ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.lineTo(r[0], r[1]); ctx.closePath();
      if (folded.has(t.join(","))) {
        ctx.fillStyle = "rgba(255, 40, 40, 0.35)";
        ctx.fill();
        ctx.strokeStyle = "rgba(255, 60, 60, 0.95)";
        ctx.stroke();
      } else if (outline) {
        ctx.strokeStyle = "rgba(255, 255, 255, 0.45)";
        ctx.stroke();
      }
    }
    // Border points: fixed, grey squares.
    ctx.fillStyle = "#9aa0a6";
    for (let i = S.pairs.length; i < pts.length; i++) {
      const [x, y] = toCanvas(pts[i][0], pts[i][1]);
      ctx.fillRect(x - 3, y - 3, 6, 6);
    }
  }
  ctx.font = "bold 12px system-ui, sans-serif";
  S.pairs.forEach((p, i) => {
    const [x, y] = toCanvas(p[side][0], p[side][1]);
    const sel = S.selected && S.selected.i === i;
    const k = S.kind === "lines" ? i >> 1 : i;
    ctx.beginPath();
    ctx.arc(x, y, sel ? 6 : S.kind === "grid" ? 3 : 4, 0, 2 * Math.PI);
    ctx.fillStyle = S.kind === "grid" ? "#8ab4f8" : colour(k);
    ctx.fill();
    ctx.lineWidth = sel ? 2.5 : 1;
    ctx.strokeStyle = sel ? "#fff" : "#000";
    ctx.stroke();
    if (S.kind === "grid" || (S.kind === "lines" && i % 2 === 1)) return;
    ctx.fillStyle = "#000";
    ctx.fillText(String(k + 1), x + 7, y - 5);
    ctx.fillStyle = colour(k);
    ctx.fillText(String(k + 1), x + 6, y - 6);
  });
  if (S.pending) {
    const marks = side === "a"
      ? S.pending.a
      : S.pending.predicted.map((q, n) => (n < S.pending.b.length ? S.pending.b[n] : q));
    marks.forEach((at, n) => {
      if (!at) return;
      const [x, y] = toCanvas(at[0], at[1]);
      ctx.beginPath();
      ctx.arc(x, y, 7, 0, 2 * Math.PI);
      ctx.setLineDash(side === "b" && n >= S.pending.b.length ? [4, 3] : []);
      ctx.lineWidth = 2;
      ctx.strokeStyle = "#fdd663";
      ctx.stroke();
      ctx.setLineDash([]);
    });
  }
}

function draw() { drawSide("a"); drawSide("b"); }

// The partner on B of a point on A: through the mesh triangle that holds it, else the nearest
// point's offset.
function predict(p) {
  const m = S.mesh;
  if (!m) return [...p];
  for (const [i, j, k] of m.triangles) {
    const [a, b, c] = [m.a[i], m.a[j], m.a[k]];
    const d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
    if (Math.abs(d) < 1e-12) continue;
    const l1 = ((b[1] - c[1]) * (p[0] - c[0]) + (c[0] - b[0]) * (p[1] - c[1])) / d;
    const l2 = ((c[1] - a[1]) * (p[0] - c[0]) + (a[0] - c[0]) * (p[1] - c[1])) / d;
    const l3 = 1 - l1 - l2;
    if (l1 >= -1e-9 && l2 >= -1e-9 && l3 >= -1e-9) {
      const [A, B, C] = [m.b[i], m.b[j], m.b[k]];
      const r = (v) => Math.round(v * 10) / 10;
      return [r(l1 * A[0] + l2 * B[0] + l3 * C[0]), r(l1 * A[1] + l2 * B[1] + l3 * C[1])];
    }
  }
  // Outside every triangle (lines have none): the offset of the nearest pair.
  let best = null, bestD = Infinity;
  for (const q of S.pairs) {
    const d = Math.hypot(q.a[0] - p[0], q.a[1] - p[1]);
    if (d < bestD) { best = q; bestD = d; }
  }
  if (!best) return [...p];
  const r = (v) => Math.round(v * 10) / 10;
  return [r(p[0] + best.b[0] - best.a[0]), r(p[1] + best.b[1] - best.a[1])];
}

async function post(path, body) {
  return fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
    signal: body.signal,
  });
}

async function refreshMesh() {
  const r = await post("/api/mesh", { pairs: S.pairs });
  const j = await r.json();
  if (j.error) {
    status(j.error);
    S.meshError = true;
  } else {
    S.mesh = j;
    // A message about an earlier, broken set goes once the set is whole again.
    if (S.meshError) status(S.dirty ? "unsaved changes" : "");
    S.meshError = false;
  }
  draw();
}

let previewTimer = null, previewAbort = null, previewUrl = null, previewSeq = 0;
function schedulePreview() {
  clearTimeout(previewTimer);
  previewTimer = setTimeout(requestPreview, 30);
}
async function requestPreview() {
  if (previewAbort) previewAbort.abort();
  previewAbort = new AbortController();
  const seq = ++previewSeq;
  const t = Number($("t").value);
  try {
    const r = await fetch("/api/preview", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ t, pairs: S.pairs }),
      signal: previewAbort.signal,
    });
    if (!r.ok) { status(await r.text()); return; }
    const blob = await r.blob();
    if (seq !== previewSeq) return; // a later request wins
    if (previewUrl) URL.revokeObjectURL(previewUrl);
    previewUrl = URL.createObjectURL(blob);
    $("preview").src = previewUrl;
    $("preview").dataset.t = String(t);
    $("preview").dataset.seq = String(seq);
  } catch (e) {
    if (e.name !== "AbortError") status(String(e));
  }
}

function commit(before) {
  S.undo.push(before);
  S.redo = [];
  S.dirty = true;
  status("unsaved changes");
  refreshMesh();
  schedulePreview();
}

function restore(pairs) {
  S.pairs = pairs;
  S.selected = null;
  S.dirty = true;
  status("unsaved changes");
  refreshMesh();
  schedulePreview();
}
function undo() { if (S.undo.length) { S.redo.push(snapshot()); restore(S.undo.pop()); } }
function redo() { if (S.redo.length) { S.undo.push(snapshot()); restore(S.redo.pop()); } }

async function save() {
  const r = await post("/api/save", { pairs: S.pairs });
  if (!r.ok) { status(await r.text()); return; }
  const j = await r.json();
  S.pairs = j.pairs;
  S.undo = []; S.redo = [];
  S.dirty = false;
  status("saved", true);
  draw();
}

function hit(side, cx, cy) {
  let best = -1, bestD = 8;
  S.pairs.forEach((p, i) => {
    const [x, y] = toCanvas(p[side][0], p[side][1]);
    const d = Math.hypot(x - cx, y - cy);
    if (d <= bestD) { best = i; bestD = d; }
  });
  return best;
}

// A new pair (points: one click on A, one on B) or a new line (two clicks on A for its ends,
// then two on B). S.pending holds the ends placed so far on each side and the predicted ones.
function click(side, p) {
  if (S.kind === "grid") {
    status("grid nodes move but none come or go: drag a node");
    return;
  }
  const ends = S.kind === "lines" ? 2 : 1;
  if (side === "a") {
    if (S.pending && S.pending.b.length) return;
    if (!S.pending || S.pending.a.length === ends) S.pending = { a: [], b: [], predicted: [] };
    S.pending.a.push(p);
    S.pending.predicted = S.pending.a.map(predict);
    S.selected = null;
    status(S.pending.a.length < ends
      ? "now click the line's end on A"
      : "now click the partner on B (Enter accepts the dashed prediction, Esc cancels)");
    draw();
  } else if (S.pending && S.pending.a.length === ends) {
    S.pending.b.push(p);
    if (S.pending.b.length < ends) { status("now click the line's end on B"); draw(); return; }
    const before = snapshot();
    for (let n = 0; n < ends; n++) S.pairs.push({ from: null, a: S.pending.a[n], b: S.pending.b[n] });
    S.pending = null;
    S.selected = { i: S.pairs.length - 1, side: "b" };
    commit(before);
  } else {
    status(S.kind === "lines" ? "click the line's two ends on A first, then on B" : "click on A first, then on B");
  }
}

function loupe(side, e, cx, cy) {
  const l = $("loupe");
  const img = images[side];
  if (!img.naturalWidth) return;
  l.style.display = "block";
  l.style.left = `${e.clientX + 20}px`;
  l.style.top = `${e.clientY + 20}px`;
  const ctx = l.getContext("2d");
  const x = (cx - view.ox) / view.zoom - 0.5, y = (cy - view.oy) / view.zoom - 0.5;
  const n = 20; // image pixels across
  ctx.imageSmoothingEnabled = false;
  ctx.fillStyle = "#000";
  ctx.fillRect(0, 0, l.width, l.height);
  ctx.drawImage(img, x + 0.5 - n / 2, y + 0.5 - n / 2, n, n, 0, 0, l.width, l.height);
  ctx.strokeStyle = "#fdd663";
  ctx.beginPath();
  ctx.moveTo(l.width / 2, 0); ctx.lineTo(l.width / 2, l.height);
  ctx.moveTo(0, l.height / 2); ctx.lineTo(l.width, l.height / 2);
  ctx.stroke();
}

for (const side of ["a", "b"]) {
  const c = canvases[side];
  c.addEventListener("mousedown", (e) => {
    const [cx, cy] = eventPos(c, e);
    const i = hit(side, cx, cy);
    if (i >= 0) {
      S.drag = { i, side, moved: false, before: snapshot() };
      S.selected = { i, side };
      draw();
    } else {
      S.pan = { x: cx, y: cy, ox: view.ox, oy: view.oy, moved: false, side };
    }
  });
  c.addEventListener("mousemove", (e) => {
    const [cx, cy] = eventPos(c, e);
    loupe(side, e, cx, cy);
    if (S.drag && S.drag.side === side && e.buttons & 1) {
      S.drag.moved = true;
      S.pairs[S.drag.i][side] = toImage(cx, cy);
      draw();
    } else if (S.pan && e.buttons & 1) {
      const dx = cx - S.pan.x, dy = cy - S.pan.y;
      if (Math.hypot(dx, dy) > 3) S.pan.moved = true;
      if (S.pan.moved) { view.ox = S.pan.ox + dx; view.oy = S.pan.oy + dy; draw(); }
    }
  });
  c.addEventListener("mouseleave", () => { $("loupe").style.display = "none"; });
  c.addEventListener("mouseup", (e) => {
    const [cx, cy] = eventPos(c, e);
    if (S.drag) {
      if (S.drag.moved) commit(S.drag.before);
      S.drag = null;
    } else if (S.pan) {
      if (!S.pan.moved && S.pan.side === side) click(side, toImage(cx, cy));
      S.pan = null;
    }
  });
  c.addEventListener("wheel", (e) => {
    e.preventDefault();
    const [cx, cy] = eventPos(c, e);
    const f = Math.exp(-e.deltaY * 0.0015);
    view.ox = cx - (cx - view.ox) * f;
    view.oy = cy - (cy - view.oy) * f;
    view.zoom *= f;
    draw();
  }, { passive: false });
}

document.addEventListener("keydown", (e) => {
  const mod = e.ctrlKey || e.metaKey;
  if (mod && e.key.toLowerCase() === "s") { e.preventDefault(); save(); return; }
  if (mod && e.key.toLowerCase() === "z") { e.preventDefault(); e.shiftKey ? redo() : undo(); return; }
  if (mod && e.key.toLowerCase() === "y") { e.preventDefault(); redo(); return; }
  if (e.target.tagName === "INPUT") return;
  if (e.key === "Escape") { S.pending = null; status(S.dirty ? "unsaved changes" : ""); draw(); return; }
  if (e.key === "Enter" && S.pending && S.pending.a.length === (S.kind === "lines" ? 2 : 1)) {
    while (S.pending && S.pending.b.length < S.pending.a.length) click("b", S.pending.predicted[S.pending.b.length]);
    return;
  }
  if (e.key === "f" || e.key === "F") { fit(); return; }
  if ((e.key === "Delete" || e.key === "Backspace") && S.selected) {
    if (S.kind === "grid") { status("grid nodes move but none come or go"); return; }
    const before = snapshot();
    if (S.kind === "lines") S.pairs.splice(S.selected.i - (S.selected.i % 2), 2);
    else S.pairs.splice(S.selected.i, 1);
    S.selected = null;
    commit(before);
    return;
  }
  const step = e.shiftKey ? 0.1 : 1;
  const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
  if (moves[e.key] && S.selected) {
    e.preventDefault();
    const before = snapshot();
    const p = S.pairs[S.selected.i][S.selected.side];
    const r = (v) => Math.round(v * 100) / 100;
    S.pairs[S.selected.i][S.selected.side] = [r(p[0] + moves[e.key][0]), r(p[1] + moves[e.key][1])];
    commit(before);
  }
});

$("t").addEventListener("input", () => { $("tval").textContent = Number($("t").value).toFixed(2); schedulePreview(); });
$("save").addEventListener("click", save);
$("undo").addEventListener("click", undo);
$("redo").addEventListener("click", redo);
$("fit").addEventListener("click", fit);
window.addEventListener("resize", () => { resize(); });
window.addEventListener("beforeunload", (e) => { if (S.dirty) { e.preventDefault(); e.returnValue = ""; } });

// For tests and scripts: where an image point is on the page (client coordinates).
window.wm = {
  S, view,
  clientOf(side, x, y) {
    const r = canvases[side].getBoundingClientRect();
    const [cx, cy] = toCanvas(x, y);
    return [r.left + cx, r.top + cy];
  },
};

(async function start() {
  const st = await (await fetch("/api/state")).json();
  S.width = st.width; S.height = st.height; S.pairs = st.pairs; S.kind = st.kind;
  $("files").textContent = st.files.join("  ·  ");
  let loaded = 0;
  for (const side of ["a", "b"]) {
    images[side].onload = () => { if (++loaded === 2) { resize(); fit(); } };
    images[side].src = `/image/${side}`;
  }
  resize();
  await refreshMesh();
  schedulePreview();
  document.body.dataset.ready = "1";
})();
