use super::state::*;
use super::*;
use crate::compiler::{CompilerKind, PairInterface, UniformSource};
use crate::compiler::{FragmentOutput, UniformBlock, UniformMember};
use crate::interface::GlslType;
use controls::Action;
use glam::DVec3;

fn state() -> ViewerState {
    ViewerState::new(
        Choice::new(vec!["Phong_a".into(), "Phong_b".into()], "Phong_b".into()),
        Choice::new(vec!["bunny.obj".into(), "cube".into()], "bunny.obj".into()),
        Choice::new(vec!["flat".into()], "flat".into()),
        OrbitCamera::default(),
        Light::default(),
        BTreeMap::new(),
    )
}

fn interface(members: &[(&str, GlslType, UniformSource, Option<Vec<f64>>)]) -> PairInterface {
    PairInterface {
        vertex_inputs: vec![],
        varyings: vec![],
        uniform_block: Some(UniformBlock {
            set: 0,
            binding: 0,
            size: 256,
            members: members
                .iter()
                .map(|(name, ty, source, default)| UniformMember {
                    name: name.to_string(),
                    ty: *ty,
                    offset: 0,
                    source: *source,
                    default: default.clone(),
                })
                .collect(),
        }),
        textures: vec![],
        fragment_output: FragmentOutput {
            name: "fragColor".into(),
            ty: GlslType::Vec4,
        },
        compiler: CompilerKind::Naga,
        fallback_reason: None,
    }
}

#[test]
fn choice_wraps_both_ways_and_adds_a_missing_current() {
    let mut c = Choice::new(vec![1, 2, 3], 3);
    assert!(c.cycle(1));
    assert_eq!(*c.current(), 1);
    c.cycle(-2);
    assert_eq!(*c.current(), 2);
    let mut single = Choice::new(vec![], 7);
    assert_eq!((single.len(), *single.current()), (1, 7));
    assert!(!single.cycle(1), "one item: cycling changes nothing");
}

#[test]
fn cycling_keys_ask_for_the_right_loads() {
    let mut s = state();
    assert_eq!(s.apply(Action::CyclePair(1)), Effect::LoadPair);
    assert_eq!(s.pairs.current(), "Phong_a");
    assert_eq!(s.apply(Action::CycleModel(-1)), Effect::LoadModel);
    assert_eq!(s.models.current(), "cube");
    assert_eq!(
        s.apply(Action::CycleNormalMap(1)),
        Effect::Redraw,
        "a single normal map has nothing to load"
    );
    assert_eq!(s.apply(Action::Reload), Effect::LoadPair);
}

#[test]
fn orbit_clamps_elevation_zoom_clamps_distance_and_reset_restores() {
    let mut s = state();
    s.apply(Action::Orbit {
        azimuth_deg: 30.0,
        elevation_deg: 500.0,
    });
    assert_eq!(s.camera.elevation_deg, MAX_ELEVATION_DEG);
    assert_eq!(s.camera.azimuth_deg, 30.0);
    for _ in 0..100 {
        s.apply(Action::Zoom(0.5));
    }
    assert_eq!(s.camera.distance, DISTANCE_RANGE.0);
    s.apply(Action::MoveLight {
        azimuth_deg: 45.0,
        elevation_deg: 0.0,
    });
    assert_ne!(s.light, Light::default());
    s.apply(Action::ResetView);
    assert_eq!(
        (s.camera, s.light),
        (OrbitCamera::default(), Light::default())
    );
}

#[test]
fn the_light_turns_around_the_model_at_its_distance() {
    let l = Light {
        position: [0.0, 0.0, 5.0],
    };
    let turned = orbit_light(l, 90.0, 0.0).position();
    assert!(
        (turned - DVec3::new(5.0, 0.0, 0.0)).length() < 1e-9,
        "{turned}"
    );
    let up = orbit_light(l, 0.0, 1000.0).position();
    assert!((up.length() - 5.0).abs() < 1e-9);
    assert!((up.y / 5.0 - MAX_ELEVATION_DEG.to_radians().sin()).abs() < 1e-9);
}

