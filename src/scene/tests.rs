use super::*;

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::parse(text, Path::new("/scenes/test.toml"))
}

#[test]
fn a_minimal_scene_takes_the_documented_defaults() {
    let s = parse("shader = \"Phong_b\"\nmodel = \"bunny\"\n").unwrap();
    assert_eq!(s.name, "test");
    assert_eq!(s.shader, "Phong_b");
    assert_eq!(s.model, AssetRef::Builtin("bunny".into()));
    assert_eq!(s.normal_map, None);
    assert_eq!(s.camera, OrbitCamera::default());
    assert_eq!(s.light, Light::default());
    assert_eq!(s.size, DEFAULT_SIZE);
    assert_eq!(s.msaa, 1);
    // What the runner draws without a scene.
    let runner = RenderSettings::default();
    assert_eq!(
        (s.size, s.msaa, s.background),
        (runner.size, runner.msaa, runner.background)
    );
    assert!(s.params.is_empty());
}

#[test]
fn every_field_is_read() {
    let s = parse(
        r#"
        shader = "UV"
        model = "uv-torus"
        normal_map = "bumpy"
        grid = 96
        light = [1.0, 2.0, 3.0]
        camera = { azimuth = 30.0, elevation = 45.0, distance = 2.5, fov_y = 40.0 }
        size = [320, 200]
        msaa = 4
        background = [0.1, 0.2, 0.3]
        [params]
        shininess = 64
        rho0 = [1.0, 0.5, 0.25]
        use_normal_map = false
        "#,
    )
    .unwrap();
    assert_eq!(s.normal_map, Some(AssetRef::Builtin("bumpy".into())));
    assert_eq!(s.grid, Some(96));
    assert_eq!(s.light.position, [1.0, 2.0, 3.0]);
    assert_eq!(
        (
            s.camera.azimuth_deg,
            s.camera.elevation_deg,
            s.camera.distance
        ),
        (30.0, 45.0, 2.5)
    );
    assert_eq!(s.camera.fov_y_deg, 40.0);
    assert_eq!(s.size, (320, 200));
    assert_eq!(s.msaa, 4);
    assert_eq!(s.background, [0.1, 0.2, 0.3]);
    assert_eq!(s.params["shininess"], vec![64.0]);
    assert_eq!(s.params["rho0"], vec![1.0, 0.5, 0.25]);
    assert_eq!(s.params["use_normal_map"], vec![0.0]);
}

#[test]
fn a_partial_camera_keeps_the_other_defaults() {
    let s = parse("shader = \"a\"\nmodel = \"cube\"\ncamera = { azimuth = 90.0 }\n").unwrap();
    let d = OrbitCamera::default();
    assert_eq!(s.camera.azimuth_deg, 90.0);
    assert_eq!(s.camera.elevation_deg, d.elevation_deg);
    assert_eq!(s.camera.distance, d.distance);
}

#[test]
fn files_are_resolved_relative_to_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mine.obj"), "v 0 0 0\n").unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        "shader = \"Phong_b\"\nmodel = \"mine.obj\"\nnormal_map = \"maps/n.png\"\n",
    )
    .unwrap();
    let s = Scene::load(&path).unwrap();
    assert_eq!(s.model, AssetRef::File(dir.path().join("mine.obj")));
    assert_eq!(
        s.normal_map,
        Some(AssetRef::File(dir.path().join("maps/n.png")))
    );
}

#[test]
fn a_builtin_name_stays_a_name_when_no_file_shadows_it() {
    let s = parse("shader = \"a\"\nmodel = \"bunny.obj\"\n").unwrap();
    assert_eq!(s.model, AssetRef::Builtin("bunny.obj".into()));
    let mesh = s.model.load_model(&ModelOptions::default()).unwrap().mesh;
    assert_eq!(mesh.name, "bunny");
}

#[test]
fn syntax_errors_name_the_file_and_line() {
    let err = parse("shader = \"a\"\nmodel = \n").unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, SceneError::Parse { .. }));
    assert!(text.contains("/scenes/test.toml"), "{text}");
    assert!(text.contains("line 2"), "{text}");
}

#[test]
fn unknown_keys_are_refused_with_their_name() {
    let err = parse("shader = \"a\"\nmodel = \"cube\"\nshinyness = 3.0\n").unwrap_err();
    assert!(err.to_string().contains("shinyness"), "{err}");
    let err = parse("shader = \"a\"\nmodel = \"cube\"\ncamera = { azimut = 3.0 }\n").unwrap_err();
    assert!(err.to_string().contains("azimut"), "{err}");
}

