//! The texture commands of `[test]` and the texture state of GL they build,
//! as `shader_runner` and piglit's texture helpers make it.
//!
//! In: the words of a `texture ...` or `texparameter ...` line; then, while
//! the plan is built, those commands, `uniform int SAMPLER UNIT` and draws.
//! Out: [`TextureCommand`]s; the texels of every texture a file makes
//! ([`TextureData`], each level as piglit fills it) and, per draw and
//! sampler, the texture and state it reads ([`DrawTexture`]). Refuses (as
//! `line N: ...` failures of the file): a unit past 32, a shadow sampler on a
//! colour texture or a colour sampler on a depth texture (GL leaves both
//! undefined). Textures this runner does not make (`texture rgbw 1D`,
//! rectangle textures, a checkerboard level other than 0, ...) are
//! [`super::commands::Command::Unsupported`], a skip.
//!
//! What piglit makes: `texture rgbw UNIT (W, H)` is `piglit_rgbw_texture`
//! (one level; red, green, blue and white quadrants from the bottom left;
//! NEAREST, CLAMP_TO_EDGE); `texture checkerboard UNIT 0 (W, H) (BLACK)
//! (WHITE)` is `piglit_checkerboard_texture` with W/2 x H/2 squares, black at
//! the bottom left (NEAREST, CLAMP_TO_BORDER, border (1, 0, 0, 1));
//! `texture miptree UNIT` is `piglit_miptree_texture` (8x8 down to 1x1, red,
//! green, blue, white; NEAREST_MIPMAP_NEAREST, CLAMP_TO_EDGE); `texture
//! shadow1D|shadow2D UNIT (W[, H])` is `piglit_depth_texture` (depth
//! x / (W - 1) across; NEAREST, CLAMP_TO_EDGE) with compare mode on and
//! GREATER; `piglit_textures` makes the texels. A texture a sampler reads
//! that is missing or incomplete reads (0, 0, 0, 1), as GL's incomplete
//! texture does.

use std::collections::HashMap;

use super::piglit_textures::make;
use crate::gpu::gl_texture::{Level, Texels};

/// Texture units a sampler may name (shader_runner keeps 32).
pub const MAX_UNITS: u32 = 32;

/// The texture targets this runner makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    OneD,
    TwoD,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
}

/// A minification filter: `mipmap` is the filter between levels, `None` for
/// GL_NEAREST and GL_LINEAR.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MinFilter {
    pub filter: Filter,
    pub mipmap: Option<Filter>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
    ClampToBorder,
}

/// GL's comparison functions, `reference OP texel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    Never,
    Less,
    Equal,
    LessOrEqual,
    Greater,
    NotEqual,
    GreaterOrEqual,
    Always,
}

/// GL_DEPTH_TEXTURE_MODE: how a legacy shadow lookup spreads its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthMode {
    Luminance,
    Intensity,
    Alpha,
    Red,
}

/// A texture object's sampling state.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub min: MinFilter,
    pub mag: Filter,
    /// s, t, r.
    pub wrap: [Wrap; 3],
    pub border: [f32; 4],
    pub compare_mode: bool,
    pub compare_func: Compare,
    pub depth_mode: DepthMode,
    pub lod_bias: f32,
    pub base_level: u32,
    pub max_level: u32,
}

impl Default for Params {
    /// GL's defaults for a new texture object.
    fn default() -> Params {
        Params {
            min: MinFilter {
                filter: Filter::Nearest,
                mipmap: Some(Filter::Linear),
            },
            mag: Filter::Linear,
            wrap: [Wrap::Repeat; 3],
            border: [0.0; 4],
            compare_mode: false,
            compare_func: Compare::LessOrEqual,
            depth_mode: DepthMode::Luminance,
            lod_bias: 0.0,
            base_level: 0,
            max_level: 1000,
        }
    }
}

/// What a `texture` command fills its texture with.
#[derive(Debug, Clone, PartialEq)]
pub enum Pattern {
    Rgbw,
    Checkerboard { black: [f32; 4], white: [f32; 4] },
    Miptree,
    Depth,
}

/// One `texparameter TARGET NAME VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub enum TexParam {
    CompareFunc(Compare),
    DepthMode(DepthMode),
    Min(MinFilter),
    Mag(Filter),
    Wrap(usize, Wrap),
    LodBias(f32),
    MaxLevel(u32),
    BaseLevel(u32),
}

/// A texture command of `[test]`.
#[derive(Debug, Clone, PartialEq)]
pub enum TextureCommand {
    Make {
        unit: u32,
        target: Target,
        pattern: Pattern,
        size: (u32, u32),
    },
    Parameter(Target, TexParam),
}

