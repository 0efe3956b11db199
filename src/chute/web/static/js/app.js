// chute serve: the page's core. The scenario form (shared by the tabs), the SI/imperial
// toggle, the URL state and the tab registry. Each tab is one module in ./tabs/ exporting
// {id, title, mount(panel, ctx), update(ctx)}.

import * as explorer from "./tabs/explorer.js";
import * as designmap from "./tabs/designmap.js";
import * as compare from "./tabs/compare.js";
import * as dispersion from "./tabs/dispersion.js";
import * as jump from "./tabs/jump.js";

const TABS = [explorer, designmap, compare, dispersion, jump];

// scenario fields: query name (chute simulate option, underscores), label, dimension
export const FIELDS = [
  { name: "weight", label: "exit weight W", dim: "force" },
  { name: "altitude", label: "altitude (ISA)", dim: "length", group: "air" },
  { name: "density", label: "air density ρ", dim: "density", group: "air" },
  { name: "v_ff", label: "free-fall speed v_ff", dim: "speed", group: "speed" },
  { name: "t_ep", label: "early press. time t_ep", dim: "time", group: "speed" },
  { name: "v0", label: "v0 (start of slider descent)", dim: "speed", group: "v0" },
  { name: "k", label: "spreading constant K", dim: null },
  { name: "sigma0", label: "Σ0 (drag area, start)", dim: "area" },
  { name: "sigma_f", label: "Σ_f (drag area, end)", dim: "area" },
  { name: "area", label: "canopy area S (resizes it)", dim: "area" },
];
// defaults of an empty page: the paper's Sabre 150 reference deployment, in imperial units
const DEFAULTS = { canopy: "Sabre 150", weight: "205", altitude: "4000", v_ff: "176", t_ep: "1.18" };

export const ctx = {
  units: null, // /api/units
  system: "imperial",
  canopies: [],
  values: {}, // field -> text as typed (a number in the display unit, or a quantity with unit)
  canopy: "Sabre 150",
  air: "altitude",
  speed: "speed", // "speed": v_ff and t_ep (Eq. 8); "v0": v0 given
  tab: "explorer",
  extra: {}, // tab state kept in the URL (e.g. map axes), name -> value
  last: null, // last /api/simulate object
  listeners: [],
};

export function unit(dim, system = ctx.system) {
  return dim ? ctx.units.units[system][dim] : "";
}

export function toDisplay(si, dim) {
  return dim ? si / ctx.units.si_per_unit[ctx.system][dim] : si;
}

// an SI value in the chosen unit system, with its unit: "40.34 ft/s"
export function shown(si, dim, digits = 4) {
  if (si === null || si === undefined || !Number.isFinite(si)) return "–";
  const v = toDisplay(si, dim);
  return `${Number(v.toPrecision(digits))} ${unit(dim)}`.trim();
}

const NUMBER = /^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$/;

function activeFields() {
  return FIELDS.filter((f) => !f.group || f.group === "air" && f.name === ctx.air
    || (f.group === "speed" && ctx.speed === "speed") || (f.group === "v0" && ctx.speed === "v0"));
}

// The scenario as API query parameters (only the fields given; a bare number gets the unit shown).
export function scenarioParams() {
  const p = new URLSearchParams();
  if (ctx.canopy) p.set("canopy", ctx.canopy);
  for (const f of activeFields()) {
    const text = (ctx.values[f.name] || "").trim();
    if (!text) continue;
    p.set(f.name, NUMBER.test(text) && f.dim ? `${text} ${unit(f.dim)}` : text);
  }
  return p;
}

function writeUrl() {
  const p = scenarioParams();
  if (ctx.system !== "imperial") p.set("units", ctx.system);
  if (ctx.tab !== "explorer") p.set("tab", ctx.tab);
  if (ctx.speed === "v0") p.set("speed_input", "v0");
  for (const [k, v] of Object.entries(ctx.extra)) if (v !== "") p.set(k, v);
  history.replaceState(null, "", `${location.pathname}?${p.toString()}`);
}

function readUrl() {
  const p = new URLSearchParams(location.search);
  const given = [...p.keys()].some((k) => FIELDS.some((f) => f.name === k) || k === "canopy");
  const src = given ? Object.fromEntries(p) : { ...DEFAULTS, ...Object.fromEntries(p) };
  ctx.system = src.units === "si" ? "si" : "imperial";
  ctx.tab = TABS.some((t) => t.id === src.tab) ? src.tab : "explorer";
  ctx.canopy = src.canopy || "Sabre 150";
  ctx.air = "density" in src ? "density" : "altitude";
  ctx.speed = "v0" in src || src.speed_input === "v0" ? "v0" : "speed";
  for (const f of FIELDS) {
    if (!(f.name in src)) continue;
    let text = src[f.name];
    const m = text.match(/^\s*(\S+)\s+(.+?)\s*$/);
    if (f.dim && m && NUMBER.test(m[1]) && m[2] === unit(f.dim)) text = m[1];
    ctx.values[f.name] = text;
  }
  for (const [k, v] of p) if (!FIELDS.some((f) => f.name === k)) ctx.extra[k] = v;
  for (const k of ["canopy", "units", "tab", "speed_input"]) delete ctx.extra[k];
}

