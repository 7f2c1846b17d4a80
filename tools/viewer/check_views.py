"""Screenshot check of dnmm's viewer layout, as a user sees it.

Renders a run in Rerun's native viewer (headless, one screenshot of the window and one of each
paper-figure view) and in the bundled web viewer that `dnmm run --web` serves (headless Chromium,
software WebGL), and fails if a figure view is missing or empty, or if a plot is flat where the
run's CSV is not: each engine's curve must span the height that its share of the CSV's range
gives it, unless the other engine's curve covers it. The figure views are found by name and
origin in the recording's blueprint; in the web viewer they are cut from the page at the
rectangles the native window gave (the two render the same layout at the same size).

    check_views.py native [--window WxH] RUN.rrd RUN.csv OUT_DIR
    check_views.py web URL RUN.rrd RUN.csv OUT_DIR   (after `native` wrote OUT_DIR/rects.json)

The native viewer's screenshots stay in OUT_DIR: native.png (the window) and native-robot.png
(the 3D view), which `.ci/screenshot` turns into the README's and docs' pictures.

Needs rerun-sdk (the viewer's version), numpy, pillow and, for `web`, playwright with Debian's
/usr/bin/chromium.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
from PIL import Image

WINDOW = (1280, 720)
# Series colours of the two engines (crates/viz): ideal blue, physical orange; the desired paths
# are green.
ENGINE_RGB = {"ideal": (120, 170, 255), "physical": (255, 150, 60)}
DESIRED_RGB = (80, 220, 120)
HUE_TOLERANCE_DEG = 12.0
# The view origin of each paper figure and the CSV columns it draws.
FIGURES = {
    "/figs/platform_path": ("Fig 6", ("x", "y")),
    "/plots/platform/l": ("Fig 7", ("l",)),
    "/plots/platform/theta_err": ("Fig 8", ("theta_err",)),
    "/plots/arm/x_err": ("Fig 9", ("ee_x_err",)),
    "/plots/arm/z_err": ("Fig 10", ("ee_z_err",)),
    "/plots/arm/theta_m_err": ("Fig 11", ("theta_m_err",)),
    "/figs/arm_path": ("Fig 12", ("ee_x", "ee_z")),
    "/plots/arm/l_m": ("Fig 13", ("l_m",)),
}
# The 3D view that follows the robot: (name up to its first comma, origin).
ROBOT_VIEW = ("Robot", "/world")
# Rows a plot gives its data: the view minus the time axis labels and egui's margins.
PLOT_HEIGHT_SHARE = 0.8


QUIET = False


def say(line: str) -> None:
    if not QUIET:
        print(line)


def fail(msg: str) -> None:
    sys.exit(f"viewer check: {msg}")


def figure_views(rrd: Path) -> dict[str, tuple[str, str]]:
    """{view id: (name, origin)} of the paper-figure views and the robot's 3D view in the
    recording's blueprint."""
    from rerun.experimental import RrdReader

    reader = RrdReader(rrd)
    blueprints = reader.blueprints()
    if not blueprints:
        fail(f"{rrd} has no blueprint")
    views = {}
    for chunk in reader.stream(store=blueprints[0]).to_chunks():
        path = str(chunk.entity_path)
        if not path.startswith("/view/") or path.count("/") != 2:
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "ViewBlueprint:display_name" not in names:
            continue
        name = batch.column(names.index("ViewBlueprint:display_name"))[0][0].as_py()
        origin = batch.column(names.index("ViewBlueprint:space_origin"))[0][0].as_py()
        if origin in FIGURES or (origin, name.split(",")[0]) == ROBOT_VIEW[::-1]:
            views[path.removeprefix("/view/")] = (name, origin)
    missing = [f"{fig} ({o})" for o, (fig, _) in FIGURES.items() if o not in {v[1] for v in views.values()}]
    missing += [] if any(o == ROBOT_VIEW[1] for _, o in views.values()) else ["the robot's 3D view"]
    if missing:
        fail(f"the blueprint of {rrd} has no view for {', '.join(missing)}")
    return views


