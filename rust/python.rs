//! pyo3 binding: the native module `photomoments._core`.
//!
//! Kept thin on purpose: the Python package validates arguments and builds weight maps; this
//! layer converts NumPy arrays to views, releases the GIL around the kernel and turns every
//! core error into a Python exception. The signatures are mirrored in `_core.pyi`.

use crate::error::Error;
use crate::features::{FeatureSet, NM};
use crate::image::{ImageView, Pixel};
use crate::interaction::{self, GradientTerm};
use crate::luminance::{Luminance, Stencil, H_BLOCK};
use crate::luminance_matrix;
use crate::moments::{Geometry, MomentEngine};
use crate::robust::MEstimator;
use numpy::ndarray::{Array2, Array3};
use numpy::{
    Element, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyReadonlyArray3,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::sync::Arc;

pub(crate) fn value_error(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub(crate) fn dtype_error(obj: &Bound<'_, PyAny>, what: &str) -> PyErr {
    let desc = match (obj.getattr("dtype"), obj.getattr("ndim")) {
        (Ok(d), Ok(n)) => format!("a {}-D array of dtype {}", n, d),
        _ => format!("an object of type {}", obj.get_type()),
    };
    PyTypeError::new_err(format!(
        "{what} must be a {} NumPy array of dtype uint8, uint16, int16, int32, float32 or float64, got {desc}",
        if what == "stack" { "3-D" } else { "2-D" }
    ))
}

/// View of a 2-D NumPy array (any strides, negative included).
pub(crate) fn view2<'a, T: Pixel + Element>(a: &'a PyReadonlyArray2<'_, T>) -> ImageView<'a, T> {
    let v = a.as_array();
    let s = v.strides();
    // SAFETY: the readonly borrow keeps the array alive and unmodified for 'a, and NumPy's
    // shape and strides describe valid elements.
    unsafe { ImageView::from_raw(v.as_ptr(), v.nrows(), v.ncols(), s[0], s[1]) }
}

/// Runs `$body` with `$a` bound to the 2-D array `$obj` cast to its pixel type (uint8, uint16,
/// int16, int32, float32, float64), or returns a TypeError naming the problem.
macro_rules! with_image {
    ($obj:expr, $what:expr, |$a:ident| $body:expr) => {{
        if let Ok($a) = $obj.cast::<PyArray2<u8>>() {
            $body
        } else if let Ok($a) = $obj.cast::<PyArray2<u16>>() {
            $body
        } else if let Ok($a) = $obj.cast::<PyArray2<i16>>() {
            $body
        } else if let Ok($a) = $obj.cast::<PyArray2<i32>>() {
            $body
        } else if let Ok($a) = $obj.cast::<PyArray2<f32>>() {
            $body
        } else if let Ok($a) = $obj.cast::<PyArray2<f64>>() {
            $body
        } else {
            Err(dtype_error($obj, $what))
        }
    }};
}
pub(crate) use with_image;

/// The gradient stencil named by `name`.
pub(crate) fn stencil_of(name: &str) -> PyResult<Stencil> {
    match name {
        "5-point" => Ok(Stencil::FivePoint),
        "visp-7-tap" => Ok(Stencil::Visp7),
        other => Err(PyValueError::new_err(format!(
            "stencil must be '5-point' or 'visp-7-tap', got {other:?}"
        ))),
    }
}

/// A sensor's per-pixel perturbations as Python hands them over: (gain, offset, rectangles
/// [(r0, r1, c0, c1, value)], quantize (to_codes, codes, from_codes) or None).
pub(crate) type OpsTuple = (
    f64,
    f64,
    Vec<(usize, usize, usize, usize, f64)>,
    Option<(f64, f64, f64)>,
);

pub(crate) fn pixel_ops(ops: Option<OpsTuple>) -> Option<crate::pixel_ops::PixelOps> {
    ops.map(|(gain, offset, rects, quantize)| crate::pixel_ops::PixelOps {
        gain,
        offset,
        rects: rects
            .into_iter()
            .map(|(r0, r1, c0, c1, value)| crate::pixel_ops::Rect { r0, r1, c0, c1, value })
            .collect(),
        quantize: quantize.map(|(to_codes, codes, from_codes)| crate::pixel_ops::Quantize {
            to_codes,
            codes,
            from_codes,
        }),
    })
}

/// What a fused pass takes from Python: the homography g (3x3), the render options at the
/// camera's `size` (width, height), the per-pixel ops.
fn fused_inputs(
    g: PyReadonlyArray2<'_, f64>,
    (width, height): (usize, usize),
    antialias: bool,
    bias: f64,
    ops: Option<OpsTuple>,
) -> PyResult<(
    [f64; 9],
    crate::render::RenderOptions,
    Option<crate::pixel_ops::PixelOps>,
)> {
    let gv = g.as_array();
    if gv.dim() != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "g must be 3x3, got shape {:?}",
            gv.dim()
        )));
    }
    let opt = crate::render::RenderOptions { width, height, antialias, bias };
    Ok((crate::python_render::homography(gv), opt, pixel_ops(ops)))
}

