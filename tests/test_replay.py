"""The 3D replay (:mod:`wbj.replay`): files, bad input, and what a browser shows.

The browser tests open the replay files in headless Chromium (Debian's ``chromium``, driven over
its DevTools pipe by :mod:`wbj.replay.browser`). They skip where no Chromium binary exists, and
fail instead when ``CI`` is set (CI installs it: ``.ci/run``).
"""

from __future__ import annotations

import json
import os
import re
import types
from dataclasses import replace

import numpy as np
import pytest

import wbj
from wbj import kinematics
from wbj.cases import Case, paper_case
from wbj.experiments.reproduce import QUICK_PROTOCOL
from wbj.model import BODY_BOX, LEGS, Q_NOMINAL, TORQUE_LIMIT
from wbj.replay import compare_html, replay, replay_run, to_html, walk_to_html
from wbj.replay.browser import Browser, find_chromium
from wbj.replay.html import page_html
from wbj.results import SimResult
from wbj.rotations import rot_y

READY = "window.wbjReplay && window.wbjReplay.ready"
MAX_BYTES_15S = 10 * 1024 * 1024  # [bytes] the limit for a 15 s case at 30 fps


# ---------------------------------------------------------------------------- results to replay
def synthetic_result(
    duration: float = 1.0,
    dt: float = 0.001,
    travel: float = 0.08,
    fall_at: float | None = None,
    name: str = "synthetic",
) -> SimResult:
    """A SimResult from made-up logs: LittleDog in its nominal posture, its body moving
    ``travel`` [m] along x over ``duration`` [s]; from ``fall_at`` [s] on it is pitched 60 deg
    (a tilt fall)."""
    t = np.arange(round(duration / dt) + 1) * dt
    n = len(t)
    x_b = np.zeros((n, 3))
    x_b[:, 0] = travel * t / duration
    x_b[:, 2] = 0.135
    R_b = np.repeat(np.eye(3)[None], n, axis=0)
    if fall_at is not None:
        R_b[t >= fall_at] = rot_y(np.radians(60.0))
    q_a = np.repeat(Q_NOMINAL[None], n, axis=0)
    feet = np.array([kinematics.world_points(x_b[k], R_b[k], q_a[k]).feet_world for k in range(n)])
    com = np.array([kinematics.world_points(x_b[k], R_b[k], q_a[k]).com_world for k in range(n)])
    force = np.zeros((n, 4, 3))
    force[:, :, 2] = 6.7
    force[t > 0.5 * duration, 0, 2] = 0.0  # FL lifts half way
    case = Case(name=name, stance=LEGS, tracked="com", duration=duration,
                trajectory=lambda s: np.array([travel * s / duration, 0.0, 0.0]))  # fmt: skip
    return SimResult.from_logs(
        case, "hybrid", t=t, desired=com + np.array([0.0, 0.002, 0.0]), actual=com, com=com,
        q_a=q_a, q_cmd=q_a, tau=np.zeros((n, 12)), x_b=x_b, body_height=x_b[:, 2], R_b=R_b,
        contact_force=force, contact_point=feet, non_foot_contact=np.zeros(n, dtype=bool),
        torque_limit=TORQUE_LIMIT,
    )  # fmt: skip


@pytest.fixture(scope="module")
def moving() -> SimResult:
    return synthetic_result()


@pytest.fixture(scope="module")
def falling() -> SimResult:
    r = synthetic_result(fall_at=0.6, name="falls")
    assert r.fell and r.fall_time == pytest.approx(0.6) and "tilt" in r.fall_reason
    return r


@pytest.fixture(scope="module")
def simulated() -> SimResult:
    """A real run, short: case 1, hybrid, the quick preparation and 0.3 s of the case."""
    return wbj.simulate(
        paper_case(1), "hybrid", protocol=replace(QUICK_PROTOCOL, max_case_time=0.3)
    )


@pytest.fixture(scope="module")
def walked():
    """A real walk, short: one crawl step on seeded rough terrain."""
    from wbj.locomotion import walk

    return walk("rough", seed=3, steps=1, controller="hybrid")


# ---------------------------------------------------------------------------- files, no browser
def test_a_result_writes_one_self_contained_file(tmp_path, simulated):
    path = simulated.to_html(tmp_path / "run.html", engine="pybullet")
    text = path.read_text()
    assert text.startswith("<!DOCTYPE html>")
    # every script inline: no script, style sheet or image fetched from anywhere
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)=", text)
    assert "pybullet" in text and "case1" in text and "hybrid" in text


