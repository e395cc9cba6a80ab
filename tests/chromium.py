"""Headless Chromium for the browser tests: the system's executable (``apt-get install chromium``),
driven by Playwright, which downloads no browser of its own. ``IMPSWITCH_CHROMIUM`` names another
executable.

Without Chromium or Playwright a test that needs them is skipped with the reason, except in CI
(``CI`` set), where it fails: a check that did not run is not a pass.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def missing(reason: str) -> None:
    """Skip with ``reason``, or fail when ``CI`` is set."""
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI is set: the browser test must run there; .ci/run installs chromium)")
    pytest.skip(reason)


def executable() -> str | None:
    """The Chromium to drive: ``IMPSWITCH_CHROMIUM`` if set (None if it does not exist), else the first
    of :data:`BROWSERS` on ``PATH``."""
    named = os.environ.get("IMPSWITCH_CHROMIUM")
    if named:
        return named if Path(named).exists() else None
    return next((path for name in BROWSERS if (path := shutil.which(name))), None)


def launch() -> Iterator:
    """Yield a launched headless browser (a generator for a pytest fixture); skip or fail without one."""
    path = executable()
    if path is None:
        missing(f"no Chromium found (looked for {', '.join(BROWSERS)} on PATH and IMPSWITCH_CHROMIUM); "
                "apt-get install chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("playwright is not installed: pip install -e '.[test]'")
    with sync_playwright() as pw:
        # the system's Chromium (no browser download); as root it needs --no-sandbox
        b = pw.chromium.launch(executable_path=path, args=["--no-sandbox", "--disable-gpu"])
        try:
            yield b
        finally:
            b.close()


def open_offline(browser, page_path: Path, *, width: int = 1280):
    """``page_path`` opened with the network blocked: every request for anything but a local file (or a
    ``data:`` URL) is aborted and listed in ``page.blocked``; the page is loaded and, if a MathJax was
    loaded, its math typeset."""
    page = browser.new_page(viewport={"width": width, "height": 900})
    page.blocked = []

    def route(r) -> None:
        if r.request.url.startswith(("file:", "data:")):
            r.continue_()
        else:
            page.blocked.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.goto(page_path.resolve().as_uri(), wait_until="load")
    page.evaluate("async () => { const s = window.MathJax && window.MathJax.startup;"
                  " if (s && s.promise) { await s.promise; } }")
    return page
