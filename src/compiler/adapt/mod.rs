//! GLSL 1.50 -> Vulkan GLSL 450: the text naga and glslang compile, the interface
//! the adapter assigned, and the map back to the student's bytes.
//!
//! In: a vertex and a fragment [`ShaderSource`] (or one stage alone) as the student
//! wrote them. Out: an [`AdaptedPair`]: for each stage Vulkan GLSL 450 text with
//! explicit locations and bindings, loose uniforms gathered into one std140 block,
//! samplers split into texture + sampler, naga's gaps closed, and a [`SourceMap`];
//! plus the [`DeclaredInterface`] and warnings. Refuses, with [`Diagnostic`]s on the
//! student's lines: non-UTF-8 text, a missing or non-1.50 `#version`, names and
//! types outside the framework interface (`crate::interface`), and link errors
//! between the stages. Syntax errors are left for the compilers, whose positions
//! the source map takes home. Never panics, on any input.
//!
//! The steps, one file each: `lex` (tokens with spans), `declarations` (global
//! items), `bindings` (what a stage declares), `assign` (one interface for both
//! stages), `rewrite` (the interface edits),
//! `naga_gaps` (naga's missing features, closed in the text), `source_map` (edits ->
//! text + map).

mod assign;
mod bindings;
mod constants;
mod declarations;
mod flow;
mod legacy;
mod legacy_state;
pub mod lex;
mod limits;
mod naga_gaps;
mod problem;
mod rewrite;
mod source_map;
mod spec_rules;
mod structs;
mod syntax;
#[cfg(test)]
mod tests;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::ops::Range;

pub use legacy::depth_mode_uniform;
pub use problem::AdaptProblem;
pub use rewrite::viewport_uniform;
pub use source_map::SourceMap;

use super::diagnostic::{Diagnostic, Label};
use super::preprocess::{preprocess, PpProblem, Preprocessed};
use super::{
    FragmentOutput, InputBinding, ShaderSource, Stage, TextureBinding, UniformSource,
    VaryingBinding,
};
use crate::interface::{self, GlslType};
use assign::{
    fragment_outputs, framework_checks, gather_uniforms, push_varyings, shape, stage_header,
    varying_locations,
};
use bindings::{IoDecl, Located, SamplerKind, StageScan, Version};

/// How strictly the framework interface is enforced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdaptOptions {
    /// Any GLSL 1.50 file: inputs and varyings get locations in declaration
    /// order, every loose uniform is a user uniform, no framework checks.
    pub free_interface: bool,
}

/// One stage, adapted.
#[derive(Debug, Clone)]
pub struct AdaptedStage {
    pub stage: Stage,
    /// Vulkan GLSL 450 that naga and glslang -V accept.
    pub text: String,
    pub source_map: SourceMap,
    /// Identifiers the adapted text spells differently: (adapted, original), e.g.
    /// (`sample_`, `sample`), (`shadelab_modf`, `modf`). See [`AdaptedStage::original_names`].
    pub renames: Vec<(String, String)>,
}

impl AdaptedStage {
    /// A compiler message about the adapted text, with the student's spellings of
    /// renamed identifiers put back.
    pub fn original_names(&self, message: &str) -> String {
        let mut out = String::with_capacity(message.len());
        let bytes = message.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i].is_ascii_alphabetic() || bytes[i] == b'_' {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                let word = &message[start..i];
                match self.renames.iter().find(|(a, _)| a == word) {
                    Some((_, orig)) => out.push_str(orig),
                    None => out.push_str(word),
                }
            } else {
                let ch = message[i..].chars().next().unwrap_or('\u{fffd}');
                out.push(ch);
                i += ch.len_utf8().max(1);
            }
        }
        out
    }
}

/// A loose uniform of either stage, as a member of the std140 block.
#[derive(Debug, Clone, PartialEq)]
pub struct DeclaredUniform {
    /// The student's name.
    pub name: String,
    /// The member's name in the block (differs for bool uniforms, carried as
    /// uint in `NAME_u`, and for names that are keywords under 450).
    pub block_name: String,
    /// The type as declared, or an array's element type (bool stays bool; the
    /// block carries it as uint).
    pub ty: GlslType,
    /// The element count of an array (free interface only): a std140 array,
    /// every element on a 16-byte stride.
    pub array: Option<u32>,
    pub source: UniformSource,
    /// The initialiser's value, scalar components in column-major order,
    /// element after element for an array.
    pub default: Option<Vec<f64>>,
    /// A struct uniform (free interface): its type; `ty` is then a placeholder.
    pub structure: Option<structs::StructType>,
    pub stages: Vec<Stage>,
    /// Where each stage declares it, in that stage's original text.
    pub spans: Vec<(Stage, Range<usize>)>,
}

