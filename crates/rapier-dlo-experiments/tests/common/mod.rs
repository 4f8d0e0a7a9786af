//! Helpers shared by the harness's behaviour tests: the library's test helpers, and readers
//! of the pictures and animations runs write.
#![allow(dead_code)]

#[path = "../../../rapier-dlo/tests/common/mod.rs"]
mod library;

// A test binary may use none of the library's helpers (the viewer's uses only a picture reader).
#[allow(unused_imports)]
pub use library::*;

/// A PNG's size and pixels as RGB triples.
pub fn read_png_rgb(path: &std::path::Path) -> (u32, u32, Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let mut buffer = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buffer).expect("one frame");
    let channels = info.color_type.samples();
    assert!(
        channels >= 3,
        "colour image expected, got {:?}",
        info.color_type
    );
    let pixels = buffer[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

/// Hue in degrees and saturation of an RGB colour.
pub fn hue_saturation([r, g, b]: [u8; 3]) -> (f32, f32) {
    let (r, g, b) = (r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0);
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    let chroma = max - min;
    if chroma < 1e-6 {
        return (0.0, 0.0);
    }
    let hue = if max == r {
        60.0 * ((g - b) / chroma).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / chroma + 2.0)
    } else {
        60.0 * ((r - g) / chroma + 4.0)
    };
    (hue, chroma / max)
}

/// How many of `pixels` are saturated (> 0.3) with a hue between `lo` and `hi` degrees (the
/// rope's blue is about 205, the obstacles' brown about 15).
pub fn pixels_of_hue(pixels: &[[u8; 3]], lo: f32, hi: f32) -> usize {
    pixels
        .iter()
        .filter(|&&p| {
            let (h, s) = hue_saturation(p);
            s > 0.3 && h >= lo && h <= hi
        })
        .count()
}

/// [`pixels_of_hue`] of a PNG file.
pub fn png_pixels_of_hue(path: &std::path::Path, lo: f32, hi: f32) -> usize {
    pixels_of_hue(&read_png_rgb(path).2, lo, hi)
}

/// The frames of a GIF (its graphic control extensions).
pub fn gif_frames(path: &std::path::Path) -> usize {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"GIF8"),
        "{} is not a GIF",
        path.display()
    );
    bytes
        .windows(3)
        .filter(|w| w == &[0x21, 0xF9, 0x04])
        .count()
}
