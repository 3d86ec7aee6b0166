//! One `[test]` line -> [`Command`].
//!
//! In: a line without its comment. Out: the command with its numbers parsed
//! as `shader_runner` parses them (commas and parentheses are separators;
//! integers in decimal, `0x` hex or leading-zero octal, as `strtol` with base
//! 0; a float written `0x...` is the bits of an IEEE single, as piglit writes
//! exact values). Refuses: a known command with the wrong count of numbers or
//! a number that does not parse. A command this runner does not run is
//! [`Command::Unsupported`], which makes the file a skip.

use super::textures::{self, TextureCommand};

/// Where a probe looks.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// Every pixel.
    All,
    /// One pixel, in GL window coordinates (origin at the bottom left).
    Pixel(i64, i64),
    /// `relative probe`: fractions of the framebuffer's width and height.
    Relative(f64, f64),
    /// `probe rect`: x, y, width, height in window coordinates.
    Rect([i64; 4]),
}

/// A `probe` command.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub region: Region,
    /// 3 (`rgb`) or 4 (`rgba`).
    pub channels: usize,
    pub expected: [f64; 4],
}

/// The scalar kind of a `uniform` command's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueKind {
    Float,
    Int,
    UInt,
}

/// A `uniform TYPE NAME VALUES` command.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformSet {
    /// The type as written (`vec3`, `mat2x3`).
    pub type_name: String,
    pub kind: ValueKind,
    /// Columns and rows: (1, n) for vectors and scalars.
    pub columns: usize,
    pub rows: usize,
    /// The name as `glGetUniformLocation` takes it: `a`, `a[2]`, `s.v`,
    /// `s[1].m[0]`.
    pub name: String,
    /// The values' bits: an f32's, an i32's or a u32's.
    pub bits: Vec<u32>,
}

/// How polygons are rasterised (`glPolygonMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PolygonMode {
    #[default]
    Fill,
    Line,
    Point,
}

/// The primitive mode of `draw arrays`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawMode {
    Points,
    Lines,
    LineStrip,
    LineLoop,
    Triangles,
    TriangleStrip,
    TriangleFan,
    Quads,
    QuadStrip,
    Polygon,
}

/// One command of `[test]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Clear,
    ClearColor([f64; 4]),
    ClearDepth(f64),
    Uniform(UniformSet),
    DrawRect {
        ortho: bool,
        rect: [f64; 4],
    },
    DrawArrays {
        mode: DrawMode,
        first: usize,
        count: usize,
        /// `draw arrays instanced`: how many instances (1 otherwise).
        instances: usize,
    },
    /// `polygon mode GL_FRONT_AND_BACK MODE` (`glPolygonMode`).
    PolygonMode(PolygonMode),
    /// `ortho` (the window in pixels) or `ortho L R B T`.
    Ortho(Option<[f64; 4]>),
    Probe(Probe),
    /// `tolerance R G B A`: the probes' per-channel tolerance from here on.
    Tolerance([f64; 4]),
    LinkError,
    LinkSuccess,
    /// `color R G B A`: GL's current colour (`glColor4f`), what `gl_Color`
    /// reads where no vertex data gives it.
    Color([f64; 4]),
    /// `clip plane N A B C D`: user clip plane N (`glClipPlane`).
    ClipPlane(usize, [f64; 4]),
    /// `enable GL_CLIP_PLANEn` / `disable GL_CLIP_PLANEn`.
    ClipEnable(usize, bool),
    /// `frustum L R B T N F`: the projection `glFrustum` makes.
    Frustum([f64; 6]),
    /// A command that changes nothing this runner draws: `hint ...`.
    NoOp,
    /// `texture ...` and `texparameter ...`.
    Texture(TextureCommand),
    /// `enable GL_PROGRAM_POINT_SIZE`: points take the size the vertex
    /// shader writes (otherwise GL's `glPointSize`, 1).
    ProgramPointSize,
    /// `provoking vertex first|last` (`glProvokingVertex`): which vertex of a
    /// primitive gives its flat values; `last` is GL's default.
    ProvokingVertex {
        last: bool,
    },
    Unsupported(String),
}

