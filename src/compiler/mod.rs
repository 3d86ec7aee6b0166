//! GLSL 1.50 pair -> SPIR-V pair plus the reflected interface.
//!
//! In: a vertex and a fragment shader as the student wrote them (GLSL 1.50, plain
//! text files). Out: a [`CompiledPair`]: the two SPIR-V modules the runner draws
//! with, and the [`PairInterface`] it binds by. Refuses: anything that does not
//! compile as GLSL 1.50, anything that breaks the framework interface
//! (`crate::interface`), with diagnostics on the student's own lines.
//!
//! The stages of the pipeline, one module each:
//! - `adapt`: GLSL 1.50 -> Vulkan GLSL 450 text + source map + declared interface
//! - `naga_path`: adapted text -> naga module -> validated -> SPIR-V (panics guarded)
//! - `glslang`: the second opinion (glslang), on the original and adapted text
//! - `glslang_worker`: glslang in persistent, crash-isolated worker processes
//! - `reflect`: SPIR-V -> [`PairInterface`], for both compilers' output
//! - `spirv_val`: spirv-val on every SPIR-V produced
//! - `driver`: the verdicts (which SPIR-V is kept, what the student is told)
//! - `diagnostic`: errors and warnings on the student's file, line and column
//! - `cache`: results by content hash
//! - `discover`: command-line paths and problem names -> pairs
//! - `external`: glslangValidator and spirv-val under a time limit
//!
//! [`compile_pair`] runs them for a pair, [`compile_single`] for a lone file;
//! `docs/compiler.md` tells the whole story.

pub mod adapt;
pub mod cache;
pub mod diagnostic;
pub mod discover;
pub mod driver;
pub mod external;
pub mod glslang;
pub mod glslang_worker;
pub mod naga_path;
pub mod reflect;
pub mod spirv_val;

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Duration;

use crate::interface::GlslType;
pub use diagnostic::Diagnostic;

/// The two programmable stages the framework uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Vertex,
    Fragment,
}

/// Which compiler produced the SPIR-V that is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CompilerKind {
    Naga,
    Glslang,
}

/// One shader file as the student wrote it.
#[derive(Debug, Clone)]
pub struct ShaderSource {
    /// Shown in diagnostics, as given on the command line.
    pub path: PathBuf,
    /// The file's bytes; non-UTF-8 input is a diagnostic, not a panic.
    pub bytes: Vec<u8>,
    pub stage: Stage,
}

/// A vertex/fragment pair, e.g. `vsPhong_b.txt` + `fsPhong_b.txt` named `Phong_b`.
#[derive(Debug, Clone)]
pub struct PairSources {
    pub name: String,
    pub vertex: ShaderSource,
    pub fragment: ShaderSource,
}

/// A vertex input the vertex shader declares, at its fixed location.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
}

/// A varying shared by both stages, with the location the adapter gave it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VaryingBinding {
    pub name: String,
    pub location: u32,
    pub ty: GlslType,
    /// `smooth`, `flat` or `noperspective`.
    pub interpolation: String,
}

/// Who supplies a uniform's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UniformSource {
    /// Filled by the runner from the scene (`crate::frame`).
    Framework,
    /// A user parameter: its default from the initialiser, overridable by name.
    User,
}

/// One member of the std140 uniform block at set 0, binding 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformMember {
    pub name: String,
    /// The type as the student declared it (bool stays bool here; it is carried
    /// as uint in the block).
    pub ty: GlslType,
    /// Byte offset inside the block, as reflected from the SPIR-V.
    pub offset: u32,
    pub source: UniformSource,
    /// The initialiser's value, scalar components in column-major order; `None`
    /// for framework uniforms and for user uniforms without initialiser (which
    /// then default to 0, with a warning at compile time).
    pub default: Option<Vec<f64>>,
}

/// The std140 block all loose uniforms are gathered into.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformBlock {
    pub set: u32,
    pub binding: u32,
    /// Total size in bytes (std140, rounded up to 16).
    pub size: u32,
    pub members: Vec<UniformMember>,
}

