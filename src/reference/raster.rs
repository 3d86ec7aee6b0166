//! Triangle rasterisation with Vulkan's rules, in f64.
//!
//! In: clip-space vertices (OpenGL clip space, z in [-w, w], as the framework's
//! Projection makes them) with their varyings, triangle indices and the viewport.
//! Out: for every pixel the nearest fragment (its depth and perspective-correctly
//! interpolated varyings), or nothing.
//!
//! The rules are the GPU runner's: triangles are clipped to the near and far planes
//! (the GPU's -w <= z <= w after its OpenGL-to-Vulkan depth mapping z' = (z + w) / 2),
//! the viewport flips y so +Y in NDC is the top row, vertices snap to the 1/256-pixel
//! grid (lavapipe's `subPixelPrecisionBits` is 8), a pixel is covered when its centre
//! is inside the triangle or on a top or left edge, depth is z' / w interpolated
//! linearly in screen space and tested with LESS against a buffer cleared to 1.0, and
//! earlier triangles win ties. No face is culled: closed meshes hide their back faces
//! by depth, as they do on the GPU with culling off.
//!
//! Snapping makes every edge function an exact integer, so two triangles sharing an
//! edge never both cover (or both miss) a pixel centre on it.

use glam::DVec4;
use rayon::prelude::*;

/// Subpixel bits of the snapping grid (lavapipe reports 8).
pub const SUBPIXEL_BITS: u32 = 8;
const SUBPIXEL: f64 = (1u32 << SUBPIXEL_BITS) as f64;

/// Half-widths of the guard band in NDC units: with viewports up to 16384 pixels
/// wide a coordinate stays below 2^20 pixels, so edge functions stay below 2^59.
const GUARD_BAND: f64 = 64.0;

/// Rows per band: the unit of parallel work, small enough to balance two cores.
const BAND_ROWS: usize = 4;

/// Values carried from the vertex stage to the fragment stage.
pub trait Varying: Copy + Send + Sync {
    /// `a * wa + b * wb + c * wc` (weights sum to 1).
    fn weighted(a: &Self, b: &Self, c: &Self, w: [f64; 3]) -> Self;

    /// `a + (b - a) * t`, for new vertices made by clipping.
    fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        Self::weighted(a, b, a, [1.0 - t, t, 0.0])
    }
}

/// One output vertex of the vertex stage.
#[derive(Debug, Clone, Copy)]
pub struct ClipVertex<V> {
    /// `gl_Position`, OpenGL clip space.
    pub clip: DVec4,
    pub varyings: V,
}

/// The nearest fragment of a pixel.
#[derive(Debug, Clone, Copy)]
pub struct Fragment<V> {
    /// Vulkan depth in [0, 1].
    pub depth: f64,
    /// Index of the triangle in the index list.
    pub triangle: u32,
    pub varyings: V,
}

/// Rasterises `indices` (three per triangle) over a `width` x `height` viewport.
/// Row 0 is the top of the image. The caller checks that indices are in range.
///
/// A triangle's corners are kept as indices into `vertices` (or, for the few
/// a plane clips, into the corners clipping made), and a pixel keeps only the
/// nearest triangle and its weights until the end, when the varyings are
/// interpolated once: the memory is a few dozen bytes a triangle and a pixel,
/// not three and one copies of the varyings (a 2-million-triangle torus was
/// 1.8 GB).
pub fn rasterize<V: Varying>(
    width: u32,
    height: u32,
    vertices: &[ClipVertex<V>],
    indices: &[u32],
) -> Vec<Option<Fragment<V>>> {
    let raster = Raster::new(width, height, vertices, indices);
    (0..raster.hits.len())
        .into_par_iter()
        .map(|i| raster.fragment(i))
        .collect()
}

/// What rasterising leaves: per pixel the nearest triangle and its weights,
/// from which [`Raster::fragment`] interpolates the varyings when they are
/// wanted (the reference shades a pixel as soon as it has them, so the
/// picture's fragments are never all in memory at once).
pub struct Raster<'a, V> {
    vertices: &'a [ClipVertex<V>],
    clipped: Vec<V>,
    triangles: Vec<ScreenTriangle>,
    hits: Vec<Option<Hit>>,
}

