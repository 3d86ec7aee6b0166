//! Normal maps: the scene's `texNormalMap`.
//!
//! In: an RGB(A) PNG file or the name of a built-in map. Out: a [`NormalMap`] in
//! RGBA8, the texel's RGB being a tangent-space normal scaled to [0, 1]. Refuses:
//! missing or unreadable files, files that are not PNG, PNGs without colour
//! channels (grey), and images larger than [`MAX_SIZE`] on a side.
//!
//! Tangent space, as the uv-torus exercise builds it: x along +u (to the right in
//! the image), y along +v (down the image: row 0 is v = 0), z out of the surface.
//! The built-in maps are made in code from height fields: a texel's normal is
//! `normalize(-dh/du, -dh/dv, 1)`, so raised areas lean away from their slopes. They
//! tile: heights wrap around at the edges, so `texcoord * 4` shows no seams.

use std::path::{Path, PathBuf};

/// An RGBA8 image, row 0 at the top (texture coordinate v = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct NormalMap {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// width * height * 4 bytes.
    pub rgba8: Vec<u8>,
}

/// The built-in maps, by name.
pub const BUILTIN_NORMAL_MAPS: [&str; 3] = ["flat", "bumpy", "bricks"];

/// The side of the built-in maps in texels.
pub const BUILTIN_SIZE: u32 = 256;

/// The largest accepted side: the smallest `maxImageDimension2D` Vulkan drivers
/// commonly report (lavapipe and desktop GPUs allow 16384).
pub const MAX_SIZE: u32 = crate::limits::MAX_NORMAL_MAP_SIDE;

/// Why a normal map could not be had.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    #[error("{path}: no such file, and `{name}` is not a built-in normal map (built-ins: {list})",
        path = path.display(), list = BUILTIN_NORMAL_MAPS.join(", "))]
    NotFound { name: String, path: PathBuf },
    #[error("{path}: cannot read: {source}", path = path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a PNG file{found}; normal maps are RGB or RGBA PNGs", path = path.display(),
        found = format.map(|f| format!(" (it looks like {f})")).unwrap_or_default())]
    NotPng {
        path: PathBuf,
        format: Option<&'static str>,
    },
    #[error("{path}: cannot decode the PNG: {source}", path = path.display())]
    Decode {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("{path}: a {color:?} PNG has no RGB channels; a normal map needs red, green and blue", path = path.display())]
    NotRgb {
        path: PathBuf,
        color: image::ColorType,
    },
    #[error("{path}: {width}x{height} is not a usable size: each side must be 1..={MAX_SIZE}", path = path.display())]
    BadSize {
        path: PathBuf,
        width: u32,
        height: u32,
    },
}

impl NormalMap {
    /// The RGBA8 texel at column `x`, row `y`.
    pub fn texel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.rgba8[i],
            self.rgba8[i + 1],
            self.rgba8[i + 2],
            self.rgba8[i + 3],
        ]
    }

    /// The tangent-space vector a shader gets from the texel: `2 * rgb - 1`, not
    /// normalised (as the shader sees it before its own `normalize`).
    pub fn decode(&self, x: u32, y: u32) -> [f32; 3] {
        let t = self.texel(x, y);
        [0, 1, 2].map(|c| t[c] as f32 / 255.0 * 2.0 - 1.0)
    }
}

/// A built-in map by name, or a PNG file by path.
pub fn load_normal_map(name_or_path: &str) -> Result<NormalMap, TextureError> {
    if let Some(map) = builtin_normal_map(name_or_path) {
        return Ok(map);
    }
    check_name(name_or_path)?;
    load_png(Path::new(name_or_path))
}

/// The error [`load_normal_map`] gives for a name that is neither a built-in
/// nor an existing file, found without loading anything.
pub fn check_name(name_or_path: &str) -> Result<(), TextureError> {
    if BUILTIN_NORMAL_MAPS.contains(&name_or_path) || Path::new(name_or_path).exists() {
        return Ok(());
    }
    Err(TextureError::NotFound {
        name: name_or_path.to_string(),
        path: PathBuf::from(name_or_path),
    })
}

