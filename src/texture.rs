//! Normal maps: the scene's `texNormalMap`.
//!
//! In: an RGB(A) PNG file or the name of a built-in map. Out: a [`NormalMap`] in
//! RGBA8, the texel's RGB being a tangent-space normal scaled to [0, 1].

/// An RGBA8 image, row 0 at the top (texture coordinate v = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct NormalMap {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// width * height * 4 bytes.
    pub rgba8: Vec<u8>,
}
