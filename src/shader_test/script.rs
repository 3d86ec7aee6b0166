//! The `[test]` commands of a compiled program -> a [`Plan`]: the clears and
//! draws in order, each draw with its vertices and the uniform values current
//! at that draw, the points where the framebuffer is read back, and the
//! probes on each read-back picture. No Vulkan here; `draw` executes the plan.
//!
//! In: the commands, the program's reflected interface, the `[vertex data]`
//! and the framebuffer size. Out: the [`Plan`], or the first command that
//! fails (`line N: ...`, as `shader_runner` would fail it): an unknown
//! uniform, `draw arrays` past the vertex data or without it, a probe
//! outside the framebuffer (it would check nothing). `link error`
//! and `link success` are decided by the caller from the compile result.
//! Textures are GL's (`textures`): `uniform int SAMPLER UNIT` picks a
//! sampler's unit, and each draw names the texture and state each sampler
//! reads then. Geometry follows piglit: `draw rect` is `piglit_draw_rect` (a triangle
//! strip at z = 0 with texture coordinates 0..1), `draw rect ortho` converts
//! window pixels to NDC first, `ortho` sets the projection the legacy
//! matrices carry (`frustum` too). A vertex input with no data gets GL's
//! current attribute value: (0, 0, 0, 1), or for `gl_Color` the current
//! colour `color` sets ((1, 1, 1, 1) until then). `clip plane` and
//! `enable`/`disable GL_CLIP_PLANEn` are state each draw's uniforms carry.

use crate::compiler::adapt::{depth_mode_uniform, viewport_uniform};
use crate::compiler::PairInterface;
use crate::interface::ScalarKind;

use super::commands::{Command, DrawMode, PolygonMode, Probe, UniformSet, ValueKind};
use super::parse::Located;
use super::probe::piglit_tolerance;
use super::textures::{DrawTexture, TextureData, TextureState};
use super::uniforms::{frustum_matrix, ortho_matrix, BlockValues, GlState};
use super::vertex_data::VertexData;

/// The most vertices one `draw arrays` may number (first + count): GL's
/// current values fill them where no [vertex data] does, so a typo cannot
/// ask for gigabytes.
pub const MAX_DRAW_VERTICES: usize = 1 << 20;

/// The primitive topologies the plan uses (GL's other modes are rewritten).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topology {
    Points,
    Lines,
    LineStrip,
    Triangles,
    TriangleStrip,
    TriangleFan,
}

/// GL's rasterisation state a draw's pipeline is made with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Raster {
    /// `glProvokingVertex`: flat values from each primitive's last vertex
    /// (GL's default) or its first.
    pub provoking_last: bool,
    /// `glPolygonMode` for both faces.
    pub polygon_mode: PolygonMode,
}

impl Default for Raster {
    fn default() -> Raster {
        Raster {
            provoking_last: true,
            polygon_mode: PolygonMode::Fill,
        }
    }
}

/// One draw: a topology, per vertex input (in the interface's order) four
/// 32-bit components per vertex, and the uniform block's bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    pub topology: Topology,
    /// The vertices drawn, in order: indices into the streams, so that
    /// `gl_VertexID` reads GL's vertex number however the mode is rewritten.
    pub indices: Vec<u32>,
    /// `inputs[i]` is input `i`'s stream: one entry per vertex number up to
    /// the largest index.
    pub inputs: Vec<Vec<[u32; 4]>>,
    pub uniforms: Vec<u8>,
    /// Per sampler of the interface (in its order), what it reads.
    pub textures: Vec<DrawTexture>,
    pub raster: Raster,
    /// Instances drawn (`draw arrays instanced`; 1 otherwise).
    pub instances: u32,
}

/// A step on the GPU.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    Clear {
        color: [f32; 4],
        depth: f32,
    },
    Draw(Draw),
    /// Read the framebuffer back here; snapshots are numbered in order.
    Snapshot,
}

