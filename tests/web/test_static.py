"""`chute serve` in a real browser: headless Chromium driven by Selenium.

The server is the real ``chute serve`` command in a subprocess on a free port of 127.0.0.1. The
tests load the page, change the weight and check that the a_max shown is the one chute's API
computes for that input (``chute.simulation.simulate`` in this process, not the page's own request),
follow the state kept in the URL, toggle the units, show an error beside its field, draw the
design map, and upload the shared FlySight sample and see the fit. Screenshots go to
``test-artifacts/browser/`` (ignored by git) for a person to look at.

Needs Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs them). Without them the
tests are skipped with that reason, except under CI (``CI=true``), where they fail: CI must run
them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from chute.simulation import simulate

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[2]
FS2 = ROOT / "tests" / "data" / "flysight" / "ssscoring-fs2"
ARTIFACTS = ROOT / "test-artifacts" / "browser"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1500,1000",
)
# the page's defaults: the paper's Sabre 150 reference deployment, in imperial units
PAGE_DEFAULTS = {"canopy": "Sabre 150", "altitude": "4000 ft", "v_ff": "176 ft/s", "t_ep": "1.18 s"}


def _missing() -> str | None:
    for path, pkg in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not os.path.exists(path):
            return f"{path} not found: install Debian's {pkg} (apt-get install -y {pkg})"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[test]')"
    return None


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen(
        [sys.executable, "-m", "chute.cli.main", "serve", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    if not line.startswith("chute serve: http://127.0.0.1:"):
        proc.kill()
        pytest.fail(f"chute serve did not start: {line!r} {proc.stderr.read()!r}")
    url = line.split()[2]
    yield url
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="module")
def browser():
    why = _missing()
    if why:
        if os.environ.get("CI") == "true":
            pytest.fail(f"browser tests must run in CI: {why}")
        pytest.skip(why)
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="chute-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def wait_for(predicate, timeout=20.0, what="condition"):
    """Poll ``predicate`` until it is truthy; an element replaced while it was read (the page
    redrawing it: StaleElementReferenceException) counts as not yet."""
    from selenium.common.exceptions import StaleElementReferenceException

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            value = predicate()
        except StaleElementReferenceException:
            value = None
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def js_errors(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def shown_a_max(driver) -> str:
    from selenium.webdriver.common.by import By

    return driver.find_element(By.ID, "out-a_max").get_attribute("textContent")


def load(driver, url):
    driver.get_log("browser")  # forget what earlier tests logged (e.g. an expected 400)
    driver.get(url)
    wait_for(
        lambda: driver.execute_script("return document.body.dataset.ready === '1'"),
        what="page start",
    )
    wait_for(lambda: shown_a_max(driver) not in ("", "–"), what="first a_max")


def type_into(driver, element_id, text):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    e = driver.find_element(By.ID, element_id)
    e.send_keys(Keys.CONTROL, "a")
    e.send_keys(Keys.DELETE)
    e.send_keys(text)


def cli_output(argv: list[str]) -> str:
    import contextlib
    import io

    from chute.cli.main import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    return buf.getvalue()


def test_weight_change_shows_the_api_a_max(server, browser, tmp_path):
    load(browser, server)
    first = shown_a_max(browser)
    assert first == f"{simulate(weight='205 lbf', **PAGE_DEFAULTS).solution.a_max_g:.4f}"
    type_into(browser, "f-weight", "150")
    want = f"{simulate(weight='150 lbf', **PAGE_DEFAULTS).solution.a_max_g:.4f}"
    assert want != first
    wait_for(lambda: shown_a_max(browser) == want, what=f"a_max {want}")
    # the design is in the URL: a shared link shows the same opening
    link = browser.current_url
    assert "weight=150+lbf" in link
    browser.save_screenshot(str(ARTIFACTS / "explorer.png"))
    # the downloads are what the CLI prints / writes for this design
    fetch = (
        "const done = arguments[arguments.length - 1];"
        "fetch(document.getElementById(arguments[0]).href).then(r => r.text()).then(done);"
    )
    argv = ["simulate", "--weight", "150 lbf", "--canopy", "Sabre 150", "--altitude", "4000 ft"]
    argv += ["--v-ff", "176 ft/s", "--t-ep", "1.18 s"]
    assert browser.execute_async_script(fetch, "dl-json") == cli_output(argv + ["--json"])
    csv = tmp_path / "cli.csv"
    cli_output(argv + ["--csv", str(csv)])
    assert browser.execute_async_script(fetch, "dl-csv") == csv.read_text()
    load(browser, link)
    assert shown_a_max(browser) == want
    assert browser.find_element("id", "f-weight").get_attribute("value") == "150"
    assert js_errors(browser) == []


def test_units_toggle_keeps_the_design(server, browser):
    load(browser, server + "?weight=150%20lbf")
    before = shown_a_max(browser)
    browser.find_element("css selector", "input[name=units][value=si]").click()
    weight = wait_for(
        lambda: (
            browser.find_element("id", "f-weight").get_attribute("value") != "150"
            and browser.find_element("id", "f-weight").get_attribute("value")
        ),
        what="weight in N",
    )
    assert float(weight) == pytest.approx(150 * 4.4482216152605, rel=1e-5)
    assert browser.find_element("id", "u-weight").text == "N"
    wait_for(lambda: "units=si" in browser.current_url, what="units in the URL")
    wait_for(lambda: browser.find_element("id", "out-v0-unit").text == "m/s", what="v0 in m/s")
    # the same design in other units: the same opening, to the digits shown
    assert shown_a_max(browser) == before


def test_bad_value_shows_the_message_beside_the_field(server, browser):
    load(browser, server)
    type_into(browser, "f-weight", "heavy")
    msg = wait_for(lambda: browser.find_element("id", "err-weight").text, what="error message")
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    api = (
        TestClient(create_app(), base_url="http://127.0.0.1")
        .get("/api/simulate", params={"weight": "heavy"})
        .json()
    )
    assert msg == api["error"]["message"]
    browser.save_screenshot(str(ARTIFACTS / "explorer-error.png"))
    type_into(browser, "f-weight", "205")
    wait_for(lambda: browser.find_element("id", "err-weight").text == "", what="error cleared")


def test_design_map_marks_the_design(server, browser):
    load(browser, server + "?tab=map&weight=190%20lbf")
    info = wait_for(
        lambda: browser.find_element("id", "map-info").get_attribute("data-design"),
        what="design map",
    )
    # a link's query is the API's: fields it does not give take the API's defaults
    want = simulate(weight="190 lbf").solution.a_max_g
    assert float(info) == pytest.approx(want, rel=1e-8)  # batch solver vs the single solve
    # the canvas has been drawn (not blank)
    painted = browser.execute_script(
        "const c = document.getElementById('map-canvas');"
        "const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
        "let n = 0; for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++; return n / (d.length / 4);"
    )
    assert painted > 0.3
    assert browser.find_elements("css selector", "#plot-scaling circle")
    time.sleep(0.3)
    browser.save_screenshot(str(ARTIFACTS / "design-map.png"))
    assert js_errors(browser) == []


def test_flysight_upload_shows_the_fit(server, browser):
    from selenium.webdriver.common.by import By

    browser.get_log("browser")
    browser.get(server + "?tab=jump")
    wait_for(lambda: browser.execute_script("return document.body.dataset.ready === '1'"))
    browser.find_element(By.ID, "fs-track").send_keys(str(FS2 / "TRACK.CSV"))
    browser.find_element(By.ID, "fs-sensor").send_keys(str(FS2 / "SENSOR.CSV"))
    browser.find_element(By.ID, "fs-weight").send_keys("190 lbf")
    browser.find_element(By.ID, "fs-run").click()
    k_shown = wait_for(
        lambda: browser.find_element(By.ID, "fs-result").get_attribute("data-k"),
        timeout=60,
        what="the fit",
    )
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    files = {
        n: (f"{n.upper()}.CSV", (FS2 / f"{n.upper()}.CSV").read_bytes())
        for n in ("track", "sensor")
    }
    api = TestClient(create_app(), base_url="http://127.0.0.1").post(
        "/api/flysight", files=files, data={"weight": "190 lbf"}
    )
    assert float(k_shown) == pytest.approx(api.json()["k"], rel=1e-12)
    table = browser.find_element(By.ID, "fs-table").text
    assert "t_ep" in table and "K" in table and "a_max measured" in table
    # why this opening g (issue 30, item 4): the API's attribution, in the page's units (the
    # default imperial: v0 in ft/s), each contribution with its delta in g
    att = api.json()["attribution"]
    assert "why this opening g" in table
    assert f"{round(att['percentile'])}th percentile of {att['n']}" in table
    assert "the reference population, not your own" in table
    v0 = next(c for c in att["contributions"] if c["name"] == "v0")
    v0_ft_s = float(format(v0["value"] / 0.3048, ".3g"))  # as the page's toPrecision(3)
    assert f"v0 {v0_ft_s:g} ft/s" in table
    for c in att["contributions"]:
        if abs(c["delta_g"]) >= 1e-3:
            assert f"{float(format(c['delta_g'], '.2g')):+g}" in table
    wait_for(
        lambda: browser.execute_script(
            "return ['fs-speed', 'fs-force'].every(i => "
            "document.querySelectorAll(`#${i} path`).length >= 1)"
        ),
        what="the plot of model over data",
    )
    browser.save_screenshot(str(ARTIFACTS / "flysight.png"))
    assert js_errors(browser) == []


def test_riser_load_upload_shows_the_fit(server, browser, tmp_path):
    from selenium.webdriver.common.by import By
    from starlette.testclient import TestClient

    from chute.cli.main import main
    from chute.web.app import create_app

    ref, j1 = tmp_path / "ref.csv", tmp_path / "j1.csv"
    assert main(["synth", str(ref), "--seed", "1"]) == 0
    assert main(["synth", str(j1), "--t-ep", "0.9 s", "--seed", "2"]) == 0
    browser.get_log("browser")
    browser.get(server + "?tab=jump")
    wait_for(lambda: browser.execute_script("return document.body.dataset.ready === '1'"))
    browser.find_element(By.ID, "rl-reference").send_keys(str(ref))
    browser.find_element(By.ID, "rl-predict").send_keys(str(j1))
    browser.find_element(By.ID, "rl-run").click()
    k_shown = wait_for(
        lambda: browser.find_element(By.ID, "rl-result").get_attribute("data-k"),
        timeout=60,
        what="the riser-load fit",
    )
    files = [("reference", ("ref.csv", ref.read_bytes())), ("predict", ("j1.csv", j1.read_bytes()))]
    api = TestClient(create_app(), base_url="http://127.0.0.1").post("/api/fit", files=files).json()
    assert float(k_shown) == pytest.approx(api["reference"]["k"], rel=1e-12)
    rows = browser.find_elements(By.CSS_SELECTOR, "#rl-table tr")
    assert len(rows) == 3  # header, reference, one prediction
    wait_for(
        lambda: browser.execute_script(
            "const i = document.getElementById('rl-plot'); return i.complete && i.naturalWidth > 600"
        ),
        what="the plot of the riser-load fit",
    )
    # the server's figure in the chosen units (imperial: v0 in ft/s in its titles), asked again
    # when the units change
    assert browser.find_element(By.ID, "rl-plot").get_attribute("data-units") == "imperial"
    browser.find_element(By.CSS_SELECTOR, "input[name=units][value=si]").click()
    wait_for(
        lambda: browser.find_element(By.ID, "rl-plot").get_attribute("data-units") == "si",
        timeout=60,
        what="the fit's figure in SI",
    )
    browser.find_element(By.CSS_SELECTOR, "input[name=units][value=imperial]").click()
    wait_for(
        lambda: browser.find_element(By.ID, "rl-plot").get_attribute("data-units") == "imperial",
        timeout=60,
        what="the fit's figure in imperial units",
    )
    browser.execute_script("document.getElementById('rl-plot').scrollIntoView()")
    browser.save_screenshot(str(ARTIFACTS / "riser-fit.png"))
    assert js_errors(browser) == []


def test_classical_methods_tab(server, browser):
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    load(browser, server + "?tab=compare&weight=190%20lbf")
    browser.find_element("id", "f-n_fill").send_keys("6")
    api = TestClient(create_app(), base_url="http://127.0.0.1").get(
        "/api/compare", params={"weight": "190 lbf", "n_fill": "6"}
    )
    pflanz = next(m for m in api.json()["methods"] if m["name"] == "pflanz")
    want = float(f"{pflanz['a_max_g']:.4g}")
    wait_for(
        lambda: (
            browser.find_elements("css selector", "#cmp-pflanz td")
            and float(browser.find_elements("css selector", "#cmp-pflanz td")[1].text) == want
        ),
        what="the Pflanz peak for n = 6",
    )
    assert "cmp_n_fill=6" in browser.current_url
    assert browser.find_elements("css selector", "#plot-compare path")
    browser.save_screenshot(str(ARTIFACTS / "compare.png"))
    assert js_errors(browser) == []


def test_dispersion_tab(server, browser):
    from selenium.webdriver.common.by import By
    from starlette.testclient import TestClient

    from chute.web.app import create_app

    load(browser, server + "?tab=dispersion")
    browser.find_element(By.ID, "dp-weight").send_keys("normal(205 lbf, 15 lbf)")
    browser.find_element(By.ID, "dp-n").send_keys("2000")
    browser.find_element(By.ID, "dp-seed").send_keys("3")
    browser.find_element(By.ID, "dp-run").click()
    p50 = wait_for(
        lambda: browser.find_element(By.ID, "dp-result").get_attribute("data-p50"),
        timeout=60,
        what="the dispersion",
    )
    q = {**PAGE_DEFAULTS, "weight": "normal(205 lbf, 15 lbf)", "n": "2000", "seed": "3"}
    api = (
        TestClient(create_app(), base_url="http://127.0.0.1")
        .get("/api/dispersion", params=q)
        .json()
    )
    assert float(p50) == pytest.approx(api["percentiles"]["a_max_g"]["50"], rel=1e-12)
    wait_for(
        lambda: browser.execute_script(
            "return document.querySelectorAll('#dp-hist rect').length > 10"
            " && document.querySelectorAll('#dp-sobol rect.bar').length === 2"
        ),
        what="the dispersion figure",
    )
    browser.save_screenshot(str(ARTIFACTS / "dispersion.png"))
    assert js_errors(browser) == []


def test_upload_error_shows_beside_its_field(server, browser):
    from selenium.webdriver.common.by import By

    load(browser, server + "?tab=jump")
    browser.find_element(By.ID, "fs-weight").send_keys("190")  # no unit; and no track file
    browser.find_element(By.ID, "fs-run").click()
    msg = wait_for(lambda: browser.find_element(By.ID, "err-fs-track").text, what="track error")
    assert "TRACK.CSV" in msg
    browser.find_element(By.ID, "fs-track").send_keys(str(FS2 / "TRACK.CSV"))
    browser.find_element(By.ID, "fs-run").click()
    msg = wait_for(lambda: browser.find_element(By.ID, "err-fs-weight").text, what="weight error")
    assert "needs a unit" in msg
    assert browser.find_element(By.ID, "err-fs-track").text == ""
