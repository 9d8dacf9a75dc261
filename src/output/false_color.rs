//! False-colour previews (`--preview PATH.png --false-color`,
//! docs/cameras.md): each pixel's value on a linear scale from 0 to the
//! white point, drawn with the viridis colormap (perceptually uniform and
//! readable in grey; plotters' `ViridisRGB`), with a legend beside the
//! image: a colour bar, five labelled values and the camera's unit. Values
//! at and above the top of the scale take its colour. The legend's text is
//! drawn with the public-domain 8 × 8 bitmap font of the `font8x8` crate,
//! so the PNG needs no font on the machine.

use font8x8::legacy::BASIC_LEGACY;
use plotters::style::colors::colormaps::ViridisRGB;

/// An RGB image (3 bytes per pixel, row-major from the top-left).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb {
    /// Width [pixels].
    pub width: u32,
    /// Height [pixels].
    pub height: u32,
    /// The pixels, `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

/// Values labelled on the legend: 0, ¼, ½, ¾ and 1 of the white point.
pub const LEGEND_STEPS: u32 = 4;

/// The viridis colour of `value` on the scale 0 … `white` (clamped; 0 for
/// a white point ≤ 0 or a value that is not positive).
pub fn color(value: f64, white: f64) -> [u8; 3] {
    let x = if white > 0.0 && value > 0.0 {
        (value / white).min(1.0)
    } else {
        0.0
    };
    let c = ViridisRGB::get_color(x);
    [c.0, c.1, c.2]
}

/// A legend label: four significant digits without trailing zeros, in
/// exponent form outside [0.01, 10⁴) (at most 10 characters).
pub fn label(v: f64) -> String {
    let a = v.abs();
    let trim = |s: String| -> String {
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            None if s.contains('.') => s.trim_end_matches('0').trim_end_matches('.').into(),
            _ => s,
        }
    };
    if v == 0.0 {
        "0".into()
    } else if (0.01..10_000.0).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 5) as usize;
        trim(format!("{v:.digits$}"))
    } else {
        trim(format!("{v:.3e}"))
    }
}

/// A canvas with a white background.
struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        if x < self.w && y < self.h {
            let i = 3 * (y as usize * self.w as usize + x as usize);
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    /// `text` at (x, y) (its top-left), glyphs of 8·s pixels.
    fn text(&mut self, x: u32, y: u32, s: u32, text: &str) {
        for (k, ch) in text.chars().enumerate() {
            let glyph = BASIC_LEGACY[(ch as usize).min(127)];
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    // Bit 0 is the leftmost pixel of the row.
                    if bits & (1 << col) != 0 {
                        for dy in 0..s {
                            for dx in 0..s {
                                let gx = x + (k as u32 * 8 + col) * s + dx;
                                self.set(gx, y + row as u32 * s + dy, [0, 0, 0]);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The false-colour picture of a `width` × `height` camera image with
/// pixel `values` (row-major from the top-left) on the scale 0 … `white`
/// in `unit` (its symbol, ASCII as the legend's font: `W m^-2 sr^-1`, `lx`),
/// with the legend to the right of the image.
pub fn render(values: &[f64], width: u32, height: u32, white: f64, unit: &str) -> Rgb {
    let s = if height >= 256 { 2 } else { 1 };
    let pad = 6 * s;
    let bar = 12 * s;
    let labels: Vec<String> = (0..=LEGEND_STEPS)
        .map(|k| label(white.max(0.0) * k as f64 / LEGEND_STEPS as f64))
        .collect();
    let label_chars = labels.iter().map(|l| l.len()).max().unwrap_or(1) as u32;
    let panel =
        (pad + bar + 4 * s + label_chars * 8 * s + pad).max(unit.len() as u32 * 8 * s + 2 * pad);
    let min_h = pad + 8 * s + 2 * pad + (LEGEND_STEPS + 1) * 12 * s + pad;
    let (w, h) = (width + panel, height.max(min_h));
    let mut c = Canvas {
        w,
        h,
        px: vec![255; 3 * w as usize * h as usize],
    };
    for y in 0..height {
        for x in 0..width {
            let v = values[(y * width + x) as usize];
            c.set(x, y, color(v, white));
        }
    }
    // The unit on top, the bar below it: white point at the top.
    let x0 = width + pad;
    c.text(x0, pad, s, unit);
    let (top, bottom) = (pad + 8 * s + 2 * pad, h - pad - 4 * s);
    let span = (bottom - top).max(1);
    for y in top..=bottom {
        let frac = (bottom - y) as f64 / span as f64;
        let col = color(frac, 1.0);
        for x in x0..x0 + bar {
            c.set(x, y, col);
        }
    }
    for (k, l) in labels.iter().enumerate() {
        let y = bottom - (span * k as u32) / LEGEND_STEPS;
        for x in x0 + bar..x0 + bar + 3 * s {
            for dy in 0..s {
                c.set(x, y.saturating_sub(dy), [0, 0, 0]);
            }
        }
        let ty = y.saturating_sub(4 * s).min(h - 8 * s);
        c.text(x0 + bar + 4 * s, ty, s, l);
    }
    Rgb {
        width: w,
        height: h,
        rgb: c.px,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::Unit;

    #[test]
    fn colors_run_from_dark_violet_to_yellow_and_clip() {
        let (lo, hi) = (color(0.0, 2.0), color(2.0, 2.0));
        // viridis: #440154 at 0, #fde725 at 1.
        assert!(lo[2] > lo[1] && lo[0] < 90 && lo[1] < 10, "{lo:?}");
        assert!(hi[0] > 240 && hi[1] > 220 && hi[2] < 50, "{hi:?}");
        assert_eq!(color(5.0, 2.0), hi, "above the scale clips");
        assert_eq!(color(-1.0, 2.0), lo);
        assert_eq!(color(1.0, 0.0), lo, "no scale: all at the bottom");
    }

    #[test]
    fn labels_are_short_and_exact() {
        assert_eq!(label(0.0), "0");
        assert_eq!(label(12.5), "12.5");
        assert_eq!(label(0.0625), "0.0625");
        assert_eq!(label(1234.4), "1234");
        assert_eq!(label(2000.0), "2000");
        assert_eq!(label(0.1234567), "0.1235");
        assert_eq!(label(2.5e-5), "2.5e-5");
        assert_eq!(label(3.0e6), "3e6");
        assert_eq!(label(-1.25e-12), "-1.25e-12");
        assert!((0..200).all(|k| label(1.37f64.powi(k - 100)).len() <= 9));
    }

    #[test]
    fn legend_sits_beside_the_image() {
        let values: Vec<f64> = (0..16 * 8).map(|k| (k % 16) as f64).collect();
        let img = render(&values, 16, 8, 15.0, Unit::Radiance.symbol());
        assert!(img.width > 16 + 12 * 8 && img.height >= 8);
        assert_eq!(img.rgb.len(), 3 * (img.width * img.height) as usize);
        let at = |x: u32, y: u32| {
            let i = 3 * (y * img.width + x) as usize;
            [img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]]
        };
        assert_eq!(at(0, 0), color(0.0, 15.0));
        assert_eq!(at(15, 7), color(15.0, 15.0));
        // Some black text, and the bar's colours, in the panel.
        let panel: Vec<[u8; 3]> = (0..img.height)
            .flat_map(|y| (16..img.width).map(move |x| (x, y)))
            .map(|(x, y)| at(x, y))
            .collect();
        assert!(panel.contains(&[0, 0, 0]));
        assert!(panel.contains(&color(1.0, 1.0)) && panel.contains(&color(0.0, 1.0)));
    }
}