/// A probe on snapshot `snapshot`, with the tolerance in force.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedProbe {
    pub line: usize,
    pub snapshot: usize,
    pub probe: Probe,
    pub tolerance: [f64; 4],
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    pub ops: Vec<Op>,
    pub probes: Vec<PlannedProbe>,
    /// Every texture the file makes; draws name them by index.
    pub textures: Vec<TextureData>,
}

impl Plan {
    pub fn snapshots(&self) -> usize {
        self.ops
            .iter()
            .filter(|o| matches!(o, Op::Snapshot))
            .count()
    }
}

/// The state of a run, as GL's context would hold it.
struct State<'a> {
    interface: &'a PairInterface,
    size: (u32, u32),
    clear_color: [f32; 4],
    clear_depth: f32,
    block: BlockValues,
    gl: GlState,
    /// GL's current colour: what `gl_Color` reads without vertex data.
    color: [f32; 4],
    tolerance: [f64; 4],
    textures: TextureState,
    raster: Raster,
    /// Whether anything was drawn or cleared since the last snapshot.
    dirty: bool,
}

impl State<'_> {
    /// What each sampler reads at a draw now.
    fn draw_textures(&self) -> Result<Vec<DrawTexture>, String> {
        self.interface
            .textures
            .iter()
            .map(|t| self.textures.for_draw(&t.name, &t.kind))
            .collect()
    }

    /// The depth-mode members the adapter gave the samplers of legacy shadow
    /// lookups, from the textures they read now.
    fn sync_depth_modes(&mut self) -> Result<(), String> {
        for k in 0..self.interface.textures.len() {
            let t = &self.interface.textures[k];
            let name = depth_mode_uniform(&t.name);
            if let Some(mode) = self.textures.depth_mode(&t.name, &t.kind) {
                self.set_adapter_member(&name, "int", ValueKind::Int, vec![mode as u32])?;
            }
        }
        Ok(())
    }

    /// The framebuffer's size, where the adapter gave a stage that asks for
    /// `origin_upper_left` a member for it.
    fn sync_viewport_size(&mut self) -> Result<(), String> {
        let (w, h) = self.size;
        let bits = vec![(w as f32).to_bits(), (h as f32).to_bits()];
        self.set_adapter_member(viewport_uniform(true), "vec2", ValueKind::Float, bits)
    }

    /// Sets a member the adapter added to the uniform block (a scalar or
    /// vector of `bits.len()` components), where this program has it.
    fn set_adapter_member(
        &mut self,
        name: &str,
        type_name: &str,
        kind: ValueKind,
        bits: Vec<u32>,
    ) -> Result<(), String> {
        let Some(block) = self.interface.uniform_block.as_ref() else {
            return Ok(());
        };
        if !block.members.iter().any(|m| m.name == name) {
            return Ok(());
        }
        let set = UniformSet {
            type_name: type_name.into(),
            kind,
            columns: 1,
            rows: bits.len(),
            name: name.to_string(),
            bits,
        };
        self.block.set(Some(block), &set)
    }

    /// The uniform block's bytes for a draw now.
    fn draw_uniforms(&mut self) -> Result<Vec<u8>, String> {
        self.sync_depth_modes()?;
        self.sync_viewport_size()?;
        self.block
            .for_draw(self.interface.uniform_block.as_ref(), &self.gl)
    }

    /// `uniform int SAMPLER UNIT`, or any other uniform. A sampler array's
    /// name alone is its first element, as in GL (`tex` is `tex[0]`).
    fn set_uniform(&mut self, u: &UniformSet) -> Result<(), String> {
        let is_sampler = |name: &str| self.interface.textures.iter().any(|t| t.name == name);
        let first = format!("{}[0]", u.name);
        let sampler = match (is_sampler(&u.name), is_sampler(&first)) {
            (true, _) => u.name.as_str(),
            (false, true) => first.as_str(),
            (false, false) => return self.block.set(self.interface.uniform_block.as_ref(), u),
        };
        match (u.kind, u.columns * u.rows) {
            (ValueKind::Int, 1) => self.textures.set_unit(sampler, u.bits[0] as i32 as i64),
            _ => Err(format!(
                "sampler `{}` takes `uniform int {} UNIT`",
                u.name, u.name
            )),
        }
    }
}

