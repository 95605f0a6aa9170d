//! An RGB image and the few shapes the pictures are made of (our own drawing code).

use crate::font::{GLYPH_H, GLYPH_W, glyph};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// An RGB image, 3 bytes per pixel, rows top first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Image {
    /// A `width` × `height` image filled with `color`.
    pub fn new(width: usize, height: usize, color: Rgb) -> Image {
        let mut rgb = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            rgb.extend_from_slice(&color);
        }
        Image { width, height, rgb }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixels, RGB, rows top first.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// The colour at `(x, y)`, if inside.
    pub fn pixel(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let i = (y * self.width + x) * 3;
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        })
    }

    /// Sets `(x, y)` to `color`; outside the image, nothing.
    pub fn set(&mut self, x: i64, y: i64, color: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = (y as usize * self.width + x as usize) * 3;
            self.rgb[i..i + 3].copy_from_slice(&color);
        }
    }

    /// Fills the rectangle of corner `(x, y)` and size `w` × `h` (clipped).
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, color: Rgb) {
        for py in y..y + h {
            for px in x..x + w {
                self.set(px, py, color);
            }
        }
    }

    /// Draws the outline of a rectangle, `t` pixels thick, inside its bounds.
    pub fn stroke_rect(&mut self, x: i64, y: i64, w: i64, h: i64, t: i64, color: Rgb) {
        self.fill_rect(x, y, w, t, color);
        self.fill_rect(x, y + h - t, w, t, color);
        self.fill_rect(x, y, t, h, color);
        self.fill_rect(x + w - t, y, t, h, color);
    }

    /// Fills the disc of centre `(cx, cy)` and radius `r` (pixel centres inside it).
    pub fn fill_circle(&mut self, cx: f64, cy: f64, r: f64, color: Rgb) {
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.set(x, y, color);
                }
            }
        }
    }

    /// Fills the triangle `a`, `b`, `c` (pixel centres inside it or on its edges).
    pub fn fill_triangle(&mut self, a: (f64, f64), b: (f64, f64), c: (f64, f64), color: Rgb) {
        let edge = |p: (f64, f64), q: (f64, f64), x: f64, y: f64| {
            (q.0 - p.0) * (y - p.1) - (q.1 - p.1) * (x - p.0)
        };
        let x0 = a.0.min(b.0).min(c.0).floor() as i64;
        let x1 = a.0.max(b.0).max(c.0).ceil() as i64;
        let y0 = a.1.min(b.1).min(c.1).floor() as i64;
        let y1 = a.1.max(b.1).max(c.1).ceil() as i64;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let (e0, e1, e2) = (edge(a, b, px, py), edge(b, c, px, py), edge(c, a, px, py));
                if (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0) || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0) {
                    self.set(x, y, color);
                }
            }
        }
    }

    /// Mixes every pixel of the rectangle with `color` by `share` (0: unchanged, 1: `color`).
    pub fn tint_rect(&mut self, x: i64, y: i64, w: i64, h: i64, color: Rgb, share: f64) {
        for py in y.max(0)..(y + h).min(self.height as i64) {
            for px in x.max(0)..(x + w).min(self.width as i64) {
                let i = (py as usize * self.width + px as usize) * 3;
                for (v, &c) in self.rgb[i..i + 3].iter_mut().zip(&color) {
                    let old = *v as f64;
                    *v = (old + (c as f64 - old) * share).round() as u8;
                }
            }
        }
    }

    /// Writes `text` with the bitmap font, its top-left corner at `(x, y)`, each font pixel
    /// `scale` × `scale` pixels; returns the width drawn.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: i64, color: Rgb) -> i64 {
        let mut at = x;
        for c in text.chars() {
            for (row, bits) in glyph(c).iter().enumerate() {
                for col in 0..GLYPH_W {
                    if bits & (1 << (GLYPH_W - 1 - col)) != 0 {
                        let (px, py) = (at + col as i64 * scale, y + row as i64 * scale);
                        self.fill_rect(px, py, scale, scale, color);
                    }
                }
            }
            at += (GLYPH_W as i64 + 1) * scale;
        }
        at - x
    }

    /// The width of `text` at `scale`.
    pub fn text_width(text: &str, scale: i64) -> i64 {
        text.chars().count() as i64 * (GLYPH_W as i64 + 1) * scale
    }

    /// The height of one line of text at `scale`, with its spacing.
    pub fn line_height(scale: i64) -> i64 {
        (GLYPH_H as i64 + 3) * scale
    }

    /// This image with `lines` of text added below it on a dark band, one line of `scale`
    /// each: the band's height depends on the number of lines alone, so that the frames of
    /// a GIF keep one size whatever their captions say. A line too long for the width at
    /// `scale` is drawn at the largest smaller scale at which it fits, wrapped at spaces into
    /// the rows its place holds (at scale 2, two rows of twice as many characters); a line
    /// that fits at no scale is cut.
    pub fn with_caption(&self, lines: &[String], scale: i64) -> Image {
        let scale = scale.max(1);
        let band = lines.len() as i64 * Image::line_height(scale) + 2 * scale;
        let mut out = Image::new(self.width, self.height + band as usize, CAPTION_BG);
        out.rgb[..self.rgb.len()].copy_from_slice(&self.rgb);
        for (k, line) in lines.iter().enumerate() {
            let top = self.height as i64 + 2 * scale + k as i64 * Image::line_height(scale);
            let (s, rows) = caption_rows(line, self.width as i64, scale);
            for (r, row) in rows.iter().enumerate() {
                out.text(
                    s,
                    top + r as i64 * Image::line_height(s),
                    row,
                    s,
                    CAPTION_FG,
                );
            }
        }
        out
    }
}

