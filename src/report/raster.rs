//! PNG pictures: an SVG of ours rasterised by resvg (a pure-Rust renderer), its text set in the
//! system's sans-serif font.

use std::sync::{Arc, OnceLock};

/// Why a picture could not be rasterised.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RasterError {
    /// The SVG could not be read (a bug of ours: we only rasterise our own pictures).
    #[error("the picture could not be read as SVG: {0}")]
    Svg(String),
    /// The picture has no area, or is too large to allocate.
    #[error("a picture of {width} × {height} pixels cannot be drawn")]
    Size {
        /// Width (px).
        width: u32,
        /// Height (px).
        height: u32,
    },
    /// PNG encoding failed.
    #[error("the PNG could not be encoded: {0}")]
    Png(String),
}

/// Sans-serif families tried, in order, for the pictures' `font-family="sans-serif"`; else the
/// system's first font.
const SANS: [&str; 5] = [
    "DejaVu Sans",
    "Liberation Sans",
    "Arial",
    "Helvetica",
    "Noto Sans",
];

/// The system's fonts, loaded once, with a sans-serif family that exists.
fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = resvg::usvg::fontdb::Database::new();
            db.load_system_fonts();
            let families: Vec<String> = db
                .faces()
                .flat_map(|f| f.families.iter().map(|(name, _)| name.clone()))
                .collect();
            let sans = SANS
                .iter()
                .find(|s| families.iter().any(|f| f == *s))
                .map(|s| s.to_string())
                .or_else(|| families.first().cloned());
            if let Some(sans) = sans {
                db.set_sans_serif_family(sans);
            }
            Arc::new(db)
        })
        .clone()
}

/// True when the system has a font to set the pictures' text in (without one a PNG has no
/// text; the SVG always has).
pub fn has_fonts() -> bool {
    !fonts().is_empty()
}

/// The PNG of `svg` (one of our pictures, with its size in its viewBox) at `scale` pixels per
/// SVG unit.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, RasterError> {
    let options = resvg::usvg::Options {
        fontdb: fonts(),
        ..Default::default()
    };
    let tree =
        resvg::usvg::Tree::from_str(svg, &options).map_err(|e| RasterError::Svg(e.to_string()))?;
    let size = tree.size();
    let (width, height) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(width, height).ok_or(RasterError::Size { width, height })?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| RasterError::Png(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_red_square_rasterises_at_the_scale_asked() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 20"><rect width="10" height="20" fill="#ff0000"/></svg>"##;
        let png = svg_to_png(svg, 2.0).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
        // The IHDR chunk: width and height, big-endian, after the signature and chunk header.
        let be = |k: usize| u32::from_be_bytes(png[k..k + 4].try_into().unwrap());
        assert_eq!((be(16), be(20)), (20, 40));
        assert!(matches!(svg_to_png("<svg", 1.0), Err(RasterError::Svg(_))));
    }
}
