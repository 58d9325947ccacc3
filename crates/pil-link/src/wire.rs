//! Frames on the wire: a two-byte start, the message's kind, a sequence
//! number and a payload length with their own CRC-8 (so a corrupted length
//! is refused at once, not waited for), the payload, and a CRC-32 over
//! everything after the start. A byte lost, added or changed anywhere in a
//! frame is detected: by a checksum, by a start that is not there, or by
//! the sequence number the receiver expects.
//!
//! ```text
//! | A5 5A | kind u8 | seq u32 LE | len u16 LE | crc8 | payload (len bytes) | crc32 u32 LE |
//! ```

use crate::error::LinkError;

/// The two bytes that start every frame.
pub const START: [u8; 2] = [0xa5, 0x5a];
/// Bytes before the payload: the start, the kind, the sequence number,
/// the payload length and the header's CRC-8.
pub const HEADER: usize = 2 + 1 + 4 + 2 + 1;
/// Bytes after the payload: the CRC-32.
pub const TRAILER: usize = 4;
/// The largest payload, bytes (a joint's learned state, the largest
/// message, is 149).
pub const MAX_PAYLOAD: usize = 160;
/// The largest frame, bytes.
pub const MAX_FRAME: usize = HEADER + MAX_PAYLOAD + TRAILER;

/// CRC-32 (IEEE 802.3, reflected, as zlib's `crc32`): detects every error
/// of up to three bits and every burst of up to 32 in a frame this short.
pub fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    };
    let mut c = !0u32;
    for &b in bytes {
        c = TABLE[((c ^ u32::from(b)) & 0xff) as usize] ^ (c >> 8);
    }
    !c
}

/// CRC-8 (polynomial 0x07, as SMBus's): detects every error of up to
/// three bits in the header's seven bytes.
pub fn crc8(bytes: &[u8]) -> u8 {
    let mut c = 0u8;
    for &b in bytes {
        c ^= b;
        for _ in 0..8 {
            c = if c & 0x80 != 0 {
                (c << 1) ^ 0x07
            } else {
                c << 1
            };
        }
    }
    c
}

/// Writes the frame of `kind`, `seq` and `payload` into `out`; returns its
/// length. Fails when the payload is longer than [`MAX_PAYLOAD`].
pub fn encode(
    kind: u8,
    seq: u32,
    payload: &[u8],
    out: &mut [u8; MAX_FRAME],
) -> Result<usize, LinkError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(LinkError::Length {
            len: payload.len() as u32,
        });
    }
    out[..2].copy_from_slice(&START);
    out[2] = kind;
    out[3..7].copy_from_slice(&seq.to_le_bytes());
    out[7..9].copy_from_slice(&(payload.len() as u16).to_le_bytes());
    out[9] = crc8(&out[2..9]);
    let end = HEADER + payload.len();
    out[HEADER..end].copy_from_slice(payload);
    let crc = crc32(&out[2..end]);
    out[end..end + TRAILER].copy_from_slice(&crc.to_le_bytes());
    Ok(end + TRAILER)
}

/// A frame received whole, its checksum verified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame<'a> {
    /// The message's kind ([`crate::message`]'s `KIND_*`).
    pub kind: u8,
    /// Its sequence number.
    pub seq: u32,
    /// Its payload.
    pub payload: &'a [u8],
}

/// Reassembles frames from bytes as they arrive, one at a time: a
/// receiver with no buffer beyond one frame, for an interrupt or a
/// polling loop.
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
}

impl Default for Decoder {
    fn default() -> Self {
        Self {
            buf: [0; MAX_FRAME],
            len: 0,
        }
    }
}

impl Decoder {
    /// A decoder waiting for a frame's start.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether part of a frame has arrived.
    pub fn in_frame(&self) -> bool {
        self.len > 0
    }

    /// Takes one byte: `None` while a frame is incomplete, the frame once
    /// it is whole and its checksum holds, or what is wrong with it. After
    /// an error the decoder waits for the next start.
    pub fn push(&mut self, byte: u8) -> Option<Result<Frame<'_>, LinkError>> {
        if self.len < 2 && byte != START[self.len] {
            self.len = 0;
            return Some(Err(LinkError::Stray { byte }));
        }
        self.buf[self.len] = byte;
        self.len += 1;
        if self.len < HEADER {
            return None;
        }
        if self.len == HEADER && crc8(&self.buf[2..9]) != self.buf[9] {
            self.len = 0;
            return Some(Err(LinkError::Header));
        }
        let payload = usize::from(u16::from_le_bytes([self.buf[7], self.buf[8]]));
        if payload > MAX_PAYLOAD {
            self.len = 0;
            return Some(Err(LinkError::Length {
                len: payload as u32,
            }));
        }
        let end = HEADER + payload;
        if self.len < end + TRAILER {
            return None;
        }
        self.len = 0;
        let seq = u32::from_le_bytes([self.buf[3], self.buf[4], self.buf[5], self.buf[6]]);
        let got = u32::from_le_bytes([
            self.buf[end],
            self.buf[end + 1],
            self.buf[end + 2],
            self.buf[end + 3],
        ]);
        if crc32(&self.buf[2..end]) != got {
            return Some(Err(LinkError::Checksum { seq }));
        }
        Some(Ok(Frame {
            kind: self.buf[2],
            seq,
            payload: &self.buf[HEADER..end],
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_is_zlibs() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
        assert_eq!(crc32(b""), 0);
        // CRC-8/SMBUS's check value.
        assert_eq!(crc8(b"123456789"), 0xf4);
    }
}
