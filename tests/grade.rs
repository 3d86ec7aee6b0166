//! `shadelab grade` on a synthetic class made here from the reference solutions
//! in `glsl/`: hand-ins with the constants and uniform names changed pass with
//! those constants fitted back; hand-ins with a TA's usual mistakes fail with
//! the finding that names the mistake. Real Vulkan on lavapipe, validation on.

use shadelab::compiler::{CompileOptions, CompilerKind};
use shadelab::grade::report::junit_xml;
use shadelab::grade::rubric::Rubric;
use shadelab::grade::submissions::find_submissions;
use shadelab::grade::{grade, ClassReport, GradeOptions, ProblemReport, Status};
use shadelab::reference::Problem;
use shadelab::render::RendererOptions;
use std::path::Path;
use std::time::Duration;

fn glsl(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("glsl")
            .join(name),
    )
    .unwrap()
}

/// Replaces whole words (identifiers and numbers are whole words here).
fn rename(text: &str, pairs: &[(&str, &str)]) -> String {
    let mut out = text.to_string();
    for (from, to) in pairs {
        let mut result = String::new();
        let mut rest = out.as_str();
        while let Some(at) = rest.find(from) {
            let before = rest[..at].chars().last();
            let after = rest[at + from.len()..].chars().next();
            let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            result.push_str(&rest[..at]);
            result.push_str(if word(before) || word(after) {
                from
            } else {
                to
            });
            rest = &rest[at + from.len()..];
        }
        result.push_str(rest);
        out = result;
    }
    out
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(name), text).unwrap();
}

/// The student's constants: ka 0.15, kd 0.7, ks 0.35, exponent 20, renamed.
const CONSTANTS: &[(&str, &str)] = &[
    ("ka", "k_ambient"),
    ("kd", "k_diffuse"),
    ("ks", "k_specular"),
    ("shininess", "n_exp"),
    ("0.1", "0.15"),
    ("0.8", "0.7"),
    ("0.5", "0.35"),
    ("32.0", "20.0"),
];

fn pair(dir: &Path, problem: &str, vs: &str, fs: &str) {
    write(dir, &format!("vs{problem}.txt"), vs);
    write(dir, &format!("fs{problem}.txt"), fs);
}

fn own(problem: &str) -> (String, String) {
    (
        glsl(&format!("vs{problem}.txt")),
        rename(&glsl(&format!("fs{problem}.txt")), CONSTANTS),
    )
}

fn make_class(root: &Path) {
    let good = root.join("alice");
    for p in ["Simple", "Phong_b", "BlinnPhong"] {
        let (vs, fs) = own(p);
        pair(&good, p, &vs, &fs);
    }
    // Half-Life's 0.5 N.L + 0.5 is the assignment's, not the student's.
    pair(
        &good,
        "Halflife",
        &glsl("vsHalflife.txt"),
        &glsl("fsHalflife.txt"),
    );
    let phong_a = rename(&glsl("vsPhong_a.txt"), CONSTANTS);
    pair(&good, "Phong_a", &phong_a, &glsl("fsPhong_a.txt"));

    // Windows files: CRLF, a BOM, and the names spelt in capitals.
    let crlf = root.join("bob");
    let (vs, fs) = own("Phong_b");
    let dos = |t: &str| format!("\u{feff}{}", t.replace('\n', "\r\n"));
    write(&crlf, "VSPHONG_B.TXT", &dos(&vs));
    write(&crlf, "FsPhong_b.txt", &dos(&fs));

    let m = root.join("carol");
    // Phong_b handed in as the per-vertex pair.
    pair(&m, "Phong_b", &phong_a, &glsl("fsPhong_a.txt"));
    // Blinn-Phong handed in as Phong's reflection vector.
    let (vs, fs) = own("Phong_b");
    pair(&m, "BlinnPhong", &vs, &fs);
    // Half-Life with the light left in world space.
    let world =
        glsl("vsHalflife.txt").replace("(View * vec4(light_position, 1.0)).xyz", "light_position");
    assert_ne!(world, glsl("vsHalflife.txt"), "the edit applies");
    pair(&m, "Halflife", &world, &glsl("fsHalflife.txt"));
    // A syntax error.
    pair(
        &m,
        "Simple",
        &glsl("vsSimple.txt"),
        &glsl("fsSimple.txt").replace(
            "frag_color = vec4(vertex_color, 1.0);",
            "frag_color = vec4(vertex_color 1.0);",
        ),
    );
    // Only the vertex file of Phong_a.
    write(&m, "vsPhong_a.txt", &phong_a);

    let d = root.join("dave");
    // The normal left unnormalised in the fragment stage.
    let (vs, fs) = own("Phong_b");
    let raw = fs.replace("vec3 N = normalize(normal_cam);", "vec3 N = normal_cam;");
    assert_ne!(raw, fs);
    pair(&d, "Phong_b", &vs, &raw);
    // A NaN source.
    let nan = fs.replace(
        "float NL = max(dot(N, L), 0.0);",
        "float NL = sqrt(-1.0 - dot(N, L) * dot(N, L));",
    );
    assert_ne!(nan, fs);
    pair(&d, "BlinnPhong", &vs, &nan);
}