def read_csv(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """{engine: {column: values}} for the figure columns."""
    columns = {c for _, cols in FIGURES.values() for c in cols} | {"t"}
    rows: dict[str, dict[str, list[float]]] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            per = rows.setdefault(row["engine"], {c: [] for c in columns})
            for c in columns:
                per[c].append(float(row[c]))
    if set(rows) != set(ENGINE_RGB):
        fail(f"{path} has engines {sorted(rows)}, the check needs {sorted(ENGINE_RGB)}")
    return {e: {c: np.array(v) for c, v in cols.items()} for e, cols in rows.items()}


def colour_mask(img: np.ndarray, rgb: tuple[int, int, int]) -> np.ndarray:
    """Pixels of that colour's hue and saturation at any brightness: lines are antialiased onto
    the background and dimmed by the renderer's colour space."""

    def hsv(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = a.astype(np.float64) / 255.0
        mx, mn = a.max(axis=-1), a.min(axis=-1)
        delta = np.where(mx > mn, mx - mn, 1.0)
        r, g, b = a[..., 0], a[..., 1], a[..., 2]
        hue = np.where(mx == r, (g - b) / delta % 6, np.where(mx == g, (b - r) / delta + 2, (r - g) / delta + 4))
        return 60.0 * hue, np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-9), 0.0), mx

    h, s, v = hsv(img)
    h0, s0, _ = hsv(np.array(rgb))
    dh = np.abs((h - h0 + 180.0) % 360.0 - 180.0)
    return (dh <= HUE_TOLERANCE_DEG) & (s >= 0.6 * s0) & (v >= 0.25)


def check_series(name: str, img: np.ndarray, data: dict[str, np.ndarray]) -> list[str]:
    """Problems of one time-series view against its CSV column, per engine. Where the other
    engine's curve lies within two pixels, it is drawn over this one: only the samples where the
    two part are expected to show."""
    h, w = img.shape[:2]
    lo = min(v.min() for v in data.values())
    hi = max(v.max() for v in data.values())
    px_per_unit = PLOT_HEIGHT_SHARE * h / (hi - lo) if hi > lo else 0.0
    problems = []
    notes = []
    for engine, values in data.items():
        other = next(v for e, v in data.items() if e != engine)
        n = min(len(values), len(other))
        apart = np.abs(values[:n] - other[:n]) * px_per_unit > 2.0
        shown = values[:n][apart]
        expected_px = float(np.ptp(shown)) * px_per_unit if shown.size else 0.0
        expected_cols = apart.mean() * w
        mask = colour_mask(img, ENGINE_RGB[engine])
        rows = np.nonzero(mask.any(axis=1))[0]
        cols = int(mask.any(axis=0).sum())
        span_px = int(rows.max() - rows.min() + 1) if rows.size else 0
        notes.append(
            f"{engine} {cols} columns ({expected_cols:.0f} apart from the other), "
            f"{span_px} rows (CSV: {expected_px:.0f})"
        )
        if expected_cols >= 10 and cols < 0.3 * expected_cols:
            problems.append(f"{name}: no {engine} curve ({cols} columns where the CSV shows {expected_cols:.0f})")
        elif expected_px > 8 and span_px < 0.5 * expected_px - 3:
            problems.append(
                f"{name}: the {engine} curve spans {span_px} rows where the CSV gives it "
                f"{expected_px:.0f} (flat)"
            )
    # Both curves together, wherever they lie: they must cross the plot and span the CSV's range.
    both = colour_mask(img, ENGINE_RGB["ideal"]) | colour_mask(img, ENGINE_RGB["physical"])
    rows = np.nonzero(both.any(axis=1))[0]
    cols = int(both.any(axis=0).sum())
    span_px = int(rows.max() - rows.min() + 1) if rows.size else 0
    expected_px = (hi - lo) * px_per_unit
    if cols < 0.3 * w:
        problems.append(f"{name}: the curves cross {cols} of the plot's {w} columns")
    elif expected_px > 8 and span_px < 0.5 * expected_px - 3:
        problems.append(f"{name}: the curves span {span_px} rows where the CSV gives {expected_px:.0f} (flat)")
    say(f"  {name}: {'; '.join(notes)}")
    return problems


def check_path(name: str, img: np.ndarray, data: dict[str, tuple[np.ndarray, np.ndarray]]) -> list[str]:
    """Problems of one 2D figure: the desired path and each engine's track must be drawn."""
    problems = []
    desired = colour_mask(img, DESIRED_RGB).sum()
    notes = [f"desired {int(desired)} px"]
    if desired < 20:
        problems.append(f"{name}: no desired path")
    for engine, (xs, ys) in data.items():
        mask = colour_mask(img, ENGINE_RGB[engine])
        rows, cols = np.nonzero(mask)
        extent = int(max(np.ptp(rows), np.ptp(cols))) + 1 if rows.size else 0
        moved = float(np.hypot(np.ptp(xs), np.ptp(ys)))
        notes.append(f"{engine} {int(mask.sum())} px over {extent} px (CSV: {moved:.3f} m)")
        if moved > 0 and extent < 5:
            problems.append(f"{name}: no {engine} track (the CSV's moves {moved:.3f} m)")
    say(f"  {name}: {'; '.join(notes)}")
    return problems