/// User clip planes GL guarantees (`GL_MAX_CLIP_PLANES`), which lavapipe's
/// `maxClipDistances` covers.
pub const MAX_CLIP_PLANES: usize = 8;

/// `GL_CLIP_PLANEn` (or `GL_CLIP_DISTANCEn`, its GL 3 name) -> n.
fn clip_cap(name: &str) -> Option<usize> {
    let n = name
        .strip_prefix("GL_CLIP_PLANE")
        .or_else(|| name.strip_prefix("GL_CLIP_DISTANCE"))?;
    n.parse::<usize>().ok().filter(|n| *n < MAX_CLIP_PLANES)
}

/// `enable CAP` / `disable CAP`.
fn enable(cap: &str, on: bool) -> Command {
    match (clip_cap(cap), cap) {
        (Some(n), _) => Command::ClipEnable(n, on),
        (None, "GL_PROGRAM_POINT_SIZE" | "GL_VERTEX_PROGRAM_POINT_SIZE") if on => {
            Command::ProgramPointSize
        }
        _ => Command::Unsupported(format!("{} {cap}", if on { "enable" } else { "disable" })),
    }
}

/// The words of a line, with `(`, `)` and `,` as separators.
fn words(line: &str) -> Vec<&str> {
    line.split(|c: char| c.is_whitespace() || "(),".contains(c))
        .filter(|w| !w.is_empty())
        .collect()
}

fn float(w: &str) -> Result<f64, String> {
    // strtod stops at the first character that is not a number: `2.0;` is 2.
    let w = w.trim_end_matches(';');
    if let Some(hex) = w.strip_prefix("0x").or_else(|| w.strip_prefix("0X")) {
        return u32::from_str_radix(hex, 16)
            .map(|b| f32::from_bits(b) as f64)
            .map_err(|_| format!("`{w}` is not a number"));
    }
    w.parse::<f64>()
        .map_err(|_| format!("`{w}` is not a number"))
}

/// `strtol`/`strtoul` with base 0 (to be wrapped to 32 bits, as piglit stores them).
pub(super) fn integer(w: &str) -> Result<i64, String> {
    let w = w.trim_end_matches(';');
    let (neg, digits) = match w.strip_prefix('-') {
        Some(d) => (true, d),
        None => (false, w.strip_prefix('+').unwrap_or(w)),
    };
    let parsed = if let Some(h) = digits
        .strip_prefix("0x")
        .or_else(|| digits.strip_prefix("0X"))
    {
        i64::from_str_radix(h, 16)
    } else if digits.len() > 1 && digits.starts_with('0') {
        i64::from_str_radix(&digits[1..], 8)
    } else {
        digits.parse::<i64>()
    };
    let v = parsed.map_err(|_| format!("`{w}` is not an integer"))?;
    Ok(if neg { -v } else { v })
}

/// Exactly `N` values, each read by `parse`; `unit` names them in the message.
fn values<T: Copy + Default, const N: usize>(
    ws: &[&str],
    what: &str,
    unit: &str,
    parse: fn(&str) -> Result<T, String>,
) -> Result<[T; N], String> {
    if ws.len() != N {
        return Err(format!("{what} takes {N} {unit}, got {}", ws.len()));
    }
    let mut out = [T::default(); N];
    for (o, w) in out.iter_mut().zip(ws) {
        *o = parse(w)?;
    }
    Ok(out)
}

/// A number that must be finite in f32, as GL stores it: a coordinate, a
/// colour a probe expects, a tolerance. A NaN would make every comparison
/// false (a probe that can never fail), an infinity a rectangle of nothing.
fn finite(w: &str) -> Result<f64, String> {
    let v = float(w)?;
    if (v as f32).is_finite() {
        Ok(v)
    } else {
        Err(format!("`{w}` is not a finite number"))
    }
}

