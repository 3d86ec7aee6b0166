//! One colour scale for a per-pixel error, and the legend every heat map
//! carries: `accuracy`'s (the GPU against the f64 reference) and `grade`'s
//! (a student's picture against the fitted model) read alike.
//!
//! In: per-pixel errors (the largest channel difference, 1.0 = full scale),
//! and the colours a picture adds for pixels that are not compared. Out: the
//! colours, and the picture with a legend band under it. Refuses nothing.

use crate::plot::{register_font, FONT};

/// The scale's stops, in 1/255: (error, colour). Between two stops the
/// colour is blended; past the last it stays.
pub const STOPS: [(f64, [u8; 3]); 5] = [
    (0.0, [0, 0, 0]),
    (0.0, [0, 0, 96]),
    (1.0, [0, 0, 255]),
    (4.0, [255, 0, 0]),
    (8.0, [255, 255, 0]),
];

/// What a non-finite error (a NaN or infinite pixel) is drawn in.
pub const NAN: [u8; 3] = [255, 255, 255];

/// The narrowest a picture with its legend is: a narrower heat map is
/// widened on the right.
pub const LEGEND_WIDTH: u32 = 400;

/// Rows of the legend band under a heat map.
pub const LEGEND_ROWS: u32 = 58;

/// The colour of an error (1.0 = full scale): black when exact, dark to
/// bright blue up to 1/255, blue to red up to 4/255, red to yellow up to
/// 8/255, yellow beyond; [`NAN`] when not finite.
pub fn colour(error: f64) -> [u8; 3] {
    if !error.is_finite() {
        return NAN;
    }
    let e = (error * 255.0).abs();
    if e <= 0.0 {
        return STOPS[0].1;
    }
    for pair in STOPS[1..].windows(2) {
        let ((a, ca), (b, cb)) = (pair[0], pair[1]);
        if e <= b {
            let t = ((e - a) / (b - a)).clamp(0.0, 1.0);
            let mix = |k: usize| (ca[k] as f64 + (cb[k] as f64 - ca[k] as f64) * t).round() as u8;
            return [mix(0), mix(1), mix(2)];
        }
    }
    STOPS[STOPS.len() - 1].1
}

/// The scale from 0 to its last stop as a CSS `linear-gradient`, and the
/// stops a legend names, each with its place on the bar (0 to 100 %): for a
/// page that shows heat maps (`grade`'s report).
pub fn css_legend() -> (String, Vec<(f64, String)>) {
    let top = STOPS[STOPS.len() - 1].0;
    let stops: Vec<String> = STOPS[1..]
        .iter()
        .map(|(e, c)| format!("rgb({},{},{}) {:.1}%", c[0], c[1], c[2], e / top * 100.0))
        .collect();
    let named = STOPS[1..]
        .iter()
        .map(|(e, _)| (e / top * 100.0, format!("{e}")))
        .collect();
    (
        format!("linear-gradient(to right, {})", stops.join(", ")),
        named,
    )
}

