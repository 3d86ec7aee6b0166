//! `uniform` commands -> the bytes of the program's std140 block.
//!
//! In: the reflected [`UniformBlock`] (names, declared types, offsets) and
//! [`UniformSet`]s. Out: the block's bytes as they stand after each command
//! ([`BlockValues`]), initialised from the declarations' initialisers and 0
//! elsewhere, as GL leaves a program's uniforms after linking. The legacy
//! matrices (`gl_ModelViewProjectionMatrix`, `gl_ProjectionMatrix`,
//! `gl_ModelViewMatrix`, `gl_NormalMatrix`, their inverses and transposes)
//! are the runner's: identity, or the `ortho` or `frustum` projection. The clip planes and their enables
//! are the runner's too, in the uniforms the clip rewrite declares
//! (`super::clip`). Refuses, with a message for the file's failure:
//! a name the program does not declare (as `shader_runner` fails when
//! `glGetUniformLocation` finds nothing), a type other than the declared one
//! (GL's `GL_INVALID_OPERATION`), an index past the end.

use crate::compiler::{UniformBlock, UniformMember};
use crate::interface::{GlslType, ScalarKind};

use super::clip::{plane_uniform, ENABLED_UNIFORMS};
use super::commands::{UniformSet, ValueKind, MAX_CLIP_PLANES};
use super::primitive_id;

/// The legacy matrices the runner fills, and what each is: the model-view
/// and texture matrices are the identity, so the projection and its products
/// with them are the projection (`ortho`, `frustum` or the identity).
const LEGACY_MATRICES: &[(&str, LegacyMatrix)] = &[
    ("gl_ModelViewProjectionMatrix", LegacyMatrix::Projection),
    ("gl_ProjectionMatrix", LegacyMatrix::Projection),
    ("gl_ProjectionMatrixInverse", LegacyMatrix::Inverse),
    ("gl_ModelViewProjectionMatrixInverse", LegacyMatrix::Inverse),
    ("gl_ProjectionMatrixTranspose", LegacyMatrix::Transpose),
    (
        "gl_ModelViewProjectionMatrixTranspose",
        LegacyMatrix::Transpose,
    ),
    (
        "gl_ProjectionMatrixInverseTranspose",
        LegacyMatrix::InverseTranspose,
    ),
    (
        "gl_ModelViewProjectionMatrixInverseTranspose",
        LegacyMatrix::InverseTranspose,
    ),
    ("gl_ModelViewMatrix", LegacyMatrix::Identity),
    ("gl_ModelViewMatrixInverse", LegacyMatrix::Identity),
    ("gl_ModelViewMatrixTranspose", LegacyMatrix::Identity),
    ("gl_ModelViewMatrixInverseTranspose", LegacyMatrix::Identity),
    ("gl_NormalMatrix", LegacyMatrix::Identity),
    ("gl_TextureMatrix0", LegacyMatrix::Identity),
    ("gl_TextureMatrix", LegacyMatrix::Identity),
    ("gl_TextureMatrixInverse", LegacyMatrix::Identity),
    ("gl_TextureMatrixTranspose", LegacyMatrix::Identity),
    ("gl_TextureMatrixInverseTranspose", LegacyMatrix::Identity),
];

#[derive(Clone, Copy)]
enum LegacyMatrix {
    Projection,
    Inverse,
    Transpose,
    InverseTranspose,
    Identity,
}

impl LegacyMatrix {
    fn of(self, projection: [f32; 16]) -> [f32; 16] {
        let p = glam::Mat4::from_cols_array(&projection);
        match self {
            LegacyMatrix::Projection => projection,
            LegacyMatrix::Inverse => p.inverse().to_cols_array(),
            LegacyMatrix::Transpose => p.transpose().to_cols_array(),
            LegacyMatrix::InverseTranspose => p.inverse().transpose().to_cols_array(),
            LegacyMatrix::Identity => identity(),
        }
    }
}

/// The GL state the runner passes in its own uniforms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GlState {
    /// `None`: identity.
    pub projection: Option<[f32; 16]>,
    /// Eye-space planes, as `clip plane` set them (0 until set, as in GL).
    pub clip_planes: [[f32; 4]; MAX_CLIP_PLANES],
    pub clip_enabled: [bool; MAX_CLIP_PLANES],
    /// The draw's `primitive_id::shift`.
    pub primitive_shift: i32,
}

