//! GL state that GLSL reads through built-in uniforms of struct type
//! (`gl_DepthRange.near`, `gl_LightSource[i].diffuse`, ...) and that no
//! runner of this project changes: each is a constant holding GL's initial
//! value of that state (the GL 2.1 and 3.2 specifications' state tables),
//! with its struct type under a name of the adapter's, since `gl_` names are
//! reserved.
//!
//! In: the identifiers of a stage, and whether it is generic GLSL (the
//! compatibility profile's state: lights, materials, fog) or the course's
//! GLSL 1.50 core (only `gl_DepthRange`). Out: the state it reads, the struct
//! and constant declarations for its header, and the renames of the GL names
//! (`gl_LightSource` -> `shadelab_LightSource`). Refuses nothing.

use std::collections::BTreeSet;

/// One built-in uniform of struct type, as a constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateConstant {
    /// The variable (`gl_LightSource`).
    pub name: &'static str,
    /// Its struct type (`gl_LightSourceParameters`), or a plain type (`vec4`).
    pub ty: &'static str,
    /// The struct's members as declared in it; empty for a plain type.
    pub members: &'static str,
    /// The element count of an array (`gl_MaxLights`).
    pub array: Option<u32>,
    /// The constructor arguments of each element's value.
    pub values: &'static [&'static str],
    /// Only in the compatibility profile.
    pub compatibility: bool,
}

const LIGHT_MEMBERS: &str = "vec4 ambient; vec4 diffuse; vec4 specular; vec4 position; \
     vec4 halfVector; vec3 spotDirection; float spotExponent; float spotCutoff; \
     float spotCosCutoff; float constantAttenuation; float linearAttenuation; \
     float quadraticAttenuation;";

/// Light 0 is white, the others black; every light is directional along
/// +z, no spotlight (cutoff 180 degrees), no attenuation. The half vector of
/// that direction with the viewer at infinity is +z.
const LIGHT0: &str = "vec4(0.0, 0.0, 0.0, 1.0), vec4(1.0), vec4(1.0), vec4(0.0, 0.0, 1.0, 0.0), \
     vec4(0.0, 0.0, 1.0, 1.0), vec3(0.0, 0.0, -1.0), 0.0, 180.0, -1.0, 1.0, 0.0, 0.0";
const LIGHT: &str = "vec4(0.0, 0.0, 0.0, 1.0), vec4(0.0, 0.0, 0.0, 1.0), \
     vec4(0.0, 0.0, 0.0, 1.0), vec4(0.0, 0.0, 1.0, 0.0), vec4(0.0, 0.0, 1.0, 1.0), \
     vec3(0.0, 0.0, -1.0), 0.0, 180.0, -1.0, 1.0, 0.0, 0.0";

const MATERIAL_MEMBERS: &str =
    "vec4 emission; vec4 ambient; vec4 diffuse; vec4 specular; float shininess;";
const MATERIAL: &str = "vec4(0.0, 0.0, 0.0, 1.0), vec4(0.2, 0.2, 0.2, 1.0), \
     vec4(0.8, 0.8, 0.8, 1.0), vec4(0.0, 0.0, 0.0, 1.0), 0.0";

/// The products of light 0 (white) and the default material: ambient 0,
/// diffuse the material's 0.8, specular 0; each alpha is the material's.
const PRODUCT0: &str =
    "vec4(0.0, 0.0, 0.0, 1.0), vec4(0.8, 0.8, 0.8, 1.0), vec4(0.0, 0.0, 0.0, 1.0)";
const PRODUCT: &str =
    "vec4(0.0, 0.0, 0.0, 1.0), vec4(0.0, 0.0, 0.0, 1.0), vec4(0.0, 0.0, 0.0, 1.0)";
const PRODUCTS: &[&str] = &[
    PRODUCT0, PRODUCT, PRODUCT, PRODUCT, PRODUCT, PRODUCT, PRODUCT, PRODUCT,
];
const PRODUCT_MEMBERS: &str = "vec4 ambient; vec4 diffuse; vec4 specular;";

