"""The paper's simulated experiments as data (IV-A to V-E, and ViSP's photometric examples):
`runner.run_experiment` runs them."""

from __future__ import annotations

import math

from ...features import Stencil
from ...weights import RadialWeight
from .setup import Run, RunFeatures, Setup


def _mapping_run(label: str, features: RunFeatures, stencil: Stencil) -> Run:
    """A run of ViSP's mapping example: 32 components, L at the current image, λ = 5, μ = 0.01
    then 1e-4 from iteration 50, the constant Z; PCA learnt from the example's 2000 views."""
    return Run(
        label,
        features,
        interaction="current",
        gain=5.0,
        mu=0.01,
        mu_from=(50, 1e-4),
        true_depth=False,
        stencil=stencil,
        components=32,
        views=2000 if features == "pca" else 0,
    )


#: ViSP's mapping example, built from its current source and run here (docs/visp.md).
VISP_MAPPING_RESULT = (
    "ViSP efb30f05 (3.7.1), its example run here (docs/visp.md): DCT, stop test at pass 126, 5.7e-3 m and "
    "0.41 deg; after 399 passes 1.6e-4 m and 0.011 deg, 194-288 ms a pass; PCA with our basis of the 2000 "
    "views: stop test at pass 271, 3.4e-3 m and 0.24 deg; after 399, 2.4e-4 m and 0.017 deg"
)

