//! Scripted input (`shadelab view --script FILE`): the viewer driven from a file,
//! for tests and benchmarks, on the same code paths as real keys and mice.
//!
//! In: a text file, one command a line; `#` starts a comment. Out: a list of
//! [`Command`]s the window runs in order, each after the previous one finished.
//! Refuses: unknown commands, wrong argument counts, unparsable numbers, unknown
//! key names, each with the file and line.
//!
//! | command              | effect                                                  |
//! |----------------------|---------------------------------------------------------|
//! | `frame N`            | draw N frames                                           |
//! | `key NAME`           | press a key (`space`, `tab`, `m`, `[`, `f12`, ...); `key shift+tab` |
//! | `drag DX DY`         | drag with the left button by DX, DY pixels (orbit)      |
//! | `shift-drag DX DY`   | the same with shift held (moves the light)              |
//! | `wheel STEPS`        | turn the wheel; positive zooms in                       |
//! | `resize W H`         | ask the window for a new inner size                     |
//! | `write PATH`         | write the last frame drawn as PNG                       |
//! | `copy SRC DST`       | copy file SRC over DST, as an editor saving DST would   |
//! | `wait-reload [MS]`   | keep drawing until the next reload finished (default 5000 ms; longer is an error) |
//! | `title`              | print the window title to stdout as `title: ...`        |
//! | `quit`               | close the window (as the window manager would)          |
//!
//! When the script ends the viewer keeps running (unless `--frames` ends it).

use super::controls::Key;
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    #[error("cannot read script {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// One scripted step.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Frames(u32),
    Key { key: Key, shift: bool },
    Drag { dx: f64, dy: f64, shift: bool },
    Wheel(f64),
    Resize { width: u32, height: u32 },
    Write(PathBuf),
    Copy { from: PathBuf, to: PathBuf },
    WaitReload(Duration),
    Title,
    Quit,
}

/// Reads and parses a script file.
pub fn load(path: &Path) -> Result<Vec<Command>, ScriptError> {
    let text = crate::input::read_text(path, crate::input::Kind::Settings).map_err(|source| {
        ScriptError::Read {
            path: path.to_owned(),
            source,
        }
    })?;
    parse(path, &text)
}

/// Parses script text; `path` only names the file in errors.
pub fn parse(path: &Path, text: &str) -> Result<Vec<Command>, ScriptError> {
    let mut commands = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let command = parse_line(&words).map_err(|message| ScriptError::Parse {
            path: path.to_owned(),
            line: index + 1,
            message,
        })?;
        commands.push(command);
    }
    Ok(commands)
}

fn parse_line(words: &[&str]) -> Result<Command, String> {
    let (name, args) = (words[0], &words[1..]);
    let want = |n: usize| {
        if args.len() == n {
            Ok(())
        } else {
            Err(format!(
                "`{name}` takes {n} argument{}, found {}",
                if n == 1 { "" } else { "s" },
                args.len()
            ))
        }
    };
    Ok(match name {
        "frame" | "frames" => {
            want(1)?;
            Command::Frames(number(args[0])?)
        }
        "key" => {
            want(1)?;
            let (shift, key_name) = match args[0].strip_prefix("shift+") {
                Some(rest) => (true, rest),
                None => (false, args[0]),
            };
            let key = Key::from_name(key_name).ok_or_else(|| {
                format!(
                    "unknown key `{key_name}`; keys: {}",
                    Key::names().collect::<Vec<_>>().join(" ")
                )
            })?;
            Command::Key { key, shift }
        }
        "drag" | "shift-drag" => {
            want(2)?;
            Command::Drag {
                dx: number(args[0])?,
                dy: number(args[1])?,
                shift: name == "shift-drag",
            }
        }
        "wheel" => {
            want(1)?;
            Command::Wheel(number(args[0])?)
        }
        "resize" => {
            want(2)?;
            let (width, height) = (number(args[0])?, number(args[1])?);
            if width == 0 || height == 0 || width > 16384 || height > 16384 {
                return Err(format!(
                    "window size {width}x{height} is outside 1..=16384 per side"
                ));
            }
            Command::Resize { width, height }
        }
        "write" => {
            want(1)?;
            Command::Write(PathBuf::from(args[0]))
        }
        "copy" => {
            want(2)?;
            Command::Copy {
                from: PathBuf::from(args[0]),
                to: PathBuf::from(args[1]),
            }
        }
        "wait-reload" => {
            if args.len() > 1 {
                return Err(format!(
                    "`wait-reload` takes at most 1 argument, found {}",
                    args.len()
                ));
            }
            let ms = match args.first() {
                Some(a) => number(a)?,
                None => 5000,
            };
            Command::WaitReload(Duration::from_millis(ms))
        }
        "title" => {
            want(0)?;
            Command::Title
        }
        "quit" => {
            want(0)?;
            Command::Quit
        }
        other => {
            return Err(format!(
                "unknown command `{other}`; commands: frame key drag shift-drag wheel \
                 resize write copy wait-reload title quit"
            ))
        }
    })
}

fn number<T: std::str::FromStr>(word: &str) -> Result<T, String> {
    word.parse()
        .map_err(|_| format!("`{word}` is not a valid number here"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Vec<Command>, ScriptError> {
        parse(Path::new("s.txt"), text)
    }

    #[test]
    fn parses_every_command() {
        let cmds = p(
            "# warm up\nframe 5\nkey space\nkey shift+tab\ndrag 10 -2.5\n\
                      shift-drag 1 0\nwheel -1\nresize 640 480\nwrite out.png # shot\n\
                      copy a.txt b.txt\nwait-reload\nwait-reload 200\ntitle\nquit\n",
        )
        .unwrap();
        assert_eq!(
            cmds,
            vec![
                Command::Frames(5),
                Command::Key {
                    key: Key::Space,
                    shift: false
                },
                Command::Key {
                    key: Key::Tab,
                    shift: true
                },
                Command::Drag {
                    dx: 10.0,
                    dy: -2.5,
                    shift: false
                },
                Command::Drag {
                    dx: 1.0,
                    dy: 0.0,
                    shift: true
                },
                Command::Wheel(-1.0),
                Command::Resize {
                    width: 640,
                    height: 480
                },
                Command::Write("out.png".into()),
                Command::Copy {
                    from: "a.txt".into(),
                    to: "b.txt".into()
                },
                Command::WaitReload(Duration::from_millis(5000)),
                Command::WaitReload(Duration::from_millis(200)),
                Command::Title,
                Command::Quit,
            ]
        );
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let err = p("frame 1\n\nframe x\n").unwrap_err().to_string();
        assert_eq!(err, "s.txt:3: `x` is not a valid number here");
        let err = p("jump 3").unwrap_err().to_string();
        assert!(err.starts_with("s.txt:1: unknown command `jump`"), "{err}");
        let err = p("key enter").unwrap_err().to_string();
        assert!(
            err.contains("unknown key `enter`") && err.contains("space"),
            "{err}"
        );
        let err = p("drag 1").unwrap_err().to_string();
        assert!(err.contains("`drag` takes 2 arguments, found 1"), "{err}");
        let err = p("resize 0 480").unwrap_err().to_string();
        assert!(err.contains("outside"), "{err}");
        let err = p("frame -1").unwrap_err().to_string();
        assert!(err.contains("not a valid number"), "{err}");
    }

    #[test]
    fn missing_script_names_the_file() {
        let err = load(Path::new("/nonexistent/s.txt"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("/nonexistent/s.txt"), "{err}");
    }
}
