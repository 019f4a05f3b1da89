//! A raster drawing backend for the line plots of [`super::plot`]: an RGB buffer that `plotters`
//! draws into (lines, polygons, circles by its own rasterizer, alpha blended), text in the 8 × 8
//! bitmap font of `font8x8` (Basic Latin, Latin-1 and Greek; other characters as a box), and the
//! buffer encoded as a PNG with the `png` crate. No system font is read, so a PNG looks the same
//! on every machine; its text is blocky beside the SVG's, which stays the reference drawing.

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The error of a raster drawing (it has none: drawing outside the image is clipped).
#[derive(Debug)]
pub struct RasterError;

impl std::fmt::Display for RasterError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "raster drawing failed")
    }
}

impl std::error::Error for RasterError {}

/// An RGB image of `width × height` pixels, row by row from the top.
pub struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

/// The drawing backend of an [`Image`].
pub struct Raster<'a> {
    width: u32,
    height: u32,
    rgb: &'a mut [u8],
}

impl Image {
    /// A white image.
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            rgb: vec![255; 3 * width as usize * height as usize],
        }
    }

    /// The backend that draws into the image.
    pub fn backend(&mut self) -> Raster<'_> {
        Raster {
            width: self.width,
            height: self.height,
            rgb: &mut self.rgb,
        }
    }

    /// The colour of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The image as a PNG file (8-bit RGB).
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            // Writing into memory cannot fail for a buffer of the stated size.
            let mut writer = encoder.write_header().expect("a PNG header into memory");
            writer
                .write_image_data(&self.rgb)
                .expect("PNG data of the image's size into memory");
        }
        out
    }
}

/// The 8 × 8 glyph of `c` (bit 0 of each row byte is the leftmost pixel); a hollow box for a
/// character the font does not have.
fn glyph(c: char) -> [u8; 8] {
    use font8x8::legacy::{BASIC_LEGACY, GREEK_LEGACY, LATIN_LEGACY};
    let u = c as usize;
    let g = match u {
        0x20..=0x7f => BASIC_LEGACY[u],
        0xa0..=0xff => LATIN_LEGACY[u - 0xa0],
        0x390..=0x3c9 => GREEK_LEGACY[u - 0x390],
        0x2212 => BASIC_LEGACY['-' as usize],
        0x2013 | 0x2014 => BASIC_LEGACY['-' as usize],
        0x2264 => BASIC_LEGACY['<' as usize],
        0x2265 => BASIC_LEGACY['>' as usize],
        0x221e => [0x00, 0x00, 0x36, 0x49, 0x49, 0x36, 0x00, 0x00],
        0x27e8 => BASIC_LEGACY['<' as usize],
        0x27e9 => BASIC_LEGACY['>' as usize],
        _ => [0x00, 0x7e, 0x42, 0x42, 0x42, 0x42, 0x7e, 0x00],
    };
    if g == [0; 8] && c != ' ' && u != 0xa0 {
        [0x00, 0x7e, 0x42, 0x42, 0x42, 0x42, 0x7e, 0x00]
    } else {
        g
    }
}

/// The cell of one character at font size `size` (pixels): width and height, those of the text
/// layout `plotters` assumes when it places text and sizes the legend (0.455 and 0.806 of the
/// size), so that text fits where it is placed.
fn cell(size: f64) -> (f64, f64) {
    let em = size / 1.24 / 1.24;
    (0.7 * em, 1.24 * em)
}

