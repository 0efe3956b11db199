"""chute.flysight.plausibility: the physical-range checks of a fitted jump."""

from chute.flysight.plausibility import check


def test_plausibility_flags():
    ok = check(k=0.05, r_p=1500, sigma0=20 * 0.0929, t_ep=1.5, canopy_label="Sabre 150",
               sigma_f=28.0)  # fmt: skip
    assert ok.plausible and not ok.failed
    bad = check(k=0.0005, r_p=4.8, sigma0=1.0, t_ep=0.0, canopy_label="Sabre 150", sigma_f=28.0)
    assert not bad.plausible
    assert set(bad.failed) == {"k", "r_p", "t_ep"}
    assert len(bad.notes) == 3
