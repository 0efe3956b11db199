"""``--model sequence`` on the FS2 sample: today's fit, within its own standard errors."""

from pathlib import Path

import pytest

from chute.flysight.report import analyse_flysight

FS2 = Path(__file__).parents[1] / "data" / "flysight" / "ssscoring-fs2" / "TRACK.CSV"

# Recorded from the code before the compiled whole-opening integrator (commit 7bda5bc, SciPy's
# solve_ivp RK45 per stage), ``analyse_flysight(FS2, model="sequence").jump.fit`` (the SENSOR.CSV
# beside the track picked up, default inputs): value and the fit's reported standard deviation.
REFERENCE = {
    "t_ls": (1726601161.7706516, 0.02805087010009975),  # UTC POSIX [s]
    "t_ep": (0.20854519137725025, 0.13232818826184456),  # [s]
    "k": (0.004828141171543773, 0.0021101564324894568),  # [-]
}


def test_sequence_fit_of_the_fs2_sample_matches_the_reference_within_one_sd():
    rep = analyse_flysight(FS2, model="sequence")
    f = rep.jump.fit
    assert f.model == "sequence" and f.at_bound == ()
    for name, (ref, sd) in REFERENCE.items():
        assert getattr(f, name) == pytest.approx(ref, abs=sd), name
        assert getattr(f, f"{name}_sd") == pytest.approx(sd, rel=0.05), name
    # the report's quantities read from the lazily sampled solution are there
    d = rep.to_dict()
    assert d["model"] == "sequence" and d["a_max_g_model_slider_descent"] > 1.0