/// `gl_FrontLightProduct[]` or `gl_BackLightProduct[]`: the same for both faces.
const fn light_products(name: &'static str) -> StateConstant {
    StateConstant {
        name,
        ty: "gl_LightProducts",
        members: PRODUCT_MEMBERS,
        array: Some(8),
        values: PRODUCTS,
        compatibility: true,
    }
}

/// `gl_FrontLightModelProduct` or `gl_BackLightModelProduct`.
const fn light_model_product(name: &'static str) -> StateConstant {
    StateConstant {
        name,
        ty: "gl_LightModelProducts",
        members: "vec4 sceneColor;",
        array: None,
        values: &[SCENE_COLOR],
        compatibility: true,
    }
}
/// The emission plus the material's ambient times the light model's: 0.2 * 0.2.
const SCENE_COLOR: &str = "vec4(0.04, 0.04, 0.04, 1.0)";

/// A `vec4` array of `gl_MaxTextureCoords` (8) elements, all `value`.
const fn planes(name: &'static str, value: &'static [&'static str]) -> StateConstant {
    StateConstant {
        name,
        ty: "vec4",
        members: "",
        array: Some(8),
        values: value,
        compatibility: true,
    }
}

const S_PLANE: &[&str] = &["1.0, 0.0, 0.0, 0.0"; 8];
const T_PLANE: &[&str] = &["0.0, 1.0, 0.0, 0.0"; 8];
const ZERO_PLANE: &[&str] = &["0.0"; 8];

/// The state the adapter provides.
pub const STATE: [StateConstant; 21] = [
    StateConstant {
        name: "gl_DepthRange",
        ty: "gl_DepthRangeParameters",
        members: "float near; float far; float diff;",
        array: None,
        values: &["0.0, 1.0, 1.0"],
        compatibility: false,
    },
    StateConstant {
        name: "gl_LightSource",
        ty: "gl_LightSourceParameters",
        members: LIGHT_MEMBERS,
        array: Some(8),
        values: &[LIGHT0, LIGHT, LIGHT, LIGHT, LIGHT, LIGHT, LIGHT, LIGHT],
        compatibility: true,
    },
    StateConstant {
        name: "gl_LightModel",
        ty: "gl_LightModelParameters",
        members: "vec4 ambient;",
        array: None,
        values: &["vec4(0.2, 0.2, 0.2, 1.0)"],
        compatibility: true,
    },
    StateConstant {
        name: "gl_FrontMaterial",
        ty: "gl_MaterialParameters",
        members: MATERIAL_MEMBERS,
        array: None,
        values: &[MATERIAL],
        compatibility: true,
    },
    StateConstant {
        name: "gl_BackMaterial",
        ty: "gl_MaterialParameters",
        members: MATERIAL_MEMBERS,
        array: None,
        values: &[MATERIAL],
        compatibility: true,
    },
    StateConstant {
        name: "gl_Fog",
        ty: "gl_FogParameters",
        members: "vec4 color; float density; float start; float end; float scale;",
        array: None,
        values: &["vec4(0.0), 1.0, 0.0, 1.0, 1.0"],
        compatibility: true,
    },
    light_products("gl_FrontLightProduct"),
    light_products("gl_BackLightProduct"),
    light_model_product("gl_FrontLightModelProduct"),
    light_model_product("gl_BackLightModelProduct"),
    // Texture coordinate generation: S and T planes are the x and y axes.
    planes("gl_EyePlaneS", S_PLANE),
    planes("gl_EyePlaneT", T_PLANE),
    planes("gl_EyePlaneR", ZERO_PLANE),
    planes("gl_EyePlaneQ", ZERO_PLANE),
    planes("gl_ObjectPlaneS", S_PLANE),
    planes("gl_ObjectPlaneT", T_PLANE),
    planes("gl_ObjectPlaneR", ZERO_PLANE),
    planes("gl_ObjectPlaneQ", ZERO_PLANE),
    planes("gl_TextureEnvColor", ZERO_PLANE),
    planes("gl_ClipPlane", ZERO_PLANE),
    StateConstant {
        name: "gl_Point",
        ty: "gl_PointParameters",
        members: "float size; float sizeMin; float sizeMax; float fadeThresholdSize; \
             float distanceConstantAttenuation; float distanceLinearAttenuation; \
             float distanceQuadraticAttenuation;",
        array: None,
        // The largest point llvmpipe draws is 255 pixels.
        values: &["1.0, 0.0, 255.0, 1.0, 1.0, 0.0, 0.0"],
        compatibility: true,
    },
];

/// The state a stage names (the variable or its type); `compatibility`: a
/// generic stage, which may read the compatibility profile's state.
pub fn used(idents: &BTreeSet<&str>, compatibility: bool) -> Vec<&'static StateConstant> {
    STATE
        .iter()
        .filter(|c| compatibility || !c.compatibility)
        .filter(|c| idents.contains(c.name) || (c.is_struct() && idents.contains(c.ty)))
        .collect()
}

