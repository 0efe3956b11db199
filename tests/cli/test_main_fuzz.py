"""Fuzz tests (issue 9, item 7): hostile option strings for every subcommand and mutated input
files (riser CSV, sweep files, sweep TOML; the FlySight files are fuzzed with the FlySight code).

Each run goes through ``chute.cli.main.main`` in-process and must end within :data:`TIME_BOUND`
with exit status 0, 1 or 2, no traceback (nor the CLI's last-resort "internal error" line), a
valid JSON document (no NaN/Infinity tokens) where ``--json`` was given and the run succeeded,
and no file at the output target when it failed. Example counts (``N_*``) are kept small per
strategy so that the suite stays fast; the total is reported by the ``fuzz_count`` fixture.
"""

from __future__ import annotations

import contextlib
import io
import json
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from chute.cli.main import main

#: Longest a single run may take [s] (the solvers' step limits keep real runs far below it).
TIME_BOUND = 30.0
FUZZ = settings(
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)
COUNT = {"runs": 0}

# -- value strategies --------------------------------------------------------------------------

_SPECIAL = [
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1e999",
    "nan",
    "inf",
    "-inf",
    "2**1024",
    "9**9**9",
    "1/0",
    "0.5",
    "39",
    "205",
    "1e5",
    "1_000",
    "١٢٣",
    "0x10",
    "(",
]
NUMBER = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).map(str),
    st.sampled_from(_SPECIAL),
)
UNIT = st.sampled_from(
    [
        "",
        " m/s",
        " ft/s",
        " mph",
        " N",
        " lbf",
        " lb",
        " kg",
        " g",
        " m^2",
        " ft^2",
        " kg/m^3",
        " slug/ft^3",
        " ft",
        " m",
        " km",
        " s",
        " ms",
        " K",
        " delta_degC",
        " degC",
        " Hz",
        " m/s^2",
        " m^2/s",
        " furlong",
        " parsec/fortnight",
        " \N{GRINNING FACE}",
        "m",
        " dimensionless",
        " %",
    ]
)
QUANTITY = st.builds(lambda n, u: n + u, NUMBER, UNIT)
#: plausible values (so that many runs get past parsing and exercise the solvers)
PLAUSIBLE = st.builds(
    lambda x, u: f"{x:.4g}{u}",
    st.floats(1e-3, 2e3),
    st.sampled_from([" m/s", " lbf", " kg", " m^2", " ft^2", " kg/m^3", " ft", " s", " Hz", ""]),
)
VALUE = st.one_of(
    QUANTITY,
    PLAUSIBLE,
    PLAUSIBLE,
    st.builds(lambda a, b: f"{a},{b}", QUANTITY, QUANTITY),
    st.text(max_size=24),
    st.just(""),
)
SMALL_INT = st.one_of(st.integers(-3, 60).map(str), VALUE)

SCENARIO = [
    "--canopy",
    "--weight",
    "--mass",
    "--gravity",
    "--density",
    "--altitude",
    "--temperature-offset",
    "--v0",
    "--v-ff",
    "--t-ep",
    "--k",
    "--sigma0",
    "--sigma-f",
    "--dsigma0",
    "--area",
    "--cd-final",
    "--slider-area",
    "--sigma0-factor",
]
CANOPY = st.one_of(st.sampled_from(["Sabre 150", "Sabre 120", "nonesuch"]), st.text(max_size=8))


#: option -> units of its dimension (for values of the right kind, magnitudes 1e-4..1e6)
TYPED = {
    "--weight": [" lbf", " N", " kg", " lb"],
    "--mass": [" kg", " lb", " slug"],
    "--gravity": [" m/s^2", " ft/s^2"],
    "--density": [" kg/m^3", " slug/ft^3"],
    "--altitude": [" ft", " m", " km"],
    "--temperature-offset": [" K", " delta_degC"],
    "--v0": [" m/s", " ft/s", " mph"],
    "--v-ff": [" m/s", " ft/s"],
    "--t-ep": [" s", " ms"],
    "--k": [""],
    "--sigma0": [" m^2", " ft^2"],
    "--sigma-f": [" m^2", " ft^2"],
    "--dsigma0": [" m^2/s"],
    "--area": [" ft^2", " m^2"],
    "--cd-final": [""],
    "--slider-area": [" m^2", " ft^2"],
    "--sigma0-factor": [""],
    "--payload-mass": [" kg", " lb"],
    "--line-frequency": [" Hz"],
    "--rate": [" Hz", " kHz"],
    "--noise": [" N", " lbf"],
    "--f-n": [" Hz"],
    "--zeta": [""],
}