impl<'a, V: Varying> Raster<'a, V> {
    /// The nearest fragment of pixel `i` (row-major, row 0 at the top).
    pub fn fragment(&self, i: usize) -> Option<Fragment<V>> {
        let n = self.vertices.len() as u32;
        let varyings = |c: u32| match c.checked_sub(n) {
            None => &self.vertices[c as usize].varyings,
            Some(k) => &self.clipped[k as usize],
        };
        self.hits[i].map(|hit| {
            let st = &self.triangles[hit.screen as usize];
            let [a, b, c] = st.corners.map(varyings);
            Fragment {
                depth: hit.depth,
                triangle: st.triangle,
                varyings: V::weighted(a, b, c, hit.weights),
            }
        })
    }

    /// Rasterises `indices` (see [`rasterize`]).
    pub fn new(width: u32, height: u32, vertices: &'a [ClipVertex<V>], indices: &[u32]) -> Self {
        let (w, h) = (width as usize, height as usize);
        let n = vertices.len() as u32;
        let corners_of = |idx: &[u32]| [0, 1, 2].map(|i| vertices[idx[i] as usize]);
        // Per triangle, in parallel: whole (`None` where it covers no
        // pixel), or cut by a plane and clipped in order below. Without a cut,
        // the list is filtered in place: one allocation.
        let pieces: Vec<Piece> = indices
            .par_chunks_exact(3)
            .enumerate()
            .map(|(t, idx)| {
                let tri = corners_of(idx);
                if needs_clipping(&tri) {
                    return Piece::Cut;
                }
                let corners = [idx[0], idx[1], idx[2]];
                Piece::Whole(ScreenTriangle::new(
                    t as u32,
                    corners,
                    tri.map(|v| v.clip),
                    width,
                    height,
                ))
            })
            .collect();
        // Submission order, so ties resolve as on the GPU (first one drawn wins
        // under LESS); the clipped triangles' new corners go after `vertices`.
        let mut clipped: Vec<V> = Vec::new();
        let triangles: Vec<ScreenTriangle> = if !pieces.iter().any(|p| matches!(p, Piece::Cut)) {
            pieces.into_iter().filter_map(Piece::whole).collect()
        } else {
            let mut out = Vec::with_capacity(pieces.len());
            for (t, piece) in pieces.into_iter().enumerate() {
                let Piece::Cut = piece else {
                    out.extend(piece.whole());
                    continue;
                };
                for sub in clip_and_fan(&corners_of(&indices[3 * t..3 * t + 3])) {
                    let base = n + clipped.len() as u32;
                    clipped.extend(sub.iter().map(|v| v.varyings));
                    out.extend(ScreenTriangle::new(
                        t as u32,
                        [base, base + 1, base + 2],
                        sub.map(|v| v.clip),
                        width,
                        height,
                    ));
                }
            }
            out
        };

        // Each band lists the triangles that reach it, in submission order.
        let bands = h.div_ceil(BAND_ROWS);
        let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands];
        for (i, t) in triangles.iter().enumerate() {
            for bin in &mut bins[t.y0 / BAND_ROWS..=(t.y1 - 1) / BAND_ROWS] {
                bin.push(i as u32);
            }
        }

        let mut hits: Vec<Option<Hit>> = vec![None; w * h];
        hits.par_chunks_mut(w * BAND_ROWS)
            .zip(bins.par_iter())
            .enumerate()
            .for_each(|(band, (pixels, bin))| {
                let row0 = band * BAND_ROWS;
                for &ti in bin {
                    triangles[ti as usize].cover(ti, row0, w, pixels);
                }
            });
        Raster {
            vertices,
            clipped,
            triangles,
            hits,
        }
    }
}

/// A triangle as the parallel pass leaves it.
enum Piece {
    /// Inside every plane: drawn as it is (`None`: it covers no pixel).
    Whole(Option<ScreenTriangle>),
    /// Cut by a plane: clipped in the ordered pass.
    Cut,
}

impl Piece {
    fn whole(self) -> Option<ScreenTriangle> {
        match self {
            Piece::Whole(st) => st,
            Piece::Cut => None,
        }
    }
}

