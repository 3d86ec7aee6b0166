//! The pair-level assignment: one interface for both stages.
//!
//! In: the [`StageScan`]s of the stages. Out: locations for inputs and varyings,
//! the union of both stages' uniforms and samplers with their block members and
//! bindings, and each stage's copy of the uniform block and texture declarations.
//! Refuses (as diagnostics with places in both files): names and types outside
//! the framework tables, and a uniform declared with two types in the two stages.

use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

use super::bindings::{IoDecl, Located, SamplerDecl, SamplerKind, StageScan, UniformDecl};
use super::{
    diagnostic, label, legacy, rewrite, structs, AdaptOptions, AdaptProblem, DeclaredUniform, Input,
};
use crate::compiler::diagnostic::Diagnostic;
use crate::compiler::{FragmentOutput, Stage, TextureBinding, UniformSource, VaryingBinding};
use crate::interface::{self, GlslType};

/// `vec3`, `vec3[2]`, or a block's member list: what must agree across stages.
pub fn shape(d: &IoDecl) -> String {
    if d.is_block {
        let m: Vec<String> = d
            .members
            .iter()
            .map(|(n, t, _, _)| format!("{t} {n}"))
            .collect();
        let array = d.array.map(|n| format!("[{n}]")).unwrap_or_default();
        format!("{} {{ {} }}{array}", d.name, m.join("; "))
    } else {
        match d.array {
            Some(n) => format!("{}[{n}]", d.ty),
            None => d.ty.clone(),
        }
    }
}

pub fn varying_locations(list: &[IoDecl], declaration_order: bool) -> HashMap<String, u32> {
    let mut order: Vec<&IoDecl> = list.iter().collect();
    if !declaration_order {
        order.sort_by(|a, b| a.name.cmp(&b.name));
    }
    let mut next = 0u32;
    let mut out = HashMap::new();
    for d in order {
        if out.contains_key(&d.name) {
            continue;
        }
        if let Some(l) = d.location {
            out.insert(d.name.clone(), l);
            continue;
        }
        out.insert(d.name.clone(), next);
        next = next.saturating_add(d.slots);
    }
    out
}

/// The bindings of one input or output. `split_matrices`: a 1.50 stage, whose
/// matrix varyings the adapter passes as one vector per column.
pub fn push_varyings(out: &mut Vec<VaryingBinding>, d: &IoDecl, base: u32, split_matrices: bool) {
    let columns = rewrite::matrix_columns(&d.ty).filter(|_| split_matrices && d.array.is_none());
    if let (Some(n), false) = (columns, d.is_block) {
        let column_ty = [GlslType::Vec2, GlslType::Vec3, GlslType::Vec4][n - 2];
        for k in 0..n {
            out.push(VaryingBinding {
                name: format!("{}[{k}]", d.name),
                location: base + k as u32,
                ty: column_ty,
                interpolation: d.interpolation.clone(),
            });
        }
    } else if d.is_block {
        let mut loc = base;
        let elements = d.array.unwrap_or(1);
        for k in 0..elements {
            let block = match d.array {
                Some(_) => format!("{}[{k}]", d.name),
                None => d.name.clone(),
            };
            for (name, ty, _, slots) in &d.members {
                if let Some(t) = GlslType::from_name(ty) {
                    out.push(VaryingBinding {
                        name: format!("{block}.{name}"),
                        location: loc,
                        ty: t,
                        interpolation: d.interpolation.clone(),
                    });
                }
                loc = loc.saturating_add(*slots);
            }
        }
    } else if let Some(t) = GlslType::from_name(&d.ty) {
        out.push(VaryingBinding {
            name: d.name.clone(),
            location: base,
            ty: t,
            interpolation: d.interpolation.clone(),
        });
    }
}

