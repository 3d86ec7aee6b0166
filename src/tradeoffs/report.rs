//! The measured choices as a markdown table and as a plot of error against
//! time.

use super::*;
use crate::plot::{draw_legend, register_font, FONT};
use std::fmt::Write as _;

/// The plot's axes: decades of time (x) and of mean error (y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotAxes {
    /// log10 of ms at the left and right edges.
    pub time_decades: (i32, i32),
    /// log10 of the mean error at the bottom and top edges.
    pub error_decades: (i32, i32),
}

/// Plotted errors below this are drawn on the bottom edge (the reference's 0).
const ERROR_FLOOR: f64 = 1e-6;

/// The plot's width and height in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 600);

/// A tick label of the time axis: ms as plain numbers from 0.01 to 10000,
/// else a power of ten.
fn time_label(ms: f64) -> String {
    if (0.01..=10_000.0).contains(&ms) {
        let text = format!("{ms:.2}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        error_label(ms)
    }
}

/// A tick label of the error axis: a power of ten (`1e-5`), 1 as `1`.
fn error_label(e: f64) -> String {
    match format!("{e:.0e}").as_str() {
        "1e0" => "1".to_string(),
        text => text.to_string(),
    }
}

impl Tradeoffs {
    /// The decades the plot spans, from the measurements.
    pub fn plot_axes(&self) -> PlotAxes {
        let times: Vec<f64> = self
            .measurements
            .iter()
            .map(|m| m.timing.plotted_ms())
            .filter(|t| *t > 0.0)
            .collect();
        let errors: Vec<f64> = self
            .measurements
            .iter()
            .map(|m| m.error.map_or(ERROR_FLOOR, |e| e.mean.max(ERROR_FLOOR)))
            .filter(|e| e.is_finite())
            .collect();
        let span = |v: &[f64], default: (i32, i32)| {
            if v.is_empty() {
                return default;
            }
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
            (lo, hi.max(lo + 1))
        };
        PlotAxes {
            time_decades: span(&times, (-2, 4)),
            error_decades: span(&errors, (-6, 0)),
        }
    }

    /// The markdown table with a legend for the plot.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Device: {}\n", self.device);
        let _ = writeln!(
            s,
            "| group | choice | GPU timestamps, median (ms) | frame or CPU time, median (ms) | error mean | error max | within 1/255 | compared pixels | setup |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---|");
        let spread = |x: &Spread| {
            format!(
                "{:.3} ({:.3}..{:.3}, {} runs)",
                x.median_ms, x.min_ms, x.max_ms, x.runs
            )
        };
        for m in &self.measurements {
            let (stamps, frame) = match &m.timing {
                Timing::Gpu { timestamps, frame } => (
                    timestamps.as_ref().map_or("n/a".into(), spread),
                    format!("frame {}", spread(frame)),
                ),
                Timing::Cpu(x) => ("-".into(), format!("CPU {}", spread(x))),
            };
            let (mean, max, within, n) = match m.error {
                Some(e) => (
                    format!("{:.2e}", e.mean),
                    format!("{:.2e}", e.max),
                    format!("{:.2} %", e.within_1_255 * 100.0),
                    e.compared_pixels.to_string(),
                ),
                None => ("0 (exact)".into(), "0".into(), "100 %".into(), "-".into()),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {stamps} | {frame} | {mean} | {max} | {within} | {n} | {} |",
                m.group.describe(),
                m.choice,
                m.setup
            );
        }
        let axes = self.plot_axes();
        let _ = writeln!(
            s,
            "\nPlot: x is the frame (or CPU) time on a log scale from 10^{} to 10^{} ms, y the mean error on a \
             log scale from 10^{} to 10^{}; the points of a group are joined in order of time. Errors \
             below {ERROR_FLOOR:e} (the reference itself) sit on the bottom edge. Colours:",
            axes.time_decades.0, axes.time_decades.1, axes.error_decades.0, axes.error_decades.1
        );
        for g in Group::ALL {
            if self.measurements.iter().any(|m| m.group == g) {
                let _ = writeln!(s, "- {}: {}", g.colour_name(), g.describe());
            }
        }
        s
    }

    /// Error against time as a picture (docs/tradeoffs.md's figure), drawn with
    /// plotters: log-log axes with a labelled tick per decade (ms, error in
    /// full-scale units), a title, the points of each group in its colour,
    /// joined in order of cost, and a legend naming the groups. The text is
    /// DejaVu Sans, built into the binary, so no font has to be installed.
    pub fn plot(&self) -> Result<image::RgbImage, String> {
        use plotters::prelude::*;
        let mut buf = vec![255u8; (PLOT_SIZE.0 * PLOT_SIZE.1 * 3) as usize];
        register_font()?;
        {
            let root = BitMapBackend::with_buffer(&mut buf, PLOT_SIZE).into_drawing_area();
            let axes = self.plot_axes();
            // A little beyond the decades, so that their ticks are labelled
            // and a point on one is drawn whole.
            let range =
                |(lo, hi): (i32, i32)| (10f64.powi(lo) * 0.9..10f64.powi(hi) * 1.1).log_scale();
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    "Mean error against time, per shading choice",
                    (FONT, 22).into_font(),
                )
                .margin(16)
                .x_label_area_size(56)
                .y_label_area_size(76)
                .build_cartesian_2d(range(axes.time_decades), range(axes.error_decades))
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("frame time (GPU) or CPU time (f64 reference), ms")
                .y_desc("mean error (1.0 = full scale)")
                .x_label_formatter(&|v| time_label(*v))
                .y_label_formatter(&|v| error_label(*v))
                .label_style((FONT, 14).into_font())
                .axis_desc_style((FONT, 16).into_font())
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(|e| e.to_string())?;
            for group in Group::ALL {
                let points = self.points(group);
                if points.is_empty() {
                    continue;
                }
                let [r, g, b] = group.colour();
                let colour = RGBColor(r, g, b);
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(group.describe())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                    });
                chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, 5, colour.filled())))
                    .map_err(|e| e.to_string())?;
            }
            draw_legend(&mut chart, 14)?;
            root.present().map_err(|e| e.to_string())?;
        }
        image::RgbImage::from_raw(PLOT_SIZE.0, PLOT_SIZE.1, buf)
            .ok_or_else(|| "the plot's buffer has the wrong size".to_string())
    }

    /// A group's (time, error) points in order of time, the reference's error
    /// on the floor.
    fn points(&self, group: Group) -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = self
            .measurements
            .iter()
            .filter(|m| m.group == group)
            .map(|m| {
                let e = m.error.map_or(ERROR_FLOOR, |e| e.mean.max(ERROR_FLOOR));
                (m.timing.plotted_ms(), e)
            })
            .filter(|(t, e)| *t > 0.0 && e.is_finite())
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        points
    }

    /// Writes `dir/tradeoffs.md` and `dir/tradeoffs.png`; returns their paths.
    pub fn write(&self, dir: &Path) -> Result<(PathBuf, PathBuf), TradeoffsError> {
        std::fs::create_dir_all(dir).map_err(|e| TradeoffsError::Write {
            path: dir.to_path_buf(),
            reason: e.to_string(),
        })?;
        let md = dir.join("tradeoffs.md");
        let png = dir.join("tradeoffs.png");
        crate::output::save_bytes(&md, self.to_markdown().as_bytes())?;
        let plot = self.plot().map_err(|reason| TradeoffsError::Write {
            path: png.clone(),
            reason,
        })?;
        let picture = crate::output::Picture::Rgb8 {
            width: plot.width(),
            height: plot.height(),
            data: plot.as_raw(),
        };
        crate::output::save(&png, &picture)?;
        Ok((md, png))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Tradeoffs {
        let m = |group, t: f64, e: Option<f64>| Measurement {
            group,
            choice: format!("{group:?}"),
            setup: String::new(),
            timing: if group == Group::Reference {
                Timing::Cpu(Spread::of(vec![t]).unwrap())
            } else {
                Timing::Gpu {
                    timestamps: Spread::of(vec![t / 10.0]),
                    frame: Spread::of(vec![t]).unwrap(),
                }
            },
            error: e.map(|mean| ErrorFigures {
                compared_pixels: 10,
                mean,
                max: mean * 2.0,
                within_1_255: 0.5,
            }),
        };
        Tradeoffs {
            device: "test device".into(),
            measurements: vec![
                m(Group::Phong, 0.5, Some(1e-2)),
                m(Group::Msaa, 30.0, Some(2e-4)),
                m(Group::Reference, 800.0, None),
            ],
        }
    }

    #[test]
    fn the_plot_spans_whole_decades_around_every_point() {
        let axes = sample().plot_axes();
        assert_eq!(axes.time_decades, (-1, 3));
        assert_eq!(axes.error_decades, (-6, -2));
    }

    #[test]
    fn the_plot_draws_each_point_in_its_group_colour() {
        let t = sample();
        let img = t.plot().unwrap();
        for g in [Group::Phong, Group::Msaa, Group::Reference] {
            let c = image::Rgb(g.colour());
            assert!(img.pixels().any(|p| *p == c), "{g:?}");
        }
        assert!(!img
            .pixels()
            .any(|p| *p == image::Rgb(Group::TorusGrid.colour())));
    }

    /// Pixels in a box that are dark: text, ticks and lines, not the white
    /// background.
    fn dark_pixels(
        img: &image::RgbImage,
        x: std::ops::Range<u32>,
        y: std::ops::Range<u32>,
    ) -> usize {
        y.flat_map(|py| x.clone().map(move |px| (px, py)))
            .filter(|&(px, py)| img.get_pixel(px, py).0.iter().all(|c| *c < 100))
            .count()
    }

    #[test]
    fn the_plot_has_a_title_tick_labels_axis_names_and_a_legend() {
        let img = sample().plot().unwrap();
        if let Ok(path) = std::env::var("SHADELAB_PLOT_SAMPLE") {
            img.save(path).unwrap();
        }
        assert_eq!(img.dimensions(), PLOT_SIZE);
        let (w, h) = PLOT_SIZE;
        // The title, centred at the top (above the plot's margin and caption).
        assert!(dark_pixels(&img, w / 4..3 * w / 4, 0..40) > 200, "no title");
        // Below the plot, the x axis's tick labels, then its name; left of it
        // the y axis's tick labels, and its name at the far left.
        assert!(
            dark_pixels(&img, 100..w - 20, h - 72..h - 50) > 100,
            "no x tick labels"
        );
        assert!(
            dark_pixels(&img, w / 3..2 * w / 3, h - 48..h - 8) > 150,
            "no x axis name"
        );
        assert!(
            dark_pixels(&img, 40..92, 60..h - 90) > 150,
            "no y tick labels"
        );
        assert!(
            dark_pixels(&img, 0..36, h / 4..3 * h / 4) > 100,
            "no y axis name"
        );
        // The legend at the top right: a border and three names.
        assert!(
            dark_pixels(&img, w - 330..w - 20, 40..140) > 300,
            "no legend"
        );
    }

    #[test]
    fn decades_are_labelled_in_plain_numbers_or_powers_of_ten() {
        assert_eq!(time_label(0.1), "0.1");
        assert_eq!(time_label(100.0), "100");
        assert_eq!(time_label(1e5), "1e5");
        assert_eq!(error_label(1e-5), "1e-5");
        assert_eq!(error_label(1.0), "1");
    }

    #[test]
    fn the_table_has_a_row_per_choice_and_names_the_device() {
        let md = sample().to_markdown();
        assert!(md.starts_with("Device: test device"));
        assert_eq!(md.lines().filter(|l| l.starts_with("| ")).count(), 1 + 3);
        assert!(md.contains("0 (exact)") && md.contains("CPU 800.000"));
        assert!(md.contains("- grey: f64 reference (CPU)"));
    }
}
