//! Per problem: which effects a scene uses, and the vertex and fragment stages that
//! evaluate exactly those.
//!
//! In: the problem, its user parameters and the frame's matrices. Out: a
//! [`Program`] whose `vertex` and `fragment` stages mirror the reference GLSL pair
//! (docs/lighting-math.md) in f64, and counts of every effect evaluation. A program
//! evaluates only the effects in its [`EffectSet`]: the set is fixed when the
//! program is made, and every effect call is counted, so a test can show that a
//! D-only Cook-Torrance never computes F or G and that a torus without normal map
//! never samples one.
//!
//! Choices where the GLSL leaves room, matched to the reference shaders:
//! - Per-pixel problems pass the camera-space position P and normal N from the
//!   vertex stage; the fragment stage renormalises N and forms L = normalize(Lc - P)
//!   and V = normalize(-P) from the interpolated P (the shaders interpolate Lc - P
//!   itself: the same, as it is affine in P).
//! - The uv-torus vertex stage evaluates the analytic torus at the vertex's
//!   `in_parameter` (p, T, B, N), normalises T, B, N in object space, takes them to
//!   camera space with NormalMatrix and normalises again; the fragment stage
//!   normalises the interpolated frame once more and forms the normal-map coordinate
//!   from the interpolated (u, v) (the same as interpolating it: it is linear).
//! - Aniso's fragment stage takes the brushing direction from the interpolated
//!   object-space position.

use super::effects::{self, TorusFrame};
use super::raster::{ClipVertex, Varying};
use super::{CtTerms, Params, Problem};
use crate::framework_values::FrameInputs;
use crate::model::Vertex;
use crate::normal_map::NormalMap;
use glam::{DMat3, DMat4, DVec2, DVec3, DVec4};
use std::f64::consts::PI;
use std::fmt;

/// One shading piece a problem can use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Effect {
    /// The object colour as it is (Simple).
    Unlit,
    Ambient,
    Lambert,
    HalfLife,
    PhongSpecular,
    BlinnPhongSpecular,
    /// The lighting evaluated per vertex and interpolated (Gouraud).
    PerVertex,
    /// The lighting evaluated per fragment from interpolated vectors.
    PerPixel,
    ToonDiffuse,
    ToonSpecular,
    Silhouette,
    /// Positions and tangent frame from the analytic uv-torus.
    UvTorus,
    NormalMap,
    /// The spherical brushing direction T of the anisotropic model.
    Brushing,
    /// Heidrich-Seidel diffuse and specular, self-shadowed by max(N.L, 0).
    HeidrichSeidel,
    BeckmannD,
    SchlickF,
    GeometryG,
}

