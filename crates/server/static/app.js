// coplan web interface: the map, the mission dialogue, the cooperation view and voice.
// Plain JavaScript, no build step; talks to the REST + WebSocket API of docs/api.md.
"use strict";

// Script errors are kept for tests (and shown in the console as usual).
window.coplanErrors = [];
window.addEventListener("error", (e) => window.coplanErrors.push(String(e.message)));
window.addEventListener("unhandledrejection", (e) => window.coplanErrors.push(String(e.reason)));

const $ = (id) => document.getElementById(id);
const state = {
  scene: null, config: null, mission: null, missionState: null, question: null,
  candidatePaths: [], uav: null, sim: null, simState: null, layouts: [], mode: "mission",
  simLayout: null,
};

// The token comes from the URL fragment (#token=…) that `coplan serve` prints, or the box. Once
// read it leaves the address bar (so it stays out of the history and of links copied from it)
// and is kept for this tab's session only.
const fromHash = new URLSearchParams(location.hash.slice(1)).get("token");
if (fromHash) {
  history.replaceState(null, "", location.pathname + location.search);
  try { sessionStorage.setItem("coplan-token", fromHash); } catch (_) { /* storage off */ }
}
const kept = (() => { try { return sessionStorage.getItem("coplan-token"); } catch (_) { return null; } })();
if (fromHash || kept) $("token").value = fromHash || kept;
const auth = () => ({ "Authorization": "Bearer " + $("token").value.trim(), "Content-Type": "application/json" });

async function api(method, path, body) {
  const r = await fetch(path, { method, headers: auth(), body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await r.json().catch(() => ({}));
  if (r.status === 401) throw new Error((data.error || "unauthorised") + TOKEN_HINT);
  if (!r.ok) throw new Error(data.error || ("HTTP " + r.status));
  return data;
}
const TOKEN_HINT = " — this page needs the access token `coplan serve` printed when it started (the URL it prints ends in #token=…; with --token-file the token is in that file): paste it in the token box above.";

function say(speaker, text, cls) {
  const div = document.createElement("div");
  div.className = "msg " + speaker + (cls ? " " + cls : "");
  div.textContent = text;
  $("chat").appendChild(div);
  $("chat").scrollTop = $("chat").scrollHeight;
  return div;
}

// ---------- map drawing ----------
// World → canvas: the arena fitted into the canvas (leaving room for the axes), then the
// operator's zoom and pan. Metres, x right, y up.
const canvas = $("map");
const ctx = canvas.getContext("2d");
const cam = { zoom: 1, panX: 0, panY: 0 };
const MARGIN = 38;
function view() {
  const a = state.mode === "coop" && state.simLayout ? state.simLayout.arena : state.scene.arena;
  const w = a.max[0] - a.min[0], h = a.max[1] - a.min[1];
  const s0 = Math.min((canvas.width - MARGIN - 12) / w, (canvas.height - MARGIN - 12) / h);
  const s = s0 * cam.zoom;
  return { s, ox: MARGIN + cam.panX - a.min[0] * s, oy: canvas.height - MARGIN + cam.panY + a.min[1] * s, a };
}
const px = (v, p) => [v.ox + p[0] * v.s, v.oy - p[1] * v.s];
const world = (v, x, y) => [(x - v.ox) / v.s, (v.oy - y) / v.s];

// Labels are placed where they overlap no label already drawn (and, if nothing fits, where they
// overlap least), on a white box so they read over anything.
let placed = [];
function label(text, x, y, opts) {
  const o = opts || {};
  ctx.font = (o.size || 12) + "px sans-serif";
  const w = ctx.measureText(text).width + 6, h = (o.size || 12) + 4;
  const tries = o.tries || [[0, -h - 2], [0, 4], [w / 2 + 6, -h / 2], [-w - 6, -h / 2], [0, -2 * h - 4], [0, h + 6]];
  let best = null, bestOver = Infinity;
  for (const [dx, dy] of tries) {
    const r = { x: x + dx - (o.center ? w / 2 : 0), y: y + dy, w, h };
    const over = placed.reduce((acc, q) => acc + Math.max(0, Math.min(r.x + r.w, q.x + q.w) - Math.max(r.x, q.x)) * Math.max(0, Math.min(r.y + r.h, q.y + q.h) - Math.max(r.y, q.y)), 0);
    if (over < bestOver) { best = r; bestOver = over; }
    if (over === 0) break;
  }
  placed.push(best);
  ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(best.x, best.y, best.w, best.h);
  ctx.fillStyle = o.colour || "#111"; ctx.textBaseline = "top";
  ctx.fillText(text, best.x + 3, best.y + 2);
  ctx.textBaseline = "alphabetic";
}

function drawPath(v, pts, colour, width, dash) {
  if (!pts || pts.length < 2) return;
  ctx.beginPath();
  ctx.setLineDash(dash || []);
  ctx.strokeStyle = colour; ctx.lineWidth = width;
  pts.forEach((p, i) => { const q = px(v, p); i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1]); });
  ctx.stroke();
  ctx.setLineDash([]);
}

function dot(v, p, colour, r, text) {
  const q = px(v, p);
  ctx.fillStyle = colour; ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * Math.PI); ctx.fill();
  if (text) label(text, q[0] + r + 2, q[1], { tries: [[0, -18], [0, 4], [-r * 2 - 40, -8]] });
}

// A metric grid, axes with ticks in metres, and a scale bar.
function drawGrid(v) {
  const steps = [0.25, 0.5, 1, 2, 5, 10, 20, 50];
  const step = steps.find((st) => st * v.s >= 45) || 50;
  const [x0, y1] = world(v, MARGIN, 0), [x1, y0] = world(v, canvas.width, canvas.height - MARGIN);
  ctx.strokeStyle = "#eee"; ctx.lineWidth = 1; ctx.font = "11px sans-serif"; ctx.fillStyle = "#666";
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
    const q = px(v, [x, 0]);
    ctx.beginPath(); ctx.moveTo(q[0], 0); ctx.lineTo(q[0], canvas.height - MARGIN); ctx.stroke();
    ctx.fillText(+x.toFixed(2) + "", q[0] - 6, canvas.height - MARGIN + 14);
  }
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
    const q = px(v, [0, y]);
    ctx.beginPath(); ctx.moveTo(MARGIN, q[1]); ctx.lineTo(canvas.width, q[1]); ctx.stroke();
    ctx.fillText(+y.toFixed(2) + "", 4, q[1] + 4);
  }
  ctx.fillText("x (m)", canvas.width - 40, canvas.height - 6);
  ctx.save(); ctx.translate(12, 40); ctx.rotate(-Math.PI / 2); ctx.fillText("y (m)", -30, 0); ctx.restore();
  // Scale bar, bottom right.
  const len = step * v.s, bx = canvas.width - len - 20, by = canvas.height - MARGIN - 12;
  ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(bx - 6, by - 16, len + 12, 24);
  ctx.strokeStyle = "#111"; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(bx, by); ctx.lineTo(bx + len, by); ctx.moveTo(bx, by - 4); ctx.lineTo(bx, by + 4);
  ctx.moveTo(bx + len, by - 4); ctx.lineTo(bx + len, by + 4); ctx.stroke();
  ctx.fillStyle = "#111"; ctx.fillText(step + " m", bx + len / 2 - 10, by - 5);
}

