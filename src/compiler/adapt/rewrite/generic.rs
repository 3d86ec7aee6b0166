//! Edits only generic GLSL needs (the free interface, piglit's files): the
//! student's own uniform blocks, `gl_FragCoord` redeclared with GL's
//! fragment-coordinate conventions, and GL's names of the vertex and instance
//! numbers (`gl_VertexID`, `gl_InstanceID`).
//!
//! In: the stage being rewritten. Out: more edits on it. Refuses nothing.

use super::{Edit, Item, Rewrite, Stage, Storage};

/// The descriptor set of the student's own uniform blocks; set 0 holds the
/// adapter's block of loose uniforms and the textures.
pub const OWN_BLOCK_SET: u32 = 1;

/// What GL's `layout(...) in vec4 gl_FragCoord;` asked for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FragCoordConventions {
    /// `pixel_center_integer`: pixel centres at whole numbers (Vulkan: + 0.5).
    pub integer_centres: bool,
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
    /// is GL's; Vulkan's `gl_FragCoord` is always upper-left with centres at
    /// half pixels. The redeclaration goes, and reads of `gl_FragCoord` give
    /// the value GL's conventions would (`frag_coord_use`).
    pub(super) fn frag_coord_conventions(&mut self) {
        if self.plan.stage != Stage::Fragment {
            return;
        }
        let (s, t) = (self.s, &self.s.toks);
        for item in &s.items {
            let Item::Decl(d) = item else { continue };
            let redeclared = d.storage == Storage::In
                && d.block.is_none()
                && d.declarators.len() == 1
                && d.declarators[0].name == "gl_FragCoord";
            if !redeclared {
                continue;
            }
            if (d.first..d.ty_tok).any(|i| t.s(i) == "pixel_center_integer") {
                self.frag_coord.integer_centres = true;
            }
            self.edits.push(Edit::replace(t.range(d.first, d.last), ""));
        }
    }

    /// A read of `gl_FragCoord` under `pixel_center_integer`.
    pub(super) fn frag_coord_use(&mut self, i: usize) -> bool {
        let t = &self.s.toks;
        if t.s(i) != "gl_FragCoord" || self.after_dot(i) {
            return false;
        }
        if self.s.names.is_declaration(i) {
            return true;
        }
        if self.frag_coord.integer_centres {
            self.edits.push(Edit::replace(
                t.span(i),
                "(gl_FragCoord - vec4(0.5, 0.5, 0.0, 0.0))",
            ));
            return true;
        }
        false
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
