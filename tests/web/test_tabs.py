"""The web page items of issue 18 in a real browser (headless Chromium, as test_static.py):
an area field on every form, results in the chosen units, the dispersion tab without a dispersed
input, legible plots at 1400 px, no label collisions. With ``CHUTE_DOCS_SCREENSHOTS=1`` the
tests also remake the screenshots in docs/ (serve_*.png)."""

from __future__ import annotations

import os

import pytest

from chute.simulation import simulate
from tests.web.test_static import (  # noqa: F401 - fixtures
    ARTIFACTS,
    FS2,
    PAGE_DEFAULTS,
    browser,
    js_errors,
    load,
    server,
    shown_a_max,
    type_into,
    wait_for,
)

pytestmark = pytest.mark.browser

DOCS = ARTIFACTS.parents[1] / "docs"
LBF = 4.4482216152605


def screenshot(driver, name: str) -> None:
    """Into test-artifacts/browser/, and into docs/ when CHUTE_DOCS_SCREENSHOTS=1."""
    driver.save_screenshot(str(ARTIFACTS / name))
    if os.environ.get("CHUTE_DOCS_SCREENSHOTS") == "1":
        driver.save_screenshot(str(DOCS / name))


@pytest.fixture
def at_1400(browser):  # noqa: F811
    old = browser.get_window_size()
    browser.set_window_size(1400, 1000)
    yield browser
    browser.set_window_size(old["width"], old["height"])


def test_every_form_has_an_area_field(server, browser):  # noqa: F811
    load(browser, server)
    for tab, field in (("explorer", "f-area"), ("dispersion", "dp-area"), ("jump", "fs-area")):
        browser.execute_script(f"document.getElementById('tab-{tab}').click()")
        assert browser.find_element("id", field).is_displayed(), field
    assert browser.find_element("id", "rl-area")
    # the scenario form (explorer, map, classical methods, dispersion): the canopy resized
    browser.execute_script("document.getElementById('tab-explorer').click()")
    type_into(browser, "f-area", "170")
    want = simulate(area="170 ft^2", weight="205 lbf", **PAGE_DEFAULTS)
    assert want.inputs.label == "custom 170 ft^2 scaled from Sabre 150"
    wait_for(lambda: shown_a_max(browser) == f"{want.solution.a_max_g:.4f}", what="resized a_max")
    assert "area=170+ft%5E2" in browser.current_url or "area=170" in browser.current_url
    assert js_errors(browser) == []


def test_the_explorer_plots_are_legible_at_1400_px(server, at_1400):  # noqa: F811
    load(at_1400, server)
    widths = at_1400.execute_script(
        "return [...document.querySelectorAll('#panel-explorer .plots svg.plot')]"
        ".map(s => s.clientWidth)"
    )
    assert len(widths) == 3 and min(widths) >= 400, widths
    screenshot(at_1400, "serve_explorer.png")


def _boxes(driver, selector):
    return driver.execute_script(
        "return [...document.querySelectorAll(arguments[0])].map(e => {"
        "const b = e.getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; })",
        selector,
    )


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _cell_text(driver, selector, i):
    """The text of the i-th match, or None while the table is being redrawn (a stale cell)."""
    from selenium.common.exceptions import StaleElementReferenceException

    try:
        return driver.find_elements("css selector", selector)[i].text or None
    except (StaleElementReferenceException, IndexError):
        return None


def test_classical_methods_force_in_the_chosen_units_and_labels_inside(server, at_1400):  # noqa: F811
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    load(at_1400, server + "?tab=compare")
    wait_for(lambda: at_1400.find_elements("css selector", "#cmp-knacke td"), what="table")
    header = at_1400.find_element("css selector", "#cmp-table tr").text
    assert "force [lbf]" in header
    api = TestClient(create_app(), base_url="http://127.0.0.1").get(
        "/api/compare", params=PAGE_DEFAULTS | {"weight": "205 lbf"}
    )
    knacke = next(m for m in api.json()["methods"] if m["name"] == "knacke")
    shown = float(wait_for(lambda: _cell_text(at_1400, "#cmp-knacke td", 4), what="the cell"))
    assert shown == pytest.approx(knacke["force_n"] / LBF, rel=1e-3)
    # every point label inside the frame, off the legend and off each other
    frame = _boxes(at_1400, "#plot-compare rect")[0]
    legend = _boxes(at_1400, "#plot-compare rect.legend-box")
    labels = _boxes(at_1400, "#plot-compare text.point-label")
    assert labels
    for i, b in enumerate(labels):
        assert frame[0] <= b[0] and b[2] <= frame[2] and frame[1] <= b[1] and b[3] <= frame[3]
        assert not any(_overlap(b, lg) for lg in legend)
        assert not any(_overlap(b, o) for o in labels[i + 1 :])
    at_1400.find_element("css selector", "input[name=units][value=si]").click()
    wait_for(
        lambda: "force [N]" in at_1400.find_element("css selector", "#cmp-table tr").text,
        what="force in N",
    )
    at_1400.find_element("css selector", "input[name=units][value=imperial]").click()
    screenshot(at_1400, "serve_compare.png")
    assert js_errors(at_1400) == []