#[pyclass(name = "MomentKernel", module = "photomoments._core", frozen)]
pub(crate) struct PyMomentKernel {
    pub(crate) engine: Arc<MomentEngine>,
}

impl PyMomentKernel {
    fn one<'py, T: Pixel + Element>(
        &self,
        py: Python<'py>,
        a: &Bound<'py, PyArray2<T>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ro = a.try_readonly()?;
        let view = view2(&ro);
        let engine = &*self.engine;
        let m = py.detach(|| engine.moments(view)).map_err(value_error)?;
        let n = engine.order() + 1;
        Ok(Array2::from_shape_vec((n, n), m).expect("n*n moments").into_pyarray(py))
    }

    fn batch<'py, T: Pixel + Element>(
        &self,
        py: Python<'py>,
        a: &Bound<'py, PyArray3<T>>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let ro: PyReadonlyArray3<'_, T> = a.try_readonly()?;
        let v = ro.as_array();
        let (count, h, w) = v.dim();
        let s = v.strides().to_vec();
        let base = v.as_ptr();
        let views: Vec<ImageView<'_, T>> = (0..count)
            .map(|i| {
                // SAFETY: image i of a valid 3-D array, kept alive by `ro`.
                unsafe { ImageView::from_raw(base.offset(i as isize * s[0]), h, w, s[1], s[2]) }
            })
            .collect();
        let engine = &*self.engine;
        let ms = py.detach(|| engine.moments_batch(&views)).map_err(value_error)?;
        let n = engine.order() + 1;
        let flat: Vec<f64> = ms.into_iter().flatten().collect();
        Ok(Array3::from_shape_vec((count, n, n), flat)
            .expect("count*n*n moments")
            .into_pyarray(py))
    }
}

