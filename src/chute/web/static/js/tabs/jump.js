// Jump-analysis tab: upload a FlySight TRACK.CSV (+ SENSOR.CSV), or riser-load CSVs; the
// detection, the fitted IPM over the data, the fitted values, notes and warnings, as
// `chute flysight --json` / `chute fit --json` give them.

import { ctx, exclusiveAreaFields, formRequest, optionRows, shown, toDisplay, unit }
  from "../app.js";
import { fmt, linePlot } from "../plot.js";

export const id = "jump";
export const title = "Jump analysis (FlySight, riser loads)";
export const usesScenario = false;

// the jumper and canopy fields both forms share, one description each (the same scenario
// keywords as every chute command: area is the planform area S, which resizes the canopy)
const FIELD = {
  weight: ["weight", "exit weight", "e.g. 190 lbf (default: the reference 205 lbf)"],
  canopy: ["canopy", "canopy", "catalog name, e.g. Sabre 150"],
  sigma0: ["sigma0", "Σ0", "e.g. 20 ft^2"],
  sigma_f: ["sigma_f", "Σ_f", "e.g. 375 ft^2"],
  area: ["area", "canopy area S", "e.g. 170 ft^2 (resizes the canopy)"],
};

const OPTIONS = [
  FIELD.weight, FIELD.canopy, FIELD.sigma0, FIELD.sigma_f, FIELD.area,
  ["k", "hold K at", "fit t_ep only"],
  ["altitude", "altitude", "default: the deployment hMSL"],
];

const RL_OPTIONS = [
  FIELD.weight,
  ["v_ff", "free-fall speed v_ff", "default: 176 ft/s"],
  FIELD.canopy,
  ["altitude", "altitude", "e.g. 4000 ft"],
  FIELD.sigma0, FIELD.sigma_f, FIELD.area,
];

export function mount(panel) {
  panel.innerHTML = `
    <form id="fs-form" class="fsform">
      <div class="row"><label for="fs-track">TRACK.CSV</label>
        <input type="file" id="fs-track" name="track" accept=".csv,.CSV">
        <span class="err" id="err-fs-track"></span></div>
      <div class="row"><label for="fs-sensor">SENSOR.CSV (optional)</label>
        <input type="file" id="fs-sensor" name="sensor" accept=".csv,.CSV">
        <span class="err" id="err-fs-sensor"></span></div>
      ${optionRows("fs", OPTIONS)}
      <button type="submit" id="fs-run">Analyse</button>
      <span id="fs-busy" class="small"></span>
    </form>
    <div id="fs-result" class="fsresult"></div>
    <hr class="clear">
    <form id="rl-form" class="fsform">
      <h3>Riser-load CSVs (chute fit)</h3>
      <div class="row"><label for="rl-reference">reference jump</label>
        <input type="file" id="rl-reference" name="reference" accept=".csv,.CSV">
        <span class="err" id="err-rl-reference"></span></div>
      <div class="row"><label for="rl-predict">jumps to predict</label>
        <input type="file" id="rl-predict" name="predict" accept=".csv,.CSV" multiple>
        <span class="err" id="err-rl-predict"></span></div>
      ${optionRows("rl", RL_OPTIONS)}
      <button type="submit" id="rl-run">Fit</button> <span id="rl-busy" class="small"></span>
    </form>
    <div id="rl-result" class="fsresult"></div>`;
  document.getElementById("rl-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    runFit();
  });
  exclusiveAreaFields("fs");
  exclusiveAreaFields("rl");
  document.getElementById("fs-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    run();
  });
}

async function run() {
  const form = document.getElementById("fs-form");
  const data = new FormData();
  for (const n of ["track", "sensor"]) {
    const f = document.getElementById(`fs-${n}`).files[0];
    if (f) data.append(n, f, f.name);
  }
  for (const [n] of OPTIONS) {
    const v = form.elements[n].value.trim();
    if (v) data.append(n, v);
  }
  const body = await formRequest("fs", "/api/flysight/view", { method: "POST", body: data },
    "analysing…");
  if (!body) return;
  show(body.result, body.plot_png, body.result_json, body.series);
}

// a value +- its standard error, both in the chosen unit system
function pmq(si, sd, dim) {
  const s = sd === null || sd === undefined ? "" : ` ± ${shown(sd, dim, 2)}`;
  return `${shown(si, dim)}${s}`;
}

// what each opening-g basis is (the same words as the text output and the plot)
const OPENING_G_BASIS = {
  "imu_lowpass_0.25s": "IMU |f| 0.25 s moving-mean peak, after the line-stretch spike",
  imu_raw_main_peak: "raw IMU main peak, after the line-stretch spike",
  gnss_specific_force: "GNSS |dV/dt − g| peak",
};

