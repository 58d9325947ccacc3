//! Which options set the field an error names, so that every front end
//! names its own spelling of them ("(set by --dt)", "(set by `dt`)").

use crate::options::{OPTIONS, RunOption, get};

/// The options among those the user gave (`given`) that set `field`, the
/// field of an [`Error::InvalidParam`](delta_dyn::Error::InvalidParam):
/// those that set it ([`RunOption::sets`]), or else those that set it in
/// part ([`RunOption::also_sets`]); empty where the user gave none (the
/// value came from the base description).
///
/// ```
/// use delta_run::options::{self, set_by};
/// let dt = options::get("dt").unwrap();
/// let given = |o: &options::RunOption| o.name == "dt";
/// assert_eq!(set_by("dt_s", given), [dt]);
/// assert_eq!(set_by("control steps", given), [dt]);
/// assert!(set_by("duration_s", given).is_empty());
/// ```
pub fn set_by(field: &str, given: impl Fn(&RunOption) -> bool) -> Vec<&'static RunOption> {
    let of = |fields: fn(&RunOption) -> &[&str]| -> Vec<&'static RunOption> {
        OPTIONS
            .iter()
            .filter(|o| fields(o).contains(&field) && given(o))
            .collect()
    };
    let direct = of(|o| o.sets);
    if direct.is_empty() {
        of(|o| o.also_sets)
    } else {
        direct
    }
}

/// What to change when a field no option given set is out of range
/// because of one that was: a text with a `{}` for each of its options,
/// which a front end fills with its own spelling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hint {
    /// The text, `{}` standing for an option.
    pub text: &'static str,
    /// The options, in the text's order.
    pub options: &'static [&'static str],
}

impl Hint {
    /// The text with each option spelled by `spell`.
    pub fn render(&self, spell: impl Fn(&RunOption) -> String) -> String {
        let mut out = String::new();
        let mut parts = self.text.split("{}");
        out.push_str(parts.next().unwrap_or_default());
        for (part, name) in parts.zip(self.options) {
            out.push_str(&get(name).map(&spell).unwrap_or_default());
            out.push_str(part);
        }
        out
    }
}

/// The hint for `field`, if there is one: a preset's payload step that a
/// shortened run no longer reaches.
///
/// ```
/// use delta_run::options::hint;
/// let h = hint("payload event at_s").unwrap();
/// let cli = h.render(|o| o.flag.unwrap_or_default().to_string());
/// assert_eq!(cli, "the base's payload step; move it with --payload-at or lengthen --duration");
/// ```
pub fn hint(field: &str) -> Option<Hint> {
    match field {
        "payload event at_s" => Some(Hint {
            text: "the base's payload step; move it with {} or lengthen {}",
            options: &["payload_at", "duration"],
        }),
        _ => None,
    }
}
