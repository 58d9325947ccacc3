//! What can go wrong on the link: small, `no_std`, and sendable in a
//! [`Fault`](crate::message::Fault) as a code and two numbers.

/// A frame or message refused, with what was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// A byte arrived where a frame's start was expected: bytes were lost,
    /// added or changed.
    #[error(
        "a stray byte 0x{byte:02x} where a frame should start (bytes lost or changed on the wire)"
    )]
    Stray {
        /// The byte.
        byte: u8,
    },
    /// A frame's header (kind, sequence number, length) does not match its
    /// CRC-8.
    #[error("a frame header that does not match its check byte (corrupted on the wire)")]
    Header,
    /// A frame claims a payload longer than any message.
    #[error("a frame claims a {len}-byte payload, longer than any message (a corrupted header)")]
    Length {
        /// The claimed length, bytes.
        len: u32,
    },
    /// A frame's CRC-32 does not match its bytes.
    #[error("the checksum of the frame numbered {seq} does not match (corrupted on the wire)")]
    Checksum {
        /// The sequence number it claims (itself perhaps corrupted).
        seq: u32,
    },
    /// A message's payload has the wrong length for its kind.
    #[error("a {} message of {len} bytes, which is not that message's length", crate::message::kind_name(*kind))]
    Payload {
        /// The kind byte.
        kind: u8,
        /// The payload's length, bytes.
        len: u32,
    },
    /// A frame's sequence number is not the next one: frames were lost or
    /// repeated.
    #[error("frame {got} arrived where frame {expected} was expected (a frame lost or repeated)")]
    Sequence {
        /// The number expected.
        expected: u32,
        /// The number received.
        got: u32,
    },
    /// A message of a kind not expected at this point of the run.
    #[error("a {} message where none is expected", crate::message::kind_name(*kind))]
    Unexpected {
        /// The kind byte.
        kind: u8,
    },
    /// The board's controller refused the configuration or a step (a
    /// value out of its range or not finite).
    #[error("the board's controller refused frame {seq} (a value out of range or not finite)")]
    Refused {
        /// The frame's sequence number.
        seq: u32,
    },
    /// A fault code this build does not know.
    #[error("fault code {code}")]
    Unknown {
        /// The code.
        code: u8,
    },
}

impl LinkError {
    /// The error as a code and two numbers, for a
    /// [`Fault`](crate::message::Fault).
    pub fn to_code(self) -> (u8, u32, u32) {
        match self {
            LinkError::Stray { byte } => (1, u32::from(byte), 0),
            LinkError::Length { len } => (2, len, 0),
            LinkError::Checksum { seq } => (3, seq, 0),
            LinkError::Payload { kind, len } => (4, u32::from(kind), len),
            LinkError::Sequence { expected, got } => (5, expected, got),
            LinkError::Unexpected { kind } => (6, u32::from(kind), 0),
            LinkError::Refused { seq } => (7, seq, 0),
            LinkError::Header => (8, 0, 0),
            LinkError::Unknown { code } => (u8::MAX, u32::from(code), 0),
        }
    }

    /// The error of [`to_code`](Self::to_code)'s numbers.
    pub fn from_code(code: u8, a: u32, b: u32) -> Self {
        let byte = |x: u32| x.min(255) as u8;
        match code {
            1 => LinkError::Stray { byte: byte(a) },
            2 => LinkError::Length { len: a },
            3 => LinkError::Checksum { seq: a },
            4 => LinkError::Payload {
                kind: byte(a),
                len: b,
            },
            5 => LinkError::Sequence {
                expected: a,
                got: b,
            },
            6 => LinkError::Unexpected { kind: byte(a) },
            7 => LinkError::Refused { seq: a },
            8 => LinkError::Header,
            _ => LinkError::Unknown { code },
        }
    }
}
