"""The names that moved in 0.2 keep working for one release and warn once (CHANGELOG.md)."""

from __future__ import annotations

import importlib
import sys
import warnings

import pytest

import photomoments as pm
from photomoments import _deprecation, sim
from photomoments.app import cli, experiments, record, scenes, study
from photomoments.app.cli import servo as cli_servo
from photomoments.app.cli import study as cli_study
from photomoments.weights import map as weight_map

OLD_MODULES = {
    "photomoments.scenes": scenes,
    "photomoments.record": record,
    "photomoments.cli": cli,
    "photomoments.cli_study": cli_study,
    "photomoments.cli_servo": cli_servo,
    "photomoments.weight_map": weight_map,
    "photomoments.experiments.study": study,
    "photomoments.experiments.study.config": study.config,
    "photomoments.experiments.paper": experiments.paper,
}


@pytest.fixture
def fresh():
    """Forget the warnings given and the old names imported, so that each test sees a first use."""
    saved = set(_deprecation._warned)
    _deprecation._warned.clear()
    old = {k: sys.modules.pop(k) for k in list(sys.modules) if _deprecation.new_names(k) is not None}
    # An import of photomoments.record also sets the attribute pm.record: forget it too.
    attrs = {k: vars(pm).pop(k) for k in ("scenes", "record", "experiments", "figures", "cli") if k in vars(pm)}
    yield
    for k in list(sys.modules):
        if _deprecation.new_names(k) is not None:
            del sys.modules[k]
    sys.modules.update(old)
    for k in ("scenes", "record", "experiments", "figures", "cli"):
        vars(pm).pop(k, None)
    vars(pm).update(attrs)
    _deprecation._warned.clear()
    _deprecation._warned.update(saved)


@pytest.mark.parametrize("old", sorted(OLD_MODULES))
def test_an_old_module_name_is_the_new_module_and_warns_once(fresh, old):
    with pytest.warns(pm.PhotomomentsDeprecationWarning, match="is deprecated: use photomoments.") as caught:
        module = importlib.import_module(old)
    assert module is OLD_MODULES[old]
    assert all(w.filename == __file__ for w in caught)  # the warning points at the user's line
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert importlib.import_module(old) is module  # once


def test_the_merged_old_names_find_every_name(fresh):
    with pytest.warns(pm.PhotomomentsDeprecationWarning):
        from photomoments.experiments import EXPERIMENTS, StudyConfig, run_study
    assert EXPERIMENTS is experiments.EXPERIMENTS and StudyConfig is study.StudyConfig and run_study is study.run_study
    from photomoments.experiments import classify, format_rates, format_table, ssd, study_run, study_summary

    assert all(callable(f) for f in (classify, format_rates, format_table, ssd, study_run, study_summary))
    with pytest.warns(pm.PhotomomentsDeprecationWarning):
        from photomoments.experiments.runner import format_table, number, output_dir, run_experiment
    assert all(callable(f) for f in (format_table, number, output_dir, run_experiment))
    with pytest.warns(pm.PhotomomentsDeprecationWarning):
        from photomoments.figures import convergence_map, experiment_figures, trajectory_figure
    assert trajectory_figure is sim.plot.trajectory_figure and callable(experiment_figures)
    assert callable(convergence_map)
    with pytest.warns(pm.PhotomomentsDeprecationWarning):
        assert pm.record is record


def test_the_simulators_statuses_moved_with_a_warning(fresh):
    with pytest.warns(pm.PhotomomentsDeprecationWarning, match=r"Status\.LEFT_SCENE is deprecated") as caught:
        old = pm.Status.LEFT_SCENE
    assert caught[0].filename == __file__
    assert old is sim.StopReason.LEFT_SCENE and old == "left-scene"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert pm.Status.LEFT_SCENE == "left-scene"  # once
    with pytest.warns(pm.PhotomomentsDeprecationWarning):
        assert pm.Status.JOINT_LIMIT is sim.StopReason.JOINT_LIMIT
    with pytest.raises(AttributeError):
        pm.Status.NOT_A_STATUS  # noqa: B018
    assert [s.value for s in pm.Status] == ["ok", "lost", "singular", "non-finite"]


def test_the_servo_shortcut_is_the_named_factory():
    cam = pm.Camera.default()
    desired = scenes.scene("photo").render(cam, sim.pose((0, 0, 1.8)))
    short = pm.Servo(cam, desired, features="wpm4", depth=1.8, gain=0.5)
    named = pm.Servo.from_name("wpm4", cam, desired, depth=1.8, gain=0.5)
    assert type(short) is pm.Servo and repr(short.feature) == repr(named.feature) and short.gain == 0.5
    image = scenes.scene("photo").render(cam, sim.pose((0.01, 0, 1.8), (0, 0, 2)))
    assert (short.step(image).velocity == named.step(image).velocity).all()
    assert pm.Servo(cam, desired).feature.names == ("xn", "yn", "an", "rP1", "rP2", "alpha")  # wpm6