function candidatesNow() {
  const m = state.missionState;
  const ids = new Map();
  if (m && m.outcome) for (const t of m.outcome.targets) for (const [id, p] of t.candidates) ids.set(id, p);
  if (state.question && state.question.topic.kind === "target")
    for (const id of state.question.topic.candidates) if (!ids.has(id)) ids.set(id, null);
  return ids;
}

// What is known now about an object's passability: the operator's answers override the prior.
function knownNow(o) {
  const kb = state.kb || (state.missionState && state.missionState.outcome && state.missionState.outcome.kb);
  const said = kb && kb.passable ? kb.passable[o.id] : undefined;
  if (said === true) return "passable";
  if (said === false) return "blocked";
  if (o.passable >= 1) return "free";
  if (o.passable <= 0) return "obstacle";
  return "unknown";
}

function fillOf(o) {
  ctx.fillStyle = "#777";
  if (o.color) ctx.fillStyle = o.color === "grey" ? "gray" : o.color; // unknown names keep #777
  return ctx.fillStyle;
}

function drawUav(v) {
  const t = state.trail || [];
  if (t.length > 1) drawPath(v, t, "rgba(228,87,46,0.5)", 2, [2, 3]);
  if (!state.uav) return;
  const q = px(v, state.uav);
  const prev = t.length > 1 ? t[t.length - 2] : null;
  const ang = prev ? Math.atan2(-(state.uav[1] - prev[1]), state.uav[0] - prev[0]) : 0;
  ctx.save(); ctx.translate(q[0], q[1]); ctx.rotate(ang);
  ctx.fillStyle = "#e4572e"; ctx.beginPath(); ctx.moveTo(11, 0); ctx.lineTo(-7, -7); ctx.lineTo(-3, 0); ctx.lineTo(-7, 7); ctx.closePath(); ctx.fill();
  ctx.restore();
  label("UAV", q[0] + 10, q[1], { colour: "#e4572e" });
}

function draw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  placed = [];
  if (!state.scene) return;
  const v = view();
  drawGrid(v);
  ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
  const c0 = px(v, v.a.min), c1 = px(v, v.a.max);
  ctx.strokeRect(c0[0], c1[1], c1[0] - c0[0], c0[1] - c1[1]);
  if (state.mode === "coop") return drawCoop(v);
  const cands = candidatesNow();
  const asked = state.question && state.question.topic.kind === "passability" ? state.question.topic.objects : [];
  const m = state.missionState;
  for (const o of state.scene.objects) {
    const a = px(v, o.min), b = px(v, o.max);
    const k = knownNow(o);
    ctx.globalAlpha = k === "passable" || k === "free" ? 0.35 : 0.9;
    fillOf(o); ctx.fillRect(a[0], b[1], b[0] - a[0], a[1] - b[1]);
    ctx.globalAlpha = 1;
    // The outline says what is known: unknown dashed orange, confirmed passable dotted green,
    // confirmed blocked solid red; plain obstacles thin dark.
    const style = { unknown: ["#f0a030", 3, [6, 4]], passable: ["#2a9d55", 3, [2, 3]], blocked: ["#c0392b", 3, []], obstacle: ["#333", 1, []], free: ["#aaa", 1, [2, 3]] }[k];
    ctx.strokeStyle = style[0]; ctx.lineWidth = style[1]; ctx.setLineDash(style[2]);
    ctx.strokeRect(a[0], b[1], b[0] - a[0], a[1] - b[1]); ctx.setLineDash([]);
    if (cands.has(o.id)) { ctx.strokeStyle = "#3bb273"; ctx.lineWidth = 3; ctx.strokeRect(a[0] - 3, b[1] - 3, b[0] - a[0] + 6, a[1] - b[1] + 6); }
    if (asked.includes(o.id)) { ctx.strokeStyle = "#e4572e"; ctx.lineWidth = 3; ctx.strokeRect(a[0] - 5, b[1] - 5, b[0] - a[0] + 10, a[1] - b[1] + 10); }
    let text = o.id;
    if (k === "unknown") text += " ?";
    if (k === "passable") text += " ✓ passable";
    if (k === "blocked") text += " ✗ blocked";
    if (cands.has(o.id) && cands.get(o.id) !== null) text += " · prior " + cands.get(o.id).toFixed(2);
    label(text, (a[0] + b[0]) / 2, b[1], { center: true, size: 11, tries: [[0, -18], [0, a[1] - b[1] + 3], [0, -34], [0, a[1] - b[1] + 19]] });
  }
  for (const c of state.candidatePaths) {
    drawPath(v, c.waypoints, "#999", 1.5, [5, 4]);
    const mid = c.waypoints[Math.floor(c.waypoints.length / 2)];
    if (mid && c.hypothesis.length) { const q = px(v, mid); label("assumes " + c.hypothesis.join(", "), q[0] + 4, q[1] + 4, { size: 10, colour: "#555" }); }
  }
  if (m && m.outcome) {
    for (const l of m.outcome.legs) if (l.path) drawPath(v, l.path.waypoints, "#1f6feb", 3);
    // Where the item is picked up and where it is delivered: the ends of the legs.
    m.outcome.legs.forEach((l, i) => {
      if (!l.path) return;
      const end = l.path.waypoints[l.path.waypoints.length - 1];
      const last = i === m.outcome.legs.length - 1;
      const q = px(v, end);
      ctx.fillStyle = last ? "#6a3d9a" : "#1f6feb";
      ctx.beginPath(); ctx.arc(q[0], q[1], 6, 0, 2 * Math.PI); ctx.fill();
      label((i + 1) + " " + (last ? "drop-off" : "pick-up"), q[0] + 8, q[1], { size: 11, colour: ctx.fillStyle });
    });
  }
  dot(v, state.scene.robot.start, "#1f3a5f", 6, "start");
  drawUav(v);
}

function drawCoop(v) {
  const l = state.simLayout;
  for (const o of l.obstacles || []) {
    const a = px(v, o.min), b = px(v, o.max);
    ctx.fillStyle = "#555"; ctx.fillRect(a[0], b[1], b[0] - a[0], a[1] - b[1]);
  }
  const st = state.simState;
  const done = st ? st.completed : [];
  // Tasks: circles are independent, squares cooperative (both must be there); done ones grey
  // with a tick; the robot's and the human's current targets ringed in their colours.
  for (const t of l.tasks) {
    const q = px(v, t.pos), r = 10;
    ctx.fillStyle = done.includes(t.id) ? "#bbb" : (t.kind === "cooperative" ? "#e4572e" : "#3bb273");
    ctx.beginPath();
    if (t.kind === "cooperative") ctx.rect(q[0] - r, q[1] - r, 2 * r, 2 * r); else ctx.arc(q[0], q[1], r, 0, 2 * Math.PI);
    ctx.fill();
    if (st && st.robot_task === t.id) { ctx.strokeStyle = "#1f6feb"; ctx.lineWidth = 3; ctx.beginPath(); ctx.arc(q[0], q[1], r + 5, 0, 2 * Math.PI); ctx.stroke(); }
    if (st && st.human_goal === t.id) { ctx.strokeStyle = "#f0a030"; ctx.lineWidth = 3; ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.arc(q[0], q[1], r + 9, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]); }
    label(t.id + (done.includes(t.id) ? " ✓" : "") + (t.kind === "cooperative" ? " (together)" : ""), q[0], q[1] + r + 3, { center: true, size: 11, tries: [[0, 0], [0, -2 * r - 20], [r + 16, -r], [-r - 60, -r]] });
  }
  if (st && st.team) return drawTeam(v, st.team);
  if (st) {
    dot(v, st.robot, "#1f6feb", 7, "robot");
    dot(v, st.human, "#f0a030", 7, "human");
  }
}

