//! Command-line flags (clap) and their translation into the library's checked
//! configuration types. The library never sees clap.

/// `println!` for what a command prints on standard output, through
/// [`write_stdout`]: in a function that returns `anyhow::Result`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `print!` through [`write_stdout`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))?
    };
}

mod accuracy;
mod args;
mod build;
mod check;
mod compare;
mod devices;
mod glslang_worker;
mod grade;
mod init;
mod json;
mod reference;
mod render;
mod setup;
mod shader_test;
mod tradeoffs;
mod view;

use clap::{Parser, Subcommand};
use shadelab::bundled::Folder;
use shadelab::{exit, Classify, ErrorClass, UsageError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "shadelab",
    version,
    about = "Compile, check and render GLSL 1.50 lighting shaders",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// `shadelab SHADER MODEL [flags]`: the default command, `render` with the
    /// output named SHADER-MODEL.png.
    #[command(flatten)]
    default: render::RenderArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the framework interface: vertex inputs, uniforms, samplers, outputs.
    List,
    /// Compare two images: exit 0 within tolerance, 1 outside, 2 unreadable or mismatched.
    Compare(compare::CompareArgs),
    /// List the Vulkan devices and which one would be picked.
    Devices(devices::DevicesArgs),
    /// Check shaders: GLSL 1.50 as the course's OpenGL viewer takes it, then
    /// compiled for Vulkan with naga and glslang.
    Check(check::CheckArgs),
    /// Compile shader pairs to SPIR-V plus an interface description.
    Build(build::BuildArgs),
    /// Render a shader pair on a model to a PNG (and EXR) on Vulkan.
    Render(Box<render::RenderArgs>),
    /// Simulate a scene in f64 on the CPU: the exact answer to compare renders with.
    Reference(reference::ReferenceArgs),
    /// Render a scene on the GPU and measure it against the f64 reference.
    Accuracy(accuracy::AccuracyArgs),
    /// Open the interactive viewer: live reload, camera, light, parameters.
    View(Box<view::ViewArgs>),
    /// Measure shading choices for GPU time and error against the f64 reference.
    Tradeoffs(tradeoffs::TradeoffsArgs),
    /// Start a student's folder: the simple pair, a starting pair per problem,
    /// pre-commit and CI configuration; never replaces a file.
    Init(init::InitArgs),
    /// The Debian packages shadelab needs, and which are installed.
    Setup(setup::SetupArgs),
    /// Grade students' hand-ins by each problem's model: HTML, JUnit, JSON.
    Grade(Box<grade::GradeArgs>),
    /// Run piglit `.shader_test` files on Vulkan: pass, fail or skip per file.
    #[command(name = "shader-test")]
    ShaderTest(shader_test::ShaderTestArgs),
    /// Serve glslang jobs on stdin/stdout for this shadelab's compiles.
    #[command(name = "glslang-worker", hide = true)]
    GlslangWorker,
}

/// Where the commands that work on scenes look up scene and problem names.
/// Left out, each is its default folder when that exists, and the files built
/// into shadelab where it does not (`shadelab::bundled::Folder`).
#[derive(clap::Args, Debug, Clone)]
pub struct SceneFolders {
    /// Where scene names are looked up; a scene file there replaces the
    /// built-in scene of the same name [default: scenes].
    #[arg(long = "scene-dir", visible_alias = "scenes", value_name = "DIR")]
    pub scenes: Option<PathBuf>,
    /// Where problem names (a scene's shader pair) are looked up [default:
    /// glsl; where there is no glsl folder, the built-in reference solutions].
    #[arg(long, value_name = "DIR")]
    pub shader_dir: Option<PathBuf>,
}

impl SceneFolders {
    pub fn scenes(&self) -> Folder {
        folder(self.scenes.as_ref(), "scenes")
    }

    pub fn shaders(&self) -> Folder {
        folder(self.shader_dir.as_ref(), "glsl")
    }
}

/// The folder a flag names, or its default.
pub fn folder(given: Option<&PathBuf>, default: &str) -> Folder {
    match given {
        Some(dir) => Folder::Named(dir.clone()),
        None => Folder::Default(PathBuf::from(default)),
    }
}

/// A pair that did not compile, as every command prints it: the diagnostics on
/// the student's lines, then one line naming the pair.
pub fn print_compile_failure(failure: &shadelab::compiler::CompileFailure) {
    eprint!("{}", failure.printed());
}

