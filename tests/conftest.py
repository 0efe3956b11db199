"""Shared fixtures: the paper's reference deployment in SI (from the catalog, not hard-coded)."""

import pytest

from chute.catalog import get_canopy, reference_scenario
from chute.core.inputs import v0_from_early_pressurization
from chute.core.solve import IPMParameters


@pytest.fixture(scope="session")
def reference_params() -> IPMParameters:
    """Sabre 150 reference deployment (paper, Size Scaling), v0 from Eq. 8."""
    ref = reference_scenario()
    can = get_canopy(ref.canopy)
    v0 = v0_from_early_pressurization(ref.v_ff, ref.t_ep, ref.sigma0, ref.weight, ref.density)
    return IPMParameters(ref.weight, ref.density, v0, can.k, ref.sigma0, can.sigma_f_m2)


@pytest.fixture(scope="session")
def reference_deployment() -> dict:
    """The reference deployment as SI keywords: weight, density, v_ff, sigma0, sigma_f."""
    ref = reference_scenario()
    can = get_canopy(ref.canopy)
    return dict(
        weight=ref.weight,
        density=ref.density,
        v_ff=ref.v_ff,
        sigma0=ref.sigma0,
        sigma_f=can.sigma_f_m2,
    )


@pytest.fixture(autouse=True)
def _small_human_subsample(monkeypatch):
    """Dispersion runs in tests compute the human metrics on 8 samples unless a test asks for
    more (the default 500 costs ~5 s a run); tests/studies/test_dispersion_human.py checks the block."""
    import inspect

    import chute.studies.dispersion.human as dh
    from chute import api

    monkeypatch.setattr(dh, "HUMAN_N", 8)
    # chute.api.dispersion's default (the CLI's and the web's): the same 8
    monkeypatch.setitem(inspect.unwrap(api.dispersion).__kwdefaults__, "human_n", 8)
