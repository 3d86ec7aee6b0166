//! What the viewer shows and what a key does to it: the pair, model and normal
//! map picked, the camera and light, the user parameters and their steps, the
//! title. Pure state, tested without a window.

use super::controls::Action;
use crate::camera::{Light, OrbitCamera};
use crate::compiler::{CompilerKind, PairInterface, UniformSource};
use crate::interface::{GlslType, ScalarKind};
use glam::DVec3;
use std::collections::BTreeMap;
use std::time::Duration;

/// The closest the camera may come (the model fills the unit sphere) and the
/// farthest it may go.
pub const DISTANCE_RANGE: (f64, f64) = (1.2, 100.0);
/// Elevation limit in degrees, for the camera and the light, so the orbit never
/// flips over the pole.
pub const MAX_ELEVATION_DEG: f64 = 89.0;

/// A list the user cycles through with a key, wrapping at both ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice<T> {
    items: Vec<T>,
    index: usize,
}

impl<T: PartialEq> Choice<T> {
    /// A choice of `items` with `current` picked; `current` is added first when
    /// the list lacks it (a file given on the command line outside the folder).
    pub fn new(mut items: Vec<T>, current: T) -> Self {
        let index = match items.iter().position(|i| *i == current) {
            Some(i) => i,
            None => {
                items.insert(0, current);
                0
            }
        };
        Choice { items, index }
    }

    pub fn current(&self) -> &T {
        &self.items[self.index]
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Moves `steps` along the list (negative goes back); returns whether the
    /// pick changed.
    pub fn cycle(&mut self, steps: i32) -> bool {
        let n = self.items.len() as i64;
        let next = (self.index as i64 + steps as i64).rem_euclid(n) as usize;
        let changed = next != self.index;
        self.index = next;
        changed
    }
}

/// A user parameter of the current pair and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub ty: GlslType,
    /// Scalar components, column-major, as the runner fills them.
    pub value: Vec<f64>,
    /// How far one `[` or `]` moves a float component: fixed for the
    /// parameter, so the two keys undo each other and values pass through 0.
    pub increment: f64,
}

impl Parameter {
    /// A parameter starting at `value`, stepped by about a tenth of its largest
    /// component, rounded to 1, 2 or 5 times a power of ten (0.1 from zero):
    /// a specular exponent of 64 moves by 5, a roughness of 0.3 by 0.02.
    pub fn new(name: &str, ty: GlslType, value: Vec<f64>) -> Parameter {
        let size = value.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        Parameter {
            name: name.to_string(),
            ty,
            increment: nice_increment(size / 10.0),
            value,
        }
    }

    /// One `]` (+1) or `[` (-1) step: floats move by the fixed increment,
    /// integers move by one, bools toggle.
    pub fn step(&mut self, dir: i32) {
        let dir = dir.signum() as f64;
        let kind = self.ty.scalar_kind();
        let inc = self.increment;
        for v in &mut self.value {
            *v = match kind {
                ScalarKind::Float => {
                    // A value on the grid of multiples stays exactly on it, so
                    // no drift accumulates and zero is reached exactly (`+ 0.0`
                    // turns -0 into 0); one off the grid moves by `inc`.
                    let next = *v + dir * inc;
                    let k = (next / inc).round();
                    if (next / inc - k).abs() < 1e-6 {
                        k * inc + 0.0
                    } else {
                        next
                    }
                }
                ScalarKind::Int => *v + dir,
                ScalarKind::UInt => (*v + dir).max(0.0),
                ScalarKind::Bool => {
                    if *v != 0.0 {
                        0.0
                    } else {
                        1.0
                    }
                }
            };
        }
    }

    /// `name = value` for the title; vectors as `(a, b, c)`.
    pub fn display(&self) -> String {
        let fmt = |v: f64| match self.ty.scalar_kind() {
            ScalarKind::Float => format!("{}", (v * 1000.0).round() / 1000.0),
            ScalarKind::Bool => (v != 0.0).to_string(),
            _ => format!("{v}"),
        };
        let parts: Vec<String> = self.value.iter().map(|v| fmt(*v)).collect();
        if parts.len() == 1 {
            format!("{} = {}", self.name, parts[0])
        } else {
            format!("{} = ({})", self.name, parts.join(", "))
        }
    }
}

/// 1, 2 or 5 times a power of ten, the nearest at or below `x`; 0.1 for 0.
pub(super) fn nice_increment(x: f64) -> f64 {
    if !(x.is_finite() && x > 1e-9) {
        return 0.1;
    }
    let decade = 10f64.powf(x.log10().floor());
    let m = x / decade;
    let nice = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    nice * decade
}

