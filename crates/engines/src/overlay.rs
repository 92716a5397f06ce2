//! The overlay picture of `slamhdl fast --overlay`: the image in grey, the
//! tile grid, every corner as a small dot and each tile's best corner as a
//! cross coloured from red (weak) to blue (strong), as in Fig. 13 of Piat et
//! al.

use slamhdl_golden::fast::Corner;
use slamhdl_golden::pgm::GrayImage;
use slamhdl_golden::tessellation::TileResult;

/// An RGB picture, row-major.
pub struct Rgb {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// 3 bytes per pixel.
    pub data: Vec<u8>,
}

impl Rgb {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        let mut out = vec![];
        {
            let mut enc = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(|e| e.to_string())?;
            w.write_image_data(&self.data).map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}

/// Draw the overlay.
pub fn draw(img: &GrayImage, corners: &[Corner], tiles: Option<&[TileResult]>, tile_w: u32, tile_h: u32) -> Rgb {
    let mut p = Rgb { width: img.width, height: img.height, data: Vec::with_capacity(img.pixels.len() * 3) };
    for &v in &img.pixels {
        // darken a little so the marks stand out
        let g = (v as u16 * 3 / 4) as u8;
        p.data.extend_from_slice(&[g, g, g]);
    }
    if tiles.is_some() {
        let grid = [40u8, 200, 255];
        for x in (0..img.width).step_by(tile_w.max(1) as usize).skip(1) {
            for y in 0..img.height {
                p.put(x as i64, y as i64, grid);
            }
        }
        for y in (0..img.height).step_by(tile_h.max(1) as usize).skip(1) {
            for x in 0..img.width {
                p.put(x as i64, y as i64, grid);
            }
        }
    }
    for c in corners {
        p.put(c.x as i64, c.y as i64, [0, 255, 0]);
    }
    if let Some(ts) = tiles {
        let max = ts.iter().filter(|t| t.found).map(|t| t.score).max().unwrap_or(1).max(1) as f64;
        for t in ts.iter().filter(|t| t.found) {
            let a = t.score as f64 / max;
            let col = [(255.0 * (1.0 - a)) as u8, 0, (255.0 * a) as u8];
            for d in -3i64..=3 {
                for w in 0..2 {
                    p.put(t.x as i64 + d, t.y as i64 + w, col);
                    p.put(t.x as i64 + w, t.y as i64 + d, col);
                }
            }
        }
    }
    p
}