/// The nearest triangle at a pixel so far: which, at what depth, and the
/// perspective-correct weights of its corners there.
#[derive(Debug, Clone, Copy)]
struct Hit {
    depth: f64,
    screen: u32,
    weights: [f64; 3],
}

/// The planes a triangle is clipped against (see [`clip_and_fan`]): signed
/// distances, each >= 0 inside.
const PLANES: [fn(&DVec4) -> f64; 6] = [
    |c| c.z + c.w,
    |c| c.w - c.z,
    |c| c.x + GUARD_BAND * c.w,
    |c| GUARD_BAND * c.w - c.x,
    |c| c.y + GUARD_BAND * c.w,
    |c| GUARD_BAND * c.w - c.y,
];

/// Whether any plane cuts the triangle (else clipping returns it as it is).
fn needs_clipping<V>(tri: &[ClipVertex<V>; 3]) -> bool {
    PLANES.iter().any(|dist| {
        tri.iter()
            .any(|v| dist(&v.clip).is_nan() || dist(&v.clip) < 0.0)
    })
}

/// Clips a triangle to -w <= z <= w and fans the polygon left over.
fn clip_and_fan<V: Varying>(tri: &[ClipVertex<V>; 3]) -> Vec<[ClipVertex<V>; 3]> {
    let mut poly: Vec<ClipVertex<V>> = tri.to_vec();
    // Signed distances to the near (z + w >= 0) and far (w - z >= 0) planes, and
    // to a guard band far outside the viewport that keeps snapped coordinates in
    // the exact integer range; clipping there changes no pixel inside.
    for dist in PLANES {
        if poly.iter().all(|v| dist(&v.clip) >= 0.0) {
            continue;
        }
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let a = &poly[i];
            let b = &poly[(i + 1) % poly.len()];
            let (da, db) = (dist(&a.clip), dist(&b.clip));
            if da >= 0.0 {
                out.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                out.push(ClipVertex {
                    clip: a.clip + (b.clip - a.clip) * t,
                    varyings: V::lerp(&a.varyings, &b.varyings, t),
                });
            }
        }
        poly = out;
        if poly.len() < 3 {
            return Vec::new();
        }
    }
    (1..poly.len() - 1)
        .map(|i| [poly[0], poly[i], poly[i + 1]])
        .collect()
}