// A team episode (issue 38, beyond the paper): each agent in its own colour, robots in blues
// and humans in oranges, with its trail, its name, and its target ringed in its colour (a
// robot's solid, a human's dashed); the one-human view above draws no trails.
const ROBOT_COLOURS = ["#1f6feb", "#6f42c1", "#0b7285", "#364fc7", "#1864ab", "#5f3dc4", "#087f5b", "#343a40"];
const HUMAN_COLOURS = ["#f0a030", "#d6336c", "#a0522d", "#e67700", "#c2255c", "#862e9c", "#b08800", "#e8590c"];
const agentColour = (id) => (id.startsWith("robot") ? ROBOT_COLOURS : HUMAN_COLOURS)[(+id.replace(/\D/g, "")) % 8];
function teamAgents(team) {
  return team.robots.map((r) => ({ id: r.id, pos: r.pos, target: r.task, robot: true }))
    .concat(team.humans.map((h) => ({ id: h.id, pos: h.pos, target: h.goal, robot: false })));
}
function drawTeam(v, team) {
  const l = state.simLayout;
  for (const a of teamAgents(team)) {
    const c = agentColour(a.id);
    const trail = (state.simTrails || {})[a.id] || [];
    if (trail.length > 1) {
      ctx.strokeStyle = c; ctx.lineWidth = 2; ctx.globalAlpha = 0.6; ctx.beginPath();
      trail.forEach((p, i) => { const q = px(v, p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
      ctx.stroke(); ctx.globalAlpha = 1;
    }
    const t = a.target && l.tasks.find((x) => x.id === a.target);
    if (t) {
      const q = px(v, t.pos), k = +a.id.replace(/\D/g, "");
      ctx.strokeStyle = c; ctx.lineWidth = 3; if (!a.robot) ctx.setLineDash([3, 3]);
      ctx.beginPath(); ctx.arc(q[0], q[1], 15 + 4 * k + (a.robot ? 0 : 2), 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
    }
    dot(v, a.pos, c, 7, a.id);
  }
}
// Appends every agent's position to its trail.
function noteTrails(team) {
  const trails = state.simTrails || (state.simTrails = {});
  for (const a of teamAgents(team)) (trails[a.id] = trails[a.id] || []).push(a.pos);
}

// Zoom (wheel about the pointer, or the buttons) and pan (drag); a drag is not a click.
function zoomAt(f, x, y) {
  const v = view(); const w = world(v, x, y);
  cam.zoom = Math.min(20, Math.max(0.5, cam.zoom * f));
  const v2 = view(); const q = px(v2, w);
  cam.panX += x - q[0]; cam.panY += y - q[1];
  draw();
}
function canvasXY(ev) { const r = canvas.getBoundingClientRect(); return [(ev.clientX - r.left) * canvas.width / r.width, (ev.clientY - r.top) * canvas.height / r.height]; }
canvas.addEventListener("wheel", (ev) => { ev.preventDefault(); const [x, y] = canvasXY(ev); zoomAt(ev.deltaY < 0 ? 1.2 : 1 / 1.2, x, y); }, { passive: false });
let drag = null;
canvas.addEventListener("mousedown", (ev) => { drag = { x: ev.clientX, y: ev.clientY, panX: cam.panX, panY: cam.panY, moved: false }; });
window.addEventListener("mousemove", (ev) => {
  if (!drag || !(ev.buttons & 1)) return;
  const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
  if (Math.abs(dx) + Math.abs(dy) > 4) drag.moved = true;
  if (drag.moved) { const r = canvas.getBoundingClientRect(); cam.panX = drag.panX + dx * canvas.width / r.width; cam.panY = drag.panY + dy * canvas.height / r.height; draw(); }
});
window.addEventListener("mouseup", () => { setTimeout(() => { drag = null; }, 0); });
$("zoom-in").addEventListener("click", () => zoomAt(1.25, canvas.width / 2, canvas.height / 2));
$("zoom-out").addEventListener("click", () => zoomAt(0.8, canvas.width / 2, canvas.height / 2));
$("zoom-fit").addEventListener("click", () => { cam.zoom = 1; cam.panX = 0; cam.panY = 0; draw(); });
// For tests and scripts: what the map shows as known about an object now.
window.coplanKnown = (id) => knownNow(state.scene.objects.find((o) => o.id === id));
// For tests and scripts: set the zoom directly.
window.coplanZoom = (z) => { cam.zoom = z; cam.panX = 0; cam.panY = 0; draw(); };

// Hover shows an object's attributes; a click answers the open question.
function objectAt(ev) {
  if (!state.scene || state.mode !== "mission") return null;
  const v = view(); const [cx, cy] = canvasXY(ev); const [x, y] = world(v, cx, cy);
  return state.scene.objects.find((o) => x >= o.min[0] - 0.1 && x <= o.max[0] + 0.1 && y >= o.min[1] - 0.1 && y <= o.max[1] + 0.1);
}
canvas.addEventListener("mouseleave", () => { $("tooltip").hidden = true; });
canvas.addEventListener("mousemove", (ev) => {
  const o = objectAt(ev); const tip = $("tooltip");
  if (!o) { tip.hidden = true; return; }
  tip.hidden = false;
  if (drag && drag.moved) { tip.hidden = true; return; }
  tip.style.left = (ev.offsetX + 14) + "px"; tip.style.top = (ev.offsetY + 10) + "px";
  tip.textContent = [o.id, "label: " + o.label, o.color ? "colour: " + o.color : null, "passable prior: " + o.passable, "known now: " + knownNow(o),
    o.confidence !== undefined ? "confidence: " + o.confidence : null, o.height !== undefined ? "height: " + o.height + " m" : null,
    "footprint: [" + o.min + "] – [" + o.max + "]"].filter(Boolean).join("\n");
});
// A click answers only a question about the clicked object: for "which one?" it picks a
// candidate; for "can I fly through …?" it opens an explicit yes / no choice for that object (a
// click never means "passable" by itself); any other click is ignored, with a hint.
function hint(text) { say("system", text, "hint"); }
function clickAnswer(o) {
  if (replay.kind) return hint(`${o.id}: this is a replay; nothing is sent to the robot.`);
  const q = state.question;
  if (!q) return hint(`${o.id}: the robot is not asking anything now.`);
  if (q.topic.kind === "target") {
    if (!q.topic.candidates.includes(o.id))
      return hint(`${o.id} is not one of the objects the robot asks about (${q.topic.candidates.join(", ")}).`);
    return sendAnswer(o.id);
  }
  if (q.topic.kind === "passability" && q.topic.objects.includes(o.id)) return choosePassable(o.id);
  hint(`The robot is not asking about ${o.id}; answer its question in words or click an object it names.`);
}
function choosePassable(id) {
  const box = $("choice"); box.hidden = false;
  $("choice-text").textContent = `Can the robot fly through ${id}?`;
  $("choice-yes").onclick = () => { box.hidden = true; sendAnswer(`${id} yes`); };
  $("choice-no").onclick = () => { box.hidden = true; sendAnswer(`${id} no`); };
  $("choice-cancel").onclick = () => { box.hidden = true; };
  $("choice-no").focus();
}
canvas.addEventListener("click", (ev) => {
  if (drag && drag.moved) return;
  if (state.mode === "coop") return coopClick(ev);
  const o = objectAt(ev);
  if (o) clickAnswer(o);
});
// For tests and scripts: the page pixel of an object's centre.
window.coplanObjectPixel = (id) => {
  const o = state.scene.objects.find((x) => x.id === id); const v = view();
  const c = px(v, [(o.min[0] + o.max[0]) / 2, (o.min[1] + o.max[1]) / 2]);
  const r = canvas.getBoundingClientRect();
  return [r.left + c[0] * r.width / canvas.width, r.top + c[1] * r.height / canvas.height];
};

// ---------- mission dialogue ----------
function speak(text) {
  if ($("mute").checked) return;
  if (state.config && state.config.tts !== "browser") {
    fetch("/api/speech/synthesize", { method: "POST", headers: auth(), body: JSON.stringify({ text }) })
      .then((r) => r.ok ? r.blob() : null).then((b) => { if (b) new Audio(URL.createObjectURL(b)).play().catch(() => {}); });
  } else if (window.speechSynthesis) {
    try { speechSynthesis.speak(new SpeechSynthesisUtterance(text)); } catch (e) { /* no voice */ }
  }
}

function showPlan(m) {
  const list = $("plan"); list.innerHTML = "";
  if (!m.outcome) return;
  $("plan-box").hidden = false;
  m.outcome.targets.forEach((t) => {
    const li = document.createElement("li"); li.className = "target";
    li.textContent = `"${t.description}" → ${t.object} (${t.how})`; list.appendChild(li);
  });
  m.outcome.legs.forEach((l, i) => {
    const li = document.createElement("li"); li.className = "leg";
    li.textContent = l.path
      ? `leg ${i + 1}: ${l.from} → ${l.to}, ${l.path.length.toFixed(2)} m` + (l.path.hypothesis.length ? `, through ${l.path.hypothesis.join(", ")}` : "") +
        ": " + l.path.waypoints.map((w) => `(${w[0].toFixed(2)}, ${w[1].toFixed(2)})`).join(" ")
      : `leg ${i + 1}: ${l.from} → ${l.to}: no safe path`;
    list.appendChild(li);
  });
  const q = m.outcome.metrics;
  const li = document.createElement("li"); li.className = "metrics";
  li.textContent = `questions ${q.target_queries + q.traversability_queries}, objects verified ${q.objects_verified}, interaction cost ${q.interaction_cost}`;
  list.appendChild(li);
  // Candidate paths of each leg, for the map.
  state.candidatePaths = [];
  for (const l of m.outcome.legs)
    api("POST", "/api/candidates", { from: l.from, to: l.to }).then((c) => { state.candidatePaths.push(...c.candidates); draw(); }).catch(() => {});
}

function onMissionEvent(id, ev) {
  // A stream of an earlier mission says nothing about this one.
  if (id !== state.mission) return;
  if (ev.type === "snapshot") {
    // Turns that happened before this tab connected.
    state.missionState = ev.state;
    for (const t of ev.state.transcript || [])
      if (t.speaker === "robot") { say("robot", t.text, t.about ? "question" : ""); speak(t.text); }
    if (ev.state.question) state.question = ev.state.question;
    if (ev.state.outcome) showPlan(ev.state);
  }
  if (ev.type === "event" && ev.event.event === "turn" && ev.event.speaker === "robot") {
    say("robot", ev.event.text, ev.event.about ? "question" : "");
    speak(ev.event.text);
  }
  if (ev.type === "question") { state.question = ev.question; $("input").placeholder = "Answer the robot…"; }
  if (ev.type === "event" && ev.event.event === "prototype") say("system", "plan prototype: " + ev.event.prototype.steps.map((s) => s.action).join(" → "));
  if (ev.type === "finished") {
    state.missionState = ev.state; state.question = null;
    if (ev.state.status === "failed") say("system", "failed: " + ev.state.error);
    else say("system", ev.state.status === "done" ? "plan ready" : "no safe path for some leg");
    showPlan(ev.state); $("input").placeholder = "Type an instruction…";
  }
  if (ev.type === "event" && ev.event.event === "kb") state.kb = ev.event.kb;
  if (ev.type === "uav") { state.uav = ev.pos; state.flying = true; (state.trail = state.trail || []).push(ev.pos); }
  if (ev.type === "executed") state.flying = false;
  if (ev.type === "executed") { say("system", "flight finished"); state.flown = true; }
  updateExecute();
  draw();
}

// Execute only with a complete plan that has not flown (or is flying).
function updateExecute() {
  const m = state.missionState;
  const ready = !!(m && m.status === "done" && m.outcome && m.outcome.legs.every((l) => l.path));
  $("execute").disabled = !ready || state.flying || state.flown;
  $("execute").title = state.flown ? "this plan has been flown; give a new instruction" :
    state.flying ? "flying" : ready ? "fly the plan" : "no complete plan yet";
}

// The connection status line: the stream of the current mission or episode.
function setConnection(s) {
  const el = $("connection");
  if (el) { el.textContent = s === "connected" ? "live updates: connected" : "live updates: closed"; el.className = s; }
}

// A WebSocket carries a one-time ticket from an authenticated request, never the token.
async function connect(path, onEvent) {
  const t = await api("POST", "/api/tickets", {});
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + path + "?ticket=" + encodeURIComponent(t.ticket));
  ws.onmessage = (m) => onEvent(JSON.parse(m.data));
  ws.onclose = () => onEvent({ type: "closed" });
  setConnection("connected");
  ws.addEventListener("close", () => setConnection("closed"));
  return ws;
}

async function sendAnswer(text, spoken) {
  say("human", text);
  // Cleared before the request: the next question may arrive before the response does.
  const asked = state.question;
  state.question = null;
  // The answer names the question it answers: it can never be taken for the next one; a spoken
  // answer says so, and the robot reads a spoken "yes" back before relying on it.
  try { await api("POST", `/api/missions/${state.mission}/answer`, { text, question_id: asked.id, spoken: !!spoken }); }
  catch (e) { state.question = asked; say("system", "error: " + e.message); }
}

$("say").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const text = $("input").value.trim();
  if (!text) return;
  $("input").value = "";
  const spoken = state.spokenInput; state.spokenInput = false;
  if (state.question && !replay.kind) return sendAnswer(text, spoken);
  // Leaving a replay: its transcript and controls go.
  if (replay.kind) { stopPlaying(); replay.kind = null; $("replay-controls").hidden = true; $("chat").innerHTML = ""; state.question = null; }
  say("human", text);
  // A new mission: the old one's stream is closed and its state forgotten (a replay too).
  if (state.missionWs) { state.missionWs.close(); state.missionWs = null; }
  state.mission = null; state.question = null;
  $("plan-box").hidden = true; state.candidatePaths = []; state.uav = null; state.missionState = null;
  state.kb = null; state.trail = [];
  state.flying = false; state.flown = false; updateExecute();
  try {
    const r = await api("POST", "/api/missions", { instruction: text, spoken });
    state.mission = r.id;
    state.missionWs = await connect(`/api/missions/${r.id}/ws`, (ev) => onMissionEvent(r.id, ev));
  } catch (e) { say("system", "error: " + e.message); }
});

// Typing over a recognised text makes it the operator's own words.
$("input").addEventListener("input", () => { state.spokenInput = false; });

$("execute").addEventListener("click", () => {
  state.flying = true; updateExecute();
  api("POST", `/api/missions/${state.mission}/execute`).catch((e) => { state.flying = false; updateExecute(); say("system", "error: " + e.message); });
});

// ---------- voice in ----------
// The page records PCM itself (Web Audio), encodes it as 16 kHz 16-bit WAV and uploads it:
// Chromium's MediaRecorder writes only WebM/Opus, which the offline recogniser cannot read. What
// was heard goes into the input box for the operator to check and edit; nothing spoken is sent
// without the operator pressing Send (and a spoken "yes" about an object is read back by the robot
// before it counts).
const voice = { rec: null };
const MAX_SECONDS = 6, SILENCE_SECONDS = 1.2;

function micMessage(e) {
  if (e && (e.name === "NotAllowedError" || e.name === "SecurityError" || e === "not-allowed"))
    return "The microphone is blocked for this page: allow it in the browser (the icon in the address bar), or type the answer.";
  if (e && (e.name === "NotFoundError" || e === "audio-capture")) return "No microphone was found: type the answer instead.";
  return "The microphone could not be used (" + (e && (e.message || e.name || e)) + "): type the answer instead.";
}

// The microphone of the view in use: the mission's, or the cooperation view's question box.
const micButton = () => $(state.mode === "coop" ? "sim-mic" : "mic");
// Voice hints go where the operator is looking.
function voiceHint(text, cls) {
  if (state.mode !== "coop") return say("system", text, cls || "hint");
  const li = document.createElement("li"); li.textContent = text; li.className = cls || "hint";
  $("sim-dialogue").appendChild(li);
}

function setRecording(on, text) {
  const b = micButton();
  b.classList.toggle("recording", on);
  b.setAttribute("aria-pressed", on ? "true" : "false");
  b.textContent = on ? (text || "Stop") : "Speak";
  if (state.mode !== "coop") $("level").hidden = !on;
}

// 16-bit mono WAV at `rate` from Float32 samples at `from` Hz (box-filter decimation).
function encodeWav(chunks, from, rate) {
  const n = chunks.reduce((a, c) => a + c.length, 0);
  const all = new Float32Array(n); let o = 0;
  for (const c of chunks) { all.set(c, o); o += c.length; }
  const ratio = from / rate, out = Math.floor(n / ratio);
  const pcm = new Int16Array(out);
  for (let i = 0; i < out; i++) {
    const a = Math.floor(i * ratio), b = Math.min(n, Math.floor((i + 1) * ratio));
    let s = 0; for (let k = a; k < b; k++) s += all[k];
    const v = Math.max(-1, Math.min(1, s / Math.max(1, b - a)));
    pcm[i] = v < 0 ? v * 0x8000 : v * 0x7fff;
  }
  const buf = new ArrayBuffer(44 + pcm.length * 2), d = new DataView(buf);
  const str = (off, t) => { for (let i = 0; i < t.length; i++) d.setUint8(off + i, t.charCodeAt(i)); };
  str(0, "RIFF"); d.setUint32(4, 36 + pcm.length * 2, true); str(8, "WAVE"); str(12, "fmt ");
  d.setUint32(16, 16, true); d.setUint16(20, 1, true); d.setUint16(22, 1, true);
  d.setUint32(24, rate, true); d.setUint32(28, rate * 2, true); d.setUint16(32, 2, true); d.setUint16(34, 16, true);
  str(36, "data"); d.setUint32(40, pcm.length * 2, true);
  new Int16Array(buf, 44).set(pcm);
  return new Blob([buf], { type: "audio/wav" });
}

async function startRecording() {
  let stream;
  try {
    stream = await navigator.mediaDevices.getUserMedia({ audio: { channelCount: 1, echoCancellation: false, noiseSuppression: false, autoGainControl: false } });
  } catch (e) { voiceHint(micMessage(e)); return; }
  const ac = new AudioContext();
  const src = ac.createMediaStreamSource(stream);
  const proc = ac.createScriptProcessor(4096, 1, 1);
  const rec = { stream, ac, proc, chunks: [], heard: false, quiet: 0, t0: performance.now(), done: false };
  voice.rec = rec;
  proc.onaudioprocess = (e) => {
    if (rec.done) return;
    const x = e.inputBuffer.getChannelData(0);
    rec.chunks.push(new Float32Array(x));
    let sum = 0; for (let i = 0; i < x.length; i++) sum += x[i] * x[i];
    const rms = Math.sqrt(sum / x.length);
    $("level-bar").style.width = Math.min(100, Math.round(rms * 400)) + "%";
    const dt = x.length / ac.sampleRate;
    if (rms > 0.02) { rec.heard = true; rec.quiet = 0; } else if (rec.heard) rec.quiet += dt;
    const elapsed = (performance.now() - rec.t0) / 1000;
    setRecording(true, `Stop (${Math.max(0, MAX_SECONDS - elapsed).toFixed(0)} s)`);
    // Stop after a pause once something was said, or at the limit.
    if ((rec.heard && rec.quiet > SILENCE_SECONDS) || elapsed > MAX_SECONDS) stopRecording();
  };
  src.connect(proc); proc.connect(ac.destination);
  setRecording(true, `Stop (${MAX_SECONDS} s)`);
}

async function stopRecording() {
  const rec = voice.rec;
  if (!rec || rec.done) return;
  rec.done = true; voice.rec = null;
  setRecording(false);
  rec.stream.getTracks().forEach((t) => t.stop());
  const rate = rec.ac.sampleRate;
  rec.ac.close();
  if (!rec.heard) { voiceHint("Nothing was heard: speak closer to the microphone, or type the answer."); return; }
  const wav = encodeWav(rec.chunks, rate, 16000);
  window.coplanLastRecording = wav; // for tests and debugging: what was sent
  const button = micButton();
  button.disabled = true;
  // The recogniser expects the words of the open question (the mission's or the episode's).
  const q = state.mode === "coop" ? (state.simQuestion && state.sim !== null ? `?sim=${state.sim}` : "")
    : state.question && state.mission !== null ? `?mission=${state.mission}` : "";
  try {
    const r = await fetch("/api/speech/transcribe" + q, { method: "POST", headers: { "Authorization": auth().Authorization, "Content-Type": "audio/wav" }, body: wav });
    const d = await r.json().catch(() => ({}));
    if (!r.ok) throw new Error(d.error || ("HTTP " + r.status));
    heard(d.text || "");
  } catch (e) {
    voiceHint("Speech recognition is unavailable (" + e.message + "): type the answer.");
  } finally { button.disabled = false; }
}

// What the recogniser heard goes into the box, marked as spoken, for the operator to confirm.
function heard(text) {
  text = text.trim();
  if (!text) { voiceHint("Nothing was recognised: try again, or type the answer."); return; }
  if (state.mode === "coop") {
    $("sim-answer-text").value = text; $("sim-answer-text").focus();
    voiceHint(`Heard "${text}". Check it, edit it if needed, then press Send.`, "heard");
    return;
  }
  $("input").value = text; state.spokenInput = true;
  $("input").focus();
  say("system", `Heard "${text}". Check it, edit it if needed, then press Send.`, "heard");
}

function listen() {
  if (voice.rec) return stopRecording();
  const Rec = window.SpeechRecognition || window.webkitSpeechRecognition;
  if (Rec && state.config && state.config.stt === "browser") {
    const r = new Rec(); r.lang = "en-US";
    r.onresult = (e) => heard(e.results[0][0].transcript);
    r.onerror = (e) => voiceHint(e.error === "no-speech" ? "Nothing was heard: try again, or type the answer." : micMessage(e.error));
    r.onend = () => setRecording(false);
    try { r.start(); setRecording(true, "Listening…"); } catch (e) { voiceHint(micMessage(e)); }
    return;
  }
  if (state.config && state.config.stt === "browser")
    return voiceHint("This browser has no speech recognition, and the server's is off (--stt browser): type the answer.");
  if (!navigator.mediaDevices || !window.AudioContext) return voiceHint("This page cannot use a microphone here (it needs http://localhost or https): type the answer.");
  startRecording();
}
$("mic").addEventListener("click", listen);
$("sim-mic").addEventListener("click", listen);

// ---------- cooperation ----------
function coopClick(ev) {
  if (!state.sim || !state.simLayout) return;
  const v = view(); const r = canvas.getBoundingClientRect();
  const x = (ev.clientX - r.left - v.ox) / v.s, y = (v.oy - (ev.clientY - r.top)) / v.s;
  const t = state.simLayout.tasks.find((t) => Math.hypot(t.pos[0] - x, t.pos[1] - y) < 0.6);
  state.manualPoint = null;
  if (t) api("POST", `/api/sims/${state.sim}/human`, { target: t.id }).catch((e) => ($("sim-status").textContent = e.message));
}

// Arrow keys steer a manually driven human: each press moves its goal point by 0.5 m.
document.addEventListener("keydown", (ev) => {
  const d = { ArrowLeft: [-0.5, 0], ArrowRight: [0.5, 0], ArrowUp: [0, 0.5], ArrowDown: [0, -0.5] }[ev.key];
  if (!d || state.mode !== "coop" || !state.sim || !state.simState || $("human").value !== "manual") return;
  ev.preventDefault();
  const base = state.manualPoint || state.simState.human;
  const a = state.simLayout.arena;
  const p = [Math.min(a.max[0], Math.max(a.min[0], base[0] + d[0])), Math.min(a.max[1], Math.max(a.min[1], base[1] + d[1]))];
  state.manualPoint = p;
  api("POST", `/api/sims/${state.sim}/human`, { point: p }).catch((e) => ($("sim-status").textContent = e.message));
});

function drawBars(st) {
  const box = $("bars"); box.innerHTML = "";
  if (st.team) {
    for (const h of st.team.humans) beliefBars(box, { ...h, completed: st.completed }, `${h.id}'s`, h.id);
    return;
  }
  beliefBars(box, st, "the human's");
}
// One bar set: `who`'s belief over its next task (a team's humans each get one, labelled).
function beliefBars(box, st, who, id) {
  const tau = state.config && state.config.tau !== undefined ? state.config.tau : 0.5;
  const head = document.createElement("div"); head.className = "bar head";
  head.textContent = `belief over ${who} next task (the robot switches above τ = ${tau})`;
  if (id) { head.dataset.human = id; head.style.borderLeft = `4px solid ${agentColour(id)}`; head.style.paddingLeft = "4px"; }
  box.appendChild(head);
  for (const t of state.simLayout.tasks) {
    const p = st.belief[t.id] || 0;
    const row = document.createElement("div"); row.className = "bar" + (st.completed.includes(t.id) ? " done" : "");
    const name = document.createElement("span"); name.className = "name"; name.textContent = t.id + (t.kind === "cooperative" ? " (together)" : "");
    const track = document.createElement("span"); track.className = "track";
    const fill = document.createElement("span"); fill.className = "fill"; fill.style.width = Math.round(p * 200) + "px";
    const line = document.createElement("span"); line.className = "tau"; line.style.left = Math.round(tau * 200) + "px";
    track.append(fill, line);
    const val = document.createElement("span"); val.textContent = p.toFixed(2) + (st.human_intent === t.id ? " ← most likely" : "");
    row.append(name, track, val);
    if (id) { row.dataset.human = id; fill.style.background = agentColour(id); }
    box.appendChild(row);
  }
}

// Who finished what, when: a task completed while the robot was nearer to it than the human was
// the robot's (cooperative ones are both's).
function noteCompletions(st) {
  const seen = state.timeline || (state.timeline = []);
  // A team frame says who finished each task (`robot0`, `human1`, …).
  if (st.team) for (const d of st.team.done_by) { if (!seen.some((e) => e.task === d.task)) seen.push({ t: d.t, task: d.task, by: d.by.join(" + ") }); }
  for (const id of st.completed) {
    if (seen.some((e) => e.task === id)) continue;
    const t = state.simLayout.tasks.find((x) => x.id === id);
    const dr = Math.hypot(st.robot[0] - t.pos[0], st.robot[1] - t.pos[1]);
    const dh = Math.hypot(st.human[0] - t.pos[0], st.human[1] - t.pos[1]);
    seen.push({ t: st.t, task: id, by: t.kind === "cooperative" ? "both" : (dr <= dh ? "robot" : "human") });
  }
  $("timeline").innerHTML = "";
  for (const e of seen) {
    const li = document.createElement("li");
    li.textContent = `${e.t.toFixed(1)} s: ${e.task} — ${e.by}`;
    $("timeline").appendChild(li);
  }
}

// ---------- mode-2 questions (beyond the paper) ----------
// A question is spoken and shown with its answer buttons; the answer names the question's id,
// so a late click can never answer the next one. What the robot understood is shown and said.
const taskName = (id) => { const n = id.replace(/[-_]/g, " "); return n.startsWith("the ") ? n : "the " + n; };
function showSimQuestion(q) {
  if (state.simQuestion && state.simQuestion.id === q.id) return;
  state.simQuestion = q;
  $("sim-question-text").textContent = q.text;
  const box = $("sim-question-buttons"); box.innerHTML = "";
  const operator = state.simAnswers === "operator";
  const add = (label, body) => {
    const b = document.createElement("button"); b.type = "button"; b.textContent = label;
    b.addEventListener("click", () => answerSim(body));
    box.appendChild(b);
  };
  if (operator) {
    if (q.kind === "confirm") { add("Yes", { text: "yes" }); add("No", { text: "no" }); }
    else for (const t of q.tasks) add(taskName(t), { task: t });
    add("I don't know", { text: "I don't know" });
  }
  $("sim-say").hidden = !operator;
  $("sim-question").hidden = false;
  const li = document.createElement("li"); li.textContent = `${q.asked_at.toFixed(1)} s, robot: ${q.text}`;
  $("sim-dialogue").appendChild(li);
  speak(q.text);
}
function closeSimQuestion() { state.simQuestion = null; $("sim-question").hidden = true; $("sim-answer-text").value = ""; }
async function answerSim(body) {
  const q = state.simQuestion;
  if (!q || state.sim === null) return;
  try { await api("POST", `/api/sims/${state.sim}/answer`, { question_id: q.id, ...body }); }
  catch (e) { const li = document.createElement("li"); li.textContent = "not taken: " + e.message; $("sim-dialogue").appendChild(li); }
}
$("sim-say").addEventListener("submit", (e) => {
  e.preventDefault();
  const text = $("sim-answer-text").value.trim();
  if (text) answerSim({ text });
});
function noteSimAnswer(ev) {
  if (state.simQuestion && state.simQuestion.id === ev.question_id) closeSimQuestion();
  const li = document.createElement("li");
  li.textContent = (ev.answer === null ? "(no answer)" : `"${ev.answer}"`) + ` → ${ev.text}`;
  li.className = "reading " + ev.reading;
  $("sim-dialogue").appendChild(li);
  speak(ev.text);
}

// What the robots head for, for the status line: every robot of a team, else the one robot.
function robotsSay(st) {
  if (!st.team) return `robot → ${st.robot_task || "–"} (${st.reason})`;
  return st.team.robots.map((r) => `${r.id} → ${r.task || "–"} (${r.reason})`).join(", ");
}

$("start-sim").addEventListener("click", async () => {
  // One episode at a time: Start is off until this one ends, and an old stream is closed.
  if (state.simWs) { state.simWs.close(); state.simWs = null; }
  $("start-sim").disabled = true;
  state.simLayout = state.layouts.find((l) => l.name === $("layout").value);
  state.simState = null; state.sim = null; state.timeline = []; state.simTrails = {};
  closeSimQuestion(); $("sim-dialogue").innerHTML = "";
  state.simAnswers = $("human").value === "manual" ? "operator" : $("sim-answers").value;
  const req = { layout: $("layout").value, human: $("human").value, operator: +$("operator").value, policy: $("policy").value };
  if ($("sim-ask").checked)
    req.ask = { answers: state.simAnswers, question_cost: +$("sim-question-cost").value, response_delay: +$("sim-response-delay").value,
      answer_timeout: +$("sim-answer-timeout").value };
  try {
    const r = await api("POST", "/api/sims", req);
    state.sim = r.id;
    state.simWs = await connect(`/api/sims/${r.id}/ws`, (ev) => {
      if (r.id !== state.sim) return;
      if (ev.type === "done" || ev.type === "closed" || (ev.type === "snapshot" && ev.state.status !== "running"))
        $("start-sim").disabled = false;
      if (ev.type === "sim_question") showSimQuestion(ev.question);
      if (ev.type === "sim_answer") noteSimAnswer(ev);
      if (ev.type === "snapshot" && ev.state.state && ev.state.state.question) showSimQuestion(ev.state.state.question);
      if (ev.type === "state" && !ev.question && state.simQuestion && state.simAnswers === "operator") closeSimQuestion();
      if (ev.type === "state") { state.simState = ev; if (ev.team) noteTrails(ev.team); drawBars(ev); noteCompletions(ev); $("sim-status").textContent = `t = ${ev.t.toFixed(1)} s, ${robotsSay(ev)}, done: ${ev.completed.join(", ") || "none"}`; draw(); }
      if (ev.type === "done" && ev.robot_distances) {
        const by = (state.timeline || []).map((e) => `${e.task}: ${e.by}`).join("; ") || "none";
        $("sim-status").textContent = `Finished in ${ev.completion_time.toFixed(1)} s${ev.timed_out ? " (time limit)" : ""}. ` +
          `Done by: ${by}. Distances: humans ${ev.human_distances.map((d) => d.toFixed(1)).join(", ")} m, robots ${ev.robot_distances.map((d) => d.toFixed(1)).join(", ")} m. ` +
          `Intent read right ${(ev.top1 * 100).toFixed(0)} % of the time (mean over the humans).`;
      } else if (ev.type === "done") {
        const by = (w) => (state.timeline || []).filter((e) => e.by === w).map((e) => e.task).join(", ") || "none";
        $("sim-status").textContent = `Finished in ${ev.completion_time.toFixed(1)} s${ev.timed_out ? " (time limit)" : ""}. ` +
          `Robot: ${by("robot")}; human: ${by("human")}; together: ${by("both")}. ` +
          `Distances: human ${ev.human_distance.toFixed(1)} m, robot ${(ev.total_distance - ev.human_distance).toFixed(1)} m. ` +
          `Intent read right ${(ev.top1 * 100).toFixed(0)} % of the time.` +
          (ev.questions ? ` The robot asked ${ev.questions} question${ev.questions > 1 ? "s" : ""}.` : "");
        closeSimQuestion();
      }
    });
  } catch (e) { $("sim-status").textContent = "error: " + e.message; $("start-sim").disabled = false; }
});

function setMode(mode) {
  state.mode = mode;
  $("tooltip").hidden = true;
  $("tab-mission").classList.toggle("active", mode === "mission");
  $("tab-coop").classList.toggle("active", mode === "coop");
  $("mission-panel").hidden = mode !== "mission";
  $("coop-panel").hidden = mode !== "coop";
  $("legend").hidden = mode !== "mission";
  $("coop-legend").hidden = mode !== "coop";
  if (mode === "coop" && !state.simLayout) state.simLayout = state.layouts.find((l) => l.name === $("layout").value);
  draw();
}
$("tab-mission").addEventListener("click", () => setMode("mission"));
$("tab-coop").addEventListener("click", () => setMode("coop"));

// ---------- replay ----------
// A recorded session played back on the map: the JSON lines `coplan plan --record` writes (on the
// scene the server has loaded), or the CSV `coplan sim --trace` writes (on the layout whose tasks
// it names). A time slider, play / pause and a speed; nothing is sent to the robot.
const replay = { kind: null, t: 0, end: 0, playing: false, timer: null };

function replayMission(events) {
  // One second per dialogue event, then the flight at 1 m/s along the planned legs.
  const plan = events.find((e) => e.event === "plan");
  const pts = plan ? plan.legs.filter((l) => l.path).flatMap((l, i) => i ? l.path.waypoints.slice(1) : l.path.waypoints) : [];
  let len = 0; const cum = [0];
  for (let i = 1; i < pts.length; i++) { len += Math.hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]); cum.push(len); }
  Object.assign(replay, { kind: "mission", events, pts, cum, flightStart: events.length, end: events.length + len });
}