def check_robot(name: str, img: np.ndarray) -> list[str]:
    """The 3D view must show both robots: the physical one opaque orange, its ideal twin blue."""
    counts = {e: int(colour_mask(img, rgb).sum()) for e, rgb in ENGINE_RGB.items()}
    say(f"  {name.split(',')[0]} (3D): " + ", ".join(f"{e} {n} px" for e, n in counts.items()))
    return [f"{name.split(',')[0]}: no {e} robot" for e, n in counts.items() if n < 300]


def file_name(origin: str) -> str:
    return "robot" if origin == ROBOT_VIEW[1] else f"fig{figure_number(origin)}"


def figure_number(origin: str) -> int:
    return int(FIGURES[origin][0].split()[1]) if origin in FIGURES else 0


def check_views(images: dict[str, np.ndarray], views: dict[str, tuple[str, str]], table) -> None:
    problems = view_problems(images, views, table)
    if problems:
        fail("\n  " + "\n  ".join(problems))


def view_problems(images: dict[str, np.ndarray], views: dict[str, tuple[str, str]], table) -> list[str]:
    problems = []
    for vid, (name, origin) in sorted(views.items(), key=lambda kv: figure_number(kv[1][1])):
        img = images[vid]
        if origin == ROBOT_VIEW[1]:
            problems += check_robot(name, img)
            continue
        cols = FIGURES[origin][1]
        distinct = len(np.unique(img.reshape(-1, 3), axis=0))
        if distinct < 2:
            problems.append(f"{name}: empty ({distinct} colours)")
            continue
        if len(cols) == 2:
            problems += check_path(name, img, {e: (t[cols[0]], t[cols[1]]) for e, t in table.items()})
        else:
            problems += check_series(name, img, {e: t[cols[0]] for e, t in table.items()})
    return problems


def draw_series(data: dict[str, np.ndarray], flatten: str | None = None, leave_out: str | None = None) -> np.ndarray:
    """A plot of `data` as the viewer draws one (a view's size, black, 2-px lines), with one
    engine's curve flattened or left out."""
    from PIL import ImageDraw

    h, w = 130, 282
    img = Image.new("RGB", (w, h))
    pen = ImageDraw.Draw(img)
    lo = min(v.min() for v in data.values())
    hi = max(v.max() for v in data.values())
    for engine, values in data.items():
        if engine == leave_out:
            continue
        ys = np.full_like(values, values.mean()) if engine == flatten else values
        rows = 0.1 * h + PLOT_HEIGHT_SHARE * h * (hi - ys) / (hi - lo)
        cols = np.linspace(0, w - 1, len(ys))
        pen.line(list(zip(cols, rows)), fill=ENGINE_RGB[engine], width=2)
    return np.asarray(img)


def grid_only() -> np.ndarray:
    """An empty plot: grey grid lines and tick labels, no series."""
    from PIL import ImageDraw

    img = Image.new("RGB", (282, 130))
    pen = ImageDraw.Draw(img)
    for y in range(10, 130, 30):
        pen.line([(0, y), (281, y)], fill=(60, 60, 60))
    for x in range(20, 282, 80):
        pen.line([(x, 0), (x, 129)], fill=(60, 60, 60))
        pen.text((x, 118), "+1s", fill=(200, 200, 200))
    return np.asarray(img)


def selftest(table) -> None:
    """The check must pass plots drawn from the CSV and fail an empty, a flat and a one-engine
    plot of the same data and a path figure without tracks: else it could not catch a broken
    view."""
    from PIL import ImageDraw

    data = {e: t["l"] for e, t in table.items()}
    # Where the engines agree, each hides the other: the curves together must still be there.
    agreeing = {e: data["physical"] for e in data}
    agreeing_table = {e: {**t, "l": agreeing[e]} for e, t in table.items()}
    no_tracks = Image.new("RGB", (282, 130))
    ImageDraw.Draw(no_tracks).line([(0, 129), (281, 0)], fill=DESIRED_RGB, width=2)
    fig7 = ("Fig 7 self-test", "/plots/platform/l")
    fig6 = ("Fig 6 self-test", "/figs/platform_path")
    # case: (image, view, CSV, whether it passes)
    cases = {
        "drawn from the CSV": (draw_series(data), fig7, table, True),
        "empty": (np.zeros((130, 282, 3), dtype=np.uint8), fig7, table, False),
        "with its grid but no data": (grid_only(), fig7, table, False),
        "physical flat": (draw_series(data, flatten="physical"), fig7, table, False),
        "no ideal curve": (draw_series(data, leave_out="ideal"), fig7, table, False),
        "of agreeing engines": (draw_series(agreeing), fig7, agreeing_table, True),
        "of agreeing engines, flat": (
            draw_series(agreeing, flatten="physical", leave_out="ideal"),
            fig7,
            agreeing_table,
            False,
        ),
        "of agreeing engines, with its grid but no data": (grid_only(), fig7, agreeing_table, False),
        "of a path without tracks": (np.asarray(no_tracks), fig6, table, False),
    }
    global QUIET
    for case, (img, view, csv_table, should_pass) in cases.items():
        QUIET = True
        problems = view_problems({"v": img}, {"v": view}, csv_table)
        QUIET = False
        if bool(problems) == should_pass:
            fail(f"self-test: a plot {case} {'fails' if should_pass else 'passes'}: {problems}")
    print(
        "self-test: the check passes plots drawn from the CSV and fails empty, flat and "
        "one-engine plots and a path figure without tracks"
    )


