// Small SVG/canvas plotting for chute serve: line plots (linear or log axes) and heat maps.
// Plain DOM, no library, so the page works offline and needs no vendored code.

const SVGNS = "http://www.w3.org/2000/svg";

function el(name, attrs = {}, text) {
  const e = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) { hi = lo + 1; }
  const raw = (hi - lo) / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => raw <= s);
  const ticks = [];
  for (let t = Math.ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    ticks.push(Math.abs(t) < step * 1e-9 ? 0 : t);
  }
  return ticks;
}

function logTicks(lo, hi) {
  const few = Math.log10(hi / lo) < 2.5;
  const ticks = [];
  for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++) {
    for (const m of few ? [1, 2, 5] : [1]) {
      const t = m * Math.pow(10, e);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push(t);
    }
  }
  return ticks;
}

function logLabel(t) {
  const e = Math.round(Math.log10(t));
  return Math.abs(t / Math.pow(10, e) - 1) < 1e-9 && (e > 3 || e < -2) ? `1e${e}` : fmt(t, 3);
}

export function fmt(v, digits = 4) {
  if (v === null || v === undefined || !Number.isFinite(v)) return "–";
  if (v !== 0 && (Math.abs(v) >= 1e5 || Math.abs(v) < 1e-3)) return v.toExponential(digits - 1);
  return Number(v.toPrecision(digits)).toString();
}

function extent(values, log) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (v === null || !Number.isFinite(v) || (log && v <= 0)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  if (!Number.isFinite(lo)) return [0, 1];
  if (lo === hi) return log ? [lo / 2, hi * 2] : [lo - 1, hi + 1];
  return [lo, hi];
}