#[test]
fn missing_required_fields_are_named() {
    let err = parse("model = \"cube\"\n").unwrap_err();
    assert!(err.to_string().contains("shader"), "{err}");
}

#[test]
fn out_of_range_values_are_refused() {
    let cases = [
        ("size = [0, 10]", "size"),
        ("size = [100000, 10]", "size"),
        ("msaa = 2", "msaa"),
        ("grid = 0", "grid"),
        ("camera = { distance = 0.0 }", "camera"),
        ("camera = { distance = -3.0 }", "camera"),
        ("camera = { fov_y = 180.0 }", "camera"),
        ("light = [1.0, nan, 0.0]", "light"),
        ("background = [2.0, 0.0, 0.0]", "background"),
    ];
    for (line, field) in cases {
        let err = parse(&format!("shader = \"a\"\nmodel = \"cube\"\n{line}\n")).unwrap_err();
        match &err {
            SceneError::Invalid { field: f, .. } => assert_eq!(f, field, "{line}"),
            other => panic!("{line}: {other}"),
        }
    }
}

#[test]
fn malformed_parameters_are_refused() {
    for value in ["\"shiny\"", "[]", "[1, 2, 3, 4, 5]", "[1, \"x\"]", "inf"] {
        let err = parse(&format!(
            "shader = \"a\"\nmodel = \"cube\"\n[params]\nshininess = {value}\n"
        ))
        .unwrap_err();
        assert!(
            err.to_string().contains("params.shininess"),
            "{value}: {err}"
        );
    }
}

#[test]
fn overrides_replace_and_merge() {
    let s =
        parse("shader = \"a\"\nmodel = \"cube\"\n[params]\nshininess = 8.0\nks = 0.5\n").unwrap();
    let mut params = BTreeMap::new();
    params.insert("shininess".to_string(), vec![64.0]);
    params.insert("m".to_string(), vec![0.4]);
    let o = SceneOverrides {
        model: Some("sphere".into()),
        light: Some([0.0, 5.0, 0.0]),
        camera: Some((10.0, 5.0, 4.0)),
        size: Some((64, 32)),
        msaa: Some(4),
        params,
        ..SceneOverrides::default()
    };
    let s = s.with_overrides(&o).unwrap();
    assert_eq!(s.model, AssetRef::Builtin("sphere".into()));
    assert_eq!(s.light.position, [0.0, 5.0, 0.0]);
    assert_eq!(
        (
            s.camera.azimuth_deg,
            s.camera.elevation_deg,
            s.camera.distance
        ),
        (10.0, 5.0, 4.0)
    );
    assert_eq!(s.camera.fov_y_deg, OrbitCamera::default().fov_y_deg);
    assert_eq!(s.size, (64, 32));
    assert_eq!(s.msaa, 4);
    assert_eq!(s.params["shininess"], vec![64.0]);
    assert_eq!(s.params["ks"], vec![0.5]);
    assert_eq!(s.params["m"], vec![0.4]);
}

#[test]
fn bad_overrides_are_refused() {
    let s = parse("shader = \"a\"\nmodel = \"cube\"\n").unwrap();
    let o = SceneOverrides {
        size: Some((0, 0)),
        ..SceneOverrides::default()
    };
    let err = s.with_overrides(&o).unwrap_err();
    assert!(matches!(err, SceneError::Override { ref field, .. } if field == "size"));
}

#[test]
fn every_shipped_scene_loads_and_names_a_shipped_pair() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenes = Scene::available(&root.join("scenes")).unwrap();
    assert!(scenes.len() >= 8, "{scenes:?}");
    for entry in scenes {
        let name = entry.name.clone();
        let scene = entry.load().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.name, name);
        assert_eq!(
            scene.origin,
            SceneOrigin::File,
            "{name}: the files are the built-in scenes"
        );
        for prefix in ["vs", "fs"] {
            let file = root
                .join("glsl")
                .join(format!("{prefix}{}.txt", scene.shader));
            assert!(file.is_file(), "{name}: {} is missing", file.display());
        }
    }
}