/// What was odd about a model, as every command that loads one prints it.
pub fn print_model_warnings(warnings: &[shadelab::model::ModelWarning]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

pub fn main() -> ExitCode {
    // This executable can be its own glslang worker: compiles started below
    // send glslang's jobs to `shadelab glslang-worker` processes.
    shadelab::compiler::glslang_worker::serve_from_this_executable();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            if !e.use_stderr() {
                return ExitCode::from(exit::OK);
            }
            let args: Vec<String> = std::env::args().collect();
            if let Some(command) = json::requested_in_args(&args) {
                let rendered = e.render().to_string();
                let first = rendered.lines().next().unwrap_or_default();
                json::print_failure(
                    command,
                    &json::Failure {
                        class: json::class_word(ErrorClass::Usage),
                        exit_code: exit::USAGE,
                        message: first.strip_prefix("error: ").unwrap_or(first),
                        diagnostics: None,
                    },
                );
            }
            return ExitCode::from(exit::USAGE);
        }
    };
    // An interrupted run removes the temporary files it was writing.
    shadelab::interrupt::install();
    let command = match (cli.command, cli.default) {
        (Some(c), _) => c,
        (None, args) if args.shader.is_none() && !args.all => {
            let _ = <Cli as clap::CommandFactory>::command().print_help();
            return ExitCode::from(exit::USAGE);
        }
        // The default command opens the viewer when a display is available and
        // no output file was asked for; else it renders to a file.
        (None, args) => {
            let wants_file = args.output.is_some() || args.float.is_some() || args.json;
            match view::ViewArgs::from_render(&args) {
                Some(view) if !wants_file && shadelab::viewer::display_available() => {
                    Command::View(Box::new(view))
                }
                _ => Command::Render(Box::new(args)),
            }
        }
    };
    let json_command = match &command {
        Command::Render(a) if a.json => Some("render"),
        Command::Check(a) if a.json || a.format == check::Format::Json => Some("check"),
        Command::Compare(a) if a.json => Some("compare"),
        Command::Devices(a) if a.json => Some("devices"),
        Command::Grade(a) if a.json => Some("grade"),
        Command::ShaderTest(a) if a.json => Some("shader-test"),
        Command::Accuracy(a) if a.json => Some("accuracy"),
        _ => None,
    };
    let result = match command {
        Command::List => (|| {
            out!("{}", shadelab::interface::describe());
            Ok(ExitCode::from(exit::OK))
        })(),
        Command::Compare(args) => compare::run(args),
        Command::Devices(args) => devices::run(args),
        Command::Check(args) => check::run(args),
        Command::Build(args) => build::run(args),
        Command::Render(args) => render::run(*args),
        Command::Reference(args) => reference::run(&args),
        Command::Accuracy(args) => accuracy::run(&args),
        Command::View(args) => view::run(&args),
        Command::Tradeoffs(args) => tradeoffs::run(&args),
        Command::Init(args) => init::run(&args),
        Command::Setup(args) => setup::run(&args),
        Command::Grade(args) => grade::run(&args),
        Command::ShaderTest(args) => shader_test::run(args),
        Command::GlslangWorker => glslang_worker::run(),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            let err = with_flag(err);
            let class = class_of(&err);
            match err.downcast_ref::<shadelab::compiler::CompileFailure>() {
                Some(failure) => print_compile_failure(failure),
                None if class == ErrorClass::Internal => eprintln!(
                    "error: internal error, a bug in shadelab (please report it with the \
                     command and files that caused it): {}",
                    describe(&err)
                ),
                None => eprintln!("error: {}", describe(&err)),
            }
            if let Some(command) = json_command {
                let failure = err.downcast_ref::<shadelab::compiler::CompileFailure>();
                json::print_failure(
                    command,
                    &json::Failure {
                        class: json::class_word(class),
                        exit_code: exit_code(class),
                        message: &describe(&err),
                        diagnostics: failure.map(|f| f.diagnostics.as_slice()),
                    },
                );
            }
            ExitCode::from(exit_code(class))
        }
    }
}

/// Writes what a command prints on standard output (`outln!`, `out!`): a
/// reader that went away ends the command quietly with
/// [`exit::CLOSED_PIPE`], as a command killed by SIGPIPE; any other failure
/// to write (a full disk) is an error naming standard output, exit 1.
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            std::process::exit(exit::CLOSED_PIPE.into())
        }
        Err(e) => Err(anyhow::Error::new(e).context("cannot write to standard output")),
    }
}

