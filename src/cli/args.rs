//! Values and flag groups that several subcommands take, each parsed by one
//! function with one set of limits, and flattened into every command that uses
//! it: a size, a vector, `NAME=VALUE`, a sample count, a time limit, the compile
//! flags, the device flags. A value that does not parse is a clap error (exit 2)
//! naming the flag, because clap adds the flag to the message.

use clap::{Args, ValueEnum};
use shadelab::camera::{Light, OrbitCamera};
use shadelab::compiler::{cache, CompileOptions, CompilerKind};
use shadelab::limits;
use std::path::PathBuf;
use std::time::Duration;

/// `WxH`, each side in `1..=limits::MAX_IMAGE_SIDE`, e.g. `512x512`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT (e.g. 512x512)"))?;
    let side = |s: &str| {
        let n = s
            .trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}` in `{text}` is not a whole number of pixels"))?;
        if limits::image_side_ok(n) {
            Ok(n)
        } else {
            Err(format!(
                "`{text}`: each side must be 1..={} pixels",
                limits::MAX_IMAGE_SIDE
            ))
        }
    };
    Ok((side(w)?, side(h)?))
}

/// Comma-separated finite numbers; `true` and `false` read as 1 and 0.
/// Finite as the GPU stores them: in f32 (`1e40` is infinite there).
fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            match s {
                "true" => Ok(1.0),
                "false" => Ok(0.0),
                _ => s
                    .parse::<f64>()
                    .ok()
                    .filter(|v| (*v as f32).is_finite())
                    .ok_or_else(|| format!("`{s}` is not a finite number (in f32)")),
            }
        })
        .collect()
}

/// `X,Y,Z`: three finite numbers.
pub fn parse_vec3(text: &str) -> Result<[f64; 3], String> {
    let v = parse_numbers(text)?;
    <[f64; 3]>::try_from(v.as_slice())
        .map_err(|_| format!("`{text}` needs three comma-separated numbers"))
}

/// `NAME=VALUE` or `NAME=X,Y,Z`: a user parameter and its components.
pub fn parse_set(text: &str) -> Result<(String, Vec<f64>), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not NAME=VALUE (e.g. shininess=32)"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("`{text}` has no name before `=`"));
    }
    Ok((name.to_string(), parse_numbers(value)?))
}

/// Samples per pixel: 1 or 4.
pub fn parse_msaa(text: &str) -> Result<u32, String> {
    match text.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("`{text}`: 1 or 4")),
    }
}

/// Seconds, in `(0, limits::MAX_TIMEOUT_S]`.
pub fn parse_timeout(text: &str) -> Result<Duration, String> {
    let s: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    limits::timeout(s).ok_or_else(|| {
        format!(
            "`{text}`: more than 0 and at most {} seconds",
            limits::MAX_TIMEOUT_S
        )
    })
}

/// The user parameters of repeated `--set`, each name once.
pub fn parameters(
    set: &[(String, Vec<f64>)],
) -> Result<std::collections::BTreeMap<String, Vec<f64>>, shadelab::UsageError> {
    let mut params = std::collections::BTreeMap::new();
    for (name, value) in set {
        if params.insert(name.clone(), value.clone()).is_some() {
            return Err(shadelab::UsageError(format!("--set {name} is given twice")));
        }
    }
    Ok(params)
}

/// What a picture shows, laid over the scene's or the defaults: the user
/// parameters, the light, the camera and the background. `render`, the
/// default command and `view` take the same flags with the same checks.
#[derive(Args, Debug, Clone, Default)]
pub struct PictureFlags {
    /// Set a user parameter: NAME=VALUE, a vector as NAME=X,Y,Z; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, Vec<f64>)>,
    /// Light position in world space.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub light: Option<[f64; 3]>,
    /// Orbit camera: degrees around +Y, degrees of elevation, distance.
    #[arg(long, value_name = "AZIMUTH,ELEVATION,DISTANCE", value_parser = parse_vec3)]
    pub camera: Option<[f64; 3]>,
    /// Background colour, components in [0, 1].
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3)]
    pub background: Option<[f64; 3]>,
}

impl PictureFlags {
    /// The camera `--camera` gives (a positive distance), or the default one.
    pub fn camera(&self) -> Result<OrbitCamera, shadelab::UsageError> {
        let mut camera = OrbitCamera::default();
        if let Some([azimuth, elevation, distance]) = self.camera {
            if distance <= 0.0 || !distance.is_finite() {
                return Err(shadelab::UsageError(format!(
                    "--camera: the distance must be positive, not {distance}"
                )));
            }
            camera.azimuth_deg = azimuth;
            camera.elevation_deg = elevation;
            camera.distance = distance;
        }
        Ok(camera)
    }

    /// The light `--light` places, or the default one.
    pub fn light(&self) -> Light {
        self.light
            .map(|position| Light { position })
            .unwrap_or_default()
    }

    /// `--background` as the renderer takes it.
    pub fn background(&self) -> Option<[f32; 3]> {
        self.background.map(|b| b.map(|c| c as f32))
    }

    /// The `--set` values by name; a name given twice is a usage error.
    pub fn params(
        &self,
    ) -> Result<std::collections::BTreeMap<String, Vec<f64>>, shadelab::UsageError> {
        parameters(&self.set)
    }
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompilerArg {
    Naga,
    Glslang,
}

impl From<CompilerArg> for CompilerKind {
    fn from(c: CompilerArg) -> CompilerKind {
        match c {
            CompilerArg::Naga => CompilerKind::Naga,
            CompilerArg::Glslang => CompilerKind::Glslang,
        }
    }
}

/// How a pair is compiled: the same flags, with the same meaning, on every
/// command that compiles (`check`, `build`, `render`, the default command, `view`,
/// `accuracy`, `tradeoffs`).
#[derive(Args, Debug, Clone, Default)]
pub struct CompileFlags {
    /// Keep this compiler's SPIR-V or fail (default: naga's, glslang's where
    /// naga cannot compile the pair).
    #[arg(long, value_enum)]
    pub compiler: Option<CompilerArg>,
    /// Skip glslang's second opinion (faster; naga alone decides).
    #[arg(long)]
    pub no_glslang: bool,
    /// Fail when glslang is missing or crashes instead of warning.
    #[arg(long, conflicts_with = "no_glslang")]
    pub require_glslang: bool,
    /// Compile everything again instead of using the compile cache.
    #[arg(long)]
    pub no_cache: bool,
    /// The compile cache folder [default: $SHADELAB_CACHE_DIR, else
    /// $XDG_CACHE_HOME/shadelab/compile, else ~/.cache/shadelab/compile].
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    pub cache_dir: Option<PathBuf>,
}

impl CompileFlags {
    /// The checked configuration the flags stand for; `free_interface` is
    /// `check`'s and `build`'s own flag.
    pub fn options(&self, free_interface: bool) -> CompileOptions {
        let force = self.compiler.map(CompilerKind::from);
        CompileOptions {
            // `--compiler glslang` needs glslang even under --no-glslang.
            glslang: !self.no_glslang || force == Some(CompilerKind::Glslang),
            require_glslang: self.require_glslang,
            force,
            free_interface,
            cache: if self.no_cache {
                None
            } else {
                self.cache_dir
                    .clone()
                    .or_else(cache::default_dir)
                    .and_then(usable_cache)
            },
        }
    }
}

/// `dir` when entries can be written there; else `None`, with one warning per
/// process (a read-only home folder makes every compile uncached, which the
/// user should hear about once, not once per pair).
fn usable_cache(dir: PathBuf) -> Option<PathBuf> {
    static WARNED: std::sync::Once = std::sync::Once::new();
    match cache::Cache::probe(&dir) {
        Ok(_) => Some(dir),
        Err(e) => {
            WARNED.call_once(|| eprintln!("warning: {e}; compiling without a cache"));
            None
        }
    }
}

/// What every command that draws a named scene takes: the folders its names
/// are looked up in, how its pair compiles, and the device it draws on
/// (`render`, `accuracy`, `tradeoffs`).
#[derive(Args, Debug, Clone)]
pub struct SceneRunFlags {
    #[command(flatten)]
    pub folders: super::SceneFolders,
    #[command(flatten)]
    pub compile: CompileFlags,
    #[command(flatten)]
    pub device: DeviceFlags,
}

/// Which Vulkan device, with what checks, and how long a draw may take.
#[derive(Args, Debug, Clone)]
pub struct DeviceFlags {
    /// Use Vulkan device N (see `shadelab devices`).
    #[arg(long, value_name = "N")]
    pub device: Option<usize>,
    /// Turn on the Vulkan validation layers and fail on any message.
    #[arg(long)]
    pub validation: bool,
    /// Seconds a draw (a frame in `view`) may take before it is abandoned.
    #[arg(long, value_name = "SECONDS", default_value = "5", value_parser = parse_timeout)]
    pub timeout: Duration,
}

impl Default for DeviceFlags {
    fn default() -> Self {
        DeviceFlags {
            device: None,
            validation: false,
            timeout: Duration::from_secs(5),
        }
    }
}

impl DeviceFlags {
    pub fn renderer_options(&self) -> shadelab::render::RendererOptions {
        shadelab::render::RendererOptions {
            validation: self.validation,
            device_index: self.device,
            fence_timeout: self.timeout,
            ..shadelab::render::RendererOptions::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_vectors_and_parameters_parse() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert_eq!(parse_size("16384X1"), Ok((16384, 1)));
        assert!(parse_size("0x0").is_err());
        assert!(parse_size("16385x16").is_err());
        assert!(parse_size("640").is_err());
        assert!(parse_size("-1x5").is_err());
        assert_eq!(parse_vec3("1, 2.5,-3"), Ok([1.0, 2.5, -3.0]));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert_eq!(
            parse_set("tint=1,0,0.5"),
            Ok(("tint".to_string(), vec![1.0, 0.0, 0.5]))
        );
        assert_eq!(
            parse_set("use_map=true"),
            Ok(("use_map".to_string(), vec![1.0]))
        );
        assert!(parse_set("=3").is_err());
        // Finite in f64, infinite in the f32 the uniform holds.
        assert!(parse_set("shininess=1e40").is_err());
        assert!(parse_set("shininess=3e38").is_ok());
        assert!(parse_set("shininess").is_err());
        assert_eq!(parse_msaa("4"), Ok(4));
        assert!(parse_msaa("2").is_err());
        assert_eq!(parse_timeout("0.5"), Ok(Duration::from_millis(500)));
        assert!(parse_timeout("0").is_err());
        assert!(parse_timeout("3601").is_err());
        assert!(parse_timeout("inf").is_err());
    }

    #[test]
    fn a_parameter_given_twice_is_refused() {
        let set = vec![("a".to_string(), vec![1.0]), ("a".to_string(), vec![2.0])];
        assert!(parameters(&set).is_err());
        assert_eq!(parameters(&set[..1]).unwrap().len(), 1);
    }

    #[test]
    fn compile_flags_ask_for_glslang_unless_told_not_to() {
        let o = CompileFlags::default().options(false);
        assert!(o.glslang && o.force.is_none());
        let no = CompileFlags {
            no_glslang: true,
            ..CompileFlags::default()
        };
        assert!(!no.options(false).glslang);
        let forced = CompileFlags {
            no_glslang: true,
            compiler: Some(CompilerArg::Glslang),
            ..CompileFlags::default()
        };
        assert!(forced.options(false).glslang);
        let uncached = CompileFlags {
            no_cache: true,
            ..CompileFlags::default()
        };
        assert!(uncached.options(false).cache.is_none());
    }
}
