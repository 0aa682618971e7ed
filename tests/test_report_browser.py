"""The HTML reports in a real browser (issue 26): headless Chromium (Debian's chromium
and chromium-driver, installed by .ci/run) opens each kind of report, finds no console
error, renders every interactive figure with data, and a hover on a front point shows
its parameters and design file.  Skipped, saying why, where the browser is missing."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ridecore.cli import main

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


@pytest.fixture(scope="module")
def browser():
    if not (Path(CHROMIUM).exists() and Path(DRIVER).exists()):
        pytest.skip("needs Debian's chromium and chromium-driver (.ci/run installs them)")
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    # one renderer, no GPU process, no extensions: the browser within the suite's memory
    # budget (it ran at ~1 GB of resident memory over 9 processes without these)
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--single-process",
              "--no-zygote", "--disable-extensions", "--renderer-process-limit=1", "--disable-software-rasterizer"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """One run folder of each kind, its report written by --report (run, map, sweep) or
    by ride report (pareto)."""
    out = tmp_path_factory.mktemp("reports")
    runs = {
        "run": ["run", "paper", "--no-figures", "--report"],
        "map": ["map", "paper", "--points", "5", "--no-figures", "--report"],
        "sweep": ["sweep", "k_45_z", "--from", "0.6e6", "--to", "1.2e6", "--steps", "3", "--jobs", "1",
                  "--no-figures", "--report"],
        "pareto": ["pareto", "suspension", "--method", "epsilon", "--budget", "54", "--jobs", "1", "--no-figures"],
    }
    got = {}
    for kind, argv in runs.items():
        before = set(out.iterdir())
        assert main(argv + ["--out", str(out)]) == 0, kind
        (folder,) = set(out.iterdir()) - before
        if kind == "pareto":
            assert main(["report", str(folder)]) == 0
        got[kind] = folder / "report.html"
        assert got[kind].is_file(), kind
    return got


def _plots(driver):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('.js-plotly-plot')).map(d => [d.id, d.data.length, "
        "d.querySelectorAll('.main-svg').length, d.data.reduce((n, t) => n + (t.x ? t.x.length : 0), 0)]);")


@pytest.mark.parametrize("kind, plot", [("run", "psd"), ("map", "map"), ("sweep", "sweep"), ("pareto", "front")])
def test_each_report_opens_without_errors_and_draws_its_figures(browser, reports, kind, plot):
    browser.get(reports[kind].as_uri())
    severe = [e for e in browser.get_log("browser") if e.get("level") == "SEVERE"]
    assert severe == [], severe
    plots = {p[0]: p[1:] for p in _plots(browser)}
    assert plot in plots, plots
    traces, svgs, points = plots[plot]
    assert traces >= 1 and svgs >= 1 and points >= 3  # drawn, with data: not a blank frame
    text = browser.find_element("tag name", "body").text
    assert "Provenance" in text and "Evaluation basis" in text


def test_hovering_a_front_point_shows_its_parameters_and_design_file(browser, reports):
    browser.get(reports["pareto"].as_uri())
    hover = browser.execute_script(
        "var gd = document.getElementById('front'); Plotly.Fx.hover(gd, [{curveNumber: 0, pointNumber: 0}]);"
        "var h = gd.querySelector('.hovertext'); return h ? h.textContent : null;")
    assert hover is not None
    assert "k_45_y" in hover and "design file" in hover and "front-000.toml" in hover