// Draw a line plot into <svg> `svg`.
// opts: {series: [{x, y, color, dash, label, width, dots}], points: [{x, y, color, label,
//        ylo, yhi}], bands: [{x0, x1, color, opacity}], vlines: [{x, color, dash}],
//        xlabel, ylabel, logx, logy, title, ymin0, yrange}
// A series with `dots: true` is drawn as dots (measured samples); a point's ylo/yhi an error bar.
export function linePlot(svg, opts) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const W = svg.clientWidth || 420;
  const H = svg.clientHeight || 260;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const m = { l: 58, r: 12, t: opts.title ? 24 : 10, b: 40 };
  const xs = [];
  const ys = [];
  for (const s of opts.series) { xs.push(...s.x); ys.push(...s.y); }
  for (const p of opts.points || []) { xs.push(p.x); ys.push(p.y); }
  let [x0, x1] = opts.xrange || extent(xs, opts.logx);
  for (const p of opts.points || []) {
    if (Number.isFinite(p.ylo)) ys.push(p.ylo);
    if (Number.isFinite(p.yhi)) ys.push(p.yhi);
  }
  let [y0, y1] = opts.yrange || extent(ys, opts.logy);
  if (opts.ymin0 && !opts.logy) y0 = Math.min(0, y0);
  if (!opts.logy && !opts.yrange) {
    // labelled points need headroom: a label never sits on the frame
    const labelled = (opts.points || []).some((p) => p.label);
    const pad = (labelled ? 0.14 : 0.05) * (y1 - y0);
    y1 += pad;
    if (!opts.ymin0) y0 -= pad;
  }
  const tx = opts.logx ? Math.log10 : (v) => v;
  const ty = opts.logy ? Math.log10 : (v) => v;
  const X = (v) => m.l + ((tx(v) - tx(x0)) / (tx(x1) - tx(x0))) * (W - m.l - m.r);
  const Y = (v) => H - m.b - ((ty(v) - ty(y0)) / (ty(y1) - ty(y0))) * (H - m.t - m.b);
  const g = el("g", { "font-size": "11", "font-family": "sans-serif" });
  svg.appendChild(g);
  g.appendChild(el("rect", { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b,
    fill: "#fff", stroke: "#999" }));
  const xt = opts.logx ? logTicks(x0, x1) : niceTicks(x0, x1, 6);
  const yt = opts.logy ? logTicks(y0, y1) : niceTicks(y0, y1, 5);
  for (const t of xt) {
    g.appendChild(el("line", { x1: X(t), x2: X(t), y1: m.t, y2: H - m.b, stroke: "#eee" }));
    g.appendChild(el("text", { x: X(t), y: H - m.b + 14, "text-anchor": "middle" },
      opts.logx ? logLabel(t) : fmt(t, 3)));
  }
  for (const t of yt) {
    g.appendChild(el("line", { x1: m.l, x2: W - m.r, y1: Y(t), y2: Y(t), stroke: "#eee" }));
    g.appendChild(el("text", { x: m.l - 4, y: Y(t) + 4, "text-anchor": "end" },
      opts.logy ? logLabel(t) : fmt(t, 3)));
  }
  g.appendChild(el("text", { x: (m.l + W - m.r) / 2, y: H - 6, "text-anchor": "middle" },
    opts.xlabel || ""));
  g.appendChild(el("text", { x: 12, y: (m.t + H - m.b) / 2, "text-anchor": "middle",
    transform: `rotate(-90 12 ${(m.t + H - m.b) / 2})` }, opts.ylabel || ""));
  if (opts.title) {
    g.appendChild(el("text", { x: m.l, y: 15, "font-weight": "bold" }, opts.title));
  }
  const clip = `clip${Math.random().toString(36).slice(2)}`;
  const cp = el("clipPath", { id: clip });
  cp.appendChild(el("rect", { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b }));
  g.appendChild(cp);
  const plotArea = el("g", { "clip-path": `url(#${clip})` });
  g.appendChild(plotArea);
  for (const b of opts.bands || []) {
    const a = X(Math.max(b.x0, x0));
    const z = X(Math.min(b.x1, x1));
    if (z > a) {
      plotArea.appendChild(el("rect", { x: a, y: m.t, width: z - a, height: H - m.t - m.b,
        fill: b.color, "fill-opacity": b.opacity ?? 0.12, class: "band" }));
    }
  }
  for (const v of opts.vlines || []) {
    plotArea.appendChild(el("line", { x1: X(v.x), x2: X(v.x), y1: m.t, y2: H - m.b,
      stroke: v.color || "#666", "stroke-dasharray": v.dash || "", "stroke-width": v.width || 1,
      class: "vline" }));
  }
  let legendY = m.t + 14;
  const nLegend = opts.series.filter((s) => s.label).length + (opts.legendExtra || []).length;
  // legend width from its longest label (6.2 px a character at 11 px), at least the old 152 px
  const labels = [...opts.series.filter((s) => s.label), ...(opts.legendExtra || [])]
    .map((s) => s.label.length);
  const LW = Math.max(152, 32 + 6.2 * Math.max(0, ...labels));
  if (nLegend) {  // a white box under the legend: curves never run through its text
    g.appendChild(el("rect", { x: W - m.r - LW - 2, y: m.t + 2, width: LW, height: 14 * nLegend + 2,
      fill: "#fff", "fill-opacity": 0.85, class: "legend-box" }));
  }
  const legendEntry = (s) => {
    if (s.dots) {
      g.appendChild(el("circle", { cx: W - m.r - LW + 13, cy: legendY - 4, r: 2.5,
        fill: s.color || "#1f77b4" }));
    } else if (s.fill) {
      g.appendChild(el("rect", { x: W - m.r - LW + 2, y: legendY - 9, width: 22, height: 9,
        fill: s.fill, "fill-opacity": s.opacity ?? 0.3 }));
    } else {
      g.appendChild(el("line", { x1: W - m.r - LW + 2, x2: W - m.r - LW + 24, y1: legendY - 4,
        y2: legendY - 4, stroke: s.color || "#1f77b4", "stroke-width": 2,
        "stroke-dasharray": s.dash || "" }));
    }
    g.appendChild(el("text", { x: W - m.r - LW + 28, y: legendY, class: "legend-text" }, s.label));
    legendY += 14;
  };
  for (const s of opts.series) {
    if (s.dots) {
      for (let i = 0; i < s.x.length; i++) {
        const ok = s.y[i] !== null && Number.isFinite(s.y[i]) && (!opts.logy || s.y[i] > 0);
        if (ok) {
          plotArea.appendChild(el("circle", { cx: X(s.x[i]).toFixed(1), cy: Y(s.y[i]).toFixed(1),
            r: s.r || 2, fill: s.color || "#1f77b4" }));
        }
      }
      if (s.label) legendEntry(s);
      continue;
    }
    let d = "";
    let pen = false;
    for (let i = 0; i < s.x.length; i++) {
      const ok = s.y[i] !== null && Number.isFinite(s.y[i]) && (!opts.logy || s.y[i] > 0);
      if (!ok) { pen = false; continue; }
      d += `${pen ? "L" : "M"}${X(s.x[i]).toFixed(1)},${Y(s.y[i]).toFixed(1)}`;
      pen = true;
    }
    plotArea.appendChild(el("path", { d, fill: "none", stroke: s.color || "#1f77b4",
      "stroke-width": s.width || 2, "stroke-dasharray": s.dash || "" }));
    if (s.label) legendEntry(s);
  }
  for (const s of opts.legendExtra || []) legendEntry(s);
  const legendBox = { x0: W - m.r - LW - 2, y0: m.t, y1: legendY - 8 };
  const placed = [];
  for (const p of opts.points || []) {
    if (Number.isFinite(p.ylo) && Number.isFinite(p.yhi)) {
      const lo = opts.logy ? Math.max(p.ylo, y0) : p.ylo;
      for (const [a, b] of [[lo, p.yhi]]) {
        plotArea.appendChild(el("line", { x1: X(p.x), x2: X(p.x), y1: Y(a), y2: Y(b),
          stroke: p.color || "#d62728", "stroke-width": 1.5, class: "errorbar" }));
      }
      for (const v of [lo, p.yhi]) {
        plotArea.appendChild(el("line", { x1: X(p.x) - 4, x2: X(p.x) + 4, y1: Y(v), y2: Y(v),
          stroke: p.color || "#d62728", "stroke-width": 1.5 }));
      }
    }
    plotArea.appendChild(el("circle", { cx: X(p.x), cy: Y(p.y), r: 5, fill: p.color || "#d62728",
      stroke: "#000" }));
    if (p.label) {
      const at = labelPlace(X(p.x), Y(p.y), p.label, m, W, H, legendBox, placed);
      const t = el("text", { x: at.x, y: at.y, fill: p.color || "#d62728", "font-weight": "bold",
        "text-anchor": at.anchor, class: "point-label" }, p.label);
      g.appendChild(t);
    }
  }
  return { X, Y, g, m, W, H };
}

