//! The interface edits of one stage: version, the shared uniform block and
//! texture bindings, explicit locations, sampler uses, bool uniforms, legacy
//! forms and identifiers that are keywords under Vulkan GLSL 450.
//!
//! In: a [`StageScan`] and the [`StagePlan`] the pair-level assignment made. Out:
//! the [`AdaptedStage`] (text + source map + renames) and deprecation warnings.
//! Refuses nothing: every check happened before; this only writes.

mod generic;
pub use generic::{frag_coord_conventions, viewport_uniform, FragCoordConventions};
mod legacy_uses;
mod locations;
mod matrix_varyings;
mod sampler_uses;
mod struct_samplers;
mod uniform_uses;

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::bindings::{sampler_kind, SamplerKind, StageScan, Version};
use super::declarations::{Item, Storage};
use super::legacy;
use super::legacy_state;
use super::naga_gaps;
use super::source_map::{apply, Edit};
use super::syntax::{Body, Stmt};
use super::{AdaptProblem, AdaptedStage, Located, StagePlan};
use crate::compiler::Stage;

/// The version of the adapted text. 440 rather than 450: naga takes both, every
/// built-in of GLSL 1.10 to 1.50 is in both, and glslang builds its built-in
/// tables for fewer stages under 440 (no mesh or task shaders): a fresh glslang
/// compiles a one-line shader in about half the CPU time, and that table build
/// is the slowest step of a cold compile.
pub const ADAPTED_VERSION: &str = "440";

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
const LEGACY_TEXTURE_FUNCTIONS: [(&str, &str); 22] = [
    ("texture1D", "texture"),
    ("texture2D", "texture"),
    ("texture3D", "texture"),
    ("textureCube", "texture"),
    ("texture1DLod", "textureLod"),
    ("texture2DLod", "textureLod"),
    ("texture3DLod", "textureLod"),
    ("textureCubeLod", "textureLod"),
    ("texture1DProj", "textureProj"),
    ("texture2DProj", "textureProj"),
    ("texture3DProj", "textureProj"),
    ("texture1DProjLod", "textureProjLod"),
    ("texture2DProjLod", "textureProjLod"),
    ("texture3DProjLod", "textureProjLod"),
    ("shadow1D", "texture"),
    ("shadow2D", "texture"),
    ("shadow1DLod", "textureLod"),
    ("shadow2DLod", "textureLod"),
    ("shadow1DProj", "textureProj"),
    ("shadow2DProj", "textureProj"),
    ("shadow1DProjLod", "textureProjLod"),
    ("shadow2DProjLod", "textureProjLod"),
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
        // A fragment stage's `gl_Color` is a varying, the vertex stage's an
        // attribute: `legacy_builtin_use` names the varying itself.
        for b in s
            .legacy
            .iter()
            .filter(|b| b.kind != legacy::Kind::FragmentInput)
        {
            out.entry(b.spelled.to_string())
                .or_insert_with(|| fresh_name(&legacy::adapted_name(b.name), &taken));
        }
        // The elements of a sampler array are samplers of their own.
        for (array, k) in s.samplers.iter().filter_map(|d| d.name.split_once('[')) {
            out.entry(format!("{array}[{k}")).or_insert_with(|| {
                fresh_name(&format!("{array}_{}", k.trim_end_matches(']')), &taken)
            });
        }
        for name in s
            .state
            .iter()
            .flat_map(|c| [Some(c.name), c.is_struct().then_some(c.ty)])
            .flatten()
        {
            out.entry(name.to_string())
                .or_insert_with(|| fresh_name(&legacy::adapted_name(name), &taken));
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

/// Whether the stage writes GL's built-in colour output: `gl_FragColor`, or
/// `gl_FragData` used only as `gl_FragData[0]` (the one colour output there is).
pub fn uses_frag_color(s: &StageScan) -> bool {
    s.idents.contains("gl_FragColor")
        || (s.idents.contains("gl_FragData") && frag_data_zero_only(s))
}

/// Whether every use of `gl_FragData` is `gl_FragData[0]`.
fn frag_data_zero_only(s: &StageScan) -> bool {
    let t = &s.toks;
    (0..t.toks.len())
        .filter(|&i| t.s(i) == "gl_FragData")
        .all(|i| t.s(i + 1) == "[" && t.s(i + 2) == "0" && t.s(i + 3) == "]")
}

/// Writes the adapted text of one stage: one pass per kind of edit, in order.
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
    let mut r = Rewrite::new(s, plan);
    if s.has_version {
        r.edits
            .push(Edit::replace(s.version_span.clone(), ADAPTED_VERSION));
    } else {
        // A generic file without `#version` (GLSL 1.10): before everything.
        r.early
            .push(Edit::insert(0, format!("#version {ADAPTED_VERSION}\n")));
    }
    let frag_color = plan.stage == Stage::Fragment && s.outputs.is_empty() && uses_frag_color(s);
    let frag_color_name = frag_color.then(|| fresh_name("shadelab_FragColor", &s.idents));
    r.header(frag_color_name.as_deref());
    r.remove_uniform_declarations();
    r.own_uniform_blocks();
    r.frag_coord_conventions();
    r.explicit_locations();
    let local_samplers = r.split_sampler_parameters();
    r.rewrite_uses(&local_samplers, frag_color_name.as_deref());
    r.clamp_vertex_colours();
    r.finish()
}

/// What the parameters of one function are, for the uses in it.
struct FunctionLocals {
    /// The function's name token and the last token of its body.
    first: usize,
    last: usize,
    /// Sampler parameters: name -> kind.
    samplers: HashMap<String, SamplerKind>,
    /// Struct parameters holding samplers: name -> struct type.
    sampler_structs: HashMap<String, String>,
}

/// The functions with bodies, in order.
type LocalSamplers = Vec<FunctionLocals>;

/// One stage being rewritten: the edits so far and what the student is told.
struct Rewrite<'s, 'a> {
    s: &'s StageScan<'a>,
    plan: &'s StagePlan,
    edits: Vec<Edit>,
    /// Edits that must come before others at the same place (a fragment stage
    /// assembles its matrix varyings before moved initialisers read them).
    early: Vec<Edit>,
    warnings: Vec<Located>,
    /// The deprecated forms already warned about: each is said once.
    warned: Vec<String>,
    /// (adapted, original) spellings, for messages about the adapted text.
    renames: Vec<(String, String)>,
    /// The uses before this token are rewritten already (a struct's sampler
    /// member replaced its whole path).
    skip_to: usize,
}

impl<'s, 'a> Rewrite<'s, 'a> {
    fn new(s: &'s StageScan<'a>, plan: &'s StagePlan) -> Self {
        Rewrite {
            s,
            plan,
            edits: Vec::new(),
            early: Vec::new(),
            warnings: Vec::new(),
            warned: Vec::new(),
            skip_to: 0,
            renames: plan
                .keyword_renames
                .iter()
                .map(|(o, a)| (a.clone(), o.clone()))
                .collect(),
        }
    }

    /// A deprecated form, warned about the first time it is seen; GLSL
    /// deprecated these forms in 1.30, and before that they are the language.
    fn deprecated(&mut self, old: &str, new: &str, span: std::ops::Range<usize>) {
        if self.s.declared_version < 130 {
            return;
        }
        if !self.warned.iter().any(|w| w == old) {
            self.warned.push(old.to_string());
            self.warnings.push((
                AdaptProblem::Deprecated {
                    old: old.into(),
                    new: new.to_string(),
                },
                Some(span),
            ));
        }
    }

    /// The pair's uniform block and texture bindings, the gl_FragColor output
    /// and the helpers for naga's gaps, before the first token (on its line, so
    /// that line numbers stay the student's).
    fn header(&mut self, frag_color_name: Option<&str>) {
        let (s, t) = (self.s, &self.s.toks);
        let gap = naga_gaps::close(s, self.plan);
        self.edits.extend(gap.edits);
        self.renames.extend(gap.renames);
        let mut header = self.plan.header.clone();
        if let Some(name) = frag_color_name {
            header.push_str(&format!(" layout(location = 0) out vec4 {name};"));
            self.renames.push((name.to_string(), "gl_FragColor".into()));
        }
        for b in &s.legacy {
            let (storage, locations) = match b.kind {
                legacy::Kind::Uniform => continue,
                legacy::Kind::VertexOutput => ("out", &self.plan.output_locations),
                _ => ("in", &self.plan.input_locations),
            };
            let name = match b.kind {
                legacy::Kind::FragmentInput => None,
                _ => self.plan.keyword_renames.get(b.spelled).cloned(),
            };
            let name = name.unwrap_or_else(|| legacy::adapted_name(b.name));
            let location = locations.get(b.name).copied().unwrap_or(0);
            let array = b.array.map(|n| format!("[{n}]")).unwrap_or_default();
            header.push_str(&format!(
                " layout(location = {location}) {storage} {} {name}{array};",
                b.ty.name()
            ));
        }
        header.push_str(&legacy_state::declarations(&s.state, |n| {
            let renamed = self.plan.keyword_renames.get(n).cloned();
            renamed.unwrap_or_else(|| legacy::adapted_name(n))
        }));
        header.push_str(&gap.helpers);
        let header = header.trim_start().to_string();
        if header.is_empty() {
            return;
        }
        if let Some(line) = conditional_before_first_token(s.text) {
            // The first token is inside `#ifdef GL_ES ... #endif` (or the
            // like): the header goes on a line of its own before that block.
            self.edits.push(Edit::insert(line, format!("{header}\n")));
            return;
        }
        match t.toks.first() {
            Some(first) => self.edits.push(Edit {
                range: first.span.start..first.span.start,
                pieces: vec![super::source_map::Piece::Text {
                    text: format!("{header} "),
                    anchor: first.span.clone(),
                }],
                local: false,
            }),
            None => self
                .edits
                .push(Edit::insert(s.text.len(), format!("\n{header}\n"))),
        }
    }

    /// Loose uniforms move into the block: their declarations go, and so do
    /// the definitions of the structs the header defines.
    fn remove_uniform_declarations(&mut self) {
        let t = &self.s.toks;
        for (_, def) in &self.s.structs {
            if self.plan.hoisted_structs.contains(&def.name) {
                self.edits
                    .push(Edit::replace(t.range(def.first, def.last), ""));
            }
        }
        for &idx in &self.s.uniform_items {
            if let Some(Item::Decl(d)) = self.s.items.get(idx) {
                self.edits.push(Edit::replace(t.range(d.first, d.last), ""));
            }
        }
    }

    /// Identifier uses, each handed to the first rule that takes it: what a
    /// name is comes from scope resolution (`syntax`), so a parameter or
    /// local keeps its own value wherever it hides a uniform, a sampler or a
    /// built-in. A stack of open brackets says which call an argument
    /// belongs to.
    fn rewrite_uses(&mut self, local_samplers: &LocalSamplers, frag_color_name: Option<&str>) {
        let (s, t) = (self.s, &self.s.toks);
        let mut removed = vec![false; t.toks.len()];
        for &idx in &s.uniform_items {
            if let Some(Item::Decl(d)) = s.items.get(idx) {
                removed[d.first.min(d.last)..=d.last.min(t.toks.len().saturating_sub(1))]
                    .iter_mut()
                    .for_each(|r| *r = true);
            }
        }
        let mut calls: Vec<(Option<String>, usize)> = Vec::new();
        let mut current = 0usize;
        for (i, &is_removed) in removed.iter().enumerate() {
            if i < self.skip_to {
                continue;
            }
            let word = t.s(i);
            match word {
                "(" | "[" | "{" => {
                    let callee =
                        (word == "(" && i > 0 && t.is_ident(i - 1)).then(|| t.s(i - 1).to_string());
                    calls.push((callee, 0));
                    continue;
                }
                ")" | "]" | "}" => {
                    calls.pop();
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
            if !t.is_ident(i) || is_removed {
                continue;
            }
            while current < local_samplers.len() && local_samplers[current].last < i {
                current += 1;
            }
            let locals = local_samplers
                .get(current)
                .filter(|l| l.first <= i && i <= l.last);
            let (structs, samplers) = (
                locals.map(|l| &l.sampler_structs),
                locals.map(|l| &l.samplers),
            );
            let taken = if s.names.is_local(i) {
                // Only a parameter of sampler type (or of a struct type
                // holding samplers) has a rule of its own.
                s.names.is_parameter(i)
                    && (self.struct_sampler_use(i, structs, calls.last(), false)
                        || self.sampler_use(i, samplers, calls.last(), false))
            } else {
                self.struct_sampler_use(i, structs, calls.last(), true)
                    || self.sampler_use(i, samplers, calls.last(), true)
                    || self.bool_member_use(i)
                    || self.frag_color_use(i, frag_color_name)
                    || self.frag_coord_use(i)
                    || self.vertex_index_use(i)
                    || self.legacy_builtin_use(i)
                    || self.vertex_texture_use(i)
                    || self.legacy_function_use(i)
            };
            if !taken {
                self.keyword_use(i);
            }
        }
    }

    fn after_dot(&self, i: usize) -> bool {
        i > 0 && self.s.toks.s(i - 1) == "."
    }

    fn called(&self, i: usize) -> bool {
        self.s.toks.s(i + 1) == "("
    }

    /// `gl_FragColor` as the declared output that stands in for it.
    fn frag_color_use(&mut self, i: usize, frag_color_name: Option<&str>) -> bool {
        let t = &self.s.toks;
        match frag_color_name {
            Some(name) if t.s(i) == "gl_FragColor" => {
                self.deprecated("gl_FragColor", "a declared `out vec4`", t.span(i));
                self.edits.push(Edit::replace(t.span(i), name));
                true
            }
            Some(name) if t.s(i) == "gl_FragData" && t.s(i + 2) == "0" => {
                self.deprecated("gl_FragData", "a declared `out vec4`", t.span(i));
                let whole = t.span(i).start..t.span(i + 3).end;
                self.edits.push(Edit::replace(whole, name));
                true
            }
            _ => false,
        }
    }

    /// An identifier Vulkan GLSL 450 reserves, renamed (a 450 type name only
    /// where it is not called).
    fn keyword_use(&mut self, i: usize) {
        let (t, word) = (&self.s.toks, self.s.toks.s(i));
        if let Some(new) = self.plan.keyword_renames.get(word) {
            if !(TYPES_450.contains(&word) && self.called(i)) {
                self.edits.push(Edit::replace(t.span(i), new.clone()));
            }
        }
    }

    fn finish(mut self) -> (AdaptedStage, Vec<Located>) {
        self.early.extend(self.edits);
        let (text, source_map) = apply(self.s.text, self.early);
        self.renames.sort();
        self.renames.dedup();
        (
            AdaptedStage {
                stage: self.plan.stage,
                text,
                source_map,
                renames: self.renames,
            },
            self.warnings,
        )
    }
}

/// Where the line starts of the first preprocessor conditional (`#if`,
/// `#ifdef`, `#ifndef`) that is open at the stage's first token, if one is:
/// a header put before that token could be compiled out.
fn conditional_before_first_token(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut opened_at = None;
    for t in super::lex::tokenize(text) {
        if t.kind != super::lex::TokenKind::Preprocessor {
            if t.is_trivia() {
                continue;
            }
            return opened_at.filter(|_| depth > 0);
        }
        let body = text[t.span.clone()].trim_start_matches('#').trim_start();
        let word = body.split(|c: char| !c.is_ascii_alphanumeric()).next();
        match word.unwrap_or("") {
            "if" | "ifdef" | "ifndef" => {
                if depth == 0 {
                    opened_at = Some(text[..t.span.start].rfind('\n').map_or(0, |n| n + 1));
                }
                depth += 1;
            }
            "endif" => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// The column count of a square matrix type.
pub fn matrix_columns(ty: &str) -> Option<usize> {
    match ty {
        "mat2" => Some(2),
        "mat3" => Some(3),
        "mat4" => Some(4),
        _ => None,
    }
}

/// The body of `main`, as parsed.
fn main_body<'s>(s: &'s StageScan) -> Option<&'s Body> {
    s.functions
        .get("main")?
        .iter()
        .find_map(|&fi| match s.items.get(fi) {
            Some(Item::Function(f)) if f.body.is_some() => s.body(f),
            _ => None,
        })
}

/// `text` (statements) wherever the function with `body` ends: before each
/// `return` (in braces with it) and before its `}`.
fn at_every_end(s: &StageScan, body: &Body, text: &str, edits: &mut Vec<Edit>) {
    let t = &s.toks;
    body.each_stmt(&mut |stmt| {
        if let Stmt::Jump { kw, semi, .. } = stmt {
            if t.s(*kw) == "return" {
                edits.push(Edit::insert(t.span(*kw).start, format!("{{{text} ")));
                edits.push(Edit::insert(t.span(*semi).end, " }"));
            }
        }
    });
    edits.push(Edit::insert(t.span(body.close).start, format!("{text} ")));
}
