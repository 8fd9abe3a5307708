"use strict";
// The page: reads the scene (JSON in #armcheck-data), draws it with
// Renderer, and builds the side panel: toggles, findings, the diff's
// bodies, the time slider and plots, the report. window.armcheck exposes
// the camera and the controls to tests.
(function () {
  // Milliseconds from navigation start at each stage of the load (for benches/view.rs).
  const stages = { script: performance.now() };
  const data = JSON.parse(document.getElementById("armcheck-data").textContent);
  stages.parsed = performance.now();
  const canvas = document.getElementById("view");
  const side = document.getElementById("side");
  const R = new Renderer(canvas, stages);
  const bytes = (b64) => {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out.buffer;
  };
  const meshes = data.meshes.map((m) => R.mesh(new Float32Array(bytes(m.vertices)), new Uint32Array(bytes(m.indices))));
  for (const arm of data.arms) {
    if (arm.motion) arm.motion.frames = new Float32Array(bytes(arm.motion.poses));
  }
  stages.meshes = performance.now();
  const COLOUR = {
    link: [0.7, 0.73, 0.78], error: [0.86, 0.1, 0.08], warning: [0.96, 0.62, 0.08], note: [0.7, 0.73, 0.78],
    com: [0.1, 0.3, 0.85], inertia: [0.15, 0.65, 0.35], geometry: [0.6, 0.3, 0.8], tool: [1, 0, 1],
    differs: [0.96, 0.62, 0.08],
  };
  const kind = data.kind;
  const state = {
    geometry: true, com: true, inertia: kind === "diff" || kind === "identify", frames: false, axes: true, grid: true, ghost: true,
    time: 0, playing: false, selected: -1,
  };
  const cam = Object.assign({}, data.camera);
  const worst = {};
  const rank = { error: 0, warning: 1, note: 2 };
  for (const f of data.findings) {
    if (f.link && (worst[f.link] === undefined || rank[f.severity] < rank[worst[f.link]])) worst[f.link] = f.severity;
  }
  const differs = new Set(data.diff.map((d) => d.name));
  let maxMass = 0;
  for (const arm of data.arms) for (const l of arm.links) maxMass = Math.max(maxMass, l.mass);
  // COM spheres: the heaviest link's radius is 2.5 % of the initial eye distance, volume ∝ mass.
  const comRadius = (m) => (maxMass > 0 ? 0.025 * data.camera.distance * Math.cbrt(m / maxMass) : 0);
  const times = data.arms.flatMap((a) => (a.motion ? a.motion.t : []));
  const span = times.length ? [Math.min(...times), Math.max(...times)] : [0, 0];
  state.time = span[0];

  // The body poses of `arm` at the slider's time (the last sample at or before it).
  function poses(arm) {
    const m = arm.motion;
    if (!m || !m.t.length) return arm.poses;
    let lo = 0;
    let hi = m.t.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (m.t[mid] <= state.time) lo = mid;
      else hi = mid - 1;
    }
    const n = arm.bodies.length;
    return Array.from({ length: n }, (_, b) => Array.from(m.frames.subarray((lo * n + b) * 7, (lo * n + b + 1) * 7)));
  }

  function camera() {
    const [cp, sp, cy, sy] = [Math.cos(cam.pitch), Math.sin(cam.pitch), Math.cos(cam.yaw), Math.sin(cam.yaw)];
    const eye = V3.add(cam.target, V3.scale([cp * cy, cp * sy, sp], cam.distance));
    return { eye, target: cam.target.slice(), up: [0, 0, 1], fovy: cam.fovy, near: cam.near, far: cam.far,
      width: canvas.clientWidth, height: canvas.clientHeight };
  }

  function boxItem(pose, b, colour, alpha) {
    const p = Q.compose(pose, [...b.centre, ...b.rotation]);
    return { geo: R.unit.box, model: M4.pose(p, b.half.map((h) => Math.max(2 * h, 1e-4))), color: [...colour, alpha] };
  }

  function axesLines(out, pose, length, colours) {
    const o = pose.slice(0, 3);
    const r = Q.matrix(pose.slice(3, 7));
    for (let k = 0; k < 3; k++) {
      out.push(...o, ...colours[k], ...V3.add(o, V3.scale([r[k], r[3 + k], r[6 + k]], length)), ...colours[k]);
    }
  }

  function gridLines(out) {
    const extent = Math.max(0.5, Math.ceil(data.camera.distance));
    const step = extent > 2 ? 0.5 : 0.1;
    const c = [0.82, 0.82, 0.8];
    for (let x = -extent; x <= extent + 1e-9; x += step) {
      out.push(x, -extent, 0, ...c, x, extent, 0, ...c, -extent, x, 0, ...c, extent, x, 0, ...c);
    }
  }

  function frame() {
    const c = camera();
    const dpr = window.devicePixelRatio || 1;
    const [w, h] = [Math.round(c.width * dpr), Math.round(c.height * dpr)];
    if (canvas.width !== w || canvas.height !== h) [canvas.width, canvas.height] = [w, h];
    const vp = M4.mul(M4.perspective(c.fovy, c.width / c.height, c.near, c.far), M4.lookAt(c.eye, c.target, c.up));
    const items = [];
    const lines = [];
    if (state.grid) gridLines(lines);
    const selected = data.findings[state.selected];
    const length = 0.06 * data.camera.distance;
    data.arms.forEach((arm, a) => {
      if (arm.ghost && !state.ghost) return;
      const alpha = arm.ghost ? 0.3 : 1;
      const body = poses(arm);
      for (const link of arm.links) {
        const pose = body[link.body];
        const base = worst[link.name] ? COLOUR[worst[link.name]] : differs.has(link.name) ? COLOUR.differs : COLOUR.link;
        if (state.geometry) {
          for (const s of link.solids) {
            const geo = s.kind === "mesh" ? meshes[s.mesh] : R.unit[s.kind];
            items.push({ geo, model: M4.pose(Q.compose(pose, s.pose), s.size), color: [...base, alpha] });
          }
        }
        const chosen = selected && selected.link === link.name && a === 0;
        if (state.com && link.mass > 0) {
          const r = comRadius(link.mass);
          const p = M4.point(M4.pose(pose), link.com);
          items.push({ geo: R.unit.sphere, model: M4.pose([...p, 0, 0, 0, 1], [r, r, r]), color: [...COLOUR.com, alpha] });
        }
        if ((state.inertia || chosen) && link.inertia) items.push(boxItem(pose, link.inertia, COLOUR.inertia, 0.35));
        if (chosen && link.geometry_inertia) items.push(boxItem(pose, link.geometry_inertia, COLOUR.geometry, 0.35));
        if (state.frames) axesLines(lines, Q.compose(pose, link.frame), length, [[0.9, 0, 0], [0, 0.7, 0], [0, 0, 0.9]]);
      }
      if (state.axes) {
        for (const j of arm.joints) {
          const p = body[j.body];
          const o = p.slice(0, 3);
          const r = Q.matrix(p.slice(3, 7));
          const d = [0, 1, 2].map((k) => r[3 * k] * j.axis[0] + r[3 * k + 1] * j.axis[1] + r[3 * k + 2] * j.axis[2]);
          const e = V3.scale(d, 1.5 * length);
          lines.push(...V3.sub(o, e), 0.1, 0.1, 0.1, ...V3.add(o, e), 0.1, 0.1, 0.1);
        }
      }
      if (times.length) {
        const tip = M4.point(M4.pose(body[arm.tool[0]]), arm.tool[1]);
        const r = 0.012 * data.camera.distance;
        items.push({ geo: R.unit.sphere, model: M4.pose([...tip, 0, 0, 0, 1], [r, r, r]), color: [...COLOUR.tool, arm.ghost ? 0.3 : 1], overlay: !arm.ghost });
      }
    });
    R.draw(vp, items, new Float32Array(lines));
  }

  let pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      frame();
      cursor();
    });
  }

  // Orbit (drag), pan (shift-drag or right-drag), zoom (wheel).
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointerup", () => (drag = null));
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const [dx, dy] = [e.clientX - drag.x, e.clientY - drag.y];
    [drag.x, drag.y] = [e.clientX, e.clientY];
    if (drag.pan) {
      const c = camera();
      const f = V3.norm(V3.sub(c.target, c.eye));
      const right = V3.norm(V3.cross(f, c.up));
      const up = V3.cross(right, f);
      const k = (cam.distance * 2 * Math.tan(cam.fovy / 2)) / c.height;
      cam.target = V3.add(cam.target, V3.add(V3.scale(right, -dx * k), V3.scale(up, dy * k)));
    } else {
      cam.yaw -= dx * 0.01;
      cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + dy * 0.01));
    }
    redraw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    cam.distance *= Math.exp(e.deltaY * 0.001);
    redraw();
  }, { passive: false });

  // The side panel.
  const el = (tag, attrs, ...children) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const c of children) e.append(c);
    return e;
  };
  side.append(el("h1", {}, data.title));
  const toggles = el("div", { class: "toggles" });
  for (const [key, label] of [["geometry", "geometry"], ["com", "centres of mass"], ["inertia", "inertia boxes"],
    ["frames", "link frames"], ["axes", "joint axes"], ["grid", "grid"], ["ghost", "ghost"]]) {
    if (key === "ghost" && !data.arms.some((a) => a.ghost)) continue;
    const box = el("input", { type: "checkbox", id: "t-" + key, onchange: (e) => { state[key] = e.target.checked; redraw(); } });
    box.checked = state[key];
    toggles.append(el("label", {}, box, " " + label));
  }
  toggles.append(el("button", { id: "reset", onclick: () => { Object.assign(cam, data.camera); redraw(); } }, "reset view"));
  side.append(toggles);
  if (data.arms.length > 1) {
    side.append(el("p", { class: "legend" }, `solid: ${data.arms[0].label}; translucent: ${data.arms[1].label}`));
  }
  for (const w of data.warnings) side.append(el("p", { class: "warning" }, "⚠ " + w));

  const detail = el("div", { class: "detail" });
  function select(i) {
    state.selected = i;
    const f = data.findings[i];
    detail.replaceChildren();
    document.querySelectorAll(".finding").forEach((n, k) => n.classList.toggle("chosen", k === i));
    if (!f) return redraw();
    detail.append(el("p", {}, f.message));
    const link = f.link && data.arms[0].links.find((l) => l.name === f.link);
    if (link) {
      const pose = data.arms[0].poses[link.body];
      cam.target = M4.point(M4.pose(pose), link.mass > 0 ? link.com : link.frame.slice(0, 3));
      const size = Math.max(...link.solids.map((s) => Math.max(...s.size)), link.inertia ? 2 * Math.max(...link.inertia.half) : 0, 0.05);
      cam.distance = Math.max(3 * size, 0.2);
      detail.append(el("p", { class: "legend" }, "green: declared inertia box; purple: the geometry's at the same mass"));
    }
    if (f.suggestion) detail.append(el("pre", {}, f.suggestion));
    redraw();
  }
  if (data.findings.length) {
    const list = el("ol", { class: "findings" });
    data.findings.forEach((f, i) => {
      const where = f.link ? `link ${f.link}` : f.joint ? `joint ${f.joint}` : "file";
      list.append(el("li", { class: `finding ${f.severity}`, onclick: () => select(i) },
        el("b", {}, f.severity), ` ${where}: ${f.code}`));
    });
    side.append(el("h2", {}, "Findings"), list, detail);
  }
  if (data.diff.length) {
    const list = el("ul", { class: "diff" });
    for (const d of data.diff) {
      list.append(el("li", {}, el("b", {}, d.name), ": " + d.differences.join("; ") + (d.cause ? ` (likely cause: ${d.cause})` : "")));
    }
    side.append(el("h2", {}, "Bodies that differ"), list);
  }

  // Time slider, play/pause at real time, plots with a cursor.
  let slider = null;
  const cursors = [];
  function setTime(t) {
    state.time = Math.max(span[0], Math.min(span[1], t));
    if (slider) slider.value = state.time;
    redraw();
  }
  if (times.length) {
    slider = el("input", { type: "range", id: "time", min: span[0], max: span[1], step: "any",
      oninput: (e) => setTime(parseFloat(e.target.value)) });
    slider.value = span[0];
    const label = el("span", { id: "time-label" });
    let last = null;
    const tick = (now) => {
      if (!state.playing) return;
      if (last !== null) setTime(state.time + (now - last) / 1000);
      last = now;
      if (state.time >= span[1]) state.playing = false;
      requestAnimationFrame(tick);
    };
    const play = el("button", { id: "play", onclick: () => {
      state.playing = !state.playing;
      if (state.time >= span[1]) setTime(span[0]);
      last = null;
      if (state.playing) requestAnimationFrame(tick);
    } }, "play / pause");
    side.append(el("div", { class: "time" }, play, slider, label));
    cursors.push(() => (label.textContent = ` t = ${state.time.toFixed(3)} s`));
  }
  const SVG = "http://www.w3.org/2000/svg";
  const palette = ["#1f5fbf", "#d0451b", "#2a9d4a", "#8e44ad", "#b8860b", "#17a2b8", "#555"];
  for (const plot of data.plots) {
    const [W, H, P] = [360, 150, 30];
    const svg = document.createElementNS(SVG, "svg");
    svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
    const all = plot.series.flatMap((s) => s.values);
    const [lo, hi] = [Math.min(...all), Math.max(...all)];
    const [t0, t1] = [plot.t[0], plot.t[plot.t.length - 1]];
    const x = (t) => P + ((t - t0) / (t1 - t0 || 1)) * (W - P - 5);
    const y = (v) => H - 15 - ((v - lo) / (hi - lo || 1)) * (H - 25);
    const add = (tag, attrs, text) => {
      const n = document.createElementNS(SVG, tag);
      for (const [k, v] of Object.entries(attrs)) n.setAttribute(k, v);
      if (text) n.textContent = text;
      svg.append(n);
      return n;
    };
    add("rect", { x: P, y: 10, width: W - P - 5, height: H - 25, fill: "none", stroke: "#bbb" });
    add("text", { x: 2, y: 14, "font-size": 9 }, hi.toPrecision(3));
    add("text", { x: 2, y: H - 15, "font-size": 9 }, lo.toPrecision(3));
    add("text", { x: W - 40, y: H - 3, "font-size": 9 }, `${t1.toPrecision(3)} s`);
    let name = P + 4;
    plot.series.forEach((s, k) => {
      const pts = s.values.map((v, i) => `${x(plot.t[i]).toFixed(1)},${y(v).toFixed(1)}`).join(" ");
      add("polyline", { points: pts, fill: "none", stroke: palette[k % palette.length], "stroke-width": 1.2 });
      add("text", { x: name, y: 8, "font-size": 9, fill: palette[k % palette.length] }, s.name);
      name += 5.5 * s.name.length + 10; // 9 px sans: about 5.5 px a character
    });
    const line = add("line", { y1: 10, y2: H - 15, stroke: "#000", "stroke-dasharray": "3 2", class: "cursor" });
    cursors.push(() => {
      const at = x(Math.max(t0, Math.min(t1, state.time)));
      line.setAttribute("x1", at);
      line.setAttribute("x2", at);
    });
    side.append(el("h3", {}, plot.title), svg);
  }
  function cursor() {
    for (const c of cursors) c();
  }
  if (data.report) {
    const report = el("div", { class: "report" });
    report.innerHTML = data.report;
    side.append(report);
  }

  window.addEventListener("resize", redraw);
  stages.panel = performance.now();
  frame();
  cursor();
  stages.frame = performance.now();
  window.armcheck = {
    ready: true,
    // From the start of navigation to the first frame drawn with its controls bound.
    interactiveMs: performance.now(),
    stages,
    camera,
    setTime,
    select,
    set(options) {
      Object.assign(state, options);
      redraw();
    },
    // Resolves after the next frame is drawn.
    drawn: () => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))),
  };
})();