/// A `sampler2D` of the original source, split into a texture and a sampler.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TextureBinding {
    pub name: String,
    pub set: u32,
    pub texture_binding: u32,
    pub sampler_binding: u32,
    /// The stages that sample it.
    pub stages: Vec<Stage>,
}

/// The fragment shader's single colour output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FragmentOutput {
    pub name: String,
    /// vec3 (alpha 1) or vec4.
    pub ty: GlslType,
}

/// Everything the runner needs to bind a compiled pair; written to
/// `NAME.interface.json` by `shadelab build`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairInterface {
    pub vertex_inputs: Vec<InputBinding>,
    pub varyings: Vec<VaryingBinding>,
    /// `None` when neither stage declares a uniform.
    pub uniform_block: Option<UniformBlock>,
    pub textures: Vec<TextureBinding>,
    pub fragment_output: FragmentOutput,
    /// Which compiler's SPIR-V was kept.
    pub compiler: CompilerKind,
    /// Why glslang's SPIR-V was kept, when it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback_reason: Option<String>,
}

/// A compiled pair, ready to draw.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompiledPair {
    pub name: String,
    pub vertex_spv: Vec<u32>,
    pub fragment_spv: Vec<u32>,
    pub interface: PairInterface,
}

/// How [`compile_pair`] runs.
#[derive(Debug, Clone, Default)]
pub struct CompileOptions {
    /// Ask glslang for its second opinion (original and adapted text).
    pub glslang: bool,
    /// A missing or crashing glslang is an error instead of a warning.
    pub require_glslang: bool,
    /// Keep this compiler's SPIR-V or fail (the runner's `--compiler`).
    pub force: Option<CompilerKind>,
    /// Generic GLSL 1.50, not bound to the framework interface.
    pub free_interface: bool,
    /// The cache folder; `None` compiles every time.
    pub cache: Option<PathBuf>,
}

impl CompileOptions {
    /// How every command compiles unless its flags say otherwise: glslang's
    /// second opinion on, the framework interface, naga's SPIR-V where naga
    /// can, the user's compile cache. `check`, `render`, `view`, `accuracy`,
    /// `tradeoffs` and the library's callers all start from this one value, so
    /// one pair gets one verdict and one set of messages everywhere.
    pub fn standard() -> CompileOptions {
        CompileOptions {
            glslang: true,
            require_glslang: false,
            force: None,
            free_interface: false,
            cache: cache::default_dir(),
        }
    }
}

/// Where the time of one compile went.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CompileTimings {
    pub adapt: Duration,
    pub naga: Duration,
    pub glslang_original: Duration,
    pub glslang_adapted: Duration,
    pub spirv_val: Duration,
    pub reflect: Duration,
    pub total: Duration,
}

/// A pair that compiled, with the warnings on the way.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub pair: CompiledPair,
    pub warnings: Vec<Diagnostic>,
    pub from_cache: bool,
    pub timings: CompileTimings,
    /// The files' text, to show the warnings in.
    pub texts: diagnostic::SourceTexts,
}

impl Compiled {
    /// The warnings as every command prints them (empty when there are none).
    pub fn warnings_report(&self) -> String {
        diagnostic::render_human(&self.warnings, &self.texts)
    }
}

/// A pair (or a lone file) that did not compile: its errors, then its warnings,
/// with the files' text to show them in.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{name} did not compile")]
pub struct CompileFailure {
    /// The pair's name (`Phong_b`), or the lone file's path.
    pub name: String,
    pub diagnostics: Vec<Diagnostic>,
    pub texts: diagnostic::SourceTexts,
}

impl CompileFailure {
    fn new(name: &str, sources: &[&ShaderSource], diagnostics: Vec<Diagnostic>) -> Self {
        CompileFailure {
            name: name.to_string(),
            diagnostics,
            texts: driver::source_texts(sources.iter().copied()),
        }
    }