/// The texels of one texture the file makes.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureData {
    pub target: Target,
    pub levels: Vec<Level>,
}

/// What one sampler reads at one draw.
#[derive(Debug, Clone, PartialEq)]
pub enum DrawTexture {
    /// Texture `image` of the plan with its state: levels `first..first + count`.
    Bound {
        image: usize,
        params: Params,
        first: u32,
        count: u32,
    },
    /// No complete texture on the unit: GL reads (0, 0, 0, 1).
    Missing(Target),
}

/// Parses the words after `texture` or `texparameter`; `Ok(None)` for a form
/// this runner does not make.
pub fn parse(
    ws: &[&str],
    int: impl Fn(&str) -> Result<i64, String>,
) -> Result<Option<TextureCommand>, String> {
    let dim = |w: &str| -> Result<u32, String> {
        let v = int(w)?;
        u32::try_from(v)
            .ok()
            .filter(|v| (1..=4096).contains(v))
            .ok_or_else(|| format!("texture size {v} is outside 1..4096"))
    };
    let unit = |w: &str| -> Result<Option<u32>, String> {
        Ok(int(w).ok().and_then(|u| u32::try_from(u).ok()))
    };
    let make = |unit, target, pattern, size| {
        Some(TextureCommand::Make {
            unit,
            target,
            pattern,
            size,
        })
    };
    Ok(match ws {
        ["texparameter", target, name, value, ..] => parameter(target, name, value)?,
        ["texture", "rgbw", u, w, h] => match unit(u)? {
            Some(u) => make(u, Target::TwoD, Pattern::Rgbw, (dim(w)?, dim(h)?)),
            None => None,
        },
        ["texture", "checkerboard", u, "0", w, h, colours @ ..] if colours.len() == 8 => {
            let c = colours
                .iter()
                .map(|w| {
                    w.parse::<f32>()
                        .map_err(|_| format!("`{w}` is not a number"))
                })
                .collect::<Result<Vec<f32>, String>>()?;
            let black = [c[0], c[1], c[2], c[3]];
            let white = [c[4], c[5], c[6], c[7]];
            match unit(u)? {
                Some(u) => make(
                    u,
                    Target::TwoD,
                    Pattern::Checkerboard { black, white },
                    (dim(w)?, dim(h)?),
                ),
                None => None,
            }
        }
        ["texture", "miptree", u] => {
            unit(u)?.and_then(|u| make(u, Target::TwoD, Pattern::Miptree, (8, 8)))
        }
        ["texture", "shadow2D", u, w, h] => match unit(u)? {
            Some(u) => make(u, Target::TwoD, Pattern::Depth, (dim(w)?, dim(h)?)),
            None => None,
        },
        // sscanf("texture shadow1D %d ( %d )") reads the width and stops.
        ["texture", "shadow1D", u, w, ..] => match unit(u)? {
            Some(u) => make(u, Target::OneD, Pattern::Depth, (dim(w)?, 1)),
            None => None,
        },
        _ => None,
    })
}

fn parameter(target: &str, name: &str, value: &str) -> Result<Option<TextureCommand>, String> {
    let target = match target {
        "1D" => Target::OneD,
        "2D" => Target::TwoD,
        _ => return Ok(None),
    };
    let bad = || format!("texparameter {name}: `{value}` is not a value piglit knows");
    let filter = |v: &str| match v {
        "nearest" => Some(Filter::Nearest),
        "linear" => Some(Filter::Linear),
        _ => None,
    };
    let p = match name {
        "compare_func" => TexParam::CompareFunc(match value {
            "never" => Compare::Never,
            "less" => Compare::Less,
            "equal" => Compare::Equal,
            "lequal" => Compare::LessOrEqual,
            "greater" => Compare::Greater,
            "notequal" => Compare::NotEqual,
            "gequal" => Compare::GreaterOrEqual,
            "always" => Compare::Always,
            _ => return Err(bad()),
        }),
        "depth_mode" => TexParam::DepthMode(match value {
            "luminance" => DepthMode::Luminance,
            "intensity" => DepthMode::Intensity,
            "alpha" => DepthMode::Alpha,
            "red" => DepthMode::Red,
            _ => return Err(bad()),
        }),
        "min" => {
            let (f, m) = value.split_once("_mipmap_").unwrap_or((value, ""));
            let mipmap = if m.is_empty() {
                None
            } else {
                Some(filter(m).ok_or_else(bad)?)
            };
            TexParam::Min(MinFilter {
                filter: filter(f).ok_or_else(bad)?,
                mipmap,
            })
        }
        "mag" => TexParam::Mag(filter(value).ok_or_else(bad)?),
        "wrap_s" | "wrap_t" | "wrap_r" => {
            let axis = ["wrap_s", "wrap_t", "wrap_r"]
                .iter()
                .position(|n| *n == name)
                .unwrap_or(0);
            TexParam::Wrap(
                axis,
                match value {
                    "repeat" => Wrap::Repeat,
                    "clamp_to_edge" => Wrap::ClampToEdge,
                    "clamp_to_border" => Wrap::ClampToBorder,
                    _ => return Err(bad()),
                },
            )
        }
        "lod_bias" => TexParam::LodBias(value.parse().map_err(|_| bad())?),
        "max_level" => TexParam::MaxLevel(value.parse().map_err(|_| bad())?),
        "base_level" => TexParam::BaseLevel(value.parse().map_err(|_| bad())?),
        _ => return Ok(None),
    };
    Ok(Some(TextureCommand::Parameter(target, p)))
}