function replayTrace(text) {
  const lines = text.trim().split(/\r?\n/);
  const head = lines[0].split(",");
  const col = (n) => head.indexOf(n);
  for (const need of ["t", "robot_x", "robot_y", "human_x", "human_y"])
    if (col(need) < 0) throw new Error(`not a sim trace: no ${need} column`);
  const tasks = head.filter((h) => h.startsWith("p_")).map((h) => h.slice(2));
  const layout = state.layouts.find((l) => l.tasks.length === tasks.length && l.tasks.every((t) => tasks.includes(t.id)));
  if (!layout) throw new Error(`no layout on this server has the tasks ${tasks.join(", ")}`);
  const rows = lines.slice(1).map((l) => l.split(","));
  Object.assign(replay, { kind: "trace", rows, col, tasks, layout, end: +rows[rows.length - 1][col("t")] });
}

function showReplay() {
  const t = replay.t;
  $("replay-time").textContent = `${t.toFixed(1)} / ${replay.end.toFixed(1)} s`;
  $("replay-slider").value = String(Math.round(1000 * t / Math.max(replay.end, 1e-9)));
  if (replay.kind === "mission") {
    if (state.mode !== "mission") setMode("mission");
    const upto = replay.events.slice(0, Math.min(replay.events.length, Math.floor(t) + 1));
    $("chat").innerHTML = "";
    state.kb = null; state.question = null; state.missionState = null; state.uav = null; state.trail = [];
    for (const e of upto) {
      if (e.event === "turn") say(e.speaker === "robot" ? "robot" : "human", e.text, e.speaker === "robot" && e.about ? "question" : "");
      if (e.event === "question") state.question = e.question;
      if (e.event === "kb") state.kb = e.kb;
      if (e.event === "plan") {
        state.question = null;
        state.missionState = { status: e.legs.every((l) => l.path) ? "done" : "no_safe_path", outcome: { legs: e.legs, targets: e.targets, metrics: e.metrics, kb: state.kb } };
        showPlan(state.missionState);
      }
    }
    if (t > replay.flightStart && replay.pts.length) {
      const d = t - replay.flightStart;
      let i = replay.cum.findIndex((c) => c >= d); if (i < 1) i = i === 0 ? 1 : replay.pts.length - 1;
      const a = replay.pts[i - 1], b = replay.pts[i], f = Math.min(1, (d - replay.cum[i - 1]) / Math.max(1e-9, replay.cum[i] - replay.cum[i - 1]));
      state.uav = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
      state.trail = replay.pts.slice(0, i).concat([state.uav]);
    }
  } else if (replay.kind === "trace") {
    if (state.mode !== "coop") setMode("coop");
    state.simLayout = replay.layout;
    const c = replay.col;
    let r = replay.rows.find((row) => +row[c("t")] >= t - 1e-9) || replay.rows[replay.rows.length - 1];
    const belief = {}; for (const id of replay.tasks) belief[id] = +r[c("p_" + id)];
    const completed = c("completed") >= 0 && r[c("completed")] ? r[c("completed")].split(";") : [];
    const best = replay.tasks.reduce((a, b) => (belief[b] > belief[a] ? b : a));
    state.simState = { t: +r[c("t")], robot: [+r[c("robot_x")], +r[c("robot_y")]], human: [+r[c("human_x")], +r[c("human_y")]],
      belief, completed, robot_task: r[c("robot_target")] || null, human_goal: r[c("human_goal")] || null, human_intent: best, reason: r[c("reason")] || "" };
    state.timeline = [];
    // Completions up to now, from the rows (the trace says when each task appeared as done).
    for (const row of replay.rows) {
      if (+row[c("t")] > t + 1e-9) break;
      const done = row[c("completed")] ? row[c("completed")].split(";") : [];
      noteCompletions({ t: +row[c("t")], robot: [+row[c("robot_x")], +row[c("robot_y")]], human: [+row[c("human_x")], +row[c("human_y")]], completed: done });
    }
    drawBars(state.simState);
    $("sim-status").textContent = `replay: t = ${state.simState.t.toFixed(1)} s, robot → ${state.simState.robot_task || "–"} (${state.simState.reason}), done: ${completed.join(", ") || "none"}`;
  }
  draw();
}

