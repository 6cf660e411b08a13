// The inspector's page: plain JavaScript, no framework, no build step.
// The server pushes the overview on /ws when anything changed; the page then
// fetches what it shows (/api/state, /api/static, /api/beliefs) and redraws.
"use strict";

const TOKEN = new URLSearchParams(location.search).get("token");
const GROUP_CAP = 50;        // belief rows shown per group before "show more"
const MORE = 200;            // rows "show more" adds
const GROUPS_CAP = 100;      // belief groups shown before "more groups"
const OPEN_BELOW = 300;      // with fewer beliefs than this, groups start expanded
const EVENTS_CAP = 100;      // queued events listed (the rest counted)

const S = {
  ov: null, agent: null, statics: {}, follow: true, cycle: null, state: null, stateKey: "",
  expanded: {}, shown: {}, groupsShown: GROUPS_CAP, filter: "", big: {}, breakpoints: {},
  source: null, inflight: false, again: false,
};

const $ = (id) => document.getElementById(id);

function esc(text) {
  return String(text ?? "").replace(/[&<>"']/g, (c) => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}[c]));
}

function url(path, params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params || {})) if (v !== null && v !== undefined) q.set(k, v);
  if (TOKEN) q.set("token", TOKEN);
  const s = q.toString();
  return s ? `${path}?${s}` : path;
}

async function get(path, params) {
  const r = await fetch(url(path, params));
  const body = await r.json();
  if (!r.ok) throw new Error(body.error || r.statusText);
  return body;
}

async function control(body) {
  const r = await fetch(url("/api/control"), {
    method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify(body),
  });
  return r.json();
}

function where(file, line) {
  if (!file) return "";
  const short = file.split("/").pop();
  return `<a href="#" class="loc" data-file="${esc(file)}" data-line="${line ?? ""}">${esc(short)}${line ? ":" + line : ""}</a>`;
}

// ---------------------------------------------------------------- overview

function onOverview(ov) {
  S.ov = ov;
  if (!S.agent || !ov.agents.some((a) => a.name === S.agent)) {
    S.agent = ov.agents.length ? ov.agents[0].name : null;
  }
  renderStatus();
  renderAgents();
  renderTimeline();
  if (S.agent && !S.statics[S.agent]) loadStatic(S.agent);
  refresh();
}

function current() {
  return S.ov ? S.ov.agents.find((a) => a.name === S.agent) : null;
}

function renderStatus() {
  const ov = S.ov;
  let text = ov.mode === "recording" ? "recording" : "live";
  text += ov.ended ? ` · ended: ${ov.ended}` : ov.paused ? " · paused" : ov.running ? " · running" : " · stopped";
  text += ` · ${ov.clock} clock`;
  if (ov.clock === "virtual") text += ov.speed ? ` ×${ov.speed}` : " (unpaced)";
  $("status").textContent = text;
  $("status").dataset.state = ov.ended ? "ended" : ov.paused ? "paused" : "running";
  const hit = $("breakpoint-hit");
  if (ov.paused_at && ov.paused) {
    hit.hidden = false;
    const at = ov.paused_at;
    const plan = ((S.statics[at.agent] || {}).plans || []).find((p) => p.id === at.plan);
    const where = plan ? `${plan.text}${plan.line ? " (" + plan.file.split("/").pop() + ":" + plan.line + ")" : ""}` : `plan #${at.plan}`;
    hit.textContent = `paused at a breakpoint: ${at.agent}, cycle ${at.cycle}, ${where}`;
  } else {
    hit.hidden = true;
  }
}

function renderAgents() {
  $("agents").innerHTML = S.ov.agents.map((a) => {
    const life = a.halted ? `halted${a.exit_status !== null && a.exit_status !== undefined ? " (" + a.exit_status + ")" : ""}` : "alive";
    return `<li data-testid="agent-${esc(a.name)}" data-agent="${esc(a.name)}" class="${a.name === S.agent ? "selected" : ""} ${a.halted ? "halted" : ""}">
      <b>${esc(a.name)}</b> <span class="stage" data-testid="agent-stage">${esc(a.stage ?? "—")}</span>
      <span class="muted">cycle <span data-testid="agent-cycle">${a.cycle}</span> · ${esc(life)}</span></li>`;
  }).join("");
}

