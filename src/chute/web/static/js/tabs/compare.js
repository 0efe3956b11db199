// Methods tab: the IPM beside Pflanz, Knacke and the power-law inflation (`chute compare`):
// the a(t) overlay, the table, the IPM's equivalent classical constants, human-factors metrics.

import { ctx, getJson, scenarioParams, setExtra, showErrors, toDisplay, unit } from "../app.js";
import { fmt, linePlot } from "../plot.js";

export const id = "compare";
export const title = "Classical methods";

const OPTIONS = [
  ["n_fill", "fill constant n", "default: table"],
  ["j", "growth exponent j", "default 2"],
  ["c_x", "opening-force coeff. C_x", "default: table"],
  ["canopy_type", "Knacke table entry", "ram-air"],
];
const COLOURS = { ipm: "#1f77b4", power_law: "#2ca02c", pflanz: "#d62728", knacke: "#ff7f0e" };
let seq = 0;

export function mount(panel) {
  panel.innerHTML = `
    <div class="controls">${OPTIONS.map(([n, l, h]) => `<label>${l} <input id="f-${n}"
      placeholder="${h}" size="9"></label><span class="err" id="err-${n}"></span>`).join("")}</div>
    <div class="maprow">
      <div><svg id="plot-compare" class="plot tall wide"></svg></div>
      <div class="cmp"><table class="fit" id="cmp-table"></table>
        <p id="cmp-eq"></p><p id="cmp-human"></p>
        <div class="downloads"><a id="dl-compare" href="#">download JSON</a>
          <span class="small">(= chute compare --json)</span></div></div>
    </div>`;
  for (const [n] of OPTIONS) {
    const e = document.getElementById(`f-${n}`);
    e.value = ctx.extra[`cmp_${n}`] || "";
    e.addEventListener("input", () => { setExtra(`cmp_${n}`, e.value); update(); });
  }
}

export function unitsChanged() { update(); }

export async function update() {
  const p = scenarioParams();
  for (const [n] of OPTIONS) {
    const v = document.getElementById(`f-${n}`).value.trim();
    if (v) p.set(n, v);
  }
  document.getElementById("dl-compare").href = `/api/compare?${p}`;
  const mine = ++seq;
  let body;
  try {
    body = await getJson(`/api/compare/view?${p}`);
  } catch (err) {
    if (mine === seq) showErrors(err);
    return;
  }
  if (mine !== seq) return;
  showErrors(null);
  const r = body.result;
  const series = Object.entries(body.series).map(([name, s]) => ({ x: s.t_s, y: s.a_g,
    color: COLOURS[name], dash: name === "ipm" ? "" : "6 4", label: name }));
  const points = r.methods.map((m) => ({ x: m.t_max_s, y: m.a_max_g, color: COLOURS[m.name],
    label: body.series[m.name] ? "" : m.name }));
  linePlot(document.getElementById("plot-compare"), { series, points, ymin0: true,
    xlabel: "t [s] since the start of slider descent", ylabel: "a [g]",
    title: `${r.canopy}: IPM vs classical methods (Pflanz, Knacke: peak only)` });
  const t = document.getElementById("cmp-table");
  t.innerHTML = "<tr><th>method</th><th>a_max [g]</th><th>t_max [s]</th><th>t_open [s]</th>"
    + `<th>force [${unit("force")}]</th></tr>`;
  for (const m of r.methods) {
    const tr = t.insertRow();
    tr.id = `cmp-${m.name}`;
    for (const v of [m.name, fmt(m.a_max_g, 4), fmt(m.t_max_s, 4), fmt(m.opening_time_s, 4),
      fmt(toDisplay(m.force_n, "force"), 4)]) tr.insertCell().textContent = v;
  }
  const eq = r.equivalent;
  document.getElementById("cmp-eq").textContent = `IPM-equivalent constants: n_fill `
    + `${fmt(eq.n_fill, 4)}, C_x ${fmt(eq.c_x, 4)}, j ${fmt(eq.j, 4)}. ${eq.notes.join(" ")}`;
  const h = r.human;
  document.getElementById("cmp-human").textContent = `human factors (IPM): peak `
    + `${fmt(h.peak_g, 3)} g, > 3 g ${fmt(h.time_above_3g_s, 3)} s, > 5 g `
    + `${fmt(h.time_above_5g_s, 3)} s, onset ${fmt(h.onset_rate_g_s, 3)} g/s, DRI ${fmt(h.dri, 3)}, `
    + `opening ${fmt(h.opening_time_s, 3)} s, altitude loss `
    + `${fmt(toDisplay(h.altitude_loss_m, "length"), 3)} ${unit("length")}`;
}
