//! The framework interface: the fixed contract between a student's shader pair and
//! the runner. Vertex inputs live at fixed locations, framework uniforms are known by
//! name and type, `texNormalMap` is the scene's normal map, and every other loose
//! uniform is a user parameter. The compiler checks declarations against these tables;
//! the runner fills values by the same names. `docs/shader-interface.md` is the prose
//! version and `shadelab list` prints [`describe`].

use serde::{Deserialize, Serialize};
use std::fmt;

/// A GLSL type that can cross the framework interface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GlslType {
    Float,
    Vec2,
    Vec3,
    Vec4,
    Int,
    IVec2,
    IVec3,
    IVec4,
    UInt,
    UVec2,
    UVec3,
    UVec4,
    Bool,
    BVec2,
    BVec3,
    BVec4,
    Mat2,
    Mat3,
    Mat4,
    /// `matCxR`: C columns of R rows (GLSL 1.20 on).
    Mat2x3,
    Mat2x4,
    Mat3x2,
    Mat3x4,
    Mat4x2,
    Mat4x3,
}

/// The scalar kind of a [`GlslType`]'s components.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarKind {
    Float,
    Int,
    UInt,
    Bool,
}

impl GlslType {
    /// Every type, for parsing and listing.
    pub const ALL: [GlslType; 25] = [
        GlslType::Float,
        GlslType::Vec2,
        GlslType::Vec3,
        GlslType::Vec4,
        GlslType::Int,
        GlslType::IVec2,
        GlslType::IVec3,
        GlslType::IVec4,
        GlslType::UInt,
        GlslType::UVec2,
        GlslType::UVec3,
        GlslType::UVec4,
        GlslType::Bool,
        GlslType::BVec2,
        GlslType::BVec3,
        GlslType::BVec4,
        GlslType::Mat2,
        GlslType::Mat3,
        GlslType::Mat4,
        GlslType::Mat2x3,
        GlslType::Mat2x4,
        GlslType::Mat3x2,
        GlslType::Mat3x4,
        GlslType::Mat4x2,
        GlslType::Mat4x3,
    ];