/// Locations of the fragment outputs (declaration order) and the first one, or
/// the legacy `gl_FragColor`.
pub fn fragment_outputs(fs: &StageScan) -> (HashMap<String, u32>, FragmentOutput) {
    let locs = varying_locations(&fs.outputs, true);
    let first = fs
        .outputs
        .first()
        .map(|o| FragmentOutput {
            name: o.name.clone(),
            ty: GlslType::from_name(&o.ty).unwrap_or(GlslType::Vec4),
        })
        .unwrap_or(FragmentOutput {
            name: "gl_FragColor".into(),
            ty: GlslType::Vec4,
        });
    (locs, first)
}

/// Names and types against the framework tables.
/// A uniform the framework does not know that cannot be a user parameter (a
/// matrix without a value: a misspelt framework matrix draws nothing), or
/// one that is a letter or two from a framework name (a warning).
fn not_a_user_parameter(u: &UniformDecl) -> Option<AdaptProblem> {
    let names = interface::FRAMEWORK_UNIFORMS.iter().map(|f| f.name);
    let closest = crate::suggest::closest(&u.name, names).map(str::to_string);
    if u.ty.columns() > 1 && u.default.is_none() {
        return Some(AdaptProblem::UnknownMatrixUniform {
            name: u.name.clone(),
            ty: u.ty,
            suggestion: closest,
        });
    }
    let near = |f: &str| strsim::levenshtein(&u.name.to_lowercase(), &f.to_lowercase()) <= 2;
    closest
        .filter(|f| near(f))
        .map(|framework| AdaptProblem::NearFrameworkName {
            name: u.name.clone(),
            framework,
        })
}

/// The framework's rules for one stage: errors, and warnings about names
/// that are probably a framework name misspelt.
pub fn framework_checks(scan: &StageScan, stage: Stage) -> Vec<Located> {
    let mut errors = Vec::new();
    uniform_checks(scan, &mut errors);
    sampler_checks(scan, &mut errors);
    if stage == Stage::Fragment {
        fragment_output_checks(scan, &mut errors);
    }
    if stage == Stage::Vertex {
        vertex_input_checks(scan, &mut errors);
    }
    errors.extend(super::flow::framework(scan, stage));
    errors
}

/// Framework uniforms declared with the wrong type, the normal map declared
/// as a plain uniform, and uniforms that cannot be user parameters.
fn uniform_checks(scan: &StageScan, errors: &mut Vec<Located>) {
    for u in &scan.uniforms {
        if let Some(f) = interface::framework_uniform(&u.name) {
            if f.ty != u.ty {
                errors.push((
                    AdaptProblem::FrameworkUniformType {
                        name: u.name.clone(),
                        expected: f.ty,
                        found: u.ty.to_string(),
                    },
                    Some(u.span.clone()),
                ));
            }
        } else if u.name == interface::NORMAL_MAP {
            errors.push((
                AdaptProblem::NormalMapType {
                    name: u.name.clone(),
                },
                Some(u.span.clone()),
            ));
        } else if let Some(problem) = not_a_user_parameter(u) {
            errors.push((problem, Some(u.span.clone())));
        }
    }
}

/// Samplers named like framework uniforms, a normal map of the wrong type,
/// and samplers the framework does not bind.
fn sampler_checks(scan: &StageScan, errors: &mut Vec<Located>) {
    for s in &scan.samplers {
        if let Some(f) = interface::framework_uniform(&s.name) {
            errors.push((
                AdaptProblem::FrameworkUniformType {
                    name: s.name.clone(),
                    expected: f.ty,
                    found: s.kind.combined.into(),
                },
                Some(s.span.clone()),
            ));
        } else if s.name == interface::NORMAL_MAP && s.kind.combined != "sampler2D" {
            errors.push((
                AdaptProblem::NormalMapType {
                    name: s.name.clone(),
                },
                Some(s.span.clone()),
            ));
        } else if s.name != interface::NORMAL_MAP {
            errors.push((
                AdaptProblem::UnknownSampler {
                    name: s.name.clone(),
                },
                Some(s.span.clone()),
            ));
        }
    }
}