    /// The diagnostics as every command prints them: codespan snippets of the
    /// student's files, errors first.
    pub fn report(&self) -> String {
        diagnostic::render_human(&self.diagnostics, &self.texts)
    }

    /// What every command prints for it on stderr: the diagnostics, then one
    /// line naming what did not compile.
    pub fn printed(&self) -> String {
        format!("{}error: {self}\n", self.report())
    }
}

/// A single file compiled alone (a `check` of a file without its partner).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompiledStage {
    pub stage: Stage,
    pub spv: Vec<u32>,
    pub compiler: CompilerKind,
    pub fallback_reason: Option<String>,
    pub warnings: Vec<Diagnostic>,
    #[serde(skip)]
    pub from_cache: bool,
}

/// What the cache keeps: a compile that succeeded or failed for reasons in the
/// files themselves.
#[derive(Serialize, Deserialize)]
enum CachedPair {
    Compiled {
        pair: Box<CompiledPair>,
        warnings: Vec<Diagnostic>,
    },
    Failed(Vec<Diagnostic>),
}

#[derive(Serialize, Deserialize)]
enum CachedStage {
    Compiled(CompiledStage),
    Failed(Vec<Diagnostic>),
}

impl driver::PositionMap for adapt::SourceMap {
    fn to_original(&self, adapted_offset: usize) -> usize {
        adapt::SourceMap::to_original(self, adapted_offset)
    }
    fn line_to_original(&self, adapted_line: usize) -> usize {
        adapt::SourceMap::line_to_original(self, adapted_line)
    }
}

/// A result that depends on the machine rather than the files (glslang or
/// spirv-val missing, crashed or timed out) is not cached: the next run may
/// have the tool.
fn cacheable(diagnostics: &[Diagnostic]) -> bool {
    !diagnostics.iter().any(driver::is_environmental)
}

fn cache_key(sources: &[&ShaderSource], name: &str, opts: &CompileOptions) -> cache::CacheKey {
    let mut k = cache::KeyBuilder::new();
    k.field("name", name.as_bytes());
    for s in sources {
        k.field("path", s.path.to_string_lossy().as_bytes());
        k.field("stage", format!("{:?}", s.stage).as_bytes());
        k.field("bytes", &s.bytes);
    }
    k.field(
        "options",
        format!(
            "glslang={} require={} force={:?} free={}",
            opts.glslang, opts.require_glslang, opts.force, opts.free_interface
        )
        .as_bytes(),
    );
    k.finish()
}

fn open_cache(opts: &CompileOptions) -> Option<cache::Cache> {
    opts.cache
        .as_deref()
        .and_then(|d| cache::Cache::open(d).ok())
}

/// Starts glslang's check of the original text on its own thread, when asked.
fn spawn_original_check<'s>(
    scope: &'s std::thread::Scope<'s, '_>,
    sources: &'s [&'s ShaderSource],
    opts: &CompileOptions,
) -> Option<
    std::thread::ScopedJoinHandle<
        's,
        (
            Result<glslang::OriginalVerdict, external::ToolError>,
            Duration,
        ),
    >,
> {
    (opts.glslang || opts.require_glslang).then(|| {
        scope.spawn(move || {
            let t = std::time::Instant::now();
            let stages: Vec<(Stage, &[u8])> = sources
                .iter()
                .map(|s| (s.stage, s.bytes.as_slice()))
                .collect();
            (glslang::check_original(&stages), t.elapsed())
        })
    })
}

fn join_original(
    handle: Option<
        std::thread::ScopedJoinHandle<
            '_,
            (
                Result<glslang::OriginalVerdict, external::ToolError>,
                Duration,
            ),
        >,
    >,
    took: &mut Duration,
) -> Option<Result<glslang::OriginalVerdict, external::ToolError>> {
    handle.map(|h| {
        let (result, elapsed) = h.join().unwrap_or_else(|_| {
            (
                Err(external::ToolError::Crashed {
                    program: glslang::program(),
                    how: "its runner thread panicked".into(),
                }),
                Duration::ZERO,
            )
        });
        *took = elapsed;
        result
    })
}

