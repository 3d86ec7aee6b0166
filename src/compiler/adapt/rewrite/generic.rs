//! Edits only generic GLSL needs (the free interface, piglit's files): the
//! student's own uniform blocks, `gl_FragCoord` redeclared with GL's
//! fragment-coordinate conventions, and GL's names of the vertex and instance
//! numbers (`gl_VertexID`, `gl_InstanceID`).
//!
//! In: the stage being rewritten. Out: more edits on it. Refuses nothing.

use super::{Edit, Item, Rewrite, Stage, Storage};
use crate::compiler::adapt::declarations::{GlobalDecl, Tokens};

/// The descriptor set of the student's own uniform blocks; set 0 holds the
/// adapter's block of loose uniforms and the textures.
pub const OWN_BLOCK_SET: u32 = 1;

/// What GL's `layout(...) in vec4 gl_FragCoord;` asked for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FragCoordConventions {
    /// `pixel_center_integer`: pixel centres at whole numbers (the drawn
    /// `gl_FragCoord` has them at half pixels).
    pub integer_centres: bool,
    /// `origin_upper_left`: y counts down from the top row. The drawn
    /// `gl_FragCoord` has GL's lower-left origin (the runners draw GL's
    /// window), so a read is `height - y`, the height from
    /// [`viewport_uniform`].
    pub upper_left: bool,
}

/// The `vec2` uniform that gives the framebuffer's size to a stage that asks
/// for `origin_upper_left`: the framework's `viewport_size` in course files,
/// `shadelab_viewport_size` in generic ones (`shader-test` sets it at each
/// draw).
pub fn viewport_uniform(generic: bool) -> &'static str {
    if generic {
        "shadelab_viewport_size"
    } else {
        "viewport_size"
    }
}

/// The conventions a fragment stage's redeclarations of `gl_FragCoord` ask
/// for, with the span of the first one; `None` where it declares none.
pub fn frag_coord_conventions(
    items: &[Item],
    t: &Tokens,
    stage: Stage,
) -> Option<(FragCoordConventions, std::ops::Range<usize>)> {
    if stage != Stage::Fragment {
        return None;
    }
    let mut found: Option<(FragCoordConventions, std::ops::Range<usize>)> = None;
    for d in items.iter().filter_map(|item| match item {
        Item::Decl(d) if is_frag_coord(d) => Some(d),
        _ => None,
    }) {
        let says = |word: &str| (d.first..d.ty_tok).any(|i| t.s(i) == word);
        let (c, _) = found.get_or_insert((Default::default(), d.declarators[0].name_span.clone()));
        c.integer_centres |= says("pixel_center_integer");
        c.upper_left |= says("origin_upper_left");
    }
    found
}

/// `in vec4 gl_FragCoord;`, with any qualifiers.
fn is_frag_coord(d: &GlobalDecl) -> bool {
    d.storage == Storage::In
        && d.block.is_none()
        && d.declarators.len() == 1
        && d.declarators[0].name == "gl_FragCoord"
}

impl Rewrite<'_, '_> {
    /// A uniform block of a generic file stays the student's: std140 (GL's
    /// `packed` and `shared` layouts are not in Vulkan; std140 is one of the
    /// layouts `shared` allows), in set 1 at the binding the pair plan gave
    /// its name.
    pub(super) fn own_uniform_blocks(&mut self) {
        let (s, t) = (self.s, &self.s.toks);
        for &idx in &s.uniform_blocks {
            let Some(Item::Decl(d)) = s.items.get(idx) else {
                continue;
            };
            let Some(block) = &d.block else { continue };
            let binding = self
                .plan
                .block_bindings
                .get(&block.name)
                .copied()
                .unwrap_or(0);
            let place = format!("set = {OWN_BLOCK_SET}, binding = {binding}");
            let layout = (d.first..d.ty_tok).find(|&i| t.s(i) == "layout" && t.s(i + 1) == "(");
            match layout {
                Some(l) => {
                    let close = t.matching(l + 1);
                    let mut has_layout_kind = false;
                    for i in l + 2..close {
                        match t.s(i) {
                            "packed" | "shared" => {
                                self.edits.push(Edit::replace(t.span(i), "std140"));
                                has_layout_kind = true;
                            }
                            "std140" | "std430" => has_layout_kind = true,
                            _ => {}
                        }
                    }
                    let kind = if has_layout_kind { "" } else { "std140, " };
                    self.edits
                        .push(Edit::insert(t.span(l + 1).end, format!("{kind}{place}, ")));
                }
                None => self.edits.push(Edit::insert(
                    t.span(d.first).start,
                    format!("layout(std140, {place}) "),
                )),
            }
        }
        // `layout(packed) uniform;` sets the default for later blocks.
        for i in 0..t.toks.len() {
            if matches!(t.s(i), "packed" | "shared") && self.in_default_layout(i) {
                self.edits.push(Edit::replace(t.span(i), "std140"));
            }
        }
    }