// Where a point's label goes: right of and above the point, else left, else below; inside the
// frame, off the legend and off the labels already placed (boxes estimated at 7 px a character).
function labelPlace(px, py, text, m, W, H, legend, placed) {
  const w = 7 * text.length;
  const h = 12;
  const tries = [[8, -8, "start"], [-8, -8, "end"], [8, 18, "start"], [-8, 18, "end"]];
  const box = ([dx, dy, a]) => {
    const x0 = a === "start" ? px + dx : px + dx - w;
    return { x0, x1: x0 + w, y0: py + dy - h, y1: py + dy };
  };
  const overlaps = (b, o) => b.x0 < o.x1 && o.x0 < b.x1 && b.y0 < o.y1 && o.y0 < b.y1;
  const inside = (b) => b.x0 >= m.l + 2 && b.x1 <= W - m.r - 2 && b.y0 >= m.t + 2
    && b.y1 <= H - m.b - 2;
  const leg = { x0: legend.x0, x1: W - m.r, y0: legend.y0, y1: legend.y1 };
  for (const t of tries) {
    const b = box(t);
    if (inside(b) && !(legend.y1 > legend.y0 && overlaps(b, leg))
      && !placed.some((o) => overlaps(b, o))) {
      placed.push(b);
      return { x: px + t[0], y: py + t[1], anchor: t[2] };
    }
  }
  const b = box(tries[1]);
  placed.push(b);
  return { x: Math.max(m.l + 2 + w, px - 8), y: Math.max(m.t + h + 2, py - 8), anchor: "end" };
}

// viridis, 9 stops
const VIRIDIS = ["#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962",
  "#addc30", "#fde725"].map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));

export function colour(u) {
  if (!Number.isFinite(u)) return [200, 200, 200];
  u = Math.min(1, Math.max(0, u)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(u));
  const f = u - i;
  return VIRIDIS[i].map((c, k) => Math.round(c + f * (VIRIDIS[i + 1][k] - c)));
}