/// A sampler type's target and whether it compares; `None` for the types
/// this runner has no textures for.
pub fn sampler_target(kind: &str) -> Option<(Target, bool)> {
    Some(match kind {
        "sampler1D" => (Target::OneD, false),
        "sampler2D" => (Target::TwoD, false),
        "sampler1DShadow" => (Target::OneD, true),
        "sampler2DShadow" => (Target::TwoD, true),
        _ => return None,
    })
}

/// A texture object: its texels (an index into [`TextureState::data`]) and state.
#[derive(Debug, Clone)]
struct Object {
    image: usize,
    params: Params,
}

/// GL's texture units, objects and sampler uniforms while the plan is built.
#[derive(Debug, Default)]
pub struct TextureState {
    active: u32,
    bound: HashMap<(u32, Target), usize>,
    objects: Vec<Object>,
    units: HashMap<String, u32>,
    /// Every texture made, in order.
    pub data: Vec<TextureData>,
}

impl TextureState {
    /// `uniform int NAME UNIT` on a sampler.
    pub fn set_unit(&mut self, name: &str, unit: i64) -> Result<(), String> {
        let u = u32::try_from(unit)
            .ok()
            .filter(|u| *u < MAX_UNITS)
            .ok_or_else(|| format!("texture unit {unit} is outside 0..{MAX_UNITS}"))?;
        self.units.insert(name.to_string(), u);
        Ok(())
    }

    pub fn apply(&mut self, c: &TextureCommand) -> Result<(), String> {
        match c {
            TextureCommand::Make {
                unit,
                target,
                pattern,
                size,
            } => {
                if *unit >= MAX_UNITS {
                    return Err(format!("texture unit {unit} is outside 0..{MAX_UNITS}"));
                }
                let (levels, params) = make(pattern, *size);
                self.data.push(TextureData {
                    target: *target,
                    levels,
                });
                self.objects.push(Object {
                    image: self.data.len() - 1,
                    params,
                });
                self.active = *unit;
                self.bound.insert((*unit, *target), self.objects.len() - 1);
            }
            TextureCommand::Parameter(target, p) => {
                // No texture bound: GL changes texture object 0, which samples
                // as incomplete either way.
                let Some(&o) = self.bound.get(&(self.active, *target)) else {
                    return Ok(());
                };
                let params = &mut self.objects[o].params;
                match p {
                    TexParam::CompareFunc(f) => params.compare_func = *f,
                    TexParam::DepthMode(m) => params.depth_mode = *m,
                    TexParam::Min(m) => params.min = *m,
                    TexParam::Mag(m) => params.mag = *m,
                    TexParam::Wrap(axis, w) => params.wrap[*axis] = *w,
                    TexParam::LodBias(b) => params.lod_bias = *b,
                    TexParam::MaxLevel(l) => params.max_level = *l,
                    TexParam::BaseLevel(l) => params.base_level = *l,
                }
            }
        }
        Ok(())
    }

    /// GL's depth texture mode of the texture the sampler `name` of type
    /// `kind` reads now, as the adapter's depth-mode member carries it
    /// (0 luminance, 1 intensity, 2 alpha, 3 red).
    pub fn depth_mode(&self, name: &str, kind: &str) -> Option<i32> {
        let (target, _) = sampler_target(kind)?;
        let unit = self.units.get(name).copied().unwrap_or(0);
        let o = &self.objects[*self.bound.get(&(unit, target))?];
        Some(match o.params.depth_mode {
            DepthMode::Luminance => 0,
            DepthMode::Intensity => 1,
            DepthMode::Alpha => 2,
            DepthMode::Red => 3,
        })
    }

