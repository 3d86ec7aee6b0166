//! The viewer under a real X server (Xvfb) on lavapipe with validation on: each
//! test starts its own Xvfb and runs the `shadelab view` binary with a script.
//! Without Xvfb the tests say so and skip.

mod skip;
mod xvfb;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use xvfb::Xvfb;

/// A working folder with a copy of the repository's shaders.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let glsl = Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
    std::fs::create_dir(dir.path().join("glsl")).unwrap();
    for entry in std::fs::read_dir(&glsl).into_iter().flatten().flatten() {
        std::fs::copy(
            entry.path(),
            dir.path().join("glsl").join(entry.file_name()),
        )
        .unwrap();
    }
    dir
}

fn shadelab(dir: &Path, display: Option<&str>, args: &[&str]) -> Output {
    shadelab_with(dir, display, args, &[])
}

/// `shadelab`, with `env` set for it too.
fn shadelab_with(dir: &Path, display: Option<&str>, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    cmd.current_dir(dir).args(args).envs(env.iter().copied());
    // Pipeline and compile caches stay inside the test's folder.
    cmd.env("XDG_CACHE_HOME", dir.join("cache"));
    cmd.env_remove("WAYLAND_DISPLAY");
    match display {
        Some(d) => cmd.env("DISPLAY", d),
        None => cmd.env_remove("DISPLAY"),
    };
    cmd.output().expect("shadelab runs")
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `shadelab view` with validation and a script; asserts a clean exit.
fn view_ok(x: &Xvfb, dir: &Path, script: &str, extra: &[&str]) -> String {
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut args = vec![
        "view",
        "phong_b",
        "bunny.obj",
        "--validation",
        "--script",
        "script.txt",
    ];
    args.extend_from_slice(extra);
    let out = shadelab(dir, Some(&x.display), &args);
    let (stdout, stderr) = text(&out);
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status.code()
    );
    assert!(
        !stdout.to_lowercase().contains("validation")
            && !stderr.to_lowercase().contains("validation"),
        "validation messages:\n{stdout}\n{stderr}"
    );
    stdout
}

#[test]
fn the_window_opens_draws_n_frames_and_closes_cleanly() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let stdout = view_ok(
        &x,
        dir.path(),
        "frame 2\ntitle\nkey h\n",
        &["--frames", "12"],
    );
    assert!(stdout.contains("12 frames drawn"), "{stdout}");
    assert!(
        stdout.contains("shadelab view keys:") && stdout.contains("SPACE"),
        "H prints the key map: {stdout}"
    );
    assert!(stdout.contains("title: shadelab: Phong_b"), "{stdout}");
}

#[test]
fn quitting_from_the_script_closes_cleanly_before_the_frame_limit() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let stdout = view_ok(
        &x,
        dir.path(),
        "frame 3\nkey escape\n",
        &["--frames", "1000"],
    );
    let drawn: u64 = stdout
        .lines()
        .find_map(|l| l.strip_suffix(" frames drawn")?.parse().ok())
        .expect("frame count printed");
    assert!((3..1000).contains(&drawn), "{drawn}");
}

#[test]
fn a_broken_script_is_a_usage_error_with_file_and_line() {
    let dir = workdir();
    std::fs::write(dir.path().join("bad.txt"), "frame 1\nkey enter\n").unwrap();
    let out = shadelab(
        dir.path(),
        None,
        &["view", "phong_b", "bunny.obj", "--script", "bad.txt"],
    );
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.txt:2: unknown key `enter`"),
        "{stderr}"
    );
}

#[test]
fn an_unknown_pair_suggests_the_closest() {
    let dir = workdir();
    let out = shadelab(dir.path(), None, &["view", "phong_bb", "bunny.obj"]);
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("Phong_b"), "{stderr}");
}

