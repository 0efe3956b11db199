"""The web page items of issue 18 in a real browser (headless Chromium, as test_web_browser.py):
an area field on every form, results in the chosen units, the dispersion tab without a dispersed
input, legible plots at 1400 px, no label collisions. With ``CHUTE_DOCS_SCREENSHOTS=1`` the
tests also remake the screenshots in docs/ (serve_*.png)."""

from __future__ import annotations

import os

import pytest

from chute.simulation import simulate
from tests.web.test_web_browser import (  # noqa: F401 - fixtures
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
    assert want.inputs.canopy == "custom 170 ft^2 scaled from Sabre 150"
    wait_for(lambda: shown_a_max(browser) == f"{want.solution.a_max_g:.4f}", what="resized a_max")
    assert "area=170+ft%5E2" in browser.current_url or "area=170" in browser.current_url
    assert js_errors(browser) == []


def test_the_explorer_plots_are_legible_at_1400_px(server, at_1400):  # noqa: F811
    load(at_1400, server)
    widths = at_1400.execute_script(
        "return [...document.querySelectorAll('.plots svg.plot')].map(s => s.clientWidth)"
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
    shown = float(at_1400.find_elements("css selector", "#cmp-knacke td")[4].text)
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
    at_1400.find_element("css selector", "input[name=units][value=si]").click()
    wait_for(lambda: "m/s" in at_1400.find_element(By.ID, "fs-table").text, what="SI")
    at_1400.find_element("css selector", "input[name=units][value=imperial]").click()
    wait_for(
        lambda: at_1400.execute_script(
            "const i = document.getElementById('fs-plot'); return i.complete && i.naturalWidth > 600"
        ),
        what="the plot",
    )
    screenshot(at_1400, "serve_flysight.png")
    assert js_errors(at_1400) == []
