// Arm plan report: capsule meshes built here from the capsule end points of each frame, one time
// slider driving the 3-D scene and the joint-curve cursors, play/pause, and the #t=SECONDS link.
"use strict";
(function () {
  const D = ARMPLAN;
  const figs = D.figures;
  if (!D.t) { armplanDraw(figs).then(() => { window.armplanReady = true; }); return; }
  const F = D.t.length, C = D.radius.length, NLON = 16, NLAT = 4;
  // one capsule = two hemispheres of NLAT+1 rings of NLON vertices; triangles are the same for all
  const RINGS = 2 * (NLAT + 1), VPC = RINGS * NLON;
  const tri = [[], [], []];
  for (let r = 0; r < RINGS - 1; r++) for (let l = 0; l < NLON; l++) {
    const a = r * NLON + l, b = r * NLON + (l + 1) % NLON, c = a + NLON, d = b + NLON;
    tri[0].push(a, a); tri[1].push(b, d); tri[2].push(d, c);
  }
  const sub = (p, q) => [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
  const cross = (p, q) => [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]];
  const norm = (p) => { const n = Math.hypot(p[0], p[1], p[2]) || 1; return [p[0] / n, p[1] / n, p[2] / n]; };
  function capsule(a, b, r, X, Y, Z) {
    let w = sub(b, a);
    if (Math.hypot(w[0], w[1], w[2]) < 1e-9) w = [0, 0, 1];
    w = norm(w);
    const u = norm(Math.abs(w[0]) < 0.9 ? cross(w, [1, 0, 0]) : cross(w, [0, 1, 0])), v = cross(w, u);
    for (let ring = 0; ring < RINGS; ring++) {
      const top = ring > NLAT, k = top ? ring - NLAT - 1 : ring;
      const lat = top ? (k / NLAT) * Math.PI / 2 : -Math.PI / 2 + (k / NLAT) * Math.PI / 2;
      const o = top ? b : a, cl = Math.cos(lat) * r, sl = Math.sin(lat) * r;
      for (let l = 0; l < NLON; l++) {
        const lon = 2 * Math.PI * l / NLON, cs = Math.cos(lon) * cl, sn = Math.sin(lon) * cl;
        X.push(o[0] + cs * u[0] + sn * v[0] + sl * w[0]);
        Y.push(o[1] + cs * u[1] + sn * v[1] + sl * w[1]);
        Z.push(o[2] + cs * u[2] + sn * v[2] + sl * w[2]);
      }
    }
  }
  function armTraces(f) {
    const out = [];
    for (let li = 0; li < D.n_links; li++) out.push({x: [], y: [], z: [], i: [], j: [], k: []});
    for (let c = 0; c < C; c++) {
      const m = out[D.link_of_capsule[c]], off = m.x.length;
      capsule(D.A[f][c], D.B[f][c], D.radius[c], m.x, m.y, m.z);
      for (let n = 0; n < tri[0].length; n++) { m.i.push(tri[0][n] + off); m.j.push(tri[1][n] + off); m.k.push(tri[2][n] + off); }
    }
    const sk = D.skeleton[f], tc = D.tcp[f];
    out.push({x: sk.map(p => p[0]), y: sk.map(p => p[1]), z: sk.map(p => p[2])});
    out.push({x: [tc[0]], y: [tc[1]], z: [tc[2]]});
    return out;
  }
  const nearest = (t) => { let best = 0; for (let f = 1; f < F; f++) if (Math.abs(D.t[f] - t) < Math.abs(D.t[best] - t)) best = f; return best; };
  const slider = document.getElementById("slider"), label = document.getElementById("time");
  const link = document.getElementById("link"), playBtn = document.getElementById("play");
  slider.max = String(F - 1);
  const fmt = (t) => D.unit === "s" ? `t = ${t.toFixed(2)} s / ${D.duration.toFixed(2)} s` : `waypoint ${t.toFixed(0)} / ${D.duration.toFixed(0)}`;
  function hashTime() {
    const m = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(window.location.hash);
    return m && isFinite(parseFloat(m[1])) ? parseFloat(m[1]) : null;
  }
  let frame = 0, pending = null, busy = false;
  const dynIdx = []; for (let n = 0; n < D.n_links + 2; n++) dynIdx.push(D.dyn0 + n);
  // put the first pose into the figure before it is drawn
  const h0 = hashTime();
  frame = h0 === null ? 0 : nearest(h0);
  armTraces(frame).forEach((tr, n) => Object.assign(figs.scene.data[D.dyn0 + n], tr));
  function render(f) {
    // coalesce: while one redraw runs, keep only the newest request
    if (busy) { pending = f; return Promise.resolve(); }
    busy = true;
    const tr = armTraces(f), upd = {x: tr.map(o => o.x), y: tr.map(o => o.y), z: tr.map(o => o.z),
      i: tr.map(o => o.i), j: tr.map(o => o.j), k: tr.map(o => o.k)};
    const t = D.t[f], sh = {};
    for (let c = 0; c < 6; c++) { sh[`shapes[${c}].x0`] = t; sh[`shapes[${c}].x1`] = t; }
    return Promise.all([Plotly.restyle("scene", upd, dynIdx), Plotly.relayout("curves", sh)]).then(() => {
      busy = false; window.armplanDrawn = f;
      if (pending !== null) { const p = pending; pending = null; return render(p); }
    });
  }
  function setFrame(f, updateHash) {
    frame = Math.max(0, Math.min(F - 1, f));
    slider.value = String(frame);
    label.textContent = fmt(D.t[frame]);
    const h = `#t=${D.t[frame].toFixed(2)}`;
    link.href = h;
    if (updateHash) history.replaceState(null, "", h);
    window.armplanFrame = frame; window.armplanTime = D.t[frame];
    return render(frame);
  }
  window.armplanSetTime = (t) => setFrame(nearest(t), true);
  slider.addEventListener("input", () => setFrame(parseInt(slider.value, 10), true));
  window.addEventListener("hashchange", () => { const t = hashTime(); if (t !== null) setFrame(nearest(t), false); });
  const tomin = document.getElementById("tomin");
  if (tomin) tomin.addEventListener("click", () => { stop(); setFrame(nearest(D.min_clearance_frame_time), true); });
  // play: real time times the speed factor, from the current frame; at the end it stops
  let playing = false, t0 = 0, w0 = 0;
  function stop() { playing = false; playBtn.textContent = "▶ play"; }
  function tick(now) {
    if (!playing) return;
    const sp = parseFloat(document.getElementById("speed").value);
    const t = D.t[0] + (t0 - D.t[0]) + (now - w0) / 1000 * sp * (D.unit === "s" ? 1 : 2);
    if (t >= D.t[F - 1]) { setFrame(F - 1, true); stop(); return; }
    const f = nearest(t);
    if (f !== frame) setFrame(f, true);
    requestAnimationFrame(tick);
  }
  playBtn.addEventListener("click", () => {
    if (playing) { stop(); return; }
    if (frame >= F - 1) setFrame(0, true);
    playing = true; playBtn.textContent = "❚❚ pause"; t0 = D.t[frame]; w0 = performance.now();
    requestAnimationFrame(tick);
  });
  armplanDraw(figs).then(() => setFrame(frame, false)).then(() => { window.armplanReady = true; });
})();