#[test]
fn without_a_display_the_viewer_says_so_and_fails() {
    let dir = workdir();
    let out = shadelab(
        dir.path(),
        None,
        &["view", "phong_b", "bunny.obj", "--frames", "1"],
    );
    let (_, stderr) = text(&out);
    // No display is the machine's limit, as no Vulkan is: exit 3.
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("cannot open a window"), "{stderr}");
    assert!(stderr.contains("DISPLAY"), "{stderr}");
    assert!(
        !stderr.contains(".rs:"),
        "a path into a dependency: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// An RGB8 image read back from a PNG the viewer wrote.
struct Png {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

fn png(path: &Path) -> Png {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    Png {
        width: img.width(),
        height: img.height(),
        rgb: img.into_raw(),
    }
}

impl Png {
    /// Pixels that are not the (black) background.
    fn coverage(&self) -> f64 {
        let lit = self
            .rgb
            .chunks_exact(3)
            .filter(|p| p.iter().any(|&c| c > 8))
            .count();
        lit as f64 / (self.width * self.height) as f64
    }

    /// Mean of each channel over the lit pixels.
    fn mean_lit(&self) -> [f64; 3] {
        let lit: Vec<&[u8]> = self
            .rgb
            .chunks_exact(3)
            .filter(|p| p.iter().any(|&c| c > 8))
            .collect();
        let n = lit.len().max(1) as f64;
        [0, 1, 2].map(|c| lit.iter().map(|p| p[c] as f64).sum::<f64>() / n)
    }

    fn max_difference(&self, other: &Png) -> u8 {
        assert_eq!((self.width, self.height), (other.width, other.height));
        self.rgb
            .iter()
            .zip(&other.rgb)
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0)
    }
}

/// The fragment shader with its output multiplied by `tint` (or, with `broken`,
/// a missing semicolon on line 27).
fn phong_b_variant(dir: &Path, tint: &str, broken: bool) -> String {
    let fs = std::fs::read_to_string(dir.join("glsl/fsPhong_b.txt")).unwrap();
    let last = "frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0);";
    assert!(fs.contains(last), "fsPhong_b.txt changed; update the test");
    let new = if broken {
        "frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0)".to_string()
    } else {
        format!("frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0) * {tint};")
    };
    fs.replace(last, &new)
}

#[test]
fn the_screenshot_matches_render_for_the_same_scene() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    view_ok(
        &x,
        dir.path(),
        "",
        &[
            "--size",
            "256x192",
            "--frames",
            "3",
            "--screenshot",
            "view.png",
        ],
    );
    let shot = png(&dir.path().join("view.png"));
    assert_eq!((shot.width, shot.height), (256, 192));

    // The same scene through the library, as `shadelab render` draws it.
    use shadelab::render::{RenderSettings, Renderer, RendererOptions};
    let sources =
        shadelab::compiler::discover::find_pair(&dir.path().join("glsl"), "phong_b").unwrap();
    let compiled = shadelab::compiler::compile_pair(&sources, &Default::default())
        .unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let mesh = shadelab::model::load("bunny.obj", &Default::default()).unwrap();
    let map = shadelab::normal_map::load_normal_map("flat").unwrap();
    let mut renderer = Renderer::new(RendererOptions {
        validation: true,
        cache_dir: None,
        ..RendererOptions::default()
    })
    .unwrap();
    let settings = RenderSettings {
        size: (256, 192),
        ..RenderSettings::default()
    };
    let out = renderer
        .render(&compiled.pair, &mesh, Some(&map), &settings)
        .unwrap();
    assert!(
        renderer.validation_messages().is_empty(),
        "{:?}",
        renderer.validation_messages()
    );
    let rendered = Png {
        width: out.width,
        height: out.height,
        rgb: out.rgb8(),
    };
    // Same renderer, same scene: equal but for rounding (the viewer's `time`
    // uniform differs, and phong_b does not read it).
    assert!(
        shot.max_difference(&rendered) <= 1,
        "max difference {}",
        shot.max_difference(&rendered)
    );
    assert!(
        (0.05..0.8).contains(&shot.coverage()),
        "coverage {}",
        shot.coverage()
    );
}

