//! How a log's chunks are compressed.

/// How the chunks of a log are compressed: none is the fastest and the
/// largest, lz4 about half the size, zstd (level 1) the smallest and the
/// slowest (the figures are in `docs/PERFORMANCE.md`). The compressors
/// are fed the records a few bytes at a time by the `mcap` crate, so
/// their cost is per write as much as per byte. Foxglove, Python's `mcap`
/// and `delta-cli inspect` read all three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogCompression {
    /// Uncompressed chunks (default: the fastest, the largest).
    #[default]
    None,
    /// LZ4 frames.
    Lz4,
    /// Zstandard, level 1.
    Zstd,
}

impl LogCompression {
    /// Every variant with its name.
    pub const ALL: [(Self, &'static str); 3] = [
        (Self::None, "none"),
        (Self::Lz4, "lz4"),
        (Self::Zstd, "zstd"),
    ];

    /// The name (`none`, `lz4`, `zstd`).
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(c, _)| *c == self)
            .map_or("none", |(_, n)| n)
    }
}

impl core::str::FromStr for LogCompression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(c, _)| *c)
            .ok_or_else(|| format!("`{s}` is not a log compression: none, lz4 or zstd"))
    }
}