/// What the window must do after the state took an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Only the camera, light or a parameter value changed: draw the next frame.
    Redraw,
    /// Recompile the current pair (and watch its files when the pair changed).
    LoadPair,
    LoadModel,
    LoadNormalMap,
    Screenshot,
    PrintKeymap,
    Quit,
}

/// How the last compile of the current pair went.
#[derive(Debug, Clone, PartialEq)]
pub enum PairStatus {
    /// Not compiled yet.
    Pending,
    /// Drawing this compiler's SPIR-V.
    Good(CompilerKind),
    /// The last reload failed (first line of the diagnostics); still drawing the
    /// last good pipeline when there is one.
    Failed {
        message: String,
        drawing: Option<CompilerKind>,
    },
}

/// The app state: everything the title shows and the frames depend on, apart
/// from the GPU objects.
#[derive(Debug, Clone)]
pub struct ViewerState {
    pub pairs: Choice<String>,
    pub models: Choice<String>,
    pub normal_maps: Choice<String>,
    pub camera: OrbitCamera,
    pub light: Light,
    home: (OrbitCamera, Light),
    parameters: Vec<Parameter>,
    picked: Option<usize>,
    /// Values the user set (`--set` or `[`/`]`) by name, kept across reloads and
    /// pair switches, so nothing typed is lost.
    pub(super) overrides: BTreeMap<String, Vec<f64>>,
    pub status: PairStatus,
    /// The time to draw and present the last frame.
    pub frame_time: Option<Duration>,
    /// The pair reads `time`, so its picture changes every frame.
    animated: bool,
}

impl ViewerState {
    pub fn new(
        pairs: Choice<String>,
        models: Choice<String>,
        normal_maps: Choice<String>,
        camera: OrbitCamera,
        light: Light,
        overrides: BTreeMap<String, Vec<f64>>,
    ) -> Self {
        ViewerState {
            pairs,
            models,
            normal_maps,
            camera,
            light,
            home: (camera, light),
            parameters: Vec::new(),
            picked: None,
            overrides,
            status: PairStatus::Pending,
            frame_time: None,
            animated: false,
        }
    }

    /// Applies a user action and says what the window must do about it.
    pub fn apply(&mut self, action: Action) -> Effect {
        match action {
            Action::Reload => Effect::LoadPair,
            Action::CyclePair(d) => changed(self.pairs.cycle(d), Effect::LoadPair),
            Action::CycleModel(d) => changed(self.models.cycle(d), Effect::LoadModel),
            Action::CycleNormalMap(d) => changed(self.normal_maps.cycle(d), Effect::LoadNormalMap),
            Action::CycleParameter(d) => {
                let n = self.parameters.len() as i64;
                if n > 0 {
                    let start = self.picked.map_or(if d > 0 { -1 } else { 0 }, |p| p as i64);
                    self.picked = Some((start + d as i64).rem_euclid(n) as usize);
                }
                Effect::Redraw
            }
            Action::StepParameter(d) => {
                if let Some(p) = self.picked.and_then(|i| self.parameters.get_mut(i)) {
                    p.step(d);
                    self.overrides.insert(p.name.clone(), p.value.clone());
                }
                Effect::Redraw
            }
            Action::ResetView => {
                (self.camera, self.light) = self.home;
                Effect::Redraw
            }
            Action::Screenshot => Effect::Screenshot,
            Action::PrintKeymap => Effect::PrintKeymap,
            Action::Orbit {
                azimuth_deg,
                elevation_deg,
            } => {
                self.camera.azimuth_deg = (self.camera.azimuth_deg + azimuth_deg) % 360.0;
                self.camera.elevation_deg = (self.camera.elevation_deg + elevation_deg)
                    .clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
                Effect::Redraw
            }
            Action::MoveLight {
                azimuth_deg,
                elevation_deg,
            } => {
                self.light = orbit_light(self.light, azimuth_deg, elevation_deg);
                Effect::Redraw
            }
            Action::Zoom(factor) => {
                self.camera.distance =
                    (self.camera.distance * factor).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
                Effect::Redraw
            }
            Action::Quit => Effect::Quit,
        }
    }

