//! A problem's error histogram: per view, how many compared pixels lie how far
//! from the fitted model, drawn with plotters (log count axis, the rubric's
//! tolerance and limit marked, a legend naming the views, a title).
//!
//! In: a [`ProblemReport`] whose views carry their verdicts, and the rubric's
//! [`Tolerance`]. Out: an RGB picture. Refuses nothing; a problem without
//! verdicts (it did not compile or draw) has no histogram (`None`).

use crate::grade::judge::{HISTOGRAM_BINS, HISTOGRAM_BIN_255};
use crate::grade::rubric::Tolerance;
use crate::grade::ProblemReport;
use crate::plot::{draw_legend, register_font, FONT};

/// The histogram's width and height in pixels.
pub const SIZE: (u32, u32) = (560, 300);

/// A colour per view, in the order the views come.
const COLOURS: [(u8, u8, u8); 4] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (148, 103, 189),
];

/// The views with a histogram to draw: judged, with compared pixels.
fn counted(problem: &ProblemReport) -> Vec<(&'static str, &[u64])> {
    problem
        .views
        .iter()
        .filter_map(|v| Some((v.scene, v.verdict.as_ref()?.histogram.as_slice())))
        .filter(|(_, h)| h.len() == HISTOGRAM_BINS && h.iter().any(|c| *c > 0))
        .collect()
}

/// Whether `problem` has a histogram ([`problem_histogram`] draws one).
pub fn has_histogram(problem: &ProblemReport) -> bool {
    !counted(problem).is_empty()
}

/// The histogram of `problem`'s views, or `None` when no view was judged.
pub fn problem_histogram(
    problem: &ProblemReport,
    tol: &Tolerance,
) -> Result<Option<image::RgbImage>, String> {
    use plotters::prelude::*;
    let views = counted(problem);
    if views.is_empty() {
        return Ok(None);
    }
    register_font()?;
    let top = views
        .iter()
        .flat_map(|(_, h)| h.iter())
        .copied()
        .max()
        .unwrap_or(1);
    let x_max = HISTOGRAM_BINS as f64 * HISTOGRAM_BIN_255;
    let mut buf = vec![255u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: difference from the fitted model", problem.problem),
                (FONT, 16).into_font(),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..x_max, (0.8..top as f64 * 2.0).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("largest channel difference, 1/255 (last bin: beyond)")
            .y_desc("pixels")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style((FONT, 11).into_font())
            .axis_desc_style((FONT, 12).into_font())
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(|e| e.to_string())?;
        let n = views.len() as f64;
        for (k, (name, counts)) in views.iter().enumerate() {
            let (r, g, b) = COLOURS[k % COLOURS.len()];
            let colour = RGBColor(r, g, b);
            // The views' bars side by side within each bin.
            let width = HISTOGRAM_BIN_255 / n;
            let bars = counts
                .iter()
                .enumerate()
                .filter(|(_, c)| **c > 0)
                .map(|(i, c)| {
                    let x0 = i as f64 * HISTOGRAM_BIN_255 + k as f64 * width;
                    Rectangle::new([(x0, 0.8), (x0 + width, *c as f64)], colour.filled())
                });
            chart
                .draw_series(bars)
                .map_err(|e| e.to_string())?
                .label(format!("view {name}"))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
        }
        for (at, what, colour) in [
            (tol.within_255, "tolerance", RGBColor(0, 0, 0)),
            (tol.max_255, "limit", RGBColor(214, 39, 40)),
        ] {
            if at < x_max {
                chart
                    .draw_series(LineSeries::new(
                        [(at, 0.8), (at, top as f64 * 2.0)],
                        colour.stroke_width(1),
                    ))
                    .map_err(|e| e.to_string())?
                    .label(format!("{what} {at}/255"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 12, y)], colour));
            }
        }
        draw_legend(&mut chart, 11)?;
        root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(SIZE.0, SIZE.1, buf)
        .map(Some)
        .ok_or_else(|| "the histogram's buffer has the wrong size".to_string())
}
