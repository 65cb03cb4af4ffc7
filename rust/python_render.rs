//! pyo3 binding of the renderer (`render.rs`): `_core.MipTexture`, `_core.render_plane`,
//! `_core.render_plane_batch`, `_core.render_quads`. The GIL is released while rendering.

use crate::error::Error;
use crate::render::{self, Edge, MipTexture, Quad, RenderOptions};
use numpy::ndarray::{Array2, Array3, ArrayView2, Axis};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use std::sync::Arc;

fn value_error(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A texture and its mip-map (float32 texels), built once per scene.
#[pyclass(name = "MipTexture", module = "photomoments._core", frozen)]
pub struct PyMipTexture {
    pub(crate) inner: Arc<MipTexture>,
}

#[pymethods]
impl PyMipTexture {
    #[new]
    #[pyo3(signature = (texture, background=0.0, clamp=false))]
    fn new(texture: PyReadonlyArray2<'_, f32>, background: f64, clamp: bool) -> PyResult<Self> {
        let v = texture.as_array();
        let (h, w) = v.dim();
        let data: Vec<f32> = v.iter().copied().collect();
        let edge = if clamp { Edge::Clamp } else { Edge::Background };
        let inner = MipTexture::new(&data, w, h, edge, background).map_err(value_error)?;
        Ok(PyMipTexture { inner: Arc::new(inner) })
    }

    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }

    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }

    /// Number of mip-map levels, level 0 (the texture) included.
    #[getter]
    fn levels(&self) -> usize {
        self.inner.levels()
    }
}

pub(crate) fn homography(a: ArrayView2<'_, f64>) -> [f64; 9] {
    core::array::from_fn(|k| a[(k / 3, k % 3)])
}

/// An image and its depth map.
type ImageAndDepth<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn options(width: usize, height: usize, antialias: bool, bias: f64) -> RenderOptions {
    RenderOptions { width, height, antialias, bias }
}

/// The image (height, width) of an unbounded textured plane through the homography `g`
/// (3x3, image pixels to texel coordinates, scaled so that its third row gives 1/Z).
#[pyfunction]
#[pyo3(signature = (texture, g, width, height, antialias=true, bias=0.0))]
fn render_plane<'py>(
    py: Python<'py>,
    texture: &PyMipTexture,
    g: PyReadonlyArray2<'py, f64>,
    width: usize,
    height: usize,
    antialias: bool,
    bias: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let gv = g.as_array();
    if gv.dim() != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "g must be 3x3, got shape {:?}",
            gv.dim()
        )));
    }
    let g = homography(gv);
    let opt = options(width, height, antialias, bias);
    let tex = texture.inner.clone();
    let mut out = vec![0.0; width.saturating_mul(height)];
    py.detach(|| render::render_plane(&tex, &g, &opt, &mut out))
        .map_err(value_error)?;
    Ok(Array2::from_shape_vec((height, width), out)
        .expect("h*w pixels")
        .into_pyarray(py))
}

/// Images (N, height, width) of the plane for N homographies (N, 3, 3), on all cores.
#[pyfunction]
#[pyo3(signature = (texture, gs, width, height, antialias=true, bias=0.0))]
fn render_plane_batch<'py>(
    py: Python<'py>,
    texture: &PyMipTexture,
    gs: PyReadonlyArray3<'py, f64>,
    width: usize,
    height: usize,
    antialias: bool,
    bias: f64,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let v = gs.as_array();
    let (n, r, c) = v.dim();
    if (r, c) != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "gs must be (N, 3, 3), got shape {:?}",
            v.dim()
        )));
    }
    let hs: Vec<[f64; 9]> = (0..n).map(|i| homography(v.index_axis(Axis(0), i))).collect();
    let opt = options(width, height, antialias, bias);
    let tex = texture.inner.clone();
    let npix = width.saturating_mul(height);
    let mut out = vec![0.0; n.saturating_mul(npix)];
    py.detach(|| {
        crate::pool::install(|| {
            out.par_chunks_mut(npix.max(1))
                .zip(hs.par_iter())
                .try_for_each(|(img, g)| render::render_plane(&tex, g, &opt, img))
        })
    })
    .map_err(value_error)?;
    Ok(Array3::from_shape_vec((n, height, width), out)
        .expect("n*h*w pixels")
        .into_pyarray(py))
}

/// (image, depth), each (height, width), of a scene of bounded quads: `textures[k]` (built
/// with clamp=True) seen through `gs[k]`; depth is inf where no quad is seen; pixels an edge
/// crosses are the mean of edge_samples x edge_samples samples (1: the centre only).
#[pyfunction]
#[pyo3(signature = (textures, gs, width, height, background=0.0, antialias=true, bias=0.0, edge_samples=1))]
#[allow(clippy::too_many_arguments)] // mirrors the Python signature
fn render_quads<'py>(
    py: Python<'py>,
    textures: Vec<Bound<'py, PyMipTexture>>,
    gs: PyReadonlyArray3<'py, f64>,
    width: usize,
    height: usize,
    background: f64,
    antialias: bool,
    bias: f64,
    edge_samples: usize,
) -> PyResult<ImageAndDepth<'py>> {
    let v = gs.as_array();
    let (n, r, c) = v.dim();
    if (r, c) != (3, 3) || n != textures.len() {
        return Err(PyValueError::new_err(format!(
            "gs must be ({}, 3, 3), one homography per texture, got shape {:?}",
            textures.len(),
            v.dim()
        )));
    }
    let texs: Vec<Arc<MipTexture>> = textures.iter().map(|t| t.get().inner.clone()).collect();
    let hs: Vec<[f64; 9]> = (0..n).map(|i| homography(v.index_axis(Axis(0), i))).collect();
    let opt = options(width, height, antialias, bias);
    // One (2, height, width) NumPy array, written in place, returned as its two planes: two
    // separate 2.5 MB buffers are, after each render, trimmed from the heap together (glibc's
    // trim threshold is twice its largest freed chunk) and fault back in, page by page, on the
    // next: a third of the time of a one-quad scene on this VM.
    // SAFETY: float64 has no invalid bit patterns, and render_quads writes every pixel of
    // both planes (or fails, and the array is dropped unread).
    let npix = width.saturating_mul(height);
    let both = unsafe { PyArray3::<f64>::new(py, [2, height, width], false) };
    {
        // SAFETY: the array was made here and nothing else refers to it yet.
        let all = unsafe { both.as_slice_mut() }.expect("a new array is contiguous");
        let (out, depth) = all.split_at_mut(npix);
        py.detach(|| {
            let quads: Vec<Quad<'_>> = texs.iter().zip(&hs).map(|(t, g)| Quad { texture: t, g: *g }).collect();
            render::render_quads(&quads, background, edge_samples, &opt, out, depth)
        })
        .map_err(value_error)?;
    }
    let plane = |k: usize| -> PyResult<Bound<'py, PyArray2<f64>>> { Ok(both.get_item(k)?.cast_into()?) };
    Ok((plane(0)?, plane(1)?))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMipTexture>()?;
    m.add_function(wrap_pyfunction!(render_plane, m)?)?;
    m.add_function(wrap_pyfunction!(render_plane_batch, m)?)?;
    m.add_function(wrap_pyfunction!(render_quads, m)?)?;
    Ok(())
}
