"""Many runs stepping together: at each step, the fused passes of every run still going are
one call of the core (`_core.measure_planes`), one run a task of its thread pool, while the
laws step in this thread. What pays: data the runs share, read once a step for all of them
(PCA-VS's basis: 1.5-1.8x a pool of processes on 2 cores), and the cores of one process kept
busy where no pool runs (one process, one copy of the scene and the laws). For the moments and
luminance alone a pool of processes is faster on 2 cores: the laws' Python steps one run at a
time here (docs/benchmarks.md, "The study").

Each run is `simulate`'s own loop (loop.run_loop): a job measures on one thread whatever the
batch, so every run's Trajectory has the same bits as `simulate`'s, whatever the batch size
and the number of threads (tests/test_batch.py). A run whose law or scene cannot take the
fused path renders its images in this thread, between the batch's calls.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import cast

import numpy as np

from .. import _core
from .fused import Job, Measured
from .loop import Law, Platform, Scene, Trajectory, run_loop
from .sensor import Capture


def simulate_many(
    servos: Law | Sequence[Law],
    scene: Scene,
    starts: Sequence[np.ndarray],
    cMo_desired: np.ndarray,
    iterations: int = 200,
    dt: float = 1.0,
    threshold: float = 1e-10,
    true_depth: bool = True,
    *,
    sensors: Sequence[Capture | None] | None = None,
    velocity_limits: tuple[float, float] | None = None,
    platform: Platform | None = None,
    fused: bool = True,
    errors: str = "raise",
) -> list[Trajectory | Exception]:
    """`simulate(servos[i], scene, starts[i], cMo_desired, ..., sensor=sensors[i])` for every
    start, the runs stepping together (see the module): the same Trajectories, bit for bit.
    `servos`: one law for every run (a plain `Servo`, which holds no state between steps) or
    one per start (a HybridServo or any law with state: one object per run). `sensors`: one
    per start (each run's own frames), or None. `errors`: "raise" re-raises the first error a
    run raised (after the others finished), "return" puts it in that run's place."""
    from ..servo import Servo

    n = len(starts)
    laws = [servos] * n if not isinstance(servos, Sequence) else list(servos)
    if len(laws) != n:
        raise ValueError(f"servos must be one law or one per start ({n}), got {len(laws)}")
    if sensors is not None and len(sensors) != n:
        raise ValueError(f"sensors must be one per start ({n}), got {len(sensors)}")
    if errors not in ("raise", "return"):
        raise ValueError(f"errors must be 'raise' or 'return', got {errors!r}")
    seen: dict[int, int] = {}
    for i, law in enumerate(laws):
        if type(law) is not Servo and seen.setdefault(id(law), i) != i:
            raise ValueError(
                f"runs {seen[id(law)]} and {i} share one {type(law).__name__}: a law other than a plain "
                "Servo may keep state between steps, so give each run its own"
            )
    loop = functools.partial(run_loop, velocity_limits=velocity_limits, platform=platform, fused=fused)
    loops = [
        loop(law, scene, start, cMo_desired, iterations, dt, threshold, true_depth, sensor=sensor)
        for law, start, sensor in zip(laws, starts, [None] * n if sensors is None else sensors, strict=True)
    ]
    out: list[Trajectory | Exception | None] = [None] * n
    sent: dict[int, Measured | str | None] = dict.fromkeys(range(n))  # None: the run starts
    while sent:
        pending: dict[int, Job] = {}
        for i, value in sent.items():
            try:
                if value is None:
                    pending[i] = next(loops[i])
                elif isinstance(value, str):  # its job's pass raised: it raises where simulate would
                    pending[i] = loops[i].throw(ValueError(value))
                else:
                    pending[i] = loops[i].send(value)
            except StopIteration as done:
                out[i] = done.value
            except Exception as e:  # the run's error is its result ("errors")
                out[i] = e
        sent = dict(zip(pending, _core.measure_planes(list(pending.values())), strict=True)) if pending else {}
    if errors == "raise":
        for t in out:
            if isinstance(t, Exception):
                raise t
    return cast(list[Trajectory | Exception], out)  # every run has ended
