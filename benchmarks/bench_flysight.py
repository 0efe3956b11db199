"""Speed of `chute flysight` (issue 20), each figure beside today's code measured in the same run.

    PYTHONPATH=src python benchmarks/bench_flysight.py [--old-src DIR] [--n-synth 50]
        [--n-population 100] [--repeats 5] [--out benchmarks/flysight.json]

"Today's code" is the tree at git commit ce2abe7 (the last one before the compiled kernels),
checked out by this script with ``git worktree add`` into a temporary folder (or given with
``--old-src``) and imported by path in subprocesses, so that both versions run on the same
files, on the same machine, in the same minutes. The machine is shared: every time is given as
CPU time (``time.process_time`` in the process, or ``resource.getrusage`` of the children) as
well as wall time, and the CPU figures are the ones to compare.

Figures:

- ``fit_one_jump``: one FS2 jump (the shared sample, ``--weight "190 lbf" --area "120 ft^2"``)
  read to report (``analyse_flysight(...).to_dict()``) in a warm process, CPU median of
  ``--repeats`` runs; per-stage times (read, detect, fit, report) of the new code.
- ``agreement``: the fitted t_ls, t_ep and K of both versions on every shared log and on
  ``--n-synth`` seeded synthetic FS2 jumps (their true W, Sigma0 and Sigma_f given), as
  ``|new - old| / sigma`` (sigma the larger of the two fits' standard errors).
- ``population``: ``chute flysight DIR --json`` on ``--n-population`` synthetic jumps with 2
  workers, wall time including process start (and the children's CPU).
- ``cold_start``: ``chute flysight FILE --json`` vs ``python -c "import scipy.optimize"``, and
  ``chute simulate --json`` vs ``python -c "import scipy.integrate"``, wall and CPU medians of
  ``--repeats`` paired runs, each version run once first (numba's disk cache and Python's
  bytecode cache filled, as in an installed copy).
- ``sequence``: ``--model sequence`` on the FS2 sample (``analyse_flysight(..., model=
  "sequence")``, options as ``fit_one_jump``) in a warm process, CPU median of ``--repeats``
  runs (the old code: of ``--seq-old-repeats``), beside the code before its compiled
  integrator (commit :data:`SEQ_OLD_COMMIT`, ``--seq-old-src``), with both fits' t_ls, t_ep, K.
- ``web_upload``: ``POST /api/flysight`` of the FS2 sample (TRACK.CSV + SENSOR.CSV, weight and
  area as above) to the in-process app (starlette ``TestClient(create_app(),
  base_url="http://127.0.0.1")``), warm (one upload first), wall and CPU median of 5.

``--skip SECTION...`` (fit, agreement, population, cold, sequence, web) leaves a section out;
with ``--sections-from FILE`` a skipped section is copied from that earlier output (marked
``"from"``), so that one section can be re-measured without the others.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OLD_COMMIT = "ce2abe7"
#: The last commit before the whole-opening model's compiled integrator (--model sequence).
SEQ_OLD_COMMIT = "7bda5bc"
#: section name of --skip -> key of the output
SECTIONS = {
    "fit": "fit_one_jump",
    "agreement": "agreement",
    "population": "population",
    "cold": "cold_start",
    "sequence": "sequence",
    "web": "web_upload",
}
SHARED = Path("/work/shared/data/flysight")
FS2_OPTIONS = {"weight": "190 lbf", "area": "120 ft^2"}

# runs inside a subprocess with one version of chute first on sys.path: analyses the jobs of
# a JSON file (track, sensor, options) and prints one JSON line per jump
WORKER = r"""
import json, sys, time, math
jobs = json.load(open(sys.argv[1]))
repeats = int(sys.argv[2])
from chute.flysight.report import analyse_flysight

def nan(x):
    return None if x is None or not math.isfinite(x) else float(x)

