// Dispersion tab: a Monte Carlo of the scenario whose inputs hold distributions
// (`chute dispersion`): percentiles, P(a_max > limit), Sobol' indices, and the figure drawn in
// the page (plot.js SVG) from the JSON and the a_max histogram /api/dispersion/view returns.

import { ctx, formRequest, optionRows, scenarioParams, setExtra, toDisplay, unit } from "../app.js";

// a distribution string: NAME(...) (what chute.studies.dispersion parses)
const DISTRIBUTION = /^\s*(normal|uniform|lognormal|triangular|empirical|flysight)\s*\(/i;
import { barPlot, fmt, histPlot, linePlot } from "../plot.js";

export const id = "dispersion";
export const title = "Dispersion";

const FIELDS = [
  ["weight", "exit weight W", "normal(205 lbf, 15 lbf)"],
  ["v_ff", "free-fall speed v_ff", "uniform(150 ft/s, 190 ft/s)"],
  ["t_ep", "early press. time t_ep", "triangular(0.8 s, 1.18 s, 1.5 s)"],
  ["k", "spreading constant K", "lognormal(0.0786, 0.3)"],
  ["altitude", "altitude", "uniform(0 ft, 8000 ft)"],
  ["area", "canopy area S", "normal(170 ft^2, 5 ft^2)"],
  ["n", "samples n", "10000 (at most 200000 here)"],
  ["seed", "seed", "0"],
  ["limit", "limit on a_max", "5 g"],
];

export function mount(panel) {
  panel.innerHTML = `
    <form id="dp-form" class="fsform">
      <p class="small">Distributions replace the scenario's values (empty: the form's value):
        normal(mean, sd), uniform(lo, hi), lognormal(median, log_sd), triangular(lo, mode, hi);
        truncate with lo=Q, hi=Q.</p>
      ${optionRows("dp", FIELDS)}
      <button type="submit" id="dp-run">Run</button> <span id="dp-busy" class="small"></span>
    </form>
    <div id="dp-result" class="fsresult"></div>
    <div class="plots" id="dp-figure" style="display: none">
      <svg id="dp-hist" class="plot dp"></svg><svg id="dp-exceed" class="plot dp"></svg>
      <svg id="dp-sobol" class="plot dp"></svg></div>`;
  for (const [n] of FIELDS) {
    const e = document.getElementById(`dp-${n}`);
    e.value = ctx.extra[`dp_${n}`] || "";
    e.addEventListener("input", () => setExtra(`dp_${n}`, e.value));
  }
  document.getElementById("dp-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    run();
  });
}

