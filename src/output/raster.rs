//! Drawing primitives shared by the renderer and the plots: colours, rectangles, lines and an
//! 8×8 bitmap font (no font files, no text shaping).

use font8x8::{BASIC_FONTS, UnicodeFonts};
use image::{Rgb, RgbImage};

/// The colour of text and axes.
pub const INK: Rgb<u8> = Rgb([30, 30, 30]);

/// A colour with components in 0–1 as RGB bytes.
pub fn to_rgb(c: [f64; 3]) -> Rgb<u8> {
    Rgb(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
}

pub fn fill_rect(img: &mut RgbImage, x: u32, y: u32, w: u32, h: u32, c: Rgb<u8>) {
    let (iw, ih) = img.dimensions();
    for py in y..(y + h).min(ih) {
        for px in x..(x + w).min(iw) {
            img.put_pixel(px, py, c);
        }
    }
}

/// 8×8 bitmap text; `scale` 1 draws 8-pixel glyphs, 2 draws them 12 pixels high (1.5×).
pub fn draw_text(img: &mut RgbImage, x: u32, y: u32, text: &str, c: Rgb<u8>, scale: u32) {
    let (iw, ih) = img.dimensions();
    let size = if scale >= 2 { 12 } else { 8 };
    let mut cx = x;
    for ch in text.chars() {
        let glyph = BASIC_FONTS.get(ch).or_else(|| BASIC_FONTS.get('?'));
        if let Some(g) = glyph {
            for py in 0..size {
                for px in 0..size {
                    let (gx, gy) = (px * 8 / size, py * 8 / size);
                    if g[gy as usize] >> gx & 1 == 1 {
                        let (tx, ty) = (cx + px, y + py);
                        if tx < iw && ty < ih {
                            img.put_pixel(tx, ty, c);
                        }
                    }
                }
            }
        }
        cx += size;
    }
}

/// A line from (x0, y0) to (x1, y1), one pixel wide, clipped to the image.
pub fn line(img: &mut RgbImage, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb<u8>) {
    let (w, h) = img.dimensions();
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        if x >= 0.0 && y >= 0.0 && (x as u32) < w && (y as u32) < h {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}
