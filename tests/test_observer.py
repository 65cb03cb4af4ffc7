"""simulate's observer hook, and the recordings without their extra: the package works, and
--rerun says how to install rerun-sdk (tests/test_rerun.py tests the recordings themselves)."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes


def test_the_observer_sees_every_step_and_changes_nothing():
    cam = pm.Camera(160, 120, 200.0, 200.0, 80.0, 60.0)
    scene = scenes.scene("photo")
    goal, start = sim.pose((0, 0, 1.8)), sim.pose((0.05, -0.02, 1.85), (0, 0, 10))
    sensor = sim.sensor("8bit+noise")
    desired = sensor.capture(scene.render(cam, goal), frame=0)

    def run(observer=None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pm.BorderLeakWarning)
            servo = pm.Servo(cam, desired, features="wpm4", depth=1.8)
        return sim.simulate(
            servo, scene, start, goal, 8, 0.1, sensor=sensor, velocity_limits=(0.01, 0.1), observer=observer
        )

    calls = []
    traj = run(lambda k, image, step, cMo, v: calls.append((k, image.copy(), step, cMo.copy(), v.copy())))
    plain = run()
    assert np.array_equal(traj.poses, plain.poses) and np.array_equal(traj.velocities, plain.velocities)
    assert [c[0] for c in calls] == list(range(1, traj.iterations + 1)) and traj.iterations == 8
    for k, image, step, cMo, v in calls:
        assert np.array_equal(cMo, traj.poses[k - 1])  # the pose the image was taken at
        assert np.array_equal(v, traj.velocities[k - 1])  # the twist applied, after the limits
        assert np.abs(v[:3]).max() <= 0.01 + 1e-12 < np.abs(step.velocity[:3]).max()  # ViSP's limits: per component
        assert np.array_equal(step.error, traj.errors[k - 1])
        # The frame the law saw, through the sensor: 8-bit codes, with the sensor's noise.
        assert np.array_equal(image, sensor.capture(scene.render(cam, cMo), frame=k))
    with pytest.raises(TypeError, match="observer must be callable"):
        run(observer=3)


def test_converged_and_failed_runs_observe_their_last_step():
    cam = pm.Camera(160, 120, 200.0, 200.0, 80.0, 60.0)
    scene = scenes.scene("photo")
    goal = sim.pose((0, 0, 1.8))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        servo = pm.Servo(cam, scene.render(cam, goal), features="wpm4", depth=1.8)
    seen = []
    traj = sim.simulate(servo, scene, goal, goal, 5, observer=lambda k, *rest: seen.append(k))
    assert traj.converged and traj.iterations == 1 and seen == [1]
    black = sim.PlanarScene(np.zeros((8, 8)), 3.0)  # nothing to measure: status "lost" at once
    traj = sim.simulate(servo, black, goal, goal, 5, observer=lambda k, image, step, *rest: seen.append(step.status))
    assert traj.status == "lost" and seen[1:] == ["lost"]


NO_RERUN = "import sys; sys.modules['rerun'] = None; "


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", NO_RERUN + code], capture_output=True, text=True, timeout=120)


def test_without_rerun_the_package_works_and_says_how_to_record(tmp_path):
    r = _python(
        "import photomoments as pm, photomoments.app.record as rec; "
        "assert not rec.available(); "
        f"rec.Recording({str(tmp_path / 'x.rrd')!r})"
    )
    assert r.returncode == 1 and r.stderr.strip().splitlines()[-1].startswith("ImportError: Rerun recordings need")
    assert 'pip install "photomoments[rerun]"' in r.stderr
    for argv in (["demo"], ["experiment", "v-a"], ["study", "--grid", "1"]):
        out = str(tmp_path / "out")
        r = _python(
            f"from photomoments.app.cli import main; sys.exit(main({[*argv, '--out', out, '--rerun', 'x.rrd']!r}))"
        )
        assert r.returncode == 2, (argv, r.stderr)
        assert (
            r.stderr.startswith("photomoments: error: --rerun: Rerun recordings need") and "Traceback" not in r.stderr
        )
        assert 'pip install "photomoments[rerun]"' in r.stderr
        assert not (tmp_path / "out").exists()  # nothing ran
