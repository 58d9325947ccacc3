//! A command that did not succeed: its exit code and its one line, which
//! names the flags that set what was refused.

use delta_dyn::Error;
use delta_run::options::{self, RunOption};
use delta_run::overrides::RunOverrides;

/// The exit code of an interrupted command.
pub const INTERRUPTED: i32 = 130;

/// A command that did not succeed: the exit code and the one line to print.
#[derive(Debug)]
pub struct Fail {
    /// 1 (the run failed) or 2 (bad input).
    pub code: i32,
    /// The message.
    pub message: String,
}

/// The flag of an option, as the user types it.
fn flag(o: &RunOption) -> String {
    o.flag.unwrap_or(o.name).to_string()
}

/// What names the flags of an error: the run options the user gave, and
/// a command's own flags by the field they set.
#[derive(Default)]
pub struct Given<'a> {
    /// The run options given.
    pub options: Option<&'a RunOverrides>,
    /// A command's own flags: (field, flag).
    pub own: &'a [(&'static str, &'static str)],
}

impl Given<'_> {
    /// The flags that set a description's `field`, if the user gave them.
    fn flags_for(&self, field: &str) -> Option<String> {
        let given = self
            .options
            .map_or_else(Vec::new, |over| options::set_by(field, |o| over.gives(o)));
        let mut flags: Vec<String> = given.into_iter().map(flag).collect();
        flags.extend(
            self.own
                .iter()
                .filter(|(f, _)| *f == field)
                .map(|(_, fl)| fl.to_string()),
        );
        (!flags.is_empty()).then(|| flags.join(" and "))
    }
}

/// The flag of the sweep axis whose row column is `column`.
fn axis_flag(column: &str) -> Option<&'static str> {
    options::by_axis_column(column).and_then(|o| o.axis.map(|a| a.flag))
}

impl Fail {
    /// Bad input (exit code 2), the message naming the user's flag where
    /// one set the rejected field or sweep axis.
    pub fn input(e: Error, given: &Given<'_>) -> Self {
        let mut message = e.to_string();
        let named = match &e {
            Error::InvalidParam { field, .. } => given
                .flags_for(field)
                .map(|f| format!(" (set by {f})"))
                .or_else(|| options::hint(field).map(|h| format!(" ({})", h.render(flag))))
                .or_else(|| {
                    let file = given.options?.base_file()?;
                    Some(format!(
                        " (in the description read from {})",
                        file.display()
                    ))
                }),
            Error::InAxis { axis, .. } => axis_flag(axis).map(|f| format!(" (set by {f})")),
            Error::RangeWithoutDraws { axis, .. } => axis_flag(axis)
                .map(|f| format!(" (set by {f}; add --monte-carlo N or give a comma list)")),
            _ => None,
        };
        message.push_str(&named.unwrap_or_default());
        Self { code: 2, message }
    }

    /// Bad input that no flag of the user's set.
    pub fn bad(e: Error) -> Self {
        Self::input(e, &Given::default())
    }

    /// A run that failed (exit code 1).
    pub fn run(e: Error) -> Self {
        Self {
            code: 1,
            message: e.to_string(),
        }
    }
}
