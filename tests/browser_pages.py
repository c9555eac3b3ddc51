"""Open the toolkit's HTML pages in a real headless browser: Debian's ``chromium`` driven by
playwright (never ``playwright install``: the system browser, by ``executable_path``).

Without a browser the tests that use this skip, unless ``TACTILE_OPT_REQUIRE_BROWSER=1`` (set
by ``.ci/run``, which installs chromium when it is missing), where they fail instead.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

#: Launch flags that work in this sandbox (no GPU, no network, a fresh profile).
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip

#: Generous: the machine is shared and a 5 MB page of WebGL draws slowly on a loaded CPU.
TIMEOUT_MS = 240_000

_PLOTS_DRAWN = """() => {
  const plots = Array.from(document.querySelectorAll('.js-plotly-plot'));
  return plots.length > 0 && plots.every(gd => gd._fullLayout && gd._fullData);
}"""


def _chromium() -> str | None:
    return os.environ.get("TACTILE_OPT_CHROMIUM") or shutil.which("chromium") or (
        "/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None
    )


@dataclass
class OpenPage:
    """A page opened in the browser, with what it logged and asked for."""

    page: Any
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def traces(self) -> dict[str, int]:
        """Number of traces of every plot on the page, by the plot's element id."""
        return dict(self.page.evaluate(
            "() => Object.fromEntries(Array.from(document.querySelectorAll('.js-plotly-plot'))"
            ".map(gd => [gd.id, gd.data.length]))"
        ))  # fmt: skip

    def screenshot(self, selector: str) -> np.ndarray:
        """RGB pixels (H, W, 3) in [0, 1] of the element ``selector``."""
        import matplotlib.image

        png = self.page.locator(selector).screenshot(timeout=TIMEOUT_MS)
        return np.asarray(matplotlib.image.imread(io.BytesIO(png), format="png"))[..., :3]


def colour_pixels(image: np.ndarray, hex_colour: str, tol: float = 0.12) -> int:
    """Number of pixels of ``image`` within ``tol`` (per channel) of ``hex_colour``."""
    rgb = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int(np.all(np.abs(image - rgb) < tol, axis=-1).sum())


class Browser:
    """One headless chromium for a test module."""

    def __init__(self, context: Any) -> None:
        self.context = context

    def open(self, path: str | Path) -> OpenPage:
        """Open the file ``path``, wait until every plot is drawn and return the page; every
        request that is not to a ``file:``/``data:``/``blob:`` URL is recorded (and refused)."""
        page = self.context.new_page()
        opened = OpenPage(page)
        page.on("console", lambda m: opened.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: opened.errors.append(str(e)))

        def route(r: Any) -> None:
            if r.request.url.startswith(("file:", "data:", "blob:")):
                r.continue_()
            else:
                opened.requests.append(r.request.url)
                r.abort()

        page.route("**/*", route)
        page.goto(Path(path).resolve().as_uri(), wait_until="load", timeout=TIMEOUT_MS)
        page.wait_for_function(_PLOTS_DRAWN, timeout=TIMEOUT_MS)
        page.wait_for_timeout(1000)  # let WebGL finish its first frame
        return opened


@contextlib.contextmanager
def browser() -> Iterator[Browser]:
    """A headless chromium (skips the test when there is none; see the module docstring)."""
    required = os.environ.get("TACTILE_OPT_REQUIRE_BROWSER") == "1"
    exe = _chromium()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if exe is None or sync_playwright is None:
        reason = "no chromium" if exe is None else "no playwright"
        if required:
            pytest.fail(f"browser tests required but {reason}")
        pytest.skip(f"browser tests need Debian's chromium and playwright: {reason}")
    with tempfile.TemporaryDirectory(prefix="tactile-chromium-") as profile, \
            sync_playwright() as p:  # fmt: skip
        context = p.chromium.launch_persistent_context(
            profile, executable_path=exe, headless=True, args=FLAGS,
            viewport={"width": 1200, "height": 1000}, timeout=TIMEOUT_MS,
        )  # fmt: skip
        try:
            yield Browser(context)
        finally:
            context.close()
