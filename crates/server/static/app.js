// coplan web interface: the map, the mission dialogue, the cooperation view and voice.
// Plain JavaScript, no build step; talks to the REST + WebSocket API of docs/api.md.
"use strict";

const $ = (id) => document.getElementById(id);
const state = {
  scene: null, config: null, mission: null, missionState: null, question: null,
  candidatePaths: [], uav: null, sim: null, simState: null, layouts: [], mode: "mission",
  simLayout: null,
};

// The token comes from the URL fragment (#token=…) that `coplan serve` prints, or the box.
const fromHash = new URLSearchParams(location.hash.slice(1)).get("token");
if (fromHash) $("token").value = fromHash;
const auth = () => ({ "Authorization": "Bearer " + $("token").value.trim(), "Content-Type": "application/json" });

async function api(method, path, body) {
  const r = await fetch(path, { method, headers: auth(), body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(data.error || ("HTTP " + r.status));
  return data;
}

function say(speaker, text, cls) {
  const div = document.createElement("div");
  div.className = "msg " + speaker + (cls ? " " + cls : "");
  div.textContent = text;
  $("chat").appendChild(div);
  $("chat").scrollTop = $("chat").scrollHeight;
  return div;
}

// ---------- map drawing ----------
const canvas = $("map");
const ctx = canvas.getContext("2d");
function view() {
  const a = state.mode === "coop" && state.simLayout ? state.simLayout.arena : state.scene.arena;
  const w = a.max[0] - a.min[0], h = a.max[1] - a.min[1];
  const s = Math.min((canvas.width - 20) / w, (canvas.height - 20) / h);
  return { s, ox: 10 - a.min[0] * s, oy: canvas.height - 10 + a.min[1] * s, a };
}
const px = (v, p) => [v.ox + p[0] * v.s, v.oy - p[1] * v.s];

function drawPath(v, pts, colour, width, dash) {
  if (!pts || pts.length < 2) return;
  ctx.beginPath();
  ctx.setLineDash(dash || []);
  ctx.strokeStyle = colour; ctx.lineWidth = width;
  pts.forEach((p, i) => { const q = px(v, p); i ? ctx.lineTo(q[0], q[1]) : ctx.moveTo(q[0], q[1]); });
  ctx.stroke();
  ctx.setLineDash([]);
}

function dot(v, p, colour, r, label) {
  const q = px(v, p);
  ctx.fillStyle = colour; ctx.beginPath(); ctx.arc(q[0], q[1], r, 0, 2 * Math.PI); ctx.fill();
  if (label) { ctx.fillStyle = "#111"; ctx.font = "12px sans-serif"; ctx.fillText(label, q[0] + r + 2, q[1] - r); }
}

function candidatesNow() {
  const m = state.missionState;
  const ids = new Map();
  if (m && m.outcome) for (const t of m.outcome.targets) for (const [id, p] of t.candidates) ids.set(id, p);
  if (state.question && state.question.topic.kind === "target")
    for (const id of state.question.topic.candidates) if (!ids.has(id)) ids.set(id, null);
  return ids;
}

function draw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!state.scene) return;
  const v = view();
  ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
  const c0 = px(v, v.a.min), c1 = px(v, v.a.max);
  ctx.strokeRect(c0[0], c1[1], c1[0] - c0[0], c0[1] - c1[1]);
  if (state.mode === "coop") return drawCoop(v);
  const cands = candidatesNow();
  const asked = state.question && state.question.topic.kind === "passability" ? state.question.topic.objects : [];
  for (const o of state.scene.objects) {
    const a = px(v, o.min), b = px(v, o.max);
    let fill = "#555";
    if (o.passable >= 1) fill = "#ddd"; else if (o.passable > 0) fill = "#f0a030";
    if (cands.has(o.id)) fill = "#3bb273";
    ctx.fillStyle = fill; ctx.fillRect(a[0], b[1], b[0] - a[0], a[1] - b[1]);
    if (asked.includes(o.id)) { ctx.strokeStyle = "#e4572e"; ctx.lineWidth = 3; ctx.strokeRect(a[0] - 2, b[1] - 2, b[0] - a[0] + 4, a[1] - b[1] + 4); }
    ctx.fillStyle = "#111"; ctx.font = "11px sans-serif";
    let label = o.id;
    if (o.passable > 0 && o.passable < 1) label += " p=" + o.passable;
    if (cands.has(o.id) && cands.get(o.id) !== null) label += " prior " + cands.get(o.id).toFixed(2);
    ctx.fillText(label, a[0], b[1] - 3);
  }
  for (const c of state.candidatePaths) {
    drawPath(v, c.waypoints, "#999", 1.5, [5, 4]);
    // Label each candidate with the objects it assumes passable.
    const mid = c.waypoints[Math.floor(c.waypoints.length / 2)];
    if (mid && c.hypothesis.length) {
      const q = px(v, mid); ctx.fillStyle = "#666"; ctx.font = "10px sans-serif";
      ctx.fillText("assumes " + c.hypothesis.join(", "), q[0] + 4, q[1] + 12);
    }
  }
  const m = state.missionState;
  if (m && m.outcome) for (const l of m.outcome.legs) if (l.path) drawPath(v, l.path.waypoints, "#1f6feb", 3);
  dot(v, state.scene.robot.start, "#1f3a5f", 6, "start");
  if (state.uav) dot(v, state.uav, "#e4572e", 7, "UAV");
}