out = []
for job in jobs:
    cpu = []
    wall = []
    res = {"file": job["track"]}
    for r in range(repeats):
        t0, w0 = time.process_time(), time.perf_counter()
        try:
            rep = analyse_flysight(job["track"], job.get("sensor"), **job.get("options", {}))
            d = rep.to_dict()
        except Exception as e:  # a failed jump is a result too
            res["error"] = f"{type(e).__name__}: {e}"
            break
        cpu.append(time.process_time() - t0)
        wall.append(time.perf_counter() - w0)
    if "error" not in res:
        f = rep.jump.fit
        res.update(
            t_ls=f.t_ls, t_ep=f.t_ep, k=f.k, sigma_t_ls=nan(f.sigma_t_ls),
            sigma_t_ep=nan(f.sigma_t_ep), sigma_k=nan(f.sigma_k), at_bound=list(f.at_bound),
            rms=f.rms, cpu=cpu, wall=wall, stage_times=d.get("stage_times_s"),
            main_peak_error=d.get("main_peak_error"),
        )
    out.append(res)
print(json.dumps(out))
"""


def _env(src: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)
    # each tree keeps its bytecode cache, as an installed copy has it (a caller's
    # PYTHONDONTWRITEBYTECODE would make every cold start compile chute's ~40 modules again)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.setdefault("NUMBA_NUM_THREADS", "1")
    return env


def _run_worker(src: Path, jobs: list, repeats: int) -> list:
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(jobs, fh)
    try:
        out = subprocess.run(
            [sys.executable, "-c", WORKER, fh.name, str(repeats)],
            env=_env(src), capture_output=True, text=True, check=True,
        )  # fmt: skip
    finally:
        os.unlink(fh.name)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _timed(cmd: list[str], env: dict) -> tuple[float, float]:
    """Wall time and CPU time (user + sys of the child) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _old_tree(given: str | None, commit: str = OLD_COMMIT) -> tuple[Path, Path | None]:
    if given:
        return Path(given), None
    tmp = Path(tempfile.mkdtemp(prefix="chute-old-"))
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tmp / "tree"), commit],
        check=True, capture_output=True,
    )  # fmt: skip
    return tmp / "tree" / "src", tmp


# the web upload, in a subprocess with the new code first on sys.path
WEB_WORKER = r"""
import json, sys, time
from pathlib import Path
from starlette.testclient import TestClient
from chute.web.app import create_app

d = Path(sys.argv[1])
files = {"track": ("TRACK.CSV", (d / "TRACK.CSV").read_bytes(), "text/csv"),
         "sensor": ("SENSOR.CSV", (d / "SENSOR.CSV").read_bytes(), "text/csv")}
data = json.loads(sys.argv[2])
client = TestClient(create_app(), base_url="http://127.0.0.1")
t0, w0 = time.process_time(), time.perf_counter()
r = client.post("/api/flysight", files=files, data=data)
first = (time.process_time() - t0, time.perf_counter() - w0)
assert r.status_code == 200, r.text
cpu, wall = [], []
for _ in range(5):
    t0, w0 = time.process_time(), time.perf_counter()
    r = client.post("/api/flysight", files=files, data=data)
    cpu.append(time.process_time() - t0)
    wall.append(time.perf_counter() - w0)
    assert r.status_code == 200, r.text
print(json.dumps({"first": first, "cpu": cpu, "wall": wall}))
"""


def _synth(folder: Path, n: int, seed: int, src: Path) -> None:
    if (folder / f"jump_{n - 1:03d}" / "TRACK.CSV").exists():
        return
    subprocess.run(
        [sys.executable, "-m", "chute.cli.main", "synth", "--flysight", str(folder), "--n", str(n),
         "--seed", str(seed)],
        env=_env(src), check=True, capture_output=True,
    )  # fmt: skip


def _shared_jobs() -> list[dict]:
    jobs = []
    for base in (ROOT / "tests" / "data" / "flysight", SHARED):
        fs2 = base / "ssscoring-fs2"
        if (fs2 / "TRACK.CSV").exists():
            jobs.append(
                {"track": str(fs2 / "TRACK.CSV"), "sensor": str(fs2 / "SENSOR.CSV"),
                 "options": FS2_OPTIONS}
            )  # fmt: skip
        for sub in ("ssscoring-fs1", "basd-tracking-2018"):
            for p in sorted((base / sub).glob("*")):
                if p.suffix.lower() == ".csv":
                    jobs.append({"track": str(p)})
    return jobs