// Heat map on <canvas>: z[j][i] at (x[i], y[j]); marker {x, y, label}; failed cells grey.
export function heatMap(canvas, { x, y, z, xlabel, ylabel, zlabel, marker, sx = (v) => v,
  sy = (v) => v }) {
  const W = canvas.clientWidth || 520;
  const H = canvas.clientHeight || 420;
  const dpr = window.devicePixelRatio || 1;
  canvas.width = W * dpr;
  canvas.height = H * dpr;
  const c = canvas.getContext("2d");
  c.setTransform(dpr, 0, 0, dpr, 0, 0);
  c.clearRect(0, 0, W, H);
  const m = { l: 62, r: 90, t: 12, b: 44 };
  const pw = W - m.l - m.r;
  const ph = H - m.t - m.b;
  const flat = z.flat().filter((v) => v !== null && Number.isFinite(v));
  let [z0, z1] = flat.length ? [Math.min(...flat), Math.max(...flat)] : [0, 1];
  if (z1 === z0) z1 = z0 + 1;
  const nx = x.length;
  const ny = y.length;
  const img = c.createImageData(nx, ny);
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const v = z[j][i];
      const rgb = v === null ? [200, 200, 200] : colour((v - z0) / (z1 - z0));
      const o = ((ny - 1 - j) * nx + i) * 4;
      img.data[o] = rgb[0]; img.data[o + 1] = rgb[1]; img.data[o + 2] = rgb[2]; img.data[o + 3] = 255;
    }
  }
  const off = document.createElement("canvas");
  off.width = nx; off.height = ny;
  off.getContext("2d").putImageData(img, 0, 0);
  c.imageSmoothingEnabled = false;
  c.drawImage(off, m.l, m.t, pw, ph);
  c.strokeStyle = "#666";
  c.strokeRect(m.l, m.t, pw, ph);
  const X = (v) => m.l + ((v - x[0]) / (x[nx - 1] - x[0])) * pw;
  const Y = (v) => m.t + ph - ((v - y[0]) / (y[ny - 1] - y[0])) * ph;
  c.fillStyle = "#000";
  c.font = "11px sans-serif";
  c.textAlign = "center";
  const xd = [sx(x[0]), sx(x[nx - 1])];
  for (const t of niceTicks(Math.min(...xd), Math.max(...xd), 6)) {
    const px = m.l + ((t - xd[0]) / (xd[1] - xd[0])) * pw;
    if (px < m.l - 1 || px > m.l + pw + 1) continue;
    c.fillRect(px, m.t + ph, 1, 4);
    c.fillText(fmt(t, 3), px, m.t + ph + 15);
  }
  c.fillText(xlabel, m.l + pw / 2, H - 8);
  c.textAlign = "right";
  const yd = [sy(y[0]), sy(y[ny - 1])];
  for (const t of niceTicks(Math.min(...yd), Math.max(...yd), 6)) {
    const py = m.t + ph - ((t - yd[0]) / (yd[1] - yd[0])) * ph;
    if (py < m.t - 1 || py > m.t + ph + 1) continue;
    c.fillRect(m.l - 4, py, 4, 1);
    c.fillText(fmt(t, 3), m.l - 6, py + 4);
  }
  c.save();
  c.translate(14, m.t + ph / 2);
  c.rotate(-Math.PI / 2);
  c.textAlign = "center";
  c.fillText(ylabel, 0, 0);
  c.restore();
  // colour bar
  const bx = W - m.r + 16;
  for (let k = 0; k < ph; k++) {
    const rgb = colour(1 - k / ph);
    c.fillStyle = `rgb(${rgb})`;
    c.fillRect(bx, m.t + k, 14, 1);
  }
  c.strokeRect(bx, m.t, 14, ph);
  c.fillStyle = "#000";
  c.textAlign = "left";
  for (const t of niceTicks(z0, z1, 5)) {
    const py = m.t + ph - ((t - z0) / (z1 - z0)) * ph;
    if (py < m.t - 1 || py > m.t + ph + 1) continue;
    c.fillText(fmt(t, 3), bx + 18, py + 4);
  }
  c.save();
  c.translate(W - 6, m.t + ph / 2);
  c.rotate(-Math.PI / 2);
  c.textAlign = "center";
  c.fillText(zlabel, 0, 0);
  c.restore();
  if (marker && Number.isFinite(marker.x) && Number.isFinite(marker.y)) {
    const px = X(marker.x);
    const py = Y(marker.y);
    if (px >= m.l && px <= m.l + pw && py >= m.t && py <= m.t + ph) {
      c.beginPath();
      c.arc(px, py, 6, 0, 2 * Math.PI);
      c.lineWidth = 2;
      c.strokeStyle = "#fff";
      c.stroke();
      c.beginPath();
      c.arc(px, py, 8, 0, 2 * Math.PI);
      c.strokeStyle = "#d62728";
      c.stroke();
      c.fillStyle = "#fff";
      c.font = "bold 12px sans-serif";
      c.textAlign = px > m.l + pw / 2 ? "right" : "left";
      c.fillText(marker.label || "", px + (px > m.l + pw / 2 ? -12 : 12), py - 10);
    }
  }
  return { X, Y, inside: (px, py) => px >= m.l && px <= m.l + pw && py >= m.t && py <= m.t + ph,
    cell: (px, py) => [Math.round(((px - m.l) / pw) * (nx - 1)),
      Math.round(((m.t + ph - py) / ph) * (ny - 1))] };
}