async function run() {
  const p = scenarioParams();
  for (const [n] of FIELDS) {
    const v = document.getElementById(`dp-${n}`).value.trim();
    if (v) p.set(n, v);
  }
  if (p.has("altitude") && p.has("density")) p.delete("density");
  const dispersed = [...p.entries()].filter(([, v]) => DISTRIBUTION.test(v)).map(([k]) => k);
  const res0 = document.getElementById("dp-result");
  document.getElementById("dp-figure").style.display = "none";
  if (!dispersed.length) {
    res0.innerHTML = `<p id="dp-none" class="notice">No input is dispersed: every value is fixed, `
      + "so every sample would be the same opening. Give a distribution in one of the fields "
      + "above, e.g. normal(205 lbf, 15 lbf) for the weight.</p>";
    delete res0.dataset.p50;
    return;
  }
  const n = p.get("n") || "10000";
  res0.innerHTML = `<p class="small" id="dp-progress">sampling ${n} openings of `
    + `${dispersed.join(", ")}… <progress></progress></p>`;
  const body = await formRequest("dp", `/api/dispersion/view?${p}`, undefined,
    `sampling ${n} samples…`);
  if (!body) return;
  const r = body.result;
  const res = document.getElementById("dp-result");
  // rows in the chosen unit system: altitude_loss_m -> "altitude loss [ft]"
  const row = (k) => (k === "altitude_loss_m" ? ["altitude loss", "length"]
    : [k.replace(/_(g|s)$/, " [$1]"), null]);
  const pct = Object.entries(r.percentiles).map(([k, v]) => {
    const [label, dim] = row(k);
    const head = dim ? `${label} [${unit(dim)}]` : label;
    return `<tr><th>${head}</th>`
      + Object.values(v).map((x) => `<td>${fmt(dim ? toDisplay(x, dim) : x, 4)}</td>`).join("")
      + "</tr>";
  }).join("");
  const keys = Object.keys(Object.values(r.percentiles)[0] || {});
  res.innerHTML = `<p id="dp-counts"></p>
    <table class="fit" id="dp-table"><tr><th></th>${keys.map((k) => `<th>p${k}</th>`).join("")}
    </tr>${pct}</table><ul class="warnings" id="dp-notes"></ul>
    <div class="downloads"><a id="dp-dl" href="#">download JSON</a>
      <span class="small">(= chute dispersion --json)</span>
      <a id="dp-png" href="#">the CLI's figure (PNG)</a></div>`;
  document.getElementById("dp-counts").textContent = `${r.counts.ok} of ${r.counts.samples} `
    + `samples solved (seed ${r.seed}), ${fmt(r.seconds, 3)} s`;
  res.dataset.p50 = r.percentiles.a_max_g["50"];
  const ul = document.getElementById("dp-notes");
  const lines = r.exceedance.map((e) => `P(a_max > ${e.limit_g} g) = ${fmt(e.p, 4)} `
    + `(95% ${fmt(e.ci_low, 3)}-${fmt(e.ci_high, 3)}; ${e.count} of ${e.n})`);
  for (const [k, s] of Object.entries(r.sensitivity || {})) {
    lines.push(`Sobol ${k}: first order ${fmt(s.first_order, 3)} ± ${fmt(s.first_order_se, 2)}, `
      + `total ${fmt(s.total, 3)} ± ${fmt(s.total_se, 2)}`);
  }
  if (r.peak_at_line_stretch_fraction > 0) {
    lines.push(`peak at line stretch in ${fmt(100 * r.peak_at_line_stretch_fraction, 3)} % of samples`);
  }
  for (const t of lines) {
    const li = document.createElement("li");
    li.textContent = t;
    ul.appendChild(li);
  }
  drawFigure(r, body.figure);
  const png = document.getElementById("dp-png");
  png.href = body.plot_png;
  png.download = "chute-dispersion.png";
  const a = document.getElementById("dp-dl");
  a.href = URL.createObjectURL(new Blob([body.result_json], { type: "application/json" }));
  a.download = "chute-dispersion.json";
}

const RED = "#d62728";
const PCT_COLOURS = { 50: "#222", 90: "#555", 99: "#8a5a00", "99.9": "#9467bd" };