fn floats<const N: usize>(ws: &[&str], what: &str) -> Result<[f64; N], String> {
    values(ws, what, "numbers", finite)
}

fn ints<const N: usize>(ws: &[&str], what: &str) -> Result<[i64; N], String> {
    values(ws, what, "integers", integer)
}

/// Parses one line of `[test]`.
pub fn parse_command(line: &str) -> Result<Command, String> {
    let mut ws = words(line);
    // `probe warn ...`: the same probe; piglit reports its failure as a warning,
    // shader-test as a failure (a wrong picture never passes).
    if ws.len() > 2 && ws[0] == "probe" && ws[1] == "warn" {
        ws.remove(1);
    }
    let c = match ws.as_slice() {
        ["clear"] => Command::Clear,
        ["clear", "color", rest @ ..] => Command::ClearColor(floats(rest, "clear color")?),
        ["clear", "depth", rest @ ..] => Command::ClearDepth(floats::<1>(rest, "clear depth")?[0]),
        ["uniform", ty, name, values @ ..] => match uniform(ty, name, values)? {
            Some(u) => Command::Uniform(u),
            None => Command::Unsupported(format!("uniform {ty} {name}")),
        },
        ["draw", "rect", "ortho", rest @ ..] => Command::DrawRect {
            ortho: true,
            rect: floats(rest, "draw rect ortho")?,
        },
        ["draw", "rect", rest @ ..] if rest.first().is_some_and(|w| float(w).is_ok()) => {
            Command::DrawRect {
                ortho: false,
                rect: floats(rest, "draw rect")?,
            }
        }
        ["draw", "arrays", mode, first, count] => draw_arrays(mode, first, count, "1")?,
        ["draw", "arrays", "instanced", mode, first, count, instances] => {
            draw_arrays(mode, first, count, instances)?
        }
        ["ortho"] => Command::Ortho(None),
        ["ortho", rest @ ..] => Command::Ortho(Some(floats(rest, "ortho")?)),
        ["probe", "all", ch, rest @ ..] => probe(ch, Region::All, rest)?,
        ["probe", "rect", ch, rest @ ..] => {
            let rect = ints(rest.get(..4).unwrap_or(rest), "probe rect")?;
            probe(ch, Region::Rect(rect), &rest[4..])?
        }
        ["probe", ch @ ("rgb" | "rgba"), rest @ ..] => {
            let [x, y] = ints(rest.get(..2).unwrap_or(rest), "probe")?;
            probe(ch, Region::Pixel(x, y), &rest[2..])?
        }
        ["relative", "probe", ch @ ("rgb" | "rgba"), rest @ ..] => {
            let [x, y] = floats(rest.get(..2).unwrap_or(rest), "relative probe")?;
            probe(ch, Region::Relative(x, y), &rest[2..])?
        }
        ["tolerance", rest @ ..] => Command::Tolerance(floats(rest, "tolerance")?),
        ["texture" | "texparameter", ..] => match textures::parse(&ws, integer)? {
            Some(t) => Command::Texture(t),
            None => Command::Unsupported(ws.iter().take(3).copied().collect::<Vec<_>>().join(" ")),
        },
        ["link", "error"] => Command::LinkError,
        ["link", "success"] => Command::LinkSuccess,
        ["color", rest @ ..] => Command::Color(floats(rest, "color")?),
        ["clip", "plane", n, rest @ ..] => {
            let n = usize::try_from(integer(n)?)
                .ok()
                .filter(|n| *n < MAX_CLIP_PLANES)
                .ok_or_else(|| format!("clip plane id {n} out of range"))?;
            Command::ClipPlane(n, floats(rest, "clip plane")?)
        }
        ["enable", cap] => enable(cap, true),
        ["disable", cap] => enable(cap, false),
        ["frustum", rest @ ..] => Command::Frustum(floats(rest, "frustum")?),
        ["hint", ..] => Command::NoOp,
        ["polygon", "mode", face, mode] => polygon_mode(face, mode),
        ["provoking", "vertex", "first"] => Command::ProvokingVertex { last: false },
        ["provoking", "vertex", "last"] => Command::ProvokingVertex { last: true },
        _ => Command::Unsupported(ws.iter().take(2).copied().collect::<Vec<_>>().join(" ")),
    };
    Ok(c)
}