#[test]
fn the_shipped_scenes_assets_load() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for entry in Scene::available(&root.join("scenes")).unwrap() {
        let name = &entry.name;
        let scene = entry.load().unwrap();
        let mesh = scene.load_mesh().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(mesh.triangle_count() > 0, "{name}");
        scene
            .load_normal_map()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn the_built_in_scenes_load_as_their_files_do() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let nowhere = crate::bundled::Folder::Default(root.join("no-such-folder"));
    let built_in = Scene::available(nowhere.clone()).unwrap();
    assert_eq!(built_in.len(), crate::bundled::SCENES.len());
    for entry in built_in {
        let scene = entry
            .load()
            .unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        assert_eq!(scene.origin, SceneOrigin::BuiltIn);
        let file = Scene::load(&root.join("scenes").join(format!("{}.toml", entry.name))).unwrap();
        let built_mesh = scene.load_mesh().unwrap();
        let file_mesh = file.load_mesh().unwrap();
        assert_eq!(
            built_mesh.vertices.len(),
            file_mesh.vertices.len(),
            "{}",
            entry.name
        );
        assert_eq!(built_mesh.indices, file_mesh.indices, "{}", entry.name);
        assert_eq!(
            (scene.shader, scene.size, scene.params),
            (file.shader, file.size, file.params)
        );
    }
    assert!(matches!(
        Scene::find("phong_a", nowhere).unwrap().model,
        AssetRef::BuiltInFile(_)
    ));
}

#[test]
fn a_scene_file_replaces_the_built_in_scene_of_its_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("Phong_B.toml"),
        "shader = \"Toon\"\nmodel = \"cube\"\n",
    )
    .unwrap();
    let scene = Scene::find("phong_b", dir.path()).unwrap();
    assert_eq!(scene.shader, "Toon");
    assert_eq!(scene.origin, SceneOrigin::ReplacesBuiltIn);
    let note = scene.origin_note().unwrap();
    assert!(
        note.contains("Phong_B.toml") && note.contains("not the built-in"),
        "{note}"
    );
    let names: Vec<String> = Scene::available(dir.path())
        .unwrap()
        .into_iter()
        .map(|e| e.name)
        .collect();
    assert_eq!(names.len(), crate::bundled::SCENES.len(), "{names:?}");
    assert_eq!(
        Scene::find("toon", dir.path()).unwrap().origin,
        SceneOrigin::BuiltIn
    );
}

#[test]
fn render_settings_carry_the_scene() {
    let s = parse(
        "shader = \"a\"\nmodel = \"cube\"\nsize = [64, 48]\nmsaa = 4\nlight = [1.0, 2.0, 3.0]\n[params]\nm = 0.5\n",
    )
    .unwrap();
    let r = s.render_settings();
    assert_eq!((r.size, r.msaa), ((64, 48), 4));
    assert_eq!(r.light.position, [1.0, 2.0, 3.0]);
    assert_eq!(r.camera, s.camera);
    assert_eq!(r.scene_params["m"], vec![0.5]);
    assert!(
        r.params.is_empty(),
        "the scene's values are not given on purpose"
    );
}

#[test]
fn open_takes_a_file_or_a_name() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let by_name = Scene::open("UV", &root.join("scenes")).unwrap();
    let file = root.join("scenes/uv.toml");
    let by_file = Scene::open(file.to_str().unwrap(), Path::new("/nowhere")).unwrap();
    assert_eq!(by_name, by_file);
    assert!(matches!(
        Scene::open("missing.toml", Path::new(".")),
        Err(SceneError::Read { .. })
    ));
}

#[test]
fn a_missing_model_file_names_the_scene_and_the_file() {
    let s = parse("shader = \"a\"\nmodel = \"models/none.obj\"\n").unwrap();
    let text = s.load_mesh().unwrap_err().to_string();
    assert!(
        text.contains("scene test") && text.contains("none.obj"),
        "{text}"
    );
}

#[test]
fn find_is_case_insensitive_and_suggests_on_a_miss() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["phong_b", "toon"] {
        std::fs::write(
            dir.path().join(format!("{name}.toml")),
            "shader = \"x\"\nmodel = \"cube\"\n",
        )
        .unwrap();
    }
    assert_eq!(Scene::find("Phong_B", dir.path()).unwrap().name, "phong_b");
    match Scene::find("phong_bb", dir.path()).unwrap_err() {
        SceneError::NotFound {
            available,
            suggestion,
            ..
        } => {
            // The folder's scenes and the built-in ones, each name once.
            assert_eq!(available.len(), crate::bundled::SCENES.len());
            assert!(available.contains(&"phong_b".to_string()));
            assert_eq!(suggestion.as_deref(), Some("phong_b"));
        }
        other => panic!("{other}"),
    }
    let missing = dir.path().join("nope");
    assert!(matches!(
        Scene::find("toon", &missing),
        Err(SceneError::ReadDir { .. })
    ));
}