/// How the caption line `line` is drawn in a place `width` pixels wide and one line at
/// `scale` high: the scale, and its rows.
fn caption_rows(line: &str, width: i64, scale: i64) -> (i64, Vec<String>) {
    let columns = |s: i64| (width / ((GLYPH_W as i64 + 1) * s)).max(0) as usize;
    for s in (1..=scale).rev() {
        let rows = wrap(line, columns(s));
        if rows.len() as i64 <= Image::line_height(scale) / Image::line_height(s) {
            return (s, rows);
        }
    }
    let mut rows = wrap(line, columns(1));
    rows.truncate((Image::line_height(scale) / Image::line_height(1)) as usize);
    (1, rows)
}

/// `text` in rows of at most `columns` characters, broken at spaces (a word longer than a
/// row is broken where the row ends).
fn wrap(text: &str, columns: usize) -> Vec<String> {
    if columns == 0 {
        return vec![String::new()];
    }
    let mut rows = Vec::new();
    let mut row = String::new();
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let (n, len) = (row.chars().count(), word.chars().count());
        if n > 0 && n + 1 + len <= columns {
            row.push(' ');
            row.push_str(word);
            continue;
        }
        if n > 0 {
            rows.push(std::mem::take(&mut row));
        }
        let chars: Vec<char> = word.chars().collect();
        let mut pieces = chars.chunks(columns).peekable();
        while let Some(piece) = pieces.next() {
            let piece: String = piece.iter().collect();
            if pieces.peek().is_some() {
                rows.push(piece);
            } else {
                row = piece;
            }
        }
    }
    if !row.is_empty() || rows.is_empty() {
        rows.push(row);
    }
    rows
}

/// The caption band's background.
pub const CAPTION_BG: Rgb = [24, 24, 24];
/// The caption's text.
pub const CAPTION_FG: Rgb = [235, 235, 235];

#[cfg(test)]
mod tests {
    use super::{caption_rows, wrap};

    #[test]
    fn captions_wrap_at_spaces_and_shrink_to_fit() {
        assert_eq!(wrap("carrying blue key", 40), ["carrying blue key"]);
        assert_eq!(
            wrap("carrying yellow key (not the door's), door locked", 20),
            ["carrying yellow key", "(not the door's),", "door locked"]
        );
        assert_eq!(wrap("abcdefghij", 4), ["abcd", "efgh", "ij"]);
        assert_eq!(wrap("ab  cd", 2), ["ab", "cd"]);
        assert_eq!(wrap("", 5), [""]);
        // 240 pixels: 20 characters a row at scale 2, 40 at scale 1 (two rows in the place
        // of one at scale 2).
        assert_eq!(
            caption_rows("action: forward", 240, 2),
            (2, vec!["action: forward".into()])
        );
        let (s, rows) = caption_rows("carrying yellow key (not the door's), door locked", 240, 2);
        assert_eq!((s, rows.len()), (1, 2), "{rows:?}");
        // At scale 1 there is nothing smaller: cut to its one row.
        let (s, rows) = caption_rows(&"x".repeat(100), 240, 1);
        assert_eq!((s, rows), (1, vec!["x".repeat(40)]));
    }
}
