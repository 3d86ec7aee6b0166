//! The uses of legacy forms, each rewritten to what Vulkan GLSL 450 takes: the
//! compatibility built-ins of generic files and `ftransform()`, the legacy
//! texture functions (`texture2D` ...), and implicit-LOD sampling in a vertex
//! shader; each with a deprecation warning the first time it is seen. A
//! legacy shadow lookup (`shadow2D` ...) returns a `vec4`, GL's default depth
//! mode (luminance): `vec4(vec3(r), 1.0)` around the 1.50 function's `float`.
//! The colours a vertex stage writes are clamped to [0, 1] as GL clamps them.
//!
//! In: one identifier use of the stage being rewritten (or, for the clamp,
//! the stage). Out: its edits, and whether the use was taken. Refuses nothing.

use super::{at_every_end, legacy, main_body, Edit, Rewrite, Stage, LEGACY_TEXTURE_FUNCTIONS};

impl Rewrite<'_, '_> {
    /// `shadow2D(tex, c)` -> `shadelab_depth_mode(texture(tex, c), MODE)`.
    fn shadow_lookup(&mut self, i: usize, new: &str) {
        let t = &self.s.toks;
        let close = t.matching(i + 1);
        let mode = legacy::shadow_lookup_sampler(self.s, i)
            .map(legacy::depth_mode_uniform)
            .filter(|m| self.s.uniforms.iter().any(|u| &u.name == m));
        let (open, shut) = match &mode {
            Some(_) => (format!("shadelab_depth_mode({new}"), ")".to_string()),
            None => (format!("vec4(vec3({new}"), "), 1.0)".to_string()),
        };
        self.edits.push(Edit::replace(t.span(i), open));
        if self.s.toks.s(i).starts_with("shadow1D") {
            // The coordinate: from after the first comma to the next.
            let comma = t.find_at_depth0(i + 2, close, |w| w == ",");
            let end = t.find_at_depth0(comma + 1, close, |w| w == ",");
            if comma < close && end > comma + 1 {
                let swizzle = if self.s.toks.s(i).contains("Proj") {
                    ").xzzw"
                } else {
                    ").xzz"
                };
                self.edits.push(Edit::insert(t.span(comma + 1).start, "("));
                self.edits.push(Edit::insert(t.span(end - 1).end, swizzle));
            }
        }
        let tail = match mode {
            Some(m) => format!(", {m}{shut}"),
            None => shut,
        };
        self.edits.push(Edit::insert(t.span(close).end, tail));
    }
}

impl Rewrite<'_, '_> {
    /// A compatibility built-in: renamed (by `keyword_use`, after a
    /// deprecation warning), and `ftransform()` written out.
    pub(super) fn legacy_builtin_use(&mut self, i: usize) -> bool {
        let (s, t, word) = (self.s, &self.s.toks, self.s.toks.s(i));
        if s.legacy.is_empty() || self.after_dot(i) {
            return false;
        }
        let name = |n: &str| {
            self.plan
                .keyword_renames
                .get(n)
                .cloned()
                .unwrap_or_else(|| legacy::adapted_name(n))
        };
        if word == legacy::FTRANSFORM && self.called(i) && t.s(i + 2) == ")" {
            if s.functions.contains_key(word) {
                return false;
            }
            let text = format!(
                "({} * {})",
                name("gl_ModelViewProjectionMatrix"),
                name("gl_Vertex")
            );
            self.deprecated(
                word,
                "`ModelViewProjection * position` with declared names",
                t.span(i),
            );
            self.edits
                .push(Edit::replace(t.span(i).start..t.span(i + 2).end, text));
            return true;
        }
        let Some(b) = s.legacy.iter().find(|b| b.spelled == word) else {
            return false;
        };
        if s.names.is_declaration(i) {
            // The name in a redeclaration, which goes as a whole.
            return true;
        }
        let new = match b.kind {
            legacy::Kind::VertexInput | legacy::Kind::FragmentInput => "a declared `in`",
            legacy::Kind::VertexOutput => "a declared `out`",
            legacy::Kind::Uniform => "a declared `uniform`",
        };
        self.deprecated(word, new, t.span(i));
        if b.kind == legacy::Kind::FragmentInput {
            self.edits
                .push(Edit::replace(t.span(i), legacy::adapted_name(b.name)));
        } else {
            self.keyword_use(i);
        }
        true
    }

    /// GL clamps the colours a vertex stage writes (`gl_FrontColor`,
    /// `gl_FrontSecondaryColor`) to [0, 1] before they are interpolated
    /// (`GL_CLAMP_VERTEX_COLOR`, on by default in the compatibility
    /// profile); Vulkan passes any value on. Each is clamped wherever `main`
    /// ends.
    pub(super) fn clamp_vertex_colours(&mut self) {
        if self.plan.stage != Stage::Vertex {
            return;
        }
        let clamps: String = self
            .s
            .legacy
            .iter()
            .filter(|b| b.kind == legacy::Kind::VertexOutput && b.name.ends_with("Color"))
            .map(|b| {
                let name = self.plan.keyword_renames.get(b.spelled).cloned();
                let name = name.unwrap_or_else(|| legacy::adapted_name(b.name));
                format!(" {name} = clamp({name}, 0.0, 1.0);")
            })
            .collect();
        if let (false, Some(body)) = (clamps.is_empty(), main_body(self.s)) {
            at_every_end(self.s, body, &clamps, &mut self.edits);
        }
    }

    /// `texture(s, uv)` in a vertex shader samples level 0 (there are no
    /// derivatives); naga refuses the implicit form there, so say it.
    pub(super) fn vertex_texture_use(&mut self, i: usize) -> bool {
        let (s, t, word) = (self.s, &self.s.toks, self.s.toks.s(i));
        if !self.called(i) || self.plan.stage != Stage::Vertex || s.functions.contains_key(word) {
            return false;
        }
        let legacy = LEGACY_TEXTURE_FUNCTIONS
            .iter()
            .find(|(old, new)| *old == word && *new == "texture" && !old.starts_with("shadow"));
        if word != "texture" && legacy.is_none() {
            return false;
        }
        let close = t.matching(i + 1);
        let mut args = 0;
        let mut k = i + 2;
        while k < close {
            k = t.find_at_depth0(k, close, |w| w == ",") + 1;
            args += 1;
        }
        if args != 2 {
            return false;
        }
        if legacy.is_some() {
            self.deprecated(word, "`texture`", t.span(i));
        }
        self.edits.push(Edit::replace(t.span(i), "textureLod"));
        self.edits.push(Edit::insert(t.span(close).start, ", 0.0"));
        true
    }

    /// `texture2D(...)` and the other legacy texture functions by their 1.50
    /// names, unless the student defined a function of that name.
    pub(super) fn legacy_function_use(&mut self, i: usize) -> bool {
        let (s, t, word) = (self.s, &self.s.toks, self.s.toks.s(i));
        if !self.called(i) || s.functions.contains_key(word) {
            return false;
        }
        let Some((_, new)) = LEGACY_TEXTURE_FUNCTIONS
            .iter()
            .find(|(old, _)| *old == word)
        else {
            return false;
        };
        self.deprecated(word, &format!("`{new}`"), t.span(i));
        if legacy::is_shadow_lookup(word) {
            self.shadow_lookup(i, new);
        } else {
            self.edits.push(Edit::replace(t.span(i), *new));
        }
        true
    }
}
