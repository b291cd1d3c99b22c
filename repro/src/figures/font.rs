//! The bundled DejaVu Sans, registered as plotters' `sans-serif` family
//! through its `ab_glyph` backend (no system font library needed).

use std::error::Error;
use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// The bundled font.
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
/// Font family used for all text.
pub const FAMILY: &str = "sans-serif";

/// Registers the bundled font once per process (also for the sweep's box
/// plots).
///
/// # Errors
/// If the bundled font is not usable.
pub fn ensure_font() -> Result<(), Box<dyn Error>> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    if *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok()) {
        Ok(())
    } else {
        Err("repro/assets/DejaVuSans.ttf is not a usable font".into())
    }
}