/// `glFrustum(l, r, b, t, n, f)`, column-major.
pub fn frustum_matrix([l, r, b, t, n, f]: [f64; 6]) -> [f32; 16] {
    let mut m = [0.0f32; 16];
    m[0] = (2.0 * n / (r - l)) as f32;
    m[5] = (2.0 * n / (t - b)) as f32;
    m[8] = ((r + l) / (r - l)) as f32;
    m[9] = ((t + b) / (t - b)) as f32;
    m[10] = (-(f + n) / (f - n)) as f32;
    m[11] = -1.0;
    m[14] = (-2.0 * f * n / (f - n)) as f32;
    m
}

/// The block as the commands so far have set it.
#[derive(Debug, Clone)]
pub struct BlockValues {
    pub bytes: Vec<u8>,
}

/// `glOrtho(l, r, b, t, -1, 1)`, column-major.
pub fn ortho_matrix([l, r, b, t]: [f64; 4]) -> [f32; 16] {
    let mut m = [0.0f32; 16];
    m[0] = (2.0 / (r - l)) as f32;
    m[5] = (2.0 / (t - b)) as f32;
    m[10] = -1.0;
    m[12] = (-(r + l) / (r - l)) as f32;
    m[13] = (-(t + b) / (t - b)) as f32;
    m[15] = 1.0;
    m
}

fn identity() -> [f32; 16] {
    let mut m = [0.0f32; 16];
    for i in 0..4 {
        m[i * 5] = 1.0;
    }
    m
}

/// Columns and rows of a declared type (1 column for scalars and vectors).
fn shape(ty: GlslType) -> (usize, usize) {
    let columns = ty.columns();
    (columns.max(1), ty.components() / columns.max(1))
}

fn put(bytes: &mut [u8], at: usize, bits: u32) -> Result<(), String> {
    let len = bytes.len();
    let slot = bytes
        .get_mut(at..at + 4)
        .ok_or_else(|| format!("offset {at} is outside the {len}-byte block"))?;
    slot.copy_from_slice(&bits.to_le_bytes());
    Ok(())
}

/// Writes `values` (column-major scalars as bits of `kind`) into the member,
/// std140: a matrix column every 16 bytes, bools as 0 or 1.
fn write_member(
    bytes: &mut [u8],
    member: &UniformMember,
    kind: ValueKind,
    values: &[u32],
) -> Result<(), String> {
    let (columns, rows) = shape(member.ty);
    let target = member.ty.scalar_kind();
    for (i, bits) in values.iter().enumerate().take(columns * rows) {
        let (c, r) = (i / rows, i % rows);
        let at = member.offset as usize + c * 16 + r * 4;
        let stored = match (target, kind) {
            (ScalarKind::Bool, ValueKind::Float) => (f32::from_bits(*bits) != 0.0) as u32,
            (ScalarKind::Bool, _) => (*bits != 0) as u32,
            _ => *bits,
        };
        put(bytes, at, stored)?;
    }
    Ok(())
}

fn default_bits(member: &UniformMember) -> Option<(ValueKind, Vec<u32>)> {
    let values = member.default.as_ref()?;
    let (kind, bits) = match member.ty.scalar_kind() {
        ScalarKind::Float => (
            ValueKind::Float,
            values.iter().map(|v| (*v as f32).to_bits()).collect(),
        ),
        ScalarKind::Int => (
            ValueKind::Int,
            values.iter().map(|v| *v as i32 as u32).collect(),
        ),
        ScalarKind::UInt | ScalarKind::Bool => {
            (ValueKind::UInt, values.iter().map(|v| *v as u32).collect())
        }
    };
    Some((kind, bits))
}

/// The member `glGetUniformLocation(name)` would find: the name itself, an
/// array's first element by the array's name (`a` is `a[0]`), or `x[0]` of a
/// uniform `x` that is not an array.
fn find_member<'b>(
    block: Option<&'b UniformBlock>,
    name: &str,
) -> Result<&'b UniformMember, String> {
    let members = block.map(|b| b.members.as_slice()).unwrap_or_default();
    let find = |n: &str| members.iter().find(|m| m.name == n);
    let first_element = format!("{name}[0]");
    let found = find(name)
        .or_else(|| find(&first_element))
        .or_else(|| name.strip_suffix("[0]").and_then(find));
    if let Some(m) = found {
        return Ok(m);
    }
    // `a[k]` past the end of `a`, or an index on a uniform that has none.
    if let Some((array, _)) = name.rsplit_once('[') {
        let elements = members
            .iter()
            .filter(|m| {
                m.name
                    .strip_prefix(array)
                    .is_some_and(|r| r.starts_with('['))
            })
            .count();
        if elements > 0 || find(array).is_some() {
            return Err(format!(
                "`{name}` is past the end of `{array}`, which has {} element(s)",
                elements.max(1)
            ));
        }
    }
    Err(format!(
        "the program has no uniform `{name}` (shader_runner fails the same way)"
    ))
}

