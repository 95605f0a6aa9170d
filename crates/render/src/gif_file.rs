//! Animated GIFs of frames, encoded by the `gif` crate and written atomically.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::{Image, RenderError};

/// An animated GIF being written: frames go to `FILE.tmp` as they come, and
/// [`GifFile::finish`] renames it to `FILE`, so a half-written file never has the final name.
pub struct GifFile {
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    path: PathBuf,
    tmp: PathBuf,
    size: (u16, u16),
    delay: u16,
    frames: usize,
}

impl GifFile {
    /// Starts `path` for frames of `width` × `height` pixels, each shown `delay_cs`
    /// hundredths of a second, looping forever.
    pub fn create(
        path: &Path,
        width: usize,
        height: usize,
        delay_cs: u16,
    ) -> Result<GifFile, RenderError> {
        let size = match (u16::try_from(width), u16::try_from(height)) {
            (Ok(w), Ok(h)) if w > 0 && h > 0 => (w, h),
            _ => {
                return Err(RenderError::Size {
                    path: path.into(),
                    width,
                    height,
                });
            }
        };
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        // Named by the GIF the caller asked for: the `.tmp` beside it is ours.
        let io = |source| RenderError::Io {
            path: path.into(),
            source,
        };
        let file = File::create(&tmp).map_err(io)?;
        let gif = |source| RenderError::Gif {
            path: path.into(),
            source,
        };
        let mut encoder =
            gif::Encoder::new(BufWriter::new(file), size.0, size.1, &[]).map_err(gif)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(gif)?;
        Ok(GifFile {
            encoder: Some(encoder),
            path: path.into(),
            tmp,
            size,
            delay: delay_cs,
            frames: 0,
        })
    }

    /// Appends `image` (of the size given at creation) as the next frame. Its colours are
    /// kept exactly when it has at most 256 (the pictures here have a few dozen); beyond, the
    /// `gif` crate's quantiser picks 256.
    pub fn push(&mut self, image: &Image) -> Result<(), RenderError> {
        if (image.width(), image.height()) != (self.size.0 as usize, self.size.1 as usize) {
            return Err(RenderError::FrameSize {
                path: self.path.clone(),
                frame: self.frames,
                expected: (self.size.0 as usize, self.size.1 as usize),
                got: (image.width(), image.height()),
            });
        }
        let (w, h) = self.size;
        let mut frame = match palette(image.rgb()) {
            Some((indices, colours)) => {
                gif::Frame::from_palette_pixels(w, h, indices, colours, None)
            }
            None => gif::Frame::from_rgb_speed(w, h, image.rgb(), 10),
        };
        frame.delay = self.delay;
        let encoder = self.encoder.as_mut().ok_or_else(|| RenderError::Finished {
            path: self.path.clone(),
        })?;
        encoder
            .write_frame(&frame)
            .map_err(|source| RenderError::Gif {
                path: self.path.clone(),
                source,
            })?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Ends the file (its trailer) and gives it its name; returns the number of frames.
    pub fn finish(mut self) -> Result<usize, RenderError> {
        let Some(encoder) = self.encoder.take() else {
            return Ok(self.frames);
        };
        let writer = encoder.into_inner().map_err(|e| RenderError::Io {
            path: self.path.clone(),
            source: std::io::Error::other(e),
        })?;
        writer
            .into_inner()
            .map_err(|e| RenderError::Io {
                path: self.path.clone(),
                source: e.into_error(),
            })?
            .sync_all()
            .map_err(|source| RenderError::Io {
                path: self.path.clone(),
                source,
            })?;
        std::fs::rename(&self.tmp, &self.path).map_err(|source| RenderError::Io {
            path: self.path.clone(),
            source,
        })?;
        Ok(self.frames)
    }
}

impl Drop for GifFile {
    /// An unfinished file is removed (its temporary name only).
    fn drop(&mut self) {
        if self.encoder.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The pixels as palette indices and the palette (RGB triples), if at most 256 colours.
fn palette(rgb: &[u8]) -> Option<(Vec<u8>, Vec<u8>)> {
    let mut index: HashMap<[u8; 3], u8> = HashMap::new();
    let mut colours = Vec::new();
    let mut pixels = Vec::with_capacity(rgb.len() / 3);
    for p in rgb.chunks_exact(3) {
        let key = [p[0], p[1], p[2]];
        let i = match index.get(&key) {
            Some(&i) => i,
            None => {
                let i = u8::try_from(index.len()).ok()?;
                index.insert(key, i);
                colours.extend_from_slice(&key);
                i
            }
        };
        pixels.push(i);
    }
    Some((pixels, colours))
}