fn probe(channels: &str, region: Region, rest: &[&str]) -> Result<Command, String> {
    let (n, what) = match channels {
        "rgb" => (3, "an rgb probe"),
        "rgba" => (4, "an rgba probe"),
        other => return Ok(Command::Unsupported(format!("probe {other}"))),
    };
    let mut expected = [0.0, 0.0, 0.0, 1.0];
    // shader_runner reads the first n values and ignores the rest (`probe rgb
    // X Y R G B A` is common in piglit).
    if rest.len() < n {
        return Err(format!(
            "{what} takes {n} colour values, got {}",
            rest.len()
        ));
    }
    for (e, w) in expected.iter_mut().zip(rest) {
        *e = finite(w)?;
    }
    Ok(Command::Probe(Probe {
        region,
        channels: n,
        expected,
    }))
}

/// `draw arrays [instanced] MODE FIRST COUNT [INSTANCES]`.
fn draw_arrays(mode: &str, first: &str, count: &str, instances: &str) -> Result<Command, String> {
    let Some(mode) = draw_mode(mode) else {
        return Ok(Command::Unsupported(format!("draw arrays {mode}")));
    };
    let [first, count, instances] = ints(&[first, count, instances], "draw arrays")?;
    let bad = |v: i64| usize::try_from(v).map_err(|_| format!("`{v}` is negative"));
    Ok(Command::DrawArrays {
        mode,
        first: bad(first)?,
        count: bad(count)?,
        instances: bad(instances)?,
    })
}

/// `polygon mode FACE MODE`: Vulkan has one mode for both faces.
fn polygon_mode(face: &str, mode: &str) -> Command {
    let mode = match mode {
        "GL_FILL" => PolygonMode::Fill,
        "GL_LINE" => PolygonMode::Line,
        "GL_POINT" => PolygonMode::Point,
        _ => return Command::Unsupported(format!("polygon mode {face} {mode}")),
    };
    match face {
        "GL_FRONT_AND_BACK" => Command::PolygonMode(mode),
        _ => Command::Unsupported(format!("polygon mode {face}")),
    }
}

fn draw_mode(name: &str) -> Option<DrawMode> {
    Some(match name {
        "GL_POINTS" => DrawMode::Points,
        "GL_LINES" => DrawMode::Lines,
        "GL_LINE_STRIP" => DrawMode::LineStrip,
        "GL_LINE_LOOP" => DrawMode::LineLoop,
        "GL_TRIANGLES" => DrawMode::Triangles,
        "GL_TRIANGLE_STRIP" => DrawMode::TriangleStrip,
        "GL_TRIANGLE_FAN" => DrawMode::TriangleFan,
        "GL_QUADS" => DrawMode::Quads,
        "GL_QUAD_STRIP" => DrawMode::QuadStrip,
        "GL_POLYGON" => DrawMode::Polygon,
        _ => return None,
    })
}

/// The kind, columns and rows of a uniform type name; `None` for types this
/// runner does not set (doubles, 64-bit integers, handles, subroutines).
pub fn uniform_type(name: &str) -> Option<(ValueKind, usize, usize)> {
    let vec = |rest: &str| -> Option<usize> {
        match rest {
            "2" => Some(2),
            "3" => Some(3),
            "4" => Some(4),
            _ => None,
        }
    };
    Some(match name {
        "float" => (ValueKind::Float, 1, 1),
        "int" | "bool" => (ValueKind::Int, 1, 1),
        "uint" => (ValueKind::UInt, 1, 1),
        _ if name.starts_with("vec") => (ValueKind::Float, 1, vec(&name[3..])?),
        _ if name.starts_with("ivec") || name.starts_with("bvec") => {
            (ValueKind::Int, 1, vec(&name[4..])?)
        }
        _ if name.starts_with("uvec") => (ValueKind::UInt, 1, vec(&name[4..])?),
        _ if name.starts_with("mat") => {
            let dims = &name[3..];
            let (c, r) = match dims.split_once('x') {
                Some((c, r)) => (vec(c)?, vec(r)?),
                None => (vec(dims)?, vec(dims)?),
            };
            (ValueKind::Float, c, r)
        }
        _ => return None,
    })
}