/// A triangle in snapped framebuffer coordinates, oriented so that its edge
/// functions are positive inside.
struct ScreenTriangle {
    triangle: u32,
    /// The corners' varyings: indices into the vertices, or past them into
    /// the corners clipping made.
    corners: [u32; 3],
    /// Snapped positions, in 1/256 pixels.
    p: [(i64, i64); 3],
    /// Twice the signed area in the same units (positive).
    area: i64,
    /// Vulkan depth z' / w per vertex.
    depth: [f64; 3],
    inv_w: [f64; 3],
    /// Whether the edge opposite vertex i (from i+1 to i+2) is a top or left edge.
    top_left: [bool; 3],
    /// Pixel bounds, [x0, x1) x [y0, y1), inside the viewport.
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

impl ScreenTriangle {
    fn new(
        triangle: u32,
        corners: [u32; 3],
        clip: [DVec4; 3],
        width: u32,
        height: u32,
    ) -> Option<Self> {
        let (wf, hf) = (width as f64, height as f64);
        let mut p = [(0i64, 0i64); 3];
        let mut depth = [0.0; 3];
        let mut inv_w = [0.0; 3];
        for i in 0..3 {
            let c = clip[i];
            if !c.is_finite() || c.w <= 0.0 {
                return None;
            }
            let ndc = c.truncate() / c.w;
            let x = (ndc.x + 1.0) * 0.5 * wf;
            let y = (1.0 - ndc.y) * 0.5 * hf;
            p[i] = ((x * SUBPIXEL).round() as i64, (y * SUBPIXEL).round() as i64);
            depth[i] = (ndc.z + 1.0) * 0.5;
            inv_w[i] = 1.0 / c.w;
        }
        let mut corners = corners;
        let mut area = edge(p[0], p[1], p[2]);
        if area == 0 {
            return None;
        }
        if area < 0 {
            p.swap(1, 2);
            depth.swap(1, 2);
            inv_w.swap(1, 2);
            corners.swap(1, 2);
            area = -area;
        }
        let top_left = [0, 1, 2].map(|i| {
            let (a, b) = (p[(i + 1) % 3], p[(i + 2) % 3]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            // With y down and the inside on the positive side, the inside lies to
            // the right of an edge going up (a left edge) and below an edge going
            // right (a top edge).
            dy < 0 || (dy == 0 && dx > 0)
        });
        let s = SUBPIXEL as i64;
        let min_x = p.iter().map(|q| q.0).min()?;
        let max_x = p.iter().map(|q| q.0).max()?;
        let min_y = p.iter().map(|q| q.1).min()?;
        let max_y = p.iter().map(|q| q.1).max()?;
        // Pixel x has its centre at (x + 0.5) * s; keep the pixels whose centres
        // can lie in [min, max].
        let first = |lo: i64| ((lo - s / 2).div_euclid(s)).max(0);
        let last = |hi: i64, n: u32| ((hi - s / 2).div_euclid(s) + 1).min(n as i64);
        let (x0, x1) = (first(min_x), last(max_x, width));
        let (y0, y1) = (first(min_y), last(max_y, height));
        if x0 >= x1 || y0 >= y1 {
            return None;
        }
        Some(ScreenTriangle {
            triangle,
            corners,
            p,
            area,
            depth,
            inv_w,
            top_left,
            x0: x0 as usize,
            x1: x1 as usize,
            y0: y0 as usize,
            y1: y1 as usize,
        })
    }

    /// Depth-tests this triangle's fragments (it is `screen` in the list)
    /// into the band of rows starting at `row0` (`pixels` holds whole rows of
    /// `width`).
    fn cover(&self, screen: u32, row0: usize, width: usize, pixels: &mut [Option<Hit>]) {
        let rows = pixels.len() / width;
        let s = SUBPIXEL as i64;
        let ys = self.y0.max(row0)..self.y1.min(row0 + rows);
        for y in ys {
            let py = y as i64 * s + s / 2;
            for x in self.x0..self.x1 {
                let px = x as i64 * s + s / 2;
                let e = [0, 1, 2].map(|i| edge(self.p[(i + 1) % 3], self.p[(i + 2) % 3], (px, py)));
                let inside = (0..3).all(|i| e[i] + self.top_left[i] as i64 > 0);
                if !inside {
                    continue;
                }
                let area = self.area as f64;
                let l = e.map(|ei| ei as f64 / area);
                let depth = l[0] * self.depth[0] + l[1] * self.depth[1] + l[2] * self.depth[2];
                let slot = &mut pixels[(y - row0) * width + x];
                // LESS; a NaN depth (from a NaN position) fails like on the GPU.
                let current = slot.map_or(1.0, |f| f.depth);
                if depth.partial_cmp(&current) != Some(std::cmp::Ordering::Less) {
                    continue;
                }
                let q = [0, 1, 2].map(|i| l[i] * self.inv_w[i]);
                let sum = q[0] + q[1] + q[2];
                let weights = q.map(|qi| qi / sum);
                *slot = Some(Hit {
                    depth,
                    screen,
                    weights,
                });
            }
        }
    }
}

/// Twice the signed area of (a, b, p), exact in snapped units.
fn edge(a: (i64, i64), b: (i64, i64), p: (i64, i64)) -> i64 {
    (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scalar varying.
    impl Varying for f64 {
        fn weighted(a: &f64, b: &f64, c: &f64, w: [f64; 3]) -> f64 {
            a * w[0] + b * w[1] + c * w[2]
        }
    }

    const W: u32 = 16;
    const H: u32 = 16;

    /// A vertex at framebuffer position (x, y) pixels (y down), depth z, with w = 1.
    fn at(x: f64, y: f64, z: f64, value: f64) -> ClipVertex<f64> {
        ClipVertex {
            clip: DVec4::new(2.0 * x / W as f64 - 1.0, 1.0 - 2.0 * y / H as f64, z, 1.0),
            varyings: value,
        }
    }

    /// The corners of the axis-aligned square from (x0, y0) to (x1, y1), at z = 0.
    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> [ClipVertex<f64>; 4] {
        [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| at(x, y, 0.0, 0.0))
    }

    fn covered(frame: &[Option<Fragment<f64>>]) -> usize {
        frame.iter().filter(|f| f.is_some()).count()
    }

    #[test]
    fn pixel_aligned_square_covers_exactly_its_pixels() {
        // Edges on pixel boundaries: no centre is on an edge.
        let v = square(2.0, 3.0, 7.0, 9.0);
        let frame = rasterize(W, H, &v, &[0, 1, 2, 0, 2, 3]);
        assert_eq!(covered(&frame), 5 * 6);
        assert_covers_exactly(&frame, 2..7, 3..9);
    }

    /// The pixels covered are exactly those of columns `xs` and rows `ys`.
    fn assert_covers_exactly<T>(
        frame: &[Option<T>],
        xs: std::ops::Range<usize>,
        ys: std::ops::Range<usize>,
    ) {
        for y in 0..H as usize {
            for x in 0..W as usize {
                let inside = xs.contains(&x) && ys.contains(&y);
                assert_eq!(frame[y * W as usize + x].is_some(), inside, "({x}, {y})");
            }
        }
    }

    #[test]
    fn square_through_pixel_centres_keeps_top_and_left_edges_only() {
        // Edges through centres: the top row and left column are in, the bottom row
        // and right column are out.
        let v = square(2.5, 3.5, 6.5, 8.5);
        for idx in [
            [0u32, 1, 2, 0, 2, 3],
            [0, 2, 1, 0, 3, 2],
            [1, 3, 0, 1, 2, 3],
        ] {
            let frame = rasterize(W, H, &v, &idx);
            assert_covers_exactly(&frame, 2..6, 3..8);
        }
    }

    #[test]
    fn triangles_sharing_an_edge_cover_each_pixel_once() {
        // A fan of thin triangles around a centre pixel: every shared edge passes
        // through or near pixel centres. Count coverage per pixel by rasterising each
        // triangle alone.
        let centre = (10.0, 10.0);
        let ring: Vec<(f64, f64)> = (0..12)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 12.0;
                (centre.0 + 5.0 * a.cos(), centre.1 + 5.0 * a.sin())
            })
            .collect();
        let mut verts = vec![at(centre.0, centre.1, 0.0, 0.0)];
        verts.extend(ring.iter().map(|&(x, y)| at(x, y, 0.0, 0.0)));
        // Plus two triangles sharing an exactly diagonal edge through centres.
        let base = verts.len() as u32;
        verts.extend([
            at(0.5, 0.5, 0.0, 0.0),
            at(4.5, 0.5, 0.0, 0.0),
            at(4.5, 4.5, 0.0, 0.0),
            at(0.5, 4.5, 0.0, 0.0),
        ]);
        let mut tris: Vec<[u32; 3]> = (0..12u32).map(|i| [0, 1 + i, 1 + (i + 1) % 12]).collect();
        tris.push([base, base + 1, base + 2]);
        tris.push([base, base + 2, base + 3]);
        let mut count = vec![0u32; (W * H) as usize];
        for t in &tris {
            let frame = rasterize(W, H, &verts, t);
            for (c, f) in count.iter_mut().zip(&frame) {
                *c += f.is_some() as u32;
            }
        }
        assert!(count.iter().all(|&c| c <= 1), "a pixel was covered twice");
        // The union is the same as rasterising everything at once, and each pixel
        // centre strictly inside the 12-gon or the square is covered.
        let all: Vec<u32> = tris.iter().flatten().copied().collect();
        let frame = rasterize(W, H, &verts, &all);
        assert_eq!(covered(&frame), count.iter().sum::<u32>() as usize);
        assert!(frame[10 * W as usize + 10].is_some() && frame[2 * W as usize + 2].is_some());
    }