#[test]
fn parameters_step_pick_and_survive_a_reload() {
    let mut s = state();
    let iface = interface(&[
        (
            "ModelViewProjection",
            GlslType::Mat4,
            UniformSource::Framework,
            None,
        ),
        (
            "shininess",
            GlslType::Float,
            UniformSource::User,
            Some(vec![64.0]),
        ),
        ("steps", GlslType::Int, UniformSource::User, Some(vec![3.0])),
        ("tint", GlslType::Vec3, UniformSource::User, None),
    ]);
    s.set_interface(&iface);
    let names: Vec<_> = s.parameters().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["shininess", "steps", "tint"]);
    assert!(!s.animated(), "no `time` uniform");
    assert_eq!(
        s.parameters()[2].value,
        vec![0.0; 3],
        "no initialiser: zero"
    );

    s.apply(Action::StepParameter(1));
    assert_eq!(s.parameters()[0].value, vec![64.0], "nothing picked yet");
    s.apply(Action::CycleParameter(1));
    assert_eq!(s.picked_parameter().unwrap().name, "shininess");
    s.apply(Action::StepParameter(1));
    assert!((s.picked_parameter().unwrap().value[0] - 69.0).abs() < 1e-9);
    assert!(s.title().contains("shininess = 69"), "{}", s.title());
    s.apply(Action::CycleParameter(1));
    s.apply(Action::StepParameter(-1));
    assert_eq!(s.picked_parameter().unwrap().value, vec![2.0]);

    s.set_interface(&iface);
    assert_eq!(s.picked_parameter().unwrap().name, "steps");
    assert!((s.user_values()["shininess"][0] - 69.0).abs() < 1e-9);
    assert_eq!(s.user_values()["steps"], vec![2.0]);
    assert!(!s.user_values().contains_key("ModelViewProjection"));
}

#[test]
fn command_line_values_override_defaults_when_the_size_fits() {
    let mut s = state();
    s.overrides.insert("shininess".into(), vec![8.0]);
    s.overrides.insert("tint".into(), vec![1.0]);
    s.set_interface(&interface(&[
        (
            "shininess",
            GlslType::Float,
            UniformSource::User,
            Some(vec![64.0]),
        ),
        (
            "tint",
            GlslType::Vec3,
            UniformSource::User,
            Some(vec![0.5; 3]),
        ),
    ]));
    assert_eq!(s.user_values()["shininess"], vec![8.0]);
    assert_eq!(s.user_values()["tint"], vec![0.5; 3]);
}

#[test]
fn parameter_steps_suit_their_type() {
    let mut p = Parameter::new("m", GlslType::Float, vec![0.0]);
    p.step(1);
    assert!((p.value[0] - 0.1).abs() < 1e-12);
    let mut neg = Parameter::new("k", GlslType::Float, vec![-2.0]);
    neg.step(1);
    assert!(
        (neg.value[0] + 1.8).abs() < 1e-12,
        "raising a negative goes up: {:?}",
        neg.value
    );
    let mut u = Parameter::new("n", GlslType::UInt, vec![0.0]);
    u.step(-1);
    assert_eq!(u.value, vec![0.0]);
    let mut b = Parameter::new("on", GlslType::Bool, vec![1.0]);
    b.step(1);
    assert_eq!(b.display(), "on = false");
}

#[test]
fn the_step_keys_undo_each_other_and_pass_through_zero() {
    let mut p = Parameter::new("rho", GlslType::Float, vec![0.8]);
    assert!((p.increment - 0.05).abs() < 1e-12, "{}", p.increment);
    let start = p.value.clone();
    p.step(1);
    p.step(-1);
    assert_eq!(p.value, start, "] then [ is where it started");
    let mut off = Parameter::new("x", GlslType::Float, vec![0.37]);
    off.step(1);
    off.step(-1);
    assert!((off.value[0] - 0.37).abs() < 1e-12, "{:?}", off.value);
    let mut q = Parameter::new("a", GlslType::Float, vec![0.1]);
    q.step(-1);
    assert_eq!(q.value, vec![0.09]);
    for _ in 0..9 {
        q.step(-1);
    }
    assert_eq!(q.value, vec![0.0]);
    assert_eq!(q.display(), "a = 0", "never -0");
    q.step(-1);
    assert!(q.value[0] < 0.0, "through zero: {:?}", q.value);
    let shiny = Parameter::new("shininess", GlslType::Float, vec![64.0]);
    assert_eq!(shiny.increment, 5.0);
}

#[test]
fn title_shows_pair_compiler_model_map_time_and_failure() {
    let mut s = state();
    assert!(s.title().contains("Phong_b (compiling)"));
    s.set_interface(&interface(&[(
        "time",
        GlslType::Float,
        UniformSource::Framework,
        None,
    )]));
    assert!(s.animated());
    s.frame_time = Some(Duration::from_micros(16_700));
    let t = s.title();
    for part in ["Phong_b [naga]", "bunny.obj", "normal map flat", "16.7 ms"] {
        assert!(t.contains(part), "{part} in {t}");
    }
    s.set_failure("fsPhong_b.txt:12:5: expected `;`".into());
    let t = s.title();
    assert!(
        t.contains("[naga, last good]") && t.contains("RELOAD FAILED: fsPhong_b.txt:12:5"),
        "{t}"
    );
    s.forget_pipeline();
    s.set_failure("broken".into());
    assert!(s.title().contains("[nothing to draw]"));
}