def test_the_same_result_gives_the_same_bytes(moving):
    run = replay_run(moving)
    assert page_html([run], 30.0) == page_html([replay_run(moving)], 30.0)


def test_a_15_s_case_at_30_fps_stays_under_10_mb(tmp_path):
    path = to_html(synthetic_result(duration=15.0), tmp_path / "long.html", fps=30.0)
    size = path.stat().st_size
    print(f"15 s case at 30 fps: {size} bytes ({size / 2**20:.2f} MiB)")
    assert size <= MAX_BYTES_15S


def test_the_frames_are_logged_samples_at_the_frame_rate(moving):
    run = replay_run(moving, fps=20.0)
    assert len(run.t) == 21 and run.t[-1] == pytest.approx(1.0)
    k = np.searchsorted(moving.t, 0.5 - 1e-12)
    np.testing.assert_array_equal(run.x_b[10], moving.x_b[k])
    assert run.down[-1].tolist() == [False, True, True, True]  # FL in the air at the end


def test_a_walk_replays_with_its_terrain_blocks(tmp_path, walked):
    run = replay_run(walked)
    assert len(run.terrain) == len(walked.terrain_map.blocks()) > 0
    assert run.q_a.shape == (len(run.t), 12)
    path = walk_to_html(walked, tmp_path / "walk.html", fps=10.0)
    assert "rough (seed 3)" in path.read_text()


def test_a_path_that_cannot_be_written_is_a_value_error_and_writes_nothing(tmp_path, moving):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    for bad in (blocker / "run.html", tmp_path / "missing" / "run.html", tmp_path):
        with pytest.raises(ValueError, match="cannot write the replay"):
            to_html(moving, bad)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_a_result_with_no_samples_is_a_value_error_and_writes_nothing(tmp_path):
    empty = types.SimpleNamespace(t=np.zeros(0))
    with pytest.raises(ValueError, match="no samples"):
        to_html(empty, tmp_path / "empty.html")
    from wbj.locomotion.log import WalkLog
    from wbj.locomotion.terrain import FlatTerrain

    walk = types.SimpleNamespace(trace=WalkLog().trace(), terrain_map=FlatTerrain())
    with pytest.raises(ValueError, match="no samples"):
        walk_to_html(walk, tmp_path / "empty_walk.html")
    with pytest.raises(ValueError, match="fps"):
        to_html(synthetic_result(0.1), tmp_path / "x.html", fps=0.0)
    assert list(tmp_path.iterdir()) == []


def test_jupyter_gets_an_iframe_with_the_whole_page(moving):
    shown = replay(moving)._repr_html_()
    assert shown.startswith("<iframe srcdoc=") and "&lt;!DOCTYPE html&gt;" in shown


def test_walk_command_rejects_an_unwritable_html_path_before_walking(tmp_path, capsys):
    from wbj.experiments import walk as walk_cli

    assert walk_cli.main(["--steps", "1", "--html", str(tmp_path / "no" / "w.html")]) == 2
    assert "cannot write the replay" in capsys.readouterr().err


def test_view_opens_a_file_or_an_index_of_a_folder(tmp_path, capsys, moving, falling):
    from wbj.replay import view

    to_html(moving, tmp_path / "a.html")
    assert view.main([str(tmp_path), "--no-open"]) == 0
    assert capsys.readouterr().out.strip().endswith("a.html")  # one replay: that one
    to_html(falling, tmp_path / "b.html")
    assert view.main([str(tmp_path), "--no-open"]) == 0
    out = capsys.readouterr().out
    assert "falls hybrid" in out and out.strip().endswith("index.html")
    index = (tmp_path / "index.html").read_text()
    assert 'href="a.html"' in index and 'href="b.html"' in index
    assert view.main([str(tmp_path), "--pick", "2", "--no-open"]) == 0
    assert capsys.readouterr().out.strip().endswith("b.html")
    assert view.main([str(tmp_path / "nothing.html"), "--no-open"]) == 2


# ---------------------------------------------------------------------------- in a browser
@pytest.fixture(scope="module")
def browser():
    if find_chromium() is None:
        if os.environ.get("CI"):
            pytest.fail("CI is set but no Chromium binary exists (.ci/run installs chromium)")
        pytest.skip("no Chromium binary (/usr/bin/chromium): apt-get install chromium")
    with Browser(800, 600) as b:
        yield b


def _open(browser: Browser, path) -> None:
    browser.console_errors.clear()
    browser.requests.clear()
    browser.open(path, READY)
    browser.settle()