// Histogram into <svg>: bins `edges` (n + 1) and `heights` (n), with vertical marks
// [{x, label, color, dash}] whose labels sit in rows above the frame, a row lower whenever a
// label would touch one already placed (so no two labels overlap, and none leaves the svg).
// opts: {edges, heights, marks, xlabel, ylabel, title, fill}
export function histPlot(svg, opts) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const W = svg.clientWidth || 420;
  const H = svg.clientHeight || 260;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const marks = (opts.marks || []).filter((k) => Number.isFinite(k.x));
  // label rows: greedy, left to right, in the row band above the frame
  const rowH = 13;
  const { edges, heights } = opts;
  const xs = [...edges, ...marks.map((k) => k.x)];
  const [x0, x1] = extent(xs, false);
  const padX = 0.02 * (x1 - x0);
  const lo = x0 - padX;
  const hi = x1 + padX;
  const mL = 58;
  const mR = 12;
  const X = (v) => mL + ((v - lo) / (hi - lo)) * (W - mL - mR);
  const rows = [];
  const placedMarks = [...marks].sort((a, b) => a.x - b.x).map((k) => {
    const w = 6.2 * k.label.length + 4;
    let x = X(k.x) - w / 2;
    x = Math.min(Math.max(x, 2), W - 2 - w);
    let r = 0;
    while (rows[r] !== undefined && rows[r] > x - 4) r++;
    rows[r] = x + w;
    return { ...k, lx: x, w, row: r };
  });
  const nRows = Math.max(1, rows.length);
  const m = { l: mL, r: mR, t: (opts.title ? 22 : 6) + nRows * rowH + 4, b: 40 };
  const y1 = Math.max(...heights, 1e-12) * 1.05;
  const Y = (v) => H - m.b - (v / y1) * (H - m.t - m.b);
  const g = el("g", { "font-size": "11", "font-family": "sans-serif" });
  svg.appendChild(g);
  g.appendChild(el("rect", { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b,
    fill: "#fff", stroke: "#999", class: "frame" }));
  for (const t of niceTicks(lo, hi, 6)) {
    if (X(t) < m.l - 0.5 || X(t) > W - m.r + 0.5) continue;
    g.appendChild(el("line", { x1: X(t), x2: X(t), y1: m.t, y2: H - m.b, stroke: "#eee" }));
    g.appendChild(el("text", { x: X(t), y: H - m.b + 14, "text-anchor": "middle" }, fmt(t, 3)));
  }
  for (const t of niceTicks(0, y1, 5)) {
    g.appendChild(el("line", { x1: m.l, x2: W - m.r, y1: Y(t), y2: Y(t), stroke: "#eee" }));
    g.appendChild(el("text", { x: m.l - 4, y: Y(t) + 4, "text-anchor": "end" }, fmt(t, 3)));
  }
  for (let i = 0; i < heights.length; i++) {
    const a = X(edges[i]);
    const b = X(edges[i + 1]);
    if (!(heights[i] > 0)) continue;
    g.appendChild(el("rect", { x: a, y: Y(heights[i]), width: Math.max(0.5, b - a),
      height: Y(0) - Y(heights[i]), fill: opts.fill || "#1f77b4", "fill-opacity": 0.65 }));
  }
  for (const k of placedMarks) {
    const ly = (opts.title ? 22 : 6) + (k.row + 1) * rowH;
    g.appendChild(el("line", { x1: X(k.x), x2: X(k.x), y1: ly + 2, y2: H - m.b,
      stroke: k.color || "#444", "stroke-dasharray": k.dash || "", "stroke-width": 1.2,
      class: "mark" }));
    g.appendChild(el("text", { x: k.lx + k.w / 2, y: ly, "text-anchor": "middle",
      fill: k.color || "#444", class: "mark-label" }, k.label));
  }
  g.appendChild(el("text", { x: (m.l + W - m.r) / 2, y: H - 6, "text-anchor": "middle" },
    opts.xlabel || ""));
  g.appendChild(el("text", { x: 12, y: (m.t + H - m.b) / 2, "text-anchor": "middle",
    transform: `rotate(-90 12 ${(m.t + H - m.b) / 2})` }, opts.ylabel || ""));
  if (opts.title) g.appendChild(el("text", { x: m.l, y: 15, "font-weight": "bold" }, opts.title));
  return { X, Y };
}

