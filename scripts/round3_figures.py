"""The figures of issue 30's "done when", measured: python scripts/round3_figures.py OUT_DIR.

Generates independent real-like populations (one jumper and canopy each, ``chute synth
--flysight DIR --n N --same-canopy --population real --seed S``; seeds 100 apart, since jump i
of seed s has the seed s + i) at each IMU rate, analyses every folder (``chute flysight DIR``,
190 lbf and 150 ft^2 as the issue's assumed jumper), and the shared real logs
(../shared/data/flysight), and prints:

- per population and pooled: jumps with an IMU described or plausible, K at a bound, the
  distribution of model_opening_g / opening_g - 1;
- the same jumps' opening g at the two rates, as z-scores with their stated uncertainties;
- the leave-one-out prediction's CRPS against the climatology's, coverage of the 50 % / 90 %
  intervals, per population and pooled.

Writes OUT_DIR/round3.json with every figure. Takes ~1 min per 30-jump population on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from chute import api

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "flysight"


def _q(x) -> dict:
    a = np.asarray([v for v in x if v is not None and math.isfinite(v)], float)
    if a.size == 0:
        return {"n": 0}
    p = np.percentile(a, [10, 50, 90])
    return {"n": int(a.size), "p10": p[0], "median": p[1], "p90": p[2]}


def jump_figures(jumps: list[dict]) -> dict:
    """Described/plausible, K at a bound and model/measured on the jumps with an IMU."""
    ok = [j for j in jumps if "error" not in j]
    imu = [j for j in ok if (j.get("opening_g_basis") or "").startswith("imu")]
    ratio = [
        j["model_opening_g"] / j["opening_g"] - 1.0
        for j in ok
        if j.get("model_opening_g") and j.get("opening_g")
    ]
    return {
        "n": len(ok),
        "n_imu": len(imu),
        "described_or_plausible_imu": sum(
            bool(j.get("described", True)) or bool(j.get("plausible")) for j in imu
        ),
        "plausible_imu": sum(bool(j.get("plausible")) for j in imu),
        "described_imu": sum(bool(j.get("described", True)) for j in imu),
        "k_at_bound_reported": sum(
            "k" in (j.get("at_bound") or []) and j.get("k") is not None for j in ok
        ),
        "model_over_measured_minus_1": _q(ratio),
        "abs_model_over_measured_minus_1_median": float(np.median(np.abs(ratio)))
        if ratio
        else None,
    }


def prediction_figures(d: dict) -> dict:
    p = d.get("prediction") or {}
    if not p.get("scores"):
        return {"n": p.get("n", 0)}
    m, c = p["scores"]["model"], p["scores"]["climatology"]
    return {
        "n": p["n"],
        "crps_model": m["crps_g"],
        "crps_climatology": c["crps_g"],
        "crps_physics_carry": p["scores"]["physics_carry"]["crps_g"],
        "coverage_50": m["coverage_50"],
        "coverage_90": m["coverage_90"],
        "beta_median": p["shrinkage"]["beta_median"],
        "v0_model": p["v0_model"]["chosen"],
        "v0_loo_rmse": p["v0_model"]["loo_rmse_m_s"],
        "signal": p["signal"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--populations", type=int, default=8)
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=20000)
    ap.add_argument("--rates", default="13.0,416")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-shared", action="store_true")
    a = ap.parse_args(argv)
    rates = [float(r) for r in a.rates.split(",")]
    out: dict = {"populations": [], "settings": vars(a) | {"out": str(a.out)}}
    per_rate: dict[float, dict[str, dict]] = {r: {} for r in rates}
    for k in range(a.populations):
        seed = a.seed + 100 * k
        for rate in rates:
            folder = a.out / f"s{seed}_{rate:g}hz"
            if not folder.exists():
                api.synth(
                    output=str(folder), format="flysight", n=a.n, population="real",
                    same_canopy=True, seed=seed, imu_rate=f"{rate} Hz",
                )  # fmt: skip
            d = api.flysight(
                track=str(folder), weight="190 lbf", area="150 ft^2", workers=a.workers
            ).to_dict()
            row = {
                "seed": seed,
                "imu_rate_hz": rate,
                "jumps": jump_figures(d["jumps"]),
                "prediction": prediction_figures(d),
            }
            out["populations"].append(row)
            for j in d["jumps"]:
                if "error" not in j:
                    per_rate[rate][f"{seed}/{Path(j['file']).parent.name}"] = j
            print(json.dumps(row, default=float), flush=True)
    pooled = {}
    for rate in rates:
        rows = [r for r in out["populations"] if r["imu_rate_hz"] == rate]
        pr = [r["prediction"] for r in rows if "crps_model" in r["prediction"]]
        w = np.array([p["n"] for p in pr], float)
        pooled[f"{rate:g}"] = {
            "jumps": jump_figures(list(per_rate[rate].values())),
            "crps_model": float(np.sum(w * [p["crps_model"] for p in pr]) / w.sum()),
            "crps_climatology": float(np.sum(w * [p["crps_climatology"] for p in pr]) / w.sum()),
            "coverage_50": float(np.sum(w * [p["coverage_50"] for p in pr]) / w.sum()),
            "coverage_90": float(np.sum(w * [p["coverage_90"] for p in pr]) / w.sum()),
            "populations_not_worse": sum(p["crps_model"] <= p["crps_climatology"] for p in pr),
            "populations": len(pr),
        }
        pc = pooled[f"{rate:g}"]
        pc["crps_skill"] = 1.0 - pc["crps_model"] / pc["crps_climatology"]
    if len(rates) == 2:
        a13, a416 = per_rate[rates[0]], per_rate[rates[1]]
        z = []
        for key, j in a13.items():
            o = a416.get(key)
            if o is None or not (j.get("opening_g") and o.get("opening_g")):
                continue
            sd = math.hypot(j.get("opening_g_sd") or 0.0, o.get("opening_g_sd") or 0.0)
            if sd > 0:
                z.append((j["opening_g"] - o["opening_g"]) / sd)
        za = np.asarray(z)
        pooled["rates"] = {
            "n": int(za.size),
            "z_sd": float(np.std(za)) if za.size else None,
            "z_median": float(np.median(za)) if za.size else None,
            "within_1_sd": float(np.mean(np.abs(za) <= 1.0)) if za.size else None,
            "within_2_sd": float(np.mean(np.abs(za) <= 2.0)) if za.size else None,
        }
    out["pooled"] = pooled
    if not a.no_shared and SHARED.exists():
        shared = {}
        for name in ("ssscoring-fs1", "ssscoring-fs2", "basd-tracking-2018"):
            d = api.flysight(track=str(SHARED / name), workers=a.workers).to_dict()
            shared[name] = {
                "jumps": jump_figures(d["jumps"]),
                "prediction": prediction_figures(d),
            }
        out["shared"] = shared
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "round3.json").write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps(out["pooled"], indent=1, default=float))
    if "shared" in out:
        print(json.dumps(out["shared"], indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