/// Whether `name` is one `glGetUniformLocation` can find: identifiers joined
/// by `.`, each with any number of `[N]` indices.
fn uniform_name(name: &str) -> bool {
    name.split('.').all(|part| {
        let (ident, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        let ident_ok = ident.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && ident.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        while let Some(after) = rest.strip_prefix('[') {
            let Some((index, tail)) = after.split_once(']') else {
                return false;
            };
            if index.is_empty() || !index.chars().all(|c| c.is_ascii_digit()) {
                return false;
            }
            rest = tail;
        }
        ident_ok && rest.is_empty()
    })
}

fn uniform(ty: &str, name: &str, values: &[&str]) -> Result<Option<UniformSet>, String> {
    let Some((kind, columns, rows)) = uniform_type(ty) else {
        return Ok(None);
    };
    if !uniform_name(name) {
        return Ok(None);
    }
    let n = columns * rows;
    if values.is_empty() {
        return Err(format!("uniform {ty} {name} has no values"));
    }
    // As shader_runner: missing components read 0, a partial last element of
    // several is dropped.
    let whole = if values.len() < n {
        n
    } else {
        values.len() / n * n
    };
    let bits = values
        .iter()
        .chain(std::iter::repeat(&"0"))
        .take(whole)
        .map(|w| match kind {
            ValueKind::Float => float(w).map(|v| (v as f32).to_bits()),
            ValueKind::Int => integer(w).map(|v| v as i32 as u32),
            ValueKind::UInt => integer(w).map(|v| v as u32),
        })
        .collect::<Result<Vec<u32>, String>>()?;
    Ok(Some(UniformSet {
        type_name: ty.to_string(),
        kind,
        columns,
        rows,
        name: name.to_string(),
        bits,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probes_of_each_kind_parse() {
        let p = |l| match parse_command(l).unwrap() {
            Command::Probe(p) => p,
            other => panic!("{other:?}"),
        };
        assert_eq!(p("probe all rgba 0 1 0 1").region, Region::All);
        // `probe warn` is the same probe (its failure is a failure here).
        assert_eq!(
            format!("{:?}", p("probe warn all rgba 0 1 0 1")),
            format!("{:?}", p("probe all rgba 0 1 0 1"))
        );
        let rect = p("probe rect rgb (0, 0, 4, 4) (0.0, 1.0, 0.0)");
        assert_eq!(
            (rect.region, rect.channels),
            (Region::Rect([0, 0, 4, 4]), 3)
        );
        assert_eq!(rect.expected, [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(p("probe rgba 15 16 1 0 0 1").region, Region::Pixel(15, 16));
        assert_eq!(
            p("relative probe rgb (0.25, 0.75) (1, 0, 0)").region,
            Region::Relative(0.25, 0.75)
        );
        assert!(parse_command("probe rgba 1 2 0 1 0").is_err());
        assert_eq!(p("probe rgb 1 2 0 1 0 1").expected, [0.0, 1.0, 0.0, 1.0]);
        assert!(parse_command("probe rgba 1").is_err());
        assert!(parse_command("probe rect rgb (0, 0, 4)").is_err());
        assert!(parse_command("probe all rgba 0 x 0 1").is_err());
    }

    #[test]
    fn uniforms_keep_the_bits_piglit_writes() {
        let u = |l| match parse_command(l).unwrap() {
            Command::Uniform(u) => u,
            other => panic!("{other:?}"),
        };
        let f = u("uniform float x 0x3f800000");
        assert_eq!(f.bits, [1.0f32.to_bits()]);
        let m = u("uniform mat2x3 m 1 2 3 4 5 6");
        assert_eq!((m.columns, m.rows, m.bits.len()), (2, 3, 6));
        assert_eq!(u("uniform uint a 0xffffffff").bits, [u32::MAX]);
        assert_eq!(u("uniform int a -5").bits, [(-5i32) as u32]);
        assert_eq!(u("uniform int a 010").bits, [8]);
        assert_eq!(u("uniform vec2 arr[3] 1 2").name, "arr[3]");
        assert_eq!(u("uniform vec4 s[1].v[0] 1 2 3 4").name, "s[1].v[0]");
        assert_eq!(u("uniform float s.f 1").name, "s.f");
        assert_eq!(
            parse_command("uniform float s..f 1").unwrap(),
            Command::Unsupported("uniform float s..f".into())
        );
        assert_eq!(
            parse_command("uniform float a[i] 1").unwrap(),
            Command::Unsupported("uniform float a[i]".into())
        );
        assert_eq!(
            u("uniform vec3 v 1 2").bits,
            [1.0f32.to_bits(), 2.0f32.to_bits(), 0]
        );
        assert!(parse_command("uniform vec3 v").is_err());
        assert_eq!(
            parse_command("uniform dvec2 d 1 2").unwrap(),
            Command::Unsupported("uniform dvec2 d".into())
        );
    }

    #[test]
    fn draws_and_unknown_commands() {
        assert_eq!(
            parse_command("draw rect ortho 0 0 4 4").unwrap(),
            Command::DrawRect {
                ortho: true,
                rect: [0.0, 0.0, 4.0, 4.0]
            }
        );
        assert_eq!(
            parse_command("draw arrays GL_QUADS 0 4").unwrap(),
            Command::DrawArrays {
                mode: DrawMode::Quads,
                first: 0,
                count: 4,
                instances: 1,
            }
        );
        assert_eq!(
            parse_command("draw arrays instanced GL_TRIANGLE_FAN 0 6 2").unwrap(),
            Command::DrawArrays {
                mode: DrawMode::TriangleFan,
                first: 0,
                count: 6,
                instances: 2,
            }
        );
        assert_eq!(
            parse_command("polygon mode GL_FRONT_AND_BACK GL_LINE").unwrap(),
            Command::PolygonMode(PolygonMode::Line)
        );
        assert!(matches!(
            parse_command("polygon mode GL_FRONT GL_LINE").unwrap(),
            Command::Unsupported(_)
        ));
        assert_eq!(
            parse_command("enable GL_CLIP_PLANE3").unwrap(),
            Command::ClipEnable(3, true)
        );
        assert_eq!(
            parse_command("disable GL_CLIP_DISTANCE1").unwrap(),
            Command::ClipEnable(1, false)
        );
        assert_eq!(
            parse_command("clip plane 2 0 1 0 -0.5").unwrap(),
            Command::ClipPlane(2, [0.0, 1.0, 0.0, -0.5])
        );
        assert!(parse_command("clip plane 8 0 1 0 0").is_err());
        assert_eq!(
            parse_command("color 0.25 0.75 0.5 0.25").unwrap(),
            Command::Color([0.25, 0.75, 0.5, 0.25])
        );
        assert_eq!(
            parse_command("hint GL_FRAGMENT_SHADER_DERIVATIVE_HINT GL_NICEST").unwrap(),
            Command::NoOp
        );
        assert_eq!(
            parse_command("disable GL_PROGRAM_POINT_SIZE").unwrap(),
            Command::Unsupported("disable GL_PROGRAM_POINT_SIZE".into())
        );
        assert_eq!(
            parse_command("enable GL_BLEND").unwrap(),
            Command::Unsupported("enable GL_BLEND".into())
        );
        assert!(matches!(
            parse_command("draw rect tex 0 0 1 1 0 0 1 1").unwrap(),
            Command::Unsupported(_)
        ));
        assert!(parse_command("draw arrays GL_TRIANGLES 0 -3").is_err());
    }
}