impl StateConstant {
    pub fn is_struct(&self) -> bool {
        !self.members.is_empty()
    }
}

/// The struct definitions and constants of `used`, under the names `rename`
/// gives the GL names; each struct type is defined once.
pub fn declarations(used: &[&StateConstant], rename: impl Fn(&str) -> String) -> String {
    let mut out = String::new();
    let mut defined: Vec<&str> = Vec::new();
    for c in used {
        let ty = if c.is_struct() {
            rename(c.ty)
        } else {
            c.ty.to_string()
        };
        if c.is_struct() && !defined.contains(&c.ty) {
            defined.push(c.ty);
            out.push_str(&format!(" struct {ty} {{ {} }};", c.members));
        }
        let elements: Vec<String> = c.values.iter().map(|v| format!("{ty}({v})")).collect();
        let name = rename(c.name);
        let value = match c.array {
            Some(n) => format!("{ty}[{n}]({})", elements.join(", ")),
            None => elements.join(", "),
        };
        let array = c.array.map(|n| format!("[{n}]")).unwrap_or_default();
        out.push_str(&format!(" const {ty} {name}{array} = {value};"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_has_one_argument_per_member_and_one_element_per_array_slot() {
        for c in STATE {
            let members = c.members.matches(';').count();
            for v in c.values.iter().filter(|_| c.is_struct()) {
                let depth0_commas = v
                    .chars()
                    .scan(0i32, |d, ch| {
                        *d += match ch {
                            '(' => 1,
                            ')' => -1,
                            _ => 0,
                        };
                        Some((ch, *d))
                    })
                    .filter(|&(ch, d)| ch == ',' && d == 0)
                    .count();
                assert_eq!(depth0_commas + 1, members, "{}", c.name);
            }
            assert_eq!(c.values.len() as u32, c.array.unwrap_or(1), "{}", c.name);
        }
    }

    #[test]
    fn the_core_profile_reads_only_the_depth_range() {
        let idents: BTreeSet<&str> = ["gl_DepthRange", "gl_LightSource"].into();
        let names = |v: Vec<&StateConstant>| v.iter().map(|c| c.name).collect::<Vec<_>>();
        assert_eq!(names(used(&idents, false)), ["gl_DepthRange"]);
        assert_eq!(
            names(used(&idents, true)),
            ["gl_DepthRange", "gl_LightSource"]
        );
        let materials = [&STATE[3], &STATE[4]];
        let text = declarations(&materials, |n| n.replace("gl_", "s_"));
        assert_eq!(text.matches("struct s_MaterialParameters").count(), 1);
        assert!(
            text.contains("const s_MaterialParameters s_BackMaterial = s_MaterialParameters(vec4(")
        );
    }
}
