// The report's 3-D view: a plain canvas 2-D renderer (perspective, painter's order), no
// libraries. DATA is the scene the report embeds (crates/report/src/lib.rs).
(function () {
  "use strict";
  // `#only-ID` in the address shows that section alone (for screenshots and printing).
  if (location.hash.startsWith("#only-")) {
    const keep = location.hash.slice(6);
    document.querySelectorAll("body > section, body > h1, body > p").forEach((el) => {
      if (el.id !== keep) el.style.display = "none";
    });
  }
  const D = DATA;
  const cv = document.getElementById("view");
  const ctx = cv.getContext("2d");
  const slider = document.getElementById("pose");
  const trackSel = document.getElementById("track");
  const poseLabel = document.getElementById("pose-label");
  // Feasible candidates are shown; the others (most of a grid) only on request.
  const show = { meshes: true, candidates: true, others: false, robot: true };
  // The palette comes with the data, from the report's Rust (palette.rs).
  const STATUS_COLOURS = D.palette.statuses;
  const STATION_COLOURS = D.palette.series;

  // The default camera (crates/report/src/lib.rs, DefaultView): along the mean spray
  // direction, so that the painted side faces the viewer, turned a little and looking a little
  // down for depth; fitted to the path, the bases and the robot.
  const V = D.view;
  const centre = V.centre;
  const painted = (() => {
    const f = V.look;
    // forward = (-sin(yaw) cos(pitch), cos(yaw) cos(pitch), -sin(pitch))
    const pitch = Math.asin(Math.max(-1, Math.min(1, -f[2])));
    // Sprayed from above or below, the heading is the first base's, looking at the path.
    let h = [f[0], f[1]];
    if (Math.hypot(h[0], h[1]) < 0.3 && D.bases.length) {
      h = [centre[0] - D.bases[0].at[0], centre[1] - D.bases[0].at[1]];
    }
    const yaw = Math.hypot(h[0], h[1]) > 1e-9 ? Math.atan2(-h[0], h[1]) : 0;
    return [yaw - 0.45, Math.max(-0.9, Math.min(0.9, pitch + 0.3))];
  })();
  const cam = { yaw: painted[0], pitch: painted[1], dist: 2.0 * V.extent_mm, target: centre.slice() };
  const PRESETS = {
    painted: painted, front: [0, 0], side: [Math.PI / 2, 0], top: [0, Math.PI / 2 - 1e-3],
  };

  function basis() {
    const cy = Math.cos(cam.yaw), sy = Math.sin(cam.yaw);
    const cp = Math.cos(cam.pitch), sp = Math.sin(cam.pitch);
    // right, forward (into the screen), up; a positive pitch looks down
    return { r: [cy, sy, 0], f: [-sy * cp, cy * cp, -sp], u: [-sy * sp, cy * sp, cp] };
  }
  function project(p, b) {
    const d = [p[0] - cam.target[0], p[1] - cam.target[1], p[2] - cam.target[2]];
    const x = d[0] * b.r[0] + d[1] * b.r[1] + d[2] * b.r[2];
    const y = d[0] * b.f[0] + d[1] * b.f[1] + d[2] * b.f[2];
    const z = d[0] * b.u[0] + d[1] * b.u[1] + d[2] * b.u[2];
    const depth = Math.max(cam.dist + y, 1);
    const s = (0.9 * cv.height * 1.6) / depth;
    return [cv.width / 2 + x * s, cv.height / 2 - z * s, depth, s];
  }
  // A solid's hull at frame f (rotation by columns, then origin): the projection of a convex
  // hull is the convex hull of its projected corners (monotone chain), filled.
  function hullItem(corners, f, b, items) {
    const pts = [];
    let depth = 0;
    for (let i = 0; i + 2 < corners.length; i += 3) {
      const [x, y, z] = [corners[i], corners[i + 1], corners[i + 2]];
      const w = [f[0] * x + f[3] * y + f[6] * z + f[9], f[1] * x + f[4] * y + f[7] * z + f[10],
        f[2] * x + f[5] * y + f[8] * z + f[11]];
      const p = project(w, b);
      pts.push([p[0], p[1]]);
      depth += p[2];
    }
    if (pts.length < 3) return;
    pts.sort((p, q) => p[0] - q[0] || p[1] - q[1]);
    const cross = (o, a, c) => (a[0] - o[0]) * (c[1] - o[1]) - (a[1] - o[1]) * (c[0] - o[0]);
    const half = (list) => {
      const h = [];
      list.forEach((p) => {
        while (h.length >= 2 && cross(h[h.length - 2], h[h.length - 1], p) <= 0) h.pop();
        h.push(p);
      });
      h.pop();
      return h;
    };
    const outline = half(pts).concat(half(pts.slice().reverse()));
    items.push([depth / pts.length - 5, () => {
      ctx.fillStyle = "rgba(230,120,20,0.55)"; ctx.strokeStyle = "rgba(150,70,10,0.9)";
      ctx.lineWidth = 1; ctx.beginPath();
      outline.forEach((p, i) => { if (i === 0) ctx.moveTo(p[0], p[1]); else ctx.lineTo(p[0], p[1]); });
      ctx.closePath(); ctx.fill(); ctx.stroke();
    }]);
  }
  function xiColour(x) {
    // feasible: green (best, small xi*) to yellow (large)
    const t = Math.max(0, Math.min(1, x));
    const r = Math.round(40 + 200 * t), g = Math.round(160 + 40 * t);
    return `rgb(${r},${g},60)`;
  }
  function station(i) {
    for (let s = 0; s < D.stations.length; s++) if (D.stations[s].poses.includes(i)) return s;
    return -1;
  }
  const poseStation = D.poses.map((_, i) => station(i));

  function draw() {
    const b = basis();
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, cv.width, cv.height);
    const items = []; // [depth, fn]
    if (show.meshes) {
      const light = b.f;
      D.meshes.forEach((m) => {
        const t = m.tri;
        const base = m.role === "part" ? [120, 150, 200] : [170, 160, 140];
        // Obstacles are see-through: walls are large, may stand between the camera and the
        // part, and the painter's order is coarse.
        const alpha = m.role === "part" ? 0.85 : 0.12;
        for (let i = 0; i + 8 < t.length; i += 9) {
          const a = [t[i], t[i + 1], t[i + 2]], c = [t[i + 3], t[i + 4], t[i + 5]], e = [t[i + 6], t[i + 7], t[i + 8]];
          const u = [c[0] - a[0], c[1] - a[1], c[2] - a[2]], v = [e[0] - a[0], e[1] - a[1], e[2] - a[2]];
          const n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
          const nl = Math.hypot(n[0], n[1], n[2]) || 1;
          const shade = 0.45 + 0.55 * Math.abs((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl);
          const pa = project(a, b), pc = project(c, b), pe = project(e, b);
          // An obstacle's triangle that reaches in front of the fitted answer (between it and
          // the camera) is not drawn: it would only veil it. Orbit, and it comes back.
          if (m.role !== "part" && Math.min(pa[2], pc[2], pe[2]) < cam.dist - 0.5 * V.extent_mm) continue;
          const col = `rgba(${Math.round(base[0] * shade)},${Math.round(base[1] * shade)},${Math.round(base[2] * shade)},${alpha})`;
          items.push([(pa[2] + pc[2] + pe[2]) / 3, () => {
            ctx.fillStyle = col; ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pc[0], pc[1]);
            ctx.lineTo(pe[0], pe[1]); ctx.closePath(); ctx.fill();
          }]);
        }
      });
    }
    if (D.candidates) {
      D.candidates.forEach((c) => {
        const status = D.statuses[c[3]];
        if (!(status === "feasible" ? show.candidates : show.others)) return;
        const p = project(c, b);
        const col = status === "feasible" ? xiColour(c[4]) : STATUS_COLOURS[status];
        const size = status === "feasible" ? 5 : 2.5;
        items.push([p[2], () => { ctx.fillStyle = col; ctx.fillRect(p[0] - size / 2, p[1] - size / 2, size, size); }]);
      });
    }
    // The path: gun positions (a cover's or check's in their station's colour), gun axes,
    // stroke order.
    D.poses.forEach((q, i) => {
      const tcp = project(q, b), tip = project([q[0] + q[3] * D.standoff, q[1] + q[4] * D.standoff, q[2] + q[5] * D.standoff], b);
      const s = poseStation[i];
      const col = s >= 0 ? STATION_COLOURS[s % STATION_COLOURS.length] : "#333333";
      // The surface point lies on the part's face: drawn a little nearer than it, not under it.
      items.push([Math.min(tcp[2], tip[2]) - 60, () => {
        ctx.strokeStyle = "rgba(90,90,90,0.35)"; ctx.lineWidth = 0.7; ctx.beginPath();
        ctx.moveTo(tcp[0], tcp[1]); ctx.lineTo(tip[0], tip[1]); ctx.stroke();
        ctx.fillStyle = col; ctx.beginPath(); ctx.arc(tcp[0], tcp[1], 2, 0, 2 * Math.PI); ctx.fill();
      }]);
    });
    D.strokes.forEach(([s, e]) => {
      for (let i = s; i + 1 < e; i++) {
        const a = project(D.poses[i], b), c = project(D.poses[i + 1], b);
        items.push([(a[2] + c[2]) / 2 - 1, () => {
          ctx.strokeStyle = "rgba(20,20,20,0.75)"; ctx.lineWidth = 0.8; ctx.beginPath();
          ctx.moveTo(a[0], a[1]); ctx.lineTo(c[0], c[1]); ctx.stroke();
        }]);
      }
    });
    // The robot at the chosen pose of the chosen track.
    const tr = D.tracks[Number(trackSel.value)] || null;
    if (show.robot && tr) {
      const k = Math.min(Number(slider.value), tr.poses.length - 1);
      poseLabel.textContent = `pose ${tr.poses[k]} (${k + 1} of ${tr.poses.length})`;
      const caps = tr.capsules[k];
      for (let i = 0; i + 6 < caps.length; i += 7) {
        if (D.hulls[i / 7] && D.hulls[i / 7].length) {
          hullItem(D.hulls[i / 7], tr.frames[k].slice((i / 7) * 12, (i / 7) * 12 + 12), b, items);
          continue;
        }
        const a = project(caps.slice(i, i + 3), b), c = project(caps.slice(i + 3, i + 6), b);
        const w = Math.max(2, 2 * caps[i + 6] * Math.min(a[3], c[3]));
        items.push([(a[2] + c[2]) / 2 - 5, () => {
          ctx.strokeStyle = "rgba(230,120,20,0.8)"; ctx.lineCap = "round"; ctx.lineWidth = w;
          ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(c[0], c[1]); ctx.stroke();
        }]);
      }
      const chain = tr.chain[k];
      items.push([-1e9, () => {
        ctx.strokeStyle = "#402000"; ctx.lineWidth = 2; ctx.lineCap = "round"; ctx.beginPath();
        for (let i = 0; i + 2 < chain.length; i += 3) {
          const p = project(chain.slice(i, i + 3), b);
          if (i === 0) ctx.moveTo(p[0], p[1]); else ctx.lineTo(p[0], p[1]);
        }
        ctx.stroke();
      }]);
    }
    items.sort((x, y) => y[0] - x[0]);
    items.forEach((it) => it[1]());
    // The candidate region (a box grid's box, a rail), dotted.
    if (D.region.length) {
      ctx.setLineDash([2, 4]); ctx.strokeStyle = "#7a5a9a"; ctx.lineWidth = 1.5;
      D.region.forEach(([a, c]) => {
        const p = project(a, b), q = project(c, b);
        ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
      });
      ctx.setLineDash([]);
    }
    // Bases and the route on top.
    if (D.route.length > 1) {
      ctx.setLineDash([6, 4]); ctx.strokeStyle = "#555555"; ctx.lineWidth = 1.5; ctx.beginPath();
      D.route.forEach((p, i) => { const q = project(p, b); if (i === 0) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]); });
      ctx.stroke(); ctx.setLineDash([]);
    }
    // Labels never overlap: each takes the first free place of a few around its base, then
    // steps down until it is free.
    const placed = [];
    const free = (r) => placed.every((q) => r[0] + r[2] <= q[0] || q[0] + q[2] <= r[0] || r[1] + r[3] <= q[1] || q[1] + q[3] <= r[1]);
    const labelAt = (p, w) => {
      const tries = [[11, -20], [11, 4], [-11 - w, -20], [-11 - w, 4]];
      for (let k = 0; k < 40; k++) {
        for (const [dx, dy] of tries) {
          const r = [p[0] + dx, p[1] + dy + 15 * k * (dy < 0 ? -1 : 1), w, 15];
          if (free(r)) { placed.push(r); return r; }
        }
      }
      const r = [p[0] + 11, p[1] - 20, w, 15]; placed.push(r); return r;
    };
    D.bases.forEach((base) => {
      const p = project(base.at, b);
      ctx.lineWidth = 2.5;
      ctx.strokeStyle = base.kind === "naive" ? D.palette.naive : (base.kind === "station" ? STATION_COLOURS[base.station % STATION_COLOURS.length] : D.palette.best);
      ctx.beginPath(); ctx.arc(p[0], p[1], base.kind === "best" ? 9 : 7, 0, 2 * Math.PI); ctx.stroke();
      ctx.fillStyle = "#111111"; ctx.font = "12px sans-serif";
      const r = labelAt(p, ctx.measureText(base.label).width);
      ctx.fillText(base.label, r[0], r[1] + 12);
    });
    // Axes triad at the lower left.
    const o = [50, cv.height - 50];
    [["x", [1, 0, 0], "#cc0000"], ["y", [0, 1, 0], "#008800"], ["z", [0, 0, 1], "#0000cc"]].forEach(([n, v, col]) => {
      const dx = v[0] * b.r[0] + v[1] * b.r[1] + v[2] * b.r[2], dz = v[0] * b.u[0] + v[1] * b.u[1] + v[2] * b.u[2];
      ctx.strokeStyle = col; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(o[0], o[1]);
      ctx.lineTo(o[0] + 30 * dx, o[1] - 30 * dz); ctx.stroke();
      ctx.fillStyle = col; ctx.fillText(n, o[0] + 34 * dx, o[1] - 34 * dz);
    });
  }

  function setTrack() {
    const tr = D.tracks[Number(trackSel.value)];
    slider.max = tr ? tr.poses.length - 1 : 0;
    slider.value = Math.min(Number(slider.value), slider.max);
    draw();
  }
  D.tracks.forEach((t, i) => { const o = document.createElement("option"); o.value = i; o.textContent = t.label; trackSel.appendChild(o); });
  trackSel.addEventListener("change", setTrack);
  slider.addEventListener("input", draw);
  document.querySelectorAll("[data-view]").forEach((el) => el.addEventListener("click", () => {
    const [yaw, pitch] = PRESETS[el.dataset.view]; cam.yaw = yaw; cam.pitch = pitch; cam.target = centre.slice(); draw();
  }));
  document.querySelectorAll("[data-show]").forEach((el) => el.addEventListener("change", () => { show[el.dataset.show] = el.checked; draw(); }));
  let drag = null;
  cv.addEventListener("contextmenu", (e) => e.preventDefault());
  cv.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 }; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const b = basis(), s = cam.dist / (0.9 * cv.height * 1.6);
      for (let k = 0; k < 3; k++) cam.target[k] += (-dx * b.r[k] + dy * b.u[k]) * s;
    } else {
      cam.yaw -= dx * 0.01;
      cam.pitch = Math.max(-Math.PI / 2 + 1e-3, Math.min(Math.PI / 2 - 1e-3, cam.pitch + dy * 0.01));
    }
    draw();
  });
  cv.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(e.deltaY * 0.001); draw(); }, { passive: false });
  setTrack();
})();
