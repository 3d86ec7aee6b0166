//! OBJ loading through `model::load`: what good files give, and the error (file and
//! line) each kind of bad file gets. The files are in `tests/models/`.

use glam::DVec3;
use shadelab::model::{self, IndexKind, Mesh, ModelError, ModelOptions, ModelWarning};
use std::path::PathBuf;

fn file(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/models")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn load(name: &str) -> Mesh {
    model::load(&file(name), &ModelOptions::default()).unwrap()
}

fn load_err(name: &str) -> ModelError {
    model::load(&file(name), &ModelOptions::default()).unwrap_err()
}

fn v3(a: [f32; 3]) -> DVec3 {
    glam::Vec3::from_array(a).as_dvec3()
}

#[test]
fn computed_normals_of_a_closed_cube_point_outward_and_the_model_is_centred() {
    let mesh = load("cube.obj");
    assert_eq!(mesh.name, "cube");
    assert_eq!(mesh.triangle_count(), 12);
    // No texture coordinates or normals in the file: one vertex per position.
    assert_eq!(mesh.vertices.len(), 8);
    let centre = DVec3::new(10.0, 20.0, 30.0);
    for v in &mesh.vertices {
        let n = v3(v.normal);
        assert!((n.length() - 1.0).abs() < 1e-6);
        // A corner's smooth normal points away from the centre along all three
        // axes. (Area weighting makes it the exact diagonal only where each face
        // meets the corner with the same area, which a quad split once does not.)
        let out = v3(v.position) - centre;
        for k in 0..3 {
            assert!(n[k] * out[k] > 0.0, "{n} vs {out}");
        }
        assert_eq!(v.color, model::DEFAULT_COLOR);
    }
    // The Model matrix centres the cube and puts its corners on the unit sphere.
    assert!(mesh.model_matrix.transform_point3(centre).length() < 1e-9);
    for v in &mesh.vertices {
        let world = mesh.model_matrix.transform_point3(v3(v.position));
        assert!((world.length() - 1.0).abs() < 1e-6);
    }
    // Quads were split counter-clockwise: every triangle faces away from the centre.
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| v3(mesh.vertices[t[k] as usize].position));
        assert!((b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0);
    }
}

#[test]
fn vertex_colours_come_from_the_file() {
    let mesh = load("colored.obj");
    let colours: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.color).collect();
    assert_eq!(
        colours,
        vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );
}

#[test]
fn materials_give_their_kd_and_file_normals_are_kept() {
    let loaded =
        model::load_with_warnings(&file("material.obj"), &ModelOptions::default()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let mesh = loaded.mesh;
    assert_eq!(mesh.triangle_count(), 2);
    let mut colours: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.color).collect();
    colours.dedup();
    assert!(colours.contains(&[0.9, 0.1, 0.1]), "{colours:?}");
    assert!(colours.contains(&[0.1, 0.2, 0.9]), "{colours:?}");
    for t in mesh.indices.chunks_exact(3) {
        let c = mesh.vertices[t[0] as usize].color;
        assert!(t.iter().all(|&i| mesh.vertices[i as usize].color == c));
    }
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
}

#[test]
fn a_missing_material_library_is_a_warning_and_the_default_colour() {
    let loaded =
        model::load_with_warnings(&file("missing_mtl.obj"), &ModelOptions::default()).unwrap();
    assert!(
        matches!(&loaded.warnings[..], [ModelWarning::Materials { .. }]),
        "{:?}",
        loaded.warnings
    );
    assert!(loaded.warnings[0]
        .to_string()
        .contains("no_such_library.mtl"));
    assert!(loaded
        .mesh
        .vertices
        .iter()
        .all(|v| v.color == model::DEFAULT_COLOR));
}

#[test]
fn texture_coordinates_are_flipped_to_row_zero_at_the_top() {
    let mesh = load("texcoords.obj");
    let by_position = |x: f32, y: f32| {
        mesh.vertices
            .iter()
            .find(|v| v.position == [x, y, 0.0])
            .unwrap()
            .texcoord
    };
    assert_eq!(by_position(0.0, 0.0), [0.0, 1.0]);
    assert_eq!(by_position(1.0, 1.0), [1.0, 0.0]);
    assert_eq!(mesh.triangle_count(), 2);
}

#[test]
fn negative_indices_count_back() {
    let mesh = load("negative_indices.obj");
    assert_eq!(mesh.triangle_count(), 1);
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
}

