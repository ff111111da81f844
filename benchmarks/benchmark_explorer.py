"""Speed of the book's design explorer in headless Chromium (issue 18's goals).

Measures, in Debian's chromium driven by playwright, with the page opened from ``file://``
and the network off:

- one configuration re-evaluated (``window.microscopeExplorer.evaluate`` with a changed
  stiffness: matrices, eigenproblem, modes, static deflection, eq. 1.4.1, S and the settling
  time of the exact response), median of 200 (goal <= 5 ms);
- the same without the settling time of the exact response (``exact: false``);
- all six configurations with their responses and the mode shapes of one, as the page
  recomputes them on every change, median of 40 (goal <= 50 ms);
- time to interactive of the page ``explorer.html`` (the book page's explorer without the
  book around it) from the start of navigation to the first results drawn, median of 5
  fresh loads (goal <= 1 s);
- the bytes the page loads (every file it requests).

Usage: ``.venv/bin/python benchmarks/benchmark_explorer.py [--out benchmarks/results/explorer-DATE.txt]``.
Needs ``make explorer-vendor`` and /usr/bin/chromium.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path
from urllib.parse import unquote, urlparse

from microscope_support.book.explorer import write_explorer

CHROMIUM = os.environ.get("BOOK_TEST_CHROMIUM", "/usr/bin/chromium")
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]

_ONE = """(opts) => {
  const times = [];
  for (let i = 0; i < 220; i++) {
    const t0 = performance.now();
    window.microscopeExplorer.evaluate({TBy: 25900 + 10 * i}, 4, opts);
    if (i >= 20) times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return [times[Math.floor(times.length / 2)], times[0]];
}"""

_SIX = """() => {
  const times = [];
  for (let i = 0; i < 45; i++) {
    const t0 = performance.now();
    for (let c = 1; c <= 6; c++) {
      window.microscopeExplorer.evaluate({TBy: 25900 + 10 * i}, c, {response: true, modeShapes: c === 4});
    }
    if (i >= 5) times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return [times[Math.floor(times.length / 2)], times[0]];
}"""


def measure() -> list[tuple[str, float, str, str]]:
    from playwright.sync_api import sync_playwright

    folder = write_explorer(Path(tempfile.mkdtemp(prefix="explorer-benchmark-")))
    rows = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        context = browser.new_context(offline=True)
        page = context.new_page()
        page.goto((folder / "harness.html").as_uri(), wait_until="load")
        one = page.evaluate(_ONE, {})
        modal = page.evaluate(_ONE, {"exact": False})
        six = page.evaluate(_SIX)
        rows.append(
            ("one configuration re-evaluated (with S and the exact settling time), median", one[0], "ms", "<= 5 ms")
        )
        rows.append(("  the same, best of 200", one[1], "ms", ""))
        rows.append(("one configuration, modal measures and S only, median", modal[0], "ms", ""))
        rows.append(("all six configurations with responses and one mode shape, median", six[0], "ms", "<= 50 ms"))
        rows.append(("  the same, best of 40", six[1], "ms", ""))
        context.close()
        loads, sizes = [], {}
        for _ in range(5):
            context = browser.new_context(offline=True, viewport={"width": 1400, "height": 900})
            page = context.new_page()
            page.on(
                "request",
                lambda request: (
                    sizes.setdefault(request.url, Path(unquote(urlparse(request.url).path)).stat().st_size)
                    if request.url.startswith("file://")
                    else None
                ),
            )
            page.goto((folder / "explorer.html").as_uri(), wait_until="load")
            page.wait_for_function("() => window.microscopeExplorer && window.microscopeExplorer.page")
            loads.append(page.evaluate("() => window.microscopeExplorer.page.interactiveAt"))
            context.close()
        browser.close()
    rows.append(
        (
            "time to interactive from file:// (navigation start to first results), median of 5",
            statistics.median(loads),
            "ms",
            "<= 1000 ms",
        )
    )
    rows.append(("  the same, best of 5", min(loads), "ms", ""))
    rows.append(
        (
            "bytes the page loads",
            float(sum(sizes.values())),
            "bytes",
            ", ".join(f"{Path(urlparse(u).path).name} {s}" for u, s in sorted(sizes.items())),
        )
    )
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="also write the table to this file")
    args = parser.parse_args(argv)
    rows = measure()
    lines = [
        f"Design explorer in headless Chromium ({CHROMIUM}), {time.strftime('%Y-%m-%d %H:%M')}, "
        f"{platform.node()} ({os.cpu_count()} cores, shared)",
        "",
        f"{'measure':<84} {'value':>10} {'unit':<6} goal / detail",
    ]
    for name, value, unit, goal in rows:
        lines.append(f"{name:<84} {value:>10.2f} {unit:<6} {goal}")
    lines.append("")
    lines.append("load average while measuring: " + " ".join(Path("/proc/loadavg").read_text().split()[:3]))
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
