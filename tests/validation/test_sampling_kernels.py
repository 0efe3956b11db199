"""Validation of the dispersion's sampling kernels against independent references.

- normal quantile (AS 241 in numba) against SciPy's ``ndtri`` (Cephes), over the body and both
  tails down to 1e-300;
- every distribution's inverse CDF against ``scipy.stats`` (norm, lognorm, uniform, triang,
  truncnorm) and an empirical sample against its order statistics;
- the fused dispersion kernel against the bare batch solver on the same inputs (it calls the
  same integrator, so the numbers must be identical), and its counts and histograms against
  NumPy on the kept values;
- the floating-point-bit bins: edges, widths and the bin of each value;
- the per-input random streams: any chunking gives the same numbers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats
from scipy.special import ndtri as scipy_ndtri

from chute.core.batch import solve_batch
from chute.studies.dispersion import run as dp
from chute.studies.dispersion.inputs import spec_from_scenario
from chute.studies.dispersion.kernel import MANTISSA_BITS, bin_edges, bin_index, disperse
from chute.studies.dispersion.samples import kernel_args, scenario_arrays, uniforms
from chute.studies.dispersion.sampling_kernel import ndtri, ndtri_many, ppf_many
from chute.studies.dispersion.stats import EXPONENTS, OUTPUTS

SCENARIO = {
    "weight": "normal(205 lbf, 15 lbf)",
    "v_ff": "uniform(150 ft/s, 190 ft/s)",
    "k": "lognormal(0.0786, 0.3)",
    "altitude": "uniform(0 ft, 12000 ft)",
}


def test_ndtri_matches_scipy_to_a_few_ulp():
    rng = np.random.default_rng(0)
    u = np.concatenate(
        [
            rng.random(200_000),
            10.0 ** -rng.uniform(0, 300, 20_000),  # lower tail, both AS 241 tail branches
            1.0 - 10.0 ** -rng.uniform(1, 16, 20_000),  # upper tail
            np.linspace(0.074, 0.076, 1001),  # the seams |p - 1/2| = 0.425
            np.linspace(0.924, 0.926, 1001),
        ]
    )
    got, ref = ndtri_many(u), scipy_ndtri(u)
    nonzero = ref != 0.0
    assert np.max(np.abs(got - ref)[nonzero] / np.abs(ref[nonzero])) < 4e-15
    assert ndtri(0.5) == 0.0
    assert ndtri(0.0) == -math.inf and ndtri(1.0) == math.inf
    assert math.isnan(ndtri(-0.1)) and math.isnan(ndtri(1.1)) and math.isnan(ndtri(math.nan))
    # the parallel path gives the same numbers as the serial one
    assert np.array_equal(ndtri_many(u, parallel=False), got)


@pytest.mark.parametrize(
    "kind, params, ref",
    [
        ("normal", (912.0, 66.7), stats.norm(912.0, 66.7)),
        ("lognormal", (0.0786, 0.3), stats.lognorm(0.3, scale=0.0786)),
        ("uniform", (45.7, 57.9), stats.uniform(45.7, 57.9 - 45.7)),
        ("triangular", (60.0, 75.0, 110.0), stats.triang(15.0 / 50.0, loc=60.0, scale=50.0)),
    ],
)
def test_inverse_cdfs_match_scipy_stats(kind, params, ref):
    u = np.concatenate([np.linspace(1e-9, 1 - 1e-9, 20_001), [1e-300, 0.5, 1 - 2.0**-53]])
    got = ppf_many(kind, params, u)
    np.testing.assert_allclose(got, ref.ppf(u), rtol=1e-13, atol=0)


def test_truncated_normal_matches_scipy_truncnorm():
    mean, sd, lo, hi = 90.0, 12.0, 55.0, 100.0
    ref = stats.truncnorm((lo - mean) / sd, (hi - mean) / sd, loc=mean, scale=sd)
    f_lo, f_hi = stats.norm.cdf([lo, hi], mean, sd)
    u = np.linspace(1e-6, 1 - 1e-6, 5001)
    got = ppf_many("normal", (mean, sd), u, f_lo=f_lo, f_hi=f_hi, lo=lo, hi=hi)
    np.testing.assert_allclose(got, ref.ppf(u), rtol=1e-11)
    assert got.min() >= lo and got.max() <= hi


def test_empirical_sample_is_a_bootstrap_of_its_order_statistics():
    sample = np.sort(np.random.default_rng(3).normal(size=37))
    u = (np.arange(37 * 5) + 0.5) / (37 * 5)  # five numbers in each 1/37 of (0, 1)
    got = ppf_many("empirical", (), u, sample=sample)
    assert np.array_equal(got, np.repeat(sample, 5))
    assert ppf_many("empirical", (), np.array([0.0]), sample=sample)[0] == sample[0]


def test_fused_kernel_gives_the_batch_solvers_numbers():
    # the dispersion's one-pass kernel against solve_batch on the inputs scenario_arrays gives
    n = 30_000
    spec = spec_from_scenario(SCENARIO, n=n, seed=9, limits=["4 g", "5 g"])
    u = uniforms(spec, 0, n)
    x = scenario_arrays(spec, u)
    ref = solve_batch(*(x[k] for k in ("weight", "density", "v0", "sigma0", "sigma_f", "k")))
    ref_d = solve_batch(
        *(x[k] for k in ("weight", "density", "v0", "sigma0", "sigma_f", "k")), distance=True
    )
    ex = EXPONENTS
    got = disperse(
        u, kernel_args(spec), with_distance=True, limits_g=(4.0, 5.0), exponents=ex,
        keep_values=True,
    )  # fmt: skip
    assert np.array_equal(got.status, ref.status)
    ok = ref.status == 0
    assert np.array_equal(got.values[0][ok], ref.a_max_g[ok])
    assert np.array_equal(got.values[1][ok], ref.t_max_s[ok])
    assert np.array_equal(got.values[2][ok], ref.t_f_s[ok])
    np.testing.assert_allclose(got.values[3][ok], (x["t_ep"] + ref.t_f_s)[ok], rtol=1e-15)
    loss = ref_d.distance_m + x["ep_distance"]
    np.testing.assert_allclose(got.values[4][ok], loss[ok], rtol=1e-15)
    a = ref.a_max_g[ok]
    assert list(got.exceed) == [int(np.sum(a > 4.0)), int(np.sum(a > 5.0))]
    assert got.ep_known == int(ok.sum())
    assert got.ep_peak == int(np.sum(x["ep_g"][ok] > a))
    assert list(got.status_counts) == [int(np.sum(ref.status == s)) for s in range(4)]


def test_fused_histograms_count_every_value_in_its_bin():
    n = 20_000
    spec = spec_from_scenario(SCENARIO, n=n, seed=4)
    u = uniforms(spec, 0, n)
    ex = EXPONENTS
    kept = disperse(
        u, kernel_args(spec), with_distance=True, limits_g=(), exponents=ex, keep_values=True
    )
    for parallel in (True, False):
        binned = disperse(
            u, kernel_args(spec), with_distance=True, limits_g=(), exponents=ex,
            keep_values=False, parallel=parallel,
        )  # fmt: skip
        for j, (e_lo, e_hi) in enumerate(ex):
            v = kept.values[j][kept.status == 0]
            edges = bin_edges(e_lo, e_hi)
            ref = np.bincount(np.searchsorted(edges, v, side="right"), minlength=edges.size + 1)
            first, counts = binned.hist[j]
            full = np.zeros(edges.size + 1, dtype=np.int64)
            full[first : first + counts.size] = counts
            assert np.array_equal(full, ref), OUTPUTS[j]
            assert binned.extremes[j][0] == v.min() and binned.extremes[j][1] == v.max()


def test_bit_bins_are_ordered_and_narrow():
    edges = bin_edges(-3, 3)
    assert edges[0] == 0.125 and edges[-1] == 8.0 and edges.size == 6 * 2**MANTISSA_BITS + 1
    widths = np.diff(edges) / edges[:-1]
    assert np.all(widths > 0) and widths.max() == 2.0**-MANTISSA_BITS
    nb = edges.size - 1
    for v in (0.125, 0.3, 1.0, 7.999, np.nextafter(0.125, 0)):
        j = bin_index(v, -3, nb)
        assert j == np.searchsorted(edges, v, side="right")
    assert bin_index(-1.0, -3, nb) == 0 and bin_index(0.0, -3, nb) == 0
    assert bin_index(8.0, -3, nb) == nb + 1 and bin_index(1e300, -3, nb) == nb + 1


@pytest.mark.parametrize("correlated", [False, True])
def test_streams_give_the_same_numbers_whatever_the_chunking(correlated):
    rc = ["weight,v_ff=0.6"] if correlated else None
    spec = spec_from_scenario(SCENARIO, n=50_000, seed=11, rank_correlation=rc)
    whole = uniforms(spec, 0, spec.n)
    for cuts in ([0, 1, 4095, 4097, 20_000, 50_000], [0, 25_000, 50_000]):
        parts = [uniforms(spec, a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
        assert np.array_equal(np.concatenate(parts, axis=1), whole)
    assert np.array_equal(uniforms(spec, 100, 30_000, parallel=False), whole[:, 100:30_000])
    # independent inputs: the streams are uniform and uncorrelated
    if not correlated:
        for row in whole:
            assert stats.kstest(row, "uniform").pvalue > 1e-3
        assert abs(np.corrcoef(whole)[0, 1]) < 0.02


def test_dispersion_is_identical_with_one_and_many_chunks():
    spec = spec_from_scenario(SCENARIO, n=30_000, seed=2, limits=["5 g"])
    a = dp.run_dispersion(spec, chunk_size=30_000, sensitivity_n=0, human_n=0).to_dict()
    b = dp.run_dispersion(spec, chunk_size=7_777, sensitivity_n=0, human_n=0).to_dict()
    a.pop("seconds"), b.pop("seconds")
    assert a == b