fn options() -> GradeOptions {
    GradeOptions {
        problems: vec![
            Problem::Simple,
            Problem::Halflife,
            Problem::PhongA,
            Problem::PhongB,
            Problem::BlinnPhong,
        ],
        rubric: Rubric::parse("size = [96, 96]").unwrap(),
        compile: CompileOptions::standard(),
        renderer: RendererOptions {
            validation: true,
            cache_dir: None,
            fence_timeout: Duration::from_secs(2),
            ..RendererOptions::default()
        },
        jobs: 2,
        reference: None,
    }
}

fn problem<'a>(class: &'a ClassReport, sub: &str, p: &str) -> &'a ProblemReport {
    class
        .submissions
        .iter()
        .find(|s| s.name == sub)
        .unwrap()
        .problems
        .iter()
        .find(|q| q.problem == p)
        .unwrap()
}

/// Every problem that drew was drawn from naga's own SPIR-V: the class is
/// made from the course's reference pairs, which never need glslang's.
fn drawn_by_naga(class: &ClassReport) {
    for sub in &class.submissions {
        for p in &sub.problems {
            if let Some(k) = p.compiler {
                assert_eq!(
                    k,
                    CompilerKind::Naga,
                    "{} {}: {:?}",
                    sub.name,
                    p.problem,
                    p.fallback_reason
                );
            }
        }
    }
    let s = &class.summary;
    assert_eq!(s.drawn.glslang, 0);
    assert!(s.drawn.naga > 0 && s.drawn.naga <= s.graded);
}

/// Every JUnit testcase has its time.
fn junit_gives_every_testcase_its_time(class: &ClassReport) {
    let xml = junit_xml(class);
    let cases: Vec<&str> = xml.split("<testcase ").skip(1).collect();
    assert!(!cases.is_empty());
    for case in cases {
        let tag = &case[..case.find('>').unwrap()];
        assert!(tag.contains(" time=\""), "{tag}");
    }
}

fn kinds(p: &ProblemReport) -> Vec<&str> {
    p.findings.iter().map(|f| f.kind.as_str()).collect()
}

fn constant(p: &ProblemReport, view: &str, name: &str) -> f64 {
    let v = p.views.iter().find(|v| v.scene == view).unwrap();
    v.fit
        .as_ref()
        .unwrap()
        .constants
        .iter()
        .find(|(n, _)| n == name)
        .unwrap()
        .1
}