/// The fragment stage's single `vec3`/`vec4` output (or `gl_FragColor`).
fn fragment_output_checks(scan: &StageScan, errors: &mut Vec<Located>) {
    if let Some(extra) = scan.outputs.get(1) {
        errors.push((
            AdaptProblem::FragmentOutputCount {
                count: scan.outputs.len(),
            },
            Some(extra.span.clone()),
        ));
    }
    match scan.outputs.first() {
        Some(o) if !matches!(o.ty.as_str(), "vec3" | "vec4") || o.array.is_some() || o.is_block => {
            errors.push((
                AdaptProblem::FragmentOutputType {
                    name: o.name.clone(),
                    found: shape(o),
                },
                Some(o.span.clone()),
            ));
        }
        None if !rewrite::uses_frag_color(scan) => {
            errors.push((AdaptProblem::NoFragmentOutput, None));
        }
        _ => {}
    }
}

/// The vertex stage's inputs against the framework's vertex attributes:
/// name, type and any explicit location.
fn vertex_input_checks(scan: &StageScan, errors: &mut Vec<Located>) {
    for d in &scan.inputs {
        match interface::vertex_input(&d.name) {
            None => errors.push((
                AdaptProblem::UnknownVertexInput {
                    name: d.name.clone(),
                },
                Some(d.span.clone()),
            )),
            Some(v) if v.ty.name() != d.ty || d.array.is_some() => errors.push((
                AdaptProblem::VertexInputType {
                    name: d.name.clone(),
                    expected: v.ty,
                    found: shape(d),
                },
                Some(d.span.clone()),
            )),
            Some(v) if d.location.is_some_and(|l| l != v.location) => errors.push((
                AdaptProblem::VertexInputLocation {
                    name: d.name.clone(),
                    found: d.location.unwrap_or_default(),
                    expected: v.location,
                },
                Some(d.span.clone()),
            )),
            Some(_) => {}
        }
    }
}

/// A loose uniform's block member as the rewrite sees it: (member name,
/// declared type or element type, element count of an array).
pub type Member = (String, GlslType, Option<u32>);

pub type Gathered = (
    Vec<DeclaredUniform>,
    Vec<TextureBinding>,
    HashMap<String, Member>,
    HashMap<String, SamplerKind>,
);