def _synth_jobs(folder: Path, n: int) -> list[dict]:
    jobs = []
    for i in range(n):
        d = folder / f"jump_{i:03d}"
        cfg = json.loads((d / "truth.json").read_text())["config"]
        opts = {"weight": f"{cfg['weight']} N", "sigma0": f"{cfg['sigma0']} m^2"}
        opts["sigma_f"] = f"{cfg['sigma_f']} m^2"
        jobs.append(
            {"track": str(d / "TRACK.CSV"), "sensor": str(d / "SENSOR.CSV"), "options": opts}
        )
    return jobs


def _agreement(old: list, new: list) -> dict:
    rows, worst = [], {"t_ls": 0.0, "t_ep": 0.0, "k": 0.0}
    both_failed = only_one_failed = 0
    for a, b in zip(old, new, strict=True):
        if "error" in a or "error" in b:
            both_failed += ("error" in a) and ("error" in b)
            only_one_failed += ("error" in a) != ("error" in b)
            continue
        row = {"file": a["file"], "same_at_bound": a["at_bound"] == b["at_bound"]}
        for p in worst:
            row[f"{p}_diff"] = b[p] - a[p]
            sig = [s for s in (a[f"sigma_{p}"], b[f"sigma_{p}"]) if s is not None]
            if sig:
                z = abs(b[p] - a[p]) / max(sig)
                row[f"{p}_in_sigma"] = z
                worst[p] = max(worst[p], z)
            else:
                row[f"{p}_rel_diff"] = abs(b[p] - a[p]) / max(abs(a[p]), 1e-12)
        rows.append(row)

    def q(key):
        v = sorted(r[key] for r in rows if key in r)
        return {"median": statistics.median(v), "max": max(v), "n": len(v)} if v else None

    return {
        "n_compared": len(rows),
        "n_failed_both": both_failed,
        "n_failed_one_only": only_one_failed,
        "n_at_bound_differs": sum(not r["same_at_bound"] for r in rows),
        "t_ls_in_sigma": q("t_ls_in_sigma"),
        "t_ep_in_sigma": q("t_ep_in_sigma"),
        "k_in_sigma": q("k_in_sigma"),
        "rows": rows,
    }


