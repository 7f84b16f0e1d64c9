"""The 3D replay page in a real browser: headless Chromium, networking disabled.

Skipped where no Chromium is installed (CI installs the Debian package in .ci/run).
"""

import json
import shutil
import subprocess

import numpy as np
import pytest

from .conftest import run_cli

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on PATH (apt-get install chromium)")
OFFLINE = ["--proxy-server=socks5://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
           "--host-resolver-rules=MAP * ~NOTFOUND", "--disable-background-networking", "--no-first-run"]
SIZE = (1000, 700)


def screenshot(page, out, fragment: str = "", budget_ms: int = 3000) -> np.ndarray:
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           *OFFLINE, f"--window-size={SIZE[0]},{SIZE[1]}", f"--virtual-time-budget={budget_ms}",
           f"--screenshot={out}", page.as_uri() + fragment]
    subprocess.run(cmd, capture_output=True, timeout=120, check=False)
    assert out.is_file(), f"no screenshot from {' '.join(cmd)}"
    from PIL import Image

    return np.asarray(Image.open(out).convert("RGB"), dtype=int)


def drawn_fraction(img: np.ndarray) -> float:
    """Pixels of the 3D view (title and timeline bar cropped) that differ from their row's
    most common colour: the background is a vertical gradient, so a blank canvas gives ~0."""
    view = img[40:-80]
    differ = 0
    for row in view:
        colours, counts = np.unique(row, axis=0, return_counts=True)
        differ += int(np.sum(np.abs(row - colours[np.argmax(counts)]).sum(axis=1) > 30))
    return differ / (view.shape[0] * view.shape[1])


@pytest.fixture(scope="module")
def door_page(planned, tmp_path_factory):
    folder = tmp_path_factory.mktemp("browser")
    base = folder / "door"
    status, _, err = run_cli("show", str(planned("door_corridor")), "--out", str(base))
    assert status == 0, err
    status, out, err = run_cli("export", str(planned("door_corridor")))
    durations = [a["duration_s"] for a in json.loads(out)["actions"]]
    return base.with_suffix(".html"), durations


def test_page_is_small_and_self_contained(door_page):
    page, _ = door_page
    text = page.read_text()
    assert page.stat().st_size < 5_000_000
    assert "<script src" not in text and "<link " not in text  # nothing to fetch
    assert "MeshCat.Viewer" in text and "SMMP_COMMANDS" in text


def test_replay_draws_the_scene_and_plays(door_page, tmp_path):
    page, durations = door_page
    t1, t2 = 0.4 * durations[0], durations[0] + 0.6 * durations[1]  # inside the pick, inside the place
    a = screenshot(page, tmp_path / "t1.png", f"#t={t1:.2f}")
    b = screenshot(page, tmp_path / "t2.png", f"#t={t2:.2f}")
    assert drawn_fraction(a) > 0.05 and drawn_fraction(b) > 0.05, "the canvas is blank"
    changed = np.mean(np.abs(a - b).sum(axis=2) > 30)
    assert changed > 0.002, f"the two moments look the same ({changed:.4%} of pixels differ)"


def test_replay_autoplays(door_page, tmp_path):
    page, _ = door_page
    early = screenshot(page, tmp_path / "early.png", budget_ms=300)
    late = screenshot(page, tmp_path / "late.png", budget_ms=4000)
    view = (slice(40, -80), slice(None))
    assert np.mean(np.abs(early[view] - late[view]).sum(axis=2) > 30) > 0.002, "the animation does not start by itself"
