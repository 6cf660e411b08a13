// The stage diagram of the inspector's page, drawn as SVG from static()["graph"]:
// stages laid out on a circle, edges bent to their right (so that the two
// directions between two stages stay apart), the current stage lit.
"use strict";

function stageDiagram(stages, edges, now, esc) {
  const W = 420, H = stages.length <= 2 ? 140 : 300, R = stages.length <= 2 ? 0 : 105;
  const pos = {};
  stages.forEach((s, i) => {
    if (stages.length <= 2) pos[s] = [W / 4 + (i * W) / 2, H / 2];
    else {
      const a = -Math.PI / 2 + (2 * Math.PI * i) / stages.length;
      pos[s] = [W / 2 + 1.55 * R * Math.cos(a), H / 2 + R * Math.sin(a)];
    }
  });
  const pairs = new Map();
  for (const [a, b, label] of edges) {
    const k = a + "\u0000" + b;
    if (!pairs.has(k)) pairs.set(k, [a, b, []]);
    pairs.get(k)[2].push(label);
  }
  const out = [];
  for (const [a, b, labels] of pairs.values()) {
    const label = labels.length > 1 ? `${labels[0]} +${labels.length - 1}` : labels[0];
    const [x1, y1] = pos[a] || [0, 0], [x2, y2] = pos[b] || [0, 0];
    let d, lx, ly;
    if (a === b) {
      d = `M${x1 - 12},${y1 - 14} C${x1 - 40},${y1 - 60} ${x1 + 40},${y1 - 60} ${x1 + 12},${y1 - 14}`;
      lx = x1; ly = y1 - 52;
    } else {
      const mx = (x1 + x2) / 2, my = (y1 + y2) / 2, dx = x2 - x1, dy = y2 - y1;
      const len = Math.hypot(dx, dy) || 1, bend = 22;
      const cx = mx - (dy / len) * bend, cy = my + (dx / len) * bend;
      // stop short of the boxes so the arrowheads show
      const t0 = 0.17, t1 = 0.83;
      const p = (t) => [(1 - t) ** 2 * x1 + 2 * (1 - t) * t * cx + t * t * x2, (1 - t) ** 2 * y1 + 2 * (1 - t) * t * cy + t * t * y2];
      const [sx, sy] = p(t0), [ex, ey] = p(t1);
      d = `M${sx},${sy} Q${cx},${cy} ${ex},${ey}`;
      [lx, ly] = p(0.5);
    }
    out.push(`<path d="${d}" class="edge" marker-end="url(#arrow)"><title>${esc(labels.join("\n"))}</title></path>
      <text x="${lx}" y="${ly}" class="elabel">${esc(label)}</text>`);
  }
  for (const s of stages) {
    const [x, y] = pos[s];
    const w = Math.max(60, s.length * 7.5 + 16);
    out.push(`<g class="node${s === now ? " current" : ""}" data-testid="stage-node" data-stage="${esc(s)}">
      <rect x="${x - w / 2}" y="${y - 14}" width="${w}" height="28" rx="${s.startsWith("(") ? 14 : 5}"></rect>
      <text x="${x}" y="${y + 4}">${esc(s)}</text></g>`);
  }
  return `<svg viewBox="0 0 ${W} ${H}" width="100%" role="img" aria-label="stage diagram">
    <defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse">
    <path d="M0,0 L10,5 L0,10 z" class="arrowhead"></path></marker></defs>${out.join("")}</svg>`;
}
