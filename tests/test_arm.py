"""The eye-in-hand arm (sim.arm, the extra photomoments[robot]): the Viper 850 model against
ViSP's closed forms, joint velocities that reproduce the camera twist, the twist held over a
step, joint speed limits, joint limits and singularities enforced and reported, bad
arguments, and the paper's IV-B2 on the arm."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import cli
from photomoments.sim.arm import VIPER850_DH

rtb = pytest.importorskip("roboticstoolbox")


def visp_fMw(q):
    """vpViper::get_fMw: the wrist frame in the base frame (ViSP's closed form)."""
    a1, a2, a3, d1, d4 = (VIPER850_DH[k] for k in ("a1", "a2", "a3", "d1", "d4"))
    c1, s1, c2, s2, c4, s4, c5, s5, c6, s6 = (f(x) for x in (q[0], q[1], q[3], q[4], q[5]) for f in (np.cos, np.sin))
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    M = np.eye(4)
    M[0, 0] = c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - s1 * (s4 * c5 * c6 + c4 * s6)
    M[1, 0] = -s1 * (c23 * (-c4 * c5 * c6 + s4 * s6) + s23 * s5 * c6) + c1 * (s4 * c5 * c6 + c4 * s6)
    M[2, 0] = s23 * (s4 * s6 - c4 * c5 * c6) - c23 * s5 * c6
    M[0, 1] = -c1 * (c23 * (c4 * c5 * s6 + s4 * c6) - s23 * s5 * s6) + s1 * (s4 * c5 * s6 - c4 * c6)
    M[1, 1] = -s1 * (c23 * (c4 * c5 * s6 + s4 * c6) - s23 * s5 * s6) - c1 * (s4 * c5 * s6 - c4 * c6)
    M[2, 1] = s23 * (c4 * c5 * s6 + s4 * c6) + c23 * s5 * s6
    M[0, 2] = c1 * (c23 * c4 * s5 + s23 * c5) - s1 * s4 * s5
    M[1, 2] = s1 * (c23 * c4 * s5 + s23 * c5) + c1 * s4 * s5
    M[2, 2] = -s23 * c4 * s5 + c23 * c5
    M[:2, 3] = c1 * (-c23 * a3 + s23 * d4 + a1 + a2 * c2), s1 * (-c23 * a3 + s23 * d4 + a1 + a2 * c2)
    M[2, 3] = s23 * a3 + c23 * d4 - a2 * s2 + d1
    return M


def visp_eJe(q):
    """vpViper::get_eJe = V fJw, with vpViper::get_fJw's closed form (the wrist's Jacobian)."""
    a1, a2, a3, d4, d6 = (VIPER850_DH[k] for k in ("a1", "a2", "a3", "d4", "d6"))
    c1, s1, c2, s2, c3, s3, c4, s4, c5, s5 = (f(x) for x in q[:5] for f in (np.cos, np.sin))
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    r = -c23 * a3 + s23 * d4 + a1 + a2 * c2
    fJw = np.zeros((6, 6))
    fJw[:, 0] = -s1 * r, c1 * r, 0, 0, 0, 1
    k = s23 * a3 + c23 * d4 - a2 * s2
    fJw[:, 1] = c1 * k, s1 * k, c23 * a3 - s23 * d4 - a2 * c2, -s1, c1, 0
    k = a3 * (s2 * c3 + c2 * s3) + (-s2 * s3 + c2 * c3) * d4
    fJw[:, 2] = c1 * k, s1 * k, -a3 * (s2 * s3 - c2 * c3) - d4 * (s2 * c3 + c2 * s3), -s1, c1, 0
    fJw[3:, 3] = c1 * s23, s1 * s23, c23
    fJw[3:, 4] = -c23 * c1 * s4 - s1 * c4, c1 * c4 - c23 * s1 * s4, s23 * s4
    fJw[3:5, 5] = (c1 * c23 * c4 - s1 * s4) * s5 + c1 * s23 * c5, (s1 * c23 * c4 + c1 * s4) * s5 + s1 * s23 * c5
    fJw[5, 5] = -s23 * c4 * s5 + c23 * c5
    wRf = visp_fMw(q)[:3, :3].T
    V = np.zeros((6, 6))
    V[:3, :3] = V[3:, 3:] = wRf
    V[:3, 3:] = sim.skew([0.0, 0.0, -d6]) @ wRf  # eMw's translation: -d6 along z
    return V @ fJw


def twist_matrix(aMb):
    """aVb: a twist in frame b, expressed in frame a."""
    R, t = aMb[:3, :3], aMb[:3, 3]
    return np.block([[R, sim.skew(t) @ R], [np.zeros((3, 3)), R]])


def regular_configurations(arm, n, seed=0, sv=0.05):
    """n joint configurations within the limits whose camera Jacobian is far from singular."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(arm.qlim[0], arm.qlim[1])
        if np.linalg.svd(arm.jacobian(q), compute_uv=False)[-1] > sv:
            out.append(q)
    return out


def test_the_viper850_is_visps_model():
    # The DH table, the tool changer and eMc: fkine and the Jacobian are ViSP's closed forms
    # (measured: 6.9e-16 and 6.9e-16).
    arm = sim.viper850()
    wMe = np.eye(4)
    wMe[2, 3] = VIPER850_DH["d6"]
    for q in np.random.default_rng(1).uniform(-3, 3, (20, 6)):
        assert np.abs(arm.robot.fkine(q).A - visp_fMw(q) @ wMe).max() < 1e-14
        assert np.abs(arm.fkine(q) - visp_fMw(q) @ wMe @ arm.eMc).max() < 1e-14
        assert np.abs(arm.robot.jacobe(q) - visp_eJe(q)).max() < 1e-14
    # ViSP's eMc for the PTGrey Flea2: the optical axis nearly along the flange's z.
    assert arm.eMc[:3, 2] @ [0, 0, 1] > 0.999 and np.allclose(arm.eMc[:3, 3], (-0.0456, -0.0013, 0.001))
    # The start: ViSP's simulated rest position, the camera looking down 0.61 m above the base.
    assert np.allclose(np.degrees(arm.q0), (0, -90, 180, 0, 90, 0))
    bMc = arm.fkine(arm.q0)
    assert bMc[:3, 2] @ [0, 0, -1] > 0.999 and bMc[2, 3] == pytest.approx(0.6074, abs=1e-4)


def test_joint_velocities_reproduce_the_camera_twist():
    # q̇ = cJ⁻¹ v at 30 configurations away from singularities, back through ViSP's closed-form
    # Jacobian and eMc's twist matrix (measured worst 2.8e-15 of the twist), and through
    # central differences of the forward kinematics along q̇ (measured 2.8e-10, the
    # differences' own error).
    arm = sim.viper850(qd_max=1e6)
    cVe = twist_matrix(np.linalg.inv(arm.eMc))
    rng = np.random.default_rng(2)
    worst_jacobian = worst_fd = 0.0
    for q in regular_configurations(arm, 30):
        v = rng.normal(size=6) * (0.1, 0.1, 0.1, 0.3, 0.3, 0.3)
        st = arm.joint_velocity(q, v)
        assert st.status == pm.Status.OK and st.scale == 1.0
        worst_jacobian = max(worst_jacobian, np.abs(cVe @ visp_eJe(q) @ st.velocity - v).max() / np.abs(v).max())
        h = 1e-5
        cMb = np.linalg.inv(arm.fkine(q))
        plus, minus = cMb @ arm.fkine(q + h * st.velocity), cMb @ arm.fkine(q - h * st.velocity)
        w = (sim.thetau(plus[:3, :3]) - sim.thetau(minus[:3, :3])) / (2 * h)
        fd = np.r_[(plus[:3, 3] - minus[:3, 3]) / (2 * h), w]
        worst_fd = max(worst_fd, np.abs(fd - v).max())
    assert worst_jacobian < 1e-13, worst_jacobian
    assert worst_fd < 1e-9, worst_fd


# Measured worst: one Runge-Kutta step 3.6e-9 (dt = 0.04 s) and 3.4e-7 (0.1 s), four 1.4e-11
# and 1.2e-9 (order 4: 4^4 = 256 times closer).
@pytest.mark.parametrize("dt,tol,tol4", [(0.04, 1e-8, 5e-11), (0.1, 1e-6, 5e-9)])
def test_a_step_holds_the_twist(dt, tol, tol4):
    # Arm.move holds the twist for dt as the robot's Cartesian controller does: the camera
    # ends where the SE(3) exponential puts it (sim.simulate's motion). One Euler step in the
    # joints (q + q̇ dt) is off by 1.4e-4 and 8.5e-4 here.
    arm = sim.viper850(qd_max=1e6)
    rng = np.random.default_rng(3)
    for q in regular_configurations(arm, 10, seed=4, sv=0.1):
        v = rng.normal(size=6) * (0.05, 0.05, 0.05, 0.2, 0.2, 0.2)
        m = arm.move(q, v, dt)
        assert m.status == pm.Status.OK and m.applied == 1.0 and m.joint is None
        assert np.abs(arm.fkine(m.q) - arm.fkine(q) @ sim.exp_se3(v, dt)).max() < tol
        finer = arm.move(q, v, dt, substeps=4)
        assert np.abs(arm.fkine(finer.q) - arm.fkine(q) @ sim.exp_se3(v, dt)).max() < tol4


def test_a_joint_speed_limit_scales_the_joint_velocity_as_a_whole():
    arm, free = sim.viper850(qd_max=(0.1, 0.1, 0.1, 0.2, 0.2, 0.3)), sim.viper850(qd_max=1e6)
    v = np.array([0.05, -0.02, 0.1, 0.3, -0.2, 0.5])
    st, unlimited = arm.joint_velocity(arm.q0, v), free.joint_velocity(arm.q0, v)
    ratio = np.abs(st.velocity) / arm.qd_max
    assert st.status == pm.Status.OK and 0 < st.scale < 1
    assert ratio.max() == pytest.approx(1.0, abs=1e-12)  # the fastest joint at its limit
    assert np.abs(st.velocity - st.scale * unlimited.velocity).max() < 1e-15  # same direction
    assert np.abs(arm.jacobian(arm.q0) @ st.velocity - st.scale * v).max() < 1e-12
    m = arm.move(arm.q0, v, 0.1)
    assert m.scale < 1 and m.applied < 1 and np.all(np.abs(m.velocity) <= arm.qd_max * (1 + 1e-12))


def small_task(rz_deg=10.0, features="wpm4"):
    """A fast positioning task: the bundled texture 1 m away, the start 3 cm, 2 cm, 5 cm and
    rz_deg about the optical axis off (wpm4 converges in 205 iterations)."""
    cam = pm.Camera.default()
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    goal = sim.pose((0, 0, 1.0))
    start = sim.move(goal, [0.03, -0.02, 0.05, 0, 0, math.radians(rz_deg)], 1.0)
    servo = pm.Servo(cam, scene.render(cam, goal), features=features, depth=1.0, interaction="current", gain=1.0)
    return servo, scene, start, goal


def test_the_arm_follows_the_camera_and_reports_its_speed_limits():
    # The 4-dof task on the arm: the same iterations and end as the camera alone (2.39e-11 m);
    # with a joint speed limit of 0.05 rad/s the law's first 34 steps are slowed, reported per
    # step, and the run still converges (in 223 iterations).
    servo, scene, start, goal = small_task()
    alone = sim.simulate(servo, scene, start, goal, iterations=300, dt=0.1)
    servo, *_ = small_task()
    tr = sim.simulate_arm(servo, scene, sim.viper850(), start, goal, iterations=300, dt=0.1)
    assert tr.converged and tr.iterations == alone.iterations == 205 and tr.stop_reason == ""
    assert tr.final_translation_error < 5e-11 and tr.final_rotation_error_deg < 2e-8
    assert tr.velocity_limited_steps == 0 and len(tr.joints) == len(tr.poses) == 205
    assert np.abs(tr.velocities - alone.velocities).max() < 1e-6
    for q, cMo in zip(tr.joints, tr.poses, strict=True):  # each pose is the arm's
        assert np.abs(np.linalg.inv(sim.viper850().fkine(q)) @ tr.bMo - cMo).max() < 1e-12
    slow = sim.viper850(qd_max=0.05)
    servo, *_ = small_task()
    tr = sim.simulate_arm(servo, scene, slow, start, goal, iterations=400, dt=0.1)
    assert tr.converged and tr.status == pm.Status.OK and tr.iterations == 223
    limited = tr.joint_scales < 1
    assert tr.velocity_limited_steps == limited.sum() == 34 and limited[:34].all()
    assert np.abs(tr.joint_velocities).max() <= 0.05 * (1 + 1e-12)
    assert np.abs(tr.joint_velocities[limited]).max(axis=1).min() > 0.049  # slowed to the limit


def test_a_joint_limit_stops_the_joint_on_it_and_ends_the_run():
    # Joint 6 turns the camera about its optical axis: 2 degrees of room each way, and the
    # task asks for about 7.6. The joint stops exactly on its limit, no joint ever passes one.
    free = sim.viper850()
    qlim = free.qlim.copy()
    qlim[:, 5] = free.q0[5] + np.radians([-2.0, 2.0])
    arm = sim.Arm(free.robot, eMc=free.eMc, qlim=qlim, q0=free.q0)
    servo, scene, start, goal = small_task()
    tr = sim.simulate_arm(servo, scene, arm, start, goal, iterations=300, dt=0.1)
    assert tr.status == sim.StopReason.JOINT_LIMIT and not tr.converged and tr.iterations < 300
    assert tr.stop_reason.startswith("joint 6 reached its lower limit (-2.00 deg) at iteration")
    assert tr.joints[-1, 5] == qlim[0, 5]
    assert np.all(tr.joints >= qlim[0]) and np.all(tr.joints <= qlim[1])
    assert np.abs(np.linalg.inv(arm.fkine(tr.joints[-1])) @ tr.bMo - tr.poses[-1]).max() < 1e-12


def test_a_singular_arm_is_reported_not_moved():
    arm = sim.viper850()
    wrist, elbow = arm.q0.copy(), arm.q0.copy()
    wrist[4] = 0.0  # joints 4 and 6 aligned
    elbow[2] = math.atan2(VIPER850_DH["d4"], -VIPER850_DH["a3"])  # the arm stretched: a3 s3 + d4 c3 = 0
    for q in (wrist, elbow):
        st = arm.joint_velocity(q, [0.01, 0, 0, 0, 0, 0.1])
        assert st.status == sim.StopReason.ARM_SINGULAR and st.sv_min < 1e-15 and np.all(st.velocity == 0)
    near = arm.q0.copy()
    near[4] = math.radians(2.0)  # σ_min 0.0099 < 0.02; at 10 degrees 0.049, fine
    servo, scene, start, goal = small_task()
    tr = sim.simulate_arm(servo, scene, arm, start, goal, iterations=50, dt=0.1, q0=near)
    assert tr.status == sim.StopReason.ARM_SINGULAR and tr.iterations == 1 and len(tr.poses) == len(tr.joints) == 1
    assert np.all(tr.velocities == 0) and np.all(tr.joint_velocities == 0)
    assert "near singular at iteration 1" in tr.stop_reason and tr.jacobian_sv_min[0] == pytest.approx(0.0099, abs=1e-4)
    near[4] = math.radians(10.0)
    assert arm.joint_velocity(near, [0.01, 0, 0, 0, 0, 0.1]).status == pm.Status.OK


@pytest.mark.parametrize(
    "options,exc,match",
    [
        (dict(eMc=np.eye(3)), ValueError, "eMc must have shape 4x4"),
        (dict(eMc=2 * np.eye(4)), ValueError, "eMc must be a rigid transform"),
        (dict(qd_max=0.0), ValueError, "qd_max must be > 0"),
        (dict(qd_max=[1.0, 2.0]), ValueError, "qd_max must have shape one number or six"),
        (dict(q0=[0.0] * 5), ValueError, "q0 must have shape 6"),
        (dict(q0=np.radians([0, -90, 180, 0, 130, 0])), ValueError, "q0 must be within the joint limits"),
        (dict(q0=[0, 0, 0, 0, math.nan, 0]), ValueError, "q0 must be finite"),
        (dict(singular_below=-1.0), ValueError, "singular_below must be >= 0"),
    ],
)
def test_bad_arm_options_are_named(options, exc, match):
    with pytest.raises(exc, match=match):
        sim.viper850(**options)


def test_bad_arms_and_runs_are_named():
    arm = sim.viper850()
    with pytest.raises(ValueError, match="robot must be a 6-axis"):
        sim.Arm(rtb.models.DH.Planar2())
    with pytest.raises(ValueError, match="robot must be a 6-axis"):
        sim.Arm(object())
    with pytest.raises(ValueError, match="qlim: each lower limit must be below"):
        sim.Arm(arm.robot, qlim=[[1.0] * 6, [0.0] * 6])
    servo, scene, start, goal = small_task()
    with pytest.raises(TypeError, match=r"arm must be a sim\.Arm"):
        sim.simulate_arm(servo, scene, "viper850", start, goal)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="q0 must be within the joint limits"):
        sim.simulate_arm(servo, scene, arm, start, goal, q0=np.radians([0, -90, 300, 0, 90, 0]))
    with pytest.raises(ValueError, match="dt must be > 0"):
        sim.simulate_arm(servo, scene, arm, start, goal, dt=0.0)
    with pytest.raises(ValueError, match="substeps must be >= 1"):
        sim.simulate_arm(servo, scene, arm, start, goal, substeps=0)
    with pytest.raises(ValueError, match="cMo_start must have shape 4x4"):
        sim.simulate_arm(servo, scene, arm, np.eye(3), goal)
    # The arm's own calls: the joints within the limits, a finite 6-vector twist, dt > 0.
    with pytest.raises(ValueError, match="q must be within the joint limits"):
        arm.joint_velocity(np.radians([0, -90, 300, 0, 90, 0]), np.zeros(6))
    with pytest.raises(ValueError, match="v must have shape 6"):
        arm.joint_velocity(arm.q0, np.ones(3))
    with pytest.raises(ValueError, match="v must be finite"):
        arm.move(arm.q0, np.full(6, np.nan), 0.04)
    with pytest.raises(ValueError, match="dt must be > 0"):
        arm.move(arm.q0, np.zeros(6), -1.0)
    # A start at a singular configuration is refused (the UR5's ready pose is one), not run.
    with pytest.raises(ValueError, match="is singular for this arm"):
        sim.Arm(rtb.models.DH.UR5(), q0=rtb.models.DH.UR5().qr)
    np.testing.assert_array_equal(sim.Arm(rtb.models.DH.Puma560()).q0, rtb.models.DH.Puma560().qn)


@pytest.mark.slow
def test_iv_b2_on_the_arm_from_the_command_line(tmp_path, capsys):
    # The paper's 6-dof experiment on its Viper 850: 1239 iterations to 1.8e-10 m and 2.0e-8 deg
    # (the camera alone: 1236, 1.8e-10 m); ViSP's joint speed limit slows the first 4 steps.
    out = tmp_path / "arm"
    assert cli.main(["experiment", "iv-b2", "--arm", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "arm, UWPM: no limit or singularity stopped it; joint speed limited in 4 steps" in printed
    s = json.loads((out / "summary.json").read_text())
    (run,) = s["runs"]
    assert run["converged"] and run["iterations"] == 1239 and run["status"] == "ok"
    assert run["final_translation_error_m"] < 5e-10 and run["final_rotation_error_deg"] < 5e-8
    assert run["arm"]["velocity_limited_steps"] == 4 and run["arm"]["stop_reason"] == ""
    assert run["arm"]["joints_start_deg"] == [0.0, -90.0, 180.0, 0.0, 90.0, 0.0]
    assert run["arm"]["closest_to_a_limit"] == dict(joint=5, margin_deg=30.0)
    assert s["arm"]["model"].startswith("Adept Viper 850") and "joints.png" in s["figures"]
    assert (out / "joints.png").stat().st_size > 10_000