#[test]
fn zero_length_normals_are_kept_with_a_warning() {
    let loaded =
        model::load_with_warnings(&file("zero_normal.obj"), &ModelOptions::default()).unwrap();
    match &loaded.warnings[..] {
        [ModelWarning::ZeroLengthNormals {
            count: 1,
            first_line: 5,
            ..
        }] => {}
        other => panic!("{other:?}"),
    }
    assert!(loaded.warnings[0].to_string().contains("zero_normal.obj:5"));
    assert!(loaded.mesh.vertices.iter().any(|v| v.normal == [0.0; 3]));
}

/// The message names the file and the line, and says what is wrong.
fn assert_message(err: &ModelError, file_name: &str, line: usize, words: &str) {
    let text = err.to_string();
    assert!(
        text.contains(&format!("{file_name}:{line}:")),
        "no {file_name}:{line} in: {text}"
    );
    assert!(text.contains(words), "no `{words}` in: {text}");
}

#[test]
fn a_vertex_that_is_not_a_number_names_its_line() {
    let err = load_err("bad_vertex.obj");
    assert!(
        matches!(err, ModelError::Malformed { line: 4, .. }),
        "{err:?}"
    );
    assert_message(&err, "bad_vertex.obj", 4, "`abc` is not a number");
    let err = load_err("short_vertex.obj");
    assert_message(&err, "short_vertex.obj", 2, "three coordinates");
}

#[test]
fn a_bad_face_names_its_line() {
    assert_message(
        &load_err("bad_face.obj"),
        "bad_face.obj",
        5,
        "`x` is not an index",
    );
    assert_message(
        &load_err("zero_index.obj"),
        "zero_index.obj",
        4,
        "start at 1",
    );
    assert_message(
        &load_err("two_vertex_face.obj"),
        "two_vertex_face.obj",
        4,
        "at least three vertices",
    );
}

#[test]
fn out_of_range_indices_are_refused_with_the_count() {
    let err = load_err("out_of_range.obj");
    assert!(
        matches!(
            err,
            ModelError::IndexOutOfRange {
                line: 6,
                index: 4,
                count: 3,
                kind: IndexKind::Position,
                ..
            }
        ),
        "{err:?}"
    );
    assert_message(
        &err,
        "out_of_range.obj",
        6,
        "vertex index 4 is out of range",
    );
    // -3 two vertices in: relative indices see only what came before the line.
    let err = load_err("out_of_range_relative.obj");
    assert_message(
        &err,
        "out_of_range_relative.obj",
        3,
        "defined before this line",
    );
    let err = load_err("out_of_range_normal.obj");
    assert_message(&err, "out_of_range_normal.obj", 5, "normal index 2");
}

#[test]
fn nan_and_infinite_coordinates_are_refused() {
    let err = load_err("nan.obj");
    assert!(
        matches!(err, ModelError::NonFinite { line: 2, .. }),
        "{err:?}"
    );
    assert_message(&err, "nan.obj", 2, "not a finite number");
    // 1e39 overflows f32.
    assert_message(&load_err("infinite.obj"), "infinite.obj", 3, "`1e39`");
}

#[test]
fn a_file_without_faces_is_refused() {
    let err = load_err("no_faces.obj");
    assert!(matches!(err, ModelError::NoFaces { .. }), "{err:?}");
    assert!(err.to_string().contains("no_faces.obj"));
}

#[test]
fn colours_on_some_vertices_only_are_refused() {
    assert_message(
        &load_err("mixed_colors.obj"),
        "mixed_colors.obj",
        2,
        "vertex colours on some vertices only",
    );
}

#[test]
fn a_model_over_the_triangle_limit_says_the_limit() {
    let opts = ModelOptions {
        max_triangles: 11,
        ..ModelOptions::default()
    };
    let err = model::load(&file("cube.obj"), &opts).unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::TooManyTriangles {
                count: 12,
                limit: 11,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("over the limit of 11"));
    let opts = ModelOptions {
        max_triangles: 12,
        ..ModelOptions::default()
    };
    assert!(model::load(&file("cube.obj"), &opts).is_ok());
}

#[test]
fn a_missing_file_lists_the_builtins_and_suggests_a_near_name() {
    let err = model::load("bunny.ob", &ModelOptions::default()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, ModelError::NotFound { .. }));
    assert!(text.contains("bunny.ob: no such file"), "{text}");
    assert!(text.contains("uv-torus"), "{text}");
    assert!(text.contains("did you mean `bunny.obj`"), "{text}");
}