def test_the_map_colourbar_label_clears_the_scaling_plot(server, at_1400):  # noqa: F811
    load(at_1400, server + "?tab=map")
    wait_for(
        lambda: at_1400.find_element("id", "map-info").get_attribute("data-design"), what="map"
    )
    wait_for(lambda: at_1400.find_elements("css selector", "#plot-scaling circle"), what="plot")
    canvas = _boxes(at_1400, "#map-canvas")[0]
    scaling = _boxes(at_1400, "#plot-scaling text")
    left = min(b[0] for b in scaling)
    assert canvas[2] + 8 <= left  # the colour bar's label is drawn inside the canvas
    screenshot(at_1400, "serve_map.png")


def test_dispersion_says_when_no_input_is_dispersed(server, browser):  # noqa: F811
    load(browser, server + "?tab=dispersion")
    browser.find_element("id", "dp-run").click()
    text = wait_for(lambda: browser.find_element("id", "dp-result").text, what="the notice")
    assert text.startswith("No input is dispersed")
    assert browser.find_element("id", "dp-result").get_attribute("data-p50") is None
    browser.find_element("id", "dp-area").send_keys("normal(170 ft^2, 5 ft^2)")
    browser.find_element("id", "dp-n").send_keys("2000")
    browser.find_element("id", "dp-run").click()
    wait_for(
        lambda: browser.find_element("id", "dp-result").get_attribute("data-p50"),
        timeout=60,
        what="the dispersion of the area",
    )
    assert "altitude loss [ft]" in browser.find_element("id", "dp-table").text
    assert js_errors(browser) == []


def _texts_clear(driver, svg_id):
    """Every text of the svg inside it and off every other text (1 px of slack for glyph boxes)."""
    box = _boxes(driver, f"#{svg_id}")[0]
    texts = [b for b in _boxes(driver, f"#{svg_id} text") if b[2] > b[0]]
    assert texts, svg_id
    shrink = [(b[0] + 1, b[1] + 1, b[2] - 1, b[3] - 1) for b in texts]
    for i, b in enumerate(shrink):
        assert box[0] <= texts[i][0] and texts[i][2] <= box[2], (svg_id, texts[i], box)
        assert box[1] <= texts[i][1] and texts[i][3] <= box[3], (svg_id, texts[i], box)
        for o in shrink[i + 1 :]:
            assert not _overlap(b, o), (svg_id, b, o)


def _svg_text(driver, svg_id) -> list[str]:
    return driver.execute_script(
        "return [...document.querySelectorAll(`#${arguments[0]} text`)].map(t => t.textContent)",
        svg_id,
    )


