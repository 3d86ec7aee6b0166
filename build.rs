//! Compiles `src/compiler/glslang_lib.cpp` against glslang's static libraries
//! (Debian `glslang-dev`) and SPIRV-Tools' (`spirv-tools`), for the glslang
//! worker process. When either is missing, or `SHADELAB_WITHOUT_GLSLANG_LIB`
//! is set, the build still succeeds: the `glslang_lib` cfg is left unset and
//! shadelab runs glslangValidator once per job instead.

use std::path::{Path, PathBuf};

/// glslang's libraries, each before the ones it uses (static libraries are
/// searched once, left to right), then SPIRV-Tools, which the SPIR-V back end
/// calls.
const LIBRARIES: &[&str] = &[
    "glslang-default-resource-limits",
    "SPIRV",
    "glslang",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

const SOURCE: &str = "src/compiler/glslang_lib.cpp";

fn main() {
    println!("cargo:rustc-check-cfg=cfg(glslang_lib)");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed={SOURCE}");
    println!("cargo:rerun-if-env-changed=SHADELAB_WITHOUT_GLSLANG_LIB");
    println!("cargo:rerun-if-env-changed=SHADELAB_GLSLANG_LIB_DIR");

    if std::env::var_os("SHADELAB_WITHOUT_GLSLANG_LIB").is_some() {
        println!("cargo:warning=SHADELAB_WITHOUT_GLSLANG_LIB is set: glslang runs as glslangValidator processes");
        return;
    }
    let Some((include, lib_dir)) = find_glslang() else {
        println!("cargo:warning=glslang-dev not found (tools/setup installs it): glslang runs as glslangValidator processes");
        return;
    };
    let built = cc::Build::new()
        .cpp(true)
        .std("c++17")
        .include(&include)
        .file(SOURCE)
        // libstdc++ is named after glslang's libraries below: with
        // --as-needed a shared library named before them would be dropped.
        .cpp_link_stdlib(None)
        .try_compile("shadelab_glslang");
    if let Err(e) = built {
        println!("cargo:warning=compiling {SOURCE} failed ({e}): glslang runs as glslangValidator processes");
        return;
    }
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    for lib in LIBRARIES {
        println!("cargo:rustc-link-lib=static:-bundle={lib}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
    println!("cargo:rustc-link-lib=dylib=pthread");
    println!("cargo:rustc-cfg=glslang_lib");
}

/// The include folder holding `glslang/Public/ShaderLang.h` and the library
/// folder holding every library in [`LIBRARIES`]; `SHADELAB_GLSLANG_LIB_DIR`
/// names the latter when it is not a standard one.
fn find_glslang() -> Option<(PathBuf, PathBuf)> {
    let include = ["/usr/include", "/usr/local/include"]
        .iter()
        .map(PathBuf::from)
        .find(|dir| dir.join("glslang/Public/ShaderLang.h").is_file())?;
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(dir) = std::env::var_os("SHADELAB_GLSLANG_LIB_DIR") {
        candidates.push(dir.into());
    }
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    candidates.push(format!("/usr/lib/{arch}-{os}-gnu").into());
    candidates.extend(["/usr/lib", "/usr/local/lib", "/usr/lib64"].map(PathBuf::from));
    let lib_dir = candidates.into_iter().find(|dir| has_all(dir))?;
    Some((include, lib_dir))
}

fn has_all(dir: &Path) -> bool {
    LIBRARIES
        .iter()
        .all(|lib| dir.join(format!("lib{lib}.a")).is_file())
}