impl Effect {
    pub const ALL: [Effect; 18] = [
        Effect::Unlit,
        Effect::Ambient,
        Effect::Lambert,
        Effect::HalfLife,
        Effect::PhongSpecular,
        Effect::BlinnPhongSpecular,
        Effect::PerVertex,
        Effect::PerPixel,
        Effect::ToonDiffuse,
        Effect::ToonSpecular,
        Effect::Silhouette,
        Effect::UvTorus,
        Effect::NormalMap,
        Effect::Brushing,
        Effect::HeidrichSeidel,
        Effect::BeckmannD,
        Effect::SchlickF,
        Effect::GeometryG,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Effect::Unlit => "unlit colour",
            Effect::Ambient => "ambient",
            Effect::Lambert => "Lambert diffuse",
            Effect::HalfLife => "Half-Life diffuse",
            Effect::PhongSpecular => "Phong specular",
            Effect::BlinnPhongSpecular => "Blinn-Phong specular",
            Effect::PerVertex => "per-vertex evaluation (Gouraud)",
            Effect::PerPixel => "per-pixel evaluation",
            Effect::ToonDiffuse => "toon diffuse levels",
            Effect::ToonSpecular => "toon specular levels",
            Effect::Silhouette => "silhouette outline",
            Effect::UvTorus => "analytic uv-torus frame",
            Effect::NormalMap => "normal-map sampling",
            Effect::Brushing => "spherical brushing direction",
            Effect::HeidrichSeidel => "Heidrich-Seidel anisotropy",
            Effect::BeckmannD => "Beckmann D",
            Effect::SchlickF => "Schlick F",
            Effect::GeometryG => "geometry term G",
        }
    }

    fn bit(self) -> u32 {
        1 << self as u32
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of effects.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EffectSet(u32);

impl EffectSet {
    pub fn of(effects: &[Effect]) -> EffectSet {
        EffectSet(effects.iter().fold(0, |acc, e| acc | e.bit()))
    }

    pub fn contains(self, e: Effect) -> bool {
        self.0 & e.bit() != 0
    }

    pub fn iter(self) -> impl Iterator<Item = Effect> {
        Effect::ALL.into_iter().filter(move |e| self.contains(*e))
    }

    /// The effects a problem with these parameters uses.
    pub fn for_problem(problem: Problem, params: &Params) -> EffectSet {
        use Effect::*;
        let mut v = match problem {
            Problem::Simple => vec![Unlit],
            Problem::Halflife => vec![HalfLife, PerPixel],
            Problem::PhongA => vec![Ambient, Lambert, PhongSpecular, PerVertex],
            Problem::PhongB => vec![Ambient, Lambert, PhongSpecular, PerPixel],
            Problem::BlinnPhong => vec![Ambient, Lambert, BlinnPhongSpecular, PerPixel],
            Problem::Toon => vec![Ambient, ToonDiffuse, ToonSpecular, PerPixel],
            Problem::Uv => vec![UvTorus, Ambient, Lambert, PhongSpecular, PerPixel],
            Problem::Aniso => vec![Ambient, Brushing, HeidrichSeidel, PerPixel],
            Problem::CookTorrance => {
                let mut v = vec![Ambient, Lambert, PerPixel];
                v.extend_from_slice(match params.ct_terms {
                    CtTerms::Full => &[BeckmannD, SchlickF, GeometryG][..],
                    CtTerms::DOnly => &[BeckmannD],
                    CtTerms::FOnly => &[SchlickF],
                });
                v
            }
        };
        if problem == Problem::Toon && params.silhouette > -1.0 {
            v.push(Silhouette);
        }
        if problem == Problem::Uv && params.use_normal_map {
            v.push(NormalMap);
        }
        EffectSet::of(&v)
    }
}

/// How many times each effect was evaluated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EffectCounts([u64; Effect::ALL.len()]);

impl EffectCounts {
    pub fn get(&self, e: Effect) -> u64 {
        self.0[e as usize]
    }

    fn add(&mut self, e: Effect) {
        self.0[e as usize] += 1;
    }

    pub fn merge(mut self, other: EffectCounts) -> EffectCounts {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
        self
    }

    /// The effects evaluated at least once.
    pub fn evaluated(&self) -> EffectSet {
        EffectSet(
            Effect::ALL
                .iter()
                .filter(|e| self.get(**e) > 0)
                .fold(0, |acc, e| acc | e.bit()),
        )
    }
}

/// What the vertex stage hands the fragment stage, all interpolated.
#[derive(Debug, Clone, Copy, Default)]
pub struct Varyings {
    /// Camera-space position P.
    pub position: DVec3,
    /// Camera-space normal (Nn on the torus).
    pub normal: DVec3,
    /// Object colour, or the lit colour when evaluated per vertex.
    pub color: DVec3,
    pub tangent: DVec3,
    pub bitangent: DVec3,
    pub object_position: DVec3,
    /// The torus parameter (u, v).
    pub uv: DVec2,
}

impl Varying for Varyings {
    fn weighted(a: &Self, b: &Self, c: &Self, w: [f64; 3]) -> Self {
        let v3 = |f: fn(&Varyings) -> DVec3| f(a) * w[0] + f(b) * w[1] + f(c) * w[2];
        Varyings {
            position: v3(|x| x.position),
            normal: v3(|x| x.normal),
            color: v3(|x| x.color),
            tangent: v3(|x| x.tangent),
            bitangent: v3(|x| x.bitangent),
            object_position: v3(|x| x.object_position),
            uv: a.uv * w[0] + b.uv * w[1] + c.uv * w[2],
        }
    }
}

/// The matrices and light of one frame, in f64.
#[derive(Debug, Clone, Copy)]
pub struct FrameConsts {
    pub model_view: DMat4,
    pub model_view_projection: DMat4,
    pub normal_matrix: DMat3,
    /// Lc = (View * vec4(light_position, 1)).xyz.
    pub light: DVec3,
}

impl FrameConsts {
    pub fn of(frame: &FrameInputs) -> FrameConsts {
        FrameConsts {
            model_view: frame.model_view(),
            model_view_projection: frame.model_view_projection(),
            normal_matrix: frame.normal_matrix(),
            light: frame.view().transform_point3(frame.light.position()),
        }
    }

    /// The geometric half of the vertex stage: camera-space position, unit
    /// normal (from the analytic frame on the uv-torus, with its tangent and
    /// bitangent) and the torus parameter, with `color` as the object colour.
    /// The grader's geometry and [`Program::vertex`] share it.
    pub fn vertex(&self, v: &Vertex, uv_torus: bool, color: DVec3) -> ClipVertex<Varyings> {
        let nm = self.normal_matrix;
        let mut out = Varyings {
            color,
            uv: DVec2::new(v.in_parameter[0] as f64, v.in_parameter[1] as f64),
            ..Varyings::default()
        };
        let object_position = if uv_torus {
            let TorusFrame {
                position,
                tangent,
                bitangent,
                normal,
            } = effects::torus_frame(out.uv.x, out.uv.y);
            out.tangent = effects::normalize(nm * effects::normalize(tangent));
            out.bitangent = effects::normalize(nm * effects::normalize(bitangent));
            out.normal = effects::normalize(nm * effects::normalize(normal));
            position
        } else {
            let n = DVec3::from_array(v.normal.map(f64::from));
            out.normal = effects::normalize(nm * n);
            DVec3::from_array(v.position.map(f64::from))
        };
        out.object_position = object_position;
        out.position = self.model_view.transform_point3(object_position);
        ClipVertex {
            clip: self.model_view_projection * DVec4::from((object_position, 1.0)),
            varyings: out,
        }
    }
}

/// A fragment's colour and its distance from the nearest discontinuity of the
/// model (toon levels, silhouette, specular gates), in the units of the variable
/// compared (a cosine or the specular intensity); infinite when there is none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaded {
    pub rgb: DVec3,
    pub margin: f64,
}