def _median(xs):
    return statistics.median(xs) if xs else None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--old-src", help="src folder of today's code (default: check out ce2abe7)")
    ap.add_argument("--n-synth", type=int, default=50)
    ap.add_argument("--n-population", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--synth-dir", default=None, help="reuse this folder of synthetic jumps")
    ap.add_argument("--skip", nargs="*", default=[], help="sections to skip")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "flysight.json"))
    ap.add_argument("--agreement-from", help="take the agreement section from this earlier JSON")
    ap.add_argument("--sections-from", help="copy the skipped sections from this earlier JSON")
    ap.add_argument("--seq-old-src", help=f"src folder of the code before {SEQ_OLD_COMMIT}'s")
    ap.add_argument("--seq-old-repeats", type=int, default=2)
    a = ap.parse_args(argv)
    new_src = ROOT / "src"
    old_src, tmp = _old_tree(a.old_src)
    synth = Path(a.synth_dir) if a.synth_dir else Path(tempfile.mkdtemp(prefix="chute-fs-synth-"))
    n_synth_dir = max(a.n_synth, a.n_population)
    if not {"agreement", "population"} <= set(a.skip):  # the synthetic jumps they read
        _synth(synth, n_synth_dir, 2000, new_src)
    result: dict = {
        "machine": {"cpus": os.cpu_count(), "load_avg_at_start": list(os.getloadavg())},
        "old_commit": OLD_COMMIT,
        "note": "CPU times are process_time (in-process) or getrusage of the children; wall "
        "times on a shared, loaded machine are given beside them",
    }
    try:
        fs2 = _shared_jobs()[0]
        if "fit" not in a.skip:
            # warm process: the first run of each version imports and compiles; the median of
            # the next `repeats` runs is the figure
            old = _run_worker(old_src, [fs2], a.repeats + 1)[0]
            new = _run_worker(new_src, [fs2], a.repeats + 1)[0]
            o, n = _median(old["cpu"][1:]), _median(new["cpu"][1:])
            result["fit_one_jump"] = {
                "file": fs2["track"],
                "old_cpu_s_median": o,
                "new_cpu_s_median": n,
                "old_wall_s_median": _median(old["wall"][1:]),
                "new_wall_s_median": _median(new["wall"][1:]),
                "old_first_run_cpu_s": old["cpu"][0],
                "new_first_run_cpu_s": new["cpu"][0],
                "speedup_cpu": o / n,
                "target_cpu_s": 0.3,
                "target_speedup": 30.0,
                "new_stage_times_s": new.get("stage_times"),
            }
            print(json.dumps(result["fit_one_jump"], indent=1), flush=True)
        if "agreement" not in a.skip:
            jobs = _shared_jobs() + _synth_jobs(synth, a.n_synth)
            old = _run_worker(old_src, jobs, 1)
            new = _run_worker(new_src, jobs, 1)
            ag = _agreement(old, new)
            ag["old_cpu_s_total"] = sum(r["cpu"][0] for r in old if "cpu" in r)
            ag["new_cpu_s_total"] = sum(r["cpu"][0] for r in new if "cpu" in r)
            result["agreement"] = ag
            print(json.dumps({k: v for k, v in ag.items() if k != "rows"}, indent=1), flush=True)
        if "population" not in a.skip:
            pop = synth / f"population_{a.n_population}"
            if not pop.exists():  # copies: the folder search does not follow symlinks
                pop.mkdir()
                for i in range(a.n_population):
                    shutil.copytree(synth / f"jump_{i:03d}", pop / f"jump_{i:03d}")
            figs = {}
            for name, src in (("new", new_src), ("old", old_src)):
                cmd = [sys.executable, "-m", "chute.cli.main", "flysight", str(pop), "--workers",
                       "2", "--json"]  # fmt: skip
                wall, cpu = _timed(cmd, _env(src))
                figs[f"{name}_wall_s"], figs[f"{name}_cpu_s"] = wall, cpu
            figs.update(n_jumps=a.n_population, workers=2, target_wall_s=40.0)
            figs["speedup_wall"] = figs["old_wall_s"] / figs["new_wall_s"]
            result["population"] = figs
            print(json.dumps(figs, indent=1), flush=True)
        if "cold" not in a.skip:
            d = Path(fs2["track"]).parent
            fly = [sys.executable, "-m", "chute.cli.main", "flysight", str(d / "TRACK.CSV"),
                   "--sensor", str(d / "SENSOR.CSV"), "--weight", "190 lbf", "--area",
                   "120 ft^2", "--json"]  # fmt: skip
            sim = [sys.executable, "-m", "chute.cli.main", "simulate", "--json"]
            pairs = {
                "flysight_file": (fly, [sys.executable, "-c", "import scipy.optimize"]),
                "simulate_json": (sim, [sys.executable, "-c", "import scipy.integrate"]),
            }
            cold = {}
            for key, (cmd, base) in pairs.items():
                rows = {"new": [], "old": [], "baseline": []}
                for src in (new_src, old_src):  # fill numba's and Python's caches once
                    _timed(cmd, _env(src))
                for _ in range(a.repeats):
                    rows["baseline"].append(_timed(base, _env(new_src)))
                    rows["new"].append(_timed(cmd, _env(new_src)))
                    rows["old"].append(_timed(cmd, _env(old_src)))
                fig = {}
                for who, vals in rows.items():
                    fig[f"{who}_wall_s_median"] = _median([w for w, _ in vals])
                    fig[f"{who}_cpu_s_median"] = _median([c for _, c in vals])
                fig["new_over_baseline_wall"] = (
                    fig["new_wall_s_median"] / fig["baseline_wall_s_median"]
                )
                fig["old_over_baseline_wall"] = (
                    fig["old_wall_s_median"] / fig["baseline_wall_s_median"]
                )
                fig["new_over_baseline_cpu"] = (
                    fig["new_cpu_s_median"] / fig["baseline_cpu_s_median"]
                )
                fig["old_over_baseline_cpu"] = (
                    fig["old_cpu_s_median"] / fig["baseline_cpu_s_median"]
                )
                fig["baseline"] = " ".join(base[1:])
                cold[key] = fig
            cold["caches"] = "numba's disk cache and chute's bytecode filled by a first run"
            cold["flysight_file"]["target_ratio"] = 2.0
            cold["simulate_json"]["target_ratio"] = 1.3
            result["cold_start"] = cold
            print(json.dumps(cold, indent=1), flush=True)
        if "sequence" not in a.skip:
            seq_old_src, seq_tmp = _old_tree(a.seq_old_src, SEQ_OLD_COMMIT)
            try:
                job = {**fs2, "options": {**fs2["options"], "model": "sequence"}}
                old = _run_worker(seq_old_src, [job], a.seq_old_repeats + 1)[0]
            finally:
                if seq_tmp is not None:
                    subprocess.run(
                        ["git", "-C", str(ROOT), "worktree", "remove", "--force",
                         str(seq_tmp / "tree")], check=False, capture_output=True,
                    )  # fmt: skip
                    shutil.rmtree(seq_tmp, ignore_errors=True)
            new = _run_worker(new_src, [job], a.repeats + 1)[0]
            o, n = _median(old["cpu"][1:]), _median(new["cpu"][1:])
            keys = ("t_ls", "t_ep", "k", "sigma_t_ls", "sigma_t_ep", "sigma_k")
            result["sequence"] = {
                "file": fs2["track"],
                "old_commit": SEQ_OLD_COMMIT,
                "old_cpu_s_median": o,
                "new_cpu_s_median": n,
                "old_wall_s_median": _median(old["wall"][1:]),
                "new_wall_s_median": _median(new["wall"][1:]),
                "old_first_run_cpu_s": old["cpu"][0],
                "new_first_run_cpu_s": new["cpu"][0],
                "speedup_cpu": o / n,
                "target_cpu_s": 2.0,
                "new_stage_times_s": new.get("stage_times"),
                "old_fit": {k: old.get(k) for k in keys},
                "new_fit": {k: new.get(k) for k in keys},
                "in_sigma": {
                    k: abs(new[k] - old[k]) / old[f"sigma_{k}"] for k in ("t_ls", "t_ep", "k")
                },
            }
            print(json.dumps(result["sequence"], indent=1), flush=True)
        if "web" not in a.skip:
            d = Path(fs2["track"]).parent
            out = subprocess.run(
                [sys.executable, "-c", WEB_WORKER, str(d), json.dumps(fs2["options"])],
                env=_env(new_src), capture_output=True, text=True, check=True,
            )  # fmt: skip
            w = json.loads(out.stdout.strip().splitlines()[-1])
            result["web_upload"] = {
                "file": fs2["track"],
                "request": "POST /api/flysight (TRACK.CSV + SENSOR.CSV), in-process TestClient",
                "first_cpu_s": w["first"][0],
                "first_wall_s": w["first"][1],
                "cpu_s_median": _median(w["cpu"]),
                "wall_s_median": _median(w["wall"]),
                "n": len(w["wall"]),
                "target_wall_s": 1.0,
            }
            print(json.dumps(result["web_upload"], indent=1), flush=True)
    finally:
        if tmp is not None:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tmp / "tree")],
                check=False, capture_output=True,
            )  # fmt: skip
            shutil.rmtree(tmp, ignore_errors=True)
    if a.sections_from:
        earlier = json.loads(Path(a.sections_from).read_text())
        for name in a.skip:
            key = SECTIONS.get(name)
            if key in earlier and key not in result:
                result[key] = earlier[key]
                # a section copied before keeps its own provenance
                result[key].setdefault("from", f"an earlier run of this script ({a.sections_from})")
    if a.agreement_from:
        result["agreement"] = json.loads(Path(a.agreement_from).read_text())["agreement"]
        result["agreement"]["from"] = "an earlier run of this script (same code, same files)"
    result["machine"]["load_avg_at_end"] = list(os.getloadavg())
    Path(a.out).write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