// The three panels: a_max histogram with its percentiles and the limits marked; the exceedance
// P(a_max > a) with each limit's estimate and its 95 % (Wilson) interval; the Sobol' indices.
function drawFigure(r, fig) {
  document.getElementById("dp-figure").style.display = "";
  const hist = fig && fig.a_max_hist;
  const pcts = r.percentiles.a_max_g || {};
  const marks = Object.entries(pcts).map(([q, v]) => ({ x: v, label: `p${q} ${fmt(v, 3)} g`,
    color: PCT_COLOURS[q] || "#444", dash: "4 3" }));
  for (const e of r.exceedance) {
    marks.push({ x: e.limit_g, label: `limit ${fmt(e.limit_g, 3)} g`, color: RED });
  }
  const hs = document.getElementById("dp-hist");
  const ex = document.getElementById("dp-exceed");
  if (!hist) {
    note(hs, "no solved sample: no histogram");
    note(ex, "no solved sample: no exceedance");
  } else {
    const { edges_g: edges, counts } = hist;
    const total = counts.reduce((a, b) => a + b, 0) || 1;
    const [hEdges, hCounts] = rebin(edges, counts, total);
    const heights = hCounts.map((c, i) => c / total / (hEdges[i + 1] - hEdges[i]));
    hs.dataset.bins = hCounts.length;
    histPlot(hs, { edges: hEdges, heights, marks, xlabel: "a_max [g]",
      ylabel: "probability density [1/g]",
      title: `peak deceleration a_max (${r.counts.ok} samples)` });
    // P(a_max > a) at each bin's upper edge; zero (beyond the largest sample) is not drawn
    let cum = 0;
    const x = [edges[0]];
    const y = [1];
    counts.forEach((c, i) => {
      cum += c;
      x.push(edges[i + 1]);
      y.push(1 - cum / total);
    });
    const floor = 0.5 / total;
    const points = r.exceedance.map((e) => ({
      x: e.limit_g, y: Math.max(e.p, floor), ylo: Math.max(e.ci_low, floor), yhi: e.ci_high,
      color: RED,
      label: `${fmt(e.limit_g, 3)} g: ${fmt(e.p, 3)} [${fmt(e.ci_low, 2)}, ${fmt(e.ci_high, 2)}]`,
    }));
    const xs = [...x, ...r.exceedance.map((e) => e.limit_g)];
    const span = Math.max(...xs) - Math.min(...xs) || 1;
    linePlot(ex, {
      series: [{ x, y: y.map((v) => (v > 0 ? v : null)), color: "#1f77b4", label: "P(a_max > a)" }],
      points, vlines: r.exceedance.map((e) => ({ x: e.limit_g, color: RED, dash: "5 3" })),
      xrange: [Math.min(...xs) - 0.03 * span, Math.max(...xs) + 0.03 * span],
      yrange: [floor / 2, 2], logy: true, xlabel: "a [g]", ylabel: "P(a_max > a)",
      title: "exceedance, 95 % interval at each limit",
    });
  }
  const sv = document.getElementById("dp-sobol");
  const sens = r.sensitivity || {};
  const names = Object.keys(sens);
  if (!names.length) {
    note(sv, "Sobol' indices not computed (sensitivity_n 0, or no dispersed input)");
  } else {
    barPlot(sv, {
      names,
      series: [
        { label: "first order (± 1.96 se)", color: "#1f77b4",
          values: names.map((k) => sens[k].first_order),
          errors: names.map((k) => 1.96 * sens[k].first_order_se) },
        { label: "total (± 1.96 se)", color: "#ff7f0e", values: names.map((k) => sens[k].total),
          errors: names.map((k) => 1.96 * sens[k].total_se) },
      ],
      ymax: 1, ylabel: "Sobol' index of a_max", title: "sensitivity of a_max",
    });
  }
}

// The server's 200 bins merged k at a time so that a bin holds ~ sqrt(n) / 2 samples on average
// (20 to 80 bins): a histogram of 2000 samples is not noise. The exceedance keeps all 200.
function rebin(edges, counts, total) {
  const target = Math.min(80, Math.max(20, Math.round(Math.sqrt(total) / 1.2)));
  const k = Math.max(1, Math.floor(counts.length / target));
  if (k === 1) return [edges, counts];
  const e = [edges[0]];
  const c = [];
  for (let i = 0; i < counts.length; i += k) {
    const j = Math.min(counts.length, i + k);
    c.push(counts.slice(i, j).reduce((a, b) => a + b, 0));
    e.push(edges[j]);
  }
  return [e, c];
}

function note(svg, text) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const t = document.createElementNS("http://www.w3.org/2000/svg", "text");
  t.setAttribute("x", "50%");
  t.setAttribute("y", "50%");
  t.setAttribute("text-anchor", "middle");
  t.setAttribute("font-size", "12");
  t.setAttribute("class", "plot-note");
  t.textContent = text;
  svg.appendChild(t);
}

export function update() {}