/// Compiles a vertex/fragment pair: glslang checks the original (in parallel),
/// the adapter rewrites it to Vulkan GLSL 450, naga and glslang compile that,
/// spirv-val checks both, reflection builds the [`PairInterface`]. See
/// `driver` for the verdicts and `docs/compiler.md` for the whole story.
pub fn compile_pair(src: &PairSources, opts: &CompileOptions) -> Result<Compiled, CompileFailure> {
    let started = std::time::Instant::now();
    let sources = [&src.vertex, &src.fragment];
    let cache = open_cache(opts);
    let key = cache.as_ref().map(|_| cache_key(&sources, &src.name, opts));
    if let (Some(cache), Some(key)) = (&cache, &key) {
        match cache.get::<CachedPair>(key) {
            Some(CachedPair::Compiled { pair, warnings }) => {
                return Ok(Compiled {
                    pair: *pair,
                    warnings,
                    texts: driver::source_texts(sources),
                    from_cache: true,
                    timings: CompileTimings {
                        total: started.elapsed(),
                        ..CompileTimings::default()
                    },
                })
            }
            Some(CachedPair::Failed(diagnostics)) => {
                return Err(CompileFailure::new(&src.name, &sources, diagnostics))
            }
            None => {}
        }
    }

    let mut timings = CompileTimings::default();
    let result = std::thread::scope(|scope| {
        let original = spawn_original_check(scope, &sources, opts);
        let t = std::time::Instant::now();
        let adapted = adapt::adapt_pair(
            &src.vertex,
            &src.fragment,
            &adapt::AdaptOptions {
                free_interface: opts.free_interface,
            },
        );
        timings.adapt = t.elapsed();
        let adapted = match adapted {
            Ok(a) => a,
            Err(adapter_errors) => {
                let original = join_original(original, &mut timings.glslang_original);
                return Err(driver::merge_with_original(
                    adapter_errors,
                    original,
                    &sources,
                    opts,
                ));
            }
        };
        let declared = &adapted.declared;
        let jobs = [
            driver::StageJob {
                original: &src.vertex,
                adapted: &adapted.vertex.text,
                map: &adapted.vertex.source_map,
                declared: declared_stage(declared, Stage::Vertex),
            },
            driver::StageJob {
                original: &src.fragment,
                adapted: &adapted.fragment.text,
                map: &adapted.fragment.source_map,
                declared: declared_stage(declared, Stage::Fragment),
            },
        ];
        let mut original_took = Duration::ZERO;
        let verdict = driver::decide(
            &jobs,
            || join_original(original, &mut original_took),
            opts,
            &mut timings,
        );
        timings.glslang_original = original_took;
        let verdict = verdict.map_err(|mut d| {
            rename_back(
                &mut d,
                &[
                    (&src.vertex.path, &adapted.vertex),
                    (&src.fragment.path, &adapted.fragment),
                ],
            );
            d
        })?;
        let mut warnings = adapted.warnings.clone();
        warnings.extend(verdict.warnings.iter().cloned());
        rename_back(
            &mut warnings,
            &[
                (&src.vertex.path, &adapted.vertex),
                (&src.fragment.path, &adapted.fragment),
            ],
        );
        let interface = pair_interface(declared, &verdict);
        let mut stages = verdict.stages.into_iter();
        let (Some(v), Some(f)) = (stages.next(), stages.next()) else {
            return Err(vec![Diagnostic::error(
                diagnostic::Origin::Link,
                &src.vertex.path,
                "a stage produced no SPIR-V",
            )]);
        };
        Ok((
            CompiledPair {
                name: src.name.clone(),
                vertex_spv: v.spv,
                fragment_spv: f.spv,
                interface,
            },
            warnings,
        ))
    });
    timings.total = started.elapsed();

    match result {
        Ok((pair, warnings)) => {
            if let (Some(cache), Some(key)) = (&cache, &key) {
                if cacheable(&warnings) {
                    cache.put(
                        key,
                        &CachedPair::Compiled {
                            pair: Box::new(pair.clone()),
                            warnings: warnings.clone(),
                        },
                    );
                }
            }
            Ok(Compiled {
                pair,
                warnings,
                texts: driver::source_texts(sources),
                from_cache: false,
                timings,
            })
        }
        Err(diagnostics) => {
            if let (Some(cache), Some(key)) = (&cache, &key) {
                if cacheable(&diagnostics) {
                    cache.put(key, &CachedPair::Failed(diagnostics.clone()));
                }
            }
            Err(CompileFailure::new(&src.name, &sources, diagnostics))
        }
    }
}