/// `rgb` (`width` x `height`) with the legend band under it: the scale as a
/// bar from 0 to 8/255 with its stops named, then `extra`'s colours with
/// their meaning (pixels the map does not compare). Returns the new height
/// and pixels. A picture narrower than the legend needs is widened on the
/// right with the band's background.
pub fn with_legend(
    width: u32,
    height: u32,
    rgb: &[u8],
    extra: &[([u8; 3], &str)],
) -> Result<(u32, u32, Vec<u8>), String> {
    use plotters::prelude::*;
    register_font()?;
    let full = (width.max(LEGEND_WIDTH), height + LEGEND_ROWS);
    let mut buf = vec![255u8; (full.0 * full.1 * 3) as usize];
    for y in 0..height as usize {
        let from = y * width as usize * 3;
        let to = y * full.0 as usize * 3;
        buf[to..to + width as usize * 3].copy_from_slice(&rgb[from..from + width as usize * 3]);
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, full).into_drawing_area();
        let band = root.margin(height, 0, 0, 0);
        let text = |size: u32| (FONT, size).into_font().color(&BLACK);
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        // The bar: 0 to 8/255, one column per step, both ends included.
        let (x0, bar_w, y0) = (6i32, 160i32, 4i32);
        for k in 0..bar_w {
            let c = colour(k as f64 / (bar_w - 1) as f64 * 8.0 / 255.0);
            band.draw(&Rectangle::new(
                [(x0 + k, y0), (x0 + k + 1, y0 + 14)],
                RGBColor(c[0], c[1], c[2]).filled(),
            ))
            .map_err(err)?;
        }
        for (at, label) in [(0.0, "0"), (1.0, "1"), (4.0, "4"), (8.0, "8/255")] {
            let x = x0 + (at / 8.0 * bar_w as f64) as i32;
            band.draw(&PathElement::new(vec![(x, y0 + 14), (x, y0 + 18)], BLACK))
                .map_err(err)?;
            band.draw(&Text::new(label, (x - 3, y0 + 20), text(11)))
                .map_err(err)?;
        }
        // Under the bar, the colours that are not errors.
        let (mut x, y1) = (x0, y0 + 36);
        for (c, label) in [(NAN, "NaN or inf")].iter().chain(extra.iter()) {
            let square = [(x, y1), (x + 12, y1 + 12)];
            band.draw(&Rectangle::new(square, RGBColor(c[0], c[1], c[2]).filled()))
                .map_err(err)?;
            band.draw(&Rectangle::new(square, BLACK)).map_err(err)?;
            band.draw(&Text::new(*label, (x + 16, y1), text(11)))
                .map_err(err)?;
            let (w, _) = band.estimate_text_size(label, &text(11)).map_err(err)?;
            x += 16 + w as i32 + 14;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok((full.0, full.1, buf))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_black_blue_red_yellow_and_saturates() {
        assert_eq!(colour(0.0), [0, 0, 0]);
        assert_eq!(colour(1.0 / 255.0), [0, 0, 255]);
        assert_eq!(colour(4.0 / 255.0), [255, 0, 0]);
        assert_eq!(colour(8.0 / 255.0), [255, 255, 0]);
        assert_eq!(colour(1.0), [255, 255, 0]);
        assert_eq!(colour(f64::NAN), NAN);
        assert_eq!(colour(f64::INFINITY), NAN);
        // Within the 1/255 target: blue, never red.
        let c = colour(0.5 / 255.0);
        assert!(c[2] > 96 && c[0] == 0, "{c:?}");
        // Monotone in red past 1/255.
        let reds: Vec<u8> = (1..=8).map(|k| colour(k as f64 / 2.0 / 255.0)[0]).collect();
        assert!(reds.windows(2).all(|w| w[0] <= w[1]), "{reds:?}");
    }

    #[test]
    fn the_page_legend_is_the_same_scale() {
        let (gradient, named) = css_legend();
        assert!(
            gradient.starts_with("linear-gradient(to right, rgb(0,0,96) 0.0%, rgb(0,0,255) 12.5%")
        );
        assert!(gradient.ends_with("rgb(255,255,0) 100.0%)"), "{gradient}");
        let names: Vec<&str> = named.iter().map(|(_, n)| n.as_str()).collect();
        assert_eq!(names, ["0", "1", "4", "8"]);
    }

    #[test]
    fn the_legend_is_a_band_under_the_picture_that_keeps_its_pixels() {
        let (w, h) = (400u32, 30u32);
        let rgb: Vec<u8> = (0..w * h).flat_map(|i| [(i % 251) as u8, 7, 9]).collect();
        let (fw, fh, out) = with_legend(w, h, &rgb, &[([24, 24, 24], "background")]).unwrap();
        assert_eq!((fw, fh), (w, h + LEGEND_ROWS));
        assert_eq!(&out[..(w * h * 3) as usize], &rgb[..]);
        let band = &out[(w * h * 3) as usize..];
        // The bar shows the scale's ends and something of the text is drawn.
        let has = |c: [u8; 3]| band.chunks(3).any(|p| p == c);
        assert!(has([255, 255, 0]) && has([24, 24, 24]));
        assert!(band
            .chunks(3)
            .any(|p| p[0] < 80 && p[1] < 80 && p[2] < 80 && p != [24, 24, 24]));
        // A narrow picture is widened, not squeezed.
        let (nw, _, narrow) = with_legend(8, 2, &[1u8; 48], &[]).unwrap();
        assert_eq!(nw, LEGEND_WIDTH);
        assert_eq!(&narrow[..24], &[1u8; 24]);
    }
}