function renderTimeline() {
  const a = current();
  const bar = $("timeline");
  if (!a) return;
  bar.min = a.first_cycle;
  bar.max = a.last_cycle;
  if (S.follow) {
    bar.value = a.last_cycle;
    $("cycle").textContent = a.cycle;
  }
  $("live").classList.toggle("on", S.follow);
}

// ---------------------------------------------------------------- fetching

async function loadStatic(agent) {
  try {
    S.statics[agent] = await get(`/api/static/${encodeURIComponent(agent)}`);
    S.breakpoints = await get("/api/breakpoints");
  } catch (e) {
    return;
  }
  if (agent === S.agent) { renderPlans(); renderGraph(); }
}

// One state request at a time; a push that comes meanwhile asks for one more.
async function refresh() {
  if (!S.agent) return;
  if (S.inflight) { S.again = true; return; }
  S.inflight = true;
  try {
    const params = S.follow ? {} : {cycle: S.cycle};
    const st = await get(`/api/state/${encodeURIComponent(S.agent)}`, params);
    const key = JSON.stringify(st);
    if (key !== S.stateKey || st.beliefs === null) {
      S.stateKey = key;
      S.state = st;
      if (st.beliefs === null) await loadBigGroups(st);
      renderState();
    }
  } catch (e) {
    $("status").textContent = `error: ${e.message}`;
  } finally {
    S.inflight = false;
    if (S.again) { S.again = false; refresh(); }
  }
}

// More beliefs than the state carries: the names and counts came with it, the
// rows of an expanded group are asked for one group at a time, up to what is shown.
async function loadBigGroups(st) {
  const wanted = Object.keys(st.belief_names || {}).filter((n) => isOpen(n, true) && matches(n));
  const fresh = {};
  for (const name of wanted.slice(0, 20)) {
    const r = await get(`/api/beliefs/${encodeURIComponent(S.agent)}`,
      {cycle: S.follow ? null : S.cycle, name, limit: S.shown[name] || GROUP_CAP});
    fresh[name] = r.items;
  }
  S.big = fresh;
}

// ---------------------------------------------------------------- state panels

function renderState() {
  const st = S.state;
  if (!st) return;
  $("cycle").textContent = st.cycle;
  renderBeliefs();
  renderEvents(st);
  renderDecision(st);
  renderIntentions(st);
  renderRuntime(st);
  renderMessages(st);
  renderDiagnostics(st);
  renderGraph();
}

function matches(name) {
  return !S.filter || name.toLowerCase().includes(S.filter.toLowerCase());
}

function isOpen(name, big) {
  if (name in S.expanded) return S.expanded[name];
  return !big && (S.state.beliefs || []).length < OPEN_BELOW;
}

function beliefRow(b) {
  const from = b.sender ? ` <span class="sender" data-testid="sender">from ${esc(b.sender)}</span>` : "";
  const kind = b.kind !== "belief" ? ` <span class="kind">${esc(b.kind)}</span>` : "";
  const changed = b.changed ? ` <span class="tag">${esc(b.changed)}</span>` : "";
  return `<li class="belief ${b.changed || ""}" data-testid="belief" data-name="${esc(b.name)}" data-text="${esc(b.text)}">${esc(b.text)}${kind}${from}${changed}</li>`;
}