// the attribution's factors (chute.flysight.attribution) shown in the page's units
const FACTOR_DIM = { v0: "speed", sigma0: "area", density: "density", weight: "force" };
const FACTOR_LABEL = { v0: "v0", k: "K", sigma0: "Σ0", t_ep: "t_ep", density: "density",
  weight: "weight" };

let lastFs = null;
let lastRl = null;
export function unitsChanged() {
  if (lastFs) show(...lastFs);
  if (lastRl) { showFit(...lastRl); fitPlotInUnits(); }
}

function show(d, png, text, series) {
  lastFs = [d, png, text, series];
  const pm = (v, s, digits = 3) => `${fmt(v, digits)}${s === null || s === undefined ? "" : ` ± ${fmt(s, 2)}`}`;
  const rows = [
    ["file", `${d.file} (${d.format})`],
    ["deployment", d.deployment_utc],
    ["v_ff", `${shown(d.v_ff_m_s, "speed")} (${d.speed_fitted} speed)`],
    ["t_ep", `${pm(d.t_ep_s, d.t_ep_sigma_s)} s`],
    ["v0 (Eq. 8)", `${pmq(d.v0_m_s, d.v0_sigma_m_s, "speed")}`],
    ["K", d.k_fixed ? `${fmt(d.k, 4)} (held)` : pm(d.k, d.k_sigma, 4)],
    ["model deceleration peak (a_max)", `${fmt(d.a_max_g_model, 3)} g (smoothed like the data ${fmt(d.a_max_g_model_smoothed, 3)} g)`],
    ["smoothed main peak − 1 g (a_max measured)", `${fmt(d.a_max_g_measured, 3)} g (${d.a_max_g_measured_source})`],
    ["fit", `${d.fitted_to ?? "GNSS speed"}: RMS ${shown(d.fit_rms_m_s, "speed", 3)} over `
      + `${d.fit_points} points`],
  ];
  if (d.opening_g !== undefined && d.opening_g !== null) {
    // the jump's one opening g (docs/flysight.md, "Opening g"), first among the peaks
    const basis = OPENING_G_BASIS[d.opening_g_basis] ?? d.opening_g_basis;
    const sd = d.opening_g_sd === null || d.opening_g_sd === undefined ? ""
      : ` ± ${fmt(d.opening_g_sd, 2)}`;
    const raw = d.opening_g_raw === null || d.opening_g_raw === undefined ? ""
      : `; raw IMU max ${fmt(d.opening_g_raw, 3)} g`;
    rows.splice(6, 0, ["opening g", `${fmt(d.opening_g, 3)}${sd} g (${basis}; model `
      + `${fmt(d.model_opening_g, 3)} g on the same basis${raw})`]);
  }
  const att = d.attribution;
  if (att) {
    // why this opening g (issue 30, item 4): its percentile and what the model attributes it
    // to, each factor in the page's units (the JSON's text is SI)
    const idx = rows.findIndex(([k]) => k === "opening g");
    const sign = (x) => `${x >= 0 ? "+" : ""}${fmt(x, 2)}`;
    const value = (c, v) => (FACTOR_DIM[c.name] === undefined
      ? `${fmt(v, 3)}${c.unit === "-" ? "" : ` ${c.unit}`}` : shown(v, FACTOR_DIM[c.name], 3));
    const pct = att.percentile === null || att.percentile === undefined ? ""
      : `${Math.round(att.percentile)}th percentile of ${att.n} (${att.compared_with === "own"
        ? "your jumps" : "the reference population, not your own"})`;
    const parts = (att.contributions || []).map((c) => `${FACTOR_LABEL[c.name] ?? c.name} `
      + `${value(c, c.value)} (median ${value(c, c.population_median)}) ${sign(c.delta_g)}`
      + (c.delta_sd_g === null || c.delta_sd_g === undefined ? "" : ` ± ${fmt(c.delta_sd_g, 2)}`)
      + " g");
    if (att.unexplained_g !== null && att.unexplained_g !== undefined) {
      parts.push(`unexplained ${sign(att.unexplained_g)} g`);
    }
    const why = parts.length ? `${fmt(att.opening_g, 2)} g, ${pct}` : att.text;
    rows.splice(idx < 0 ? rows.length : idx + 1, 0, ["why this opening g", why]);
    if (parts.length) {
      rows.splice(idx < 0 ? rows.length : idx + 2, 0, ["attribution (model sensitivities)",
        parts.join("; ")]);
    }
  }
  if (d.imu_peak_g !== undefined && d.imu_peak_g !== null && Number.isFinite(d.imu_peak_g)) {
    rows.push(["raw IMU max incl. line-stretch spike", `${fmt(d.imu_peak_g, 3)} g (spike `
      + `${fmt(d.imu_line_stretch_peak_g, 3)} g)`]);
  }
  if (d.a_max_g_gnss !== undefined) {
    rows.push(["GNSS −d|V|/dt peak", `${fmt(d.a_max_g_gnss, 3)} g (model ${fmt(d.a_max_g_model_gnss, 3)} g)`]);
  }
  const ms = d.model_selection;
  if (ms) {
    const reps = Object.entries(ms.models).filter(([, m]) => m.reproduces_main_peak !== undefined)
      .map(([n, m]) => `${n} ${m.reproduces_main_peak ? "reproduces" : "misses"} the main peak`);
    const dbic = ms.delta_bic_power_law_minus_ipm;
    rows.push(["model selection", `winner ${ms.winner ?? "none (no model with physical parameters)"}`
      + (dbic === null || dbic === undefined ? "" : `; ΔBIC power law − IPM ${fmt(dbic, 3)}`)
      + (reps.length ? `; ${reps.join(", ")}` : "")]);
  }
  if (d.kind) rows.splice(1, 0, ["kind", d.kind.replace("_", " ")]);
  if (d.r_p !== undefined) rows.push(["R_p", fmt(d.r_p, 4)]);
  if (d.main_peak_error !== undefined) {
    rows.push(["smoothed main peak error", `${fmt(100 * d.main_peak_error, 3)} % (model vs measured main peak, smoothed alike)`]);
  }
  if (d.good_match !== undefined) rows.push(["good match", String(d.good_match)]);
  if (d.defaults_used && d.defaults_used.length) {
    rows.push(["defaults used", d.defaults_used.map((k) => `${k} (${d.sources[k]})`).join(", ")]);
  }
  const res = document.getElementById("fs-result");
  res.innerHTML = `<table class="fit" id="fs-table">${rows.map(([k, v]) =>
    `<tr><th>${k}</th><td></td></tr>`).join("")}</table>
    <ul class="warnings" id="fs-notes"></ul>
    <div class="downloads"><a id="fs-dl" href="#">download JSON</a>
      <span class="small">(= chute flysight --json)</span></div>
    <a id="fs-png" href="#">the CLI's figure (PNG, SI)</a>
    <div class="plots" id="fs-figure"><svg id="fs-speed" class="plot jump"></svg>
      <svg id="fs-force" class="plot jump"></svg></div>`;
  res.querySelectorAll("td").forEach((td, i) => { td.textContent = rows[i][1]; });
  res.dataset.k = d.k;
  res.dataset.tEp = d.t_ep_s;
  const ul = document.getElementById("fs-notes");
  for (const n of d.notes) {
    const li = document.createElement("li");
    li.textContent = n;
    ul.appendChild(li);
  }
  drawJump(series, d);
  const pngLink = document.getElementById("fs-png");
  pngLink.href = png;
  pngLink.download = "chute-flysight.png";
  const blob = new Blob([text], { type: "application/json" });
  const a = document.getElementById("fs-dl");
  a.href = URL.createObjectURL(blob);
  a.download = "chute-flysight.json";
}

