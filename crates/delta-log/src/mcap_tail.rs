//! Where the records at the end of an MCAP file are, for the two places
//! that find them without the `mcap` crate: `inspect`'s integrity checks,
//! which read them, and the log writer, which fills in the data section's
//! CRC (the MCAP specification, "Footer" and "Data End").
//!
//! A file ends with the footer record (opcode 0x02, length 20, then
//! `summary_start` u64, `summary_offset_start` u64, `summary_crc` u32) and
//! the magic. The data end record (opcode 0x0f, length 4, then
//! `data_section_crc` u32) ends where the summary starts, or at the footer
//! when there is no summary; the data section is every byte before it.

/// The magic at both ends of an MCAP file.
pub(crate) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Bytes of the footer record: opcode, length, its 20 bytes of fields.
pub(crate) const FOOTER_LEN: usize = 1 + 8 + 20;

/// Bytes of the data end record: opcode, length, the CRC.
pub(crate) const DATA_END_LEN: usize = 1 + 8 + 4;

/// The footer's opcode.
pub(crate) const OP_FOOTER: u8 = 0x02;

/// The first 9 bytes of a data end record: its opcode and length (4).
pub(crate) const DATA_END_HEAD: [u8; 9] = [0x0f, 4, 0, 0, 0, 0, 0, 0, 0];

/// Offset of the footer record in a file of `len` bytes, if it has room
/// for one and the magic after it.
pub(crate) fn footer_at(len: u64) -> Option<u64> {
    len.checked_sub((FOOTER_LEN + MAGIC.len()) as u64)
}

/// `summary_start` of a footer record (its first [`FOOTER_LEN`] bytes).
pub(crate) fn summary_start(footer: &[u8]) -> u64 {
    u64_at(footer, 9)
}

/// `summary_crc` of a footer record.
pub(crate) fn summary_crc(footer: &[u8]) -> u32 {
    u32::from_le_bytes(footer[25..29].try_into().unwrap_or([0; 4]))
}

/// Where the data end record ends: where the summary starts, or, with
/// none (`summary_start` 0), at the footer.
pub(crate) fn data_end(footer_at: u64, summary_start: u64) -> u64 {
    if summary_start != 0 {
        summary_start
    } else {
        footer_at
    }
}

fn u64_at(b: &[u8], i: usize) -> u64 {
    u64::from_le_bytes(b[i..i + 8].try_into().unwrap_or([0; 8]))
}