#[pymethods]
impl PyMomentKernel {
    #[new]
    #[pyo3(signature = (width, height, px, py, u0, v0, order, weight=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: usize,
        height: usize,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        order: usize,
        weight: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let weight = match weight {
            None => None,
            Some(w) => {
                let v = w.as_array();
                if v.dim() != (height, width) {
                    return Err(PyValueError::new_err(format!(
                        "weight map has shape {:?}, the camera is {}x{} (height x width)",
                        v.dim(),
                        height,
                        width
                    )));
                }
                Some(v.iter().copied().collect())
            }
        };
        let engine = MomentEngine::new(geom, order, weight).map_err(value_error)?;
        Ok(PyMomentKernel { engine: Arc::new(engine) })
    }

    /// Moments of one 2-D image: float64 array (order+1, order+1).
    fn moments<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_image!(image, "image", |a| self.one(py, a))
    }

    /// Moments of an (N, H, W) stack on all cores: float64 array (N, order+1, order+1).
    fn moments_batch<'py>(&self, py: Python<'py>, stack: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        if let Ok(a) = stack.cast::<PyArray3<u8>>() {
            return self.batch(py, a);
        }
        if let Ok(a) = stack.cast::<PyArray3<u16>>() {
            return self.batch(py, a);
        }
        if let Ok(a) = stack.cast::<PyArray3<i16>>() {
            return self.batch(py, a);
        }
        if let Ok(a) = stack.cast::<PyArray3<i32>>() {
            return self.batch(py, a);
        }
        if let Ok(a) = stack.cast::<PyArray3<f32>>() {
            return self.batch(py, a);
        }
        if let Ok(a) = stack.cast::<PyArray3<f64>>() {
            return self.batch(py, a);
        }
        Err(dtype_error(stack, "stack"))
    }

    /// The moments of the image `_core.render_plane(texture, g, width, height, antialias,
    /// bias)` renders at this kernel's camera size, the same bits, without the image (rendered
    /// and measured two rows at a time where the AVX-512 pass applies). One thread.
    /// `ops`: a sensor's per-pixel perturbations on each rendered row (rust/pixel_ops.rs).
    #[pyo3(signature = (texture, g, antialias=true, bias=0.0, ops=None))]
    fn plane_moments<'py>(
        &self,
        py: Python<'py>,
        texture: &crate::python_render::PyMipTexture,
        g: PyReadonlyArray2<'py, f64>,
        antialias: bool,
        bias: f64,
        ops: Option<OpsTuple>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let engine = &*self.engine;
        let size = (engine.geometry().width, engine.geometry().height);
        let (g, opt, ops) = fused_inputs(g, size, antialias, bias, ops)?;
        let tex = texture.inner.clone();
        let m = py
            .detach(|| crate::render::plane_moments(&tex, &g, &opt, engine, ops.as_ref()))
            .map_err(value_error)?;
        let n = engine.order() + 1;
        Ok(Array2::from_shape_vec((n, n), m).expect("n*n moments").into_pyarray(py))
    }

    /// `(plane_moments(...), squares.moments of the image's square)`, the same bits as the two
    /// passes over the image: the lighting-invariant moments' two sets. One thread.
    #[pyo3(signature = (squares, texture, g, antialias=true, bias=0.0, ops=None))]
    #[allow(clippy::too_many_arguments)] // mirrors plane_moments, with the squares' kernel
    #[allow(clippy::type_complexity)]
    fn plane_moments_and_squares<'py>(
        &self,
        py: Python<'py>,
        squares: &PyMomentKernel,
        texture: &crate::python_render::PyMipTexture,
        g: PyReadonlyArray2<'py, f64>,
        antialias: bool,
        bias: f64,
        ops: Option<OpsTuple>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let (engine, sq) = (&*self.engine, &*squares.engine);
        let size = (engine.geometry().width, engine.geometry().height);
        let (g, opt, ops) = fused_inputs(g, size, antialias, bias, ops)?;
        let tex = texture.inner.clone();
        let (m, n) = py
            .detach(|| crate::render::plane_moments_and_squares(&tex, &g, &opt, engine, sq, ops.as_ref()))
            .map_err(value_error)?;
        let (a, b) = (engine.order() + 1, sq.order() + 1);
        Ok((
            Array2::from_shape_vec((a, a), m).expect("a*a moments").into_pyarray(py),
            Array2::from_shape_vec((b, b), n).expect("b*b moments").into_pyarray(py),
        ))
    }

    /// `(plane_moments(...), luminance.plane_project(...))` of one render, the same bits as the
    /// two calls: the hybrid law's luminance phase. One thread.
    #[pyo3(signature = (luminance, texture, g, antialias=true, bias=0.0, ops=None))]
    #[allow(clippy::too_many_arguments)] // mirrors plane_moments, with the luminance feature
    #[allow(clippy::type_complexity)]
    fn plane_moments_and_luminance<'py>(
        &self,
        py: Python<'py>,
        luminance: &PyLuminance,
        texture: &crate::python_render::PyMipTexture,
        g: PyReadonlyArray2<'py, f64>,
        antialias: bool,
        bias: f64,
        ops: Option<OpsTuple>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, f64)> {
        let engine = &*self.engine;
        let size = (engine.geometry().width, engine.geometry().height);
        let (g, opt, ops) = fused_inputs(g, size, antialias, bias, ops)?;
        let tex = texture.inner.clone();
        let lum = &luminance.inner;
        let (m, (gl, ssd)) = py
            .detach(|| crate::render::plane_moments_and_luminance(&tex, &g, &opt, engine, lum, ops.as_ref()))
            .map_err(value_error)?;
        let a = engine.order() + 1;
        Ok((
            Array2::from_shape_vec((a, a), m).expect("a*a moments").into_pyarray(py),
            gl.to_vec().into_pyarray(py),
            ssd,
        ))
    }

    /// Whether images go through the AVX-512 pass folded in both axes (and `plane_moments`
    /// renders two rows at a time): AVX-512, a weight the same at (±x, ±y) about a principal
    /// point on the half-pixel grid, order <= 10.
    #[getter]
    fn fast_path(&self) -> bool {
        self.engine.fast_path()
    }

    #[getter]
    fn width(&self) -> usize {
        self.engine.geometry().width
    }

    #[getter]
    fn height(&self) -> usize {
        self.engine.geometry().height
    }

    #[getter]
    fn order(&self) -> usize {
        self.engine.order()
    }
}