function stopPlaying() { replay.playing = false; clearInterval(replay.timer); $("replay-play").textContent = "Play"; }
$("replay-file").addEventListener("change", async () => {
  const f = $("replay-file").files[0]; if (!f) return;
  stopPlaying();
  // Live streams are closed: a replay shows only what was recorded.
  if (state.missionWs) { state.missionWs.close(); state.missionWs = null; }
  if (state.simWs) { state.simWs.close(); state.simWs = null; }
  state.mission = null; state.sim = null;
  try {
    const text = await f.text();
    if (text.trimStart().startsWith("{")) {
      const events = text.split(/\r?\n/).filter((l) => l.trim()).map((l, i) => { try { return JSON.parse(l); } catch (e) { throw new Error(`line ${i + 1} is not JSON`); } });
      if (!events.length || events[0].event !== "session") throw new Error("not a `coplan plan --record` file: the first line is not a session event");
      replayMission(events);
    } else replayTrace(text);
    $("replay-controls").hidden = false;
    replay.t = 0; showReplay();
    $("replay-info").textContent = `replaying ${f.name} (${replay.kind === "mission" ? "a recorded mission, on the server's scene" : "a simulation trace, on layout " + replay.layout.name}); nothing is sent to the robot`;
  } catch (e) { say("system", "Cannot replay " + f.name + ": " + e.message, "hint"); }
});
$("replay-slider").addEventListener("input", () => { stopPlaying(); replay.t = replay.end * +$("replay-slider").value / 1000; showReplay(); });
$("replay-play").addEventListener("click", () => {
  if (replay.playing) return stopPlaying();
  if (replay.t >= replay.end) replay.t = 0;
  replay.playing = true; $("replay-play").textContent = "Pause";
  replay.timer = setInterval(() => {
    replay.t = Math.min(replay.end, replay.t + 0.1 * +$("replay-speed").value);
    showReplay();
    if (replay.t >= replay.end) stopPlaying();
  }, 100);
});
// For tests: jump to a time.
window.coplanReplayAt = (t) => { stopPlaying(); replay.t = Math.min(replay.end, t); showReplay(); return replay.end; };

async function start() {
  try {
    state.config = await api("GET", "/api/config");
  } catch (e) {
    say("system", "The page cannot start: " + e.message, "hint");
    return;
  }
  $("voice-info").textContent = `language: ${state.config.backend} · speech out: ${state.config.tts} · speech in: ${state.config.stt}`;
  state.scene = await api("GET", "/api/scene");
  state.layouts = await api("GET", "/api/layouts");
  for (const l of state.layouts) {
    const o = document.createElement("option"); o.value = l.name;
    o.textContent = l.humans || l.robots ? `${l.name} (team: ${(l.humans || [1]).length} humans, ${(l.robots || [1]).length} robots)` : l.name;
    $("layout").appendChild(o);
  }
  updateExecute();
  say("system", "Type or speak an instruction, e.g. \"Get the medicine from the box and deliver it to the person\".");
  draw();
}
$("token").addEventListener("change", () => {
  try { sessionStorage.setItem("coplan-token", $("token").value.trim()); } catch (_) { /* storage off */ }
  if (!state.config) start();
});
start();