export function setExtra(name, value) {
  ctx.extra[name] = value;
  writeUrl();
}

export function showErrors(err) {
  document.querySelectorAll(".err").forEach((e) => { e.textContent = ""; });
  document.querySelectorAll("input.bad, select.bad").forEach((e) => e.classList.remove("bad"));
  const box = document.getElementById("error-box");
  box.textContent = "";
  if (!err) return;
  const span = err.field && document.getElementById(`err-${err.field}`);
  if (span) {
    span.textContent = err.message;
    const input = document.getElementById(`f-${err.field}`);
    if (input) input.classList.add("bad");
  } else {
    box.textContent = `${err.field ? err.field + ": " : ""}${err.message}`;
  }
}

export async function getJson(url, opts) {
  const r = await fetch(url, opts);
  const body = await r.json();
  if (!r.ok) throw body.error || { field: null, message: `HTTP ${r.status}` };
  return body;
}

// Rows of a tab's own form: [name, label, placeholder] -> label, input #PREFIX-NAME, error span.
export function optionRows(prefix, options) {
  return options.map(([n, l, h]) => `<div class="row"><label for="${prefix}-${n}">${l}</label>`
    + `<input id="${prefix}-${n}" name="${n}" placeholder="${h}" size="24">`
    + `<span class="err" id="err-${prefix}-${n}"></span></div>`).join("");
}

// Σ_f and the canopy area S exclude each other (the library refuses both: "give sigma_f or
// area, not both"): typing into one clears the other, which is greyed (class "derived") and
// says so, but stays editable, so the user is never trapped. `cleared(name)` is told of a
// field this clears (the scenario form keeps its values in ctx).
export function exclusiveAreaFields(prefix, cleared) {
  const area = document.getElementById(`${prefix}-area`);
  const sf = document.getElementById(`${prefix}-sigma_f`);
  if (!area || !sf) return;
  const note = { area: "S follows from Σ_f here: typing S clears Σ_f",
    sigma_f: "Σ_f follows from the canopy area S: typing Σ_f clears S" };
  const pair = [[area, sf, "sigma_f"], [sf, area, "area"]];
  const grey = () => {
    for (const [a, b, bName] of pair) {
      const derived = a.value.trim() !== "" && b.value.trim() === "";
      b.classList.toggle("derived", derived);
      b.dataset.note = derived ? note[bName] : "";
      b.title = b.dataset.note;
    }
  };
  for (const [a, b, bName] of pair) {
    a.addEventListener("input", () => {
      if (a.value.trim() !== "" && b.value !== "") {
        b.value = "";
        if (cleared) cleared(bName);
      }
      grey();
    });
  }
  if (area.value.trim() && sf.value.trim()) {  // both from a link: the area wins
    sf.value = "";
    if (cleared) cleared("sigma_f");
  }
  grey();
}

// A tab form's request: "busy" shown in #PREFIX-busy, a bad field's message beside it
// (#err-PREFIX-FIELD) or in the page's error box; the answer, or null after an error.
export async function formRequest(prefix, url, opts, busyText) {
  document.querySelectorAll(`#${prefix}-form .err`).forEach((e) => { e.textContent = ""; });
  const busy = document.getElementById(`${prefix}-busy`);
  busy.textContent = busyText;
  try {
    const body = await getJson(url, opts);
    showErrors(null);
    return body;
  } catch (err) {
    const span = err.field && document.getElementById(`err-${prefix}-${err.field}`);
    if (span) span.textContent = err.message;
    else showErrors(err);
    return null;
  } finally {
    busy.textContent = "";
  }
}

function placeholders() {
  if (!ctx.last) return;
  const i = ctx.last.inputs;
  const si = { weight: i.weight_n, density: i.density_kg_m3, altitude: i.altitude_m,
    v_ff: i.v_ff_m_s, t_ep: i.t_ep_s, v0: i.v0_m_s, k: i.k, sigma0: i.sigma0_m2,
    sigma_f: i.sigma_f_m2, area: i.area_m2 };
  for (const f of FIELDS) {
    const input = document.getElementById(`f-${f.name}`);
    const v = si[f.name];
    input.placeholder = v === null || v === undefined ? "" : Number(toDisplay(v, f.dim).toPrecision(5)).toString();
    const src = ctx.last.sources[f.name];
    input.title = [src ? `used: ${input.placeholder} ${unit(f.dim)} (${src})` : "",
      input.dataset.note || ""].filter(Boolean).join("; ");
  }
}

export function simulated(result) {
  ctx.last = result;
  placeholders();
}

