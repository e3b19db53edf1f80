"""The HTML reports of the bundled peak and station hour (shortened) rendered by headless Chromium: every image
the page references loads and no table is wider than the page. Skipped where Chromium is not installed (CI
installs Debian's package)."""

from __future__ import annotations

from pathlib import Path

import pytest

import railnet
from railnet import paths
from railnet.report.html import build_report
from railnet.report.run_figures import draw
from report.browser import WIDTH_PX, chromium, measure

pytestmark = pytest.mark.skipif(chromium() is None, reason="chromium is not installed (apt-get install chromium)")


def _report(tmp: Path, name: str, until_s: float) -> Path:
    res = railnet.simulate(railnet.load_scenario(paths.timetables_dir() / f"{name}.yaml"), until_s=until_s)
    out = tmp / name
    res.write(out, plot=draw)  # as railnet run writes it: with the run's figures
    build_report(out)
    return out / "report.html"


@pytest.mark.parametrize(("name", "until_s", "station"), [("direttissima_peak", 7.5 * 3600, False),
                                                          ("firenze_station_hour", 7.3 * 3600, True)])
def test_report_renders_with_every_image_and_no_table_wider_than_the_page(tmp_path, name, until_s, station):
    page = _report(tmp_path, name, until_s)
    m = measure(page, tmp_path)
    assert m["page"] <= WIDTH_PX
    assert m["images"], "no image in the report"
    assert page.read_text(encoding="utf-8").count("<img ") == len(m["images"])
    bad = [i["alt"] for i in m["images"] if not i["ok"]]
    assert not bad, f"images that did not load: {bad}"
    assert all(0 < i["width"] <= m["page"] for i in m["images"])
    wide = [(t["cls"], t["right"]) for t in m["tables"] if t["right"] > m["page"]]
    assert not wide, f"tables wider than the {m['page']} px page: {wide}"
    assert m["scroll"] <= m["page"]  # nothing else makes the page scroll sideways
    alts = {i["alt"] for i in m["images"]}
    if station:
        assert {"Platform occupation", "Station layout", "Time-distance in the station",
                "Voltage map in the station"} <= alts
    else:
        assert {"Time-distance diagram", "Blocking-time stairs", "Voltage map", "Delays"} <= alts


def test_the_check_sees_a_broken_image_and_a_wide_table(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><body><img alt="gone" src="data:image/png;base64,AAAA">'
                    '<table class="w"><tr><td><div style="width:3000px">x</div></td></tr></table></body></html>')
    m = measure(page, tmp_path)
    assert [i["ok"] for i in m["images"]] == [False]
    assert m["tables"][0]["right"] > m["page"]