EXPERIMENTS: dict[str, Setup] = {
    "iv-a": Setup(
        "iv-a",
        "IV-A: UWPM, 6 dof, target on a black surround, large displacement",
        "target",
        1.5,
        ((-1.0, 1.0, -1.0), (25.0, 10.0, 55.0)),
        (
            Run("UWPM", "uwpm6", interaction="current"),
            Run("luminance", "luminance", mu=0.01),
        ),
        iterations=300,
        paper="UWPM: exponential decrease, straight camera path; pure luminance diverges (final error ~1e9)",
        notes=(
            "the paper gives |t| = (1, 1, 1) m and R = (25, 10, 55) deg without signs; "
            "t = (-1, 1, -1) keeps the target in view",
        ),
    ),
    "iv-b1": Setup(
        "iv-b1",
        "IV-B1: UWPM, SCARA, a target on a dark grey surround, its corners out of the initial view",
        "target-dark",
        0.6,
        ((0.02, -0.01, 0.04), (0.0, 0.0, 20.0)),
        (
            Run("UWPM", "uwpm4", interaction="current", gain=1.5, true_depth=False),
            Run("WPM", "wpm4", interaction="current", gain=1.5, true_depth=False),
        ),
        iterations=2000,
        dt=0.067,
        paper="UWPM: a purely exponential decrease but for a small blip at the start (the corners entering "
        "the view), a straight camera path (real robot; no final error given)",
        notes=(
            "the photograph, 0.25 m wide, on a surround of 0.12 (not black); the camera 0.6 m away, L with "
            "Z* = 0.6 m (the current moments, the desired depth), lambda = 1.5",
            "the paper gives no displacement for IV-B1: (2, -1, 4) cm and 20 deg about z put the corners just "
            "outside the initial view (6 % of the border pixels see the target)",
            "dt = 0.067 s: 10 % of the error per step; the real robot ran at video rate",
            "UWPM's alpha overshoots (to -0.015 rad) and ‖e‖ decays in 1550 iterations, not as a pure "
            "exponential: the grey surround crosses the image border, where eq. (23) assumes I = 0; WPM, "
            "whose weight vanishes there, decays exponentially in 215",
        ),
    ),
    "iv-b2": Setup(
        "iv-b2",
        "IV-B2: UWPM, 6 dof, a large displacement, L at the desired pose",
        "target",
        0.5,
        ((0.26, 0.1325, -0.08), (7.0, -21.16, 17.10)),
        (Run("UWPM", "uwpm6", interaction="desired", gain=0.2, true_depth=False),),
        iterations=1500,
        dt=0.1,
        paper="(-0.56, -0.08, 0.14) mm and (-0.01, 0.04, -0.03) deg (real robot, Z* = 0.5 m, lambda = 0.2)",
        notes=(
            "the paper's displacement, read as the start camera in the desired frame (read the other way, "
            "the target leaves the initial view and UWPM cannot start); rotation as Rxyz",
            "the target on black, 0.2 m wide, 0.5 m away; L at the desired pose with Z* = 0.5 m",
            "dt = 0.1 s (2 % of the error per step): with 10 % per step the first steps, 1.7 rad/s about x, "
            "throw the target out of the view",
        ),
        plane_width=0.2,
    ),
    "v-a": Setup(
        "v-a",
        "V-A: WPM, 6 dof, content entering and leaving the view",
        "photo",
        1.0,
        ((0.01, -0.01, 0.02), (1.0, -1.0, 3.0)),
        (
            Run("WPM", "wpm6", interaction="current", gain=1.5, weight=RadialWeight(650.0)),
            Run("UWPM", "uwpm6", interaction="current", gain=1.5),
            Run("luminance", "luminance", gain=1.5, mu=0.01),
        ),
        iterations=200,
        paper="WPM converges; UWPM diverges after about 25 iterations; pure luminance diverges",
        notes=(
            "the paper does not give the V-A displacement; this small one makes content enter and leave the view",
            "the scene is matplotlib's sample photograph on a 1.6 m plane; WPM uses the paper's a = 650",
            "on the procedural texture (scenes.bundled_texture) WPM needs a = 1200: a = 650 leaves the scene there",
        ),
        plane_width=1.6,
    ),
    "v-b": Setup(
        "v-b",
        "V-B: WPM, 4 dof, 100 deg about the optical axis",
        "texture",
        1.0,
        ((0.05, 0.04, 0.25), (0.0, 0.0, 100.0)),
        (
            Run("WPM, the paper's alpha (mod pi)", "wpm4", interaction="mean", gain=2.0, true_depth=False),
            Run(
                "WPM, alpha over a full turn",
                "wpm4",
                interaction="mean",
                gain=2.0,
                true_depth=False,
                orientation="full-turn",
            ),
        ),
        iterations=800,
        dt=0.05,
        paper="converges to 0.29 deg and (-0.07, -0.48, 0.61) mm (mean L, Z* = 1, lambda = 2)",
        notes=(
            "both runs: the paper's configuration, a = 650, mean L, Z* = 1, lambda = 2",
            "alpha (eq. 33) is defined modulo pi: at the start its error reads +81.9 deg, not -98.1; the "
            "first velocity is then (2.7, -3.5, 23.6 m/s, 0, 0, 4.0 rad/s) and the camera leaves the scene",
            "alpha over a full turn (the third moment along the major axis picks the direction) reads "
            "-98.1 deg, the first velocity is (0.3, -0.4, -1.4, 0, 0, -3.1) and the camera reaches the pose",
        ),
    ),
    "v-d": Setup(
        "v-d",
        "V-D: WPM, 4 dof, a non-planar scene: five boxes on a table",
        "table",
        0.5,
        ((0.015, 0.01, 0.08), (0.0, 0.0, -10.0)),
        (Run("WPM", "wpm4", interaction="mean", gain=0.4, true_depth=False),),
        iterations=300,
        dt=0.25,
        paper="0.6 mm and 0.15 deg on average (real robot, mean L, Z* = 0.5 m, no depth estimation, lambda = 0.4)",
        notes=(
            "five boxes of different sizes and intensities on a textured table, 0.5 m below the camera; "
            "three of them are cut by the border of the initial image",
            "the scene is not a plane: the law takes Z* = 0.5 m everywhere, the true Jacobian at the goal has "
            "singular values 34.8, 0.74, 0.049 and 2.8e-3, so the error's floor near 1e-6 (pixels on a box's edge "
            "average 8 x 8 samples) is a few tenths of a millimetre of pose",
            "dt = 0.25 s: 10 % of the error per step",
        ),
    ),
    "v-e": Setup(
        "v-e",
        "V-E: WPM, 6 dof, a poster whose left part enters the view, 8-bit camera with noise",
        "photo",
        0.5,
        ((-0.0035, -0.0113, 0.0667), (0.33, 1.05, 12.82)),
        (
            Run("WPM, the paper's shift points", "wpm6", interaction="mean", gain=0.5, true_depth=False),
            Run("WPM, shift points at d = 3", "wpm6", interaction="mean", gain=0.5, true_depth=False, shift=3.0),
        ),
        iterations=1500,
        dt=0.04,
        paper="(-0.05, 1.1, 0.08) mm and (0.18, 0.006, -0.019) deg (real robot, mean L, Z* = 0.5 m)",
        notes=(
            "the photograph on a 0.6 m plane, 0.5 m away; an 8-bit sensor with noise of one code",
            "the paper's shift points sit sqrt(m00) from the centroid, about 0.3 in normalized units here; "
            "d = 3 puts them ten times farther (docs/features.md)",
            "dt = 0.04 s (2 % of the error per step)",
            "a 1 % flicker (sensor 8bit+noise+flicker) makes every variant leave the scene: a_n = Z* sqrt(m00*/m00) "
            "reads a 1 % gain as 0.5 % of depth, and through the inverse Jacobian at the goal (smallest singular "
            "value 1.4e-4) that is 0.1 to 1 m of pose (docs/features.md)",
        ),
        plane_width=0.6,
        sensor="8bit+noise",
    ),
    "visp-photometric": Setup(
        "visp-photometric",
        "ViSP's photometric servoing example: pure luminance, 6 dof, the Klimt image, current L",
        "klimt",
        1.0,
        ((0.0, 0.0, 1.2), (15.0, -5.0, 20.0)),
        (
            Run(
                "luminance, ViSP's 7-tap gradient",
                "luminance",
                interaction="current",
                gain=30.0,
                mu=0.0,
                true_depth=False,
                stencil="visp-7-tap",
            ),
            Run("luminance, 5-point gradient", "luminance", interaction="current", gain=30.0, mu=0.0, true_depth=False),
            Run(
                "WPM, a = 650 (the paper's)",
                "wpm6",
                interaction="current",
                gain=30.0,
                true_depth=False,
                shift="auto",
                weight=RadialWeight(650.0),
            ),
            Run(
                "WPM, a = 19734 (leak 1e-3 on this camera)",
                "wpm6",
                interaction="current",
                gain=30.0,
                true_depth=False,
                shift="auto",
                weight=RadialWeight(19734.5),
            ),
        ),
        iterations=400,
        dt=0.04,
        paper="ViSP 3.5, its example run here (docs/visp.md): stop test (‖e‖² <= 1e4 on the 0-255 scale) at "
        "step 271, 2.9e-4 m and 1.6e-2 deg; after 399 steps 5.0e-6 m and 2.8e-4 deg; 24.3 ms a step",
        notes=(
            "ViSP's set-up: Klimt.pgm of visp-images-data on a 0.6 m x 0.43 m plane, a 320x240 camera, "
            "px = py = 870; desired 1 m in front, start cMo = (0, 0, 1.2 m) with θu = (15, -5, 20) deg; "
            "L at the current image with Z = 1, lambda = 30, dt = 0.04 s, ViSP's velocity limits, 8-bit images",
            "first_below in summary.json: the step at which ViSP's stop test would stop each luminance run",
            "WPM does not reach the pose from this start with either weight, with lambda from 1 to 30 and the "
            "current, mean or desired L: the velocity limits hold it, and it stalls 0.36 m and 22 deg away (a fitted "
            "to the camera) or runs to a wrong equilibrium (a = 650)",
            "the paper's a = 650 was chosen for 640x480 at px = 800: on this camera the weight keeps 0.80 of its "
            "peak on the border; RadialWeight.vanishing_on(camera, 1e-3) gives a = 19734",
            "not a paper experiment: the example users of ViSP know, for comparison",
        ),
        sensor="8bit",
        start_frame="cMo",
        camera=(320, 240, 870.0, 870.0, 160.0, 120.0),
        velocity_limits=True,
        stop_below=100 / 255,
    ),
    "visp-mapping": Setup(
        "visp-mapping",
        "ViSP's photometric mapping example: DCT-VS and PCA-VS, 6 dof, the Klimt image, current L",
        "klimt",
        0.8,
        ((0.0, 0.0, 1.0), (15.0, -5.0, 5.0)),
        (
            _mapping_run("DCT-32, ViSP's 7-tap gradient", "dct", "visp-7-tap"),
            _mapping_run("DCT-32, 5-point gradient", "dct", "5-point"),
            _mapping_run("PCA-32 of 2000 views, 7-tap", "pca", "visp-7-tap"),
        ),
        iterations=399,
        dt=0.04,
        paper=VISP_MAPPING_RESULT,
        notes=(
            "ViSP's example/direct-visual-servoing/photometricMappingVisualServoing.cpp (lagadic/visp efb30f05): "
            "Klimt.pgm on a 0.6 m x 0.42 m plane, a 320x240 camera, px = py = 870; desired 0.8 m in front, start "
            "cMo = (0, 0, 1.0 m) with θu = (15, -5, 5) deg; 32 DCT coefficients or PCA components, border 10, "
            "L at the current image with Z = 0.8; v = -λ (H + μ diag H)⁻¹ Lᵀe, λ = 5, μ = 0.01 for 49 "
            "iterations, then 1e-4; dt = 0.04 s; vpSimulatorCamera's limits (1 m/s, 90 deg/s); 8-bit images",
            "the PCA basis is learnt from the example's 2000 views: its random generator (vpUniRand(17)) and "
            "look-at poses, through our renderer",
            "first_below in summary.json: the iteration at which the example's stop test (‖s - s*‖² <= 200 "
            "on the 0-255 scale) stops it; the example runs at most 399 iterations",
            "not a paper experiment: ViSP's own example of the DCT-VS and PCA-VS papers, for comparison",
        ),
        sensor="8bit",
        start_frame="cMo",
        camera=(320, 240, 870.0, 870.0, 160.0, 120.0),
        velocity_limits=(1.0, math.pi / 2),
        stop_below=math.sqrt(200.0) / 255,
        plane_width=0.6,
        plane_height=0.42,
    ),
}

__all__ = ["EXPERIMENTS", "Run", "Setup"]