// Grouped bars into <svg>: one group a name, one bar a series, with error bars.
// opts: {names, series: [{label, color, values, errors}], ylabel, title, ymax}
export function barPlot(svg, opts) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const W = svg.clientWidth || 420;
  const H = svg.clientHeight || 260;
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const nLeg = opts.series.length;
  const m = { l: 58, r: 12, t: (opts.title ? 24 : 8) + 14 * nLeg + 4, b: 40 };
  const { names, series } = opts;
  let top = 0;
  let bottom = 0;
  for (const s of series) {
    s.values.forEach((v, i) => {
      const e = (s.errors && s.errors[i]) || 0;
      if (Number.isFinite(v)) { top = Math.max(top, v + e); bottom = Math.min(bottom, v - e); }
    });
  }
  top = Math.max(opts.ymax ?? 0, top) * 1.05 || 1;
  const Y = (v) => H - m.b - ((v - bottom) / (top - bottom)) * (H - m.t - m.b);
  const g = el("g", { "font-size": "11", "font-family": "sans-serif" });
  svg.appendChild(g);
  g.appendChild(el("rect", { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b,
    fill: "#fff", stroke: "#999", class: "frame" }));
  for (const t of niceTicks(bottom, top, 5)) {
    g.appendChild(el("line", { x1: m.l, x2: W - m.r, y1: Y(t), y2: Y(t), stroke: "#eee" }));
    g.appendChild(el("text", { x: m.l - 4, y: Y(t) + 4, "text-anchor": "end" }, fmt(t, 3)));
  }
  const gw = (W - m.l - m.r) / Math.max(1, names.length);
  const bw = Math.min(60, (0.8 * gw) / series.length);
  names.forEach((name, i) => {
    const cx = m.l + (i + 0.5) * gw;
    g.appendChild(el("text", { x: cx, y: H - m.b + 14, "text-anchor": "middle",
      class: "bar-name" }, name));
    series.forEach((s, j) => {
      const v = s.values[i];
      if (!Number.isFinite(v)) return;
      const x = cx + (j - series.length / 2) * bw;
      const a = Y(Math.max(0, v));
      const b = Y(Math.min(0, v));
      g.appendChild(el("rect", { x, y: a, width: bw - 2, height: Math.max(0.5, b - a),
        fill: s.color, class: "bar" }));
      const e = s.errors && s.errors[i];
      if (Number.isFinite(e) && e > 0) {
        const xc = x + bw / 2 - 1;
        g.appendChild(el("line", { x1: xc, x2: xc, y1: Y(v - e), y2: Y(v + e), stroke: "#000" }));
        for (const w of [v - e, v + e]) {
          g.appendChild(el("line", { x1: xc - 4, x2: xc + 4, y1: Y(w), y2: Y(w), stroke: "#000" }));
        }
      }
    });
  });
  if (bottom < 0) {
    g.appendChild(el("line", { x1: m.l, x2: W - m.r, y1: Y(0), y2: Y(0), stroke: "#666" }));
  }
  // legend above the frame, never over a bar
  series.forEach((s, j) => {
    const y = (opts.title ? 24 : 8) + 14 * (j + 1) - 2;
    g.appendChild(el("rect", { x: m.l + 4, y: y - 9, width: 14, height: 9, fill: s.color }));
    g.appendChild(el("text", { x: m.l + 22, y, class: "legend-text" }, s.label));
  });
  g.appendChild(el("text", { x: 12, y: (m.t + H - m.b) / 2, "text-anchor": "middle",
    transform: `rotate(-90 12 ${(m.t + H - m.b) / 2})` }, opts.ylabel || ""));
  if (opts.title) g.appendChild(el("text", { x: m.l, y: 15, "font-weight": "bold" }, opts.title));
}
