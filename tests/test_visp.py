"""Agreement with ViSP 3.5 (benches/visp/peer.py feeds both the same images): moments,
interaction matrices of the moments and of x_n, y_n, a_n, L_I, a render and one luminance
control step; for point sets (benches/visp/points_peer.py), the moments and the interaction
matrices of a DISCRETE vpMomentObject. Skipped without ViSP (pkg-config `visp`) or a C++
compiler. And with ViSP's current source (benches/visp/mapping.py): DCT-VS and PCA-VS,
skipped without its build (benches/visp/build_visp_current.sh, which CI does not run).

The C++ side is built once (benches/visp/build/, keyed by a hash of the source and flags),
the comparison runs once per session. Tolerances are at most ten times the differences
measured (written next to each); docs/visp.md has the table.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benches" / "visp"


def _load(name: str, module: str):
    spec = importlib.util.spec_from_file_location(module, BENCH / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[module] = mod
    spec.loader.exec_module(mod)
    return mod


peer = _load("peer", "visp_peer")
mapping = _load("mapping", "visp_mapping")
points_peer = _load("points_peer", "visp_points_peer")
_reason = peer.missing_reason()
_current_reason = mapping.current_missing_reason()
needs_visp = pytest.mark.skipif(_reason is not None, reason=_reason or "")
needs_current = pytest.mark.skipif(_current_reason is not None, reason=_current_reason or "")


@pytest.fixture(scope="session")
def values(tmp_path_factory):
    if _reason is not None:
        pytest.skip(_reason)
    res = peer.compare(tmp_path_factory.mktemp("visp"), timing=False)
    return res["values"]


@pytest.fixture(scope="session")
def mapped(tmp_path_factory):
    return mapping.compare(tmp_path_factory.mktemp("visp_mapping"))


@pytest.fixture(scope="session")
def points(tmp_path_factory):
    if _reason is not None:
        pytest.skip(_reason)
    return points_peer.compare_points(tmp_path_factory.mktemp("visp_points"))


def test_moments_agree(values):
    # vpMomentObject(8).fromImage(I, cam, BLACK) = our uniform moments / 255.
    assert values["moments"]["rel_by_order"] < 5e-13  # measured 9.0e-14
    assert values["moments"]["rel_entry"] < 2e-12  # measured 2.3e-13


def test_moment_interaction_matrices_agree(values):
    # vpFeatureMomentBasic = eq. (23), every m_pq with p + q <= 3, on a plane tilted both ways.
    A, B, C = values["L"]["plane"]
    assert abs(A) > 0.1 and abs(B) > 0.1 and C > 0
    assert values["L"]["rel_row"] < 5e-13  # measured 7.3e-14


def test_normalized_centroid_agrees_but_for_visps_term(values):
    # x_n, y_n, a_n agree; so does every entry of L[x_n], L[y_n], L[a_n] but one: ViSP's vx
    # entry of L[x_n] reads -a_n C - A x_n - B y_n, the chain rule -a_n C - A x_n/2 - B y_n.
    x = values["xn"]
    assert x["rel_s"] < 2e-12  # measured 2.3e-13
    assert x["rel_row_others"] < 3e-14  # measured 3.2e-15
    assert x["worst_entry"] == [0, 0]
    assert x["rel_row_all"] > 1e-3  # measured 2.2e-3: the gap shows on this plane
    assert x["gap_vs_A_xn_over_2"] < 3e-12  # measured 2.8e-13: the gap is exactly A x_n / 2


def test_luminance_interaction_agrees_with_its_filter(values):
    # The same L_I = -∇Iᵀ L_x on both sides; only the gradient filters differ.
    li = values["L_I"]
    assert li["rel_visp_vs_numpy7"] < 3e-15  # measured 3.7e-16
    assert li["rel_ours_vs_numpy5"] < 1e-15  # measured 0 (bit-identical); 1e-15 allows a reordered rounding
    assert 0.1 < li["rel_raw_frobenius"] < 1.0  # measured 0.34: 5-point against 7-tap gradients


def test_renders_agree(values):
    # ViSP's COLORED mode (its default, the photometric example's) = grey(round(ours)).
    assert values["render_color"]["pixels_off_model"] == 0  # measured 0 of 149268
    # GRAY_SCALED (16-bit fixed point, truncated) = floor(ours).
    assert values["render_gray"]["pixels_off_model"] <= 10  # measured 1 of 149268
    assert values["render_gray"]["max_abs_minus_model"] <= 1  # measured 1
    assert values["grey_levels_lost"] == 62  # (unsigned char)(0.2126 g + 0.7152 g + 0.0722 g) < g


def test_luminance_step_follows_the_law(values):
    # v = -λ L⁺ (I - I*) on both sides, each with its own gradient filter.
    st = values["step"]
    assert st["rel_visp_vs_numpy7"] < 9e-13  # measured 9.2e-14
    assert st["rel_ours_vs_numpy5"] < 9e-11  # measured 9.3e-12 (normal equations against a pseudo-inverse)
    assert 0.02 < st["rel"] < 0.5  # measured 0.10: the filters differ


# ViSP's current source: vpLuminanceDCT and vpLuminancePCA (docs/visp.md, "ViSP's current
# source"), on the example's camera, Z = 0.8, border 10.


@needs_current
def test_dct_agrees_with_visps(mapped):
    # vpLuminanceDCT(k) in vpFeatureLuminanceMapping = DCTFeature(stencil="visp-7-tap"): s to
    # max |Δ| / max |s| 1.0e-15 (k = 32 and 300), L row by row 9.5e-15 (k = 32), 3.5e-14 (300).
    for k in (32, 300):
        r = mapped[f"dct{k}"]
        assert r["visp-7-tap"]["s"] < 1e-14
        assert r["visp-7-tap"]["L"] < 3e-13
        assert r["5-point"]["L"] > 1e-3  # measured 7.5e-3 (k = 32) and 8.1e-2 (300): the filters differ
    assert mapped["dct32"]["frequencies_first"] == [[0, 0], [0, 1], [1, 0], [2, 0], [1, 1], [0, 2]]


@needs_current
def test_pca_agrees_with_visps(mapped):
    # vpLuminancePCA::learn and PCAFeature.learn on the same 120 views (d = 66000).
    p = mapped["pca"]
    assert p["mean"] < 1e-15  # measured 0
    assert p["basis_cos_min"] > 1 - 4e-13  # the same directions up to sign: measured 1 - 4.1e-14
    assert p["basis_max_abs_after_sign"] < 9e-13  # measured 9.0e-14
    # Given the same basis, s and L agree to rounding, each way: measured 6.9e-15 and 2.5e-14
    # (ours in ViSP), 7.9e-15 and 5.3e-14 (ViSP's in ours).
    assert p["s_ours_basis_in_visp"] < 8e-14
    assert p["L_ours_basis_in_visp"] < 5e-13
    assert p["s_visp_basis_in_ours"] < 8e-14
    assert p["L_visp_basis_in_ours"] < 5e-13
    # Each side's own learning, signs aligned: measured 3.9e-14 (s) and 4.4e-13 (L).
    assert p["s_learnt"] < 3.9e-13
    assert p["L_learnt"] < 4e-12
    assert p["explained_sigma_ratio"] < 3.5e-13  # ViSP's σ_i / Σσ from our σ: measured 3.5e-14


@needs_visp
def test_point_set_moments_and_their_matrices_agree(points):
    # Nine points on a plane tilted both ways, as a DISCRETE vpMomentObject: moments to order
    # 6, vpFeatureMomentBasic (L[m_pq], p + q <= 3), vpFeatureMomentCentered (L[μ_pq]).
    A, B, C = points["plane"]
    assert abs(A) > 0.1 and abs(B) > 0.1 and C > 0
    assert points["moments_rel_entry"] < 2e-14  # measured 2.0e-15
    assert points["basic_rel_row"] < 6e-15  # measured 6.0e-16
    assert points["basic_m00_row_max"] == 0.0  # L[m00] = 0 for points, on both sides
    assert points["centred_rel_row"] < 6e-14  # measured 6.1e-15
    assert points["centred_low_rows_max"] < 7e-15  # μ00, μ10, μ01 are constants; measured 6.7e-16


@needs_visp
def test_point_set_features_agree(points):
    # vpFeatureMomentCommon on the DISCRETE objects against PointMomentFeatures(dof=4) (x_n,
    # y_n, a_n, α; a_n = Z* sqrt(a*/a), a = μ20 + μ02) and the chain rule of L[m_pq] for the
    # gravity centre and the area a.
    tol = {  # (s, L row): 10x the measured (s: 0 measured for x_g, y_g, a; 1e-15 allows a reordered rounding)
        "xg": (1e-15, 1.5e-16),  # L measured 1.3e-17
        "yg": (1e-15, 1e-16),  # L measured 5.5e-18
        "area": (1e-15, 3.5e-15),  # L measured 3.4e-16
        "xn": (2e-15, 2.5e-15),  # measured 1.9e-16, 2.2e-16
        "yn": (1.5e-15, 1.5e-15),  # measured 1.3e-16, 1.1e-16
        "an": (1.5e-15, 6e-15),  # measured 1.2e-16, 5.8e-16
        "alpha": (6e-15, 5e-14),  # measured 6.0e-16, 4.7e-15 (α modulo π on our side)
    }
    for name, (ts, tl) in tol.items():
        assert points[name]["rel_s"] < ts, name
        assert points[name]["rel_row"] < tl, name


@needs_visp
def test_issue_18s_example_is_visps(points):
    # Points (1, 1), (2, 2) at Z = 1: ViSP's L[y_g] has ωx = 3.5 (the dense formula 4.25);
    # tests/test_points.py checks ours equal to this row.
    assert points["example_L_yg"] == [0.0, -1.0, 1.5, 3.5, -2.5, -1.5]