/// The floor on V.N * N.L in Cook-Torrance's denominators (fsCookTorrance).
pub const VN_NL_FLOOR: f64 = 1e-12;

/// A problem's two stages with its parameters and frame.
pub struct Program<'a> {
    problem: Problem,
    effects: EffectSet,
    params: Params,
    frame: FrameConsts,
    normal_map: Option<&'a NormalMap>,
}

impl<'a> Program<'a> {
    /// The caller checks that a normal map is given when the effects include one.
    pub fn new(
        problem: Problem,
        params: Params,
        frame: &FrameInputs,
        normal_map: Option<&'a NormalMap>,
    ) -> Program<'a> {
        let effects = EffectSet::for_problem(problem, &params);
        Program {
            problem,
            effects,
            params,
            frame: FrameConsts::of(frame),
            normal_map,
        }
    }

    pub fn effects(&self) -> EffectSet {
        self.effects
    }

    fn uses(&self, e: Effect) -> bool {
        self.effects.contains(e)
    }

    /// The object colour C before lighting.
    fn object_color(&self, v: &Vertex) -> DVec3 {
        match self.problem {
            Problem::Toon => self.params.toon_color,
            Problem::Uv => self.params.base_color,
            _ => DVec3::from_array(v.color.map(f64::from)),
        }
    }

    /// The vertex stage.
    pub fn vertex(&self, v: &Vertex, counts: &mut EffectCounts) -> ClipVertex<Varyings> {
        let uv_torus = self.uses(Effect::UvTorus);
        if uv_torus {
            counts.add(Effect::UvTorus);
        }
        let mut out = self.frame.vertex(v, uv_torus, self.object_color(v));
        if self.uses(Effect::PerVertex) {
            counts.add(Effect::PerVertex);
            let p = out.varyings.position;
            let l = effects::normalize(self.frame.light - p);
            let view = effects::normalize(-p);
            let mut margin = f64::INFINITY;
            let (n, c) = (out.varyings.normal, out.varyings.color);
            out.varyings.color = self.shade(n, l, view, c, None, counts, &mut margin);
        }
        out
    }

    /// The fragment stage: the colour of one fragment, unclamped.
    pub fn fragment(&self, f: &Varyings, counts: &mut EffectCounts) -> DVec3 {
        self.fragment_with_margin(f, counts).rgb
    }

    /// The fragment stage, with how near the fragment is to a discontinuity.
    pub fn fragment_with_margin(&self, f: &Varyings, counts: &mut EffectCounts) -> Shaded {
        let unlit = Shaded {
            rgb: f.color,
            margin: f64::INFINITY,
        };
        if self.uses(Effect::Unlit) {
            counts.add(Effect::Unlit);
            return unlit;
        }
        if !self.uses(Effect::PerPixel) {
            // Gouraud: the colour lit per vertex, interpolated, is the answer; its
            // decisions were taken at the vertices and interpolate continuously.
            return unlit;
        }
        counts.add(Effect::PerPixel);
        let mut n = effects::normalize(f.normal);
        let l = effects::normalize(self.frame.light - f.position);
        let v = effects::normalize(-f.position);
        if self.uses(Effect::NormalMap) {
            counts.add(Effect::NormalMap);
            let map = self
                .normal_map
                .expect("render() checks that a normal-map scene has a map");
            let texel = effects::sample_bilinear_repeat(map, effects::torus_texcoord(f.uv));
            let t = effects::normalize(f.tangent);
            let b = effects::normalize(f.bitangent);
            n = effects::tangent_to_frame(effects::decode_normal(texel), t, b, n);
        }
        let fibre = if self.uses(Effect::Brushing) {
            counts.add(Effect::Brushing);
            let t = effects::brushing_direction(f.object_position);
            Some(effects::normalize(self.frame.normal_matrix * t))
        } else {
            None
        };
        let mut margin = f64::INFINITY;
        let rgb = self.shade(n, l, v, f.color, fibre, counts, &mut margin);
        Shaded { rgb, margin }
    }

    /// The lighting sum C * (ambient + diffuse) + specular of the named effects,
    /// then the silhouette. `margin` is lowered to the distance of every
    /// discontinuous decision's variable from its threshold.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        n: DVec3,
        l: DVec3,
        v: DVec3,
        c: DVec3,
        fibre: Option<DVec3>,
        counts: &mut EffectCounts,
        margin: &mut f64,
    ) -> DVec3 {
        let p = &self.params;
        let nl = n.dot(l);
        let mut near = |x: f64, threshold: f64| *margin = margin.min((x - threshold).abs());
        // The specular gates (N.L > 0) cut a lobe that would be visible there.
        let visible = 1e-4;
        if self.uses(Effect::PhongSpecular) || self.uses(Effect::ToonSpecular) {
            let ungated = effects::reflect(-l, n).dot(v).max(0.0).powf(p.shininess);
            if p.ks * ungated > visible || (self.uses(Effect::ToonSpecular) && ungated > 0.5) {
                near(nl, 0.0);
            }
        }
        if self.uses(Effect::BlinnPhongSpecular) {
            let ungated = n.dot(effects::normalize(l + v)).max(0.0).powf(p.shininess);
            if p.ks * ungated > visible {
                near(nl, 0.0);
            }
        }
        if self.uses(Effect::ToonDiffuse) {
            near(nl.max(0.0), 0.33);
            near(nl.max(0.0), 0.66);
        }
        if self.uses(Effect::ToonSpecular) {
            near(effects::phong_specular(n, l, v, p.shininess), 0.5);
        }
        if self.uses(Effect::Silhouette) {
            near(v.dot(n), p.silhouette);
        }
        if self.uses(Effect::BeckmannD) || self.uses(Effect::SchlickF) {
            near(nl, 0.0);
            near(v.dot(n), 0.0);
        }
        let mut factor = 0.0;
        let mut spec = DVec3::ZERO;
        let mut count = |e: Effect| {
            let used = self.uses(e);
            if used {
                counts.add(e);
            }
            used
        };
        if count(Effect::Ambient) {
            factor += p.ka;
        }
        if count(Effect::HalfLife) {
            factor += effects::half_life(n, l);
        }
        if count(Effect::Lambert) {
            factor += p.kd * effects::lambert(n, l);
        }
        if count(Effect::ToonDiffuse) {
            factor += p.kd * effects::toon_diffuse_level(effects::lambert(n, l));
        }
        if count(Effect::PhongSpecular) {
            spec += DVec3::splat(p.ks * effects::phong_specular(n, l, v, p.shininess));
        }
        if count(Effect::BlinnPhongSpecular) {
            spec += DVec3::splat(p.ks * effects::blinn_phong_specular(n, l, v, p.shininess));
        }
        if count(Effect::ToonSpecular) {
            let s = effects::phong_specular(n, l, v, p.shininess);
            spec += DVec3::splat(p.ks * effects::toon_specular_level(s));
        }
        if let Some(t) = fibre.filter(|_| count(Effect::HeidrichSeidel)) {
            let (diff, hs) = effects::heidrich_seidel(l, v, t);
            let s = effects::lambert(n, l);
            factor += p.kd * diff * s;
            spec += DVec3::splat(p.ks * hs.powf(p.shininess) * s);
        }
        let (d, f, g) = (
            self.uses(Effect::BeckmannD),
            self.uses(Effect::SchlickF),
            self.uses(Effect::GeometryG),
        );
        if d || f || g {
            spec += p.ks * self.cook_torrance(n, l, v, counts);
        }
        let rgb = c * factor + spec;
        if self.uses(Effect::Silhouette) {
            counts.add(Effect::Silhouette);
            if effects::is_silhouette(v, n, p.silhouette) {
                return DVec3::ZERO;
            }
        }
        rgb
    }

    /// Cook-Torrance's specular I * N.L, zero unless N.L > 0 and V.N > 0; only the
    /// terms named by `ct_terms` are computed.
    fn cook_torrance(&self, n: DVec3, l: DVec3, v: DVec3, counts: &mut EffectCounts) -> DVec3 {
        let nl = n.dot(l);
        let vn = v.dot(n);
        if !(nl > 0.0 && vn > 0.0) {
            return DVec3::ZERO;
        }
        let h = effects::normalize(l + v);
        let nh = n.dot(h);
        let p = &self.params;
        // fsCookTorrance's floor on the denominators' product: at the silhouette
        // both cosines can round to 0 together.
        let vn_nl = (vn * nl).max(VN_NL_FLOOR);
        let i = match p.ct_terms {
            CtTerms::Full => {
                counts.add(Effect::BeckmannD);
                counts.add(Effect::SchlickF);
                counts.add(Effect::GeometryG);
                let vh = v.dot(h);
                effects::beckmann_d(nh, p.m)
                    * effects::schlick_f(p.rho0, vn)
                    * effects::geometry_g(nh, vn, nl, vh)
                    / (PI * vn_nl)
            }
            CtTerms::DOnly => {
                counts.add(Effect::BeckmannD);
                DVec3::splat(effects::beckmann_d(nh, p.m) / (4.0 * vn_nl))
            }
            CtTerms::FOnly => {
                counts.add(Effect::SchlickF);
                effects::schlick_f(p.rho0, vn) / (PI * vn_nl)
            }
        };
        i * nl
    }
}
