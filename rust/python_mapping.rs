//! pyo3 binding of the luminance mappings (`dct.rs`, `pca.rs`): `_core.Dct`, `_core.Pca`,
//! each a k-vector s of the image and its k x 6 interaction matrix; and of PGM-VS's Gaussian
//! mixture (`pgm.rs`), `_core.Pgm`, an image mapped to an image. The GIL is released around
//! every pass.

use crate::dct::Dct;
use crate::image::Pixel;
use crate::luminance::Luminance;
use crate::moments::Geometry;
use crate::pca::Pca;
use crate::pgm::Pgm;
use crate::python::{dtype_error, stencil_of, value_error, view2, with_image, PyLuminance};
use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

#[pyclass(name = "Dct", module = "photomoments._core", frozen)]
struct PyDct {
    inner: Dct,
}

fn dct_coefficients<T: Pixel + Element>(py: Python<'_>, dct: &Dct, a: &Bound<'_, PyArray2<T>>) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| dct.coefficients(view)).map_err(value_error)
}

fn dct_interaction<T: Pixel + Element>(
    py: Python<'_>,
    dct: &Dct,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| dct.interaction(view, plane)).map_err(value_error)
}

#[pymethods]
impl PyDct {
    #[new]
    #[pyo3(signature = (width, height, px, py, u0, v0, border, components, stencil = "5-point"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: usize,
        height: usize,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        border: usize,
        components: usize,
        stencil: &str,
    ) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let inner = Dct::new(geom, border, components, stencil_of(stencil)?).map_err(value_error)?;
        Ok(PyDct { inner })
    }

    /// The k DCT coefficients of the image's interior, zig-zag order; releases the GIL.
    fn coefficients<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = with_image!(image, "image", |a| dct_coefficients(py, &self.inner, a))?;
        Ok(s.into_pyarray(py))
    }

    /// L_s (k, 6) at the image for the plane (A, B, C); releases the GIL.
    fn interaction<'py>(
        &self,
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        plane: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let plane = [plane.0, plane.1, plane.2];
        let l = with_image!(image, "image", |a| dct_interaction(py, &self.inner, a, plane))?;
        let k = self.inner.len();
        Ok(Array2::from_shape_vec((k, 6), l).expect("k*6 entries").into_pyarray(py))
    }

    /// The (row, column) frequency of each coefficient.
    fn frequencies(&self) -> Vec<(usize, usize)> {
        self.inner.frequencies().to_vec()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

#[pyclass(name = "Pca", module = "photomoments._core", frozen)]
pub(crate) struct PyPca {
    pub(crate) inner: Pca,
}

fn pca_coefficients<T: Pixel + Element>(py: Python<'_>, pca: &Pca, a: &Bound<'_, PyArray2<T>>) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| pca.coefficients(view)).map_err(value_error)
}

fn pca_interaction<T: Pixel + Element>(
    py: Python<'_>,
    pca: &Pca,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| pca.interaction(view, plane)).map_err(value_error)
}

fn pca_both<T: Pixel + Element>(
    py: Python<'_>,
    pca: &Pca,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| pca.coefficients_and_interaction(view, plane))
        .map_err(value_error)
}

#[pymethods]
impl PyPca {
    #[new]
    #[pyo3(signature = (width, height, px, py, u0, v0, border, basis, mean, stencil = "5-point"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: usize,
        height: usize,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        border: usize,
        basis: PyReadonlyArray2<'_, f64>,
        mean: PyReadonlyArray1<'_, f64>,
        stencil: &str,
    ) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let b = basis.as_array();
        let d = (height.saturating_sub(2 * border)) * (width.saturating_sub(2 * border));
        if b.ncols() != d {
            return Err(PyValueError::new_err(format!(
                "basis must have one column per interior pixel ({d}), got shape {:?}",
                b.dim()
            )));
        }
        let data: Vec<f64> = b.iter().copied().collect();
        let mean: Vec<f64> = mean.as_array().iter().copied().collect();
        let inner = Pca::new(geom, border, data, mean, stencil_of(stencil)?).map_err(value_error)?;
        Ok(PyPca { inner })
    }

    /// s = U_k (x − x̄) (k,); releases the GIL.
    fn coefficients<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = with_image!(image, "image", |a| pca_coefficients(py, &self.inner, a))?;
        Ok(s.into_pyarray(py))
    }

    /// L_s = U_k L_I (k, 6) at the image for the plane (A, B, C); releases the GIL.
    fn interaction<'py>(
        &self,
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        plane: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let plane = [plane.0, plane.1, plane.2];
        let l = with_image!(image, "image", |a| pca_interaction(py, &self.inner, a, plane))?;
        let k = self.inner.len();
        Ok(Array2::from_shape_vec((k, 6), l).expect("k*6 entries").into_pyarray(py))
    }

    /// (s, L_s) at the image for the plane, in one read of the basis; releases the GIL.
    #[allow(clippy::type_complexity)]
    fn coefficients_and_interaction<'py>(
        &self,
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        plane: (f64, f64, f64),
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
        let plane = [plane.0, plane.1, plane.2];
        let (s, l) = with_image!(image, "image", |a| pca_both(py, &self.inner, a, plane))?;
        let k = self.inner.len();
        let l = Array2::from_shape_vec((k, 6), l).expect("k*6 entries").into_pyarray(py);
        Ok((s.into_pyarray(py), l))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

#[pyclass(name = "Pgm", module = "photomoments._core", frozen)]
struct PyPgm {
    inner: Pgm,
    geom: Geometry,
}

fn pgm_mixture<T: Pixel + Element>(py: Python<'_>, pgm: &Pgm, a: &Bound<'_, PyArray2<T>>) -> PyResult<Vec<f64>> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| pgm.mixture(view)).map_err(value_error)
}

fn pgm_luminance<T: Pixel + Element>(
    py: Python<'_>,
    pgm: &Pgm,
    geom: Geometry,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
    border: usize,
) -> PyResult<Luminance> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| Luminance::from_interior(geom, pgm.interior(view, border)?, plane, border))
        .map_err(value_error)
}

#[pymethods]
impl PyPgm {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(width: usize, height: usize, px: f64, py: f64, u0: f64, v0: f64, spread: f64) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let inner = Pgm::new(geom, spread).map_err(value_error)?;
        Ok(PyPgm { inner, geom })
    }

    /// G (H, W) of the image; releases the GIL.
    fn mixture<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let g = with_image!(image, "image", |a| pgm_mixture(py, &self.inner, a))?;
        let (h, w) = (self.geom.height, self.geom.width);
        Ok(Array2::from_shape_vec((h, w), g).expect("h*w entries").into_pyarray(py))
    }

    /// The luminance feature of G (the image's mixture, its analytic gradient) over the
    /// pixels `border` or more from the edge, for the plane: L_G and H = L_Gᵀ L_G, and
    /// `project` of another mixture; releases the GIL.
    fn luminance(
        &self,
        py: Python<'_>,
        image: &Bound<'_, PyAny>,
        plane: (f64, f64, f64),
        border: usize,
    ) -> PyResult<PyLuminance> {
        let plane = [plane.0, plane.1, plane.2];
        let inner = with_image!(image, "image", |a| pgm_luminance(
            py,
            &self.inner,
            self.geom,
            a,
            plane,
            border
        ))?;
        Ok(PyLuminance { inner })
    }

    /// h, the window's half-width in pixels (⌊3 spread + 0.5⌋).
    fn half_width(&self) -> usize {
        self.inner.half_width()
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDct>()?;
    m.add_class::<PyPca>()?;
    m.add_class::<PyPgm>()?;
    Ok(())
}