/// Compiles one file alone, for `check` of a file whose partner does not exist.
pub fn compile_single(
    src: &ShaderSource,
    opts: &CompileOptions,
) -> Result<CompiledStage, CompileFailure> {
    let sources = [src];
    let name = src.path.to_string_lossy().into_owned();
    let cache = open_cache(opts);
    let key = cache.as_ref().map(|_| cache_key(&sources, &name, opts));
    if let (Some(cache), Some(key)) = (&cache, &key) {
        match cache.get::<CachedStage>(key) {
            Some(CachedStage::Compiled(mut stage)) => {
                stage.from_cache = true;
                return Ok(stage);
            }
            Some(CachedStage::Failed(diagnostics)) => {
                return Err(CompileFailure::new(&name, &sources, diagnostics))
            }
            None => {}
        }
    }
    let mut timings = CompileTimings::default();
    let result = std::thread::scope(|scope| {
        let original = spawn_original_check(scope, &sources, opts);
        let adapted = adapt::adapt_stage(
            src,
            &adapt::AdaptOptions {
                free_interface: opts.free_interface,
            },
        );
        let (stage, iface, adapter_warnings) = match adapted {
            Ok(a) => a,
            Err(adapter_errors) => {
                let original = join_original(original, &mut timings.glslang_original);
                return Err(driver::merge_with_original(
                    adapter_errors,
                    original,
                    &sources,
                    opts,
                ));
            }
        };
        let job = driver::StageJob {
            original: src,
            adapted: &stage.text,
            map: &stage.source_map,
            declared: reflect::DeclaredStage {
                inputs: iface
                    .inputs
                    .iter()
                    .map(|v| (v.name.clone(), v.location, v.ty))
                    .collect(),
                outputs: iface
                    .outputs
                    .iter()
                    .map(|v| (v.name.clone(), v.location, v.ty))
                    .collect(),
                uniforms: iface
                    .uniforms
                    .iter()
                    .map(|u| (u.block_name.clone(), u.ty.block_carrier()))
                    .collect(),
            },
        };
        let mut original_took = Duration::ZERO;
        let verdict = driver::decide(
            std::slice::from_ref(&job),
            || join_original(original, &mut original_took),
            opts,
            &mut timings,
        );
        timings.glslang_original = original_took;
        let verdict = verdict.map_err(|mut d| {
            rename_back(&mut d, &[(&src.path, &stage)]);
            d
        })?;
        let mut warnings = adapter_warnings;
        warnings.extend(verdict.warnings);
        rename_back(&mut warnings, &[(&src.path, &stage)]);
        let spv = verdict
            .stages
            .into_iter()
            .next()
            .map(|s| s.spv)
            .unwrap_or_default();
        Ok(CompiledStage {
            stage: src.stage,
            spv,
            compiler: verdict.compiler,
            fallback_reason: verdict.fallback_reason,
            warnings,
            from_cache: false,
        })
    });
    if let (Some(cache), Some(key)) = (&cache, &key) {
        match &result {
            Ok(stage) if cacheable(&stage.warnings) => {
                cache.put(key, &CachedStage::Compiled(stage.clone()))
            }
            Err(d) if cacheable(d) => cache.put(key, &CachedStage::Failed(d.clone())),
            _ => {}
        }
    }
    result.map_err(|diagnostics| CompileFailure::new(&name, &sources, diagnostics))
}