/// The error and its causes, `a: b: c`, each said once: many messages already end
/// with their source's text (`malformed request: {0}`), and anyhow's chain
/// would repeat it.
fn describe(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.ends_with(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// The flag a library error's value came from, put in front of its message:
/// the library names values (`device 9`), the CLI names flags (`--device 9`).
fn with_flag(err: anyhow::Error) -> anyhow::Error {
    use shadelab::gpu::GpuError;
    use shadelab::render::RenderError;
    use shadelab::viewer::ViewerError;
    let flag_of = |g: &GpuError| match g {
        GpuError::DeviceIndex { index, .. } => Some(format!("--device {index}")),
        GpuError::UnknownParameter { name, .. } | GpuError::ParameterArity { name, .. } => {
            Some(format!("--set {name}"))
        }
        GpuError::BadMsaa(n, _) => Some(format!("--msaa {n}")),
        _ => None,
    };
    let of_render = |r: &RenderError| match r {
        RenderError::Gpu(g) => flag_of(g),
        _ => None,
    };
    let flag = err.chain().find_map(|c| {
        if let Some(g) = c.downcast_ref::<GpuError>() {
            return flag_of(g);
        }
        if let Some(r) = c.downcast_ref::<RenderError>() {
            return of_render(r);
        }
        match c.downcast_ref::<ViewerError>()? {
            ViewerError::Gpu(g) => flag_of(g),
            ViewerError::Render(r) => of_render(r),
            _ => None,
        }
    });
    match flag {
        Some(flag) => err.context(flag),
        None => err,
    }
}

/// The one table from an error's class to the process's exit code (the
/// README's list).
pub fn exit_code(class: ErrorClass) -> u8 {
    match class {
        ErrorClass::Usage => exit::USAGE,
        ErrorClass::Input | ErrorClass::Shader => exit::FAILURE,
        ErrorClass::Device => exit::NO_VULKAN,
        ErrorClass::Internal => exit::INTERNAL,
    }
}

/// The class of an error that reached the top: that of the outermost error in
/// its chain that knows its class. Errors of the standard library and of
/// dependencies with no class of their own (a file that cannot be read, with
/// the CLI's context around it) are input errors.
pub fn class_of(err: &anyhow::Error) -> ErrorClass {
    use shadelab::compiler::glslang_worker::{protocol::ProtocolError, serve::ServeError};
    use shadelab::compiler::{
        cache::CacheError, discover::DiscoverError, reflect::ReflectError, CompileFailure,
    };
    use shadelab::grade::{report::html::HtmlError, submissions::SubmissionError, GradeError};
    use shadelab::{
        compare::CompareError, gpu::GpuError, init::InitError, model::ModelError,
        normal_map::TextureError, output::OutputError, reference::ReferenceError,
        render::RenderError, scene::SceneError, scene_accuracy::AccuracyError,
        shader_test::DiscoverError as ShaderTestDiscoverError, tradeoffs::TradeoffsError,
        viewer::ViewerError,
    };
    macro_rules! classified {
        ($cause:expr, $($t:ty),*) => {
            $( if let Some(e) = $cause.downcast_ref::<$t>() { return e.class(); } )*
        };
    }
    for cause in err.chain() {
        classified!(
            cause,
            UsageError,
            CompileFailure,
            DiscoverError,
            CacheError,
            GpuError,
            RenderError,
            OutputError,
            ModelError,
            TextureError,
            SceneError,
            ReferenceError,
            CompareError,
            AccuracyError,
            TradeoffsError,
            InitError,
            ViewerError,
            ProtocolError,
            ServeError,
            ReflectError,
            GradeError,
            SubmissionError,
            HtmlError,
            ShaderTestDiscoverError
        );
    }
    ErrorClass::Input
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    enum Outer {
        #[error("malformed request: {0}")]
        Request(#[from] std::io::Error),
    }

    #[test]
    fn each_cause_is_said_once() {
        let io = std::io::Error::other("the frame ends early");
        let err = anyhow::Error::from(Outer::from(io)).context("serving glslang");
        assert_eq!(
            describe(&err),
            "serving glslang: malformed request: the frame ends early"
        );
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(describe(&plain), "outer: inner");
    }
}