/// Builds the plan, or the first failing command as `line N: message`.
pub fn plan(
    commands: &[Located<Command>],
    interface: &PairInterface,
    vertex_data: Option<&VertexData>,
    size: (u32, u32),
) -> Result<Plan, String> {
    let block = interface.uniform_block.as_ref();
    let mut st = State {
        interface,
        size,
        clear_color: [0.0; 4],
        clear_depth: 1.0,
        block: BlockValues::new(block)?,
        gl: GlState::default(),
        color: [1.0; 4],
        tolerance: piglit_tolerance(),
        textures: TextureState::default(),
        raster: Raster::default(),
        dirty: true,
    };
    let mut out = Plan::default();
    for c in commands {
        step(&mut st, &mut out, &c.item, vertex_data)
            .map_err(|m| format!("line {}: {m}", c.line))?;
        if let Command::Probe(p) = &c.item {
            if st.dirty {
                out.ops.push(Op::Snapshot);
                st.dirty = false;
            }
            out.probes.push(PlannedProbe {
                line: c.line,
                snapshot: out.snapshots() - 1,
                probe: p.clone(),
                tolerance: st.tolerance,
            });
        }
    }
    out.textures = std::mem::take(&mut st.textures.data);
    Ok(out)
}

fn step(
    st: &mut State<'_>,
    out: &mut Plan,
    command: &Command,
    vertex_data: Option<&VertexData>,
) -> Result<(), String> {
    match command {
        Command::Clear => {
            out.ops.push(Op::Clear {
                color: st.clear_color,
                depth: st.clear_depth,
            });
            st.dirty = true;
        }
        Command::ClearColor(c) => st.clear_color = c.map(|v| v as f32),
        Command::ClearDepth(d) => st.clear_depth = *d as f32,
        Command::Uniform(u) => st.set_uniform(u)?,
        Command::Texture(t) => st.textures.apply(t)?,
        Command::Ortho(bounds) => {
            let (w, h) = st.size;
            st.gl.projection = Some(ortho_matrix(
                bounds.unwrap_or([0.0, w as f64, 0.0, h as f64]),
            ));
        }
        Command::Frustum(f) => st.gl.projection = Some(frustum_matrix(*f)),
        Command::Color(c) => st.color = c.map(|v| v as f32),
        Command::ClipPlane(n, p) => st.gl.clip_planes[*n] = p.map(|v| v as f32),
        Command::ClipEnable(n, on) => st.gl.clip_enabled[*n] = *on,
        Command::Tolerance(t) => st.tolerance = *t,
        Command::DrawRect { ortho, rect } => {
            let rect = if *ortho {
                to_ndc(*rect, st.size)
            } else {
                *rect
            };
            let draw = rect_draw(st, rect)?;
            out.ops.push(Op::Draw(draw));
            st.dirty = true;
        }
        Command::DrawArrays {
            mode,
            first,
            count,
            instances,
        } => {
            if first + count > MAX_DRAW_VERTICES {
                return Err(format!(
                    "draw arrays {first} {count}: more than {MAX_DRAW_VERTICES} vertices"
                ));
            }
            if let Some(data) = vertex_data.filter(|d| first + count > d.rows.len()) {
                return Err(format!(
                    "draw arrays {first} {count} reads past the {} vertices of [vertex data]",
                    data.rows.len()
                ));
            }
            let (topology, order) = expand(*mode, *first, *count, st.raster.provoking_last);
            st.gl.primitive_shift = super::primitive_id::shift(*mode);
            let inputs = arrays_inputs(st, vertex_data, first + count);
            let uniforms = st.draw_uniforms()?;
            out.ops.push(Op::Draw(Draw {
                topology,
                indices: order.iter().map(|&v| v as u32).collect(),
                inputs,
                uniforms,
                textures: st.draw_textures()?,
                raster: st.raster,
                instances: u32::try_from(*instances).map_err(|_| "too many instances")?,
            }));
            st.dirty = true;
        }
        Command::ProvokingVertex { last } => st.raster.provoking_last = *last,
        Command::PolygonMode(mode) => st.raster.polygon_mode = *mode,
        Command::Probe(p) => {
            if let Some(why) = super::probe::outside(&p.region, st.size.0, st.size.1) {
                return Err(why);
            }
        }
        Command::LinkError | Command::LinkSuccess | Command::NoOp | Command::ProgramPointSize => {}
        Command::Unsupported(what) => return Err(format!("`{what}` is not supported")),
    }
    Ok(())
}