/// Compiler messages about the adapted text use its spellings (`sample_`);
/// the student wrote `sample`.
fn rename_back(
    diagnostics: &mut [Diagnostic],
    stages: &[(&std::path::Path, &adapt::AdaptedStage)],
) {
    for d in diagnostics {
        if matches!(
            d.origin,
            diagnostic::Origin::Naga | diagnostic::Origin::Glslang
        ) {
            if let Some((_, stage)) = stages.iter().find(|(path, _)| d.file == *path) {
                d.message = stage.original_names(&d.message);
            }
        }
    }
}

/// The adapter's promises for one stage, in reflection's terms.
fn declared_stage(declared: &adapt::DeclaredInterface, stage: Stage) -> reflect::DeclaredStage {
    let varyings = || {
        declared
            .varyings
            .iter()
            .map(|v| (v.name.clone(), v.location, v.ty))
            .collect::<Vec<_>>()
    };
    let uniforms = declared
        .uniforms
        .iter()
        .filter(|u| u.stages.contains(&stage))
        .map(|u| (u.block_name.clone(), u.ty.block_carrier()))
        .collect();
    match stage {
        Stage::Vertex => reflect::DeclaredStage {
            inputs: declared
                .vertex_inputs
                .iter()
                .map(|i| (i.name.clone(), i.location, i.ty))
                .collect(),
            outputs: varyings(),
            uniforms,
        },
        Stage::Fragment => reflect::DeclaredStage {
            inputs: varyings(),
            outputs: vec![(
                declared.fragment_output.name.clone(),
                0,
                declared.fragment_output.ty,
            )],
            uniforms,
        },
    }
}

/// The interface the runner binds by: names, types, defaults and locations as
/// the adapter declared them, uniform offsets and the block size as the kept
/// SPIR-V has them.
fn pair_interface(declared: &adapt::DeclaredInterface, verdict: &driver::Verdict) -> PairInterface {
    let block = verdict.stages.iter().find_map(|s| {
        s.reflection.blocks.iter().find(|b| {
            b.set == crate::interface::UNIFORM_SET && b.binding == crate::interface::UNIFORM_BINDING
        })
    });
    let uniform_block = (!declared.uniforms.is_empty()).then(|| {
        let offset_of = |block_name: &str| {
            verdict
                .stages
                .iter()
                .flat_map(|s| &s.reflection.blocks)
                .flat_map(|b| &b.members)
                .find(|m| m.name.as_deref() == Some(block_name))
                .map(|m| m.offset)
        };
        let members: Vec<UniformMember> = declared
            .uniforms
            .iter()
            .map(|u| UniformMember {
                name: u.name.clone(),
                ty: u.ty,
                offset: offset_of(&u.block_name).unwrap_or(0),
                source: u.source,
                default: u.default.clone(),
            })
            .collect();
        let needed = members
            .iter()
            .map(|m| m.offset + m.ty.std140_size_align().0)
            .max()
            .unwrap_or(0);
        let size = block.map(|b| b.size).unwrap_or(0).max(needed);
        UniformBlock {
            set: crate::interface::UNIFORM_SET,
            binding: crate::interface::UNIFORM_BINDING,
            size: size.div_ceil(16) * 16,
            members,
        }
    });
    PairInterface {
        vertex_inputs: declared.vertex_inputs.clone(),
        varyings: declared.varyings.clone(),
        uniform_block,
        textures: declared.textures.clone(),
        fragment_output: declared.fragment_output.clone(),
        compiler: verdict.compiler,
        fallback_reason: verdict.fallback_reason.clone(),
    }
}
