//! Figure files, each written atomically: SVG through plotters' SVG backend, PNG drawn by
//! plotters into an RGB buffer and encoded with the `png` crate. plotters' own PNG output goes
//! through the `image` crate, whose build (with its JPEG decoder) was the largest of the command
//! line's figure dependencies.

use crate::atomic::{produce_atomic, write_atomic};
use crate::error::CliError;
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, SVGBackend};
use std::path::Path;

/// A plotters error as the message of a [`CliError::Figure`].
pub(crate) fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Draw a `w × h` picture with `draw` and write it to `path` as SVG. A failing `draw` is a
/// [`CliError::Figure`] naming `path`, and leaves `path` untouched.
pub fn write_svg<F>(path: &Path, (w, h): (u32, u32), draw: F) -> Result<(), CliError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
{
    produce_atomic(path, |p| {
        let root = SVGBackend::new(p, (w, h)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(e2s)
    })
}

/// Draw a `w × h` picture with `draw` and write it to `path` as an 8-bit RGB PNG. A failing
/// `draw` (or encoder) is a [`CliError::Figure`] naming `path`, and leaves `path` untouched.
pub fn write_png<F>(path: &Path, (w, h): (u32, u32), draw: F) -> Result<(), CliError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
{
    let figure = |message: String| CliError::Figure {
        path: path.to_path_buf(),
        message,
    };
    let mut rgb = vec![0u8; (w as usize) * (h as usize) * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(&root).map_err(figure)?;
        root.present().map_err(|e| figure(e2s(e)))?;
    }
    let bytes = encode(&rgb, (w, h)).map_err(|e| figure(e.to_string()))?;
    write_atomic(path, &bytes)
}

/// The PNG file of an 8-bit RGB buffer of `w × h` pixels.
fn encode(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    #[test]
    fn a_drawn_png_decodes_to_its_pixels_and_a_failed_draw_writes_nothing() {
        let dir = std::env::temp_dir().join(format!("gaitspline-raster-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("red.png");
        write_png(&path, (4, 3), |root| {
            root.fill(&WHITE).map_err(e2s)?;
            root.draw_pixel((1, 2), &RED).map_err(e2s)
        })
        .unwrap();
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0u8; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (4, 3));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        let px = |x: usize, y: usize| &buf[(y * 4 + x) * 3..(y * 4 + x) * 3 + 3];
        assert_eq!(px(1, 2), &[255, 0, 0]);
        assert_eq!(px(0, 0), &[255, 255, 255]);

        let failed = dir.join("failed.png");
        let err = write_png(&failed, (4, 3), |_| Err("boom".into())).unwrap_err();
        assert!(
            matches!(&err, CliError::Figure { path, message } if *path == failed && message == "boom"),
            "{err}"
        );
        assert!(!failed.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