/// The pure-luminance feature of a desired image: L_I and H at the desired image.
#[pyclass(name = "Luminance", module = "photomoments._core", frozen)]
pub(crate) struct PyLuminance {
    pub(crate) inner: Luminance,
}

fn luminance_new<T: Pixel + Element>(
    geom: Geometry,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
    border: usize,
    stencil: Stencil,
) -> PyResult<Luminance> {
    let ro = a.try_readonly()?;
    Luminance::new(geom, view2(&ro), plane, border, stencil).map_err(value_error)
}

type RobustOut = ([f64; 36], [f64; 6], f64, f64, f64);

fn luminance_robust<T: Pixel + Element>(
    py: Python<'_>,
    lum: &Luminance,
    a: &Bound<'_, PyArray2<T>>,
    est: MEstimator,
    min_scale: f64,
) -> PyResult<RobustOut> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    let r = py.detach(|| lum.robust(view, est, min_scale)).map_err(value_error)?;
    Ok((r.h, r.g, r.wssd, r.scale, r.kept))
}

fn luminance_project<T: Pixel + Element>(
    py: Python<'_>,
    lum: &Luminance,
    a: &Bound<'_, PyArray2<T>>,
) -> PyResult<([f64; 6], f64)> {
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    py.detach(|| lum.project(view)).map_err(value_error)
}

#[pymethods]
impl PyLuminance {
    #[new]
    #[pyo3(signature = (width, height, px, py, u0, v0, desired, plane, border, stencil = "5-point"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        width: usize,
        height: usize,
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        desired: &Bound<'_, PyAny>,
        plane: (f64, f64, f64),
        border: usize,
        stencil: &str,
    ) -> PyResult<Self> {
        let geom = Geometry { width, height, px, py, u0, v0 };
        let plane = [plane.0, plane.1, plane.2];
        let stencil = stencil_of(stencil)?;
        let inner = with_image!(desired, "desired image", |a| luminance_new(
            geom, a, plane, border, stencil
        ))?;
        Ok(PyLuminance { inner })
    }

    /// (L_Iᵀ (I - I*) as (6,), Σ (I - I*)²) for the current image; releases the GIL.
    fn project<'py>(&self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let (g, ssd) = with_image!(image, "image", |a| luminance_project(py, &self.inner, a))?;
        Ok((g.to_vec().into_pyarray(py), ssd))
    }

    /// `project(render_plane(texture, g, width, height, antialias, bias))`, the same bits,
    /// without the image (each interior row rendered and summed in turn); one thread,
    /// releases the GIL.
    #[pyo3(signature = (texture, g, antialias=true, bias=0.0, ops=None))]
    fn plane_project<'py>(
        &self,
        py: Python<'py>,
        texture: &crate::python_render::PyMipTexture,
        g: PyReadonlyArray2<'py, f64>,
        antialias: bool,
        bias: f64,
        ops: Option<OpsTuple>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let lum = &self.inner;
        let (g, opt, ops) = fused_inputs(g, (lum.geom.width, lum.geom.height), antialias, bias, ops)?;
        let tex = texture.inner.clone();
        let (gv, ssd) = py
            .detach(|| crate::render::plane_luminance(&tex, &g, &opt, lum, ops.as_ref()))
            .map_err(value_error)?;
        Ok((gv.to_vec().into_pyarray(py), ssd))
    }

    /// The robust normal equations for `image` (e = I - I*, rust/robust.rs): (H_w (6, 6),
    /// g_w (6,), Σ w e², the scale σ, Σ w / N); `estimator` "tukey" or "huber"; releases the GIL.
    #[pyo3(signature = (image, estimator, min_scale = 0.0))]
    #[allow(clippy::type_complexity)]
    fn robust<'py>(
        &self,
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        estimator: &str,
        min_scale: f64,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, f64, f64, f64)> {
        let est = match estimator {
            "tukey" => MEstimator::Tukey,
            "huber" => MEstimator::Huber,
            other => {
                return Err(PyValueError::new_err(format!(
                    "estimator must be tukey or huber, got {other:?}"
                )))
            }
        };
        let (h, g, wssd, scale, kept) =
            with_image!(image, "image", |a| luminance_robust(py, &self.inner, a, est, min_scale))?;
        let h = Array2::from_shape_vec((6, 6), h.to_vec())
            .expect("36 entries")
            .into_pyarray(py);
        Ok((h, g.to_vec().into_pyarray(py), wssd, scale, kept))
    }

    /// H = L_Iᵀ L_I at the desired image, (6, 6).
    fn hessian<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_vec((6, 6), self.inner.hessian().to_vec())
            .expect("36 entries")
            .into_pyarray(py)
    }

    /// L_I at the desired image, (N, 6).
    fn interaction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let out = rows_array(py, self.inner.len());
        // SAFETY: the array was made here and no other reference to it exists yet.
        let dst = unsafe { out.as_slice_mut() }.expect("a new array is contiguous");
        self.inner.for_each_block(H_BLOCK, |k, rows| {
            dst[6 * k..6 * (k + rows.len())].copy_from_slice(rows.as_flattened())
        });
        out
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