#[test]
fn saving_the_shader_changes_the_frames_and_a_broken_save_keeps_the_last_good_image() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let d = dir.path();
    std::fs::write(
        d.join("red.txt"),
        phong_b_variant(d, "vec4(1.0, 0.2, 0.2, 1.0)", false),
    )
    .unwrap();
    std::fs::write(d.join("broken.txt"), phong_b_variant(d, "", true)).unwrap();
    std::fs::write(
        d.join("green.txt"),
        phong_b_variant(d, "vec4(0.2, 1.0, 0.2, 1.0)", false),
    )
    .unwrap();
    let script = "frame 3\nwrite before.png\n\
                  copy red.txt glsl/fsPhong_b.txt\nwait-reload\nframe 2\nwrite red.png\n\
                  copy broken.txt glsl/fsPhong_b.txt\nwait-reload\nframe 3\ntitle\nwrite broken.png\n\
                  copy green.txt glsl/fsPhong_b.txt\nwait-reload\nframe 2\ntitle\nwrite green.png\n\
                  quit\n";
    let script_path = d.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let out = shadelab(
        d,
        Some(&x.display),
        &[
            "view",
            "phong_b",
            "bunny.obj",
            "--validation",
            "--script",
            "script.txt",
            "--size",
            "200x200",
        ],
    );
    let (stdout, stderr) = text(&out);
    assert!(
        out.status.success(),
        "exit {:?}\n{stdout}\n{stderr}",
        out.status.code()
    );

    let [before, red, broken, green] =
        ["before", "red", "broken", "green"].map(|n| png(&d.join(format!("{n}.png"))));
    let [r, g, _] = red.mean_lit();
    assert!(r > 2.0 * g, "the red edit shows: mean {:?}", red.mean_lit());
    assert!(
        before.max_difference(&red) > 50,
        "the edit changed the frames"
    );
    assert_eq!(
        broken.max_difference(&red),
        0,
        "the broken save keeps the last good image"
    );
    let [r, g, _] = green.mean_lit();
    assert!(
        g > 2.0 * r,
        "the fixed save recovers: mean {:?}",
        green.mean_lit()
    );

    let titles: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("title: "))
        .collect();
    assert_eq!(titles.len(), 2, "{stdout}");
    assert!(
        titles[0].contains("RELOAD FAILED: fsPhong_b.txt:"),
        "{}",
        titles[0]
    );
    assert!(titles[0].contains("last good"), "{}", titles[0]);
    assert!(!titles[1].contains("FAILED"), "{}", titles[1]);
    assert!(
        stderr.contains("fsPhong_b.txt"),
        "diagnostics on the terminal:\n{stderr}"
    );
}

#[test]
fn resizing_the_window_keeps_drawing_at_the_new_size() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    view_ok(
        &x,
        dir.path(),
        "frame 3\nwrite big.png\nresize 320 200\nframe 10\nwrite small.png\nresize 64 300\nframe 10\nwrite tall.png\n",
        &["--size", "400x300", "--frames", "30"],
    );
    for (name, size) in [
        ("big", (400, 300)),
        ("small", (320, 200)),
        ("tall", (64, 300)),
    ] {
        let p = png(&dir.path().join(format!("{name}.png")));
        assert_eq!((p.width, p.height), size, "{name}");
        assert!(
            p.coverage() > 0.02,
            "{name}: the model is drawn ({})",
            p.coverage()
        );
    }
}

#[test]
fn keys_and_drags_change_what_is_drawn() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let stdout = view_ok(
        &x,
        dir.path(),
        "frame 2\nwrite a.png\nshift-drag 200 0\nframe 2\nwrite light.png\n\
         key r\nframe 2\nwrite reset.png\n\
         key p\nkey ]\nkey ]\ntitle\nframe 2\nwrite brighter.png\n\
         key s\nkey f12\nkey m\nframe 2\ntitle\nkey tab\nframe 2\ntitle\nkey shift+tab\nkey shift+tab\nframe 2\ntitle\n",
        &["--size", "160x160", "--frames", "40"],
    );
    let d = dir.path();
    let [a, light, reset, brighter] =
        ["a", "light", "reset", "brighter"].map(|n| png(&d.join(format!("{n}.png"))));
    assert!(
        a.max_difference(&light) > 30,
        "moving the light changes the shading"
    );
    assert_eq!(a.max_difference(&reset), 0, "R resets the light");
    let sum = |p: &Png| p.mean_lit().iter().sum::<f64>();
    assert!(sum(&brighter) > sum(&reset), "raising ka brightens");
    let titles: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("title: "))
        .collect();
    assert!(
        titles[0].contains("ka = 0.12 "),
        "two steps of 0.01: {}",
        titles[0]
    );
    assert!(
        titles[1].contains("teapot.obj"),
        "M goes to the next model: {}",
        titles[1]
    );
}