    #[test]
    fn depth_test_keeps_the_nearest_whatever_the_order() {
        let near = [
            at(0.0, 0.0, -0.5, 1.0),
            at(16.0, 0.0, -0.5, 1.0),
            at(0.0, 16.0, -0.5, 1.0),
        ];
        let far = [
            at(0.0, 0.0, 0.5, 2.0),
            at(16.0, 0.0, 0.5, 2.0),
            at(0.0, 16.0, 0.5, 2.0),
        ];
        for verts in [[far, near].concat(), [near, far].concat()] {
            let frame = rasterize(W, H, &verts, &[0, 1, 2, 3, 4, 5]);
            let f = frame[2 * W as usize + 2].expect("covered");
            assert_eq!(f.varyings, 1.0);
            assert!((f.depth - 0.25).abs() < 1e-15);
        }
        // Equal depth: the first triangle drawn wins.
        let twin = [
            at(0.0, 0.0, -0.5, 3.0),
            at(16.0, 0.0, -0.5, 3.0),
            at(0.0, 16.0, -0.5, 3.0),
        ];
        let frame = rasterize(W, H, &[near, twin].concat(), &[0, 1, 2, 3, 4, 5]);
        assert_eq!(frame[2 * W as usize + 2].unwrap().varyings, 1.0);
    }