#[test]
fn text_that_is_not_utf8_and_a_folder_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let binary = dir.path().join("model.obj");
    std::fs::write(&binary, b"v 0 0 0\nv 1 0 0\n\x89PNG\x00\xff\n").unwrap();
    let err = model::load(binary.to_str().unwrap(), &ModelOptions::default()).unwrap_err();
    assert_message(&err, "model.obj", 3, "not UTF-8");
    let err = model::load(dir.path().to_str().unwrap(), &ModelOptions::default()).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }), "{err:?}");
}

#[test]
fn a_large_generated_model_loads() {
    // 100 x 100 x 2 = 20 000 triangles written as an OBJ grid, with smooth normals.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.obj");
    let n = 100;
    let mut text = String::new();
    for j in 0..=n {
        for i in 0..=n {
            text.push_str(&format!("v {i} 0 {}\n", -(j as i64)));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let at = |i: usize, j: usize| j * (n + 1) + i + 1;
            text.push_str(&format!(
                "f {} {} {} {}\n",
                at(i, j),
                at(i + 1, j),
                at(i + 1, j + 1),
                at(i, j + 1)
            ));
        }
    }
    std::fs::write(&path, text).unwrap();
    let mesh = model::load(path.to_str().unwrap(), &ModelOptions::default()).unwrap();
    assert_eq!(mesh.triangle_count(), 2 * n * n);
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 1.0, 0.0]));
}

#[test]
fn computed_normals_of_a_sphere_written_without_normals_point_outward() {
    // The built-in sphere's triangles, written as an OBJ with positions only.
    let sphere = model::load("sphere", &ModelOptions::default()).unwrap();
    let mut text = String::new();
    for v in &sphere.vertices {
        let p = v.position;
        text.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
    }
    for t in sphere.indices.chunks_exact(3) {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ball.obj");
    std::fs::write(&path, text).unwrap();
    let loaded =
        model::load_with_warnings(path.to_str().unwrap(), &ModelOptions::default()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    for v in &loaded.mesh.vertices {
        let (n, p) = (v3(v.normal), v3(v.position));
        assert!((n.length() - 1.0).abs() < 1e-6);
        assert!(n.dot(p.normalize()) > 0.99, "{n} at {p}");
    }
}

#[test]
fn normals_or_texcoords_on_some_faces_only_are_a_warning() {
    let loaded =
        model::load_with_warnings(&file("partial_normals.obj"), &ModelOptions::default()).unwrap();
    assert!(
        matches!(&loaded.warnings[..], [ModelWarning::PartialNormals { .. }]),
        "{:?}",
        loaded.warnings
    );
    // All normals computed: the file's (1, 0, 0) is not used, the quad faces +z.
    assert!(loaded
        .mesh
        .vertices
        .iter()
        .all(|v| v.normal == [0.0, 0.0, 1.0]));
    let loaded =
        model::load_with_warnings(&file("partial_texcoords.obj"), &ModelOptions::default())
            .unwrap();
    assert!(
        matches!(
            &loaded.warnings[..],
            [ModelWarning::PartialTexcoords { .. }]
        ),
        "{:?}",
        loaded.warnings
    );
    assert!(loaded
        .mesh
        .vertices
        .iter()
        .all(|v| v.texcoord == [0.0, 0.0]));
}

#[test]
fn a_material_with_a_short_kd_is_a_warning_naming_its_line() {
    // tobj itself panics on this file; the loader reads the library first.
    let loaded =
        model::load_with_warnings(&file("short_kd.obj"), &ModelOptions::default()).unwrap();
    let text: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        matches!(&loaded.warnings[..], [ModelWarning::Materials { .. }]),
        "{text:?}"
    );
    assert!(
        text[0].contains("short_kd.mtl:2: `Kd` needs three finite numbers"),
        "{text:?}"
    );
    assert!(loaded
        .mesh
        .vertices
        .iter()
        .all(|v| v.color == model::DEFAULT_COLOR));
}

#[test]
fn every_bad_file_message_as_printed() {
    // Relative paths, as a user would type them (tests run in the package root), so
    // the snapshot is the same on every machine. A worse message fails here.
    let mut text = String::new();
    for name in [
        "bad_vertex.obj",
        "short_vertex.obj",
        "bad_face.obj",
        "zero_index.obj",
        "two_vertex_face.obj",
        "out_of_range.obj",
        "out_of_range_relative.obj",
        "out_of_range_normal.obj",
        "nan.obj",
        "infinite.obj",
        "no_faces.obj",
        "mixed_colors.obj",
        "no_such_file.obj",
    ] {
        let path = format!("tests/models/{name}");
        let err = model::load(&path, &ModelOptions::default()).unwrap_err();
        text.push_str(&format!("{err}\n"));
    }
    for name in [
        "zero_normal.obj",
        "missing_mtl.obj",
        "short_kd.obj",
        "bad_ns.obj",
        "unknown_material.obj",
        "partial_normals.obj",
    ] {
        let path = format!("tests/models/{name}");
        let loaded = model::load_with_warnings(&path, &ModelOptions::default()).unwrap();
        for w in loaded.warnings {
            text.push_str(&format!("warning: {w}\n"));
        }
    }
    insta::assert_snapshot!(text);
}

/// A small deterministic generator, so a failure names a reproducible case.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[(self.next() % items.len() as u64) as usize]
    }
}