def test_the_dispersion_tab_draws_its_own_figure(server, at_1400):  # noqa: F811
    from selenium.webdriver.common.by import By
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    load(at_1400, server + "?tab=dispersion")
    for field, text in (
        ("dp-weight", "normal(205 lbf, 15 lbf)"),
        ("dp-v_ff", "uniform(160 ft/s, 190 ft/s)"),
        ("dp-n", "4000"),
        ("dp-seed", "2"),
        ("dp-limit", "5 g"),
    ):
        at_1400.find_element(By.ID, field).send_keys(text)
    at_1400.find_element(By.ID, "dp-run").click()
    wait_for(
        lambda: at_1400.find_element(By.ID, "dp-result").get_attribute("data-p50"),
        timeout=90,
        what="the dispersion",
    )
    q = {
        **PAGE_DEFAULTS,
        "weight": "normal(205 lbf, 15 lbf)",
        "v_ff": "uniform(160 ft/s, 190 ft/s)",
        "n": "4000",
        "seed": "2",
        "limit": "5 g",
    }
    view = TestClient(create_app(), base_url="http://127.0.0.1").get(
        "/api/dispersion/view", params=q
    )
    body = view.json()
    r = body["result"]
    assert json_keys(body["result_json"]) == list(r)  # the CLI's JSON, every key kept
    hist = body["figure"]["a_max_hist"]
    assert sum(hist["counts"]) == r["counts"]["ok"]
    assert len(hist["edges_g"]) == len(hist["counts"]) + 1
    # no PNG of the CLI in the page: three SVG panels, each >= 400 px wide at 1400 px
    assert at_1400.find_elements(By.CSS_SELECTOR, "#dp-result img") == []
    widths = at_1400.execute_script(
        "return ['dp-hist', 'dp-exceed', 'dp-sobol'].map(i => document.getElementById(i)"
        ".getBoundingClientRect().width)"
    )
    assert min(widths) >= 400, widths
    # the histogram: one bar a non-empty bin; the percentiles and the limit marked and labelled
    # (the server's 200 bins merged to 20-80 for the page)
    bars = at_1400.execute_script(
        "return document.querySelectorAll('#dp-hist rect:not(.frame)').length"
    )
    bins = int(at_1400.find_element(By.ID, "dp-hist").get_attribute("data-bins"))
    assert 20 <= bins <= 80 and 0 < bars <= bins
    labels = _svg_text(at_1400, "dp-hist")
    for q_, v in r["percentiles"]["a_max_g"].items():
        assert any(t.startswith(f"p{q_} ") and t.endswith(" g") for t in labels), q_
        assert f"p{q_} {_fmt3(v)} g" in labels, (q_, v, labels)
    assert "limit 5 g" in labels
    # the exceedance: the limit's estimate and its interval
    e = r["exceedance"][0]
    text = " ".join(_svg_text(at_1400, "dp-exceed"))
    assert f"5 g: {_fmt3(e['p'])}" in text
    assert at_1400.find_elements(By.CSS_SELECTOR, "#dp-exceed line.errorbar")
    # the Sobol' bars: one pair an input, named
    names = _svg_text(at_1400, "dp-sobol")
    assert {"weight", "v_ff"} <= set(names)
    assert len(at_1400.find_elements(By.CSS_SELECTOR, "#dp-sobol rect.bar")) == 4
    for svg in ("dp-hist", "dp-exceed", "dp-sobol"):
        _texts_clear(at_1400, svg)
    at_1400.set_window_size(1400, 1250)  # the form, the numbers and the figure in one shot
    for svg in ("dp-hist", "dp-exceed", "dp-sobol"):
        _texts_clear(at_1400, svg)
    screenshot(at_1400, "serve_dispersion.png")
    assert js_errors(at_1400) == []


def _fmt3(v: float) -> str:
    """plot.js's fmt(v, 3) for 1e-3 <= |v| < 1e5: Number(v.toPrecision(3)).toString()."""
    return f"{float(f'{v:.3g}'):g}"


def json_keys(text: str) -> list[str]:
    import json

    return list(json.loads(text))