#[test]
fn the_default_command_opens_the_viewer_with_a_display_and_renders_a_file_when_asked() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir.path())
        .args(["phong_b", "bunny.obj", "--size", "64x64"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_CACHE_HOME", dir.path().join("cache"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A viewer keeps running; a render would have exited within this time.
    std::thread::sleep(std::time::Duration::from_secs(4));
    let still_open = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    assert!(
        still_open,
        "the window stayed open: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let pngs = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .count();
    assert_eq!(pngs, 0, "no file is rendered");

    let out = shadelab(
        dir.path(),
        Some(&x.display),
        &["phong_b", "bunny.obj", "-o", "asked.png", "--size", "64x64"],
    );
    assert!(out.status.success(), "{}", text(&out).1);
    assert_eq!(
        png(&dir.path().join("asked.png")).width,
        64,
        "an output file means render"
    );
}

/// fsPhong_b with loops that do not end on their own before its last line:
/// lavapipe cuts each loop at 65535 turns, so there are 256 of them one after
/// another (about 50 s a frame at 200x200 on one lavapipe thread). Returns the
/// source and the line of its first loop.
fn phong_b_looping(dir: &Path) -> (String, usize) {
    let fs = std::fs::read_to_string(dir.join("glsl/fsPhong_b.txt")).unwrap();
    let last = "    frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0);";
    let at = fs
        .find(last)
        .expect("fsPhong_b.txt changed; update the test");
    let mut loops = String::from("    float turns = 0.0;\n");
    let first_loop = fs[..at].lines().count() + 2;
    for k in 0..256 {
        loops.push_str(&format!(
            "    for (float x = gl_FragCoord.x + {k}.0; x >= 0.0; x = x * 1.0001 + 1.0) \
             {{ turns += 1.0; }}\n"
        ));
    }
    let looping = format!(
        "{}{loops}    frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0) \
         * min(turns, 1.0);{}",
        &fs[..at],
        &fs[at + last.len()..]
    );
    assert!(looping
        .lines()
        .nth(first_loop - 1)
        .unwrap()
        .contains("for ("));
    (looping, first_loop)
}

#[test]
fn a_save_that_loops_forever_is_abandoned_and_the_viewer_goes_on_with_the_last_good_pair() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    let d = dir.path();
    let (looping, loop_line) = phong_b_looping(d);
    std::fs::write(d.join("loop.txt"), looping).unwrap();
    std::fs::write(
        d.join("green.txt"),
        phong_b_variant(d, "vec4(0.2, 1.0, 0.2, 1.0)", false),
    )
    .unwrap();
    let vertex = std::fs::read(d.join("glsl/vsPhong_b.txt")).unwrap();
    // The looping save, then SPACE reloads it and it loops again, then the fix
    // is saved.
    let script = "frame 3\nwrite before.png\n\
                  copy loop.txt glsl/fsPhong_b.txt\nwait-reload 60000\nframe 3\ntitle\nwrite during.png\n\
                  key space\nframe 3\ntitle\nwrite again.png\n\
                  copy green.txt glsl/fsPhong_b.txt\nwait-reload 60000\nframe 2\ntitle\nwrite fixed.png\n\
                  quit\n";
    std::fs::write(d.join("script.txt"), script).unwrap();
    let start = std::time::Instant::now();
    let out = shadelab_with(
        d,
        Some(&x.display),
        &[
            "view",
            "phong_b",
            "bunny.obj",
            "--validation",
            "--script",
            "script.txt",
            "--size",
            "200x200",
            "--timeout",
            "3",
        ],
        // One lavapipe thread: the looping frame's length does not shrink with
        // the machine's cores, so it outlasts the limit everywhere. The limit
        // (3 s) leaves room for a new device's first good frame, in which
        // lavapipe compiles the fragment shader, on a busy machine.
        &[("LP_NUM_THREADS", "1")],
    );
    let took = start.elapsed();
    let (stdout, stderr) = text(&out);
    let all = format!(
        "exit {:?}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status.code()
    );
    // The viewer stayed: the script ran to its end and quit cleanly, with every
    // validation message (of the abandoned devices too) a failure.
    assert!(out.status.success(), "{all}");
    assert!(stdout.contains("frames drawn"), "{all}");
    assert!(
        !stdout.to_lowercase().contains("validation")
            && !stderr.to_lowercase().contains("validation"),
        "{all}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{all}"
    );
    assert!(took < std::time::Duration::from_secs(90), "took {took:?}");

    // The terminal says why, once per frame past the limit.
    let location = format!("fsPhong_b.txt:{loop_line}?");
    assert_eq!(
        stderr
            .matches(&format!(
                "error: {location}: the draw did not finish within 3s"
            ))
            .count(),
        2,
        "{all}"
    );
    assert_eq!(
        stderr
            .matches("the viewer goes on with a new device in a new window")
            .count(),
        2,
        "{all}"
    );
    assert!(
        stderr.contains(&format!(
            "line {loop_line} holds the first loop of fsPhong_b.txt"
        )),
        "{all}"
    );

    // So does the title, the place first.
    let titles: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("title: "))
        .collect();
    assert_eq!(titles.len(), 3, "{all}");
    for title in &titles[..2] {
        assert!(
            title.starts_with(&format!(
                "title: RELOAD FAILED: {location} — the last save looped past 3 s (--timeout); \
                 showing the last good pair"
            )),
            "{title}"
        );
        assert!(title.contains("last good]"), "{title}");
    }
    assert!(!titles[2].contains("FAILED"), "{}", titles[2]);

    // The last good pair is drawn again, on the new device, and the fix shows.
    let [before, during, again, fixed] =
        ["before", "during", "again", "fixed"].map(|n| png(&d.join(format!("{n}.png"))));
    assert!(before.coverage() > 0.05, "coverage {}", before.coverage());
    assert_eq!(
        during.max_difference(&before),
        0,
        "the last good pair again"
    );
    assert_eq!(again.max_difference(&before), 0, "the last good pair again");
    assert!(fixed.coverage() > 0.05, "coverage {}", fixed.coverage());
    let [r, g, _] = fixed.mean_lit();
    assert!(
        g > 2.0 * r,
        "the fixed save shows: mean {:?}",
        fixed.mean_lit()
    );

    // The student's other file is as it was.
    assert_eq!(std::fs::read(d.join("glsl/vsPhong_b.txt")).unwrap(), vertex);
}

