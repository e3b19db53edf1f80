"""Rendering a report in headless Chromium (Debian's ``chromium``; .ci/run installs it): whether every image
loads and whether any table is wider than the page, measured by the browser itself."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

WIDTH_PX = 1280
CHECK = """<script>
window.addEventListener('load', function () {
  document.querySelectorAll('details').forEach(function (d) { d.open = true; });
  var page = document.documentElement.clientWidth;
  var imgs = Array.from(document.images).map(function (i) {
    return {alt: i.alt, ok: i.complete && i.naturalWidth > 0, width: i.getBoundingClientRect().width}; });
  var tables = Array.from(document.querySelectorAll('table')).map(function (t) {
    var r = t.getBoundingClientRect();
    return {cls: t.className, right: r.right, width: r.width}; });
  var pre = document.createElement('pre');
  pre.id = 'railnet-check';
  pre.textContent = JSON.stringify({page: page, scroll: document.documentElement.scrollWidth,
                                    images: imgs, tables: tables});
  document.body.appendChild(pre);
});
</script>"""


def chromium() -> str | None:
    """The Chromium executable, or None when it is not installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _run(args: list[str]) -> str:
    exe = chromium()
    assert exe is not None
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--window-size={WIDTH_PX},1000",
           *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True)
    return done.stdout


def measure(report: Path, work: Path) -> dict[str, Any]:
    """Load a copy of ``report`` with :data:`CHECK` added in Chromium; the page's own measures (page width [px],
    its scroll width, per image whether it loaded, per table its right edge [px])."""
    page = work / "check.html"
    page.write_text(report.read_text(encoding="utf-8").replace("</body>", CHECK + "</body>"), encoding="utf-8")
    dom = _run(["--virtual-time-budget=10000", "--dump-dom", page.as_uri()])
    m = re.search(r'<pre id="railnet-check">(.*?)</pre>', dom, re.S)
    assert m, "the check script did not run"
    return json.loads(m.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">")
                      .replace("&amp;", "&"))


def screenshot(report: Path, png: Path, height_px: int = 6000) -> Path:
    """A PNG of the first ``height_px`` of the rendered report (to look at)."""
    exe = chromium()
    assert exe is not None
    subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--window-size={WIDTH_PX},{height_px}", f"--screenshot={png}", report.as_uri()],
                   capture_output=True, timeout=120, check=True)
    return png
