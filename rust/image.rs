//! A borrowed, possibly strided 2-D image of any supported pixel type.

use std::marker::PhantomData;

/// A pixel type the kernel reads: converted to f64 as it is loaded.
pub trait Pixel: Copy + Send + Sync + 'static {
    /// Which type this is, for the SIMD loads of the fast path.
    const KIND: PixelKind;
    const ZERO: Self;
    fn to_f64(self) -> f64;
}

/// The pixel types the kernel reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PixelKind {
    U8,
    U16,
    I16,
    I32,
    F32,
    F64,
}

impl Pixel for u8 {
    const KIND: PixelKind = PixelKind::U8;
    const ZERO: Self = 0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
impl Pixel for u16 {
    const KIND: PixelKind = PixelKind::U16;
    const ZERO: Self = 0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
// Signed pixels (OpenCV's CV_16S, CV_32S): exact in f64; a signed image can have m00 <= 0
// (the moment features then report the target lost, docs/features.md).
impl Pixel for i16 {
    const KIND: PixelKind = PixelKind::I16;
    const ZERO: Self = 0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
impl Pixel for i32 {
    const KIND: PixelKind = PixelKind::I32;
    const ZERO: Self = 0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
impl Pixel for f32 {
    const KIND: PixelKind = PixelKind::F32;
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
impl Pixel for f64 {
    const KIND: PixelKind = PixelKind::F64;
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// A read-only view of `rows x cols` pixels with strides in elements (NumPy's layout,
/// negative strides included).
#[derive(Clone, Copy)]
pub struct ImageView<'a, T> {
    ptr: *const T,
    rows: usize,
    cols: usize,
    row_stride: isize,
    col_stride: isize,
    _borrow: PhantomData<&'a T>,
}

// SAFETY: the view only reads through `ptr`, and `T: Sync`.
unsafe impl<T: Sync> Send for ImageView<'_, T> {}
unsafe impl<T: Sync> Sync for ImageView<'_, T> {}

impl<'a, T: Pixel> ImageView<'a, T> {
    /// A C-contiguous image stored row by row in `data`.
    pub fn from_slice(data: &'a [T], rows: usize, cols: usize) -> Option<Self> {
        if rows.checked_mul(cols)? != data.len() {
            return None;
        }
        Some(ImageView {
            ptr: data.as_ptr(),
            rows,
            cols,
            row_stride: cols as isize,
            col_stride: 1,
            _borrow: PhantomData,
        })
    }

    /// A strided view.
    ///
    /// # Safety
    /// For every `r < rows`, `c < cols`, `ptr.offset(r * row_stride + c * col_stride)` must
    /// point to a valid `T` that stays alive and unmodified for `'a`.
    pub unsafe fn from_raw(ptr: *const T, rows: usize, cols: usize, row_stride: isize, col_stride: isize) -> Self {
        ImageView {
            ptr,
            rows,
            cols,
            row_stride,
            col_stride,
            _borrow: PhantomData,
        }
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `r` as a slice when its pixels are contiguous.
    #[inline(always)]
    pub fn row_slice(&self, r: usize) -> Option<&'a [T]> {
        if self.col_stride == 1 || self.cols <= 1 {
            assert!(r < self.rows);
            // SAFETY: guaranteed by the constructor's contract.
            Some(unsafe { std::slice::from_raw_parts(self.ptr.offset(r as isize * self.row_stride), self.cols) })
        } else {
            None
        }
    }

    /// Row r as float64 into `out` (the image's width), a slice at a time when contiguous
    /// (inlined, so that the conversion vectorises at the caller's SIMD level).
    #[inline(always)]
    pub fn row_to_f64(&self, r: usize, out: &mut [f64]) {
        match self.row_slice(r) {
            Some(src) => out.iter_mut().zip(src).for_each(|(v, p)| *v = p.to_f64()),
            None => out
                .iter_mut()
                .enumerate()
                .for_each(|(c, v)| *v = self.get(r, c).to_f64()),
        }
    }

    /// Pixel (r, c); bounds are the caller's (checked in debug builds).
    #[inline(always)]
    pub fn get(&self, r: usize, c: usize) -> T {
        debug_assert!(r < self.rows && c < self.cols);
        // SAFETY: guaranteed by the constructor's contract for in-bounds (r, c).
        unsafe {
            *self
                .ptr
                .offset(r as isize * self.row_stride + c as isize * self.col_stride)
        }
    }
}