#[test]
fn a_synthetic_class_is_graded_by_the_models() {
    let dir = tempfile::tempdir().unwrap();
    make_class(dir.path());
    let subs = find_submissions(&[dir.path().to_path_buf()]).unwrap();
    assert_eq!(
        subs.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
        ["alice", "bob", "carol", "dave"]
    );
    let class = grade(&subs, &options(), &mut |_| {}).unwrap();
    let say = |p: &ProblemReport| format!("{} {:?} {:#?}", p.problem, p.status, p.findings);
    drawn_by_naga(&class);
    junit_gives_every_testcase_its_time(&class);

    for p in ["Simple", "Halflife", "Phong_a", "Phong_b", "BlinnPhong"] {
        let r = problem(&class, "alice", p);
        assert_eq!(r.status, Status::Pass, "{}", say(r));
        assert!(r.views.len() >= 3, "{}", say(r));
        for v in &r.views {
            assert!(
                v.within >= 0.99 && v.residual <= 8.0 && v.compared_pixels > 500,
                "{p} {}: {} {}",
                v.scene,
                v.within,
                v.residual
            );
            // The built-in reference solution is drawn beside it, a picture
            // of the same size that is not the student's (other constants).
            let verdict = v.verdict.as_ref().unwrap();
            let reference = verdict
                .reference_rgb8
                .as_ref()
                .expect("the reference solution's picture");
            assert_eq!(reference.len(), verdict.student_rgb8.len());
            assert!(v
                .reference_image
                .as_deref()
                .is_some_and(|i| i.ends_with("-reference.png")));
            if p != "Simple" && p != "Halflife" {
                assert_ne!(reference, &verdict.student_rgb8, "{p} {}", v.scene);
            }
        }
    }
    for p in ["Phong_a", "Phong_b", "BlinnPhong"] {
        let r = problem(&class, "alice", p);
        for view in ["default", "moved"] {
            let close = |name: &str, want: f64, tol: f64| {
                let got = constant(r, view, name);
                assert!(
                    (got - want).abs() <= tol,
                    "{p} {view}: {name} {got}, want {want}"
                );
            };
            close("ambient", 0.15, 0.01);
            close("diffuse", 0.7, 0.02);
            close("specular", 0.35, 0.03);
            close("exponent", 20.0, 2.0);
        }
    }
    assert!(
        (constant(problem(&class, "alice", "Halflife"), "default", "half_life") - 1.0).abs() < 0.01
    );

    let bob = problem(&class, "bob", "Phong_b");
    assert_eq!(bob.status, Status::Pass, "{}", say(bob));
    assert!((constant(bob, "default", "exponent") - 20.0).abs() <= 2.0);
    assert_eq!(problem(&class, "bob", "Simple").status, Status::Missing);

    let carol = |p| problem(&class, "carol", p);
    assert_eq!(
        carol("Phong_b").status,
        Status::Fail,
        "{}",
        say(carol("Phong_b"))
    );
    assert!(
        kinds(carol("Phong_b")).contains(&"per_vertex"),
        "{}",
        say(carol("Phong_b"))
    );
    assert!(
        kinds(carol("BlinnPhong")).contains(&"wrong_model"),
        "{}",
        say(carol("BlinnPhong"))
    );
    assert_eq!(
        carol("Halflife").status,
        Status::Fail,
        "{}",
        say(carol("Halflife"))
    );
    assert!(kinds(carol("Halflife")).contains(&"residual"));
    let simple = carol("Simple");
    assert_eq!(simple.status, Status::Error, "{}", say(simple));
    let diagnostics = simple.diagnostics.as_deref().unwrap();
    assert!(diagnostics.contains("fsSimple.txt"), "{diagnostics}");
    let partial = carol("Phong_a");
    assert_eq!(partial.status, Status::Missing);
    assert!(
        partial.findings[0].message.contains("fsPhong_a.txt"),
        "{}",
        say(partial)
    );

    let dave = |p| problem(&class, "dave", p);
    assert_eq!(
        dave("Phong_b").status,
        Status::Fail,
        "{}",
        say(dave("Phong_b"))
    );
    assert!(
        kinds(dave("Phong_b")).contains(&"not_normalized"),
        "{}",
        say(dave("Phong_b"))
    );
    let nan = dave("BlinnPhong");
    assert_eq!(nan.status, Status::Fail);
    let f = nan
        .findings
        .iter()
        .find(|f| f.kind == "non_finite")
        .unwrap_or_else(|| panic!("{}", say(nan)));
    assert!(
        f.message.contains("NaN") && f.fields.contains_key("pixel"),
        "{}",
        f.message
    );

    assert!(!class.all_passed());
    assert_eq!(class.summary.pass, 5 + 1);
}

fn options_for(problems: Vec<Problem>) -> GradeOptions {
    GradeOptions {
        problems,
        ..options()
    }
}

/// The class in `dir`, graded on `problems`.
fn grade_class(dir: &Path, problems: Vec<Problem>) -> ClassReport {
    let subs = find_submissions(&[dir.to_path_buf()]).unwrap();
    grade(&subs, &options_for(problems), &mut |_| {}).unwrap()
}