/// The union of both stages' uniforms and samplers, in declaration order (vertex
/// first).
pub fn gather_uniforms(
    stages: &[(&Input, &StageScan, Stage)],
    opts: &AdaptOptions,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Gathered, Vec<Diagnostic>> {
    let all_idents: std::collections::BTreeSet<&str> = stages
        .iter()
        .flat_map(|(_, s, _)| s.idents.iter().copied())
        .collect();
    let renames = rewrite::keyword_renames(&stages.iter().map(|(_, s, _)| *s).collect::<Vec<_>>());
    let mut g = Gathering::default();
    for (si, (input, scan, stage)) in stages.iter().enumerate() {
        for u in &scan.uniforms {
            if let Some(bytes) = super::limits::uniform_too_large(u.ty, u.array) {
                let name = u.name.clone();
                let problem = AdaptProblem::UniformTooLarge { name, bytes };
                g.errors
                    .push(diagnostic(input, &problem, Some(u.span.clone())));
                continue;
            }
            g.uniform(stages, si, input, *stage, u, opts, &renames, &all_idents);
        }
        for s in &scan.samplers {
            g.sampler(stages, si, input, *stage, s);
        }
    }
    if !g.errors.is_empty() {
        return Err(g.errors);
    }
    warn_uninitialised(stages, &g.uniforms, warnings);
    let members = g
        .uniforms
        .iter()
        .map(|u| (u.name.clone(), (u.block_name.clone(), u.ty, u.array)))
        .collect();
    Ok((g.uniforms, g.textures, members, g.samplers))
}

/// The uniforms and samplers of both stages, gathered so far.
#[derive(Default)]
struct Gathering {
    errors: Vec<Diagnostic>,
    uniforms: Vec<DeclaredUniform>,
    /// Where each name was first declared: (stage index, span, type name).
    first_place: HashMap<String, (usize, Range<usize>, String)>,
    textures: Vec<TextureBinding>,
    uniform_index: HashMap<String, usize>,
    texture_index: HashMap<String, usize>,
    samplers: HashMap<String, SamplerKind>,
}

impl Gathering {
    /// A uniform: a new block member, the same member seen from the other
    /// stage, or a type conflict with its first declaration.
    #[allow(clippy::too_many_arguments)]
    fn uniform(
        &mut self,
        stages: &[(&Input, &StageScan, Stage)],
        si: usize,
        input: &Input,
        stage: Stage,
        u: &UniformDecl,
        opts: &AdaptOptions,
        renames: &BTreeMap<String, String>,
        all_idents: &std::collections::BTreeSet<&str>,
    ) {
        let element = u.structure.clone().unwrap_or_else(|| u.ty.to_string());
        let ty = match u.array {
            Some(n) => format!("{element}[{n}]"),
            None => element,
        };
        if self.first_place.contains_key(&u.name) {
            if self.conflicts(stages, input, &u.name, &ty, &u.span) {
                return;
            }
            let existing = self
                .uniform_index
                .get(&u.name)
                .and_then(|&k| self.uniforms.get_mut(k));
            if let Some(m) = existing {
                if !m.stages.contains(&stage) {
                    m.stages.push(stage);
                }
                m.spans.push((stage, u.span.clone()));
                if m.default.is_none() {
                    m.default = u.default.clone();
                }
            }
            return;
        }
        self.first_place
            .insert(u.name.clone(), (si, u.span.clone(), ty));
        let source = if !opts.free_interface && interface::framework_uniform(&u.name).is_some() {
            UniformSource::Framework
        } else {
            UniformSource::User
        };
        let adapted = renames
            .get(&u.name)
            .cloned()
            .unwrap_or_else(|| u.name.clone());
        let block_name = if u.ty.block_carrier() != u.ty {
            rewrite::fresh_name(&format!("{adapted}_u"), all_idents)
        } else {
            adapted
        };
        self.uniform_index
            .insert(u.name.clone(), self.uniforms.len());
        self.uniforms.push(DeclaredUniform {
            name: u.name.clone(),
            block_name,
            ty: u.ty,
            array: u.array,
            source,
            default: u.default.clone(),
            structure: u
                .structure
                .as_ref()
                .map(|name| structs::struct_type(stages[si].1, name)),
            stages: vec![stage],
            spans: vec![(stage, u.span.clone())],
        });
    }

    /// A sampler: a new texture binding, the same texture seen from the other
    /// stage, or a type conflict with its first declaration.
    fn sampler(
        &mut self,
        stages: &[(&Input, &StageScan, Stage)],
        si: usize,
        input: &Input,
        stage: Stage,
        s: &SamplerDecl,
    ) {
        if self.first_place.contains_key(&s.name) {
            if self.conflicts(stages, input, &s.name, s.kind.combined, &s.span) {
                return;
            }
            if let Some(t) = self
                .texture_index
                .get(&s.name)
                .and_then(|&k| self.textures.get_mut(k))
            {
                if !t.stages.contains(&stage) {
                    t.stages.push(stage);
                }
            }
            return;
        }
        self.first_place.insert(
            s.name.clone(),
            (si, s.span.clone(), s.kind.combined.to_string()),
        );
        self.samplers.insert(s.name.clone(), s.kind);
        let k = self.textures.len() as u32;
        self.texture_index
            .insert(s.name.clone(), self.textures.len());
        self.textures.push(TextureBinding {
            name: s.name.clone(),
            set: interface::UNIFORM_SET,
            texture_binding: interface::UNIFORM_BINDING + 1 + 2 * k,
            sampler_binding: interface::UNIFORM_BINDING + 2 + 2 * k,
            kind: s.kind.combined.to_string(),
            stages: vec![stage],
        });
    }

    /// Whether `name`, declared again as `ty` at `span`, has another type than
    /// its first declaration; if so, an error naming both places.
    fn conflicts(
        &mut self,
        stages: &[(&Input, &StageScan, Stage)],
        input: &Input,
        name: &str,
        ty: &str,
        span: &Range<usize>,
    ) -> bool {
        let Some((osi, ospan, oty)) = self.first_place.get(name) else {
            return false;
        };
        if oty == ty {
            return false;
        }
        let (vertex, fragment) = if *osi == 0 {
            (oty.clone(), ty.to_string())
        } else {
            (ty.to_string(), oty.clone())
        };
        let mut d = diagnostic(
            input,
            &AdaptProblem::UniformTypeConflict {
                name: name.to_string(),
                vertex,
                fragment,
            },
            Some(span.clone()),
        );
        d.labels.push(label(
            stages[*osi].0,
            ospan.clone(),
            format!("declared `{oty}` here"),
        ));
        self.errors.push(d);
        true
    }
}

/// A user parameter without an initialiser defaults to zero: a warning where
/// it is first declared.
fn warn_uninitialised(
    stages: &[(&Input, &StageScan, Stage)],
    uniforms: &[DeclaredUniform],
    warnings: &mut Vec<Diagnostic>,
) {
    for u in uniforms {
        // The compatibility matrices are the runner's to set.
        let builtin = super::legacy::builtin(&u.name).is_some();
        if u.source == UniformSource::User && u.default.is_none() && !builtin {
            let (stage, span) = u.spans[0].clone();
            if let Some((input, _, _)) = stages.iter().find(|(_, _, s)| *s == stage) {
                warnings.push(diagnostic(
                    input,
                    &AdaptProblem::NoInitialiser {
                        name: u.name.clone(),
                    },
                    Some(span),
                ));
            }
        }
    }
}

/// The uniform block and texture declarations of one stage: the same members,
/// types and bindings in both stages. A member only the other stage declares
/// gets a private name where this stage uses that name for something else
/// (offsets, not names, are what the stages share).
pub fn stage_header(
    uniforms: &[DeclaredUniform],
    textures: &[TextureBinding],
    samplers: &HashMap<String, SamplerKind>,
    renames: &BTreeMap<String, String>,
    scan: &StageScan,
    stage: Stage,
) -> String {
    let private = |name: &str, declared_here: bool| {
        if declared_here || !scan.idents.contains(name) {
            name.to_string()
        } else {
            rewrite::fresh_name(&format!("shadelab_unused_{name}"), &scan.idents)
        }
    };
    let mut header = structs::header_text(uniforms);
    if !uniforms.is_empty() {
        header.push_str(&format!(
            "layout(std140, set = {}, binding = {}) uniform ShadelabUniforms {{",
            interface::UNIFORM_SET,
            interface::UNIFORM_BINDING
        ));
        for u in uniforms {
            let name = private(&u.block_name, u.stages.contains(&stage));
            let array = u.array.map(|n| format!("[{n}]")).unwrap_or_default();
            let ty = match &u.structure {
                Some(s) => s.name.clone(),
                None => u.ty.block_carrier().to_string(),
            };
            header.push_str(&format!(" {ty} {name}{array};"));
        }
        header.push_str(" };");
    }
    let depth_modes = uniforms
        .iter()
        .any(|u| u.stages.contains(&stage) && u.name.starts_with(&legacy::depth_mode_uniform("")));
    if depth_modes {
        header.push_str(legacy::DEPTH_MODE_HELPER);
    }
    for t in textures {
        let Some(kind) = samplers.get(&t.name) else {
            continue;
        };
        // A struct's sampler member (`s.tex[0]`) is spelled by its path;
        // a keyword or array element by its rename.
        let name = match renames.get(&t.name) {
            _ if t.name.contains('.') => structs::leaf_ident(&t.name, &scan.idents),
            Some(renamed) => renamed.clone(),
            None => t.name.clone(),
        };
        let name = private(&name, t.stages.contains(&stage));
        header.push_str(&format!(
            " layout(set = {}, binding = {}) uniform {} {name}; layout(set = {}, binding = {}) uniform {} {name}_sampler;",
            t.set, t.texture_binding, kind.texture, t.set, t.sampler_binding, kind.sampler
        ));
    }
    header
}