async function runFit() {
  const form = document.getElementById("rl-form");
  const data = new FormData();
  const ref = document.getElementById("rl-reference").files[0];
  if (ref) data.append("reference", ref, ref.name);
  for (const f of document.getElementById("rl-predict").files) data.append("predict", f, f.name);
  for (const [n] of RL_OPTIONS) {
    const v = form.elements[n].value.trim();
    if (v) data.append(n, v);
  }
  withUnits(data);
  const body = await formRequest("rl", "/api/fit/view", { method: "POST", body: data },
    "fitting…");
  if (!body) return;
  showFit(body.result, body.plot_png, body.result_json);
  document.getElementById("rl-plot").dataset.units = ctx.system;
}

function showFit(r, png, text) {
  lastRl = [r, png, text];
  const jumps = [r.reference, ...r.predictions];
  const res = document.getElementById("rl-result");
  res.innerHTML = `<p id="rl-k"></p><table class="fit" id="rl-table"><tr><th>file</th><th>t_ep s</th>
    <th>v0 ${unit("speed")}</th><th>a_max g meas / model</th><th>t_max s meas / model</th><th>nrmse</th>
    <th>good match</th></tr></table>
    <div class="downloads"><a id="rl-dl" href="#">download JSON</a>
      <span class="small">(= chute fit --json)</span></div><img id="rl-plot" alt="model over data">`;
  const ref0 = r.reference;
  document.getElementById("rl-k").textContent = `K = ${fmt(ref0.k, 4)} ± ${fmt(ref0.k_stderr, 2)}`
    + ` (1σ, autocorrelation-corrected) fitted on ${ref0.file}; t_ep ${fmt(ref0.t_ep_s, 3)} s`;
  res.dataset.k = ref0.k;
  const table = document.getElementById("rl-table");
  for (const j of jumps) {
    const tr = table.insertRow();
    for (const v of [j.file, fmt(j.t_ep_s, 3), shown(j.v0_m_s, "speed").split(" ")[0],
      `${fmt(j.a_max_g_measured, 3)} / ${fmt(j.a_max_g_model, 3)}`,
      `${fmt(j.t_max_s_measured, 3)} / ${fmt(j.t_max_s_model, 3)}`, fmt(j.nrmse, 3),
      j.good_match ? "yes" : `no: ${j.match_notes.join("; ")}`]) {
      tr.insertCell().textContent = v;
    }
  }
  document.getElementById("rl-plot").src = png;
  const a = document.getElementById("rl-dl");
  a.href = URL.createObjectURL(new Blob([text], { type: "application/json" }));
  a.download = "chute-fit.json";
}

