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
    #[error("invalid configuration: `{field}` = {value} is outside {allowed}")]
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
        "invalid parameters: `{field}` of input {input} MF {mf} = {value} is outside {allowed}"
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
    #[error("invalid input: `{input}` = {value} is outside {allowed}")]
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
    #[error("learning step rejected: `{field}` would become {value}; state unchanged")]
    NonFiniteUpdate {
        /// The parameter that would have overflowed.
        field: &'static str,
        /// The value it would have taken.
        value: f64,
    },
}