/// Toon, UV, Aniso and Cook-Torrance: the reference solutions with other
/// constants pass, with those constants read back; the usual mistakes fail with
/// the finding that names them.
#[test]
fn toon_uv_aniso_and_cook_torrance_are_graded_by_their_models() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("erin");
    let toon = rename(
        &glsl("fsToon.txt"),
        &[
            ("0.66", "0.6"),
            ("0.33", "0.3"),
            ("silhouette", "outline"),
            ("0.25", "0.2"),
            ("toon_color", "paint"),
        ],
    );
    assert!(toon.contains("d > 0.6 ?") && toon.contains("outline = 0.2"));
    pair(&good, "Toon", &glsl("vsToon.txt"), &toon);
    for p in ["UV", "Aniso"] {
        let (vs, fs) = own(p);
        pair(&good, p, &vs, &fs);
    }
    let ct = rename(
        &glsl("fsCookTorrance.txt"),
        &[("ka", "ambient_k"), ("0.1", "0.15"), ("0.25", "0.35")],
    );
    assert!(ct.contains("m = 0.35"));
    pair(&good, "CookTorrance", &glsl("vsCookTorrance.txt"), &ct);

    let bad = dir.path().join("fred");
    // Toon handed in as the smooth per-pixel Phong it starts from.
    let (vs, fs) = own("Phong_b");
    pair(&bad, "Toon", &vs, &fs);
    // The normal map left off.
    let flat = glsl("fsUV.txt").replace("use_normal_map = 1", "use_normal_map = 0");
    assert_ne!(flat, glsl("fsUV.txt"));
    pair(&bad, "UV", &glsl("vsUV.txt"), &flat);
    // Isotropic Phong handed in for the anisotropic problem.
    pair(&bad, "Aniso", &vs, &fs);
    let bad2 = dir.path().join("gina");
    // Toon without its silhouette.
    let no_outline = glsl("fsToon.txt").replace("silhouette = 0.25", "silhouette = -1.0");
    assert_ne!(no_outline, glsl("fsToon.txt"));
    pair(&bad2, "Toon", &glsl("vsToon.txt"), &no_outline);
    // Toon with the four lit levels of the assignment's example.
    let four = glsl("fsToon.txt").replace(
        "float level = d > 0.66 ? 1.0 : (d > 0.33 ? 0.66 : 0.33);",
        "float level = d > 0.75 ? 1.0 : (d > 0.5 ? 0.75 : (d > 0.25 ? 0.5 : 0.25));",
    );
    assert_ne!(four, glsl("fsToon.txt"));
    pair(&dir.path().join("hank"), "Toon", &glsl("vsToon.txt"), &four);

    let class = grade_class(
        dir.path(),
        vec![
            Problem::Toon,
            Problem::Uv,
            Problem::Aniso,
            Problem::CookTorrance,
        ],
    );
    drawn_by_naga(&class);
    junit_gives_every_testcase_its_time(&class);
    let say = |p: &ProblemReport| format!("{} {:?} {:#?}", p.problem, p.status, p.findings);
    for p in ["Toon", "UV", "Aniso", "CookTorrance"] {
        let r = problem(&class, "erin", p);
        assert_eq!(r.status, Status::Pass, "{}", say(r));
        assert!(r.views.len() >= 2);
        for v in &r.views {
            assert!(
                v.compared_pixels > 500,
                "{p} {}: {}",
                v.scene,
                v.compared_pixels
            );
            let verdict = v.verdict.as_ref().unwrap();
            // The fitted model's picture is drawn where the pixels are compared.
            assert!(
                verdict.model_rgb8.iter().any(|b| *b > 20),
                "{p} {}",
                v.scene
            );
        }
    }
    let toon = problem(&class, "erin", "Toon");
    for view in ["default", "coarse"] {
        let near = |name: &str, want: f64, tol: f64| {
            let got = constant(toon, view, name);
            assert!(
                (got - want).abs() <= tol,
                "Toon {view}: {name} {got}, want {want}"
            );
        };
        near("diffuse_levels", 3.0, 0.0);
        near("level_1_from_nl", 0.3, 0.02);
        near("level_2_from_nl", 0.6, 0.02);
        near("silhouette_vn", 0.2, 0.02);
        // pow(R.V, 32) > 0.5 where R.V > 0.5^(1/32).
        near("highlight_from_rv", 0.5f64.powf(1.0 / 32.0), 0.005);
    }
    let uv = problem(&class, "erin", "UV");
    // The torus's colour (0.7 after the renaming) times the weights 0.15 and 0.7.
    assert!(
        (constant(uv, "default", "ambient") - 0.105).abs() < 0.01,
        "{}",
        say(uv)
    );
    assert!(
        (constant(uv, "default", "diffuse") - 0.49).abs() < 0.02,
        "{}",
        say(uv)
    );
    assert!((constant(uv, "default", "exponent") - 20.0).abs() < 2.0);
    let ct = problem(&class, "erin", "CookTorrance");
    for view in ["default", "moved"] {
        assert!((constant(ct, view, "m") - 0.35).abs() < 0.02, "{}", say(ct));
        assert!((constant(ct, view, "ambient") - 0.15).abs() < 0.01);
    }
    let aniso = problem(&class, "erin", "Aniso");
    assert!((constant(aniso, "default", "exponent") - 20.0).abs() < 2.0);

    let fred = |p| problem(&class, "fred", p);
    for p in ["Toon", "UV", "Aniso"] {
        assert_eq!(fred(p).status, Status::Fail, "{}", say(fred(p)));
    }
    assert!(
        kinds(fred("Toon")).contains(&"not_quantised"),
        "{}",
        say(fred("Toon"))
    );
    assert!(
        kinds(fred("UV")).contains(&"no_normal_map"),
        "{}",
        say(fred("UV"))
    );
    assert!(
        kinds(fred("Aniso")).contains(&"residual"),
        "{}",
        say(fred("Aniso"))
    );
    assert!(
        kinds(fred("Aniso")).contains(&"isotropic"),
        "{}",
        say(fred("Aniso"))
    );
    let gina = problem(&class, "gina", "Toon");
    assert_eq!(gina.status, Status::Fail, "{}", say(gina));
    assert!(kinds(gina).contains(&"no_silhouette"), "{}", say(gina));
    let hank = problem(&class, "hank", "Toon");
    assert_eq!(hank.status, Status::Fail, "{}", say(hank));
    let levels = hank.findings.iter().find(|f| f.kind == "diffuse_levels");
    assert!(
        levels.is_some_and(|f| f.fields["levels"] == 4),
        "{}",
        say(hank)
    );
}

