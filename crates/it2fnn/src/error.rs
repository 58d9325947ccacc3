//! The crate's error type: small, `no_std`, with the offending value named.

/// Everything that can go wrong when configuring or stepping a controller.
///
/// Each variant names the field or input and the range it must lie in, so
/// that the message alone tells the user what to change.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration field lies outside its allowed range (or is not
    /// finite).
    #[error("invalid configuration: `{field}` = {} is outside {allowed}", Short(*value))]
    InvalidConfig {
        /// Name of the field, as in [`Config`](crate::config::Config).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A learned parameter in a state given to the controller is invalid.
    #[error(
        "invalid parameters: `{field}` of input {input} MF {mf} = {} is outside {allowed}", Short(*value)
    )]
    InvalidParams {
        /// Name of the parameter (`c_lower`, `alpha_upper`, `q`, `f`, ...).
        field: &'static str,
        /// Input number: 1 for the error e, 2 for its derivative ė (0 when
        /// the parameter belongs to no input, as `q` and `f`).
        input: u8,
        /// Membership function number, 1-based (0 when not applicable).
        mf: u8,
        /// The rejected value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A run-time input is not finite, or the time step is not positive.
    #[error("invalid input: `{input}` = {} is outside {allowed}", Short(*value))]
    InvalidInput {
        /// Name of the input (`e`, `de`, `dt`).
        input: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// A snapshot of a type-1 controller was restored into a type-2 one, or
    /// the reverse.
    #[error("snapshot of a {found:?} controller cannot be restored into a {expected:?} controller")]
    KindMismatch {
        /// The kind of the controller restored into.
        expected: crate::kind::Kind,
        /// The kind recorded in the snapshot.
        found: crate::kind::Kind,
    },
    /// A learning step would have produced a non-finite parameter (inputs
    /// so large that the update overflowed). The step was rejected and the
    /// learned state left as it was.
    #[error("learning step rejected: `{field}` would become {}; state unchanged", Short(*value))]
    NonFiniteUpdate {
        /// The parameter that would have overflowed.
        field: &'static str,
        /// The value it would have taken.
        value: f64,
    },
}

/// A number as a message shows it: as Rust writes it when that is short
/// (`0.5`, `1e300` rather than three hundred digits), else in four
/// significant digits (`1.2346e-7`). Without allocating (`no_std`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Short(pub(crate) f64);

/// A buffer a number's text is tried in; writing past it fails.
struct Buf {
    bytes: [u8; 32],
    len: usize,
}

impl core::fmt::Write for Buf {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(core::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl core::fmt::Display for Short {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        use core::fmt::Write as _;
        let v = self.0;
        let short = |args: core::fmt::Arguments<'_>| -> Option<Buf> {
            let mut b = Buf {
                bytes: [0; 32],
                len: 0,
            };
            (b.write_fmt(args).is_ok() && b.len <= 10).then_some(b)
        };
        match short(format_args!("{v}")).or_else(|| short(format_args!("{v:e}"))) {
            // Written from `str`s: valid UTF-8.
            Some(b) => f.write_str(core::str::from_utf8(&b.bytes[..b.len]).unwrap_or("?")),
            None => write!(f, "{v:.4e}"),
        }
    }
}