function drawCoop(v) {
  const l = state.simLayout;
  for (const o of l.obstacles || []) {
    const a = px(v, o.min), b = px(v, o.max);
    ctx.fillStyle = "#555"; ctx.fillRect(a[0], b[1], b[0] - a[0], a[1] - b[1]);
  }
  const st = state.simState;
  const done = st ? st.completed : [];
  for (const t of l.tasks) {
    const colour = done.includes(t.id) ? "#bbb" : (t.kind === "cooperative" ? "#e4572e" : "#3bb273");
    dot(v, t.pos, colour, 10, t.id + (t.kind === "cooperative" ? " (coop)" : ""));
  }
  if (st) {
    dot(v, st.robot, "#1f6feb", 7, "robot → " + (st.robot_task || "–"));
    dot(v, st.human, "#f0a030", 7, "human");
  }
}

// Hover shows an object's attributes; a click answers the open question.
function objectAt(ev) {
  if (!state.scene || state.mode !== "mission") return null;
  const v = view(); const r = canvas.getBoundingClientRect();
  const x = (ev.clientX - r.left - v.ox) / v.s, y = (v.oy - (ev.clientY - r.top)) / v.s;
  return state.scene.objects.find((o) => x >= o.min[0] - 0.1 && x <= o.max[0] + 0.1 && y >= o.min[1] - 0.1 && y <= o.max[1] + 0.1);
}
canvas.addEventListener("mousemove", (ev) => {
  const o = objectAt(ev); const tip = $("tooltip");
  if (!o) { tip.hidden = true; return; }
  tip.hidden = false;
  tip.style.left = (ev.offsetX + 14) + "px"; tip.style.top = (ev.offsetY + 10) + "px";
  tip.textContent = [o.id, "label: " + o.label, o.color ? "colour: " + o.color : null, "passable prior: " + o.passable,
    o.confidence !== undefined ? "confidence: " + o.confidence : null, o.height !== undefined ? "height: " + o.height + " m" : null,
    "footprint: [" + o.min + "] – [" + o.max + "]"].filter(Boolean).join("\n");
});
// A click answers only a question about the clicked object: for "which one?" it picks a
// candidate; for "can I fly through …?" it opens an explicit yes / no choice for that object (a
// click never means "passable" by itself); any other click is ignored, with a hint.
function hint(text) { say("system", text, "hint"); }
function clickAnswer(o) {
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

function onMissionEvent(ev) {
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
  if (ev.type === "uav") state.uav = ev.pos;
  if (ev.type === "executed") say("system", "flight finished");
  draw();
}

// A WebSocket carries a one-time ticket from an authenticated request, never the token.
async function connect(path, onEvent) {
  const t = await api("POST", "/api/tickets", {});
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + path + "?ticket=" + encodeURIComponent(t.ticket));
  ws.onmessage = (m) => onEvent(JSON.parse(m.data));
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
  if (state.question) return sendAnswer(text, spoken);
  say("human", text);
  $("plan-box").hidden = true; state.candidatePaths = []; state.uav = null; state.missionState = null;
  try {
    const r = await api("POST", "/api/missions", { instruction: text, spoken });
    state.mission = r.id;
    connect(`/api/missions/${r.id}/ws`, onMissionEvent);
  } catch (e) { say("system", "error: " + e.message); }
});

