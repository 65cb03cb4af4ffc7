//! Many fused passes in one call: the runs of a batch step together (python/photomoments/sim/
//! batch.py), and each step of all of them renders and measures in `measure_planes`, one job a
//! task of the core's pool. Each job is one of the single-run passes (`MomentKernel.
//! plane_moments`, `plane_moments_and_squares`, `plane_moments_and_luminance`,
//! `Luminance.plane_project`), which run on one thread: a job gives the same bits whatever the
//! batch it is in and the number of threads.

use crate::error::Error;
use crate::moments::MomentEngine;
use crate::pixel_ops::PixelOps;
use crate::python::{pixel_ops, OpsTuple, PyLuminance, PyMomentKernel};
use crate::python_render::{homography, PyMipTexture};
use crate::render::{self, MipTexture, RenderOptions};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use rayon::prelude::*;
use std::sync::Arc;

/// One job as Python hands it over: (kernel, squares' kernel, luminance feature, texture, g,
/// antialias, bias, ops); which of the first three are given says which pass runs.
type JobTuple<'py> = (
    Option<Py<PyMomentKernel>>,
    Option<Py<PyMomentKernel>>,
    Option<Py<PyLuminance>>,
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
}

struct Job {
    pass: Pass,
    tex: Arc<MipTexture>,
    g: [f64; 9],
    opt: RenderOptions,
    ops: Option<PixelOps>,
}

/// What a job gives: the moments, the squares' moments, luminance's (L_I*ᵀ (I − I*), SSD).
type Measured = (Option<Vec<f64>>, Option<Vec<f64>>, Option<([f64; 6], f64)>);

fn job(py: Python<'_>, index: usize, t: JobTuple<'_>) -> PyResult<Job> {
    let (kernel, squares, luminance, texture, g, antialias, bias, ops) = t;
    let gv = g.as_array();
    if gv.dim() != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "jobs[{index}]: g must be 3x3, got shape {:?}",
            gv.dim()
        )));
    }
    let (pass, (width, height)) = match (kernel, squares, luminance) {
        (Some(k), None, None) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::Moments(e), size)
        }
        (Some(k), Some(s), None) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::Squares(e, s.get().engine.clone()), size)
        }
        (None, None, Some(l)) => {
            let geom = &l.get().inner.geom;
            let size = (geom.width, geom.height);
            (Pass::Luminance(l.clone_ref(py)), size)
        }
        (Some(k), None, Some(l)) => {
            let e = k.get().engine.clone();
            let size = (e.geometry().width, e.geometry().height);
            (Pass::MomentsAndLuminance(e, l.clone_ref(py)), size)
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "jobs[{index}] must give a kernel, a kernel and its squares' kernel, a luminance \
                 feature, or a kernel and a luminance feature"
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

/// The job's single-run pass, on this thread.
fn run(j: &Job) -> Result<Measured, Error> {
    let (tex, g, opt, ops) = (&*j.tex, &j.g, &j.opt, j.ops.as_ref());
    Ok(match &j.pass {
        Pass::Moments(e) => (Some(render::plane_moments(tex, g, opt, e, ops)?), None, None),
        Pass::Squares(e, s) => {
            let (m, n) = render::plane_moments_and_squares(tex, g, opt, e, s, ops)?;
            (Some(m), Some(n), None)
        }
        Pass::Luminance(l) => (
            None,
            None,
            Some(render::plane_luminance(tex, g, opt, &l.get().inner, ops)?),
        ),
        Pass::MomentsAndLuminance(e, l) => {
            let (m, lum) = render::plane_moments_and_luminance(tex, g, opt, e, &l.get().inner, ops)?;
            (Some(m), None, Some(lum))
        }
    })
}

fn square<'py>(py: Python<'py>, m: Vec<f64>) -> Bound<'py, PyAny> {
    let n = (m.len() as f64).sqrt().round() as usize;
    Array2::from_shape_vec((n, n), m)
        .expect("(order + 1)² moments")
        .into_pyarray(py)
        .into_any()
}

/// The fused passes of `jobs`, each job a task of the core's pool (one alone runs on the
/// calling thread); releases the GIL. Each result is (moments (n, n) or None, squares'
/// moments or None, L_I*ᵀ (I − I*) (6,) or None, SSD or None), or the message of the error
/// the job's pass raised (the others still run).
#[pyfunction]
fn measure_planes<'py>(py: Python<'py>, jobs: Vec<JobTuple<'py>>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let jobs: Vec<Job> = jobs
        .into_iter()
        .enumerate()
        .map(|(i, t)| job(py, i, t))
        .collect::<PyResult<_>>()?;
    let results: Vec<Result<Measured, Error>> = py.detach(|| {
        if jobs.len() == 1 {
            vec![run(&jobs[0])]
        } else {
            crate::pool::install(|| jobs.par_iter().map(run).collect())
        }
    });
    results
        .into_iter()
        .map(|r| match r {
            Err(e) => Ok(PyString::new(py, &e.to_string()).into_any()),
            Ok((m, n, lum)) => {
                let (gl, ssd) = match lum {
                    Some((gl, ssd)) => (Some(gl.to_vec().into_pyarray(py).into_any()), Some(ssd)),
                    None => (None, None),
                };
                let items = (m.map(|m| square(py, m)), n.map(|n| square(py, n)), gl, ssd);
                Ok(PyTuple::new(
                    py,
                    [
                        items.0.into_pyobject(py)?.into_any(),
                        items.1.into_pyobject(py)?.into_any(),
                        items.2.into_pyobject(py)?.into_any(),
                        items.3.into_pyobject(py)?.into_any(),
                    ],
                )?
                .into_any())
            }
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(measure_planes, m)?)?;
    Ok(())
}
