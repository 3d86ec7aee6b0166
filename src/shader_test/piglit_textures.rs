//! piglit's textures as texels: what `piglit_rgbw_texture`,
//! `piglit_checkerboard_texture`, `piglit_miptree_texture` and
//! `piglit_depth_texture` (tests/util/piglit-util-gl.c) upload for
//! `shader_runner`, and the texture state each sets.
//!
//! In: a [`Pattern`] and the size the command names. Out: the levels (row 0
//! is GL's t = 0) and the [`Params`] of the new texture. Refuses nothing:
//! sizes were checked when the command was parsed.

use super::textures::{Compare, Filter, MinFilter, Params, Pattern, Wrap};
use crate::gpu::gl_texture::{Level, Texels};

/// `piglit_rgbw_image`: quadrants from the bottom left, alpha 1.
fn rgbw(w: u32, h: u32) -> Vec<[f32; 4]> {
    let (red, green, blue, white) = (
        [1.0, 0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
        [1.0; 4],
    );
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            out.push(match (x < w / 2, y < h / 2) {
                (true, true) => red,
                (false, true) => green,
                (true, false) => blue,
                (false, false) => white,
            });
        }
    }
    out
}

/// `piglit_checkerboard_texture` (`piglit_quads_texture` with black at the
/// bottom left and top right) with squares of `w / 2` by `h / 2`.
fn checkerboard(w: u32, h: u32, black: [f32; 4], white: [f32; 4]) -> Vec<[f32; 4]> {
    let (sw, sh) = ((w / 2).max(1), (h / 2).max(1));
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let odd = ((y / sh) & 1) != ((x / sw) & 1);
            out.push(if odd { white } else { black });
        }
    }
    out
}

/// The levels and the state `piglit_*_texture` gives a new texture.
pub fn make(pattern: &Pattern, (w, h): (u32, u32)) -> (Vec<Level>, Params) {
    let level = |width, height, texels| Level {
        width,
        height,
        texels,
    };
    let mut p = Params {
        min: MinFilter {
            filter: Filter::Nearest,
            mipmap: None,
        },
        mag: Filter::Nearest,
        wrap: [Wrap::ClampToEdge, Wrap::ClampToEdge, Wrap::Repeat],
        ..Params::default()
    };
    let levels = match pattern {
        Pattern::Rgbw => vec![level(w, h, Texels::Rgba(rgbw(w, h)))],
        Pattern::Checkerboard { black, white } => {
            p.wrap = [Wrap::ClampToBorder, Wrap::ClampToBorder, Wrap::Repeat];
            p.border = [1.0, 0.0, 0.0, 1.0];
            vec![level(
                w,
                h,
                Texels::Rgba(checkerboard(w, h, *black, *white)),
            )]
        }
        Pattern::Miptree => {
            p.min.mipmap = Some(Filter::Nearest);
            let wheel = [
                [1.0, 0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0, 1.0],
                [0.0, 0.0, 1.0, 1.0],
                [1.0; 4],
            ];
            (0..4)
                .map(|l| {
                    let s = 8 >> l;
                    level(s, s, Texels::Rgba(vec![wheel[l]; (s * s) as usize]))
                })
                .collect()
        }
        Pattern::Depth => {
            p.compare_mode = true;
            p.compare_func = Compare::Greater;
            let across = |x: u32| x as f32 / (w as f32 - 1.0);
            let texels = (0..h).flat_map(|_| (0..w).map(across)).collect();
            vec![level(w, h, Texels::Depth(texels))]
        }
    };
    (levels, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piglit_patterns() {
        let (l, p) = make(&Pattern::Rgbw, (4, 4));
        let Texels::Rgba(t) = &l[0].texels else {
            panic!()
        };
        assert_eq!(
            (t[0], t[3], t[12], t[15]),
            (
                [1.0, 0.0, 0.0, 1.0],
                [0.0, 1.0, 0.0, 1.0],
                [0.0, 0.0, 1.0, 1.0],
                [1.0; 4]
            )
        );
        assert_eq!(p.mag, Filter::Nearest);
        let (l, _) = make(&Pattern::Miptree, (8, 8));
        assert_eq!(l.iter().map(|l| l.width).collect::<Vec<_>>(), [8, 4, 2, 1]);
        let (l, p) = make(&Pattern::Depth, (5, 1));
        assert_eq!(l[0].texels, Texels::Depth(vec![0.0, 0.25, 0.5, 0.75, 1.0]));
        assert!(p.compare_mode);
        let b = [0.0; 4];
        let w = [1.0; 4];
        assert_eq!(checkerboard(4, 2, b, w), [b, b, w, w, w, w, b, b]);
    }
}
