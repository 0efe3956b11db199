// Dispersion tab: a Monte Carlo of the scenario whose inputs hold distributions
// (`chute dispersion`): percentiles, P(a_max > limit), Sobol' indices and the CLI's figure.

import { ctx, formRequest, optionRows, scenarioParams, setExtra, toDisplay, unit } from "../app.js";

// a distribution string: NAME(...) (what chute.studies.dispersion parses)
const DISTRIBUTION = /^\s*(normal|uniform|lognormal|triangular|empirical|flysight)\s*\(/i;
import { fmt } from "../plot.js";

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
    <div id="dp-result" class="fsresult"></div>`;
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
      <span class="small">(= chute dispersion --json)</span></div><img id="dp-plot" alt="dispersion">`;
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
  document.getElementById("dp-plot").src = body.plot_png;
  const a = document.getElementById("dp-dl");
  a.href = URL.createObjectURL(new Blob([body.result_json], { type: "application/json" }));
  a.download = "chute-dispersion.json";
}

export function update() {}
