//! The measured choices as a markdown table and as a plot of error against
//! time.

use super::*;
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
             log scale from 10^{} to 10^{}; tick marks at each decade. Errors below {ERROR_FLOOR:e} \
             (the reference itself) sit on the bottom edge. Colours:",
            axes.time_decades.0, axes.time_decades.1, axes.error_decades.0, axes.error_decades.1
        );
        for g in Group::ALL {
            if self.measurements.iter().any(|m| m.group == g) {
                let _ = writeln!(s, "- {}: {}", g.colour_name(), g.describe());
            }
        }
        s
    }

    /// Error against time as a scatter plot, without text (the legend is in the
    /// markdown): log-log axes with a tick per decade, one filled square per
    /// choice, coloured by group.
    pub fn plot(&self) -> image::RgbImage {
        const W: u32 = 800;
        const H: u32 = 500;
        const MARGIN: u32 = 40;
        let mut img = image::RgbImage::from_pixel(W, H, image::Rgb([255, 255, 255]));
        let axes = self.plot_axes();
        let (x0, x1) = (MARGIN as f64, (W - MARGIN) as f64);
        let (y0, y1) = ((H - MARGIN) as f64, MARGIN as f64);
        let map = |v: f64, (lo, hi): (i32, i32), a: f64, b: f64| {
            a + (v.log10() - lo as f64) / (hi - lo) as f64 * (b - a)
        };
        let black = image::Rgb([0, 0, 0]);
        let grey = image::Rgb([225, 225, 225]);
        for d in axes.time_decades.0..=axes.time_decades.1 {
            let x = map(10f64.powi(d), axes.time_decades, x0, x1).round() as u32;
            for y in MARGIN..=H - MARGIN {
                img.put_pixel(x, y, grey);
            }
            for y in H - MARGIN..H - MARGIN + 6 {
                img.put_pixel(x, y, black);
            }
        }
        for d in axes.error_decades.0..=axes.error_decades.1 {
            let y = map(10f64.powi(d), axes.error_decades, y0, y1).round() as u32;
            for x in MARGIN..=W - MARGIN {
                img.put_pixel(x, y, grey);
            }
            for x in MARGIN - 6..MARGIN {
                img.put_pixel(x, y, black);
            }
        }
        for x in MARGIN..=W - MARGIN {
            img.put_pixel(x, H - MARGIN, black);
        }
        for y in MARGIN..=H - MARGIN {
            img.put_pixel(MARGIN, y, black);
        }
        for m in &self.measurements {
            let t = m.timing.plotted_ms();
            let e = m.error.map_or(ERROR_FLOOR, |e| e.mean.max(ERROR_FLOOR));
            if !(t > 0.0 && e.is_finite()) {
                continue;
            }
            let x = map(t, axes.time_decades, x0, x1).round() as i64;
            let y = map(e, axes.error_decades, y0, y1).round() as i64;
            let colour = image::Rgb(m.group.colour());
            for dy in -4..=4 {
                for dx in -4..=4 {
                    let (px, py) = (x + dx, y + dy);
                    if px >= 0 && py >= 0 && (px as u32) < W && (py as u32) < H {
                        img.put_pixel(px as u32, py as u32, colour);
                    }
                }
            }
        }
        img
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
        let plot = self.plot();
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
        let img = t.plot();
        for g in [Group::Phong, Group::Msaa, Group::Reference] {
            let c = image::Rgb(g.colour());
            assert!(img.pixels().any(|p| *p == c), "{g:?}");
        }
        assert!(!img
            .pixels()
            .any(|p| *p == image::Rgb(Group::TorusGrid.colour())));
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