/// The length of `a..b` inside `c..d`.
fn overlap(a: f64, b: f64, c: f64, d: f64) -> f64 {
    (b.min(d) - a.max(c)).max(0.0)
}
impl DrawingBackend for Raster<'_> {
    type ErrorType = RasterError;

    fn get_size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<RasterError>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<RasterError>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        (x, y): BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<RasterError>> {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return Ok(());
        }
        let a = color.alpha.clamp(0.0, 1.0);
        if a == 0.0 {
            return Ok(());
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        let (r, g, b) = color.rgb;
        for (k, c) in [r, g, b].into_iter().enumerate() {
            let old = self.rgb[i + k] as f64;
            self.rgb[i + k] = (a * c as f64 + (1.0 - a) * old).round() as u8;
        }
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<RasterError>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let (w, h) = cell(style.size());
        let n = text.chars().count() as f64;
        let (width, height) = ((w * n).round() as i32, h.round() as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        // Each glyph's 8 × 8 cells scaled onto its w × h box; a pixel takes the colour with the
        // share of its area that set cells cover (the glyph smoothed to its size).
        let (cw, ch) = (w / 8.0, h / 8.0);
        for (k, c) in text.chars().enumerate() {
            let g = glyph(c);
            let x0 = k as f64 * w;
            for py in 0..h.ceil() as i32 {
                for px in x0.floor() as i32..(x0 + w).ceil() as i32 {
                    let mut cover = 0.0;
                    for (cy, row) in g.iter().enumerate() {
                        let oy = overlap(
                            py as f64,
                            py as f64 + 1.0,
                            cy as f64 * ch,
                            (cy + 1) as f64 * ch,
                        );
                        if oy == 0.0 || *row == 0 {
                            continue;
                        }
                        for cx in 0..8 {
                            if row >> cx & 1 == 1 {
                                let left = x0 + cx as f64 * cw;
                                cover += oy * overlap(px as f64, px as f64 + 1.0, left, left + cw);
                            }
                        }
                    }
                    if cover > 0.0 {
                        let (x, y) = trans.transform(dx + px, dy + py);
                        let shade = BackendColor {
                            alpha: color.alpha * cover.min(1.0),
                            rgb: color.rgb,
                        };
                        self.draw_pixel((pos.0 + x, pos.1 + y), shade)?;
                    }
                }
            }
        }
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<RasterError>> {
        let (w, h) = cell(style.size());
        Ok((
            (w * text.chars().count() as f64).round() as u32,
            h.round() as u32,
        ))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<RasterError>> {
        if fill {
            let (x0, x1) = (
                upper_left.0.min(bottom_right.0),
                upper_left.0.max(bottom_right.0),
            );
            let (y0, y1) = (
                upper_left.1.min(bottom_right.1),
                upper_left.1.max(bottom_right.1),
            );
            for y in y0.max(0)..=y1.min(self.height as i32 - 1) {
                for x in x0.max(0)..=x1.min(self.width as i32 - 1) {
                    self.draw_pixel((x, y), style.color())?;
                }
            }
            Ok(())
        } else {
            plotters_backend::rasterizer::draw_rect(self, upper_left, bottom_right, style, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_has_its_signature_and_size() {
        let png = Image::new(30, 20).to_png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: width and height, big-endian, after the chunk's length and type.
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 30);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 20);
    }

    #[test]
    fn text_is_drawn_where_it_is_anchored() {
        use plotters::prelude::*;
        let mut r = Image::new(200, 60);
        {
            let root = r.backend().into_drawing_area();
            root.draw(&Text::new(
                "μ = 0.06",
                (10, 10),
                ("sans-serif", 20).into_font().color(&BLACK),
            ))
            .unwrap();
        }
        let dark = |x0: u32, x1: u32, y0: u32, y1: u32| {
            (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| r.pixel(x, y)[0] < 128)
                .count()
        };
        // Eight characters of 9.1 × 16.1 pixels (the layout plotters assumes at size 20) from
        // (10, 10); nothing outside them.
        let (w, h) = cell(20.0);
        let (x1, y1) = (10 + (8.0 * w).ceil() as u32, 10 + h.ceil() as u32);
        assert!(dark(10, x1, 10, y1) > 100);
        assert_eq!(dark(0, 10, 0, 60), 0);
        assert_eq!(dark(0, 200, 0, 10), 0);
        assert_eq!(dark(x1, 200, 0, 60), 0);
        assert_eq!(dark(0, 200, y1, 60), 0);
    }
}