let timer = null;
export function changed() {
  writeUrl();
  clearTimeout(timer);
  timer = setTimeout(() => {
    for (const t of TABS) if (t.id === ctx.tab || t.always) t.update(ctx);
  }, 60);
}

function buildForm() {
  const form = document.getElementById("scenario");
  const canopy = document.getElementById("f-canopy");
  for (const c of ctx.canopies) canopy.add(new Option(`${c.name} (${c.manufacturer})`, c.name));
  canopy.add(new Option("custom (area S, or Σ0, Σ_f, K below)", "custom"));
  canopy.value = ctx.canopy;
  canopy.addEventListener("change", () => {
    ctx.canopy = canopy.value;
    if (ctx.canopy === "custom" && ctx.last) {
      // start the custom canopy from the values in use
      for (const n of ["k", "sigma0", "sigma_f"]) {
        // an area S given: Σ_f follows from it (the library refuses both)
        if (n === "sigma_f" && (ctx.values.area || "").trim()) continue;
        const input = document.getElementById(`f-${n}`);
        if (!input.value) { input.value = input.placeholder; ctx.values[n] = input.value; }
      }
    }
    changed();
  });
  const air = document.getElementById("f-air");
  air.value = ctx.air;
  air.addEventListener("change", () => { ctx.air = air.value; relayout(); changed(); });
  const speed = document.getElementById("f-speed");
  speed.value = ctx.speed;
  speed.addEventListener("change", () => { ctx.speed = speed.value; relayout(); changed(); });
  const rows = document.getElementById("fields");
  for (const f of FIELDS) {
    const row = document.createElement("div");
    row.className = "row";
    row.id = `row-${f.name}`;
    row.innerHTML = `<label for="f-${f.name}">${f.label}</label>`
      + `<input id="f-${f.name}" name="${f.name}" autocomplete="off" size="9">`
      + `<span class="unit" id="u-${f.name}"></span><span class="err" id="err-${f.name}"></span>`;
    rows.appendChild(row);
    const input = row.querySelector("input");
    input.value = ctx.values[f.name] || "";
    input.addEventListener("input", () => { ctx.values[f.name] = input.value; changed(); });
  }
  exclusiveAreaFields("f", (name) => { ctx.values[name] = ""; });
  for (const s of document.querySelectorAll("input[name=units]")) {
    s.checked = s.value === ctx.system;
    s.addEventListener("change", () => setSystem(s.value));
  }
  document.getElementById("copy-link").addEventListener("click", async () => {
    try { await navigator.clipboard.writeText(location.href); } catch (e) { /* not allowed */ }
    document.getElementById("copy-link").textContent = "link copied";
  });
  relayout();
}

function relayout() {
  const active = new Set(activeFields().map((f) => f.name));
  for (const f of FIELDS) {
    document.getElementById(`row-${f.name}`).style.display = active.has(f.name) ? "" : "none";
    document.getElementById(`u-${f.name}`).textContent = unit(f.dim);
  }
}

function setSystem(system) {
  const old = ctx.system;
  if (system === old) return;
  for (const f of FIELDS) {
    const text = (ctx.values[f.name] || "").trim();
    if (!f.dim || !NUMBER.test(text)) continue;
    const si = parseFloat(text) * ctx.units.si_per_unit[old][f.dim];
    const v = Number((si / ctx.units.si_per_unit[system][f.dim]).toPrecision(6)).toString();
    ctx.values[f.name] = v;
    document.getElementById(`f-${f.name}`).value = v;
  }
  ctx.system = system;
  relayout();
  placeholders();
  for (const t of TABS) if (t.unitsChanged) t.unitsChanged(ctx);
  changed();
}

function buildTabs() {
  const bar = document.getElementById("tabbar");
  const main = document.getElementById("panels");
  for (const t of TABS) {
    const b = document.createElement("button");
    b.textContent = t.title;
    b.id = `tab-${t.id}`;
    b.addEventListener("click", () => { ctx.tab = t.id; showTab(); changed(); });
    bar.appendChild(b);
    const panel = document.createElement("section");
    panel.id = `panel-${t.id}`;
    panel.className = "panel";
    main.appendChild(panel);
    t.mount(panel, ctx);
  }
  showTab();
}

function showTab() {
  for (const t of TABS) {
    document.getElementById(`panel-${t.id}`).style.display = t.id === ctx.tab ? "" : "none";
    document.getElementById(`tab-${t.id}`).classList.toggle("active", t.id === ctx.tab);
  }
  document.getElementById("scenario").style.display =
    TABS.find((t) => t.id === ctx.tab).usesScenario === false ? "none" : "";
}

async function start() {
  ctx.units = await getJson("/api/units");
  ctx.canopies = await getJson("/api/canopies");
  readUrl();
  buildForm();
  buildTabs();
  changed();
  document.body.dataset.ready = "1";
}

start().catch((e) => showErrors({ field: null, message: e.message || String(e) }));
