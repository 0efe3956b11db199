"""chute.flysight.plausibility: the physical-range checks of a fitted jump."""

import pytest

from chute.flysight.plausibility import check


def test_plausibility_flags():
    ok = check(k=0.05, r_p=1500, sigma0=20 * 0.0929, t_ep=1.5, canopy_label="Sabre 150",
               sigma_f=28.0)  # fmt: skip
    assert ok.plausible and not ok.failed
    bad = check(k=0.0005, r_p=4.8, sigma0=1.0, t_ep=0.0, canopy_label="Sabre 150", sigma_f=28.0)
    assert not bad.plausible
    assert set(bad.failed) == {"k", "r_p", "t_ep"}
    assert len(bad.notes) == 3


def test_k_range_is_the_catalog_k_times_and_over_k_factor():
    from chute.catalog import get_canopy
    from chute.flysight.plausibility import K_FACTOR, k_range

    kc = get_canopy("Sabre 150").k
    lo, hi = k_range("Sabre 150", 1.0)
    assert (lo, hi) == pytest.approx((kc / K_FACTOR, kc * K_FACTOR))
    # the range check() states is the same
    pl = check(k=kc, r_p=2000.0, sigma0=None, t_ep=1.0, canopy_label="Sabre 150", sigma_f=1.0)
    assert pl.to_dict()["ranges"]["k"] == pytest.approx([lo, hi])
