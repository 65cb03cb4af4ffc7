"""Lighting-invariant moment features, MomentFeatures(photometric="affine") (features/
photometric.py): invariance to I -> g I + o, the moments of I² moving as those of I, the
exact Jacobian with respect to (m, n_00), L against the camera's motion (tests/physics.py's
renderer, nothing of the library's formulas), the closed loop unchanged by the light, and the
errors."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from photomoments import _core
from photomoments.features.photometric import affine_features, normalised_moments
from physics import (
    CAM,
    FULL,
    POSE_FULL,
    POSE_PATCH,
    H,
    check_dense_normal_equations,
    dense_fd_column_errors,
    fd_interaction,
    plane_params,
    render_stack,
    row_errors,
)

WEIGHT = pm.RadialWeight(a=2500.0)  # vanishes on the border: eq. (28)'s assumption holds


def feature(dof=6, weight=WEIGHT):
    return pm.MomentFeatures(CAM, dof=dof, photometric="affine", depth=1.05, weight=weight, warn_border=False)


@pytest.fixture(scope="module")
def stack():
    return render_stack(POSE_FULL, FULL)


@pytest.mark.parametrize("dof", [4, 6])
@pytest.mark.parametrize("weight", [WEIGHT, pm.UniformWeight()])
@pytest.mark.parametrize("g,o", [(0.5, -0.2), (2.0, 0.2), (1.3, 0.07), (0.6, 0.1)])
def test_the_features_do_not_see_a_change_of_light(stack, dof, weight, g, o):
    # Measured: at most 8.9e-15 (6 dof) over these gains and offsets, features of order 1.
    f = feature(dof, weight)
    desired = f.measure(stack[0])
    current = f.measure(stack[3], reference=desired)
    lit = f.measure(g * stack[3] + o, reference=desired)
    np.testing.assert_allclose(lit.s, current.s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.measure(g * stack[0] + o, reference=desired).s, desired.s, rtol=0, atol=1e-12)
    # and the raw features do see it
    raw = pm.MomentFeatures(CAM, dof=dof, depth=1.05, weight=weight, warn_border=False)
    d = raw.measure(stack[0])
    assert np.max(np.abs(raw.measure(g * stack[3] + o, reference=d).s - raw.measure(stack[3], reference=d).s)) > 1e-3


def test_an_offset_that_takes_the_mass_below_zero_is_still_a_change_of_light(stack):
    """The raw mass test ("nothing in view" at m00 <= 0) is not the invariant features': an
    offset of -0.6 makes m00 negative, and the features are those of the image (the V-C grid
    at gain 0.5, offset -0.2 lost 8 runs to it before)."""
    f = feature(4)
    desired = f.measure(stack[0])
    dark = 0.5 * stack[3] - 0.8
    assert pm.MomentEngine(CAM, 0, WEIGHT).moments(dark)[0, 0] < 0
    np.testing.assert_allclose(
        f.measure(dark, reference=desired).s, f.measure(stack[3], reference=desired).s, atol=1e-12
    )


def test_the_sensors_noise_is_taken_out_of_the_spread(stack):
    """Noise added after the light (a sensor's) does not scale with the gain: its variance
    biases σ, and so a_n. With `noise` set to its s.d. the bias goes: the current image
    0.6 I - 0.1 + N(0, s²) at the desired pose against I + N(0, s²), s = 1/255, the a_n error
    averaged over 32 draws of both images."""
    s = 1 / 255
    rng = np.random.default_rng(0)
    scene = 0.2 + 0.4 * stack[0]  # a photograph's contrast on [0.2, 0.6]
    errors = {}
    for noise in (0.0, s):
        f = pm.MomentFeatures(CAM, dof=4, photometric="affine", depth=1.05, weight=WEIGHT, noise=noise)
        a_n = []
        for _ in range(32):
            desired = f.measure(scene + s * rng.standard_normal(scene.shape))
            current = f.measure(0.6 * scene - 0.1 + s * rng.standard_normal(scene.shape), reference=desired)
            a_n.append(f.error(current, desired)[2])
        errors[noise] = (float(np.mean(a_n)), float(np.std(a_n) / np.sqrt(len(a_n))))
    # measured: -7.4e-6 (s.e. 0.8e-6: 9.3 s.e. from 0) without, 1.3e-6 (s.e. 0.9e-6) with
    (biased, se0), (corrected, se1) = errors[0.0], errors[s]
    assert abs(biased) > 6 * se0 and abs(corrected) < 3 * se1, errors
    with pytest.raises(ValueError, match="noise is the affine"):
        pm.MomentFeatures(CAM, noise=0.01)
    assert "noise=0.01" in repr(pm.MomentFeatures(CAM, photometric="affine", noise=0.01))


def test_the_moments_of_the_squared_image_move_as_the_image_does(stack):
    # Under brightness constancy any f(I) is carried with the image, so eq. (28) holds for the
    # moments of I² (the weight vanishing on the border). Measured, worst row of p + q <= 3:
    # 1.46e-4 for I² (n_00: 3.7e-5), 1.24e-4 for I itself: the central difference's truncation.
    terms = WEIGHT.polynomial_terms()
    engine = pm.MomentEngine(CAM, _core.required_order(3, terms), WEIGHT, warn_border=False)
    n, Lfd = fd_interaction(engine, stack**2)
    La = pm.interaction_matrix(n, 3, plane_params(POSE_FULL), WEIGHT)
    rel = row_errors(La, Lfd)
    assert rel.max() < 5e-4 and rel[0] < 1.5e-4


def test_the_jacobian_in_the_moments_and_n00_is_exact(stack):
    # ∂s/∂(m_pq, n_00) (6, 11) against central differences of normalised_moments and
    # affine_features, step 1e-6 relative: measured 2.9e-10 of the largest entry.
    f = feature(6)
    desired = f.measure(stack[0])
    current = f.measure(1.1 * render_stack(POSE_PATCH, FULL)[0] + 0.02, reference=desired)
    ref = desired.reference
    assert ref is not None and current.ds_dm.shape == (6, 11)

    def s_of(x):
        m = current.m.copy()
        for (p, q), v in zip(pm.moment_indices(3), x[:10], strict=True):
            m[p, q] = v
        mh, _ = normalised_moments(m, x[10], f._weight_moments, ref.mu, ref.sigma)
        return affine_features(mh, True, ref, 1.05, False, current.shift)[0]

    x0 = np.array([current.m[p, q] for p, q in pm.moment_indices(3)] + [current.n[0, 0]])
    fd = np.zeros((6, 11))
    for k in range(11):
        h = 1e-6 * max(abs(x0[k]), 1e-3 * abs(x0[0]))
        up, down = x0.copy(), x0.copy()
        up[k] += h
        down[k] -= h
        fd[:, k] = (s_of(up) - s_of(down)) / (2 * h)
    assert np.max(np.abs(current.ds_dm - fd)) < 2e-9 * np.max(np.abs(fd))


# Measured, per feature row (max_j |L - L_fd| / max_j |L_fd|): 4 dof 3.3e-5, 1.2e-4, 7.6e-5,
# 4.0e-4 (x_n, y_n, a_n, α); 6 dof the same and r_P1 5.1e-4, r_P2 6.6e-4; the raw features'
# rows 4.9e-5 to 4.8e-4 with the same renderer and step: the central difference's truncation.
ROW_TOL = {4: [1e-4, 4e-4, 2.5e-4, 1.2e-3], 6: [1e-4, 4e-4, 2.5e-4, 1.6e-3, 2e-3, 1.2e-3]}


@pytest.mark.parametrize("dof", [4, 6])
def test_the_interaction_matrix_matches_the_cameras_motion(stack, dof):
    f = feature(dof)
    desired = f.measure(stack[0])
    L = f.interaction(desired, plane_params(POSE_FULL))
    cols = []
    for j in range(6):
        up = f.measure(stack[1 + 2 * j], reference=desired).s
        down = f.measure(stack[2 + 2 * j], reference=desired).s
        cols.append((up - down) / (2 * H))
    Lfd = np.stack(cols, axis=1)
    rel = row_errors(L, Lfd)
    assert np.all(rel < ROW_TOL[dof]), rel
    # Full rank at the goal, conditioned about as the raw features are: measured condition
    # numbers (the dof's columns) 2316 (4 dof) and 37 600 (6 dof) against the raw features'
    # 1421 and 22 800 here, 1.63x and 1.65x: the price of normalising, on this texture.
    raw = pm.MomentFeatures(CAM, dof=dof, depth=1.05, weight=WEIGHT, warn_border=False)
    Lraw = raw.interaction(raw.measure(stack[0]), plane_params(POSE_FULL))
    cond = [np.linalg.cond(M[:, list(f.dof)]) for M in (L, Lraw)]
    assert cond[0] < 1.8 * cond[1]


def test_a_servo_under_other_light_takes_the_same_steps():
    # The closed loop, exact renderer: the current images 1.5 I - 0.1 give the same poses as I.
    texture = pm.sim.PlanarScene(FULL(*np.meshgrid(np.linspace(-1, 1, 400), np.linspace(-0.75, 0.75, 300))), 2.0)
    cdMo = pm.sim.pose((0, 0, 1.0))
    start = np.linalg.inv(pm.sim.pose((0.02, -0.01, 0.05), (0, 0, 6.0))) @ cdMo
    desired = texture.render(CAM, cdMo)

    class Light:
        def capture(self, image, frame=0):
            return 1.5 * image - 0.1

    runs = []
    for sensor in (None, Light()):
        law = pm.Servo(pm.MomentFeatures(CAM, dof=4, photometric="affine", depth=1.0), desired, interaction="desired")
        runs.append(pm.sim.simulate(law, texture, start, cdMo, iterations=60, threshold=0.0, sensor=sensor))
    plain, lit = runs
    assert plain.final_translation_error < 1e-3
    np.testing.assert_allclose(np.array(lit.poses), np.array(plain.poses), rtol=0, atol=1e-9)


def test_bad_input_is_named(stack):
    f = feature(4)
    with pytest.raises(ValueError, match="no contrast"):
        f.measure(np.full(CAM.shape, 0.5))
    desired = f.measure(stack[0])
    with pytest.raises(pm.TargetLost, match="nothing to normalise"):
        f.measure(np.full(CAM.shape, 0.5), reference=desired)
    raw = pm.MomentFeatures(CAM, dof=4, depth=1.05, weight=WEIGHT, warn_border=False)
    with pytest.raises(TypeError, match="photometric='raw'"):
        f.measure(stack[1], reference=raw.measure(stack[0]))
    with pytest.raises(ValueError, match="photometric must be one of raw, affine"):
        pm.MomentFeatures(CAM, photometric="zn")
    assert "photometric='affine'" in repr(f)


# --------------------------------------------------------------------------- ZN luminance


def test_zn_luminance_does_not_see_a_change_of_light(stack):
    # Measured: 1.3e-15 at most (s of order 1).
    f = pm.LuminanceFeature(CAM, photometric="affine", depth=1.05)
    desired = f.measure(stack[0])
    for g, o in ((0.5, -0.2), (2.0, 0.2), (1.3, 0.07)):
        lit, plain = f.measure(g * stack[3] + o, reference=desired), f.measure(stack[3], reference=desired)
        np.testing.assert_allclose(f.error(lit, desired), f.error(plain, desired), rtol=0, atol=1e-12)


def test_zn_luminance_interaction_matches_the_cameras_motion(stack):
    # Per velocity column, max_pixels |L - L_fd| / max_pixels |L_fd|: measured 2.2e-5 to 3.3e-4,
    # the raw luminance's 2.3e-5 to 3.2e-4 with the same renderer (the gradient's stencil).
    rel = dense_fd_column_errors(pm.LuminanceFeature(CAM, photometric="affine", depth=1.05), stack)
    assert rel.max() < 6e-4, rel


@pytest.mark.parametrize("where", ["desired", "current", "mean"])
def test_zn_normal_equations_equal_the_materialised_ones(stack, where):
    # The one-pass H and g (a, b summed once) against L (N, 6) built and multiplied in NumPy:
    # measured H 2.9e-15, g 1.1e-14 relative, the norm 8.5e-14 absolute (of ~500).
    f = pm.LuminanceFeature(CAM, photometric="affine", depth=1.05)
    desired = f.measure(stack[0])
    current = f.measure(1.3 * render_stack(POSE_PATCH, FULL)[0] + 0.1, reference=desired)
    check_dense_normal_equations(f, desired, current, where)


def test_zn_bad_input_is_named():
    f = pm.LuminanceFeature(CAM, photometric="affine")
    with pytest.raises(ValueError, match="no contrast inside the border"):
        f.measure(np.full(CAM.shape, 0.3))
    desired = f.measure(np.random.default_rng(0).random(CAM.shape))
    with pytest.raises(pm.TargetLost, match="no contrast"):
        f.measure(np.full(CAM.shape, 0.3), reference=desired)
    bad = np.full(CAM.shape, 0.3)
    bad[100, 100] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        f.measure(bad, reference=desired)
    assert "photometric='affine'" in repr(f)