// Typing over a recognised text makes it the operator's own words.
$("input").addEventListener("input", () => { state.spokenInput = false; });

$("execute").addEventListener("click", () => api("POST", `/api/missions/${state.mission}/execute`).catch((e) => say("system", "error: " + e.message)));

// Voice in: the browser's recogniser where it exists, else record and let the server transcribe.
$("mic").addEventListener("click", async () => {
  const Rec = window.SpeechRecognition || window.webkitSpeechRecognition;
  if (Rec && (!state.config || state.config.stt === "browser")) {
    const r = new Rec(); r.lang = "en-US";
    r.onresult = (e) => { $("input").value = e.results[0][0].transcript; state.spokenInput = true; $("say").requestSubmit(); };
    r.start(); return;
  }
  if (!navigator.mediaDevices) { say("system", "no microphone available"); return; }
  const stream = await navigator.mediaDevices.getUserMedia({ audio: true });
  const rec = new MediaRecorder(stream); const chunks = [];
  rec.ondataavailable = (e) => chunks.push(e.data);
  rec.onstop = async () => {
    const r = await fetch("/api/speech/transcribe", { method: "POST", headers: { "Authorization": auth().Authorization }, body: new Blob(chunks) });
    const d = await r.json();
    if (d.text) { $("input").value = d.text; state.spokenInput = true; $("say").requestSubmit(); } else say("system", "speech: " + (d.error || "nothing heard"));
  };
  rec.start(); setTimeout(() => rec.stop(), 4000);
});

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
  for (const t of state.simLayout.tasks) {
    const p = st.belief[t.id] || 0;
    const row = document.createElement("div"); row.className = "bar" + (st.completed.includes(t.id) ? " done" : "");
    const name = document.createElement("span"); name.className = "name"; name.textContent = t.id;
    const fill = document.createElement("span"); fill.className = "fill"; fill.style.width = Math.round(p * 200) + "px";
    const val = document.createElement("span"); val.textContent = p.toFixed(2);
    row.append(name, fill, val);
    box.appendChild(row);
  }
}

$("start-sim").addEventListener("click", async () => {
  state.simLayout = state.layouts.find((l) => l.name === $("layout").value);
  try {
    const r = await api("POST", "/api/sims", { layout: $("layout").value, human: $("human").value, operator: +$("operator").value, policy: $("policy").value });
    state.sim = r.id;
    connect(`/api/sims/${r.id}/ws`, (ev) => {
      if (ev.type === "state") { state.simState = ev; drawBars(ev); $("sim-status").textContent = `t = ${ev.t.toFixed(1)} s, robot → ${ev.robot_task || "–"} (${ev.reason}), done: ${ev.completed.join(", ") || "none"}`; draw(); }
      if (ev.type === "done") $("sim-status").textContent += ` — finished in ${ev.completion_time.toFixed(1)} s, top-1 ${ev.top1.toFixed(2)}`;
    });
  } catch (e) { $("sim-status").textContent = "error: " + e.message; }
});

function setMode(mode) {
  state.mode = mode;
  $("tab-mission").classList.toggle("active", mode === "mission");
  $("tab-coop").classList.toggle("active", mode === "coop");
  $("mission-panel").hidden = mode !== "mission";
  $("coop-panel").hidden = mode !== "coop";
  if (mode === "coop" && !state.simLayout) state.simLayout = state.layouts.find((l) => l.name === $("layout").value);
  draw();
}
$("tab-mission").addEventListener("click", () => setMode("mission"));
$("tab-coop").addEventListener("click", () => setMode("coop"));

async function start() {
  try {
    state.config = await api("GET", "/api/config");
  } catch (e) {
    say("system", "This page needs the access token `coplan serve` printed when it started (the URL it prints ends in #token=…; with --token-file the token is in that file). Paste it in the token box above. (" + e.message + ")", "hint");
    return;
  }
  $("voice-info").textContent = `language: ${state.config.backend} · speech out: ${state.config.tts} · speech in: ${state.config.stt}`;
  state.scene = await api("GET", "/api/scene");
  state.layouts = await api("GET", "/api/layouts");
  for (const l of state.layouts) { const o = document.createElement("option"); o.textContent = l.name; $("layout").appendChild(o); }
  say("system", "Type or speak an instruction, e.g. \"Get the medicine from the box and deliver it to the person\".");
  draw();
}
$("token").addEventListener("change", () => { if (!state.config) start(); });
start();