/// A new (n, 6) float64 array, to be filled (every entry is written before it is returned).
fn rows_array(py: Python<'_>, n: usize) -> Bound<'_, PyArray2<f64>> {
    // SAFETY: float64 has no invalid bit patterns; the callers write every entry.
    unsafe { PyArray2::<f64>::new(py, [n, 6], false) }
}

fn luminance_interaction_of<T: Pixel + Element>(
    py: Python<'_>,
    geom: Geometry,
    a: &Bound<'_, PyArray2<T>>,
    plane: [f64; 3],
    border: usize,
    stencil: Stencil,
) -> PyResult<Py<PyArray2<f64>>> {
    let n = luminance_matrix::interaction_len(&geom, border, stencil).map_err(value_error)? / 6;
    let ro = a.try_readonly()?;
    let view = view2(&ro);
    let out = rows_array(py, n);
    {
        // SAFETY: the array was made here and no other reference to it exists yet.
        let dst = unsafe { out.as_slice_mut() }.expect("a new array is contiguous");
        py.detach(|| luminance_matrix::interaction_of_image(&geom, view, plane, border, stencil, dst))
            .map_err(value_error)?;
    }
    Ok(out.unbind())
}

/// L_I (eq. 11) of `image`, (N, 6), without the feature (no H): `Luminance(...).interaction()`
/// of that image, the same bits; rows on the core's pool, the GIL released.
#[pyfunction]
#[pyo3(signature = (width, height, px, py, u0, v0, image, plane, border, stencil = "5-point"))]
#[allow(clippy::too_many_arguments)]
fn luminance_interaction<'py>(
    pyo: Python<'py>,
    width: usize,
    height: usize,
    px: f64,
    py: f64,
    u0: f64,
    v0: f64,
    image: &Bound<'py, PyAny>,
    plane: (f64, f64, f64),
    border: usize,
    stencil: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let geom = Geometry { width, height, px, py, u0, v0 };
    let stencil = stencil_of(stencil)?;
    let plane = [plane.0, plane.1, plane.2];
    let out = with_image!(image, "image", |a| luminance_interaction_of(
        pyo, geom, a, plane, border, stencil
    ))?;
    Ok(out.into_bound(pyo))
}

/// `-gain · L⁻¹ e` for a square L, or None (singular, condition >= max_condition, not finite).
#[pyfunction]
fn solve_square<'py>(
    py: Python<'py>,
    l: PyReadonlyArray2<'py, f64>,
    e: PyReadonlyArray1<'py, f64>,
    gain: f64,
    max_condition: f64,
) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
    if !gain.is_finite() {
        return Err(PyValueError::new_err(format!("gain must be finite, got {gain}")));
    }
    if max_condition.is_nan() || max_condition <= 0.0 {
        return Err(PyValueError::new_err(format!(
            "max_condition must be > 0 (inf: no bound), got {max_condition}"
        )));
    }
    let (lv, ev) = (l.as_array(), e.as_array());
    let (r, c) = lv.dim();
    if r != c || ev.len() != r {
        return Err(PyValueError::new_err(format!(
            "L must be square and e as long: got L {r}x{c}, e {}",
            ev.len()
        )));
    }
    let flat: Vec<f64> = lv.iter().copied().collect();
    let e: Vec<f64> = ev.iter().copied().collect();
    Ok(crate::solve::solve_square(&flat, r, &e, gain, max_condition).map(|v| v.into_pyarray(py)))
}