    /// What the sampler `name` of type `kind` reads now.
    pub fn for_draw(&self, name: &str, kind: &str) -> Result<DrawTexture, String> {
        let (target, shadow) =
            sampler_target(kind).ok_or_else(|| format!("`{kind}` textures are not supported"))?;
        let unit = self.units.get(name).copied().unwrap_or(0);
        let missing = || {
            if shadow {
                Err(format!(
                    "sampler `{name}` ({kind}) has no complete depth texture on unit {unit}"
                ))
            } else {
                Ok(DrawTexture::Missing(target))
            }
        };
        let Some(o) = self.bound.get(&(unit, target)).map(|&o| &self.objects[o]) else {
            return missing();
        };
        let data = &self.data[o.image];
        let depth = matches!(data.levels[0].texels, Texels::Depth(_));
        if depth != shadow || (shadow && !o.params.compare_mode) {
            return Err(format!(
                "sampler `{name}` ({kind}) reads a {} texture on unit {unit}: GL leaves the result undefined",
                if depth { "depth" } else { "colour" }
            ));
        }
        match complete_levels(data, &o.params) {
            Some((first, count)) => Ok(DrawTexture::Bound {
                image: o.image,
                params: o.params.clone(),
                first,
                count,
            }),
            None => missing(),
        }
    }
}

/// The levels a complete texture samples (`first`, `count`), or `None` when
/// GL would call it incomplete.
fn complete_levels(data: &TextureData, p: &Params) -> Option<(u32, u32)> {
    let have = data.levels.len() as u32;
    let base = p.base_level;
    if base >= have || base > p.max_level {
        return None;
    }
    if p.min.mipmap.is_none() {
        return Some((base, 1));
    }
    let b = &data.levels[base as usize];
    let chain = 32 - b.width.max(b.height).leading_zeros();
    let last = (base + chain - 1).min(p.max_level);
    (last < have).then_some((base, last - base + 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader_test::commands::integer;

    fn cmd(line: &str) -> Option<TextureCommand> {
        let ws: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || "(),".contains(c))
            .filter(|w| !w.is_empty())
            .collect();
        parse(&ws, integer).unwrap()
    }

    #[test]
    fn commands_parse_as_shader_runner_reads_them() {
        assert_eq!(
            cmd("texture rgbw 1 (8, 4)"),
            Some(TextureCommand::Make {
                unit: 1,
                target: Target::TwoD,
                pattern: Pattern::Rgbw,
                size: (8, 4)
            })
        );
        assert!(cmd("texture rgbw 1D 0").is_none());
        assert!(cmd("texture checkerboard 0 1 (8, 8) (0 0 0 0) (1 1 1 1)").is_none());
        assert!(matches!(
            cmd("texture shadow1D 0 (32)"),
            Some(TextureCommand::Make {
                size: (32, 1),
                target: Target::OneD,
                ..
            })
        ));
        assert_eq!(
            cmd("texparameter 2D min nearest_mipmap_linear"),
            Some(TextureCommand::Parameter(
                Target::TwoD,
                TexParam::Min(MinFilter {
                    filter: Filter::Nearest,
                    mipmap: Some(Filter::Linear)
                })
            ))
        );
        assert!(parse(
            &["texparameter", "2D", "compare_func", "sometimes"],
            integer
        )
        .is_err());
    }

    #[test]
    fn units_parameters_and_completeness() {
        let mut st = TextureState::default();
        assert_eq!(
            st.for_draw("s", "sampler2D").unwrap(),
            DrawTexture::Missing(Target::TwoD)
        );
        st.apply(&cmd("texture rgbw 1 (8, 8)").unwrap()).unwrap();
        assert_eq!(
            st.for_draw("s", "sampler2D").unwrap(),
            DrawTexture::Missing(Target::TwoD)
        );
        st.set_unit("s", 1).unwrap();
        assert!(matches!(
            st.for_draw("s", "sampler2D").unwrap(),
            DrawTexture::Bound { image: 0, .. }
        ));
        // One level with a mipmapped filter: incomplete.
        st.apply(&cmd("texparameter 2D min nearest_mipmap_nearest").unwrap())
            .unwrap();
        assert_eq!(
            st.for_draw("s", "sampler2D").unwrap(),
            DrawTexture::Missing(Target::TwoD)
        );
        st.apply(&cmd("texture miptree 1").unwrap()).unwrap();
        st.apply(&cmd("texparameter 2D base_level 1").unwrap())
            .unwrap();
        assert!(matches!(
            st.for_draw("s", "sampler2D").unwrap(),
            DrawTexture::Bound {
                first: 1,
                count: 3,
                ..
            }
        ));
        assert!(st.for_draw("s", "sampler2DShadow").is_err());
        assert!(st.set_unit("s", 32).is_err());
    }
}