    /// The GLSL spelling (`vec3`, `mat4`, ...).
    pub fn name(self) -> &'static str {
        match self {
            GlslType::Float => "float",
            GlslType::Vec2 => "vec2",
            GlslType::Vec3 => "vec3",
            GlslType::Vec4 => "vec4",
            GlslType::Int => "int",
            GlslType::IVec2 => "ivec2",
            GlslType::IVec3 => "ivec3",
            GlslType::IVec4 => "ivec4",
            GlslType::UInt => "uint",
            GlslType::UVec2 => "uvec2",
            GlslType::UVec3 => "uvec3",
            GlslType::UVec4 => "uvec4",
            GlslType::Bool => "bool",
            GlslType::BVec2 => "bvec2",
            GlslType::BVec3 => "bvec3",
            GlslType::BVec4 => "bvec4",
            GlslType::Mat2 => "mat2",
            GlslType::Mat3 => "mat3",
            GlslType::Mat4 => "mat4",
            GlslType::Mat2x3 => "mat2x3",
            GlslType::Mat2x4 => "mat2x4",
            GlslType::Mat3x2 => "mat3x2",
            GlslType::Mat3x4 => "mat3x4",
            GlslType::Mat4x2 => "mat4x2",
            GlslType::Mat4x3 => "mat4x3",
        }
    }

    /// Parses a GLSL type keyword (`mat3x3` is `mat3`).
    pub fn from_name(name: &str) -> Option<GlslType> {
        let name = match name {
            "mat2x2" => "mat2",
            "mat3x3" => "mat3",
            "mat4x4" => "mat4",
            other => other,
        };
        GlslType::ALL.iter().copied().find(|t| t.name() == name)
    }

    /// The matrix of `columns` columns of `rows` rows, if GLSL has it.
    pub fn matrix(columns: usize, rows: usize) -> Option<GlslType> {
        GlslType::ALL
            .iter()
            .copied()
            .find(|t| t.columns() == columns && t.columns() > 1 && t.rows() == rows)
    }

    /// The number of scalar components (16 for mat4).
    pub fn components(self) -> usize {
        match self {
            GlslType::Float | GlslType::Int | GlslType::UInt | GlslType::Bool => 1,
            GlslType::Vec2 | GlslType::IVec2 | GlslType::UVec2 | GlslType::BVec2 => 2,
            GlslType::Vec3 | GlslType::IVec3 | GlslType::UVec3 | GlslType::BVec3 => 3,
            GlslType::Vec4 | GlslType::IVec4 | GlslType::UVec4 | GlslType::BVec4 => 4,
            GlslType::Mat2 => 4,
            GlslType::Mat3 => 9,
            GlslType::Mat4 => 16,
            GlslType::Mat2x3 | GlslType::Mat3x2 => 6,
            GlslType::Mat2x4 | GlslType::Mat4x2 => 8,
            GlslType::Mat3x4 | GlslType::Mat4x3 => 12,
        }
    }

    /// The kind of each component.
    pub fn scalar_kind(self) -> ScalarKind {
        match self {
            GlslType::Int | GlslType::IVec2 | GlslType::IVec3 | GlslType::IVec4 => ScalarKind::Int,
            GlslType::UInt | GlslType::UVec2 | GlslType::UVec3 | GlslType::UVec4 => {
                ScalarKind::UInt
            }
            GlslType::Bool | GlslType::BVec2 | GlslType::BVec3 | GlslType::BVec4 => {
                ScalarKind::Bool
            }
            _ => ScalarKind::Float,
        }
    }

    /// Matrices have columns; everything else is 1 "column".
    pub fn columns(self) -> usize {
        match self {
            GlslType::Mat2 | GlslType::Mat2x3 | GlslType::Mat2x4 => 2,
            GlslType::Mat3 | GlslType::Mat3x2 | GlslType::Mat3x4 => 3,
            GlslType::Mat4 | GlslType::Mat4x2 | GlslType::Mat4x3 => 4,
            _ => 1,
        }
    }

    /// The components of one column (a vector's size; a matrix's rows).
    pub fn rows(self) -> usize {
        self.components() / self.columns()
    }

    /// The type that carries this one in a uniform block: bool is not
    /// host-shareable in SPIR-V, so bool uniforms travel as uint; a two-row
    /// matrix travels as four rows, which is its std140 layout (columns 16
    /// bytes apart) and which naga, unlike `matCx2`, can read and write.
    pub fn block_carrier(self) -> GlslType {
        match self {
            GlslType::Bool => GlslType::UInt,
            GlslType::BVec2 => GlslType::UVec2,
            GlslType::BVec3 => GlslType::UVec3,
            GlslType::BVec4 => GlslType::UVec4,
            GlslType::Mat2 => GlslType::Mat2x4,
            GlslType::Mat3x2 => GlslType::Mat3x4,
            GlslType::Mat4x2 => GlslType::Mat4,
            other => other,
        }
    }

    /// std140 (size, alignment) in bytes of a member of this type: a matrix's
    /// columns are 16 bytes apart.
    pub fn std140_size_align(self) -> (u32, u32) {
        match self.block_carrier() {
            t if t.columns() > 1 => (16 * t.columns() as u32, 16),
            t => match t.components() {
                1 => (4, 4),
                2 => (8, 8),
                3 => (12, 16),
                _ => (16, 16),
            },
        }
    }
}

impl fmt::Display for GlslType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One vertex input of the fixed layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexInput {
    pub name: &'static str,
    pub ty: GlslType,
    pub location: u32,
    pub meaning: &'static str,
}

/// The fixed vertex layout. The runner's vertex buffer interleaves these in this
/// order; a pipeline declares only the ones its vertex shader reads.
pub const VERTEX_INPUTS: [VertexInput; 5] = [
    VertexInput {
        name: "position",
        ty: GlslType::Vec3,
        location: 0,
        meaning: "vertex position, object space",
    },
    VertexInput {
        name: "normal",
        ty: GlslType::Vec3,
        location: 1,
        meaning: "vertex normal, object space",
    },
    VertexInput {
        name: "color",
        ty: GlslType::Vec3,
        location: 2,
        meaning: "per-vertex colour",
    },
    VertexInput {
        name: "in_parameter",
        ty: GlslType::Vec2,
        location: 3,
        meaning: "surface parameter (u, v) in radians, 0..2*pi, parametric models only",
    },
    VertexInput {
        name: "texcoord",
        ty: GlslType::Vec2,
        location: 4,
        meaning: "texture coordinate",
    },
];

/// Looks up a vertex input by name.
pub fn vertex_input(name: &str) -> Option<&'static VertexInput> {
    VERTEX_INPUTS.iter().find(|v| v.name == name)
}

/// One uniform the framework supplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameworkUniform {
    pub name: &'static str,
    pub ty: GlslType,
    pub meaning: &'static str,
}

const fn fu(name: &'static str, ty: GlslType, meaning: &'static str) -> FrameworkUniform {
    FrameworkUniform { name, ty, meaning }
}