impl BlockValues {
    /// The block after linking: initialisers, else zeros. `None` block: no bytes.
    pub fn new(block: Option<&UniformBlock>) -> Result<BlockValues, String> {
        let Some(block) = block else {
            return Ok(BlockValues { bytes: Vec::new() });
        };
        let mut bytes = vec![0u8; block.size as usize];
        for m in &block.members {
            if let Some((kind, bits)) = default_bits(m) {
                write_member(&mut bytes, m, kind, &bits)?;
            }
        }
        Ok(BlockValues { bytes })
    }

    /// Applies one `uniform` command.
    pub fn set(&mut self, block: Option<&UniformBlock>, u: &UniformSet) -> Result<(), String> {
        let member = find_member(block, &u.name)?;
        let declared = member.ty;
        let (columns, rows) = shape(declared);
        let same_shape = (u.columns, u.rows) == (columns, rows);
        let same_kind = match declared.scalar_kind() {
            ScalarKind::Float => u.kind == ValueKind::Float,
            ScalarKind::Int => u.kind == ValueKind::Int,
            ScalarKind::UInt => u.kind == ValueKind::UInt,
            // glUniform*i, *ui and *f all set a bool.
            ScalarKind::Bool => true,
        };
        if !same_shape || !same_kind {
            return Err(format!(
                "uniform {} {}: the shader declares it {}",
                u.type_name,
                u.name,
                declared.name()
            ));
        }
        write_member(&mut self.bytes, member, u.kind, &u.bits)
    }

    /// The bytes for one draw: the commands' values, with the legacy matrices
    /// and the clip planes of `gl`.
    pub fn for_draw(&self, block: Option<&UniformBlock>, gl: &GlState) -> Result<Vec<u8>, String> {
        let mut bytes = self.bytes.clone();
        let Some(block) = block else {
            return Ok(bytes);
        };
        write_clip_state(&mut bytes, block, gl)?;
        // A matrix array (`gl_TextureMatrix[]`) is a member per element.
        let named = |m: &&UniformMember, name: &str| {
            m.name == name
                || m.name
                    .strip_prefix(name)
                    .is_some_and(|r| r.starts_with('['))
        };
        for (name, what) in LEGACY_MATRICES {
            for m in block.members.iter().filter(|m| named(m, name)) {
                let matrix = what.of(gl.projection.unwrap_or_else(identity));
                let (columns, rows) = shape(m.ty);
                let values: Vec<u32> = (0..columns * rows)
                    .map(|i| matrix[(i / rows) * 4 + i % rows].to_bits())
                    .collect();
                write_member(&mut bytes, m, ValueKind::Float, &values)?;
            }
        }
        Ok(bytes)
    }
}

