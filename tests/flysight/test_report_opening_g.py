"""Issue 21 item 4: the one opening g in the plot, the web jump tab and compare."""

from __future__ import annotations

from pathlib import Path

import pytest

from chute import api

DATA = Path(__file__).resolve().parents[1] / "data" / "flysight"
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "track, words",
    [
        (DATA / "ssscoring-fs2" / "TRACK.CSV", "IMU |f| 0.25 s mean peak"),
        (DATA / "ssscoring-fs1" / "test-data-01.CSV", "GNSS |dV/dt - g| peak"),
    ],
)
def test_plot_marks_opening_g(track, words):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = api.flysight(track=str(track), compare_models="none")
    d = r.to_dict()
    _, ax_a = r.plot()
    labels = [line.get_label() for line in ax_a.get_lines()]
    want = f"opening g {d['opening_g']:.2f} g ({words}; model {d['model_opening_g']:.2f} g)"
    assert want in labels
    texts = [t.get_text() for t in ax_a.texts]
    assert f"opening g {d['opening_g']:.2f} g" in texts
    plt.close("all")


def test_web_jump_tab_shows_opening_g_with_basis():
    js = (ROOT / "src" / "chute" / "web" / "static" / "js" / "tabs" / "jump.js").read_text()
    assert "d.opening_g" in js and "d.opening_g_basis" in js and "d.model_opening_g" in js
    assert "raw IMU max incl. line-stretch spike" in js and "GNSS −d|V|/dt peak" in js
    assert "smoothed main peak" in js and "model deceleration peak" in js
    assert "model_selection" in js