function renderBeliefs() {
  const st = S.state;
  const big = st.beliefs === null;
  let groups;  // [name, count, items|null]
  if (big) {
    groups = Object.entries(st.belief_names || {}).sort((a, b) => a[0] < b[0] ? -1 : 1)
      .map(([n, c]) => [n, c, S.big[n] || null]);
  } else {
    const by = new Map();
    for (const b of st.beliefs) {
      if (!by.has(b.name)) by.set(b.name, []);
      by.get(b.name).push(b);
    }
    groups = [...by.entries()].map(([n, items]) => [n, items.length, items]);
  }
  const total = groups.reduce((s, g) => s + g[1], 0);
  $("belief-total").textContent = `(${total})`;
  const shownGroups = groups.filter((g) => matches(g[0]));
  const html = [];
  for (const [name, count, items] of shownGroups.slice(0, S.groupsShown)) {
    const open = isOpen(name, big);
    const changed = items && items.some((b) => b.changed) ? " changed" : "";
    html.push(`<div class="group${changed}" data-testid="group" data-name="${esc(name)}">
      <button class="group-head" data-testid="group-${esc(name)}" data-group="${esc(name)}">${open ? "▾" : "▸"} ${esc(name)} <span class="count" data-testid="count">${count}</span></button>`);
    if (open && items) {
      const cap = S.shown[name] || GROUP_CAP;
      html.push(`<ul>${items.slice(0, cap).map(beliefRow).join("")}</ul>`);
      if (count > cap) {
        html.push(`<button class="more" data-testid="more-${esc(name)}" data-more="${esc(name)}">show more (${count - cap} more)</button>`);
      }
    } else if (open) {
      html.push(`<div class="muted">loading…</div>`);
    }
    html.push(`</div>`);
  }
  if (shownGroups.length > S.groupsShown) {
    html.push(`<button class="more" data-testid="more-groups" id="more-groups">${shownGroups.length - S.groupsShown} more names</button>`);
  }
  if (!shownGroups.length) html.push(`<div class="muted">${total ? "no belief name matches the filter" : "no beliefs"}</div>`);
  $("beliefs").innerHTML = html.join("");
  const removed = st.removed || [];
  $("removed").innerHTML = removed.length
    ? `<h3>removed this cycle</h3><ul>${removed.map((t) => `<li class="belief removed" data-testid="removed-belief">${esc(t)}</li>`).join("")}</ul>`
    : "";
}

function renderEvents(st) {
  const evs = st.events || [];
  const shown = evs.slice(0, EVENTS_CAP).map((e) =>
    `<li data-testid="event">${esc(e.text)}${e.sender ? ` <span class="sender">from ${esc(e.sender)}</span>` : ""}</li>`);
  if (evs.length > EVENTS_CAP) shown.push(`<li class="empty muted">… ${evs.length - EVENTS_CAP} more</li>`);
  $("events").innerHTML = evs.length ? shown.join("") : `<li class="empty muted">empty</li>`;
}

function renderDecision(st) {
  const d = st.decision;
  if (!d) { $("decision").innerHTML = `<div class="muted">no event handled this cycle</div>`; return; }
  const rows = d.candidates.map((c) => {
    const cls = c.verdict.startsWith("guard raised") ? "raised" : c.verdict.replace(/ /g, "-");
    return `<tr class="${esc(cls)}" data-testid="candidate" data-plan="${c.plan}"><td class="verdict">${esc(c.verdict)}</td>
      <td><code>${esc(c.text)}</code></td><td>${where(c.file, c.line)}</td></tr>`;
  }).join("");
  $("decision").innerHTML = `<div>event <code data-testid="decision-event">${esc(d.event)}</code></div>
    <table class="cands">${rows || `<tr><td class="muted">no plan for it</td></tr>`}</table>`;
}

function renderIntentions(st) {
  const its = st.intentions || [];
  $("intentions").innerHTML = its.length ? its.map((it) => {
    const frames = it.frames.map((f) => {
      const binds = Object.entries(f.bindings || {}).map(([k, v]) => `${esc(k)}=${esc(v)}`).join(", ");
      return `<li data-testid="frame">${where(f.file, f.line)} <code>${esc(f.text)}</code>
        <div class="step">step ${f.step}: <code data-testid="step-text">${esc(f.step_text)}</code>${binds ? ` <span class="binds">${binds}</span>` : ""}</div></li>`;
    }).join("");
    const w = it.waiting;
    const wait = w ? `<div class="waiting" data-testid="waiting">waiting for ${esc(w.for)}${w.until !== null && w.until !== undefined ? ` until t=${fmt(w.until)}` : ""}</div>` : "";
    return `<div class="intention${w ? " is-waiting" : ""}" data-testid="intention"><b>#${it.id}</b>${wait}<ol>${frames}</ol></div>`;
  }).join("") : `<div class="muted">none</div>`;
}

function fmt(x) {
  return typeof x === "number" ? (Math.round(x * 1000) / 1000).toString() : esc(x);
}

function table(rows, head) {
  if (!rows.length) return "";
  return `<table><tr>${head.map((h) => `<th>${h}</th>`).join("")}</tr>${rows.join("")}</table>`;
}