/// What the adapter assigned; the driver checks the compilers' reflection
/// against it.
#[derive(Debug, Clone, PartialEq)]
pub struct DeclaredInterface {
    pub vertex_inputs: Vec<InputBinding>,
    /// Interface-block members are named `Block.member`.
    pub varyings: Vec<VaryingBinding>,
    /// In block member order.
    pub uniforms: Vec<DeclaredUniform>,
    pub textures: Vec<TextureBinding>,
    pub fragment_output: FragmentOutput,
}

/// What one stage alone declares (`adapt_stage`).
#[derive(Debug, Clone, PartialEq)]
pub struct StageInterface {
    /// Vertex stage: vertex inputs; fragment stage: the varyings it reads.
    pub inputs: Vec<VaryingBinding>,
    /// Vertex stage: varyings; fragment stage: colour outputs.
    pub outputs: Vec<VaryingBinding>,
    pub uniforms: Vec<DeclaredUniform>,
}

/// A pair, adapted.
#[derive(Debug, Clone)]
pub struct AdaptedPair {
    pub vertex: AdaptedStage,
    pub fragment: AdaptedStage,
    /// What the adapter assigned; the driver checks naga's/glslang's reflection
    /// against it and builds the PairInterface from reflection + this.
    pub declared: DeclaredInterface,
    /// Deprecations, uniforms without initialiser, ...
    pub warnings: Vec<Diagnostic>,
}

/// One source file, decoded and preprocessed, with what diagnostics need.
struct Input<'a> {
    src: &'a ShaderSource,
    /// The student's text.
    source: &'a str,
    /// What the adapter reads: `pre`'s text, or `source` itself before
    /// preprocessing.
    text: &'a str,
    /// The preprocessed stage: its text, map back to `source` and respelled
    /// words.
    pre: Option<&'a Preprocessed>,
    /// Byte offsets of line starts in `source`, computed on the first diagnostic.
    line_starts: std::cell::OnceCell<Vec<usize>>,
}

impl<'a> Input<'a> {
    fn new(src: &'a ShaderSource, source: &'a str) -> Input<'a> {
        Input {
            src,
            source,
            text: source,
            pre: None,
            line_starts: std::cell::OnceCell::new(),
        }
    }

    fn preprocessed(src: &'a ShaderSource, source: &'a str, pre: &'a Preprocessed) -> Input<'a> {
        Input {
            text: &pre.text,
            pre: Some(pre),
            ..Input::new(src, source)
        }
    }

    /// A span of the text the adapter reads -> the student's bytes.
    fn to_source(&self, span: Range<usize>) -> Range<usize> {
        match self.pre {
            Some(p) => p.map.range_to_source(span),
            None => span,
        }
    }

    /// 1-based line and byte column of `offset` in the student's text.
    fn line_column(&self, offset: usize) -> (usize, usize) {
        let starts = self.line_starts.get_or_init(|| {
            std::iter::once(0)
                .chain(self.source.match_indices('\n').map(|(i, _)| i + 1))
                .collect()
        });
        let offset = offset.min(self.source.len());
        let line = starts.partition_point(|&s| s <= offset).max(1);
        (line, offset - starts[line - 1] + 1)
    }

    /// An adapted stage whose map ends in the student's bytes.
    fn home(&self, mut stage: AdaptedStage) -> AdaptedStage {
        if let Some(pre) = self.pre {
            stage.source_map = stage
                .source_map
                .through(&pre.map, pre.text.len(), self.source);
            stage.renames.extend(pre.renamed.iter().cloned());
        }
        stage
    }

    /// "in the expansion of `NAME` (defined at L:C)", where `span` (in the
    /// text the adapter reads) comes from a macro.
    fn expansion_note(&self, span: &Range<usize>) -> Option<String> {
        let e = self.pre?.map.expansion_at(span.start)?;
        Some(expansion_note(e, self.source))
    }
}