/// The clip rewrite's uniforms (each plane, and the enables as 0 or 1) and
/// the primitive-number shift.
fn write_clip_state(bytes: &mut [u8], block: &UniformBlock, gl: &GlState) -> Result<(), String> {
    let member = |name: &str| block.members.iter().find(|m| m.name == name);
    for (i, plane) in gl.clip_planes.iter().enumerate() {
        if let Some(m) = member(&plane_uniform(i)) {
            let bits: Vec<u32> = plane.iter().map(|v| v.to_bits()).collect();
            write_member(bytes, m, ValueKind::Float, &bits)?;
        }
    }
    if let Some(m) = member(primitive_id::SHIFT_UNIFORM) {
        write_member(bytes, m, ValueKind::Int, &[gl.primitive_shift as u32])?;
    }
    for (k, name) in ENABLED_UNIFORMS.iter().enumerate() {
        if let Some(m) = member(name) {
            let bits: Vec<u32> = gl.clip_enabled[k * 4..k * 4 + 4]
                .iter()
                .map(|on| if *on { 1.0f32 } else { 0.0 }.to_bits())
                .collect();
            write_member(bytes, m, ValueKind::Float, &bits)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::UniformSource;
    use crate::shader_test::commands::{parse_command, Command};

    fn block() -> UniformBlock {
        let m = |name: &str, ty, offset| UniformMember {
            name: name.into(),
            ty,
            offset,
            source: UniformSource::User,
            default: None,
        };
        UniformBlock {
            set: 0,
            binding: 0,
            size: 176,
            members: vec![
                m("f", GlslType::Float, 0),
                m("b", GlslType::Bool, 4),
                m("v", GlslType::Vec3, 16),
                m("m", GlslType::Mat2, 32),
                m("gl_ModelViewProjectionMatrix", GlslType::Mat4, 64),
                m("a[0]", GlslType::Float, 128),
                m("a[1]", GlslType::Float, 144),
                m("s.v", GlslType::Vec2, 160),
            ],
        }
    }

    fn set(values: &mut BlockValues, line: &str) -> Result<(), String> {
        let Command::Uniform(u) = parse_command(line).unwrap() else {
            panic!("{line}")
        };
        values.set(Some(&block()), &u)
    }

    fn word(bytes: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
    }

    #[test]
    fn values_land_at_std140_offsets() {
        let b = block();
        let mut v = BlockValues::new(Some(&b)).unwrap();
        set(&mut v, "uniform float f 2.5").unwrap();
        set(&mut v, "uniform int b 7").unwrap();
        set(&mut v, "uniform vec3 v 1 2 3").unwrap();
        set(&mut v, "uniform mat2 m 1 2 3 4").unwrap();
        assert_eq!(f32::from_bits(word(&v.bytes, 0)), 2.5);
        assert_eq!(word(&v.bytes, 4), 1);
        assert_eq!(f32::from_bits(word(&v.bytes, 24)), 3.0);
        // mat2: the second column starts 16 bytes after the first.
        assert_eq!(f32::from_bits(word(&v.bytes, 36)), 2.0);
        assert_eq!(f32::from_bits(word(&v.bytes, 48)), 3.0);
    }

    #[test]
    fn unknown_names_and_other_types_are_failures() {
        let mut v = BlockValues::new(Some(&block())).unwrap();
        assert!(set(&mut v, "uniform float nope 1")
            .unwrap_err()
            .contains("nope"));
        assert!(set(&mut v, "uniform int f 1")
            .unwrap_err()
            .contains("declares it float"));
        assert!(set(&mut v, "uniform vec2 v 1 2").is_err());
    }

    #[test]
    fn array_elements_and_struct_members_by_name() {
        let mut v = BlockValues::new(Some(&block())).unwrap();
        set(&mut v, "uniform float a 1.5").unwrap();
        set(&mut v, "uniform float a[1] 2.5").unwrap();
        set(&mut v, "uniform vec2 s.v 3 4").unwrap();
        assert_eq!(f32::from_bits(word(&v.bytes, 128)), 1.5);
        assert_eq!(f32::from_bits(word(&v.bytes, 144)), 2.5);
        assert_eq!(f32::from_bits(word(&v.bytes, 164)), 4.0);
        // `f[0]` is `f`, as glGetUniformLocation has it.
        set(&mut v, "uniform float f[0] 6").unwrap();
        assert_eq!(f32::from_bits(word(&v.bytes, 0)), 6.0);
        let past = set(&mut v, "uniform float a[2] 1").unwrap_err();
        assert!(past.contains("past the end of `a`"), "{past}");
        assert!(set(&mut v, "uniform float f[1] 1").is_err());
    }

    #[test]
    fn ortho_fills_the_legacy_matrix() {
        let b = block();
        let v = BlockValues::new(Some(&b)).unwrap();
        let gl = GlState {
            projection: Some(ortho_matrix([0.0, 250.0, 0.0, 250.0])),
            ..GlState::default()
        };
        let bytes = v.for_draw(Some(&b), &gl).unwrap();
        assert_eq!(f32::from_bits(word(&bytes, 64)), 2.0 / 250.0);
        assert_eq!(f32::from_bits(word(&bytes, 64 + 48)), -1.0);
        let id = v.for_draw(Some(&b), &GlState::default()).unwrap();
        assert_eq!(f32::from_bits(word(&id, 64 + 20)), 1.0);
    }
}
