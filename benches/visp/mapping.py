"""DCT-VS and PCA-VS beside ViSP's own (vpLuminanceDCT, vpLuminancePCA through
vpFeatureLuminanceMapping), built from ViSP's current source (build_visp_current.sh), on the
same 8-bit images; and ViSP's photometricMappingVisualServoing example (mapping_servo.cpp).

    python benches/visp/mapping.py            # the agreement table (docs/visp.md)
    python benches/visp/mapping.py servo      # ViSP's example, DCT and PCA (about 3 minutes)
    python benches/visp/mapping.py servo --visp-views 2000   # and ViSP's own PCA learning (slow)

The images: the bundled texture on a 0.6 m plane, ViSP's example camera (320x240,
px = py = 870), a view 0.8 m away tilted by a few degrees, Z = 0.8 (the example's), border
10. Both sides read the same PGM files. Without the current build the script says how to make
it and exits 2. `compare()` and `servo()` return the numbers tests/test_visp.py checks.
"""

# ruff: noqa: E402
from __future__ import annotations

import os

for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from visp_build import KLIMT, build, current_missing_reason, run_json, write_pgm

CAMERA = (320, 240, 870.0, 870.0, 160.0, 120.0)  # the example's
DEPTH = 0.8  # the example's Z (vpFeatureLuminance::init) and desired distance
PLANE_WIDTH = 0.6
POSE_T, POSE_R_DEG = (0.012, -0.008, 0.83), (3.0, -2.0, 4.0)
DCT_SIZES = (32, 300)
PCA_COMPONENTS, PCA_VIEWS, VIEWS_SEED = 32, 120, 5


def rel_rows(ours: np.ndarray, theirs: np.ndarray) -> float:
    """max |Δ| over a row divided by the row's largest |entry|, the largest over the rows."""
    o, t = np.atleast_2d(ours), np.atleast_2d(theirs)
    return float((np.abs(o - t).max(axis=1) / np.abs(t).max(axis=1)).max())


def rel_all(ours: np.ndarray, theirs: np.ndarray) -> float:
    """max |Δ| / max |theirs|."""
    return float(np.abs(ours - theirs).max() / np.abs(theirs).max())


def _images(work: Path) -> tuple[object, np.ndarray, np.ndarray]:
    """The camera, the test image (uint8) and the learning views (uint8), written as PGM."""
    import photomoments as pm
    from photomoments import sim

    cam = pm.Camera(*CAMERA)
    scene = sim.PlanarScene(pm.bundled_image(), PLANE_WIDTH)
    cdMo = sim.pose((0.0, 0.0, DEPTH))
    image = np.clip(np.round(scene.render(cam, sim.pose(POSE_T, POSE_R_DEG))), 0, 255).astype(np.uint8)
    views = sim.learning_views(scene, cam, cdMo, PCA_VIEWS, seed=VIEWS_SEED, max_offset_m=0.03, max_tilt_deg=3.0)
    views = np.clip(np.round(views), 0, 255).astype(np.uint8)
    write_pgm(work / "image.pgm", image)
    for i, v in enumerate(views):
        write_pgm(work / f"view-{i:04d}.pgm", v)
    (work / "views.txt").write_text("".join(f"{work / f'view-{i:04d}.pgm'}\n" for i in range(len(views))))
    return cam, image, views