/// The note a diagnostic inside a macro's expansion carries.
pub fn expansion_note(e: &crate::compiler::preprocess::Expansion, source: &str) -> String {
    let before = &source[..e.defined.start.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    format!(
        "in the expansion of `{}` (defined at {line}:{column})",
        e.name
    )
}

fn diagnostic(input: &Input, problem: &AdaptProblem, span: Option<Range<usize>>) -> Diagnostic {
    let mut notes = problem.notes();
    notes.extend(span.as_ref().and_then(|s| input.expansion_note(s)));
    let span = span.map(|s| input.to_source(s));
    let (line, column) = match &span {
        Some(s) => {
            let (l, c) = input.line_column(s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    Diagnostic {
        severity: problem.severity(),
        origin: problem.origin(),
        message: problem.to_string(),
        file: input.src.path.clone(),
        span,
        line,
        column,
        labels: Vec::new(),
        notes,
    }
}

fn label(input: &Input, span: Range<usize>, message: impl Into<String>) -> Label {
    Label {
        file: input.src.path.clone(),
        span: input.to_source(span),
        message: message.into(),
    }
}

/// The preprocessor's problems as diagnostics on the student's file.
fn preprocessor_diagnostics(input: &Input, problems: Vec<PpProblem>) -> Vec<Diagnostic> {
    problems
        .into_iter()
        .map(|p| {
            let problem = AdaptProblem::Preprocessor {
                message: p.message,
                warning: p.warning,
            };
            let mut d = diagnostic(input, &problem, Some(p.span));
            if let Some((span, message)) = p.related {
                d.labels.push(label(input, span, message));
            }
            d
        })
        .collect()
}

/// Decodes and preprocesses a stage: (the student's text, the preprocessed
/// stage) or its diagnostics.
fn read(src: &ShaderSource) -> Result<(&str, Preprocessed), Vec<Diagnostic>> {
    let source = decode(src)?;
    preprocess(source)
        .map(|p| (source, p))
        .map_err(|problems| preprocessor_diagnostics(&Input::new(src, source), problems))
}

fn decode(src: &ShaderSource) -> Result<&str, Vec<Diagnostic>> {
    std::str::from_utf8(&src.bytes).map_err(|e| {
        let offset = e.valid_up_to();
        let text = std::str::from_utf8(&src.bytes[..offset]).unwrap_or("");
        vec![diagnostic(
            &Input::new(src, text),
            &AdaptProblem::NotUtf8 { offset },
            Some(offset..offset + 1),
        )]
    })
}

fn located(input: &Input, errors: Vec<Located>) -> Vec<Diagnostic> {
    errors
        .into_iter()
        .map(|(p, s)| diagnostic(input, &p, s))
        .collect()
}

/// (errors, warnings).
fn split_severity(found: Vec<Diagnostic>) -> (Vec<Diagnostic>, Vec<Diagnostic>) {
    found.into_iter().partition(Diagnostic::is_error)
}

/// What the pair-level assignment decided for one stage's rewrite.
pub(crate) struct StagePlan {
    pub stage: Stage,
    /// Locations of this stage's inputs and outputs, by declared name.
    pub input_locations: HashMap<String, u32>,
    pub output_locations: HashMap<String, u32>,
    /// The uniform block and texture declarations (same layout in both stages).
    pub header: String,
    /// Loose uniform name -> (member name, declared or element type, array length).
    pub members: HashMap<String, assign::Member>,
    /// Sampler name -> its kind.
    pub samplers: HashMap<String, SamplerKind>,
    /// Keyword renames shared by both stages: original -> adapted.
    pub keyword_renames: BTreeMap<String, String>,
    /// The binding (in set 1) of each of the student's own uniform blocks
    /// (generic files), by block name: the same in both stages.
    pub block_bindings: BTreeMap<String, u32>,
    /// The structs the header defines, whose own definitions go.
    pub hoisted_structs: Vec<String>,
    /// Fragment inputs that no vertex output feeds and the stage never reads:
    /// GL links such a pair, so they become private globals.
    pub unread_inputs: BTreeSet<String>,
}

/// Bindings for the student's own uniform blocks of these stages, by name.
fn block_bindings(scans: &[&StageScan]) -> BTreeMap<String, u32> {
    let mut names: Vec<&str> = scans
        .iter()
        .flat_map(|s| {
            s.uniform_blocks
                .iter()
                .filter_map(|&i| match s.items.get(i) {
                    Some(declarations::Item::Decl(d)) => d.block.as_ref().map(|b| b.name.as_str()),
                    _ => None,
                })
        })
        .collect();
    names.sort_unstable();
    names.dedup();
    names
        .into_iter()
        .zip(0u32..)
        .map(|(n, k)| (n.to_string(), k))
        .collect()
}

/// Adapts a vertex/fragment pair into one interface.
///
/// Never panics, on any input (empty, binary, non-UTF-8, megabytes long).
pub fn adapt_pair(
    vertex: &ShaderSource,
    fragment: &ShaderSource,
    opts: &AdaptOptions,
) -> Result<AdaptedPair, Vec<Diagnostic>> {
    let read = [read(vertex), read(fragment)];
    let ((vsource, vpre), (fsource, fpre)) = match read {
        [Ok(v), Ok(f)] => (v, f),
        [a, b] => return Err(a.err().into_iter().chain(b.err()).flatten().collect()),
    };
    let vin = Input::preprocessed(vertex, vsource, &vpre);
    let fin = Input::preprocessed(fragment, fsource, &fpre);
    let (vtext, ftext) = (vin.text, fin.text);
    let (vs, fs) = match (
        bindings::scan(vtext, Stage::Vertex, opts.free_interface),
        bindings::scan(ftext, Stage::Fragment, opts.free_interface),
    ) {
        (Ok(v), Ok(f)) => (v, f),
        (v, f) => {
            let mut errs = Vec::new();
            if let Err(e) = v {
                errs.extend(located(&vin, e));
            }
            if let Err(e) = f {
                errs.extend(located(&fin, e));
            }
            return Err(errs);
        }
    };
    let mut errors = Vec::new();
    let mut warnings = preprocessor_diagnostics(&vin, vpre.warnings.clone());
    warnings.extend(preprocessor_diagnostics(&fin, fpre.warnings.clone()));
    let stages = [(&vin, &vs, Stage::Vertex), (&fin, &fs, Stage::Fragment)];
    for (input, scan, stage) in stages {
        if !opts.free_interface && scan.version == Version::Glsl150 {
            let (e, w) = split_severity(located(input, framework_checks(scan, stage)));
            errors.extend(e);
            // A name both stages declare is warned about once.
            for w in w {
                if !warnings.iter().any(|x: &Diagnostic| x.message == w.message) {
                    warnings.push(w);
                }
            }
        }
    }
    let (uniforms, textures, members, samplers) =
        match gather_uniforms(&stages, opts, &mut warnings) {
            Ok(u) => u,
            Err(e) => {
                errors.extend(e);
                return Err(errors);
            }
        };
    let keyword_renames = rewrite::keyword_renames(&[&vs, &fs]);
    // Vertex inputs: fixed locations, or declaration order in free mode.
    let mut vertex_inputs = Vec::new();
    let mut vin_locs = HashMap::new();
    let mut next = 0;
    for d in &vs.inputs {
        let loc = if let Some(l) = d.location {
            l
        } else if opts.free_interface {
            let l = next;
            next += d.slots;
            l
        } else {
            interface::vertex_input(&d.name).map_or(0, |v| v.location)
        };
        vin_locs.insert(d.name.clone(), loc);
        if let Some(ty) = GlslType::from_name(&d.ty) {
            vertex_inputs.push(InputBinding {
                name: d.name.clone(),
                location: loc,
                ty,
            });
        }
    }
    vertex_inputs.sort_by_key(|b| b.location);
    // Varyings: by name (framework) or declaration order (free), from the vertex
    // outputs; the fragment inputs take the same locations.
    let vouts = &vs.outputs;
    let out_locs = varying_locations(vouts, opts.free_interface);
    let mut varyings = Vec::new();
    let mut vout_index: HashMap<&str, usize> = HashMap::new();
    for (k, d) in vouts.iter().enumerate() {
        vout_index.entry(d.name.as_str()).or_insert(k);
        let base = out_locs[&d.name];
        push_varyings(&mut varyings, d, base, vs.version == Version::Glsl150);
    }
    varyings.sort_by_key(|v| v.location);
    let (link_errors, unread_inputs) = link_varyings((&vin, &vs), (&fin, &fs), &vout_index);
    errors.extend(link_errors);
    let (frag_outputs, fragment_output) = fragment_outputs(&fs);
    if !errors.is_empty() {
        return Err(errors);
    }
    let plan = |stage: Stage, scan: &StageScan, input_locations, output_locations| StagePlan {
        stage,
        input_locations,
        output_locations,
        header: stage_header(
            &uniforms,
            &textures,
            &samplers,
            &keyword_renames,
            scan,
            stage,
        ),
        members: members.clone(),
        samplers: samplers.clone(),
        keyword_renames: keyword_renames.clone(),
        block_bindings: block_bindings(&[&vs, &fs]),
        hoisted_structs: structs::hoisted(&uniforms),
        unread_inputs: BTreeSet::new(),
    };
    let vplan = plan(Stage::Vertex, &vs, vin_locs, out_locs.clone());
    let fplan = StagePlan {
        unread_inputs,
        ..plan(Stage::Fragment, &fs, out_locs, frag_outputs)
    };
    let (vstage, vwarn) = rewrite::adapt(&vs, &vplan);
    let (fstage, fwarn) = rewrite::adapt(&fs, &fplan);
    let (vstage, fstage) = (vin.home(vstage), fin.home(fstage));
    warnings.extend(located(&vin, vwarn));
    warnings.extend(located(&fin, fwarn));
    Ok(AdaptedPair {
        vertex: vstage,
        fragment: fstage,
        declared: DeclaredInterface {
            vertex_inputs,
            varyings,
            uniforms,
            textures,
            fragment_output,
        },
        warnings,
    })
}

/// Whether `scan` names `name` anywhere but at `declared` (its declaration).
fn reads(scan: &StageScan, name: &str, declared: &Range<usize>) -> bool {
    let t = &scan.toks;
    (0..t.toks.len()).any(|i| t.is_ident(i) && t.s(i) == name && t.span(i) != *declared)
}

/// The link between the stages: every fragment input the fragment shader
/// reads is a vertex output of the same shape and interpolation; the ones it
/// never reads that no output feeds are returned (they become globals).
/// `vout_index`: the vertex outputs by name.
fn link_varyings(
    (vin, vs): (&Input, &StageScan),
    (fin, fs): (&Input, &StageScan),
    vout_index: &HashMap<&str, usize>,
) -> (Vec<Diagnostic>, BTreeSet<String>) {
    let mut errors = Vec::new();
    let mut unread = BTreeSet::new();
    let vouts = &vs.outputs;
    for f in &fs.inputs {
        let Some(v) = vout_index.get(f.name.as_str()).map(|&k| &vouts[k]) else {
            // GL: a link error only for an input the fragment shader reads.
            if !f.is_block && !reads(fs, &f.name, &f.span) {
                unread.insert(f.name.clone());
                continue;
            }
            let mut d = diagnostic(
                fin,
                &AdaptProblem::MissingVarying {
                    name: f.name.clone(),
                },
                Some(f.span.clone()),
            );
            let at = vs
                .functions
                .get("main")
                .and_then(|m| match vs.items.get(m[0]) {
                    Some(declarations::Item::Function(func)) => Some(vs.toks.span(func.name_tok)),
                    _ => None,
                })
                .unwrap_or(0..0);
            d.labels.push(label(
                vin,
                at,
                format!(
                    "the vertex shader would have to declare `out {} {};`",
                    f.ty, f.name
                ),
            ));
            errors.push(d);
            continue;
        };
        let vshape = shape(v);
        let fshape = shape(f);
        let problem = if vshape != fshape {
            AdaptProblem::VaryingTypeMismatch {
                name: f.name.clone(),
                vertex: vshape,
                fragment: fshape,
            }
        } else if v.interpolation != f.interpolation {
            AdaptProblem::InterpolationMismatch {
                name: f.name.clone(),
                vertex: v.interpolation.clone(),
                fragment: f.interpolation.clone(),
            }
        } else {
            continue;
        };
        let mut d = diagnostic(fin, &problem, Some(f.span.clone()));
        d.labels.push(label(
            vin,
            v.span.clone(),
            "declared here in the vertex shader",
        ));
        errors.push(d);
    }
    (errors, unread)
}

/// How the syntax tree reads one stage: the function bodies it parsed, and
/// for each one it could not, the line (the student's: the preprocessor
/// keeps lines) and what it expected there. For measurement
/// (`benches/compile.rs`, `tools/parse-corpus`); the adapter itself leaves
/// a body that does not parse to the compilers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxReport {
    pub parsed: usize,
    pub unparsed: Vec<(usize, &'static str)>,
    /// Where each body that did not parse stops: the student's bytes of the
    /// token the parser could not take.
    pub places: Vec<Range<usize>>,
}

/// Reads `src` as the adapter does, up to its syntax tree; `Err` where the
/// adapter refuses it before (the preprocessor, `#version`, limits).
pub fn read_syntax(src: &ShaderSource, generic: bool) -> Result<SyntaxReport, Vec<Diagnostic>> {
    let (source, pre) = read(src)?;
    let input = Input::preprocessed(src, source, &pre);
    let scan = bindings::scan(input.text, src.stage, generic).map_err(|e| located(&input, e))?;
    let line = |tok: usize| {
        1 + input.text[..scan.toks.span(tok).start]
            .matches('\n')
            .count()
    };
    Ok(SyntaxReport {
        parsed: scan.bodies.len(),
        unparsed: scan
            .names
            .unparsed
            .iter()
            .map(|e| (line(e.at), e.expected))
            .collect(),
        places: scan
            .names
            .unparsed
            .iter()
            .map(|e| input.to_source(scan.toks.span(e.at)))
            .collect(),
    })
}

/// One stage alone (`check` of a single file, `--free-interface` files).
///
/// Never panics, on any input.
pub fn adapt_stage(
    src: &ShaderSource,
    opts: &AdaptOptions,
) -> Result<(AdaptedStage, StageInterface, Vec<Diagnostic>), Vec<Diagnostic>> {
    let (source, pre) = read(src)?;
    let input = Input::preprocessed(src, source, &pre);
    let scan = bindings::scan(input.text, src.stage, opts.free_interface)
        .map_err(|e| located(&input, e))?;
    let mut errors = Vec::new();
    let mut warnings = preprocessor_diagnostics(&input, pre.warnings.clone());
    if !opts.free_interface && scan.version == Version::Glsl150 {
        let (e, w) = split_severity(located(&input, framework_checks(&scan, src.stage)));
        errors.extend(e);
        warnings.extend(w);
    }
    let stages = [(&input, &scan, src.stage)];
    let gathered = gather_uniforms(&stages, opts, &mut warnings);
    let (uniforms, textures, members, samplers) = match gathered {
        Ok(g) if errors.is_empty() => g,
        Ok(_) => return Err(errors),
        Err(e) => {
            errors.extend(e);
            return Err(errors);
        }
    };
    let vertex = src.stage == Stage::Vertex;
    let input_locations = if vertex && !opts.free_interface {
        scan.inputs
            .iter()
            .map(|d| {
                (
                    d.name.clone(),
                    d.location
                        .or(interface::vertex_input(&d.name).map(|v| v.location))
                        .unwrap_or(0),
                )
            })
            .collect()
    } else {
        varying_locations(&scan.inputs, opts.free_interface)
    };
    let output_locations = if vertex {
        varying_locations(&scan.outputs, opts.free_interface)
    } else {
        fragment_outputs(&scan).0
    };
    // Varyings (fragment inputs, vertex outputs) of a 1.50 stage travel as
    // columns when they are matrices.
    let bindings_of = |list: &[IoDecl], locs: &HashMap<String, u32>, varyings: bool| {
        let mut out = Vec::new();
        let split = varyings && scan.version == Version::Glsl150;
        for d in list {
            push_varyings(&mut out, d, locs.get(&d.name).copied().unwrap_or(0), split);
        }
        out.sort_by_key(|v: &VaryingBinding| v.location);
        out
    };
    let keyword_renames = rewrite::keyword_renames(&[&scan]);
    let header = stage_header(
        &uniforms,
        &textures,
        &samplers,
        &keyword_renames,
        &scan,
        src.stage,
    );
    let iface = StageInterface {
        inputs: bindings_of(&scan.inputs, &input_locations, !vertex),
        outputs: bindings_of(&scan.outputs, &output_locations, vertex),
        uniforms,
    };
    let plan = StagePlan {
        stage: src.stage,
        input_locations,
        output_locations,
        header,
        members,
        samplers,
        keyword_renames,
        block_bindings: block_bindings(&[&scan]),
        hoisted_structs: structs::hoisted(&iface.uniforms),
        unread_inputs: BTreeSet::new(),
    };
    let (stage, warn) = rewrite::adapt(&scan, &plan);
    warnings.extend(located(&input, warn));
    Ok((input.home(stage), iface, warnings))
}
