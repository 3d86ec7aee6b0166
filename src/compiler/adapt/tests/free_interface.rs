//! The adapter's rules for free interface.

use super::*;

#[test]
fn free_interface_takes_any_names_in_declaration_order() {
    let opts = AdaptOptions {
        free_interface: true,
    };
    let vs = "#version 150\nuniform mat4 mvp;\nuniform float NormalMatrix = 2.0;\nin vec4 pos;\nin vec3 nrm;\nout vec3 b;\nout vec3 a;\n\
              void main() { a = nrm; b = nrm * NormalMatrix; gl_Position = mvp * pos; }\n";
    let fs = "#version 150\nin vec3 a;\nin vec3 b;\nout vec4 frag;\nvoid main() { frag = vec4(a + b, 1.0); }\n";
    let p = adapt_pair(
        &source(Stage::Vertex, vs),
        &source(Stage::Fragment, fs),
        &opts,
    )
    .unwrap();
    let locs = locations(&p.declared.vertex_inputs);
    assert_eq!(locs, [("pos", 0), ("nrm", 1)]);
    let vlocs = locations(&p.declared.varyings);
    assert_eq!(vlocs, [("b", 0), ("a", 1)]);
    assert!(p.fragment.text.contains("layout(location = 1) in vec3 a;"));
    assert!(p
        .declared
        .uniforms
        .iter()
        .all(|u| u.source == UniformSource::User));
    both_compile(&p);
    // A single stage alone.
    let (stage, iface, _) = adapt_stage(&source(Stage::Vertex, vs), &opts).unwrap();
    assert_eq!(iface.outputs[0].name, "b");
    assert!(naga_accepts(&stage).is_ok());
}

#[test]
fn a_single_framework_stage_adapts_alone() {
    let (stage, iface, warnings) =
        adapt_stage(&source(Stage::Fragment, FS), &AdaptOptions::default()).unwrap();
    assert_eq!(iface.outputs[0].name, "color");
    assert_eq!(iface.inputs[0].name, "n");
    assert!(warnings.is_empty());
    naga_accepts(&stage).unwrap();
    let e = adapt_stage(
        &source(Stage::Vertex, &VS.replace("normal;", "nrm;")),
        &AdaptOptions::default(),
    )
    .unwrap_err();
    assert!(e[0].message.contains("unknown vertex input `nrm`"));
}