/// `draw rect ortho`: window pixels to NDC, as shader_runner converts them.
fn to_ndc([x, y, w, h]: [f64; 4], (width, height): (u32, u32)) -> [f64; 4] {
    let (fw, fh) = (width as f64, height as f64);
    [
        -1.0 + 2.0 * x / fw,
        -1.0 + 2.0 * y / fh,
        2.0 * w / fw,
        2.0 * h / fh,
    ]
}

/// GL's current attribute value for an input with no data: (0, 0, 0, 1),
/// the current colour for `gl_Color`.
fn default_attribute(st: &State<'_>, name: &str, kind: ScalarKind) -> [u32; 4] {
    match kind {
        ScalarKind::Float if name == "gl_Color" => st.color.map(f32::to_bits),
        ScalarKind::Float => [0, 0, 0, 1.0f32.to_bits()],
        _ => [0, 0, 0, 1],
    }
}

/// `piglit_draw_rect`: four vertices as a triangle strip, positions at z = 0,
/// texture coordinates from 0 to 1.
fn rect_draw(st: &mut State<'_>, [x, y, w, h]: [f64; 4]) -> Result<Draw, String> {
    st.gl.primitive_shift = 0;
    let corners = [
        (x, y, 0.0, 0.0),
        (x + w, y, 1.0, 0.0),
        (x, y + h, 0.0, 1.0),
        (x + w, y + h, 1.0, 1.0),
    ];
    let f = |v: f64| (v as f32).to_bits();
    let inputs = st
        .interface
        .vertex_inputs
        .iter()
        .map(|input| {
            corners
                .iter()
                .map(|&(px, py, u, v)| match input.name.as_str() {
                    "piglit_vertex" | "gl_Vertex" => [f(px), f(py), 0, f(1.0)],
                    "piglit_texcoord" | "gl_MultiTexCoord0" => [f(u), f(v), 0, f(1.0)],
                    name => default_attribute(st, name, input.ty.scalar_kind()),
                })
                .collect()
        })
        .collect();
    Ok(Draw {
        topology: Topology::TriangleStrip,
        indices: vec![0, 1, 2, 3],
        inputs,
        uniforms: st.draw_uniforms()?,
        textures: st.draw_textures()?,
        raster: st.raster,
        instances: 1,
    })
}