#[test]
fn a_student_without_shader_files_gets_one_finding_not_one_per_problem() {
    let dir = tempfile::tempdir().unwrap();
    let amy = dir.path().join("amy");
    pair(&amy, "Simple", &glsl("vsSimple.txt"), &glsl("fsSimple.txt"));
    let zed = dir.path().join("zed");
    std::fs::create_dir_all(zed.join("notes")).unwrap();
    std::fs::write(zed.join("README.txt"), "my lab\n").unwrap();
    let class = grade_class(dir.path(), vec![Problem::Simple, Problem::PhongB]);
    // amy's missing problem names its files, not `vsNAME.txt`.
    let missing = problem(&class, "amy", "Phong_b");
    assert_eq!(missing.status, Status::Missing);
    assert_eq!(
        missing.findings[0].message,
        "the files vsPhong_b.txt and fsPhong_b.txt are not in the folder"
    );
    let z = class.submissions.iter().find(|s| s.name == "zed").unwrap();
    assert!(z.without_shaders());
    assert_eq!(z.findings.len(), 1, "{:?}", z.findings);
    let message = &z.findings[0].message;
    let zed_dir = format!("{}/", zed.display());
    let notes_dir = format!("{}/", zed.join("notes").display());
    assert!(
        message.contains(&zed_dir) && message.contains(&notes_dir),
        "{message}"
    );
    for p in &z.problems {
        assert_eq!(p.status, Status::Missing);
        assert!(p.findings.is_empty(), "{:?}", p.findings);
    }
    assert_eq!(class.summary.without_shaders, 1);
    let xml = junit_xml(&class);
    let zed_suite = &xml[xml.find("name=\"zed\"").unwrap()..];
    let zed_suite = &zed_suite[..zed_suite.find("</testsuite>").unwrap()];
    assert_eq!(zed_suite.matches("<testcase").count(), 1, "{zed_suite}");
    assert!(zed_suite.contains("no shader files"), "{zed_suite}");
}

