//! A hand-in whose fragment shader never finishes costs that problem a
//! `timeout`; the next problem is drawn on a fresh device and graded as usual.
//! Its own test binary: the abandoned draw keeps a driver thread busy until the
//! process ends.

use shadelab::compiler::CompileOptions;
use shadelab::grade::rubric::Rubric;
use shadelab::grade::submissions::find_submissions;
use shadelab::grade::{grade, GradeOptions, Status};
use shadelab::reference::Problem;
use shadelab::render::RendererOptions;
use std::path::Path;
use std::time::{Duration, Instant};

fn glsl(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("glsl")
            .join(name),
    )
    .unwrap()
}

#[test]
fn an_endless_loop_costs_its_problem_a_timeout_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("ivan");
    std::fs::create_dir_all(&sub).unwrap();
    let fs = glsl("fsPhong_b.txt");
    // The picture depends on x, so the loops are not dead code. lavapipe ends
    // any one loop after 65535 iterations, so there are many of them, one after
    // another: tens of seconds there, forever on a GPU.
    let endless = fs.replace(
        "    frag_color = vec4(",
        &format!(
            "    float x = gl_FragCoord.x;\n{}    frag_color = x * vec4(",
            "    while (x >= 0.0) { x = x * 1.0001 + 1.0; }\n".repeat(64)
        ),
    );
    assert_ne!(endless, fs);
    for (name, text) in [
        ("vsPhong_b.txt", glsl("vsPhong_b.txt")),
        ("fsPhong_b.txt", endless),
        ("vsSimple.txt", glsl("vsSimple.txt")),
        ("fsSimple.txt", glsl("fsSimple.txt")),
    ] {
        std::fs::write(sub.join(name), text).unwrap();
    }
    let options = GradeOptions {
        problems: vec![Problem::PhongB, Problem::Simple],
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
    };
    let subs = find_submissions(&[dir.path().to_path_buf()]).unwrap();
    let start = Instant::now();
    let class = grade(&subs, &options, &mut |_| {}).unwrap();
    let problems = &class.submissions[0].problems;
    let looped = &problems[0];
    assert_eq!(looped.problem, "Phong_b");
    assert_eq!(looped.status, Status::Timeout, "{:#?}", looped.findings);
    assert_eq!(looped.points, 0.0);
    let f = looped
        .findings
        .iter()
        .find(|f| f.kind == "timeout")
        .unwrap();
    assert!(f.message.contains("endless loop"), "{}", f.message);
    assert_eq!(f.fields["seconds"], 2.0);
    let simple = &problems[1];
    assert_eq!(simple.status, Status::Pass, "{:#?}", simple.findings);
    assert_eq!(class.summary.timeout, 1);
    assert_eq!(class.summary.pass, 1);
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "{:?}",
        start.elapsed()
    );
}
