//! `shadelab render` and `shadelab SHADER MODEL` as a user runs them: real
//! compiles and real lavapipe renders with validation on, checked by exit code,
//! output files and messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn shaders() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/shaders")
}

fn shadelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .args(args)
        .env("XDG_CACHE_HOME", dir.join("cache"))
        // With a display the default command opens the viewer instead.
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_no_panic(o: &Output) {
    let e = stderr(o);
    assert!(
        !e.contains("panicked") && !e.contains("RUST_BACKTRACE"),
        "{e}"
    );
}

#[test]
fn render_writes_the_png_the_exr_and_a_json_record() {
    let dir = tempfile::tempdir().unwrap();
    let sd = shaders();
    let out = shadelab(
        dir.path(),
        &[
            "render",
            "normals",
            "cube",
            "-o",
            "a.png",
            "--float",
            "a.exr",
            "--size",
            "64x48",
            "--shader-dir",
            sd.to_str().unwrap(),
            "--validation",
            "--json",
            "--set",
            "tint=1,0.5,0.25",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(64), Some(48))
    );
    assert_eq!(v["nan_pixels"].as_u64(), Some(0));
    assert_eq!(v["validation_messages"].as_array().map(Vec::len), Some(0));
    let bound = v["bound"].to_string();
    assert!(bound.contains("tint = 1,0.5,0.25 (given)"), "{bound}");
    assert!(!bound.contains("texture"), "{bound}");
    assert!(v["timings"]["gpu_draw_ms"].as_f64().is_some());
    let png = image::open(dir.path().join("a.png")).unwrap();
    assert_eq!((png.width(), png.height()), (64, 48));
    let exr = image::open(dir.path().join("a.exr")).unwrap().to_rgba32f();
    assert_eq!(exr.dimensions(), (64, 48));
}

#[test]
fn the_default_command_never_replaces_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let sd = shaders();
    let args = [
        "Normals",
        "cube",
        "--size",
        "32x32",
        "--shader-dir",
        sd.to_str().unwrap(),
    ];
    let first = shadelab(dir.path(), &args);
    assert!(first.status.success(), "{}", stderr(&first));
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(
        stdout.contains("Normals-cube.png") && stdout.contains("draw"),
        "{stdout}"
    );
    let made = dir.path().join("Normals-cube.png");
    std::fs::write(&made, b"the user's own file").unwrap();
    let second = shadelab(dir.path(), &args);
    assert!(second.status.success(), "{}", stderr(&second));
    assert_eq!(std::fs::read(&made).unwrap(), b"the user's own file");
    assert!(String::from_utf8_lossy(&second.stdout).contains("Normals-cube-1.png"));
    assert!(image::open(dir.path().join("Normals-cube-1.png")).is_ok());
}

#[test]
fn bad_input_gives_a_clear_message_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let sd = shaders();
    let sd = sd.to_str().unwrap();
    let not_png = shaders().join("not-a-png.txt");
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["--size", "0x0"],
            2,
            "--size <WxH>': `0x0`: each side must be 1..=16384",
        ),
        (
            vec!["--size", "100000x100000"],
            2,
            "each side must be 1..=16384",
        ),
        (vec!["--size", "huge"], 2, "WIDTHxHEIGHT"),
        (
            vec!["--set", "shininess=8"],
            2,
            "tint (vec3, default 1,1,1)",
        ),
        (vec!["--set", "tint=1,2"], 2, "expected 3 value(s)"),
        (vec!["--msaa", "2"], 2, "1 or 4"),
        (vec!["--device", "7"], 2, "--device 7"),
        (
            vec!["--normal-map", not_png.to_str().unwrap()],
            1,
            "not-a-png.txt",
        ),
    ];
    for (extra, code, needle) in cases {
        let mut args = vec![
            "render",
            "normals",
            "cube",
            "-o",
            "x.png",
            "--shader-dir",
            sd,
        ];
        args.extend(&extra);
        let out = shadelab(dir.path(), &args);
        assert_eq!(out.status.code(), Some(code), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{extra:?}: {}", stderr(&out));
        assert_no_panic(&out);
    }
    let out = shadelab(
        dir.path(),
        &["render", "normalz", "cube", "--shader-dir", sd],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("Normals"), "{}", stderr(&out));
    assert!(!dir.path().join("x.png").exists());
}