def _at(browser: Browser, t: float) -> np.ndarray:
    browser.evaluate(f"wbjReplay.seek({t})")
    browser.settle()
    return browser.screenshot().astype(int)


def _only(browser: Browser, layers: tuple[str, ...], legs: bool = True) -> None:
    """Show only ``layers`` (and of the robot, without its legs if not ``legs``)."""
    for name in browser.evaluate("wbjReplay.meta.layers"):
        browser.evaluate(f"wbjReplay.setLayer({json.dumps(name)}, {json.dumps(name in layers)})")
    for leg in LEGS:
        browser.evaluate(
            f'wbjReplay.viewer.set_property(["replay", "run0", "robot", "{leg}"], "visible", '
            f"{json.dumps(legs)})"
        )


def _bare(browser: Browser, bare: bool = True) -> None:
    """Hide (or show again) what the page draws over the 3D view: caption, bar, menu."""
    show = "none" if bare else ""
    browser.evaluate(
        "['wbj-caption', 'wbj-bar', 'wbj-banner'].forEach(function (id) {"
        f" document.getElementById(id).style.visibility = '{'hidden' if bare else ''}'; }});"
        f" wbjReplay.viewer.gui.domElement.style.display = '{show}';"
    )


def _changed(a: np.ndarray, b: np.ndarray) -> int:
    """The number of pixels where two screenshots differ visibly (a channel by more than 40)."""
    return int((np.abs(a - b).max(axis=2) > 40).sum())


def _box(image: np.ndarray, background: np.ndarray) -> np.ndarray:
    """(4,) [px] x_min, y_min, x_max, y_max of the pixels where ``image`` differs."""
    mask = np.abs(image - background).max(axis=2) > 40
    assert mask.sum() > 200, "the robot drew almost no pixels"
    ys, xs = np.nonzero(mask)
    return np.array([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1], dtype=float)


def test_the_page_loads_with_no_console_error_and_no_request(browser, tmp_path, simulated, walked):
    for name, write in (
        ("run.html", lambda p: simulated.to_html(p)),
        ("walk.html", lambda p: walk_to_html(walked, p, fps=10.0)),
        ("pair.html", lambda p: compare_html([simulated, simulated], p)),
    ):
        _open(browser, write(tmp_path / name))
        assert browser.console_errors == [], name
        assert all(u.startswith(("file:", "data:", "blob:")) for u in browser.requests), name
        assert browser.evaluate("document.querySelector('canvas') !== null")


def test_the_body_is_drawn_where_the_logged_pose_puts_it(browser, tmp_path, moving):
    """The body box's silhouette is the hull of its eight corners as the page's camera projects
    them from the logged pose: the bounding boxes agree to antialiasing."""
    _open(browser, to_html(moving, tmp_path / "moving.html"))
    _bare(browser)
    half = np.array(BODY_BOX) / 2
    signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
    boxes = []
    for t in (0.1, 0.9):
        _only(browser, ("robot",), legs=False)
        body = _at(browser, t)
        _only(browser, ())
        seen = _box(body, _at(browser, t))
        k = int(np.searchsorted(moving.t, t - 1e-12))
        corners = moving.x_b[k] + (signs * half) @ moving.R_b[k].T
        px = np.array([browser.evaluate(f"wbjReplay.project({c.tolist()}, 0)") for c in corners])
        expected = np.r_[px.min(axis=0), px.max(axis=0)]
        assert np.abs(seen - expected).max() < 3.0, (t, seen, expected)
        boxes.append(seen)
    assert np.abs(boxes[1] - boxes[0]).max() > 30.0  # 8 cm of travel moved the picture
    _only(browser, tuple(browser.evaluate("wbjReplay.meta.layers")))
    _bare(browser, False)


@pytest.mark.parametrize(
    ("run", "layers"),
    [("simulated", ("robot", "terrain", "com", "support", "zmp", "forces")),
     ("moving", ("paths",))],  # 0.3 s of case 1 moves the COM too little to see its paths
)  # fmt: skip
def test_each_layer_toggle_changes_the_picture(browser, tmp_path, request, run, layers):
    result = request.getfixturevalue(run)
    _open(browser, result.to_html(tmp_path / "layers.html"))
    _bare(browser)  # the 3D view alone: a checkbox's own pixels do not count (click() still works)
    t = 0.5 * float(result.t[-1])
    base = _at(browser, t)
    for name in layers:
        browser.evaluate(f"document.getElementById('wbj-layer-{name}').click()")  # the checkbox
        assert _changed(_at(browser, t), base) > 50, f"hiding {name} changed nothing"
        browser.evaluate(f"document.getElementById('wbj-layer-{name}').click()")
        assert _changed(_at(browser, t), base) < 50, f"showing {name} again differs"
    _bare(browser, False)


