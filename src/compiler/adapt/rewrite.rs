//! The interface edits of one stage: version, the shared uniform block and
//! texture bindings, explicit locations, sampler uses, bool uniforms, legacy
//! forms and identifiers that are keywords under Vulkan GLSL 450.
//!
//! In: a [`StageScan`] and the [`StagePlan`] the pair-level assignment made. Out:
//! the [`AdaptedStage`] (text + source map + renames) and deprecation warnings.
//! Refuses nothing: every check happened before; this only writes.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::bindings::{sampler_kind, SamplerKind, StageScan, Version};
use super::declarations::{Item, Storage};
use super::gaps;
use super::source_map::{apply, Edit};
use super::{AdaptProblem, AdaptedStage, Located, StagePlan};
use crate::compiler::Stage;
use crate::interface::GlslType;

/// Identifiers that GLSL 1.50 allows but Vulkan GLSL 450 reserves.
const KEYWORDS_450: [&str; 22] = [
    "sample",
    "sampler",
    "buffer",
    "input",
    "output",
    "filter",
    "common",
    "partition",
    "active",
    "subroutine",
    "resource",
    "shared",
    "superp",
    "precise",
    "coherent",
    "volatile",
    "restrict",
    "readonly",
    "writeonly",
    "atomic_uint",
    "patch",
    "samplerShadow",
];

/// Names of 450 types and built-ins that a 1.50 shader may use as variables:
/// renamed only where they are not called.
const TYPES_450: [&str; 8] = [
    "texture",
    "texture1D",
    "texture2D",
    "texture3D",
    "textureCube",
    "texture2DArray",
    "subpassInput",
    "texture2DRect",
];

/// Legacy texture functions and their GLSL 1.50 names.
const LEGACY_TEXTURE_FUNCTIONS: [(&str, &str); 10] = [
    ("texture1D", "texture"),
    ("texture2D", "texture"),
    ("texture3D", "texture"),
    ("textureCube", "texture"),
    ("texture2DLod", "textureLod"),
    ("texture2DProj", "textureProj"),
    ("texture2DProjLod", "textureProjLod"),
    ("textureCubeLod", "textureLod"),
    ("shadow2D", "texture"),
    ("texture3DLod", "textureLod"),
];

/// A name like `base` that none of `taken` uses.
pub fn fresh_name(base: &str, taken: &BTreeSet<&str>) -> String {
    let mut name = base.to_string();
    while taken.contains(name.as_str()) {
        name.push('_');
    }
    name
}

/// original -> adapted, for the identifiers of these stages that 450 reserves.
pub fn keyword_renames(scans: &[&StageScan]) -> BTreeMap<String, String> {
    let taken: BTreeSet<&str> = scans
        .iter()
        .flat_map(|s| s.idents.iter().copied())
        .collect();
    let mut out = BTreeMap::new();
    for s in scans {
        if s.version != Version::Glsl150 {
            continue;
        }
        for (i, t) in s.toks.toks.iter().enumerate() {
            let word = &s.text[t.span.clone()];
            let reserved = KEYWORDS_450.contains(&word)
                || (TYPES_450.contains(&word) && s.toks.s(i + 1) != "(");
            if reserved && !out.contains_key(word) {
                out.insert(word.to_string(), fresh_name(&format!("{word}_"), &taken));
            }
        }
    }
    out
}

pub fn uses_frag_color(s: &StageScan) -> bool {
    s.idents.contains("gl_FragColor")
}

