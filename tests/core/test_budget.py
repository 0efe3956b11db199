"""Every solve is bounded in time (issue 17): the envelope refuses far-out weights and
densities, a single solve has a wall-clock budget, and the batch solver flags out-of-envelope
designs and booleans as invalid input."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

from chute import api, budget
from chute.core.batch import STATUS_INVALID, STATUS_OK, solve_batch
from chute.core.solve import IPMParameters, solve_ipm
from chute.errors import InputError, ModelError


@pytest.mark.parametrize("weight", ["1e-12 N", "1e-15 N", "0.5 N"])
def test_envelope_refuses_far_out_weights_at_once(weight):
    t = time.monotonic()
    with pytest.raises(InputError) as e:
        api.simulate(weight=weight)
    assert e.value.field == "weight" and "impossible" in e.value.message
    assert time.monotonic() - t < 0.5


def test_envelope_refuses_a_vacuum():
    with pytest.raises(InputError) as e:
        api.simulate(density="1e-300 kg/m^3")
    assert e.value.field == "density"


def test_cli_weight_1e15_ends_fast_with_exit_2():
    t = time.monotonic()
    r = subprocess.run(
        [sys.executable, "-m", "chute.cli.main", "simulate", "--weight", "1e-15 N"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert r.returncode == 2 and "--weight" in r.stderr and "Traceback" not in r.stderr
    assert time.monotonic() - t < 10  # interpreter start included (~1-2 s here)


def test_single_solve_stops_at_its_deadline():
    # a 1.5 N payload under a 150 ft^2 canopy takes thousands of steps (seconds)
    p = IPMParameters(1.5, 1.1, 50.0, 0.08, 2.0, 20.0)
    t = time.monotonic()
    with pytest.raises(ModelError, match="time limit"):
        solve_ipm(p, deadline=time.monotonic() + 0.05)
    assert time.monotonic() - t < 0.5


def test_far_out_design_ends_within_the_budget():
    t = time.monotonic()
    with pytest.raises(ModelError, match="time limit|step limit"):
        api.simulate(sigma_f="1e5 m^2")
    assert time.monotonic() - t < budget.SOLVE_SECONDS + 1.0


def test_overall_deadline_caps_the_solve_budget():
    with budget.limit(0.01):
        time.sleep(0.02)
        assert budget.solve_deadline() < time.monotonic()
        with pytest.raises(budget.Expired):
            budget.check()
    budget.check()  # outside the block: no deadline


def test_batch_flags_out_of_envelope_designs_and_bools_invalid():
    r = solve_batch(
        [800.0] * 5,
        [1e-300, 1.1, 1.1, 1.1, 1.1],
        [40.0, 1e6, 40.0, 40.0, 40.0],
        2.0,
        20.0,
        [0.08, 0.08, 1e12, 0.08, 0.08],
    )
    assert list(r.status) == [STATUS_INVALID] * 3 + [STATUS_OK] * 2
    assert np.isnan(r.a_max_g[:3]).all()
    assert solve_batch(800.0, 1.1, 40.0, 2.0, 20.0, True).status == STATUS_INVALID
    assert (solve_batch(800.0, 1.1, 40.0, 2.0, 20.0, np.array([True, False])).status == 2).all()