function renderRuntime(st) {
  $("timers").innerHTML = table((st.timers || []).map((t) =>
    `<tr data-testid="timer"><td>${esc(t.name)}</td><td>t=${fmt(t.due)}</td><td>${t.every ? "every " + fmt(t.every) : "once"}</td></tr>`),
    ["timer", "due", ""]);
  $("sensors").innerHTML = table((st.sensors || []).map((s) =>
    `<tr data-testid="sensor" class="${s.failing ? "failing" : ""}"><td>${esc(s.name)}</td><td><code>${esc(s.last ?? "—")}</code></td>
      <td>${s.failing ? "failing" : "ok"}${s.failures ? ` (${s.failures} failures)` : ""}</td></tr>`),
    ["sensor", "last reading", ""]) || `<div class="muted">no sensors</div>`;
  $("actions").innerHTML = table((st.actions || []).map((a) =>
    `<tr data-testid="action"><td>${esc(a.name)}</td><td>since t=${fmt(a.since)}</td><td>${a.awaited ? "awaited" : ""}</td></tr>`), ["action in flight", "", ""]);
}

function renderMessages(st) {
  const ms = st.messages || [];
  $("messages").innerHTML = table(ms.slice(-200).reverse().map((m) =>
    `<tr data-testid="message" class="${m.accepted ? "" : "dropped"}"><td>${m.dir === "in" ? "⇐ in" : "⇒ out"}</td><td>${m.cycle}</td>
      <td>${esc(m.peer)}</td><td>${esc(m.performative)}</td><td><code>${esc(m.content)}</code></td>
      <td>${m.accepted ? "" : "dropped"}</td></tr>`), ["", "cycle", "peer", "", "content", ""]) || `<div class="muted">none</div>`;
}

function renderDiagnostics(st) {
  const ds = st.diagnostics || [];
  $("diagnostics").innerHTML = ds.length ? ds.slice(-200).reverse().map((d) =>
    `<li class="${esc(d.severity)}" data-testid="diagnostic">cycle ${d.cycle} · <b>${esc(d.severity)}</b>: ${esc(d.message)}
      ${d.file ? `<a href="#" class="loc" data-testid="diag" data-file="${esc(d.file)}" data-line="${d.line ?? ""}" data-plan="${d.plan ?? ""}">${esc(d.file.split("/").pop())}:${d.line ?? ""}</a>` : ""}</li>`).join("")
    : `<li class="empty muted">none</li>`;
}

// ---------------------------------------------------------------- static panels

function renderPlans() {
  const st = S.statics[S.agent];
  if (!st) return;
  const on = new Set(S.breakpoints[S.agent] || []);
  $("plans").innerHTML = st.plans.map((p) =>
    `<li data-testid="plan" data-plan="${p.id}"><label><input type="checkbox" data-testid="bp-${p.id}" data-bp="${p.id}" ${on.has(p.id) ? "checked" : ""}>
      <code>${esc(p.text)}</code></label> ${where(p.file, p.line)}${p.stage ? ` <span class="stage">${esc(p.stage)}</span>` : ""}</li>`).join("");
}

function openSource(file, line, planId) {
  const st = S.statics[S.agent];
  if (!st) return;
  const lines = st.files[file];
  $("source-name").textContent = file + (line ? ":" + line : "");
  let plan = null;
  if (planId !== null && planId !== undefined && planId !== "") plan = st.plans.find((p) => p.id === Number(planId));
  if (!plan && line) plan = st.plans.find((p) => p.file === file && p.line === Number(line));
  $("source-plan").innerHTML = plan ? `plan #${plan.id}: <code>${esc(plan.text)}</code>` : "";
  if (!lines) { $("source").innerHTML = `<div class="muted">no source text for ${esc(file)}</div>`; return; }
  $("source").innerHTML = `<ol class="src">${lines.map((t, i) =>
    `<li${i + 1 === Number(line) ? ` class="here" data-testid="source-here"` : ""}><code>${esc(t) || " "}</code></li>`).join("")}</ol>`;
  // scroll the source box alone (scrollIntoView would move the whole page too)
  const here = $("source").querySelector(".here"), box = $("source");
  if (here) box.scrollTop = here.offsetTop - box.clientHeight / 2;  // #source is the offsetParent
}

function renderGraph() {
  const st = S.statics[S.agent];
  if (!st) return;
  const {stages, edges} = st.graph;
  const now = S.state ? S.state.stage : (current() || {}).stage;
  const key = JSON.stringify([stages, edges, now]);
  if ($("graph").dataset.key === key) return;  // unchanged: keep the drawing (and its hover titles)
  $("graph").dataset.key = key;
  $("graph").innerHTML = stages.length ? stageDiagram(stages, edges, now, esc) : `<div class="muted">no stages</div>`;
}