// The figure of model over data, drawn in the page in the chosen unit system: speed (top panel:
// GNSS samples and the fitted model) and specific force |f| [g] (GNSS, IMU averaged, model),
// against the time since the detected deployment, the opening's stages shaded.
function drawJump(series, d) {
  const fig = document.getElementById("fs-figure");
  if (!series) { fig.style.display = "none"; return; }
  const sp = (a) => a.map((v) => (v === null ? null : toDisplay(v, "speed")));
  const bands = [
    { x0: series.t_ls_s, x1: series.t_sd_s, color: "#ff7f0e", opacity: 0.15 },
    { x0: series.t_sd_s, x1: series.t_full_s, color: "#2ca02c", opacity: 0.1 },
  ];
  const vlines = [{ x: 0, color: "#000", dash: "2 3" },
    { x: series.t_end_s, color: "#9467bd", dash: "6 3" }];
  const stages = [
    { label: "early pressurization", fill: "#ff7f0e", opacity: 0.3 },
    { label: "slider descent (model)", fill: "#2ca02c", opacity: 0.25 },
    { label: "deployment (detected)", color: "#000", dash: "2 3" },
    { label: "end of opening (detected)", color: "#9467bd", dash: "6 3" },
  ];
  const xrange = [series.t_s[0], series.t_s[series.t_s.length - 1]];
  const model = (series.model || "model").toUpperCase();
  linePlot(document.getElementById("fs-speed"), {
    series: [
      { x: series.t_s, y: sp(series.speed_m_s), dots: true, r: 2.5, color: "#1f77b4",
        label: `GNSS ${series.speed_kind} speed` },
      { x: series.model_t_s, y: sp(series.model_speed_m_s), color: RED_MODEL,
        label: `${model} model (fitted)` },
    ],
    legendExtra: stages, bands, vlines, xrange,
    xlabel: "time since deployment [s]", ylabel: `speed [${unit("speed")}]`,
    title: `speed: v0 ${shown(d.v0_m_s, "speed", 3)}, t_ep ${fmt(d.t_ep_s, 3)} s, K ${fmt(d.k, 3)}`,
  });
  const force = [
    { x: series.t_s, y: series.f_g, dots: true, r: 2.5, color: "#1f77b4",
      label: "GNSS |dV/dt − g|" },
  ];
  if (series.imu_t_s.length) {
    force.push({ x: series.imu_t_s, y: series.imu_f_g, color: "#222", width: 1,
      label: `IMU |f|, mean ± ${fmt(series.half_width_s, 2)} s` });
  }
  force.push({ x: series.model_t_s, y: series.model_f_g, color: RED_MODEL,
    label: `${model} model |f|` });
  linePlot(document.getElementById("fs-force"), {
    series: force, bands, vlines, xrange, ymin0: true,
    xlabel: "time since deployment [s]", ylabel: "specific force |f| [g]",
    title: `specific force: a_max model ${fmt(d.a_max_g_model, 3)} g, measured `
      + `${fmt(d.a_max_g_measured, 3)} g`,
  });
  fig.dataset.unit = unit("speed");
}

const RED_MODEL = "#d62728";

// The riser-load fit's figure is the server's (matplotlib): it is asked for in the chosen unit
// system (the v0 of its titles), and asked again when the units change.
function withUnits(data) {
  data.set("units", ctx.system);
  lastFitForm = data;
  return data;
}

let lastFitForm = null;
async function fitPlotInUnits() {
  if (!lastFitForm) return;
  const body = await formRequest("rl", "/api/fit/view",
    { method: "POST", body: withUnits(lastFitForm) }, "redrawing…");
  if (!body) return;
  const img = document.getElementById("rl-plot");
  if (lastRl) lastRl[1] = body.plot_png;
  if (img) { img.src = body.plot_png; img.dataset.units = ctx.system; }
}

export function update() {}