/// Reads an RGB or RGBA PNG (8 or 16 bits per channel, 16 bits are rounded to 8).
pub fn load_png(path: &Path) -> Result<NormalMap, TextureError> {
    let bytes = crate::input::read(path, crate::input::Kind::NormalMap).map_err(|source| {
        TextureError::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    match image::guess_format(&bytes) {
        Ok(image::ImageFormat::Png) => {}
        other => {
            return Err(TextureError::NotPng {
                path: path.to_path_buf(),
                format: other.ok().map(|f| f.extensions_str()[0]),
            })
        }
    }
    let decoder =
        image::codecs::png::PngDecoder::new(std::io::Cursor::new(&bytes)).map_err(|source| {
            TextureError::Decode {
                path: path.to_path_buf(),
                source,
            }
        })?;
    let (width, height) = image::ImageDecoder::dimensions(&decoder);
    if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
        return Err(TextureError::BadSize {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    let color = image::ImageDecoder::color_type(&decoder);
    if !color.has_color() {
        return Err(TextureError::NotRgb {
            path: path.to_path_buf(),
            color,
        });
    }
    let decoded =
        image::DynamicImage::from_decoder(decoder).map_err(|source| TextureError::Decode {
            path: path.to_path_buf(),
            source,
        })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "normal-map".to_string());
    Ok(NormalMap {
        name,
        width,
        height,
        rgba8: decoded.to_rgba8().into_raw(),
    })
}

/// The built-in map called `name`, generated at [`BUILTIN_SIZE`]^2.
pub fn builtin_normal_map(name: &str) -> Option<NormalMap> {
    let n = BUILTIN_SIZE;
    match name {
        "flat" => Some(from_height(name, n, 0.0, |_, _| 0.0)),
        // 8 x 8 round bumps; the height is a smooth (C1) bell, zero between bumps.
        "bumpy" => Some(from_height(name, n, 0.3, |u, v| {
            let (cu, cv) = ((u * 8.0).fract() - 0.5, (v * 8.0).fract() - 0.5);
            let d2 = (cu * cu + cv * cv) / (0.42 * 0.42);
            let k = (1.0 - d2).max(0.0);
            k * k / 8.0
        })),
        // Running bond: 4 rows of 2 bricks, every other row shifted by half a brick;
        // bricks are raised, mortar grooves are 1/32 wide with bevelled edges.
        "bricks" => Some(from_height(name, n, 1.0, |u, v| {
            let rows = 4.0;
            let cols = 2.0;
            let row = (v * rows).floor();
            let shift = if row % 2.0 == 1.0 { 0.5 } else { 0.0 };
            let bu = (u * cols + shift).fract();
            let bv = (v * rows).fract();
            // Distance to the nearest joint, in units of the whole map.
            let du = bu.min(1.0 - bu) / cols;
            let dv = bv.min(1.0 - bv) / rows;
            let d = du.min(dv);
            let (groove, bevel) = (1.0 / 64.0, 1.0 / 64.0);
            let x = ((d - groove) / bevel).clamp(0.0, 1.0);
            // smoothstep: the bevel meets the flat brick and the groove without a kink.
            x * x * (3.0 - 2.0 * x) * bevel
        })),
        _ => None,
    }
}

/// A `size` x `size` map from the height field `h(u, v)` over [0, 1)^2 (in units of
/// the map's width), with slopes scaled by `strength`.
fn from_height(name: &str, size: u32, strength: f64, h: impl Fn(f64, f64) -> f64) -> NormalMap {
    let n = size as usize;
    let heights: Vec<f64> = (0..n * n)
        .map(|i| {
            h(
                ((i % n) as f64 + 0.5) / n as f64,
                ((i / n) as f64 + 0.5) / n as f64,
            )
        })
        .collect();
    let at = |x: usize, y: usize| heights[y * n + x];
    // The neighbours on either side, wrapping around, so the map tiles.
    let before = |i: usize| if i == 0 { n - 1 } else { i - 1 };
    let after = |i: usize| if i + 1 == n { 0 } else { i + 1 };
    let step = 1.0 / n as f64;
    let mut rgba8 = Vec::with_capacity(n * n * 4);
    for y in 0..n {
        for x in 0..n {
            let dhdu = (at(after(x), y) - at(before(x), y)) / (2.0 * step);
            let dhdv = (at(x, after(y)) - at(x, before(y))) / (2.0 * step);
            let normal = glam::DVec3::new(-strength * dhdu, -strength * dhdv, 1.0).normalize();
            for c in normal.to_array() {
                rgba8.push(((c * 0.5 + 0.5) * 255.0).round() as u8);
            }
            rgba8.push(255);
        }
    }
    NormalMap {
        name: name.to_string(),
        width: size,
        height: size,
        rgba8,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn length(v: [f32; 3]) -> f32 {
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
    }

    #[test]
    fn the_flat_map_decodes_to_plus_z() {
        let map = load_normal_map("flat").unwrap();
        assert_eq!((map.width, map.height), (BUILTIN_SIZE, BUILTIN_SIZE));
        for y in 0..map.height {
            for x in 0..map.width {
                let n = map.decode(x, y);
                assert!(
                    n[0].abs() < 1.5 / 255.0 && n[1].abs() < 1.5 / 255.0,
                    "{n:?}"
                );
                assert!(n[2] > 0.999, "{n:?}");
            }
        }
    }

    #[test]
    fn every_builtin_texel_is_a_unit_vector_facing_out() {
        for name in BUILTIN_NORMAL_MAPS {
            let map = load_normal_map(name).unwrap();
            assert_eq!(map.rgba8.len(), (map.width * map.height * 4) as usize);
            for y in 0..map.height {
                for x in 0..map.width {
                    let n = map.decode(x, y);
                    // 8-bit quantisation moves a unit vector by at most ~sqrt(3)/255.
                    assert!((length(n) - 1.0).abs() < 0.01, "{name} ({x},{y}): {n:?}");
                    assert!(n[2] > 0.0, "{name} ({x},{y}): {n:?}");
                    assert_eq!(map.texel(x, y)[3], 255);
                }
            }
        }
    }

    #[test]
    fn bumps_and_bricks_are_not_flat_and_lean_away_from_their_centres() {
        let bumpy = load_normal_map("bumpy").unwrap();
        // The first bump is centred at 1/16 of the map; on its right flank the
        // normal leans right (+x), below it leans down (+y).
        let c = BUILTIN_SIZE / 16;
        let right = bumpy.decode(c + c / 2, c);
        let below = bumpy.decode(c, c + c / 2);
        assert!(right[0] > 0.2 && right[1].abs() < 0.05, "{right:?}");
        assert!(below[1] > 0.2 && below[0].abs() < 0.05, "{below:?}");
        let top = bumpy.decode(c, c);
        assert!(top[2] > 0.99, "{top:?}");

        let bricks = load_normal_map("bricks").unwrap();
        // Mid-brick is flat; the bevels beside the horizontal joint at v = 1/4 lean
        // downhill, into the groove: down (+y) above it, up (-y) below it.
        let mid = bricks.decode(BUILTIN_SIZE / 4, BUILTIN_SIZE / 8);
        assert!(mid[2] > 0.999, "{mid:?}");
        let joint = BUILTIN_SIZE / 4;
        let column = BUILTIN_SIZE / 8;
        let above: Vec<f32> = (joint - 12..joint)
            .map(|y| bricks.decode(column, y)[1])
            .collect();
        let below: Vec<f32> = (joint..joint + 12)
            .map(|y| bricks.decode(column, y)[1])
            .collect();
        assert!(above.iter().all(|&y| y > -0.01), "{above:?}");
        assert!(above.iter().any(|&y| y > 0.2), "{above:?}");
        assert!(below.iter().all(|&y| y < 0.01), "{below:?}");
        assert!(below.iter().any(|&y| y < -0.2), "{below:?}");
    }

    #[test]
    fn builtin_maps_tile_without_a_seam() {
        for name in BUILTIN_NORMAL_MAPS {
            let map = load_normal_map(name).unwrap();
            let n = map.width;
            for i in 0..n {
                // Opposite edges continue each other: the texel across the seam is
                // as close as two neighbours inside the map.
                let (l, r) = (map.decode(0, i), map.decode(n - 1, i));
                let (t, b) = (map.decode(i, 0), map.decode(i, n - 1));
                let d = |a: [f32; 3], b: [f32; 3]| {
                    (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f32::max)
                };
                assert!(d(l, r) < 0.35 && d(t, b) < 0.35, "{name} row/col {i}");
            }
        }
    }

    #[test]
    fn rgb_and_rgba_pngs_load_and_others_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let rgb = dir.path().join("rgb.png");
        image::RgbImage::from_fn(3, 2, |x, y| image::Rgb([x as u8 * 100, y as u8 * 200, 255]))
            .save(&rgb)
            .unwrap();
        let map = load_normal_map(rgb.to_str().unwrap()).unwrap();
        assert_eq!((map.name.as_str(), map.width, map.height), ("rgb", 3, 2));
        assert_eq!(map.texel(2, 1), [200, 200, 255, 255]);

        let rgba16 = dir.path().join("deep.png");
        image::ImageBuffer::<image::Rgba<u16>, _>::from_pixel(
            2,
            2,
            image::Rgba([65535, 0, 32896, 65535]),
        )
        .save(&rgba16)
        .unwrap();
        let map = load_normal_map(rgba16.to_str().unwrap()).unwrap();
        assert_eq!(map.texel(1, 1), [255, 0, 128, 255]);

        let grey = dir.path().join("grey.png");
        image::GrayImage::from_pixel(2, 2, image::Luma([128]))
            .save(&grey)
            .unwrap();
        let err = load_normal_map(grey.to_str().unwrap()).unwrap_err();
        assert!(matches!(err, TextureError::NotRgb { .. }), "{err}");
        assert!(err.to_string().contains("grey.png"));

        let exr = dir.path().join("map.exr");
        image::Rgb32FImage::from_pixel(2, 2, image::Rgb([0.5, 0.5, 1.0]))
            .save(&exr)
            .unwrap();
        let err = load_normal_map(exr.to_str().unwrap()).unwrap_err();
        assert!(
            matches!(
                err,
                TextureError::NotPng {
                    format: Some("exr"),
                    ..
                }
            ),
            "{err}"
        );

        let text = dir.path().join("notes.png");
        std::fs::write(&text, "not a picture").unwrap();
        let err = load_normal_map(text.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("notes.png: not a PNG file"), "{err}");

        let wide = dir.path().join("wide.png");
        image::RgbImage::new(MAX_SIZE + 1, 1).save(&wide).unwrap();
        let err = load_normal_map(wide.to_str().unwrap()).unwrap_err();
        assert!(
            matches!(err, TextureError::BadSize { width, .. } if width == MAX_SIZE + 1),
            "{err}"
        );

        // The signature is right but the data is cut short.
        let cut = dir.path().join("cut.png");
        let bytes = std::fs::read(&rgb).unwrap();
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let err = load_normal_map(cut.to_str().unwrap()).unwrap_err();
        assert!(matches!(err, TextureError::Decode { .. }), "{err}");
    }

    #[test]
    fn a_missing_file_names_the_builtins() {
        let err = load_normal_map("no/such/map.png").unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, TextureError::NotFound { .. }));
        assert!(
            text.contains("no/such/map.png") && text.contains("bricks"),
            "{text}"
        );
    }
}
