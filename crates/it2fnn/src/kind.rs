//! Which of the two networks a controller is.

/// Which network learns: type-2 (all of Eqs. 31–40) or its type-1
/// counterpart (FOU collapsed: α stays 0, `c = c̄`, Eqs. 35–39 only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Kind {
    /// The interval type-2 network of the paper.
    Type2,
    /// The type-1 counterpart with the same laws on `c` and `f`.
    Type1,
}