def compare(work: Path) -> dict:
    """Both sides on the same images: s and L of the DCT (k = 32 and 300), of the PCA with
    each side's learnt basis, with ours given to ViSP and ViSP's given to ours, and the bases."""
    import photomoments as pm

    exe = build("visp_mapping_peer", current=True)
    cam, image, views = _images(work)
    img = image.astype(np.float64)
    ours_pca = pm.PCAFeature.learn(cam, views.astype(np.float64), components=PCA_COMPONENTS, depth=DEPTH,
                                   stencil="visp-7-tap")  # fmt: skip
    ours_pca.basis.tofile(work / "our_basis.bin")
    ours_pca.mean.tofile(work / "our_mean.bin")
    job = [f"cam {CAMERA[2]!r} {CAMERA[3]!r} {CAMERA[4]!r} {CAMERA[5]!r}", f"depth {DEPTH!r}"]
    job += [
        f"pca_learn {PCA_COMPONENTS} {work / 'views.txt'} {work / 'image.pgm'}",
        f"pca_given {work / 'our_basis.bin'} {work / 'our_mean.bin'} {PCA_COMPONENTS} {work / 'image.pgm'}",
    ]
    res: dict = {}
    for k in DCT_SIZES:  # one run per k: the peer's JSON has one "dct" member
        (work / "job.txt").write_text("\n".join([*job[:2], f"dct {k} {work / 'image.pgm'}"]) + "\n")
        visp = run_json([str(exe), str(work / "job.txt"), str(work)])["dct"]
        s_visp, L_visp = np.array(visp["s"]), np.array(visp["L"])
        row = {}
        for stencil in ("visp-7-tap", "5-point"):
            f = pm.DCTFeature(cam, components=k, depth=DEPTH, stencil=stencil)
            m = f.measure(img)
            row[stencil] = dict(s=rel_all(m.s, s_visp), L=rel_rows(f.interaction(m), L_visp))
        row["frequencies_first"] = [list(p) for p in pm.DCTFeature(cam, components=6).frequencies]
        res[f"dct{k}"] = row
    (work / "job.txt").write_text("\n".join(job) + "\n")
    visp = run_json([str(exe), str(work / "job.txt"), str(work)])
    d = ours_pca.pixels
    vb = np.fromfile(work / "visp_basis.bin").reshape(PCA_COMPONENTS, d)
    vm = np.fromfile(work / "visp_mean.bin")
    signs = np.sign(np.einsum("ij,ij->i", vb, ours_pca.basis))
    cos = np.abs(np.einsum("ij,ij->i", vb, ours_pca.basis))
    m = ours_pca.measure(img)
    s_ours, L_ours = m.s, ours_pca.interaction(m)
    learnt, given = visp["pca_learn"], visp["pca_given"]
    with_visps = pm.PCAFeature(cam, vb, vm, depth=DEPTH, stencil="visp-7-tap")
    mv = with_visps.measure(img)
    # ViSP's "explained variance": σ_i / Σσ over all n singular values of the centred views.
    sig = np.sqrt(np.clip(np.linalg.eigvalsh(_gram(views, ours_pca.border))[::-1], 0.0, None))
    res["pca"] = dict(
        views=len(views),
        d=d,
        mean=rel_all(ours_pca.mean, vm),
        basis_cos_min=float(cos.min()),
        basis_max_abs_after_sign=float(np.abs(vb - signs[:, None] * ours_pca.basis).max()),
        basis_sign_flips=int((signs < 0).sum()),
        explained_sigma_ratio=rel_all((sig / sig.sum())[:PCA_COMPONENTS], np.array(learnt["explained"])),
        s_learnt=rel_all(signs * s_ours, np.array(learnt["s"])),
        L_learnt=rel_rows(signs[:, None] * L_ours, np.array(learnt["L"])),
        s_ours_basis_in_visp=rel_all(s_ours, np.array(given["s"])),
        L_ours_basis_in_visp=rel_rows(L_ours, np.array(given["L"])),
        s_visp_basis_in_ours=rel_all(mv.s, np.array(learnt["s"])),
        L_visp_basis_in_ours=rel_rows(with_visps.interaction(mv), np.array(learnt["L"])),
        visp_learn_s=learnt["seconds_learn"],
    )
    return res


def _gram(views: np.ndarray, border: int) -> np.ndarray:
    x = views[:, border:-border, border:-border].reshape(len(views), -1).astype(np.float64)
    x -= x.mean(axis=0)
    g: np.ndarray = x @ x.T
    return g


def our_basis(texture: Path, work: Path, views: int = 2000) -> tuple[Path, Path]:
    """Our PCA basis (32 components, ViSP's 7-tap gradient) from the example's `views`
    learning views through our renderer (the visp-mapping experiment's), as raw float64."""
    import photomoments as pm
    from photomoments.app import scenes
    from photomoments.app.experiments.visp_views import example_views

    os.environ["PHOTOMOMENTS_VISP_IMAGES"] = str(texture.parents[1])
    cam = pm.Camera(*CAMERA)
    scene = scenes.scene("klimt", width_m=0.6, height_m=0.42)
    stack = example_views(scene, cam, views, 0.6, 0.42, DEPTH)
    f = pm.PCAFeature.learn(cam, stack * 255, components=PCA_COMPONENTS, depth=DEPTH, stencil="visp-7-tap")
    basis, mean = work / "example_basis.bin", work / "example_mean.bin"
    f.basis.tofile(basis)
    f.mean.tofile(mean)
    return basis, mean


def servo(texture: Path, work: Path, visp_views: int = 0) -> dict:
    """ViSP's example (mapping_servo.cpp) run through its 399 passes (the JSON has the pass
    its stop test stops at): DCT; PCA with our basis of the example's 2000 views; and, if
    `visp_views`, PCA learnt by ViSP from that many (500: 6 minutes here; 2000 about 16 times as long)."""
    exe = build("mapping_servo", current=True)
    basis, mean = our_basis(texture, work)
    runs = {"dct": ["dct"], "pca_our_basis": ["pca", "--basis", str(basis), "--mean", str(mean)]}
    if visp_views:
        runs["pca_visp_learnt"] = ["pca", "--views", str(visp_views)]
    out = {}
    for name, args in runs.items():
        trace = work / f"{name}.csv"
        r = run_json([str(exe), str(texture), *args, "--run-through", "--trace", str(trace)])
        r["trace"] = np.loadtxt(trace, delimiter=",", ndmin=2).tolist()
        out[name] = r
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", nargs="?", choices=("table", "servo"), default="table")
    ap.add_argument("--visp-views", type=int, default=0, help="servo: also ViSP's PCA learnt from this many views")
    ap.add_argument("--json", type=Path, help="also write the raw results here")
    args = ap.parse_args(argv)
    if reason := current_missing_reason():
        print(reason, file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        if args.what == "servo":
            if not KLIMT.is_file():
                print(f"{KLIMT} not found: sudo apt-get install visp-images-data", file=sys.stderr)
                return 2
            res = servo(KLIMT, Path(tmp), args.visp_views)
            for k, r in res.items():
                print(k, {a: b for a, b in r.items() if a != "trace"})
        else:
            res = compare(Path(tmp))
            print(json.dumps(res, indent=1))
    if args.json:
        args.json.write_text(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
