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
