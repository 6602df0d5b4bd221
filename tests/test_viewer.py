"""The replay viewer in a real headless Chromium (Debian's package, driven by Playwright), and
the movie export."""

import math
import os
import shutil

import pytest

import acoustic_duet as ad
from acoustic_duet.replay import frames_for, replay_data, write_html, write_movie

CHROMIUM = os.environ.get("DUET_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None and not os.environ.get("CI"):
    pytest.skip("no chromium here (apt-get install chromium); CI installs it", allow_module_level=True)

ROBOT_RGB = [(0x1F, 0x4E, 0x9C), (0xC0, 0x39, 0x2B)]


def scene():
    """Two hand-driven robots: robot 0 circles in the lower side while sounding every third
    cycle, robot 1 drives towards L2; 150 cycles in E01."""
    sim = ad.Simulation(environment="E01", seed=3, noise=False)
    sim.place(0, -5.0, -30.0, 0.3)
    sim.place(1, 6.0, 15.0, math.pi / 2)
    for k in range(150):
        sim.step([[1.0, 3.0], [2.0, 2.0]], [k % 3 == 0, False])
    return sim.trace()


@pytest.fixture(scope="module")
def frame():
    return scene()


@pytest.fixture(scope="module")
def page_url(frame, tmp_path_factory):
    path = tmp_path_factory.mktemp("viewer") / "replay.html"
    write_html(replay_data(frame, title="test scene"), path)
    return path.as_uri()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture
def page(browser, page_url):
    page = browser.new_page(viewport={"width": 1000, "height": 760})
    page.errors, page.requests = [], []
    page.on("console", lambda m: page.errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    page.on("request", lambda r: page.requests.append(r.url))
    page.goto(page_url)
    page.wait_for_function("window.replay !== undefined")
    yield page
    page.close()


def pixel(page, x, y):
    """RGB of the arena canvas at world point (x, y) cm."""
    return tuple(page.evaluate(
        """([x, y]) => { const [cx, cy] = window.replay.toCanvas(x, y);
             const d = document.getElementById('arena').getContext('2d').getImageData(Math.round(cx), Math.round(cy), 1, 1).data;
             return [d[0], d[1], d[2]]; }""", [x, y]))


def body_point(frame, n, i):
    """A point inside robot i's body at cycle n, off its white heading line."""
    x, y, h = frame[f"r{i}_x"][n], frame[f"r{i}_y"][n], frame[f"r{i}_heading"][n]
    return x - 0.5 * 5.8 * math.sin(h), y + 0.5 * 5.8 * math.cos(h)


def close(a, b, tol=40):
    return all(abs(p - q) <= tol for p, q in zip(a, b))


def test_loads_without_errors_or_network(page, page_url):
    assert page.errors == []
    assert page.requests == [page_url], "no request but the page itself"
    assert page.evaluate("window.replay.data.cycles") == 150


def test_canvas_shows_arena_zones_and_both_robots(page, frame):
    assert close(pixel(page, -20.0, 30.0), (255, 255, 255), 5), "white floor"
    assert close(pixel(page, 0.0, -55.0), (0x8C, 0x8C, 0x8C), 5), "E01: grey zone near L1"
    assert close(pixel(page, 0.0, 55.0), (0x14, 0x14, 0x14), 5), "E01: black zone near L2"
    for i in (0, 1):
        assert close(pixel(page, *body_point(frame, 0, i)), ROBOT_RGB[i]), f"robot {i}"


def test_play_advances_time(page):
    page.click("#play")
    page.wait_for_timeout(600)
    assert page.evaluate("window.replay.cycle") > 0
    assert page.evaluate("window.replay.playing")


def test_scrubbing_moves_the_robots_to_that_cycle(page, frame):
    page.locator("#scrub").fill("120")
    assert page.evaluate("window.replay.cycle") == 120
    for i in (0, 1):
        assert close(pixel(page, *body_point(frame, 120, i)), ROBOT_RGB[i]), f"robot {i} at cycle 120"
    # and the robot is no longer drawn where it was at the start
    x0, y0 = body_point(frame, 0, 1)
    assert not close(pixel(page, x0, y0), ROBOT_RGB[1])


def test_keyboard_controls(page):
    page.locator("#scrub").fill("50")
    page.keyboard.press("ArrowRight")
    assert page.evaluate("window.replay.cycle") == 51
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    assert page.evaluate("window.replay.cycle") == 49
    page.keyboard.press("Space")
    assert page.evaluate("window.replay.playing")
    page.keyboard.press("Space")
    assert not page.evaluate("window.replay.playing")


def test_status_shows_speaker_and_environment(page, frame):
    page.locator("#scrub").fill("3")
    assert page.inner_text("#sp0") == ("ON" if frame.r0_speaker[3] else "off")
    assert "E01" in page.inner_text("#status")


def test_gif_has_the_expected_number_of_frames(frame, tmp_path):
    from PIL import Image

    data = replay_data(frame)
    path, frames = write_movie(data, tmp_path / "m.gif", fps=10, speed=5.0)
    expected = len(frames_for(150, 10, 5.0, 0.1))
    assert frames == expected == 31, "every 5th cycle of 150, and the last"
    with Image.open(path) as gif:
        assert gif.n_frames == expected


def test_mp4_without_ffmpeg_is_a_clear_error(frame, tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(ValueError, match="ffmpeg"):
        write_movie(replay_data(frame), tmp_path / "m.mp4")


def test_replay_cli_from_a_trace_file(duet, frame, tmp_path):
    frame.to_csv(tmp_path / "t.csv", index=False)
    duet("replay", "--trace", tmp_path / "t.csv", "--out", tmp_path / "r.html", check=True)
    text = (tmp_path / "r.html").read_text()
    assert '"cycles":150' in text
    assert "http://" not in text and "https://" not in text, "nothing to fetch"
    bad = duet("movie", "--trace", tmp_path / "t.csv", "--out", tmp_path / "m.avi")
    assert bad.returncode != 0 and ".gif or .mp4" in bad.stderr and "Traceback" not in bad.stderr
