"""The JSON of the README's examples (and of every command's default), for a before/after diff.

    python scripts/readme_json.py OUT_DIR      # one NAME.json a command; timings removed

Run it on two checkouts and ``diff -r`` the folders: a refactoring must leave every file
identical (new keys aside). Timing keys (``stage_times_s``, ``elapsed*``, ``*_per_s`` ...) are dropped
because they differ from run to run (:data:`TIMING`).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FS2 = ROOT / "tests/data/flysight/ssscoring-fs2"
FS1 = ROOT / "tests/data/flysight/ssscoring-fs1"

#: name -> the command line after ``chute`` (run in a scratch folder; {fs2}, {fs1} expand)
COMMANDS = {
    "simulate_default": "simulate --json",
    "simulate_imperial": 'simulate --weight "205 lbf" --altitude "4000 ft" --v-ff "176 ft/s" '
    '--t-ep "1.18 s" --sigma0 "20 ft^2" --sigma-f "375 ft^2" --k 0.0786 --json',
    "simulate_si": 'simulate --weight "93 kg" --density "1.1 kg/m^3" --v0 "38 m/s" --k 0.1 '
    '--sigma0 "1.9 m^2" --sigma-f "30 m^2" --json',
    "simulate_area": 'simulate --weight "100 kg" --altitude "3000 m" --v-ff "55 m/s" '
    '--area "170 ft^2" --json',
    "simulate_sequence": 'simulate --model sequence --path-angle "60 deg" --glide-ratio 2.8 --json',
    "v0": 'v0 --v-ff "176 ft/s" --t-ep "1.18 s" --sigma0 "20 ft^2" --weight "205 lbf" '
    '--altitude "4000 ft" --json',
    "canopies": "canopies --json",
    "synth_ref": "synth ref.csv --seed 1 --json",
    "synth_j1": 'synth j1.csv --t-ep "0.9 s" --seed 2 --json',
    "fit": 'fit ref.csv --predict j1.csv --weight "205 lbf" --altitude "4000 ft" '
    '--v-ff "176 ft/s" --canopy "Sabre 150" --json',
    "flysight_fs2": 'flysight {fs2}/TRACK.CSV --weight "190 lbf" --area "120 ft^2" --json',
    "flysight_fs2_plain": "flysight {fs2}/TRACK.CSV --json",
    "flysight_fs1": "flysight {fs1}/R2_11-00-34.csv --json",
    "flysight_folder": "flysight {fs1} --reference {fs1}/R2_11-00-34.csv --json",
    "synth_flysight": "synth --flysight SYN --n 3 --seed 1 --json",
    "dispersion": 'dispersion --weight "normal(205 lbf, 15 lbf)" --v-ff "uniform(150 ft/s, '
    '190 ft/s)" --k "lognormal(0.0786, 0.3)" --n 20000 --seed 1 --limit "5 g" --limit "6 g" '
    "--human-n 50 --sensitivity-n 256 --json",
    "design_p99": 'design --weight "normal(205 lbf, 15 lbf)" --k "lognormal(0.0786, 0.3)" '
    '--vary v_ff --range "120 ft/s,220 ft/s" --target "p99(a_max) <= 5 g" --n 5000 --json',
    "design_slider": 'design --vary slider_mass --range "0.5 lb,5 lb" --slider-mass-ref "1 lb" '
    '--target "a_max <= 4 g" --json',
    "compare": "compare --json",
    "size_scaling": "size-scaling --sigma 0.89 --json",
    "k_scaling": "k-scaling --k2 0.1 --json",
    "scaling": "scaling --n 300 --json",
    "universal": "universal --r-p 1e3,1e4 --z0 1 --sigma-ratio 15 --json",
    "sweep": "sweep --n 200 --seed 1 --output s.csv",
}

#: the keys that hold a run's timing (dropped): stage_times_s, stage_wall_times_s, elapsed_s,
#: designs_per_s, ... (not time_above_3g_s or main_peak_time_error_s, which are results)
TIMING = re.compile(r"^(stage_times|stage_wall_times|stage_cpu|elapsed|wall|cpu)|_per_s$|seconds$")


def _strip(value):
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if not TIMING.search(k)}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def main(out: str) -> int:
    out_dir = Path(out).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp())
    env = {**os.environ, "COLUMNS": "100"}
    for name, line in COMMANDS.items():
        cmd = "chute " + line.format(fs2=FS2, fs1=FS1)
        run = subprocess.run(cmd, shell=True, cwd=scratch, capture_output=True, text=True, env=env)
        try:
            text = json.dumps(_strip(json.loads(run.stdout)), indent=1, sort_keys=False)
            text = text.replace(str(ROOT), "<root>").replace(str(scratch), "<scratch>")
        except json.JSONDecodeError:
            text = f"exit {run.returncode}\n{run.stdout}\n{run.stderr}"
        (out_dir / f"{name}.json").write_text(text + "\n")
        print(f"{name}: exit {run.returncode}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
