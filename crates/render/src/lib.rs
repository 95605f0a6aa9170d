//! MiniGrid-style pictures of DoorKey and OfficeWorld states ([`scene`]), drawn into an RGB
//! [`Image`] by our own code with a bitmap font of our own ([`font`]), and animated GIFs of
//! them ([`GifFile`], encoded by the `gif` crate).
//!
//! It reads environments through their public accessors only (grid cells, agent pose, what is
//! carried; OfficeWorld's map, position and flags) and knows nothing of learning or rules:
//! captions (the step, the action, the advice) are text its caller writes.

#![forbid(unsafe_code)]

pub mod font;
mod gif_file;
mod image;
pub mod scene;

use std::path::PathBuf;

pub use gif_file::GifFile;
pub use image::{CAPTION_BG, CAPTION_FG, Image, Rgb};

/// What can go wrong writing a picture.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A file could not be written (the cause is `source()`, printed once by the caller's
    /// error chain).
    #[error("cannot write {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The GIF encoder refused.
    #[error("{path}: GIF encoding: {source}")]
    Gif {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: gif::EncodingError,
    },
    /// A frame size a GIF cannot hold (1 to 65535 pixels each way).
    #[error("{path}: a GIF frame of {width}×{height} pixels is not possible (1 to 65535 each way)")]
    Size {
        /// The file.
        path: PathBuf,
        /// Width asked for.
        width: usize,
        /// Height asked for.
        height: usize,
    },
    /// A frame of another size than the first.
    #[error("{path}: frame {frame} is {}×{} pixels, the GIF's frames are {}×{}", got.0, got.1, expected.0, expected.1)]
    FrameSize {
        /// The file.
        path: PathBuf,
        /// The frame's index.
        frame: usize,
        /// The GIF's size.
        expected: (usize, usize),
        /// The frame's size.
        got: (usize, usize),
    },
    /// A frame after the end.
    #[error("{path}: the GIF is finished")]
    Finished {
        /// The file.
        path: PathBuf,
    },
}