def test_the_jump_tab_shows_the_chosen_units(server, at_1400):  # noqa: F811
    from selenium.webdriver.common.by import By

    load(at_1400, server + "?tab=jump")
    at_1400.find_element(By.ID, "fs-track").send_keys(str(FS2 / "TRACK.CSV"))
    at_1400.find_element(By.ID, "fs-sensor").send_keys(str(FS2 / "SENSOR.CSV"))
    at_1400.find_element(By.ID, "fs-weight").send_keys("190 lbf")
    at_1400.find_element(By.ID, "fs-run").click()
    wait_for(
        lambda: at_1400.find_element(By.ID, "fs-result").get_attribute("data-k"),
        timeout=60,
        what="the fit",
    )
    table = at_1400.find_element(By.ID, "fs-table").text
    assert "ft/s" in table and "m/s" not in table
    # the figure is the page's own, in the chosen units: speed [ft/s], |f| [g]
    assert at_1400.find_elements(By.CSS_SELECTOR, "#fs-result img") == []
    speed = _svg_text(at_1400, "fs-speed")
    assert "speed [ft/s]" in speed and not any("m/s" in t for t in speed)
    assert "specific force |f| [g]" in _svg_text(at_1400, "fs-force")
    ticks_ft = _y_ticks(at_1400, "fs-speed")
    widths = at_1400.execute_script(
        "return ['fs-speed', 'fs-force'].map(i => document.getElementById(i)"
        ".getBoundingClientRect().width)"
    )
    assert min(widths) >= 400, widths
    for svg in ("fs-speed", "fs-force"):
        _texts_clear(at_1400, svg)
    at_1400.find_element("css selector", "input[name=units][value=si]").click()
    wait_for(lambda: "m/s" in at_1400.find_element(By.ID, "fs-table").text, what="SI")
    assert "speed [m/s]" in _svg_text(at_1400, "fs-speed")
    # the same curves, the axis in m/s: its top tick about 0.3048 of the ft/s one
    ticks_si = _y_ticks(at_1400, "fs-speed")
    assert max(ticks_si) == pytest.approx(0.3048 * max(ticks_ft), rel=0.35)
    at_1400.find_element("css selector", "input[name=units][value=imperial]").click()
    wait_for(lambda: "speed [ft/s]" in _svg_text(at_1400, "fs-speed"), what="imperial again")
    screenshot(at_1400, "serve_flysight.png")
    assert js_errors(at_1400) == []


def _y_ticks(driver, svg_id) -> list[float]:
    """The numbers of the y axis' tick labels (text-anchor end, left of the frame)."""
    return driver.execute_script(
        "return [...document.querySelectorAll(`#${arguments[0]} text[text-anchor=end]`)]"
        ".map(t => parseFloat(t.textContent)).filter(Number.isFinite)",
        svg_id,
    )


def test_a_custom_canopy_area_clears_sigma_f(server, browser):  # noqa: F811
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    load(browser, server)
    Select(browser.find_element(By.ID, "f-canopy")).select_by_value("custom")
    # the custom canopy starts from the values in use: K, Sigma0, Sigma_f filled in
    wait_for(lambda: browser.find_element(By.ID, "f-sigma_f").get_attribute("value"), what="Σ_f")
    k = browser.find_element(By.ID, "f-k").get_attribute("value")
    s0 = browser.find_element(By.ID, "f-sigma0").get_attribute("value")
    type_into(browser, "f-area", "170")
    sigma_f = browser.find_element(By.ID, "f-sigma_f")
    assert sigma_f.get_attribute("value") == ""
    assert "derived" in sigma_f.get_attribute("class")
    assert sigma_f.is_enabled()  # greyed, not locked: typing Sigma_f clears the area again
    want = simulate(
        canopy="custom",
        k=k,
        sigma0=f"{s0} ft^2",
        area="170 ft^2",
        weight="205 lbf",
        **{k_: v for k_, v in PAGE_DEFAULTS.items() if k_ != "canopy"},
    )
    wait_for(lambda: shown_a_max(browser) == f"{want.solution.a_max_g:.4f}", what="area's a_max")
    assert browser.find_element(By.ID, "err-area").text == ""
    assert "sigma_f=" not in browser.current_url
    type_into(browser, "f-sigma_f", "375")
    assert browser.find_element(By.ID, "f-area").get_attribute("value") == ""
    want = simulate(
        canopy="custom",
        k=k,
        sigma0=f"{s0} ft^2",
        sigma_f="375 ft^2",
        weight="205 lbf",
        **{k_: v for k_, v in PAGE_DEFAULTS.items() if k_ != "canopy"},
    )
    wait_for(lambda: shown_a_max(browser) == f"{want.solution.a_max_g:.4f}", what="Σ_f's a_max")
    assert "area=" not in browser.current_url
    # the jump tab's forms behave alike
    browser.execute_script("document.getElementById('tab-jump').click()")
    for prefix in ("fs", "rl"):
        browser.find_element(By.ID, f"{prefix}-sigma_f").send_keys("375 ft^2")
        browser.find_element(By.ID, f"{prefix}-area").send_keys("170 ft^2")
        assert browser.find_element(By.ID, f"{prefix}-sigma_f").get_attribute("value") == ""
    assert js_errors(browser) == []