/// A red material with a yellow highlight (blue is 0 everywhere, as in a widely
/// copied Phong shader): each channel is fitted where it has signal, so the
/// black channel decides nothing, and the correct pair passes; the same
/// material with an unnormalised normal still fails.
#[test]
fn a_colour_channel_that_is_black_everywhere_is_no_false_fail() {
    let dir = tempfile::tempdir().unwrap();
    let red = |fs: &str| {
        let out = fs.replace(
            "frag_color = vec4(vertex_color * (ka + kd * NL) + ks * spec, 1.0);",
            "vec3 material = vec3(0.5, 0.0, 0.0);\n    \
             frag_color = vec4(material * (ka + kd * NL) + ks * spec * vec3(1.0, 1.0, 0.0), 1.0);",
        );
        assert_ne!(out, fs, "the reference's last line changed");
        out
    };
    let fs = glsl("fsPhong_b.txt");
    pair(
        &dir.path().join("ruby"),
        "Phong_b",
        &glsl("vsPhong_b.txt"),
        &red(&fs),
    );
    let unnormalised = red(&fs).replace("vec3 N = normalize(normal_cam);", "vec3 N = normal_cam;");
    assert_ne!(unnormalised, red(&fs));
    pair(
        &dir.path().join("rex"),
        "Phong_b",
        &glsl("vsPhong_b.txt"),
        &unnormalised,
    );
    let class = grade_class(dir.path(), vec![Problem::PhongB]);
    let good = problem(&class, "ruby", "Phong_b");
    assert_eq!(good.status, Status::Pass, "{:?}", good.findings);
    let bad = problem(&class, "rex", "Phong_b");
    assert_eq!(bad.status, Status::Fail, "{:?}", bad.findings);
}

/// Cook-Torrance as the handout writes it, I_spec = D F G / (pi (V.N)(N.L))
/// with no extra N.L factor, passes, as the reference's form (times N.L)
/// does.
#[test]
fn cook_torrance_as_the_handout_writes_it_passes() {
    let dir = tempfile::tempdir().unwrap();
    let fs = glsl("fsCookTorrance.txt");
    let handout = fs.replace(
        "vec3 spec = (NL > 0.0 && VN > 0.0) ? I * NL : vec3(0.0);",
        "vec3 spec = (NL > 0.0 && VN > 0.0) ? I : vec3(0.0);",
    );
    assert_ne!(handout, fs, "the reference's specular line changed");
    pair(
        &dir.path().join("hana"),
        "CookTorrance",
        &glsl("vsCookTorrance.txt"),
        &handout,
    );
    let class = grade_class(dir.path(), vec![Problem::CookTorrance]);
    let p = problem(&class, "hana", "CookTorrance");
    assert_eq!(p.status, Status::Pass, "{:?}", p.findings);
}

/// Half-Life with the light *direction*, as the handout words it ("transform
/// ... light direction to camera space") and as the framework gives it
/// (`light_direction`), passes, as the light position does; the direction
/// used where the problem needs a lit side that moves with the light does
/// not make a wrong answer right: Half-Life with the normal in object space
/// still fails.
#[test]
fn half_life_with_the_light_direction_passes() {
    let dir = tempfile::tempdir().unwrap();
    let vs = glsl("vsHalflife.txt");
    let directional = vs
        .replace(
            "uniform vec3 light_position;   // world space",
            "uniform vec3 light_direction; // world space, toward the light",
        )
        .replace(
            "to_light_cam = light_cam - p;",
            "to_light_cam = mat3(View) * light_direction;",
        )
        .replace(
            "vec3 light_cam = (View * vec4(light_position, 1.0)).xyz;\n",
            "",
        );
    assert!(
        directional.contains("mat3(View) * light_direction")
            && !directional.contains("light_position"),
        "the reference's vertex shader changed:\n{directional}"
    );
    pair(
        &dir.path().join("dina"),
        "Halflife",
        &directional,
        &glsl("fsHalflife.txt"),
    );
    let object_space = directional.replace(
        "normal_cam = normalize(NormalMatrix * normal);",
        "normal_cam = normal;",
    );
    assert_ne!(object_space, directional);
    pair(
        &dir.path().join("otto"),
        "Halflife",
        &object_space,
        &glsl("fsHalflife.txt"),
    );
    let class = grade_class(dir.path(), vec![Problem::Halflife]);
    let good = problem(&class, "dina", "Halflife");
    assert_eq!(good.status, Status::Pass, "{:?}", good.findings);
    assert!(
        good.findings
            .iter()
            .any(|f| f.message.contains("the light as light_direction")),
        "{:?}",
        good.findings
    );
    let bad = problem(&class, "otto", "Halflife");
    assert_eq!(bad.status, Status::Fail, "{:?}", bad.findings);
}