    #[test]
    fn interpolation_is_perspective_correct() {
        // A quad seen at an angle: the near edge has w = 1, the far edge w = 3. The
        // attribute is 0 at the near edge and 1 at the far edge. On the screen row
        // halfway between the edges the screen-space midpoint would give 0.5; the
        // perspective-correct value is (0.5 / 3) / (0.5 / 1 + 0.5 / 3) = 0.25.
        let v = |x: f64, y: f64, w: f64, value: f64| ClipVertex {
            clip: DVec4::new(x * w, y * w, 0.0, w),
            varyings: value,
        };
        let verts = [
            v(-1.0, -1.0, 1.0, 0.0),
            v(1.0, -1.0, 1.0, 0.0),
            v(1.0, 1.0, 3.0, 1.0),
            v(-1.0, 1.0, 3.0, 1.0),
        ];
        // An odd height puts row 7's centre exactly halfway up the screen.
        let (w, h) = (16u32, 15u32);
        let frame = rasterize(w, h, &verts, &[0, 1, 2, 0, 2, 3]);
        assert_eq!(covered(&frame), (w * h) as usize);
        for y in 0..h as usize {
            // The screen fraction t of the row's centre, from the near edge.
            let t = 1.0 - (y as f64 + 0.5) / h as f64;
            let expected = (t / 3.0) / ((1.0 - t) + t / 3.0);
            for x in 0..w as usize {
                let got = frame[y * w as usize + x].unwrap().varyings;
                assert!(
                    (got - expected).abs() < 1e-12,
                    "row {y}: {got} vs {expected}"
                );
            }
        }
        let mid = frame[7 * w as usize + 3].unwrap().varyings;
        assert!(
            (mid - 0.25).abs() < 1e-12,
            "screen midpoint carries {mid}, not 0.5"
        );
    }

    #[test]
    fn near_plane_clipping_keeps_the_visible_part() {
        // A triangle reaching behind the camera (w <= 0) is clipped, not dropped.
        let verts = [
            ClipVertex {
                clip: DVec4::new(-1.0, -1.0, 0.0, 1.0),
                varyings: 0.0,
            },
            ClipVertex {
                clip: DVec4::new(1.0, -1.0, 0.0, 1.0),
                varyings: 0.0,
            },
            ClipVertex {
                clip: DVec4::new(0.0, 3.0, -3.0, -1.0),
                varyings: 1.0,
            },
        ];
        let frame = rasterize(W, H, &verts, &[0, 1, 2]);
        // The edges cross the near plane at NDC y = -1/3: the bottom third is drawn.
        for y in 0..H as usize {
            let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / H as f64;
            let row = (0..W as usize)
                .filter(|&x| frame[y * W as usize + x].is_some())
                .count();
            assert_eq!(row > 0, ndc_y < -1.0 / 3.0, "row {y}");
        }
        assert!(frame
            .iter()
            .flatten()
            .all(|f| (0.0..=1.0).contains(&f.depth)));
        assert!(frame.iter().flatten().all(|f| f.varyings.is_finite()));
    }
}
