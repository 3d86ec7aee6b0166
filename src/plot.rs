//! What every plotters figure shadelab draws shares: the font, built into the
//! binary (DejaVu Sans from the `dejavu` crate) so that no font has to be
//! installed, registered with plotters once.

/// The family name every figure's text is drawn in.
pub const FONT: &str = "DejaVu Sans";

/// Gives plotters [`FONT`], once per process.
pub fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                FONT,
                plotters::style::FontStyle::Normal,
                dejavu::sans::regular(),
            )
            .map_err(|_| "the built-in DejaVu Sans font does not load".to_string())
        })
        .clone()
}

/// Draws the legend of every labelled series of `chart` in its upper right
/// corner, in [`FONT`] at `size`, on a light box with a black border.
pub fn draw_legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    size: u32,
) -> Result<(), String>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, size).into_font())
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}