/// The names of the windows on `display` whose name contains `name`
/// (`xdotool search`, `--onlyvisible` with `visible`).
fn windows_named(display: &str, name: &str, visible: bool) -> Vec<String> {
    let mut cmd = Command::new("xdotool");
    cmd.arg("search");
    if visible {
        cmd.arg("--onlyvisible");
    }
    let found = cmd
        .args(["--name", name])
        .env("DISPLAY", display)
        .output()
        .unwrap();
    String::from_utf8_lossy(&found.stdout)
        .lines()
        .map(|id| {
            let named = Command::new("xdotool")
                .args(["getwindowname", id])
                .env("DISPLAY", display)
                .output()
                .unwrap();
            String::from_utf8_lossy(&named.stdout).trim().to_string()
        })
        .collect()
}

#[test]
fn after_a_frame_past_the_limit_one_new_window_shows_why_in_its_title() {
    let Some(x) = Xvfb::start() else { return };
    let found = Command::new("sh")
        .args(["-c", "command -v xdotool"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        skip::missing("xdotool", "tools/setup installs the xdotool package");
        return;
    }
    let dir = workdir();
    let d = dir.path();
    std::fs::write(d.join("loop.txt"), phong_b_looping(d).0).unwrap();
    // No quit: the viewer stays open after the script.
    std::fs::write(
        d.join("script.txt"),
        "frame 3\ncopy loop.txt glsl/fsPhong_b.txt\nwait-reload 60000\nframe 3\nwrite during.png\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(d)
        .args(["view", "phong_b", "bunny.obj", "--size", "200x200"])
        .args(["--validation", "--timeout", "3", "--script", "script.txt"])
        .env("DISPLAY", &x.display)
        .env("LP_NUM_THREADS", "1")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_CACHE_HOME", d.join("cache"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let mut visible = Vec::new();
    while std::time::Instant::now() < deadline {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the viewer ended: {}",
            String::from_utf8_lossy(&child.wait_with_output().unwrap().stderr)
        );
        if d.join("during.png").exists() {
            visible = windows_named(&x.display, "shadelab", true);
            if visible.iter().any(|t| t.contains("RELOAD FAILED")) {
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let all = windows_named(&x.display, "shadelab", false);
    let _ = child.kill();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(visible.len(), 1, "one window shows: {visible:?}\n{stderr}");
    assert!(
        visible[0].starts_with("RELOAD FAILED: fsPhong_b.txt:")
            && visible[0].contains("looped past 3 s (--timeout); showing the last good pair"),
        "{visible:?}"
    );
    // The window of the abandoned device is hidden, kept for the surface that
    // its swapchain still holds.
    assert_eq!(all.len(), 2, "{all:?}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_window_destroyed_under_the_viewer_ends_it_cleanly() {
    let Some(x) = Xvfb::start() else { return };
    let found = Command::new("sh")
        .args(["-c", "command -v xdotool"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        skip::missing("xdotool", "tools/setup installs the xdotool package");
        return;
    }
    let dir = workdir();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir.path())
        .args(["view", "phong_b", "cube", "--size", "160x160"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_CACHE_HOME", dir.path().join("cache"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the window, then destroy it as a crashing window manager would.
    let search = Command::new("xdotool")
        .args(["search", "--sync", "--name", "shadelab"])
        .env("DISPLAY", &x.display)
        .output()
        .unwrap();
    let id = String::from_utf8_lossy(&search.stdout)
        .lines()
        .next()
        .unwrap_or_default()
        .to_string();
    assert!(!id.is_empty(), "the viewer's window appears");
    std::thread::sleep(std::time::Duration::from_millis(500));
    let closed = Command::new("xdotool")
        .args(["windowclose", &id])
        .env("DISPLAY", &x.display)
        .status()
        .unwrap();
    assert!(closed.success());
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while child.try_wait().unwrap().is_none() {
        assert!(
            std::time::Instant::now() < deadline,
            "the viewer went on without its window"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("the window was closed"), "{stderr}");
}

#[test]
fn a_screenshot_that_cannot_be_written_is_a_message_and_the_viewer_goes_on() {
    let Some(x) = Xvfb::start() else { return };
    let dir = workdir();
    std::fs::write(dir.path().join("script.txt"), "frame 2\nkey s\nframe 3\n").unwrap();
    // Nobody can create files in /proc, root included.
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir("/proc")
        .args([
            "view", "phong_b", "cube", "--size", "96x96", "--frames", "6", "--script",
        ])
        .arg(dir.path().join("script.txt"))
        .arg("--shader-dir")
        .arg(dir.path().join("glsl"))
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_CACHE_HOME", dir.path().join("cache"))
        .output()
        .unwrap();
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "{stdout}{stderr}");
    assert!(stderr.contains("screenshot not saved"), "{stderr}");
    assert!(
        stdout.contains("6 frames drawn"),
        "the viewer went on: {stdout}"
    );
}