#[test]
fn an_endless_shader_ends_with_an_error_in_a_few_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let sd = shaders();
    let start = Instant::now();
    let out = shadelab(
        dir.path(),
        &[
            "render",
            "endless",
            "sphere",
            "-o",
            "x.png",
            "--timeout",
            "1",
            "--shader-dir",
            sd.to_str().unwrap(),
        ],
    );
    let took = start.elapsed();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("did not finish within 1s"),
        "{}",
        stderr(&out)
    );
    assert_no_panic(&out);
    assert!(
        took < Duration::from_secs(15),
        "the process took {took:?} to end"
    );
}

#[test]
fn without_a_model_the_shader_names_a_scene_and_flags_override_it() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let glsl = root.join("glsl");
    let scenes = root.join("scenes");
    let out = shadelab(
        dir.path(),
        &[
            "render",
            "uv",
            "-o",
            "uv.png",
            "--size",
            "40x30",
            "--validation",
            "--json",
            "--shader-dir",
            glsl.to_str().unwrap(),
            "--scene-dir",
            scenes.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "uv-torus");
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(40), Some(30))
    );
    assert!(
        v["bound"].to_string().contains("normal map 'bumpy'"),
        "{}",
        v["bound"]
    );

    let out = shadelab(
        dir.path(),
        &["render", "phongb", "--scene-dir", scenes.to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("did you mean `phong_b`"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn render_all_draws_every_scene_in_one_process_and_replaces_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (glsl, scenes) = (root.join("glsl"), root.join("scenes"));
    let args = [
        "render",
        "--all",
        "--out-dir",
        "pictures",
        "--size",
        "48x48",
        "--shader-dir",
        glsl.to_str().unwrap(),
        "--scene-dir",
        scenes.to_str().unwrap(),
        "--validation",
    ];
    let first = shadelab(dir.path(), &args);
    assert_no_panic(&first);
    assert!(first.status.success(), "{}", stderr(&first));
    let names: Vec<String> = std::fs::read_dir(&scenes)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    assert!(names.len() >= 8, "{names:?}");
    for name in &names {
        let png = dir.path().join("pictures").join(format!("{name}.png"));
        let img = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!((img.width(), img.height()), (48, 48));
    }
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(
        stdout.contains(&format!("{} pictures in", names.len())),
        "{stdout}"
    );

    // A second run keeps the first run's pictures and numbers its own.
    let before = std::fs::read(dir.path().join("pictures/uv.png")).unwrap();
    let second = shadelab(dir.path(), &args);
    assert!(second.status.success(), "{}", stderr(&second));
    assert_eq!(
        std::fs::read(dir.path().join("pictures/uv.png")).unwrap(),
        before
    );
    assert!(dir.path().join("pictures/uv-1.png").exists());

    // --all takes no SHADER.
    let both = shadelab(dir.path(), &["render", "--all", "phong_b"]);
    assert_eq!(both.status.code(), Some(2), "{}", stderr(&both));
}

/// The course's GL viewer's window conventions, in the course pipeline:
/// `dFdy` has GL's sign, so the flat-shading normal students write,
/// `cross(dFdx(p), dFdy(p))`, points out of the surface and the sphere is
/// lit as with its smooth normals (with a flipped sign it points in and the
/// lit side is black); and `gl_FragCoord` counts from the lower left, or
/// from the upper left where the shader asks for `origin_upper_left`.
#[test]
fn dfdy_and_gl_fragcoord_follow_gl_in_the_course_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let glsl = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    let vs = std::fs::read_to_string(glsl.join("vsPhong_b.txt")).unwrap();
    let fragment = |normal: &str, colour: &str| {
        format!(
            "#version 150\n\
             in vec3 position_cam;\nin vec3 normal_cam;\nin vec3 to_light_cam;\nin vec3 vertex_color;\n\
             out vec4 frag_color;\n\
             void main() {{\n\
                 vec3 N = {normal};\n\
                 float NL = max(dot(N, normalize(to_light_cam)), 0.0);\n\
                 frag_color = vec4({colour}, 1.0);\n\
             }}\n"
        )
    };
    let pairs = [
        (
            "Smooth",
            fragment("normalize(normal_cam)", "vertex_color * (0.1 + 0.8 * NL)"),
        ),
        (
            "Flat",
            fragment(
                "normalize(cross(dFdx(position_cam), dFdy(position_cam)))",
                "vertex_color * (0.1 + 0.8 * NL)",
            ),
        ),
        // Red where GL's window y is below the middle row (128 / 2).
        (
            "Rows",
            fragment(
                "normal_cam",
                "gl_FragCoord.y < 64.0 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0)",
            ),
        ),
        // The same, with y counted from the top row.
        (
            "UpperLeft",
            fragment(
                "normal_cam",
                "gl_FragCoord.y < 64.0 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0)",
            )
            .replacen(
                "#version 150\n",
                "#version 150\nlayout(origin_upper_left) in vec4 gl_FragCoord;\n",
                1,
            ),
        ),
    ];
    let mut pictures = Vec::new();
    for (name, fs) in &pairs {
        std::fs::write(dir.path().join(format!("vs{name}.txt")), &vs).unwrap();
        std::fs::write(dir.path().join(format!("fs{name}.txt")), fs).unwrap();
        let png = format!("{name}.png");
        let o = shadelab(
            dir.path(),
            &[
                "render",
                name,
                "sphere",
                "-o",
                &png,
                "--size",
                "128x128",
                "--shader-dir",
                ".",
                "--validation",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        pictures.push(image::open(dir.path().join(&png)).unwrap().to_rgb8());
    }
    let (smooth, flat) = (&pictures[0], &pictures[1]);
    // Over the sphere (lit or not: the ambient term marks it), the facets'
    // shading is the smooth shading's within a few levels on average.
    let on_sphere: Vec<(u32, u32)> = (0..128)
        .flat_map(|y| (0..128).map(move |x| (x, y)))
        .filter(|&(x, y)| smooth.get_pixel(x, y).0.iter().any(|&c| c > 0))
        .collect();
    assert!(on_sphere.len() > 3000, "{} pixels", on_sphere.len());
    let mean = |img: &image::RgbImage| {
        on_sphere
            .iter()
            .map(|&(x, y)| img.get_pixel(x, y).0[0] as f64)
            .sum::<f64>()
            / on_sphere.len() as f64
    };
    let difference = on_sphere
        .iter()
        .map(|&(x, y)| {
            (smooth.get_pixel(x, y).0[0] as f64 - flat.get_pixel(x, y).0[0] as f64).abs()
        })
        .sum::<f64>()
        / on_sphere.len() as f64;
    assert!(
        difference < 6.0,
        "flat shading differs from smooth by {difference:.1}/255 on average \
         (smooth mean {:.1}, flat mean {:.1}): dFdy's sign is not GL's",
        mean(smooth),
        mean(flat)
    );
    // The picture is upright: GL's lower rows (red) are the PNG's last rows;
    // under `origin_upper_left` they are its first rows.
    for (rows, red_rows, blue_rows) in [
        (&pictures[2], 70..120, 8..58),
        (&pictures[3], 8..58, 70..120),
    ] {
        let count = |colour: [u8; 3], ys: std::ops::Range<u32>| {
            ys.map(|y| {
                (0..128)
                    .filter(|&x| rows.get_pixel(x, y).0 == colour)
                    .count()
            })
            .sum::<usize>()
        };
        let (red, blue) = ([255, 0, 0], [0, 0, 255]);
        let (reds, blues) = (count(red, red_rows.clone()), count(blue, blue_rows.clone()));
        assert!(reds > 1000 && blues > 1000, "red {reds}, blue {blues}");
        assert_eq!(count(red, blue_rows) + count(blue, red_rows), 0);
    }
}