def test_a_fall_is_marked_from_its_time_with_its_reason(browser, tmp_path, falling):
    _open(browser, to_html(falling, tmp_path / "fall.html"))
    banner = "document.getElementById('wbj-banner')"
    for t, shown in ((0.3, False), (0.8, True)):
        assert (browser.evaluate(f"getComputedStyle({banner}).display") == "block") is False
        browser.evaluate(f"wbjReplay.seek({t})")
        assert (browser.evaluate(f"getComputedStyle({banner}).display") == "block") == shown
        if shown:
            text = browser.evaluate(f"{banner}.textContent")
            assert "FELL at 0.600 s" in text and "tilt" in text
        _bare(browser)  # the 3D view alone (the fall toggle's checkbox is drawn too)
        with_marker = _at(browser, t)
        browser.evaluate("wbjReplay.setLayer('fall', false)")
        without = _at(browser, t)
        browser.evaluate("wbjReplay.setLayer('fall', true)")
        _bare(browser, False)
        changed = _changed(with_marker, without)
        assert changed > 200 if shown else changed == 0, (t, changed)
        browser.evaluate("wbjReplay.seek(0)")
    assert browser.evaluate("document.querySelectorAll('.wbj-tick').length") == 1


def test_play_pause_and_speed(browser, tmp_path, moving):
    _open(browser, to_html(moving, tmp_path / "play.html"))
    assert browser.evaluate("wbjReplay.time()") == 0
    browser.evaluate("wbjReplay.setSpeed(4); wbjReplay.play()")
    browser.settle(20)
    browser.evaluate("wbjReplay.pause()")
    t = browser.evaluate("wbjReplay.time()")
    assert t > 0
    browser.settle(10)
    assert browser.evaluate("wbjReplay.time()") == t  # paused: the clock stands


def test_two_runs_side_by_side_share_one_clock(browser, tmp_path, moving, falling):
    path = compare_html([moving, falling], tmp_path / "pair.html", titles=["left run", "right"])
    _open(browser, path)
    assert browser.evaluate("wbjReplay.meta.runs.length") == 2
    a = browser.evaluate(f"wbjReplay.project({moving.x_b[0].tolist()}, 0)")
    b = browser.evaluate(f"wbjReplay.project({falling.x_b[0].tolist()}, 1)")
    assert abs(a[0] - b[0]) > 100  # side by side on the screen
    assert "left run" in browser.evaluate("document.getElementById('wbj-caption').textContent")
    browser.evaluate("wbjReplay.seek(0.8)")
    assert browser.evaluate("getComputedStyle(document.getElementById('wbj-banner')).display") == (
        "block"
    )


def test_reproduce_writes_one_replay_per_run(tmp_path, capsys):
    from wbj.experiments import reproduce

    html = tmp_path / "html"
    argv = ["--quick", "--case", "1", "--controller", "hybrid", "--workers", "1", "--no-progress",
            "--out", str(tmp_path / "out"), "--html", str(html)]  # fmt: skip
    assert reproduce.main(argv) == 0
    assert [p.name for p in html.iterdir()] == ["case1_hybrid.html"]
    text = (html / "case1_hybrid.html").read_text()
    assert "pybullet" in text and "LittleDog (stiff model)" in text
    assert "replays: 1 files" in capsys.readouterr().out


def test_the_jupyter_iframe_plays_the_page(browser, tmp_path, moving):
    """``display(replay(result))``: the page inside an ``<iframe srcdoc sandbox>`` draws."""
    host = tmp_path / "host.html"
    host.write_text(f"<!DOCTYPE html><html><body>{replay(moving)._repr_html_()}</body></html>")
    browser.console_errors.clear()
    browser.open(host, "document.querySelector('iframe') !== null")
    rect = None
    for _ in range(100):  # the frame's scripts run on their own: wait until it has drawn
        browser.settle()
        image = browser.screenshot().astype(int)
        rect = browser.evaluate(
            "(function (r) { return [r.left, r.top, r.right, r.bottom]; })"
            "(document.querySelector('iframe').getBoundingClientRect())"
        )
        x0, y0, x1, y1 = (int(v) for v in rect)
        inside = image[y0 + 2 : y1 - 2, x0 + 2 : x1 - 2]
        if (np.abs(inside - 255).max(axis=2) > 40).sum() > 5000:
            break
    else:
        pytest.fail(f"the iframe {rect} stayed blank")
    assert browser.console_errors == []