def typed(name):
    """Values of the right dimension for option ``name`` (else :data:`VALUE`)."""
    if name not in TYPED:
        return VALUE
    mag = st.one_of(st.floats(-4, 6).map(lambda e: 10.0**e), st.floats(0.05, 500))
    right = st.builds(lambda x, u: f"{x:.5g}{u}", mag, st.sampled_from(TYPED[name]))
    return st.one_of(right, right, right, right, right, VALUE)


def options(names, values=None, max_size=4):
    """Up to ``max_size`` distinct options of ``names`` with fuzzed values, as argv items
    (``values``: one strategy for all, default :func:`typed` per option)."""
    pair = st.sampled_from(names).flatmap(
        lambda n: st.tuples(st.just(n), values if values is not None else typed(n))
    )
    return st.lists(pair, max_size=max_size, unique_by=lambda x: x[0]).map(
        lambda pairs: [f"{k}={v}" for k, v in pairs]
    )


def scenario(include_v0=True, max_size=4):
    names = [n for n in SCENARIO if n != "--canopy" and (include_v0 or n != "--v0")]
    canopy = st.one_of(st.none(), st.none(), st.none(), CANOPY)
    return st.tuples(options(names, None, max_size), canopy).map(
        lambda t: t[0] + ([f"--canopy={t[1]}"] if t[1] is not None else [])
    )


# -- the checks --------------------------------------------------------------------------------


def _no_constants(name):
    raise ValueError(f"non-standard JSON token {name}")