def wait_for_port(port: int, timeout_s: float, process: subprocess.Popen, log: Path) -> None:
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if process.poll() is not None:
            fail(f"the viewer exited with {process.returncode}:\n{log.read_text()[-2000:]}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    fail(f"nothing listens on port {port} after {timeout_s:.0f} s")


def settled(shoot, interval_s: float, timeout_s: float) -> np.ndarray:
    """Shoots until three shots `interval_s` apart agree and show more than a blank window (the
    data has arrived); returns the last."""
    deadline = time.time() + timeout_s
    last, equal = shoot(), 0
    while time.time() < deadline:
        time.sleep(interval_s)
        now = shoot()
        blank = len(np.unique(now[::4, ::4].reshape(-1, 3), axis=0)) < 50
        equal = equal + 1 if not blank and now.shape == last.shape and np.array_equal(now, last) else 0
        if equal == 2:
            return now
        last = now
    fail(f"the viewer still changes after {timeout_s:.0f} s")
    raise AssertionError


def load_rgb(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def locate(view: np.ndarray, full: np.ndarray) -> tuple[int, int]:
    """Top-left corner of `view` in `full` (the same frame of the same viewer)."""
    h, w = view.shape[:2]
    gray_v = view.astype(np.int32).sum(axis=2)
    gray_f = full.astype(np.int32).sum(axis=2)
    row = int(np.argmax([len(np.unique(r)) for r in gray_v]))
    windows = np.lib.stride_tricks.sliding_window_view(gray_f, w, axis=1)
    best, where = None, (0, 0)
    for y in range(row, full.shape[0] - (h - row) + 1):
        hits = np.nonzero((np.abs(windows[y] - gray_v[row]) <= 3).all(axis=1))[0]
        for x in hits:
            top = y - row
            err = np.abs(gray_f[top : top + h, x : x + w] - gray_v).mean()
            if best is None or err < best:
                best, where = err, (top, int(x))
    if best is None or best > 3:
        fail("a figure view's screenshot is not found in the window's")
    return where


def native(rrd: Path, table, out: Path) -> None:
    from rerun.experimental import ViewerClient

    views = figure_views(rrd)
    port = free_port()
    log = open(out / "native-viewer.log", "w")
    viewer = subprocess.Popen(
        ["rerun", str(rrd), "--headless", "--port", str(port), "--window-size", "x".join(map(str, WINDOW))],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        wait_for_port(port, 120, viewer, out / "native-viewer.log")
        client = ViewerClient.connect(f"rerun+http://127.0.0.1:{port}/proxy")

        def shot(path: Path, view: str | None = None) -> np.ndarray:
            # A view the layout does not show never answers: give each request a deadline. The
            # viewer writes the file after it answers.
            path = path.resolve()
            path.unlink(missing_ok=True)
            done = threading.Event()
            error: list[Exception] = []

            def request() -> None:
                try:
                    client.save_screenshot(str(path), view)
                except Exception as e:  # noqa: BLE001 - reported below
                    error.append(e)
                done.set()

            threading.Thread(target=request, daemon=True).start()
            deadline = time.time() + 60
            while time.time() < deadline:
                if error:
                    fail(f"the viewer refused a screenshot of view {view}: {error[0]}")
                if done.is_set() and path.exists():
                    try:
                        return load_rgb(path)
                    except OSError:
                        pass
                time.sleep(0.2)
            fail(f"the viewer gave no screenshot of view {view} in 60 s (not shown?)")
            raise AssertionError

        full = settled(lambda: shot(out / "native.png"), 2.0, 180)
        images = {vid: shot(out / f"native-{file_name(origin)}.png", vid) for vid, (_, origin) in views.items()}
    finally:
        # The pip launcher forks the viewer binary: stop the whole group.
        os.killpg(viewer.pid, signal.SIGTERM)
        try:
            viewer.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(viewer.pid, signal.SIGKILL)
            viewer.wait()
        log.close()
    rects = {}
    for vid, img in images.items():
        top, left = locate(img, full)
        rects[views[vid][1]] = [top, left, img.shape[0], img.shape[1]]
    (out / "rects.json").write_text(json.dumps({"window": list(WINDOW), "views": rects}, indent=1))
    print(f"native viewer ({WINDOW[0]}x{WINDOW[1]}): {len(views) - 1} figure views and the robot's")
    check_views(images, views, table)


def web(url: str, rrd: Path, table, out: Path) -> None:
    from playwright.sync_api import sync_playwright

    views = figure_views(rrd)
    layout = json.loads((out / "rects.json").read_text())
    if tuple(layout["window"]) != WINDOW:
        fail(f"the native views were measured at {layout['window']}, the web check runs at {list(WINDOW)}")
    rects = layout["views"]
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path="/usr/bin/chromium",
            headless=True,
            args=[
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                "--disable-quic",
            ],
        )
        page = browser.new_page(viewport={"width": WINDOW[0], "height": WINDOW[1]})
        page.goto(url)
        started = time.time()

        def shoot() -> np.ndarray:
            page.screenshot(path=str(out / "web.png"))
            return load_rgb(out / "web.png")

        # Software WebGL draws a frame in about a second and the viewer takes in the stream
        # between frames: wait until the figures stop changing.
        full = settled(shoot, 15.0, 600)
        browser.close()
    print(f"web viewer ({WINDOW[0]}x{WINDOW[1]}): settled after {time.time() - started:.0f} s")
    images = {}
    for vid, (_, origin) in views.items():
        top, left, h, w = rects[origin]
        images[vid] = full[top : top + h, left : left + w]
        Image.fromarray(images[vid]).save(out / f"web-{file_name(origin)}.png")
    same_as_native(images, views, out)
    check_views(images, views, table)


def same_as_native(images: dict[str, np.ndarray], views: dict[str, tuple[str, str]], out: Path) -> None:
    """Each web view must draw the engines' curves where the native view draws them (the themes
    differ, the hues do not): else the page shows another layout, or no recording."""
    problems = []
    for vid, (name, origin) in views.items():
        if origin == ROBOT_VIEW[1]:
            # The translucent twin takes the theme's background colour: compared by the check.
            continue
        native_img = load_rgb(out / f"native-{file_name(origin)}.png")
        # Both engines' curves together: where they agree one hides the other, and which one
        # shows at the edges is the renderer's choice. Each engine's own curve is checked in
        # the web view by check_views.
        a = np.zeros(native_img.shape[:2], dtype=bool)
        b = np.zeros(images[vid].shape[:2], dtype=bool)
        for rgb in ENGINE_RGB.values():
            a |= colour_mask(native_img, rgb)
            b |= colour_mask(images[vid], rgb)
        score = 1.0
        if a.sum() >= 20:
            # Within 3 px: antialiasing and line widths differ between the two renderers.
            near = np.zeros_like(b)
            for dy in range(-3, 4):
                for dx in range(-3, 4):
                    near |= np.roll(np.roll(b, dy, axis=0), dx, axis=1)
            score = float((a & near).sum() / a.sum())
        say(f"  {name}: {100 * score:.0f} % of the native view's curves drawn in the web view")
        if score < 0.6:
            problems.append(f"{name}: the web view draws {100 * score:.0f} % of what the native one does")
    if problems:
        fail("the web viewer shows another picture:\n  " + "\n  ".join(problems))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="viewer", required=True)
    for name in ("native", "web"):
        p = sub.add_parser(name)
        if name == "web":
            p.add_argument("url", help="the web viewer's URL, as `dnmm run --web` prints it")
        p.add_argument("rrd", type=Path, help="the recording (its blueprint names the views)")
        p.add_argument("csv", type=Path, help="the same run's CSV")
        p.add_argument("out", type=Path, help="where the screenshots go")
    sub.choices["native"].add_argument("--window", default="1280x720", help="window size WxH")
    args = parser.parse_args()
    table = read_csv(args.csv)
    if args.viewer == "native":
        global WINDOW
        WINDOW = tuple(int(v) for v in args.window.split("x"))
        args.out.mkdir(parents=True, exist_ok=True)
        selftest(table)
        native(args.rrd, table, args.out)
    else:
        web(args.url, args.rrd, table, args.out)
    print("viewer check: every figure view shows its data")


if __name__ == "__main__":
    main()