// ---------------------------------------------------------------- wiring

function connect() {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const ws = new WebSocket(`${proto}//${location.host}${url("/ws")}`);
  let poll = null;
  ws.onmessage = (m) => {
    const data = JSON.parse(m.data);
    if (data.type === "overview") onOverview(data);
  };
  ws.onclose = () => {
    // the server went away or refused: say so, and poll until a new socket opens
    $("status").textContent = "disconnected: the inspector is not answering";
    $("status").dataset.state = "ended";
    poll = setInterval(async () => {
      try { onOverview(await get("/api/overview")); clearInterval(poll); connect(); } catch (e) { /* still down */ }
    }, 1000);
  };
}

function wire() {
  $("agents").addEventListener("click", (e) => {
    const li = e.target.closest("li[data-agent]");
    if (!li || li.dataset.agent === S.agent) return;
    S.agent = li.dataset.agent;
    S.stateKey = ""; S.big = {};
    renderAgents(); renderTimeline();
    if (!S.statics[S.agent]) loadStatic(S.agent); else { renderPlans(); renderGraph(); }
    refresh();
  });
  $("pause").onclick = () => control({do: "pause"});
  $("resume").onclick = () => { goLive(); control({do: "resume"}); };
  $("step").onclick = () => {
    goLive();
    control({do: "step", cycles: Math.max(1, parseInt($("step-count").value, 10) || 1)});
  };
  $("live").onclick = goLive;
  let pending = null;
  $("timeline").addEventListener("input", () => {
    S.follow = false;
    S.cycle = parseInt($("timeline").value, 10);
    $("cycle").textContent = S.cycle;
    $("live").classList.remove("on");
    clearTimeout(pending);
    pending = setTimeout(refresh, 60);  // a drag asks for the cycle it rests on, not every one it crossed
  });
  $("command-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const line = $("command").value.trim();
    if (!line || !S.agent) return;
    const r = await control({do: "command", agent: S.agent, line});
    const err = $("command-error");
    if (r.ok) {
      err.hidden = true; err.textContent = "";
      $("command-ok").textContent = `sent ${line}`;
      $("command").value = "";
    } else {
      $("command-ok").textContent = "";
      err.hidden = false; err.textContent = r.error;  // verbatim: file:line:col, the line, the caret
    }
  });
  $("belief-filter").addEventListener("input", () => {
    S.filter = $("belief-filter").value.trim();
    S.groupsShown = GROUPS_CAP;
    rerenderBeliefs();
  });
  $("beliefs").addEventListener("click", (e) => {
    const head = e.target.closest("[data-group]");
    const more = e.target.closest("[data-more]");
    if (head) {
      const name = head.dataset.group;
      S.expanded[name] = !isOpen(name, S.state.beliefs === null);
      rerenderBeliefs();
    } else if (more) {
      const name = more.dataset.more;
      S.shown[name] = (S.shown[name] || GROUP_CAP) + MORE;
      rerenderBeliefs();
    } else if (e.target.id === "more-groups") {
      S.groupsShown += GROUPS_CAP;
      rerenderBeliefs();
    }
  });
  $("plans").addEventListener("change", async (e) => {
    const box = e.target.closest("[data-bp]");
    if (!box) return;
    const r = await control({do: "breakpoint", agent: S.agent, plan: Number(box.dataset.bp), on: box.checked});
    if (!r.ok) box.checked = !box.checked;
    S.breakpoints = await get("/api/breakpoints");
  });
  document.body.addEventListener("click", (e) => {
    const a = e.target.closest("a.loc");
    if (!a) return;
    e.preventDefault();
    openSource(a.dataset.file, a.dataset.line, a.dataset.plan);
  });
}

// A big agent's rows come from the server: ask again; a small one's are here already.
function rerenderBeliefs() {
  if (!S.state) return;
  if (S.state.beliefs === null) loadBigGroups(S.state).then(renderBeliefs);
  else renderBeliefs();
}

function goLive() {
  S.follow = true;
  S.cycle = null;
  $("live").classList.add("on");
  if (S.ov) renderTimeline();
  refresh();
}

wire();
get("/api/overview").then(onOverview).catch(() => {});
connect();