def check_run(argv, targets=(), json_out=False):
    """Run ``chute ARGV`` in-process and check the invariants; returns (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    for t in targets:
        Path(t).unlink(missing_ok=True)
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    elapsed = time.perf_counter() - t0
    COUNT["runs"] += 1
    COUNT[rc] = COUNT.get(rc, 0) + 1
    o, e = out.getvalue(), err.getvalue()
    context = f"argv={argv!r} rc={rc} stderr={e[-600:]!r}"
    assert elapsed < TIME_BOUND, context
    assert rc in (0, 1, 2), context
    assert "Traceback" not in e and "internal error" not in e, context
    if rc != 0:
        assert e.strip(), context  # a failure says why
        for t in targets:
            assert not Path(t).exists(), context
    elif json_out:
        json.loads(o, parse_constant=_no_constants)
    return rc, o, e


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def reference_csv(work):
    path = work / "ref.csv"
    assert main(["synth", str(path), "--rate", "200 Hz", "--seed", "2"]) == 0
    return path


@pytest.fixture(scope="module")
def sweep_csv(work):
    path = work / "sweep.csv"
    assert main(["sweep", "--n", "60", "--seed", "1", "--output", str(path), "--no-progress"]) == 0
    return path


@pytest.fixture(scope="module", autouse=True)
def fuzz_count():
    """Print how many runs the fuzz tests made (for the issue's closing note)."""
    COUNT["runs"] = 0
    yield COUNT
    codes = {k: v for k, v in COUNT.items() if k != "runs"}
    print(f"\nfuzz runs: {COUNT['runs']} (CLI exit statuses {codes})")


# -- option strings, per subcommand ------------------------------------------------------------


@pytest.mark.slow
@settings(FUZZ, max_examples=300)
@given(opts=scenario(), as_json=st.booleans(), csv=st.booleans())
def test_fuzz_simulate(work, opts, as_json, csv):
    target = work / "sim.csv"
    argv = ["simulate", *opts] + (["--json"] if as_json else []) + ([f"--csv={target}"] * csv)
    rc, _, _ = check_run(argv, [target] if csv else [], as_json)
    if rc == 0 and csv:
        assert target.exists()


_IN_RANGE = {  # option -> (unit, log10 of the possible range of chute.core.envelope, widened)
    "--weight": ("N", -1.0, 7.5),
    "--density": ("kg/m^3", -6.0, 0.5),
    "--v0": ("m/s", -1.0, 2.6),
    "--k": ("", -7.0, 3.2),
    "--sigma0": ("m^2", -3.0, 4.2),
    "--sigma-f": ("m^2", -1.0, 5.2),
}


@pytest.mark.slow
@settings(FUZZ, max_examples=80)
@given(
    values=st.tuples(*(st.floats(lo, hi) for _, lo, hi in _IN_RANGE.values())),
)
def test_fuzz_simulate_dimensional_values_reach_the_solver(values):
    # every option of the right dimension, magnitudes over and beyond the envelope: each run is
    # refused (2), solved (0) or stopped by a bound (1), never hangs
    argv = ["simulate", "--json"]
    for (opt, (unit, _, _)), e in zip(_IN_RANGE.items(), values, strict=True):
        argv.append(f"--{opt.lstrip('-')}={10.0**e:.6g} {unit}".rstrip())
    check_run(argv, (), True)


@pytest.mark.slow
@settings(FUZZ, max_examples=200)
@given(
    opts=options(
        ["--v-ff", "--t-ep", "--sigma0", "--weight", "--mass", "--density", "--altitude"], None, 7
    ),
    as_json=st.booleans(),
)
def test_fuzz_v0(opts, as_json):
    check_run(["v0", *opts] + (["--json"] if as_json else []), (), as_json)


_GRID = st.one_of(
    st.lists(
        st.tuples(
            st.sampled_from(["weight", "density", "v0", "sigma0", "sigma_f", "k", "mass"]),
            st.one_of(st.integers(-1, 4).map(str), st.sampled_from(["", "x", "1e3", "2.5"])),
        ),
        min_size=1,
        max_size=3,
    ).map(lambda items: ",".join(f"{k}={v}" for k, v in items)),
    st.text(max_size=12),
)
_SWEEP_RANGES = ["--weight", "--density", "--v0", "--sigma0", "--sigma-f", "--k", "--altitude"]


@settings(FUZZ, max_examples=200)
@given(
    mode=st.one_of(
        st.tuples(st.just("--n"), SMALL_INT), st.tuples(st.just("--grid"), _GRID), st.just(None)
    ),
    ranges=options(_SWEEP_RANGES, None, 3),
    extra=options(["--seed", "--chunk-size", "--log", "--linear"], SMALL_INT, 2),
    ext=st.sampled_from([".csv", ".parquet", ".txt", ""]),
)
def test_fuzz_sweep(work, mode, ranges, extra, ext):
    target = work / f"sweep_out{ext}"
    argv = ["sweep", f"--output={target}", "--no-progress", *ranges, *extra]
    if mode is not None:
        argv.append(f"{mode[0]}={mode[1]}")
    rc, _, _ = check_run(argv, [target], json_out=True)
    assert rc != 0 or target.exists()


@settings(FUZZ, max_examples=200)
@given(
    lists=st.tuples(*(st.one_of(NUMBER, st.lists(NUMBER, max_size=3).map(",".join)),) * 3),
    as_json=st.booleans(),
)
def test_fuzz_universal(lists, as_json):
    r_p, z0, sr = lists
    argv = ["universal", f"--r-p={r_p}", f"--z0={z0}", f"--sigma-ratio={sr}"]
    check_run(argv + (["--json"] if as_json else []), (), as_json)


@settings(FUZZ, max_examples=150)
@given(
    sigma=st.one_of(NUMBER, st.lists(NUMBER, min_size=1, max_size=3).map(",".join)),
    opts=scenario(include_v0=False, max_size=2),
    opening=st.sampled_from(["nominal", "instant", "both", "x"]),
)
def test_fuzz_size_scaling(sigma, opts, opening):
    check_run(
        ["size-scaling", f"--sigma={sigma}", f"--opening={opening}", "--json", *opts], (), True
    )


@settings(FUZZ, max_examples=150)
@given(
    opts=options(
        ["--a-max-g", "--t-max", "--k2", "--density2", "--altitude2", "--k", "--weight"], VALUE, 4
    ),
    power_only=st.booleans(),
)
def test_fuzz_k_scaling(opts, power_only):
    argv = ["k-scaling", "--json", *opts] + (["--no-simulation"] if power_only else [])
    check_run(argv, (), True)


@settings(FUZZ, max_examples=100)
@given(n=SMALL_INT, seed=SMALL_INT, all_peaks=st.booleans())
def test_fuzz_scaling_options(n, seed, all_peaks):
    argv = ["scaling", f"--n={n}", f"--seed={seed}", "--json"] + (["--all-peaks"] * all_peaks)
    check_run(argv, (), True)


_SYNTH = [
    "--rate",
    "--noise",
    "--f-n",
    "--zeta",
    "--fluctuation",
    "--snatch",
    "--payload-mass",
    "--seed",
    "--switch-delay",
    "--units",
]


@pytest.mark.slow
@settings(FUZZ, max_examples=150)
@given(
    opts=options(_SYNTH, VALUE, 3),
    scen=scenario(include_v0=False, max_size=2),
    switch=st.booleans(),
)
def test_fuzz_synth(work, opts, scen, switch):
    target = work / "synth_out.csv"
    truth = work / "synth_out.truth.json"
    argv = ["synth", str(target), "--json", *opts, *scen] + (["--hand-switch"] * switch)
    rc, _, _ = check_run(argv, [target, truth], True)
    assert rc != 0 or (target.exists() and truth.exists())


@settings(FUZZ, max_examples=60)
@given(
    opts=options(
        ["--payload-mass", "--line-frequency", "--k", "--v-ff", "--weight", "--sigma0"], None, 2
    ),
    source=st.sampled_from(["auto", "peak", "switch", "bogus"]),
)
def test_fuzz_fit_options(reference_csv, opts, source):
    argv = ["fit", str(reference_csv), "--json", f"--stage-source={source}", *opts]
    check_run(argv, (), True)


@settings(FUZZ, max_examples=20)
@given(as_json=st.booleans(), junk=st.lists(st.text(max_size=6), max_size=2))
def test_fuzz_canopies_and_unknown_words(as_json, junk):
    check_run(["canopies", *(["--json"] if as_json else [])], (), as_json)
    check_run(["simulate", *junk])


# -- mutated input files -----------------------------------------------------------------------


@st.composite
def mutated(draw, data: bytes):
    """``data`` truncated, with bytes flipped, lines duplicated, swapped or dropped, the header
    replaced, NaN rows or non-monotonic times inserted (a few of these at once)."""
    lines = data.split(b"\n")
    for _ in range(draw(st.integers(1, 3))):
        op = draw(
            st.sampled_from(["trunc", "flip", "dup", "swap", "drop", "header", "nan", "junk"])
        )
        i = draw(st.integers(0, max(0, len(lines) - 1)))
        j = draw(st.integers(0, max(0, len(lines) - 1)))
        if op == "trunc":
            blob = b"\n".join(lines)
            lines = blob[: draw(st.integers(0, len(blob)))].split(b"\n")
        elif op == "flip" and lines[i]:
            b = bytearray(lines[i])
            k = draw(st.integers(0, len(b) - 1))
            b[k] = draw(st.integers(0, 255))
            lines[i] = bytes(b)
        elif op == "dup":
            lines.insert(j, lines[i])
        elif op == "swap":
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "drop" and len(lines) > 1:
            del lines[i]
        elif op == "header":
            lines[0] = draw(st.sampled_from([b"", b"a,b,c", b"time [s],F [furlong]", b"\xff\xfe"]))
        elif op == "nan" and lines[i]:
            n = lines[i].count(b",")
            lines[i] = b",".join(
                [draw(st.sampled_from([b"nan", b"inf", b"", b"-1e999"]))] * (n + 1)
            )
        elif op == "junk":
            lines.insert(i, draw(st.binary(max_size=20)))
    return b"\n".join(lines)


@pytest.fixture(scope="module")
def riser_bytes(reference_csv):
    return reference_csv.read_bytes()


@settings(FUZZ, max_examples=300)
@given(data=st.data())
def test_fuzz_riser_csv_reader(work, riser_bytes, data):
    from chute.errors import InputError
    from chute.io.riser import read_riser_csv

    path = work / "mut_riser.csv"
    path.write_bytes(data.draw(mutated(riser_bytes)))
    COUNT["runs"] += 1
    try:
        rec = read_riser_csv(path)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    assert len(rec.t) >= 2 and (rec.t[1:] > rec.t[:-1]).all()


@settings(FUZZ, max_examples=30)
@given(data=st.data())
def test_fuzz_riser_csv_fit(work, riser_bytes, data):
    path = work / "mut_fit.csv"
    path.write_bytes(data.draw(mutated(riser_bytes)))
    check_run(["fit", str(path), "--json"], (), True)


@settings(FUZZ, max_examples=200)
@given(data=st.data(), ext=st.sampled_from([".csv", ".parquet"]))
def test_fuzz_sweep_file_for_scaling(work, sweep_csv, data, ext):
    path = work / f"mut_sweep{ext}"
    path.write_bytes(data.draw(mutated(sweep_csv.read_bytes())))
    check_run(["scaling", f"--input={path}", "--json"], (), True)


_TOML = b"""n = 40
seed = 3
chunk_size = 16
log = ["k"]
linear = ["sigma0"]

[ranges]
weight = ["110 lbf", "315 lbf"]
v0 = ["20 m/s", "60 m/s"]
k = [0.01, 0.5]
altitude = ["0 ft", "15000 ft"]
"""


@settings(FUZZ, max_examples=200)
@given(data=st.data())
def test_fuzz_sweep_config(work, data):
    cfg = work / "mut.toml"
    cfg.write_bytes(data.draw(mutated(_TOML)))
    target = work / "toml_out.csv"
    check_run(["sweep", f"--config={cfg}", f"--output={target}", "--no-progress"], [target], True)
