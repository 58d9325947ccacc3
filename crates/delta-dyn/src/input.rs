//! Reading the files a description names (robot, controller, run TOML,
//! JSON, waypoint CSV), bounded in size, and parsing them with errors that
//! name the file, the line and the field.

use crate::error::Error;

/// Deserializes a `T` from `de`; on an error, also the path of the field
/// where it failed, under `root` (`robot.shoulder_angles_deg[1]`; `root`
/// itself at the top, empty for the root of a file). An
/// unknown field's path is the table that holds it, as its message names
/// the field. Inside an internally tagged enum (a `kind = ...` table) the
/// path stops at the table: serde reads such a table whole first.
///
/// ```
/// let e = delta_dyn::input::deserialize_at::<_, delta_dyn::sim::RunSpec>(
///     "spec",
///     serde_json::json!({"robot": {"shoulder_angles_deg": [0, "a", 240]}}),
/// )
/// .unwrap_err();
/// assert_eq!(e.0, "spec.robot.shoulder_angles_deg[1]");
/// assert_eq!(
///     delta_dyn::input::at_field(&e.0, &e.1.to_string()),
///     "`spec.robot.shoulder_angles_deg[1]`: invalid type: string \"a\", expected f64"
/// );
/// ```
pub fn deserialize_at<'de, D, T>(root: &str, de: D) -> Result<T, (String, D::Error)>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    use serde_path_to_error::Segment;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut segments: Vec<Segment> = e.path().iter().cloned().collect();
        let error = e.into_inner();
        let unknown = matches!(segments.last(), Some(Segment::Map { key })
            if error.to_string().contains(&format!("unknown field `{key}`")));
        if unknown {
            segments.pop();
        }
        let mut at = root.to_string();
        for s in segments {
            match s {
                Segment::Seq { index } => at.push_str(&format!("[{index}]")),
                Segment::Map { key } | Segment::Enum { variant: key } => {
                    if !at.is_empty() {
                        at.push('.');
                    }
                    at.push_str(&key);
                }
                Segment::Unknown => at.push_str(".?"),
            }
        }
        (at, error)
    })
}

/// `message` led by the field it is about (a path of
/// [`deserialize_at`]), when there is one.
pub fn at_field(at: &str, message: &str) -> String {
    if at.is_empty() {
        message.to_string()
    } else {
        format!("`{at}`: {message}")
    }
}

/// Parses JSON `text` (from `path`, for the message) into `T`: `line L:
/// `field`: message`.
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(
    path: &str,
    text: &str,
) -> Result<T, Error> {
    let parse = |at: &str, e: serde_json::Error| Error::Parse {
        path: path.to_string(),
        message: format!("line {}: {}", e.line(), at_field(at, &e.to_string())),
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let value = deserialize_at("", &mut de).map_err(|(at, e)| parse(&at, e))?;
    de.end().map_err(|e| parse("", e))?;
    Ok(value)
}

/// A TOML error on one line: `line L (`source`): `field`: message`.
fn toml_message(text: &str, at: &str, e: &toml::de::Error) -> String {
    let line = e.span().map_or(0, |s| {
        text[..s.start.min(text.len())].matches('\n').count() + 1
    });
    match text
        .lines()
        .nth(line.saturating_sub(1))
        .map(str::trim)
        .filter(|l| line > 0 && !l.is_empty())
    {
        Some(src) => format!(
            "line {line} (`{}`): {}",
            src.chars().take(80).collect::<String>(),
            at_field(at, e.message().trim())
        ),
        None => format!("line {line}: {}", at_field(at, e.message().trim())),
    }
}

/// Parses TOML `text` (from `path`, for the message) into `T`.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    path: &str,
    text: &str,
) -> Result<T, Error> {
    let parse = |at: &str, e: toml::de::Error| Error::Parse {
        path: path.to_string(),
        message: toml_message(text, at, &e),
    };
    let de = toml::Deserializer::parse(text).map_err(|e| parse("", e))?;
    deserialize_at("", de).map_err(|(at, e)| parse(&at, e))
}

/// The largest input file read (robot, controller and run TOML, waypoint
/// CSV, JSON): 64 MiB, far above any real one (a run file with a million
/// waypoints is about 60 MB), so that `/dev/zero` or a wrong path to a
/// disk image is an error, not gigabytes in memory.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Reads a text input file, at most [`MAX_INPUT_BYTES`] (one-line errors
/// naming the file).
pub fn read_input(path: &std::path::Path) -> Result<String, Error> {
    read_bounded(path, MAX_INPUT_BYTES).and_then(|b| {
        // A byte-order mark (which some editors write at the start of
        // UTF-8 text) is not part of the text.
        let b = match b.strip_prefix("\u{feff}".as_bytes()) {
            Some(rest) => rest.to_vec(),
            None => b,
        };
        String::from_utf8(b).map_err(|_| Error::Parse {
            path: path.display().to_string(),
            message: "not UTF-8 text".into(),
        })
    })
}

/// Reads at most `limit` bytes of a file: more is an error.
pub fn read_bounded(path: &std::path::Path, limit: u64) -> Result<Vec<u8>, Error> {
    use std::io::Read;
    let io = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let f = std::fs::File::open(path).map_err(io)?;
    if f.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a folder, not a file",
        )));
    }
    let mut bytes = Vec::new();
    f.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} MiB, more than any input of this tool",
                limit >> 20
            ),
        )));
    }
    Ok(bytes)
}

/// Reads a TOML file into `T`, with one-line errors naming the file.
pub(crate) fn load_toml<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
) -> Result<T, Error> {
    let name = path.display().to_string();
    let text = read_input(path)?;
    parse_toml(&name, &text)
}