/// GL's mode as a Vulkan topology and the vertex order that draws the same
/// primitives with the same provoking vertex (`last`: GL's default, the
/// pipeline then takes flat values from a triangle's last vertex): a loop is
/// closed by its first vertex; quads, quad strips and polygons become
/// triangle lists whose triangles all end (or start) at the vertex GL takes
/// their flat values from, each triangle in the winding of its quad.
fn expand(mode: DrawMode, first: usize, count: usize, last: bool) -> (Topology, Vec<usize>) {
    let range: Vec<usize> = (first..first + count).collect();
    let list = |tris: Vec<[usize; 3]>| (Topology::Triangles, tris.concat());
    match mode {
        DrawMode::Points => (Topology::Points, range),
        DrawMode::Lines => (Topology::Lines, range[..count / 2 * 2].to_vec()),
        DrawMode::LineStrip => (Topology::LineStrip, range),
        DrawMode::LineLoop => {
            let mut r = range;
            if let Some(f) = r.first().copied() {
                r.push(f);
            }
            (Topology::LineStrip, r)
        }
        DrawMode::Triangles => (Topology::Triangles, range[..count / 3 * 3].to_vec()),
        DrawMode::TriangleStrip => (Topology::TriangleStrip, range),
        DrawMode::TriangleFan => (Topology::TriangleFan, range),
        // GL: a quad's flat values come from its last vertex (first-vertex
        // convention: its first).
        DrawMode::Quads => list(
            range
                .chunks_exact(4)
                .flat_map(|q| match last {
                    true => [[q[0], q[1], q[3]], [q[1], q[2], q[3]]],
                    false => [[q[0], q[1], q[2]], [q[0], q[2], q[3]]],
                })
                .collect(),
        ),
        // Quad i of a strip is (2i, 2i+1, 2i+3, 2i+2); GL takes its flat
        // values from 2i+3 (first-vertex convention: 2i).
        DrawMode::QuadStrip => list(
            (0..count.saturating_sub(2) / 2)
                .flat_map(|i| {
                    let [a, b, c, d] = [0, 1, 3, 2].map(|k| first + 2 * i + k);
                    match last {
                        true => [[a, b, c], [d, a, c]],
                        false => [[a, b, c], [a, c, d]],
                    }
                })
                .collect(),
        ),
        // A polygon is one primitive: its first vertex gives the flat values.
        DrawMode::Polygon => list(
            (1..count.saturating_sub(1))
                .map(|i| {
                    let [a, b, c] = [0, i, i + 1].map(|k| first + k);
                    match last {
                        true => [b, c, a],
                        false => [a, b, c],
                    }
                })
                .collect(),
        ),
    }
}

/// Each vertex input's stream from the `[vertex data]` column of its name,
/// its missing components filled as GL fills them (0, 0, 1).
fn arrays_inputs(st: &State<'_>, data: Option<&VertexData>, vertices: usize) -> Vec<Vec<[u32; 4]>> {
    st.interface
        .vertex_inputs
        .iter()
        .map(|input| {
            let kind = input.ty.scalar_kind();
            let column = data.and_then(|d| {
                let i = d.attributes.iter().position(|a| a.name == input.name)?;
                Some((d, i))
            });
            (0..vertices)
                .map(|v| {
                    let mut value = default_attribute(st, &input.name, kind);
                    if let Some((data, i)) = column {
                        let from = data.attributes[i].kind;
                        for (slot, bits) in value.iter_mut().zip(&data.rows[v][data.columns(i)]) {
                            *slot = convert(*bits, from, kind);
                        }
                    }
                    value
                })
                .collect()
        })
        .collect()
}

