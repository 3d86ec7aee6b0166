//! Keyboard and mouse -> viewer actions.
//!
//! In: keys by the viewer's own names ([`Key`], shared by the window and by
//! `--script`), drags in pixels, wheel steps. Out: [`Action`]s for the app state.
//! Refuses nothing: keys without a meaning map to `None`. The constants here fix
//! how far a pixel of drag turns the camera, so the window and a script move the
//! scene identically.

/// Degrees of orbit per pixel of drag.
pub const DEGREES_PER_PIXEL: f64 = 0.4;
/// Degrees the light turns per arrow-key press.
pub const LIGHT_STEP_DEG: f64 = 10.0;
/// Distance factor per wheel step (toward the model).
pub const ZOOM_PER_STEP: f64 = 0.9;

/// The keys the viewer reacts to, by the names a script uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Space,
    Tab,
    R,
    H,
    M,
    N,
    P,
    S,
    F12,
    LeftBracket,
    RightBracket,
    Left,
    Right,
    Up,
    Down,
    Escape,
}

impl Key {
    const NAMES: [(&'static str, Key); 16] = [
        ("space", Key::Space),
        ("tab", Key::Tab),
        ("r", Key::R),
        ("h", Key::H),
        ("m", Key::M),
        ("n", Key::N),
        ("p", Key::P),
        ("s", Key::S),
        ("f12", Key::F12),
        ("[", Key::LeftBracket),
        ("]", Key::RightBracket),
        ("left", Key::Left),
        ("right", Key::Right),
        ("up", Key::Up),
        ("down", Key::Down),
        ("escape", Key::Escape),
    ];

    /// The key a script names (`space`, `tab`, `[`, `f12`, ...), case-insensitive.
    pub fn from_name(name: &str) -> Option<Key> {
        let lower = name.to_ascii_lowercase();
        Key::NAMES
            .iter()
            .find(|(n, _)| *n == lower)
            .map(|(_, k)| *k)
    }

    /// Every name [`Key::from_name`] accepts, for error messages.
    pub fn names() -> impl Iterator<Item = &'static str> {
        Key::NAMES.iter().map(|(n, _)| *n)
    }
}

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Reload,
    /// Cycle the shader pairs by this many steps (+1 / -1).
    CyclePair(i32),
    CycleModel(i32),
    CycleNormalMap(i32),
    /// Pick the next / previous user parameter.
    CycleParameter(i32),
    /// Raise (+1) or lower (-1) the picked parameter one step.
    StepParameter(i32),
    ResetView,
    Screenshot,
    PrintKeymap,
    /// Orbit the camera by degrees of azimuth and elevation.
    Orbit {
        azimuth_deg: f64,
        elevation_deg: f64,
    },
    /// Turn the light around the model by degrees of azimuth and elevation.
    MoveLight {
        azimuth_deg: f64,
        elevation_deg: f64,
    },
    /// Multiply the camera distance by this factor.
    Zoom(f64),
    Quit,
}

/// The action of a key press; `shift` reverses the cycling keys.
pub fn action_for_key(key: Key, shift: bool) -> Option<Action> {
    let dir = if shift { -1 } else { 1 };
    Some(match key {
        Key::Space => Action::Reload,
        Key::Tab => Action::CyclePair(dir),
        Key::M => Action::CycleModel(dir),
        Key::N => Action::CycleNormalMap(dir),
        Key::P => Action::CycleParameter(dir),
        Key::RightBracket => Action::StepParameter(1),
        Key::LeftBracket => Action::StepParameter(-1),
        Key::R => Action::ResetView,
        Key::S | Key::F12 => Action::Screenshot,
        Key::H => Action::PrintKeymap,
        Key::Left => light(-LIGHT_STEP_DEG, 0.0),
        Key::Right => light(LIGHT_STEP_DEG, 0.0),
        Key::Up => light(0.0, LIGHT_STEP_DEG),
        Key::Down => light(0.0, -LIGHT_STEP_DEG),
        Key::Escape => Action::Quit,
    })
}

fn light(azimuth_deg: f64, elevation_deg: f64) -> Action {
    Action::MoveLight {
        azimuth_deg,
        elevation_deg,
    }
}

/// The action of a drag by (dx, dy) pixels, x to the right and y down as the
/// window reports them. Dragging right turns the model to the right (the camera
/// goes left), dragging down tips its top toward the viewer. With shift the
/// light moves instead, the same way the camera would.
pub fn action_for_drag(dx: f64, dy: f64, shift: bool) -> Action {
    let azimuth_deg = -dx * DEGREES_PER_PIXEL;
    let elevation_deg = dy * DEGREES_PER_PIXEL;
    if shift {
        Action::MoveLight {
            azimuth_deg: -azimuth_deg,
            elevation_deg: -elevation_deg,
        }
    } else {
        Action::Orbit {
            azimuth_deg,
            elevation_deg,
        }
    }
}

/// The action of `steps` wheel steps, positive away from the user (zoom in).
pub fn action_for_wheel(steps: f64) -> Action {
    Action::Zoom(ZOOM_PER_STEP.powf(steps))
}

/// The key map `H` prints.
pub fn keymap() -> &'static str {
    "shadelab view keys:
  drag              orbit the camera
  shift + drag      move the light
  wheel             zoom
  arrow keys        move the light
  R                 reset camera and light
  SPACE             reload the shader pair (saving a file reloads too)
  Tab / Shift+Tab   next / previous shader pair in the shader folder
  M / Shift+M       next / previous model
  N / Shift+N       next / previous normal map
  P / Shift+P       pick the next / previous user parameter
  ] / [             raise / lower the picked parameter
  S or F12          screenshot (PNG)
  H                 print this key map
  Escape            quit
"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_name_parses_back_to_its_key_and_has_an_action() {
        for name in Key::names() {
            let key = Key::from_name(name).unwrap();
            assert!(action_for_key(key, false).is_some(), "{name}");
        }
        assert_eq!(Key::from_name("SPACE"), Some(Key::Space));
        assert_eq!(Key::from_name("enter"), None);
    }

    #[test]
    fn shift_reverses_cycling() {
        assert_eq!(action_for_key(Key::Tab, false), Some(Action::CyclePair(1)));
        assert_eq!(action_for_key(Key::Tab, true), Some(Action::CyclePair(-1)));
        assert_eq!(action_for_key(Key::M, true), Some(Action::CycleModel(-1)));
    }

    #[test]
    fn drag_right_turns_the_camera_left_and_shift_drag_moves_the_light() {
        match action_for_drag(10.0, 0.0, false) {
            Action::Orbit { azimuth_deg, .. } => assert!(azimuth_deg < 0.0),
            other => panic!("{other:?}"),
        }
        match action_for_drag(10.0, 5.0, true) {
            Action::MoveLight {
                azimuth_deg,
                elevation_deg,
            } => assert!(azimuth_deg > 0.0 && elevation_deg < 0.0),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn wheel_forward_zooms_in_and_back_out() {
        let Action::Zoom(f) = action_for_wheel(2.0) else {
            panic!()
        };
        let Action::Zoom(g) = action_for_wheel(-2.0) else {
            panic!()
        };
        assert!(f < 1.0 && (f * g - 1.0).abs() < 1e-12);
    }

    #[test]
    fn keymap_names_every_action_key() {
        let map = keymap();
        for word in [
            "SPACE", "Tab", "M ", "N ", "P ", "] / [", "F12", "R ", "H ", "Escape",
        ] {
            assert!(map.contains(word), "{word}");
        }
    }
}
