//! The errors of the core. The Python binding maps every variant to a ValueError or TypeError
//! whose message is the `Display` text below, so each message names the problem.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A parameter (camera, order, weight map, plane) is out of its domain.
    BadParameter(String),
    /// The image does not have the camera's size.
    ShapeMismatch {
        expected: (usize, usize),
        got: (usize, usize),
    },
    /// The image has no pixels.
    Empty,
    /// A moment came out NaN or infinite: a NaN or infinite pixel, or values so large that
    /// the sums overflow.
    NonFinite,
    /// The moment array does not reach the order an interaction matrix needs.
    OrderTooLow { needed: usize, got: usize },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::BadParameter(msg) => write!(f, "{msg}"),
            Error::ShapeMismatch { expected, got } => write!(
                f,
                "image has shape {}x{} (height x width) but the camera is {}x{}",
                got.0, got.1, expected.0, expected.1
            ),
            Error::Empty => write!(f, "image is empty (it has no pixels)"),
            Error::NonFinite => write!(
                f,
                "moments are not finite: the image holds NaN or infinite pixels, or values so \
                 large that the sums overflow"
            ),
            Error::OrderTooLow { needed, got } => write!(
                f,
                "the moments reach order {got}, but this interaction matrix needs moments up to \
                 order {needed}: compute them with MomentEngine(camera, order={needed}, weight)"
            ),
        }
    }
}

impl std::error::Error for Error {}