/// A column's value for an input of another scalar kind, by value.
fn convert(bits: u32, from: ValueKind, to: ScalarKind) -> u32 {
    match (from, to) {
        (ValueKind::Float, ScalarKind::Float) => bits,
        (ValueKind::Float, _) => f32::from_bits(bits) as i32 as u32,
        (ValueKind::Int, ScalarKind::Float) => (bits as i32 as f32).to_bits(),
        (ValueKind::UInt, ScalarKind::Float) => (bits as f32).to_bits(),
        _ => bits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiler::{CompilerKind, FragmentOutput, InputBinding};
    use crate::interface::GlslType;
    use crate::shader_test::commands::parse_command;

    fn interface() -> PairInterface {
        PairInterface {
            vertex_inputs: vec![
                InputBinding {
                    name: "piglit_vertex".into(),
                    location: 0,
                    ty: GlslType::Vec4,
                },
                InputBinding {
                    name: "value".into(),
                    location: 1,
                    ty: GlslType::Int,
                },
            ],
            varyings: vec![],
            uniform_block: None,
            textures: vec![],
            fragment_output: FragmentOutput {
                name: "gl_FragColor".into(),
                ty: GlslType::Vec4,
            },
            compiler: CompilerKind::Naga,
            fallback_reason: None,
        }
    }

    fn commands(text: &str) -> Vec<Located<Command>> {
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.is_empty())
            .map(|(i, l)| Located {
                line: i + 1,
                item: parse_command(l).unwrap(),
            })
            .collect()
    }

    #[test]
    fn probes_share_a_snapshot_until_something_is_drawn() {
        let p = plan(
            &commands("clear\nprobe all rgba 0 0 0 0\nprobe rgba 1 1 0 0 0 0\ndraw rect -1 -1 2 2\nprobe all rgb 1 1 1"),
            &interface(),
            None,
            (250, 250),
        )
        .unwrap();
        let snaps: Vec<usize> = p.probes.iter().map(|p| p.snapshot).collect();
        assert_eq!(snaps, [0, 0, 1]);
        assert_eq!(p.snapshots(), 2);
    }

    #[test]
    fn draw_rect_ortho_is_in_window_pixels() {
        assert_eq!(
            to_ndc([0.0, 0.0, 125.0, 250.0], (250, 250)),
            [-1.0, -1.0, 1.0, 2.0]
        );
        let p = plan(
            &commands("draw rect ortho 0 0 125 125"),
            &interface(),
            None,
            (250, 250),
        )
        .unwrap();
        let Op::Draw(d) = &p.ops[0] else { panic!() };
        assert_eq!(d.topology, Topology::TriangleStrip);
        assert_eq!(f32::from_bits(d.inputs[0][3][0]), 0.0);
        assert_eq!(d.inputs[1][0], [0, 0, 0, 1]);
    }

    #[test]
    fn draw_arrays_reads_columns_by_name_and_fails_past_the_data() {
        let data = VertexData::parse(&[
            (1, "piglit_vertex/float/2 value/int/1"),
            (2, "-1 -1 3"),
            (3, "1 -1 4"),
            (4, "1 1 5"),
            (5, "-1 1 6"),
        ])
        .unwrap();
        let p = plan(
            &commands("draw arrays GL_QUADS 0 4"),
            &interface(),
            Some(&data),
            (250, 250),
        )
        .unwrap();
        let Op::Draw(d) = &p.ops[0] else { panic!() };
        assert_eq!(d.topology, Topology::Triangles);
        // GL's last-vertex convention: both triangles end at the quad's last.
        assert_eq!(d.indices, [0, 1, 3, 1, 2, 3]);
        assert_eq!(d.inputs[1][3][0], 6);
        assert_eq!(d.inputs[0][0][3], 1.0f32.to_bits());
        let e = plan(
            &commands("\ndraw arrays GL_TRIANGLES 2 3"),
            &interface(),
            Some(&data),
            (250, 250),
        )
        .unwrap_err();
        assert!(e.starts_with("line 2:"), "{e}");
        // Without [vertex data] every input reads GL's current value.
        let p = plan(
            &commands("draw arrays GL_POINTS 0 1"),
            &interface(),
            None,
            (250, 250),
        )
        .unwrap();
        let Op::Draw(d) = &p.ops[0] else { panic!() };
        assert_eq!(d.inputs[1], [[0, 0, 0, 1]]);
    }

    #[test]
    fn flat_values_come_from_the_vertex_gl_takes_them_from() {
        let quads = |last| expand(DrawMode::Quads, 0, 4, last).1;
        assert_eq!(quads(true), [0, 1, 3, 1, 2, 3]);
        assert_eq!(quads(false), [0, 1, 2, 0, 2, 3]);
        // Quad 1 of the strip is (2, 3, 5, 4): GL's flat values from 5 (last)
        // or 2 (first).
        let strip = |last| expand(DrawMode::QuadStrip, 0, 6, last).1;
        assert_eq!(&strip(true)[6..], [2, 3, 5, 4, 2, 5]);
        assert_eq!(&strip(false)[6..], [2, 3, 5, 2, 5, 4]);
        // A polygon's flat values come from its first vertex either way.
        let polygon = |last| expand(DrawMode::Polygon, 1, 4, last).1;
        assert_eq!(polygon(true), [2, 3, 1, 3, 4, 1]);
        assert_eq!(polygon(false), [1, 2, 3, 1, 3, 4]);
        let p = plan(
            &commands("provoking vertex first\ndraw rect -1 -1 2 2"),
            &interface(),
            None,
            (250, 250),
        )
        .unwrap();
        let Op::Draw(d) = &p.ops[0] else { panic!() };
        assert!(!d.raster.provoking_last);
    }
}