    /// Whether token `i` is inside `layout(...)` of a `layout(...) uniform;`.
    fn in_default_layout(&self, i: usize) -> bool {
        let t = &self.s.toks;
        let Some(open) = (0..i).rev().find(|&k| t.s(k) == "(") else {
            return false;
        };
        let close = t.matching(open);
        open > 0
            && t.s(open - 1) == "layout"
            && close > i
            && t.s(close + 1) == "uniform"
            && t.s(close + 2) == ";"
    }

    /// `layout(origin_upper_left, pixel_center_integer) in vec4 gl_FragCoord;`
    /// is GL's; the drawn `gl_FragCoord` has GL's defaults (lower-left
    /// origin, centres at half pixels). The redeclaration goes, and reads of
    /// `gl_FragCoord` give the value GL's conventions would
    /// (`frag_coord_use`).
    pub(super) fn frag_coord_conventions(&mut self) {
        let (s, t) = (self.s, &self.s.toks);
        if self.plan.stage != Stage::Fragment {
            return;
        }
        for item in &s.items {
            if let Item::Decl(d) = item {
                if is_frag_coord(d) {
                    self.edits.push(Edit::replace(t.range(d.first, d.last), ""));
                }
            }
        }
    }

    /// A read of `gl_FragCoord` under `origin_upper_left` or
    /// `pixel_center_integer`.
    pub(super) fn frag_coord_use(&mut self, i: usize) -> bool {
        let t = &self.s.toks;
        if t.s(i) != "gl_FragCoord" || self.after_dot(i) {
            return false;
        }
        if self.s.names.is_declaration(i) {
            return true;
        }
        let c = self.s.frag_coord;
        let shift = if c.integer_centres { " - 0.5" } else { "" };
        let text = match (c.upper_left, c.integer_centres) {
            (false, false) => return false,
            (false, true) => "(gl_FragCoord - vec4(0.5, 0.5, 0.0, 0.0))".to_string(),
            (true, _) => {
                let name = self.s.viewport_uniform.unwrap_or("viewport_size");
                let size = self.plan.members.get(name).map_or(name, |m| m.0.as_str());
                format!(
                    "vec4(gl_FragCoord.x{shift}, {size}.y - gl_FragCoord.y{shift}, gl_FragCoord.zw)"
                )
            }
        };
        self.edits.push(Edit::replace(t.span(i), text));
        true
    }

    /// `gl_VertexID` and `gl_InstanceID` are GL's names; Vulkan GLSL has
    /// `gl_VertexIndex` and `gl_InstanceIndex`. The vertex numbers agree: both
    /// count from the draw's first vertex (`glDrawArrays`' `first`, Vulkan's
    /// `firstVertex`) and add the base vertex of an indexed draw. The instance
    /// numbers agree as long as the draw's first instance is 0, as the runner
    /// draws. The use reads `int(gl_VertexIndex)`: naga's GLSL front end gives
    /// the built-in as uint, where GLSL has it int.
    pub(super) fn vertex_index_use(&mut self, i: usize) -> bool {
        let t = &self.s.toks;
        let vulkan = match t.s(i) {
            "gl_VertexID" => "gl_VertexIndex",
            "gl_InstanceID" => "gl_InstanceIndex",
            _ => return false,
        };
        if self.plan.stage != Stage::Vertex || self.after_dot(i) {
            return false;
        }
        // naga's front end types the Vulkan built-ins as uint; GLSL's are int.
        self.edits
            .push(Edit::replace(t.span(i), format!("int({vulkan})")));
        self.renames.push((vulkan.to_string(), t.s(i).to_string()));
        true
    }
}
