//! Many fused passes in one call: the runs of a batch step together (python/photomoments/sim/
//! batch.py), and each step of all of them renders and measures in `measure_planes`, one job a
//! task of the core's pool. Each job is one of the single-run passes (`MomentKernel.
//! plane_moments`, `plane_moments_and_squares`, `plane_moments_and_luminance`,
//! `Luminance.plane_project`), which run on one thread: a job gives the same bits whatever the
//! batch it is in and the number of threads. PCA-VS's jobs render their images (one a task),
//! then the jobs of one basis are projected together (`Pca::project_many`: each block of the
//! 73 MB basis read once for up to 8 images, each image's sums the bits `project` gives it).

use crate::error::Error;
use crate::image::ImageView;
use crate::moments::MomentEngine;
use crate::pixel_ops::PixelOps;
use crate::python::{pixel_ops, OpsTuple, PyLuminance, PyMomentKernel};
use crate::python_mapping::PyPca;
use crate::python_render::{homography, PyMipTexture};
use crate::render::{self, MipTexture, RenderOptions};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use rayon::prelude::*;
use std::sync::Arc;

/// One job as Python hands it over: (kernel, squares' kernel, luminance feature, PCA-VS
/// feature, plane (A, B, C) for PCA's L_s or None, texture, g, antialias, bias, ops); which of
/// the first four are given says which pass runs.
type JobTuple<'py> = (
    Option<Py<PyMomentKernel>>,
    Option<Py<PyMomentKernel>>,
    Option<Py<PyLuminance>>,
    Option<Py<PyPca>>,
    Option<(f64, f64, f64)>,
    Py<PyMipTexture>,
    PyReadonlyArray2<'py, f64>,
    bool,
    f64,
    Option<OpsTuple>,
);

/// Which pass a job runs.
enum Pass {
    Moments(Arc<MomentEngine>),
    Squares(Arc<MomentEngine>, Arc<MomentEngine>),
    Luminance(Py<PyLuminance>),
    MomentsAndLuminance(Arc<MomentEngine>, Py<PyLuminance>),
    /// s and, with a plane, L_s of the rendered image (the image is rendered by `run`, the
    /// projection made by `measure_planes` for all the jobs of one basis at once).
    Pca(Py<PyPca>, Option<[f64; 3]>),
}

struct Job {
    pass: Pass,
    tex: Arc<MipTexture>,
    g: [f64; 9],
    opt: RenderOptions,
    ops: Option<PixelOps>,
}

/// What a job gives: the moments, the squares' moments, luminance's (L_I*ᵀ (I − I*), SSD),
/// PCA-VS's rendered image (then its (s, L_s)).
#[derive(Default)]
struct Measured {
    m: Option<Vec<f64>>,
    n: Option<Vec<f64>>,
    lum: Option<([f64; 6], f64)>,
    image: Option<Vec<f64>>,
    pca: Option<(Vec<f64>, Option<Vec<f64>>)>,
}

fn job(py: Python<'_>, index: usize, t: JobTuple<'_>) -> PyResult<Job> {
    let (kernel, squares, luminance, pca, plane, texture, g, antialias, bias, ops) = t;
    let gv = g.as_array();
    if gv.dim() != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "jobs[{index}]: g must be 3x3, got shape {:?}",
            gv.dim()
        )));
    }
    if plane.is_some() && pca.is_none() {
        return Err(PyValueError::new_err(format!(
            "jobs[{index}]: a plane is PCA-VS's only"
        )));
    }
    let (pass, (width, height)) = match (kernel, squares, luminance, pca) {
        (None, None, None, Some(p)) => {
            let geom = p.get().inner.geometry();
            let plane = plane.map(|(a, b, c)| [a, b, c]);
            (Pass::Pca(p.clone_ref(py), plane), (geom.width, geom.height))
        }
        (Some(k), None, None, None) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::Moments(e), size)
        }
        (Some(k), Some(s), None, None) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::Squares(e, s.get().engine.clone()), size)
        }
        (None, None, Some(l), None) => {
            let geom = &l.get().inner.geom;
            let size = (geom.width, geom.height);
            (Pass::Luminance(l.clone_ref(py)), size)
        }
        (Some(k), None, Some(l), None) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::MomentsAndLuminance(e, l.clone_ref(py)), size)
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "jobs[{index}] must give a kernel, a kernel and its squares' kernel, a luminance \
                 feature, a kernel and a luminance feature, or a PCA-VS feature"
            )))
        }
    };
    Ok(Job {
        pass,
        tex: texture.get().inner.clone(),
        g: homography(gv),
        opt: RenderOptions { width, height, antialias, bias },
        ops: pixel_ops(ops),
    })
}

