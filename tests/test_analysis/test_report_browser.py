"""report.html in a real browser: headless Chromium (the system's, driven by Playwright) loads the page
of the session's ``reproduce --quick``; every image must have loaded (``naturalWidth > 0``), the console
must show no error, the navigation links must lead to their sections, a folded cell must open, and a
screenshot is kept in the test's tmp dir.

Without Chromium or Playwright the tests are skipped with the reason, except in CI (``CI`` set), where
they fail: a check that did not run is not a pass (``tests/chromium.py`` launches the browser).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import chromium
import pytest

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def browser():
    yield from chromium.launch()


@dataclass
class Rendered:
    images: list[dict] = field(default_factory=list)
    console_errors: list[str] = field(default_factory=list)
    screenshot: Path | None = None

    @property
    def problems(self) -> list[str]:
        broken = [f"image not loaded: {i['alt'] or i['src'][:60]!r}" for i in self.images
                  if not i["complete"] or i["naturalWidth"] == 0]
        return broken + [f"console: {e}" for e in self.console_errors]


def render(browser, page_path: Path, screenshot: Path, *, checks=None) -> Rendered:
    """Load ``page_path``; the images, the console errors (and uncaught exceptions), a screenshot."""
    out = Rendered()
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    try:
        page.on("console", lambda m: out.console_errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: out.console_errors.append(f"uncaught: {e}"))
        page.goto(page_path.resolve().as_uri(), wait_until="load")
        out.images = page.evaluate("Array.from(document.images, i => ({alt: i.alt, src: i.getAttribute('src'), "
                                   "complete: i.complete, naturalWidth: i.naturalWidth}))")
        page.screenshot(path=str(screenshot))
        out.screenshot = screenshot
        if checks is not None:
            checks(page)
    finally:
        page.close()
    return out


def _page_checks(page) -> None:
    """The navigation bar leads to its sections; a folded cell opens and shows its full text."""
    hrefs = page.eval_on_selector_all("nav a", "links => links.map(a => a.getAttribute('href'))")
    assert {"#claims", "#sliding-checks", "#certificates", "#figures"} <= set(hrefs)
    for href in hrefs:
        page.click(f"nav a[href='{href}']")
        top, at_end = page.evaluate(f"[document.querySelector('{href}').getBoundingClientRect().top, "
                                    "window.scrollY + window.innerHeight >= document.body.scrollHeight - 2]")
        assert 0 <= top < 200 or (top >= 0 and at_end), (href, top)  # at the top, below the bar (or the end)
    details = page.locator("td details").first
    details.scroll_into_view_if_needed()
    assert not details.evaluate("d => d.open")
    details.locator("summary").click()
    assert details.evaluate("d => d.open")
    assert details.evaluate("d => d.getBoundingClientRect().height") > 30


def _report(request: pytest.FixtureRequest) -> Path:
    """The session's report, asked for once the browser is there (a skip costs no ``reproduce``)."""
    return request.getfixturevalue("report_dir")


@pytest.mark.xdist_group("report")  # the session's report, asked for late (tests/conftest.py SHARED_FIXTURES)
def test_report_html_renders_in_chromium(browser, request: pytest.FixtureRequest, tmp_path: Path) -> None:
    report_dir = _report(request)
    result = render(browser, report_dir / "report.html", tmp_path / "report.png", checks=_page_checks)
    assert not result.problems, result.problems
    assert len(result.images) >= 17, len(result.images)
    shot = result.screenshot.read_bytes()
    assert shot.startswith(PNG) and len(shot) > 50_000  # a page, not a blank window


def test_the_check_fails_on_a_broken_image_and_a_console_error(browser, request: pytest.FixtureRequest,
                                                               tmp_path: Path) -> None:
    """The check above can fail: the same page with a missing image and a script that logs an error."""
    page = (_report(request) / "report.html").read_text(encoding="utf-8")
    broken = page.replace("</body>", "<img alt='missing' src='no_such_figure.png'>"
                          "<script>console.error('a deliberate error')</script></body>")
    path = tmp_path / "broken.html"
    path.write_text(broken, encoding="utf-8")
    result = render(browser, path, tmp_path / "broken.png")
    problems = result.problems
    assert "image not loaded: 'missing'" in problems
    assert "console: a deliberate error" in problems
    assert len([p for p in problems if p.startswith("image")]) == 1  # the report's own images loaded


RAW_TEX = ("\\begin", "\\frac", "\\(", "$")


def offline_problems(browser, page_path: Path) -> list[str]:
    """``report.html`` is read offline too (P14): no request may leave the machine, and it shows no TeX
    that only a math renderer would have turned into formulas (the report has no renderer)."""
    page = chromium.open_offline(browser, page_path)
    try:
        text = page.inner_text("body")
        return ([f"a request leaves the machine: {url}" for url in page.blocked]
                + [f"raw {tex!r} visible" for tex in RAW_TEX if tex in text])
    finally:
        page.close()


def test_report_html_needs_no_network(browser, request: pytest.FixtureRequest, tmp_path: Path) -> None:
    report = _report(request) / "report.html"
    assert offline_problems(browser, report) == []
    # the check can fail: a script from a CDN and a formula left for it to typeset
    page = report.read_text(encoding="utf-8").replace(
        "</body>", "<p>\\(\\frac{1}{2}\\)</p><script src='https://cdn.example.org/tex.js'></script></body>")
    (tmp_path / "online.html").write_text(page, encoding="utf-8")
    assert offline_problems(browser, tmp_path / "online.html") == [
        "a request leaves the machine: https://cdn.example.org/tex.js", "raw '\\\\frac' visible",
        "raw '\\\\(' visible"]