/// The uniforms the framework fills by name.
#[rustfmt::skip]
pub const FRAMEWORK_UNIFORMS: [FrameworkUniform; 16] = [
    fu("Model",                      GlslType::Mat4, "object space -> world space"),
    fu("View",                       GlslType::Mat4, "world space -> camera space"),
    fu("Projection",                 GlslType::Mat4, "camera space -> clip space (OpenGL style)"),
    fu("ModelView",                  GlslType::Mat4, "View * Model"),
    fu("ModelViewProjection",        GlslType::Mat4, "Projection * View * Model"),
    fu("ModelInverse",               GlslType::Mat4, "inverse(Model)"),
    fu("ViewInverse",                GlslType::Mat4, "inverse(View)"),
    fu("ProjectionInverse",          GlslType::Mat4, "inverse(Projection)"),
    fu("ModelViewInverse",           GlslType::Mat4, "inverse(ModelView)"),
    fu("ModelViewProjectionInverse", GlslType::Mat4, "inverse(ModelViewProjection)"),
    fu("NormalMatrix",               GlslType::Mat3, "inverse transpose of ModelView's upper 3x3"),
    fu("light_position",             GlslType::Vec3, "light position, world space"),
    fu("light_direction",            GlslType::Vec3, "unit vector from the model's centre toward the light, world space"),
    fu("camera_position",            GlslType::Vec3, "camera position, world space"),
    fu("time",                       GlslType::Float, "seconds since the start"),
    fu("viewport_size",              GlslType::Vec2, "framebuffer size in pixels"),
];

/// Looks up a framework uniform by name.
pub fn framework_uniform(name: &str) -> Option<&'static FrameworkUniform> {
    FRAMEWORK_UNIFORMS.iter().find(|u| u.name == name)
}

/// The name of the scene's normal map sampler.
pub const NORMAL_MAP: &str = "texNormalMap";

/// The uniform block every loose uniform is gathered into.
pub const UNIFORM_SET: u32 = 0;
pub const UNIFORM_BINDING: u32 = 0;

/// The text `shadelab list` prints.
pub fn describe() -> String {
    let inputs: String = VERTEX_INPUTS
        .iter()
        .map(|v| {
            let (ty, name) = (v.ty.name(), v.name);
            format!(
                "  in {ty:<5} {name:<13} location {}  {}\n",
                v.location, v.meaning
            )
        })
        .collect();
    let uniforms: String = FRAMEWORK_UNIFORMS
        .iter()
        .map(|u| {
            format!(
                "  uniform {:<5} {:<27} {}\n",
                u.ty.name(),
                u.name,
                u.meaning
            )
        })
        .collect();
    format!(
        "Vertex inputs (fixed locations, declare any subset by name):\n{inputs}
Framework uniforms (loose `uniform` declarations):\n{uniforms}
Samplers:
  uniform sampler2D {NORMAL_MAP};  the scene's normal map (RGB = tangent-space normal * 0.5 + 0.5)
  uniform sampler2D <other>;     a texture the user supplies

User parameters: any other scalar or vector uniform; its initialiser is its
default (`uniform float shininess = 32.0;`), `--set NAME=VALUE` overrides it.

Fragment output: one `out vec3` or `out vec4` (vec3 means alpha 1).

Conventions: right-handed world; camera space looks down -Z; OpenGL-style
projection (the runner maps depth and y to Vulkan's conventions).
"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn std140_sizes_follow_the_spec() {
        assert_eq!(GlslType::Float.std140_size_align(), (4, 4));
        assert_eq!(GlslType::Vec2.std140_size_align(), (8, 8));
        assert_eq!(GlslType::Vec3.std140_size_align(), (12, 16));
        assert_eq!(GlslType::Mat3.std140_size_align(), (48, 16));
        assert_eq!(GlslType::Bool.std140_size_align(), (4, 4));
    }

    #[test]
    fn vertex_locations_are_unique_and_dense() {
        for (i, v) in VERTEX_INPUTS.iter().enumerate() {
            assert_eq!(v.location as usize, i);
        }
    }

    #[test]
    fn type_names_round_trip() {
        for t in GlslType::ALL {
            assert_eq!(GlslType::from_name(t.name()), Some(t));
        }
    }

    #[test]
    fn describe_names_every_input_and_uniform() {
        let text = describe();
        for v in &VERTEX_INPUTS {
            assert!(text.contains(v.name));
        }
        for u in &FRAMEWORK_UNIFORMS {
            assert!(text.contains(u.name));
        }
    }
}
