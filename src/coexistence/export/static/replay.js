// Replay of a coexistence run: top view, side view of the full body, timeline, controls.
// The run's data is the JSON of the element #run-data; nothing is fetched from the network.
// State for tests on <body>: data-ready, data-errors, data-time (s, of the frame drawn),
// data-frame, data-scale (px/m), data-origin-x/-y (page px of the world origin),
// data-robot-x/-y (page px of the robot marker, the CoM).
"use strict";
(function () {
  const errors = [];
  function recordError(message) {
    errors.push(String(message));
    document.body.dataset.errors = String(errors.length);
    const box = document.getElementById("errors");
    if (box) { box.textContent = errors.join("\n"); box.hidden = false; }
  }
  window.addEventListener("error", (e) => recordError(e.message || e));
  window.addEventListener("unhandledrejection", (e) => recordError(e.reason));
  const consoleError = console.error.bind(console);
  console.error = (...args) => { recordError(args.join(" ")); consoleError(...args); };
  document.body.dataset.errors = "0";

  const D = JSON.parse(document.getElementById("run-data").textContent);
  const M = D.meta;
  const n = D.t.length;
  const ROBOT = "rgb(255, 200, 0)";  // the robot marker: a colour used by nothing else
  const col = (rgb, a) => `rgba(${Math.round(255 * rgb[0])}, ${Math.round(255 * rgb[1])}, ${Math.round(255 * rgb[2])}, ${a === undefined ? 1 : a})`;

  const top = document.getElementById("top");
  const side = document.getElementById("side");
  const timeline = document.getElementById("timeline");
  const scrubber = document.getElementById("scrubber");
  const playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const readout = document.getElementById("readout");
  const status = document.getElementById("status");

  let frame = 0;
  let time = D.t[0];
  let playing = false;
  let lastTick = null;

  // ---- top view transform: equal scale, world y up ----
  const bounds = [Infinity, Infinity, -Infinity, -Infinity];
  function grow(x, y) {
    if (x === null || y === null || !isFinite(x) || !isFinite(y)) return;
    bounds[0] = Math.min(bounds[0], x); bounds[1] = Math.min(bounds[1], y);
    bounds[2] = Math.max(bounds[2], x); bounds[3] = Math.max(bounds[3], y);
  }
  for (let i = 0; i < n; i++) grow(D.com[2 * i], D.com[2 * i + 1]);
  for (const f of D.footsteps) grow(f[1], f[2]);
  for (const p of D.people) for (let i = 0; i < n; i++) grow(p.xy[2 * i], p.xy[2 * i + 1]);
  for (const o of D.obstacles) {
    if (o.kind === "disc") { grow(o.c[0] - o.r, o.c[1] - o.r); grow(o.c[0] + o.r, o.c[1] + o.r); }
    else if (o.kind === "segment") { for (const q of [o.a, o.b]) { grow(q[0] - o.r, q[1] - o.r); grow(q[0] + o.r, q[1] + o.r); } }
    else for (const v of o.v) grow(v[0], v[1]);
  }
  const pad = 0.4;
  const W = top.width, H = top.height;
  const spanX = bounds[2] - bounds[0] + 2 * pad, spanY = bounds[3] - bounds[1] + 2 * pad;
  const scale = Math.min(W / spanX, H / spanY);
  const ox = W / 2 - scale * (bounds[0] + bounds[2]) / 2;
  const oy = H / 2 + scale * (bounds[1] + bounds[3]) / 2;
  const px = (x) => ox + scale * x;
  const py = (y) => oy - scale * y;

  function frameAt(t) {  // last frame at or before t
    let lo = 0, hi = n - 1;
    if (t <= D.t[0]) return 0;
    if (t >= D.t[hi]) return hi;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (D.t[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }
  const stateName = (i) => (D.state ? M.states[D.state[i]] : null);

  function path(ctx, xy, upto, color, width) {
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.beginPath();
    let pen = false;
    for (let i = 0; i <= upto; i++) {
      const x = xy[2 * i], y = xy[2 * i + 1];
      if (x === null || y === null) { pen = false; continue; }
      if (pen) ctx.lineTo(px(x), py(y)); else { ctx.moveTo(px(x), py(y)); pen = true; }
    }
    ctx.stroke();
  }
  function dot(ctx, x, y, r, color) {
    ctx.fillStyle = color; ctx.beginPath(); ctx.arc(px(x), py(y), r, 0, 2 * Math.PI); ctx.fill();
  }

  function drawTop() {
    const ctx = top.getContext("2d");
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, W, H);
    // 1 m grid
    ctx.strokeStyle = "#eeeeee"; ctx.lineWidth = 1;
    for (let x = Math.ceil(bounds[0] - pad); x <= bounds[2] + pad; x++) { ctx.beginPath(); ctx.moveTo(px(x), 0); ctx.lineTo(px(x), H); ctx.stroke(); }
    for (let y = Math.ceil(bounds[1] - pad); y <= bounds[3] + pad; y++) { ctx.beginPath(); ctx.moveTo(0, py(y)); ctx.lineTo(W, py(y)); ctx.stroke(); }
    // obstacles
    ctx.fillStyle = col(M.colors.obstacle, 0.7); ctx.strokeStyle = col(M.colors.obstacle);
    for (const o of D.obstacles) {
      ctx.beginPath();
      if (o.kind === "disc") { ctx.arc(px(o.c[0]), py(o.c[1]), scale * o.r, 0, 2 * Math.PI); ctx.fill(); }
      else if (o.kind === "segment") {
        ctx.lineCap = "round"; ctx.lineWidth = Math.max(2, 2 * scale * o.r);
        ctx.moveTo(px(o.a[0]), py(o.a[1])); ctx.lineTo(px(o.b[0]), py(o.b[1])); ctx.stroke(); ctx.lineCap = "butt";
      } else { o.v.forEach((v, k) => (k ? ctx.lineTo(px(v[0]), py(v[1])) : ctx.moveTo(px(v[0]), py(v[1])))); ctx.closePath(); ctx.fill(); }
    }
    // footprints: touched down so far solid, the rest faint
    const [fl, fw] = M.foot;
    for (const f of D.footsteps) {
      const done = f[0] <= time;
      ctx.save(); ctx.translate(px(f[1]), py(f[2])); ctx.rotate(-f[3]);
      ctx.strokeStyle = col(f[4] > 0 ? M.colors.left : M.colors.right, done ? 0.9 : 0.15);
      ctx.lineWidth = 1.5; ctx.strokeRect(-scale * fl / 2, -scale * fw / 2, scale * fl, scale * fw);
      ctx.restore();
    }
    // paths so far
    path(ctx, D.zmp, frame, col(M.colors.zmp, 0.6), 1);
    path(ctx, D.com, frame, col(M.colors.com), 1.5);
    for (const p of D.people) path(ctx, p.xy, frame, col(M.colors.person, 0.6), 1.5);
    // people now
    for (const p of D.people) {
      const x = p.xy[2 * frame], y = p.xy[2 * frame + 1];
      if (x === null || y === null) continue;
      ctx.fillStyle = col(M.colors.person, 0.5); ctx.strokeStyle = col(M.colors.person);
      ctx.beginPath(); ctx.arc(px(x), py(y), scale * p.radius, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      ctx.fillStyle = "#333"; ctx.font = "12px sans-serif"; ctx.fillText(p.name, px(x) + scale * p.radius + 3, py(y));
    }
    const cx = D.com[2 * frame], cy = D.com[2 * frame + 1];
    // safety areas around the robot, coloured by the state
    const state = stateName(frame);
    const areaColor = M.stateColors[state] || M.colors.unknown;
    M.areas.forEach((a, k) => {
      ctx.strokeStyle = col(areaColor, k === 0 ? 0.9 : 0.45); ctx.lineWidth = k === 0 ? 2 : 1.5;
      ctx.setLineDash(k === 0 ? [] : [6, 4]);
      ctx.beginPath(); ctx.arc(px(cx), py(cy), scale * a.r, 0, 2 * Math.PI); ctx.stroke();
      if (scale * a.r > 25) {
        ctx.fillStyle = col(areaColor, 0.9); ctx.font = "11px sans-serif";
        ctx.fillText(a.name.replace(/=/g, " = "), px(cx) + 4, py(cy) - scale * a.r - 4);
      }
    });
    ctx.setLineDash([]);
    // heading, ZMP, capture point
    const yaw = D.yaw[frame];
    ctx.strokeStyle = "#222"; ctx.lineWidth = 2; ctx.beginPath();
    ctx.moveTo(px(cx), py(cy)); ctx.lineTo(px(cx + 0.25 * Math.cos(yaw)), py(cy + 0.25 * Math.sin(yaw))); ctx.stroke();
    dot(ctx, D.zmp[2 * frame], D.zmp[2 * frame + 1], 3.5, col(M.colors.zmp));
    dot(ctx, D.cp[2 * frame], D.cp[2 * frame + 1], 3.5, col(M.colors.capture_point));
    // the robot marker (CoM), drawn last
    ctx.strokeStyle = ROBOT; ctx.lineWidth = 4;
    ctx.beginPath(); ctx.arc(px(cx), py(cy), 8, 0, 2 * Math.PI); ctx.stroke();
    const rect = top.getBoundingClientRect();
    const b = document.body.dataset;
    b.scale = String(scale);
    b.originX = String(rect.left + window.scrollX + ox);
    b.originY = String(rect.top + window.scrollY + oy);
    b.robotX = String(rect.left + window.scrollX + px(cx));
    b.robotY = String(rect.top + window.scrollY + py(cy));
  }

  function drawSide() {
    if (!D.skeleton || !side) return;
    const S = D.skeleton, ctx = side.getContext("2d");
    const w = side.width, h = side.height;
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, w, h);
    // the skeleton frame at or before the current time
    let k = 0;
    while (k + 1 < S.frames.length && S.frames[k + 1] <= frame) k++;
    const nb = S.parents.length, pts = S.pts[k];
    const s = (h - 40) / S.height, gx = w / 2, gy = h - 20;
    ctx.strokeStyle = "#999"; ctx.beginPath(); ctx.moveTo(0, gy); ctx.lineTo(w, gy); ctx.stroke();
    ctx.strokeStyle = "#333"; ctx.lineWidth = 3; ctx.lineCap = "round";
    for (let b = 0; b < nb; b++) {
      const p = S.parents[b];
      if (p < 0) continue;
      ctx.beginPath();
      ctx.moveTo(gx + s * pts[2 * p], gy - s * pts[2 * p + 1]);
      ctx.lineTo(gx + s * pts[2 * b], gy - s * pts[2 * b + 1]); ctx.stroke();
    }
    ctx.fillStyle = "#333";
    for (let b = 0; b < nb; b++) { ctx.beginPath(); ctx.arc(gx + s * pts[2 * b], gy - s * pts[2 * b + 1], 3, 0, 2 * Math.PI); ctx.fill(); }
    ctx.font = "12px sans-serif"; ctx.fillText("side view (forward ->)", 8, 16);
  }

  // ---- timeline: state band, behavior rows, d_uo with the thresholds ----
  const TL = { left: 90, right: 10, rowH: 14 };
  const tx = (t) => TL.left + (timeline.width - TL.left - TL.right) * (t - D.t[0]) / Math.max(1e-9, D.t[n - 1] - D.t[0]);
  function drawTimeline() {
    const ctx = timeline.getContext("2d");
    const w = timeline.width, h = timeline.height;
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, w, h);
    ctx.font = "11px sans-serif"; ctx.textBaseline = "middle";
    let y = 4;
    function band(label, on, color) {
      ctx.fillStyle = "#333"; ctx.fillText(label, 4, y + TL.rowH / 2);
      let i = 0;
      while (i < n) {
        const v = on(i);
        let j = i + 1;
        while (j < n && on(j) === v) j++;
        if (v) {
          const x0 = tx(D.t[i]), x1 = tx(D.t[Math.min(j, n - 1)]);
          ctx.fillStyle = color(v); ctx.fillRect(x0, y, Math.max(1, x1 - x0), TL.rowH);
        }
        i = j;
      }
      y += TL.rowH + 3;
    }
    if (D.state) band("state", (i) => M.states[D.state[i]], (s) => col(M.stateColors[s] || M.colors.unknown));
    if (D.behaviors) M.behaviors.forEach((name, k) => band(name, (i) => ((D.behaviors[i] >> k) & 1 ? name : null), () => "rgba(60, 60, 60, 0.7)"));
    const d = D.series.d_uo;
    if (d) {
      const y0 = y + 2, y1 = h - 14;
      const finite = d.filter((v) => v !== null);
      const top_ = Math.max(...finite, ...M.areas.map((a) => a.r), 0.1);
      const yy = (v) => y1 - (y1 - y0) * Math.min(v, top_) / top_;
      ctx.fillStyle = "#333"; ctx.fillText("d_uo (m)", 4, (y0 + y1) / 2);
      for (const a of M.areas) { ctx.strokeStyle = "#bbb"; ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.moveTo(TL.left, yy(a.r)); ctx.lineTo(w - TL.right, yy(a.r)); ctx.stroke(); }
      ctx.setLineDash([]); ctx.strokeStyle = "#1f77b4"; ctx.lineWidth = 1.2; ctx.beginPath();
      let pen = false;
      for (let i = 0; i < n; i++) { if (d[i] === null) { pen = false; continue; } if (pen) ctx.lineTo(tx(D.t[i]), yy(d[i])); else { ctx.moveTo(tx(D.t[i]), yy(d[i])); pen = true; } }
      ctx.stroke();
    }
    ctx.fillStyle = "#333"; ctx.textBaseline = "alphabetic";
    for (const tr of D.transitions) { ctx.fillRect(tx(tr.t), 0, 1, 4); }
    ctx.fillText(`${D.t[0].toFixed(1)} s`, TL.left, h - 2);
    ctx.fillText(`${D.t[n - 1].toFixed(1)} s`, w - TL.right - 40, h - 2);
    ctx.strokeStyle = "#d62728"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(tx(time), 0); ctx.lineTo(tx(time), h); ctx.stroke();
  }

  function describe() {
    const parts = [`t = ${time.toFixed(2)} s`];
    const s = stateName(frame);
    if (s) parts.push(`state ${s}`);
    if (D.behaviors) {
      const on = M.behaviors.filter((_, k) => (D.behaviors[frame] >> k) & 1);
      parts.push(`behaviors: ${on.length ? on.join(", ") : "none"}`);
    }
    for (const [name, v] of Object.entries(D.series)) if (v[frame] !== null) parts.push(`${name} ${v[frame].toFixed(3)}`);
    status.textContent = parts.join(" | ");
  }

  // the run's video beside the page (video.mp4), shown at the frame of the current time
  const video = document.getElementById("video");
  if (D.video && video) {
    document.getElementById("video-box").hidden = false;
    video.src = D.video.src;
  }
  function showVideo() {
    if (!D.video || !video || video.readyState < 1) return;
    const times = D.video.times;
    let k = 0, hi = times.length - 1;
    if (time >= times[hi]) k = hi;
    else { while (hi - k > 1) { const mid = (k + hi) >> 1; if (times[mid] <= time) k = mid; else hi = mid; } }
    const at = (k + 0.5) / D.video.fps;
    if (Math.abs(video.currentTime - at) > 0.25 / D.video.fps) video.currentTime = at;
  }
  if (video) video.addEventListener("loadedmetadata", showVideo);

  function render() {
    frame = frameAt(time);
    drawTop(); drawSide(); drawTimeline(); describe(); showVideo();
    scrubber.value = String(time);
    readout.textContent = `${time.toFixed(2)} / ${D.t[n - 1].toFixed(2)} s`;
    document.body.dataset.time = String(D.t[frame]);
    document.body.dataset.frame = String(frame);
  }

  function seek(t) { time = Math.min(Math.max(t, D.t[0]), D.t[n - 1]); render(); }
  function setPlaying(on) {
    playing = on; playButton.textContent = on ? "pause" : "play"; lastTick = null;
    if (on) requestAnimationFrame(tick);
  }
  function tick(now) {
    if (!playing) return;
    if (lastTick !== null) {
      time += ((now - lastTick) / 1000) * Number(speedSelect.value);
      if (time >= D.t[n - 1]) { time = D.t[n - 1]; render(); setPlaying(false); return; }
      render();
    }
    lastTick = now;
    requestAnimationFrame(tick);
  }
  function fromHash() {
    const m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(window.location.hash);
    if (m && isFinite(Number(m[1]))) { setPlaying(false); seek(Number(m[1])); return true; }
    return false;
  }

  scrubber.min = String(D.t[0]); scrubber.max = String(D.t[n - 1]);
  scrubber.step = String(M.dt);
  scrubber.addEventListener("input", () => { setPlaying(false); seek(Number(scrubber.value)); });
  playButton.addEventListener("click", () => { if (time >= D.t[n - 1]) seek(D.t[0]); setPlaying(!playing); });
  let dragging = false;
  const fromTimeline = (e) => {
    const r = timeline.getBoundingClientRect();
    const f = (e.clientX - r.left - TL.left) / (timeline.width - TL.left - TL.right);
    seek(D.t[0] + f * (D.t[n - 1] - D.t[0]));
  };
  timeline.addEventListener("mousedown", (e) => { dragging = true; setPlaying(false); fromTimeline(e); });
  window.addEventListener("mousemove", (e) => { if (dragging) fromTimeline(e); });
  window.addEventListener("mouseup", () => { dragging = false; });
  window.addEventListener("keydown", (e) => {
    if (e.key === " ") { e.preventDefault(); playButton.click(); }
    else if (e.key === "ArrowRight") seek(time + 10 * M.dt);
    else if (e.key === "ArrowLeft") seek(time - 10 * M.dt);
  });
  window.addEventListener("hashchange", fromHash);
  if (!side || !D.skeleton) { const box = document.getElementById("side-box"); if (box) box.hidden = true; }
  if (!fromHash()) seek(D.t[0]);
  document.body.dataset.ready = "1";
})();