/// Writes the adapted text of one stage.
pub fn adapt(s: &StageScan, plan: &StagePlan) -> (AdaptedStage, Vec<Located>) {
    if s.version == Version::Vulkan450 {
        let (text, source_map) = apply(s.text, Vec::new());
        let stage = AdaptedStage {
            stage: plan.stage,
            text,
            source_map,
            renames: Vec::new(),
        };
        return (stage, Vec::new());
    }
    let t = &s.toks;
    let mut edits = Vec::new();
    let mut warnings: Vec<Located> = Vec::new();
    let mut renames: Vec<(String, String)> = plan
        .keyword_renames
        .iter()
        .map(|(o, a)| (a.clone(), o.clone()))
        .collect();
    let mut warned: Vec<String> = Vec::new();
    let mut deprecated = |old: &str, new: &str, span, warnings: &mut Vec<Located>| {
        if !warned.iter().any(|w| w == old) {
            warned.push(old.to_string());
            warnings.push((
                AdaptProblem::Deprecated {
                    old: old.into(),
                    new: new.into(),
                },
                Some(span),
            ));
        }
    };
    edits.push(Edit::replace(s.version_span.clone(), "450"));

    let frag_color = plan.stage == Stage::Fragment && s.outputs.is_empty() && uses_frag_color(s);
    let frag_color_name = frag_color.then(|| fresh_name("shadelab_FragColor", &s.idents));
    let gap = gaps::close(s, plan);
    edits.extend(gap.edits);
    renames.extend(gap.renames);

    let mut header = plan.header.clone();
    if let Some(name) = &frag_color_name {
        header.push_str(&format!(" layout(location = 0) out vec4 {name};"));
        renames.push((name.clone(), "gl_FragColor".into()));
    }
    header.push_str(&gap.helpers);
    let header = header.trim_start().to_string();
    if !header.is_empty() {
        match t.toks.first() {
            Some(first) => edits.push(Edit {
                range: first.span.start..first.span.start,
                pieces: vec![super::source_map::Piece::Text {
                    text: format!("{header} "),
                    anchor: first.span.clone(),
                }],
                local: false,
            }),
            None => edits.push(Edit::insert(s.text.len(), format!("\n{header}\n"))),
        }
    }

    for &idx in &s.uniform_items {
        if let Some(Item::Decl(d)) = s.items.get(idx) {
            edits.push(Edit::replace(t.range(d.first, d.last), ""));
        }
    }

    // Inputs and outputs: explicit locations, one declaration per declarator.
    for item in &s.items {
        let Item::Decl(d) = item else { continue };
        let is_input = match (d.storage, plan.stage) {
            (Storage::In | Storage::Attribute, _) | (Storage::Varying, Stage::Fragment) => true,
            (Storage::Out, _) | (Storage::Varying, Stage::Vertex) => false,
            _ => continue,
        };
        let storage = if is_input { "in" } else { "out" };
        if let Some(st) = d.storage_tok {
            let word = t.s(st);
            if word == "attribute" || word == "varying" {
                deprecated(word, storage, t.span(st), &mut warnings);
                edits.push(Edit::replace(t.span(st), storage));
            }
        }
        if d.layout {
            continue;
        }
        let locs = if is_input {
            &plan.input_locations
        } else {
            &plan.output_locations
        };
        let location = |name: &str| locs.get(name).copied().unwrap_or(0);
        if let Some(b) = &d.block {
            edits.push(Edit::insert(
                t.span(d.first).start,
                format!("layout(location = {}) ", location(&b.name)),
            ));
            continue;
        }
        let qualifiers: Vec<&str> = (d.first..d.ty_tok)
            .map(|i| match t.s(i) {
                "attribute" | "varying" | "in" | "out" => storage,
                w => w,
            })
            .collect();
        let qualifiers = qualifiers.join(" ");
        for (k, decl) in d.declarators.iter().enumerate() {
            let layout = format!("layout(location = {}) ", location(&decl.name));
            if k == 0 {
                edits.push(Edit::insert(t.span(d.first).start, layout));
            } else {
                let comma = d.declarators[k - 1].end_tok;
                let spaced = s.text[t.span(comma).end..].starts_with(char::is_whitespace);
                let sep = if spaced { "" } else { " " };
                edits.push(Edit::replace(
                    t.span(comma),
                    format!("; {layout}{qualifiers} {}{sep}", d.ty),
                ));
            }
        }
    }

    // Function parameters of sampler type become a texture + sampler pair.
    let mut local_samplers: Vec<(usize, usize, HashMap<String, SamplerKind>)> = Vec::new();
    for item in &s.items {
        let Item::Function(f) = item else { continue };
        let mut params = HashMap::new();
        for p in &f.params {
            let Some(kind) = sampler_kind(&p.ty) else {
                continue;
            };
            match (p.name.as_ref(), p.name_tok) {
                (Some(n), Some(nt)) => {
                    let adapted = plan.keyword_renames.get(n).unwrap_or(n);
                    edits.push(Edit::replace(
                        t.range(p.ty_tok, nt),
                        format!(
                            "{} {adapted}, {} {adapted}_sampler",
                            kind.texture, kind.sampler
                        ),
                    ));
                    params.insert(n.clone(), kind);
                }
                _ => edits.push(Edit::replace(
                    t.span(p.ty_tok),
                    format!("{}, {}", kind.texture, kind.sampler),
                )),
            }
        }
        if let Some((open, close)) = f.body {
            local_samplers.push((f.name_tok, close.max(open), params));
        }
    }

    // Identifier uses, with a stack of open brackets to know which call an
    // argument belongs to.
    let mut removed = vec![false; t.toks.len()];
    for &idx in &s.uniform_items {
        if let Some(Item::Decl(d)) = s.items.get(idx) {
            removed[d.first.min(d.last)..=d.last.min(t.toks.len().saturating_sub(1))]
                .iter_mut()
                .for_each(|r| *r = true);
        }
    }
    let mut calls: Vec<(Option<String>, usize)> = Vec::new();
    // Names a parameter or local declaration takes over from a bool uniform,
    // per open brace: those uses are the local's, not the uniform's.
    let mut scopes: Vec<Vec<&str>> = Vec::new();
    let body_params: HashMap<usize, Vec<&str>> = s
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Function(f) => f.body.map(|(open, _)| {
                (
                    open,
                    f.params.iter().filter_map(|p| p.name.as_deref()).collect(),
                )
            }),
            _ => None,
        })
        .collect();
    let mut current = 0usize;
    for (i, &is_removed) in removed.iter().enumerate() {
        let word = t.s(i);
        match word {
            "(" | "[" | "{" => {
                let callee =
                    (word == "(" && i > 0 && t.is_ident(i - 1)).then(|| t.s(i - 1).to_string());
                calls.push((callee, 0));
                if word == "{" {
                    scopes.push(body_params.get(&i).cloned().unwrap_or_default());
                }
                continue;
            }
            ")" | "]" | "}" => {
                calls.pop();
                if word == "}" {
                    scopes.pop();
                }
                continue;
            }
            "," => {
                if let Some(top) = calls.last_mut() {
                    top.1 += 1;
                }
                continue;
            }
            _ => {}
        }
        if !t.is_ident(i) {
            continue;
        }
        let after_dot = i > 0 && t.s(i - 1) == ".";
        while current < local_samplers.len() && local_samplers[current].1 < i {
            current += 1;
        }
        let locals = local_samplers
            .get(current)
            .filter(|(a, b, _)| *a <= i && i <= *b)
            .map(|l| &l.2);
        let called = t.s(i + 1) == "(";
        if is_removed {
            continue;
        }
        let sampler = locals
            .and_then(|l| l.get(word))
            .or_else(|| plan.samplers.get(word))
            .copied();
        if let (Some(kind), false, false) = (sampler, after_dot, called) {
            if is_declaration_name(s, i) {
                continue;
            }
            let name = plan.keyword_renames.get(word).map_or(word, String::as_str);
            let whole_arg = matches!(t.s(i - 1), "(" | ",") && matches!(t.s(i + 1), ")" | ",");
            let to_user_function = calls.last().and_then(|(callee, arg)| {
                let callee = callee.as_ref()?;
                let overloads = s.functions.get(callee)?;
                overloads.iter().find_map(|&fi| match s.items.get(fi) {
                    Some(Item::Function(f)) => f
                        .params
                        .get(*arg)
                        .filter(|p| sampler_kind(&p.ty).is_some())
                        .map(|_| ()),
                    _ => None,
                })
            });
            let text = if whole_arg && to_user_function.is_some() {
                format!("{name}, {name}_sampler")
            } else {
                format!("{}({name}, {name}_sampler)", kind.combined)
            };
            edits.push(Edit::replace(t.span(i), text));
            continue;
        }
        if let (Some((member, ty)), false) = (plan.members.get(word), after_dot) {
            let declared = is_declaration_name(s, i);
            if declared {
                if let Some(scope) = scopes.last_mut() {
                    scope.push(word);
                }
            }
            let shadowed = declared || scopes.iter().any(|sc| sc.contains(&word));
            if ty.block_carrier() != *ty && !shadowed {
                edits.push(Edit::replace(t.span(i), format!("{}({member})", ty.name())));
                renames.push((member.clone(), word.to_string()));
                continue;
            }
        }
        if let Some(name) = &frag_color_name {
            if word == "gl_FragColor" {
                deprecated(
                    "gl_FragColor",
                    "an `out vec4` declaration",
                    t.span(i),
                    &mut warnings,
                );
                edits.push(Edit::replace(t.span(i), name.clone()));
                continue;
            }
        }
        if called && plan.stage == Stage::Vertex && !s.functions.contains_key(word) {
            // `texture(s, uv)` in a vertex shader samples level 0 (there are no
            // derivatives); naga refuses the implicit form there, so say it.
            let legacy = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .find(|(old, new)| *old == word && *new == "texture");
            if word == "texture" || legacy.is_some() {
                let close = t.matching(i + 1);
                let mut args = 0;
                let mut k = i + 2;
                while k < close {
                    k = t.find_at_depth0(k, close, |w| w == ",") + 1;
                    args += 1;
                }
                if args == 2 {
                    if legacy.is_some() {
                        deprecated(word, "texture", t.span(i), &mut warnings);
                    }
                    edits.push(Edit::replace(t.span(i), "textureLod"));
                    edits.push(Edit::insert(t.span(close).start, ", 0.0"));
                    continue;
                }
            }
        }
        if called {
            if let Some((_, new)) = LEGACY_TEXTURE_FUNCTIONS
                .iter()
                .find(|(old, _)| *old == word)
            {
                if !s.functions.contains_key(word) {
                    deprecated(word, new, t.span(i), &mut warnings);
                    edits.push(Edit::replace(t.span(i), *new));
                    continue;
                }
            }
        }
        if let Some(new) = plan.keyword_renames.get(word) {
            if !(TYPES_450.contains(&word) && called) {
                edits.push(Edit::replace(t.span(i), new.clone()));
            }
        }
    }
    let (text, source_map) = apply(s.text, edits);
    renames.sort();
    renames.dedup();
    (
        AdaptedStage {
            stage: plan.stage,
            text,
            source_map,
            renames,
        },
        warnings,
    )
}

/// Whether token `i` is the name in a local declaration (`vec3 name = ...`), so
/// a local that shadows a uniform keeps its name.
fn is_declaration_name(s: &StageScan, i: usize) -> bool {
    let t = &s.toks;
    i > 0
        && t.is_ident(i - 1)
        && (GlslType::from_name(t.s(i - 1)).is_some() || sampler_kind(t.s(i - 1)).is_some())
}