/// Interaction matrix (n, 6) of every moment with p + q <= order.
#[pyfunction]
#[pyo3(name = "interaction_matrix")]
fn py_interaction_matrix<'py>(
    py: Python<'py>,
    m: PyReadonlyArray2<'py, f64>,
    order: usize,
    plane: (f64, f64, f64),
    terms: Vec<(usize, usize, f64)>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = m.as_array();
    let (r, c) = v.dim();
    if r != c {
        return Err(PyValueError::new_err(format!(
            "moments must be a square (k+1, k+1) array, got shape ({r}, {c})"
        )));
    }
    let flat: Vec<f64> = v.iter().copied().collect();
    let terms: Vec<GradientTerm> = terms.into_iter().map(|(i, j, c)| GradientTerm { i, j, c }).collect();
    let rows =
        interaction::interaction_matrix(&flat, r, order, [plane.0, plane.1, plane.2], &terms).map_err(value_error)?;
    let n = rows.len();
    Ok(Array2::from_shape_vec((n, 6), rows.into_iter().flatten().collect())
        .expect("n*6 entries")
        .into_pyarray(py))
}

/// `(s, ds_dm)`, the return value of `features`: arrays (k,) and (k, 10).
type FeaturesOut<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// Features of eq. (44) (six_dof) or eq. (33) and their Jacobian with respect to the moments
/// m_pq, p + q <= 3: (s (k,), ds_dm (k, 10)). `full_turn`: α over (-π, π]; `shift`: the 6-dof
/// shift length d (shift points d sqrt(m00 / m00*) from the centroid, or d with
/// `shift_fixed`), None for sqrt(m00). `discrete`: moments of a point set, whose area is
/// μ20 + μ02 in place of m00 (and `m00_star` the desired one).
#[pyfunction]
#[pyo3(name = "features", signature = (m, six_dof, m00_star, z_star, full_turn=false, shift=None, shift_fixed=false, discrete=false))]
#[allow(clippy::too_many_arguments)] // mirrors the Python signature
fn py_features<'py>(
    py: Python<'py>,
    m: PyReadonlyArray2<'py, f64>,
    six_dof: bool,
    m00_star: f64,
    z_star: f64,
    full_turn: bool,
    shift: Option<f64>,
    shift_fixed: bool,
    discrete: bool,
) -> PyResult<FeaturesOut<'py>> {
    let v = m.as_array();
    let (r, c) = v.dim();
    if r != c {
        return Err(PyValueError::new_err(format!(
            "moments must be a square (k+1, k+1) array, got shape ({r}, {c})"
        )));
    }
    let flat: Vec<f64> = v.iter().copied().collect();
    let set = if six_dof { FeatureSet::SixDof } else { FeatureSet::Scara };
    let opt = crate::features::FeatureOptions { set, full_turn, shift, shift_fixed, discrete };
    let f = crate::features::features_with(&flat, r, opt, m00_star, z_star).map_err(value_error)?;
    let k = f.s.len();
    let jac = Array2::from_shape_vec((k, NM), f.ds_dm.into_iter().flatten().collect()).expect("k*10 entries");
    Ok((f.s.into_pyarray(py), jac.into_pyarray(py)))
}

/// (p, q) of the rows of interaction_matrix(order): by total order, then p descending.
#[pyfunction]
fn moment_indices(order: usize) -> Vec<(usize, usize)> {
    interaction::moment_indices(order)
}

/// Highest moment order the interaction matrices up to `order` read for these weight terms.
#[pyfunction]
fn required_order(order: usize, terms: Vec<(usize, usize, f64)>) -> usize {
    let terms: Vec<GradientTerm> = terms.into_iter().map(|(i, j, c)| GradientTerm { i, j, c }).collect();
    interaction::required_order(order, &terms)
}

/// SIMD level the kernels run at: the CPU's best, or the cap PHOTOMOMENTS_SIMD sets.
#[pyfunction]
fn simd_level() -> &'static str {
    crate::kernel::simd_level()
}

#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // A wrong PHOTOMOMENTS_SIMD (unknown, or above this CPU) fails the import, here, so that
    // no dispatch point meets it later (they would panic).
    crate::simd::configured().map_err(PyValueError::new_err)?;
    m.add_class::<PyMomentKernel>()?;
    m.add_class::<PyLuminance>()?;
    m.add_function(wrap_pyfunction!(py_interaction_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(luminance_interaction, m)?)?;
    m.add_function(wrap_pyfunction!(moment_indices, m)?)?;
    m.add_function(wrap_pyfunction!(py_features, m)?)?;
    m.add_function(wrap_pyfunction!(required_order, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(solve_square, m)?)?;
    m.add("MAX_ORDER", crate::moments::MAX_ORDER)?;
    crate::python_render::register(m)?;
    crate::python_mapping::register(m)?;
    crate::python_cost::register(m)?;
    crate::python_batch::register(m)?;
    Ok(())
}