/// The job's single-run pass, on this thread (PCA-VS's: its image).
fn run(j: &Job) -> Result<Measured, Error> {
    let (tex, g, opt, ops) = (&*j.tex, &j.g, &j.opt, j.ops.as_ref());
    Ok(match &j.pass {
        Pass::Moments(e) => Measured {
            m: Some(render::plane_moments(tex, g, opt, e, ops)?),
            ..Default::default()
        },
        Pass::Squares(e, s) => {
            let (m, n) = render::plane_moments_and_squares(tex, g, opt, e, s, ops)?;
            Measured { m: Some(m), n: Some(n), ..Default::default() }
        }
        Pass::Luminance(l) => {
            let lum = render::plane_luminance(tex, g, opt, &l.get().inner, ops)?;
            Measured { lum: Some(lum), ..Default::default() }
        }
        Pass::MomentsAndLuminance(e, l) => {
            let (m, lum) = render::plane_moments_and_luminance(tex, g, opt, e, &l.get().inner, ops)?;
            Measured { m: Some(m), lum: Some(lum), ..Default::default() }
        }
        Pass::Pca(p, _) => {
            let geom = p.get().inner.geometry();
            let size = (geom.width, geom.height);
            let image = render::plane_image(tex, g, opt, ops, size, "the PCA-VS feature's")?;
            Measured { image: Some(image), ..Default::default() }
        }
    })
}

/// The PCA-VS jobs' projections, the jobs of one basis together (their images rendered).
fn project(jobs: &[Job], results: &mut [Result<Measured, Error>]) {
    let mut done = vec![false; jobs.len()];
    for first in 0..jobs.len() {
        let Pass::Pca(basis, _) = &jobs[first].pass else {
            continue;
        };
        if done[first] {
            continue;
        }
        let same: Vec<usize> = (first..jobs.len())
            .filter(|&i| matches!(&jobs[i].pass, Pass::Pca(p, _) if p.as_ptr() == basis.as_ptr()))
            .filter(|&i| results[i].is_ok())
            .collect();
        same.iter().for_each(|&i| done[i] = true);
        let pca = &basis.get().inner;
        let (w, h) = (pca.geometry().width, pca.geometry().height);
        let images: Vec<Vec<f64>> = same
            .iter()
            .map(|&i| {
                results[i]
                    .as_mut()
                    .ok()
                    .and_then(|r| r.image.take())
                    .expect("a rendered image")
            })
            .collect();
        let views: Vec<ImageView<'_, f64>> = images
            .iter()
            .map(|img| ImageView::from_slice(img, h, w).expect("h * w pixels"))
            .collect();
        let planes: Vec<Option<[f64; 3]>> = same
            .iter()
            .map(|&i| match &jobs[i].pass {
                Pass::Pca(_, plane) => *plane,
                _ => unreachable!("a PCA-VS job"),
            })
            .collect();
        for (&i, sums) in same.iter().zip(pca.project_many(&views, &planes)) {
            results[i] = sums.map(|sums| Measured { pca: Some(sums), ..Default::default() });
        }
    }
}

fn square<'py>(py: Python<'py>, m: Vec<f64>) -> Bound<'py, PyAny> {
    let n = (m.len() as f64).sqrt().round() as usize;
    Array2::from_shape_vec((n, n), m)
        .expect("(order + 1)² moments")
        .into_pyarray(py)
        .into_any()
}

/// The fused passes of `jobs`, each job a task of the core's pool (one alone runs on the
/// calling thread; PCA-VS's projections then on the pool, the jobs of one basis together);
/// releases the GIL. Each result is (moments (n, n), squares' moments, L_I*ᵀ (I − I*) (6,),
/// SSD, PCA-VS's s (k,), its L_s (k, 6)), None where the job did not ask, or the message of
/// the error the job's pass raised (the others still run).
#[pyfunction]
fn measure_planes<'py>(py: Python<'py>, jobs: Vec<JobTuple<'py>>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let jobs: Vec<Job> = jobs
        .into_iter()
        .enumerate()
        .map(|(i, t)| job(py, i, t))
        .collect::<PyResult<_>>()?;
    let results: Vec<Result<Measured, Error>> = py.detach(|| {
        let mut results: Vec<Result<Measured, Error>> = if jobs.len() == 1 {
            vec![run(&jobs[0])]
        } else {
            crate::pool::install(|| jobs.par_iter().map(run).collect())
        };
        project(&jobs, &mut results);
        results
    });
    let none = || py.None().into_bound(py);
    let array = |v: Option<Vec<f64>>, cols: usize| match v {
        Some(v) => Array2::from_shape_vec((v.len() / cols, cols), v)
            .expect("rows of cols")
            .into_pyarray(py)
            .into_any(),
        None => none(),
    };
    results
        .into_iter()
        .map(|r| match r {
            Err(e) => Ok(PyString::new(py, &e.to_string()).into_any()),
            Ok(Measured { m, n, lum, pca, .. }) => {
                let (gl, ssd) = match lum {
                    Some((gl, ssd)) => (
                        gl.to_vec().into_pyarray(py).into_any(),
                        ssd.into_pyobject(py)?.into_any(),
                    ),
                    None => (none(), none()),
                };
                let (s, l) = match pca {
                    Some((s, l)) => (s.into_pyarray(py).into_any(), array(l, 6)),
                    None => (none(), none()),
                };
                let items = [
                    m.map_or_else(none, |m| square(py, m)),
                    n.map_or_else(none, |n| square(py, n)),
                    gl,
                    ssd,
                    s,
                    l,
                ];
                Ok(PyTuple::new(py, items)?.into_any())
            }
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(measure_planes, m)?)?;
    Ok(())
}