    /// After a good compile: the pair's user parameters, with the values the
    /// user set kept where the name still exists, else the shader's defaults.
    /// The picked parameter stays picked when the new pair has it too.
    pub fn set_interface(&mut self, interface: &PairInterface) {
        let picked_name = self.picked_parameter().map(|p| p.name.clone());
        self.parameters = interface
            .uniform_block
            .iter()
            .flat_map(|b| &b.members)
            .filter(|m| m.source == UniformSource::User && m.ty.columns() == 1)
            .map(|m| {
                let n = m.ty.components();
                let value = match self.overrides.get(&m.name) {
                    Some(v) if v.len() == n => v.clone(),
                    _ => m.default.clone().unwrap_or_else(|| vec![0.0; n]),
                };
                Parameter::new(&m.name, m.ty, value)
            })
            .collect();
        self.picked =
            picked_name.and_then(|name| self.parameters.iter().position(|p| p.name == name));
        self.animated = interface
            .uniform_block
            .iter()
            .flat_map(|b| &b.members)
            .any(|m| m.name == "time");
        self.status = PairStatus::Good(interface.compiler);
    }

    /// Whether the picture changes by itself (the pair reads `time`), so frames
    /// must keep coming even when nothing else changes.
    pub fn animated(&self) -> bool {
        self.animated
    }

    /// After a failed compile: the failure, and whether a last good pipeline
    /// still draws.
    pub fn set_failure(&mut self, message: String) {
        let drawing = match &self.status {
            PairStatus::Good(k) => Some(*k),
            PairStatus::Failed { drawing, .. } => *drawing,
            PairStatus::Pending => None,
        };
        self.status = PairStatus::Failed { message, drawing };
    }

    /// After a frame ran past the limit and its device was abandoned: the
    /// message for the title, and the interface of the pair drawn again instead
    /// (its parameters and compiler), or `None` when nothing is drawn until the
    /// next reload.
    pub fn set_abandoned_frame(&mut self, message: String, drawing: Option<&PairInterface>) {
        match drawing {
            Some(interface) => self.set_interface(interface),
            None => {
                self.status = PairStatus::Pending;
                self.animated = false;
            }
        }
        self.set_failure(message);
    }

    /// A new pair is being loaded: its parameters are not known until it compiles.
    pub fn forget_pipeline(&mut self) {
        self.status = PairStatus::Pending;
    }

    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    pub fn picked_parameter(&self) -> Option<&Parameter> {
        self.picked.and_then(|i| self.parameters.get(i))
    }

    /// The user values to draw with: every parameter's current value, and the
    /// overrides for names this pair may not have (the runner ignores those).
    pub fn user_values(&self) -> BTreeMap<String, Vec<f64>> {
        self.parameters
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect()
    }

    /// The window title: pair, compiler, model, normal map, picked parameter,
    /// frame time, and a failed reload.
    pub fn title(&self) -> String {
        let compiler = |k: &CompilerKind| k.name();
        let mut parts = vec![match &self.status {
            PairStatus::Pending => format!("{} (compiling)", self.pairs.current()),
            PairStatus::Good(k) => format!("{} [{}]", self.pairs.current(), compiler(k)),
            PairStatus::Failed {
                drawing: Some(k), ..
            } => format!("{} [{}, last good]", self.pairs.current(), compiler(k)),
            PairStatus::Failed { drawing: None, .. } => {
                format!("{} [nothing to draw]", self.pairs.current())
            }
        }];
        parts.push(self.models.current().clone());
        parts.push(format!("normal map {}", self.normal_maps.current()));
        if let Some(p) = self.picked_parameter() {
            parts.push(p.display());
        }
        if let Some(t) = self.frame_time {
            parts.push(format!("{:.1} ms", t.as_secs_f64() * 1e3));
        }
        // A failure comes first: window managers cut long titles at the end,
        // and the file:line:column is what the student needs to see.
        match &self.status {
            PairStatus::Failed { message, .. } => {
                format!("RELOAD FAILED: {message} | shadelab: {}", parts.join(" | "))
            }
            _ => format!("shadelab: {}", parts.join(" | ")),
        }
    }
}

pub(super) fn changed(did: bool, effect: Effect) -> Effect {
    if did {
        effect
    } else {
        Effect::Redraw
    }
}

/// Turns the light around the world's Y axis and up or down, keeping its
/// distance from the model's centre (the origin).
pub(super) fn orbit_light(light: Light, azimuth_deg: f64, elevation_deg: f64) -> Light {
    let p = light.position();
    let r = p.length();
    if r == 0.0 {
        return light;
    }
    let azimuth = p.x.atan2(p.z) + azimuth_deg.to_radians();
    let max = MAX_ELEVATION_DEG.to_radians();
    let elevation =
        ((p.y / r).clamp(-1.0, 1.0).asin() + elevation_deg.to_radians()).clamp(-max, max);
    let q = DVec3::new(
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
        elevation.cos() * azimuth.cos(),
    ) * r;
    Light {
        position: q.to_array(),
    }
}
