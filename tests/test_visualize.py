"""Tests of paminsa_pin.visualize (every server on free ports, ``port=0``): meshcat server life
cycle, animation time base, bad input, and a real render of the saved page by headless Chromium
(skipped when Chromium is missing: Debian package ``chromium``)."""

from __future__ import annotations

import os
import socket
import subprocess
import time

import numpy as np
import pytest

from paminsa_pin.geometry import NOMINAL_POSE
from paminsa_pin.trajectory import paper_like
from paminsa_pin.visualize import PLATFORM_RGBA, Viewer, effort_colors

PIL = pytest.importorskip("PIL.Image")

W, H = 800, 600  # screenshot size, px


# ---------------------------------------------------------------------- helpers
def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (exited, not yet reaped) is not running
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def render(chromium: str, html, png, tmp_path) -> np.ndarray:
    """Screenshot ``html`` with headless Chromium (flags of pinocchio-4-notes), as RGB (H, W, 3)."""
    profile = tmp_path / f"chromium-profile-{png.stem}"
    profile.mkdir()
    cmd = [
        chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--no-first-run", "--disable-quic", f"--user-data-dir={profile}", "--virtual-time-budget=5000",
        f"--window-size={W},{H}", f"--screenshot={png}", f"file://{html}",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert png.exists(), f"no screenshot (exit {proc.returncode}): {proc.stderr[-2000:]}"
    with PIL.open(png) as im:
        assert im.size == (W, H)
        return np.asarray(im.convert("RGB"), dtype=float)


def magenta_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the platform's magenta (0.85, 0.1, 0.45) under any lighting: red clearly the
    largest channel, green low, blue between a third and 85 % of red."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 90) & (g < 0.45 * r) & (b > 0.3 * r) & (b < 0.85 * r)


def red_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the red end of the effort colormap (0.8, 0, 0), shaded."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 90) & (g < 0.25 * r) & (b < 0.25 * r)


@pytest.fixture(scope="module")
def viewer(robot):
    with Viewer(robot, port=0) as v:
        yield v


@pytest.fixture(scope="module")
def traj(params):
    return paper_like(params)


# ---------------------------------------------------------------------- rendering
def test_platform_is_rendered_at_the_image_centre(chromium, robot, tmp_path, capsys):
    with Viewer(robot, port=0, show_cut_frames=True) as v:
        assert f"meshcat viewer: {v.url}" in capsys.readouterr().out
        v.display(NOMINAL_POSE)
        v.look_at()  # the default: whole robot, platform centre (0, 0, −0.3) at the image centre
        html = v.save_html(tmp_path / "nominal.html")
    assert html.exists() and html.stat().st_size > 100_000  # meshcat's JS is inlined
    rgb = render(chromium, html, tmp_path / "nominal.png", tmp_path)

    assert rgb.std() > 20, "blank or uniform screenshot"
    mag = magenta_mask(rgb)
    platform = robot.visual_model.geometryObjects[robot.visual_model.getGeometryId("platform_0")]
    np.testing.assert_allclose(platform.meshColor, PLATFORM_RGBA, atol=1e-6)  # the URDF material
    assert magenta_mask(255 * np.array(PLATFORM_RGBA[:3]))
    central = np.zeros_like(mag)
    central[int(0.3 * H):int(0.7 * H), int(0.3 * W):int(0.7 * W)] = True  # central 40 %
    far = np.ones_like(mag)
    far[int(0.15 * H):int(0.85 * H), int(0.15 * W):int(0.85 * W)] = False  # outer band
    n_central, n_far = int(mag[central].sum()), int(mag[far].sum())
    assert n_central > 300, f"platform not visible near the centre ({n_central} magenta px)"
    assert n_far < 0.05 * n_central, f"{n_far} magenta px far from the centre"
    ys, xs = np.nonzero(mag)
    assert abs(xs.mean() - W / 2) < 0.1 * W and abs(ys.mean() - H / 2) < 0.1 * H


def test_animation_plays_in_the_saved_page(chromium, robot, traj, tmp_path):
    """After the 1.78 s animation (5 s of virtual time) the page shows the final pose and the
    final effort colours: leg 1's B10 bar is at its peak |τ1| at the end, hence red."""
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert np.argmax(np.abs(tau[:, 0])) == len(traj) - 1  # the premise of the red check
    with Viewer(robot, port=0) as v:
        v.display(NOMINAL_POSE)
        v.look_at(eye=(1.0, -1.25, 0.1), target=(0.0, 0.0, -0.35))
        v.play(traj, efforts=tau)
        html = v.save_html(tmp_path / "anim.html")
    rgb = render(chromium, html, tmp_path / "anim.png", tmp_path)
    # leg 1's B10 bar is the only red thing left of 40 % of the width (the red x axis of the
    # platform triad and the M4 bar are near the middle); 0 such pixels without efforts
    n_red = int(red_mask(rgb)[:, : int(0.4 * W)].sum())
    assert n_red > 150, f"the animated B10 colour did not reach red ({n_red} px)"
    ys, _xs = np.nonzero(magenta_mask(rgb))
    # final pose (0.12, 0.10, π/4, −0.20): the platform is seen higher than at z = −0.35
    assert ys.size > 100 and ys.mean() < H / 2


# ---------------------------------------------------------------------- server life cycle
def test_close_stops_the_server_and_is_idempotent(robot):
    v = Viewer(robot, port=0)
    pid = v.server_proc.pid
    assert _alive(pid) and not v.closed
    v.close()
    assert v.closed and not _alive(pid)
    v.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        v.display(NOMINAL_POSE)

    with Viewer(robot, port=0) as w:
        pid = w.server_proc.pid
        assert _alive(pid)
    assert not _alive(pid)


def test_attach_to_a_running_server(robot, viewer):
    assert viewer.server_proc is not None and viewer.zmq_url.startswith("tcp://")
    second = Viewer(robot, url=viewer.zmq_url, show_cut_frames=True)
    assert second.server_proc is None and second.url == viewer.url
    second.display([0.05, -0.03, np.pi / 3, -0.3])
    second.close()
    assert viewer.server_proc.poll() is None and _alive(viewer.server_proc.pid)
    viewer.display(NOMINAL_POSE)  # the first one still talks to its server
    assert "<!DOCTYPE html>" in viewer.vis.static_html()


def test_attach_to_nothing_or_a_web_url(robot, viewer):
    t0 = time.monotonic()
    with pytest.raises(ConnectionError, match="no meshcat server"):
        Viewer(robot, url=f"tcp://127.0.0.1:{_free_port()}", timeout=0.3)
    assert time.monotonic() - t0 < 5
    with pytest.raises(ValueError, match="ZMQ url"):
        Viewer(robot, url=viewer.url)  # the web URL is not accepted


# ---------------------------------------------------------------------- animation
def _key_times(anim) -> list[tuple[float, float]]:
    """(first, last) key time in s of every track, as the browser computes them (frame / fps)."""
    out = []
    for entry in anim.lower():
        clip = entry["clip"]
        for track in clip["tracks"]:
            times = [k["time"] / clip["fps"] for k in track["keys"]]
            assert times == sorted(times)
            out.append((times[0], times[-1]))
    return out


@pytest.mark.parametrize("fps", [None, 24.0, "native"])
def test_animation_time_base(viewer, traj, fps):
    fps = traj.rate if fps == "native" else fps
    anim = viewer.play(traj, fps=fps)
    expected_fps = 30.0 if fps is None else fps
    assert anim.default_framerate == expected_fps
    assert all(c.fps == expected_fps for c in anim.clips.values())
    assert viewer.animation_duration == pytest.approx(traj.duration, rel=1e-12)
    spans = _key_times(anim)
    assert spans and all(a == pytest.approx(0.0, abs=1e-12) for a, _ in spans)
    assert all(b == pytest.approx(traj.duration, rel=1e-12) for _, b in spans)
    times = viewer.animation_times
    if fps == traj.rate:  # the samples themselves
        np.testing.assert_allclose(times, traj.t, rtol=0, atol=1e-12)
    else:
        steps = np.diff(times)
        np.testing.assert_allclose(steps[:-1], 1.0 / expected_fps, rtol=1e-9)
        assert 0 < steps[-1] <= 1.0 / expected_fps + 1e-12
    # the platform triad follows the trajectory: its last key is the final pose's centre
    clip = next(c for p, c in anim.clips.items() if p.lower().endswith("/platform_frame"))
    np.testing.assert_allclose(clip.tracks["position"].values[-1], traj.pose[-1][[0, 1, 3]], atol=1e-9)


def test_effort_tracks(viewer, robot, traj):
    anim = viewer.play(traj, efforts=True)
    tracks = {p.lower(): c.tracks for p, c in anim.clips.items()}
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    for k in (1, 2, 3):
        paths = [p for p in tracks if f"/leg{k}_B10_" in p and p.endswith("/<object>")]
        assert paths, f"no colour track for leg {k}"
        col = np.array(tracks[paths[0]]["material.color"].values)
        assert tracks[paths[0]]["material.color"].jstype == "color"
        assert col.shape == (len(viewer.animation_times), 3) and (col >= 0).all() and (col <= 1).all()
        u = np.interp(viewer.animation_times, traj.t, np.abs(tau[:, k - 1])) / np.abs(tau[:, k - 1]).max()
        np.testing.assert_allclose(col, effort_colors(u), atol=1e-12)
    scale = np.array(next(t for p, t in tracks.items() if p.endswith("/m4_effort/bar"))["scale"].values)
    assert np.all(scale[:, :2] == 1) and 0.8 < scale[:, 2].max() <= 1.0 and (scale[:, 2] > 0).all()
    np.testing.assert_allclose(effort_colors([0.0, 1.0]), [[0.23, 0.30, 0.75], [0.80, 0.0, 0.0]])


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize("pose", [
    [0.0, 0.0, np.nan, -0.3], [0.0, 0.0, -0.3], [[0.0, 0.0, 0.0, -0.3]] * 2, "pose", [0, 0, 0, np.inf],
])
def test_display_rejects_bad_poses(viewer, pose):
    with pytest.raises(ValueError):
        viewer.display(pose)


def test_play_and_look_at_reject_bad_input(viewer, traj):
    with pytest.raises(ValueError, match="efforts"):
        viewer.play(traj, efforts=np.zeros((3, 4)))
    with pytest.raises(ValueError, match="efforts"):
        viewer.play(traj, efforts=np.full((len(traj), 4), np.nan))
    with pytest.raises(ValueError, match="fps"):
        viewer.play(traj, fps=0)
    with pytest.raises(ValueError):
        viewer.play(object())
    with pytest.raises(ValueError, match="differ"):
        viewer.look_at(eye=(0, 0, -0.3), target=(0, 0, -0.3))
    with pytest.raises(ValueError):
        viewer.look_at(eye=(1.0, np.nan, 0.0))
    with pytest.raises(ValueError, match="zoom"):
        viewer.look_at(zoom=0)
