//! pyo3 binding of the cost-type features: mutual information (`mi.rs`), `_core.MutualInformation`,
//! the MI of a current image with the desired one, its gradient and Hessian parts. The GIL
//! is released around every pass.

use crate::image::Pixel;
use crate::mi::{Evaluation, MutualInformation};
use crate::moments::Geometry;
use crate::python::{dtype_error, stencil_of, value_error, view2, with_image};
use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

#[pyclass(name = "MutualInformation", module = "photomoments._core", frozen)]
struct PyMutualInformation {
    inner: MutualInformation,
}

fn mi_new<T: Pixel + Element>(
    py: Python<'_>,
    geom: Geometry,
    a: &Bound<'_, PyArray2<T>>,
    options: (usize, usize, f64, f64, crate::luminance::Stencil),
) -> PyResult<MutualInformation> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    let (border, bins, lo, hi, stencil) = options;
    py.detach(|| MutualInformation::new(geom, view, border, bins, lo, hi, stencil))
        .map_err(value_error)
}

fn mi_evaluate<T: Pixel + Element>(
    py: Python<'_>,
    mi: &MutualInformation,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
    derivatives: bool,
    hessian: bool,
) -> PyResult<Evaluation> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| mi.evaluate(view, plane, derivatives, hessian))
        .map_err(value_error)
}

fn mi_joint<T: Pixel + Element>(
    py: Python<'_>,
    mi: &MutualInformation,
    a: &Bound<'_, PyArray2<T>>,
) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| mi.joint(view)).map_err(value_error)
}

type Hessians<'py> = Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)>;
/// What `evaluate` returns: MI, the gradient, the Hessian's parts.
type Evaluated<'py> = (f64, Option<Bound<'py, PyArray1<f64>>>, Hessians<'py>);

#[pymethods]
impl PyMutualInformation {
    #[new]
    #[pyo3(signature = (width, height, px, py, u0, v0, desired, border, bins, low, high, stencil = "5-point"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: usize,
        height: usize,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        desired: &Bound<'_, PyAny>,
        border: usize,
        bins: usize,
        low: f64,
        high: f64,
        stencil: &str,
    ) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let options = (border, bins, low, high, stencil_of(stencil)?);
        let inner = with_image!(desired, "desired", |a| mi_new(desired.py(), geom, a, options))?;
        Ok(PyMutualInformation { inner })
    }

    /// (MI, ∂MI/∂v (6,) or None, (H2, H1) (6, 6) each or None) of the current image for the
    /// plane: `derivatives` for the gradient, `hessian` for the Hessian's parts too.
    #[pyo3(signature = (image, plane, derivatives = true, hessian = false))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        plane: (f64, f64, f64),
        derivatives: bool,
        hessian: bool,
    ) -> PyResult<Evaluated<'py>> {
        let plane = [plane.0, plane.1, plane.2];
        let e = with_image!(image, "image", |a| mi_evaluate(
            py,
            &self.inner,
            a,
            plane,
            derivatives,
            hessian
        ))?;
        let grad = (derivatives || hessian).then(|| e.gradient.to_vec().into_pyarray(py));
        let square = |h: [f64; 36]| {
            Array2::from_shape_vec((6, 6), h.to_vec())
                .expect("36 entries")
                .into_pyarray(py)
        };
        Ok((e.mi, grad, e.hessian.map(|(h2, h1)| (square(h2), square(h1)))))
    }

    /// The joint histogram p(r, t) with the current image ((bins + 2)², r the desired's bins).
    fn joint<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = with_image!(image, "image", |a| mi_joint(py, &self.inner, a))?;
        let nb = self.inner.size();
        Ok(Array2::from_shape_vec((nb, nb), p)
            .expect("nb² entries")
            .into_pyarray(py))
    }

    /// The desired image's marginal p_r (bins + 2,).
    fn marginal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.marginal().to_vec().into_pyarray(py)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMutualInformation>()?;
    Ok(())
}