/// Aniso with the diffuse term guarded by max(N.L, 0) and the highlight
/// cut where N.L <= 0, or left unguarded, passes as the reference's form
/// (both times N.L) does.
#[test]
fn aniso_with_other_guards_on_the_highlight_passes() {
    let dir = tempfile::tempdir().unwrap();
    let fs = glsl("fsAniso.txt");
    let line = "vec3 rgb = vertex_color * (ka + kd * diff * s) + ks * pow(spec, shininess) * s;";
    assert!(fs.contains(line), "the reference's last line changed");
    let variants = [
        ("gina", "vec3 rgb = vertex_color * (ka + kd * diff * s) + (s > 0.0 ? ks * pow(spec, shininess) : 0.0);"),
        ("uma", "vec3 rgb = vertex_color * (ka + kd * diff * s) + ks * pow(spec, shininess);"),
    ];
    for (student, new) in variants {
        pair(
            &dir.path().join(student),
            "Aniso",
            &glsl("vsAniso.txt"),
            &fs.replace(line, new),
        );
    }
    let class = grade_class(dir.path(), vec![Problem::Aniso]);
    for (student, _) in variants {
        let p = problem(&class, student, "Aniso");
        assert_eq!(p.status, Status::Pass, "{student}: {:?}", p.findings);
    }
}

/// Phong_a with a high exponent: on the coarse sphere no vertex falls inside
/// the highlight, so that view alone fits no specular term; the constants
/// fitted over all the views (the student's, the same in each) explain it,
/// and it passes. Without a specular term at all it still fails.
#[test]
fn phong_a_with_a_highlight_between_the_vertices_passes() {
    let dir = tempfile::tempdir().unwrap();
    let vs = glsl("vsPhong_a.txt");
    let sharp = vs.replace(
        "uniform float shininess = 32.0;",
        "uniform float shininess = 100.0;",
    );
    assert_ne!(sharp, vs, "the reference's exponent changed");
    pair(
        &dir.path().join("hugo"),
        "Phong_a",
        &sharp,
        &glsl("fsPhong_a.txt"),
    );
    let dull = vs.replace("uniform float ks = 0.5;", "uniform float ks = 0.0;");
    assert_ne!(dull, vs, "the reference's ks changed");
    pair(
        &dir.path().join("dora"),
        "Phong_a",
        &dull,
        &glsl("fsPhong_a.txt"),
    );
    let class = grade_class(dir.path(), vec![Problem::PhongA]);
    let sharp = problem(&class, "hugo", "Phong_a");
    assert_eq!(sharp.status, Status::Pass, "{:?}", sharp.findings);
    assert!(
        sharp
            .findings
            .iter()
            .any(|f| f.message.contains("fitted over all the views")),
        "{:?}",
        sharp.findings
    );
    let dull = problem(&class, "dora", "Phong_a");
    assert_eq!(dull.status, Status::Fail, "{:?}", dull.findings);
}

/// A highlight mirrored away (`reflect(L, N)`) leaves no specular term in
/// the views that miss it; the findings say so with the weight as it reads,
/// never as "-0.000".
#[test]
fn a_missing_term_is_reported_without_a_negative_zero() {
    let dir = tempfile::tempdir().unwrap();
    let fs = rename(
        &glsl("fsPhong_b.txt"),
        &[("reflect(-L, N)", "reflect(L, N)")],
    );
    pair(
        &dir.path().join("ivy"),
        "Phong_b",
        &glsl("vsPhong_b.txt"),
        &fs,
    );
    let class = grade_class(dir.path(), vec![Problem::PhongB]);
    let p = problem(&class, "ivy", "Phong_b");
    assert_eq!(p.status, Status::Fail);
    let messages: Vec<&str> = p.findings.iter().map(|f| f.message.as_str()).collect();
    assert!(
        messages.iter().any(|m| m.contains("no specular term")),
        "{messages:#?}"
    );
    assert!(
        messages.iter().all(|m| !m.contains("-0.000")),
        "{messages:#?}"
    );
}