#[test]
fn random_obj_and_mtl_text_never_panics() {
    // Lines built from the pieces that trip parsers: keywords, numbers good and bad,
    // face corners of every shape, material statements with missing values.
    let keywords = [
        "v", "v", "v", "vt", "vn", "f", "f", "f", "l", "p", "o", "g", "s", "usemtl", "mtllib", "#",
        "",
    ];
    let fields = [
        "0", "1", "-1", "0.5", "2", "3", "-2", "-4", "1e39", "nan", "inf", "x", "", "1/1", "1//1",
        "1/1/1", "2/2/2", "1/", "/1", "1/2/3/4", "0", "-0", "99", "m.mtl", "red",
    ];
    let mtl_lines = [
        "newmtl red",
        "newmtl",
        "Kd 1 0 0",
        "Kd 0.5",
        "Kd a b c",
        "Ns",
        "Ns 10",
        "d 0.5",
        "illum",
        "map_Kd",
        "Ka 1 1",
        "Ke nan 0 0",
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut rng = XorShift(0x5eed_1234_abcd_ef01);
    let mut loaded = 0;
    let good = [
        "v 0 0 0",
        "v 1 0 0",
        "v 0 1 0",
        "v 0 0 1",
        "v 1 1 1 0.5 0.5 0.5",
        "vt 0 0",
        "vn 0 0 1",
        "f 1 2 3",
        "f 1 2 3 4",
        "f -1 -2 -3",
        "f 1/1 2/1 3/1",
        "f 1//1 2//1 3//1",
        "usemtl red",
        "mtllib m.mtl",
    ];
    for case in 0..400 {
        let mut obj = String::new();
        for _ in 0..(3 + rng.next() % 12) {
            // Mostly well-formed lines, so that some files load and the damage is
            // one line among good ones, as in a real broken file.
            if !rng.next().is_multiple_of(8) {
                obj.push_str(rng.pick(&good));
            } else {
                obj.push_str(rng.pick(&keywords));
                for _ in 0..(rng.next() % 7) {
                    obj.push(' ');
                    obj.push_str(rng.pick(&fields));
                }
            }
            obj.push('\n');
        }
        let mut mtl = String::new();
        for _ in 0..(rng.next() % 6) {
            mtl.push_str(rng.pick(&mtl_lines));
            mtl.push('\n');
        }
        std::fs::write(dir.path().join("m.mtl"), &mtl).unwrap();
        let path = dir.path().join(format!("case{case}.obj"));
        std::fs::write(&path, &obj).unwrap();
        let result = std::panic::catch_unwind(|| {
            model::load_with_warnings(path.to_str().unwrap(), &ModelOptions::default())
        });
        match result {
            Ok(Ok(m)) => {
                loaded += 1;
                assert!(!m.mesh.indices.is_empty());
                for i in &m.mesh.indices {
                    assert!((*i as usize) < m.mesh.vertices.len(), "case {case}:\n{obj}");
                }
                for v in &m.mesh.vertices {
                    assert!(
                        v.position.iter().all(|x| x.is_finite()),
                        "case {case}:\n{obj}"
                    );
                }
            }
            Ok(Err(e)) => assert!(e.to_string().contains(&format!("case{case}.obj"))),
            Err(_) => panic!("case {case} panicked:\n{obj}\nm.mtl:\n{mtl}"),
        }
    }
    // The generator makes some loadable files too, so success paths are exercised.
    assert!(loaded >= 10, "{loaded} of 400 loaded");
}