#[test]
fn an_abandoned_frame_shows_the_pair_drawn_instead_or_nothing() {
    let mut s = state();
    let animated = interface(&[("time", GlslType::Float, UniformSource::Framework, None)]);
    s.set_interface(&animated);
    s.set_abandoned_frame(
        "fsPhong_b.txt:9? — the last save looped past 2 s (--timeout)".into(),
        Some(&interface(&[])),
    );
    let t = s.title();
    assert!(
        t.starts_with("RELOAD FAILED: fsPhong_b.txt:9? — the last save looped")
            && t.contains("[naga, last good]"),
        "{t}"
    );
    assert!(!s.animated(), "the pair drawn instead does not read time");
    s.set_abandoned_frame("looped".into(), None);
    assert!(s.title().contains("[nothing to draw]"), "{}", s.title());
}

#[test]
fn the_first_loop_is_found_outside_comments() {
    let source = "#version 150\n\
                  // for the student: a comment with while in it\n\
                  /* a block comment\n   with do and for */ float f = 1.0; /* for */\n\
                  void main() {\n\
                  \x20   float forward = 0.0, while_ = 1.0; // for\n\
                  \x20   for(int i = 0; i < 4; i++) {}\n\
                  \x20   while (true) {}\n\
                  }\n";
    assert_eq!(first_loop_line(source), Some(7));
    assert_eq!(
        first_loop_line("void main() {\n    do { } while (x);\n}"),
        Some(2)
    );
    assert_eq!(first_loop_line("void main() { x = a / b; }"), None);
}

#[test]
fn the_loop_is_looked_for_in_the_file_saved_last() {
    let dir = tempfile::tempdir().unwrap();
    let vs = dir.path().join("vsA.txt");
    let fs = dir.path().join("fsA.txt");
    std::fs::write(&vs, "void main() {\n  for (;;) {}\n}\n").unwrap();
    std::thread::sleep(Duration::from_millis(20));
    std::fs::write(&fs, "void main() {\n\n  while (true) {}\n}\n").unwrap();
    let files = [vs, fs.clone()];
    assert_eq!(loop_location(&files), Some(("fsA.txt".into(), Some(3))));
    std::fs::write(&fs, "void main() {}\n").unwrap();
    assert_eq!(loop_location(&files), Some(("fsA.txt".into(), None)));
    let gone = [dir.path().join("vsB.txt"), dir.path().join("fsB.txt")];
    assert_eq!(loop_location(&gone), None);
}

#[test]
fn x11_display_names_are_checked_for_a_local_socket() {
    assert!(!x11_display_reachable(""));
    assert!(!x11_display_reachable(":"));
    assert!(!x11_display_reachable(":x"));
    assert!(!x11_display_reachable(":98765"), "no such socket");
    assert!(
        x11_display_reachable("remote.example:0.0"),
        "network displays are tried"
    );
}

#[test]
fn screenshots_are_named_after_the_pair_and_the_model_file() {
    assert_eq!(
        screenshot_stem("Phong_b", "models/bunny.obj"),
        "Phong_b-bunny"
    );
    assert_eq!(screenshot_stem("UV", "uv-torus"), "UV-uv-torus");
}

#[test]
fn pairs_are_found_only_when_both_files_exist() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "vsB.txt",
        "fsB.txt",
        "vsa.txt",
        "fsa.txt",
        "vsLonely.txt",
        "notes.txt",
        "fsB.txt~",
        "vsC.txt.orig",
        "fsC.txt",
    ] {
        std::fs::write(dir.path().join(f), "").unwrap();
    }
    assert_eq!(pairs_in(dir.path()), ["a", "B"]);
    assert!(pairs_in(Path::new("/nonexistent")).is_empty());
    std::fs::write(dir.path().join("m.OBJ"), "").unwrap();
    assert_eq!(files_with_extension(dir.path(), "obj").len(), 1);
}

#[test]
fn the_viewers_own_screenshots_are_not_offered_as_normal_maps() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "bumps.png",
        "Phong_b-bunny.png",
        "phong_b-cube-2.png",
        "Toon-x.png",
    ] {
        std::fs::write(dir.path().join(f), "").unwrap();
    }
    let maps = normal_maps_in(dir.path(), &["Phong_b".to_string(), "Toon".to_string()]);
    assert_eq!(maps, ["flat", "bumpy", "bricks", "bumps.png"]);
}
