//! A write buffer that keeps its own position, for the `mcap` writer, and
//! the CRC-32 of what it has written.
//!
//! `mcap::Writer` asks its sink for the stream position around every chunk
//! record and message index (about 200 times in a sim-3 log), and
//! [`std::io::BufWriter`]'s `Seek` flushes its buffer and makes an `lseek`
//! system call for each of them, even for `SeekFrom::Current(0)`, so that
//! the file sees hundreds of small writes and seeks a log. [`SeekBuf`]
//! answers position queries from its own count, and a
//! seek back into what it still holds (the writer fills in each chunk's
//! header so, once the chunk is written) in memory: the file sees appends
//! only.
//!
//! So the bytes it hands to the file are final, and it hashes them as
//! they go: [`crc_of_prefix`](SeekBuf::crc_of_prefix) is the CRC-32 of the
//! stream's first bytes, from one pass over large buffers (the `mcap`
//! crate's own CRCs hash each of the seven pieces of every message
//! record).

use std::io::{self, Seek, SeekFrom, Write};

/// Bytes held before they are handed to the file at the next seek to the
/// end (the writer's return after filling in a chunk's header): a handful
/// of system calls per MiB of log.
pub(crate) const SEEK_BUF_BYTES: usize = 1 << 20;

/// Bytes held at most, whatever the writer does: past this a write hands
/// everything to the file, and a later seek back into it patches the file
/// itself (and gives up the CRC). The `mcap` writer's chunks are 1 MiB, so
/// it holds at most about three.
pub(crate) const SEEK_BUF_MAX_BYTES: usize = 16 << 20;

/// A buffered `Write + Seek` whose position queries cost no system call.
///
/// Unlike `BufWriter`, it does not flush on drop: a log dropped before
/// [`flush`](Write::flush) is being abandoned, and its file discarded.
pub(crate) struct SeekBuf<W> {
    inner: W,
    /// The bytes from stream offset `start` on.
    buf: Vec<u8>,
    /// The stream offset of `buf[0]`; `inner`'s own position.
    start: u64,
    /// The logical position: where the next byte written will land.
    pos: u64,
    /// Whether `buf` ends at the end of the stream (false after a seek
    /// before `start`, until the next seek to the end).
    at_end: bool,
    /// The CRC-32 of the stream's bytes before `start`, while every one of
    /// them is final (`None` once one was written over in the file).
    crc: Option<crc32fast::Hasher>,
    /// The bytes the last drain handed to the file, from stream offset
    /// `prev_start` on, and the CRC-32 of those before them: the end of a
    /// log is still there after the `mcap` writer's last flush.
    prev: Vec<u8>,
    prev_start: u64,
    prev_crc: Option<crc32fast::Hasher>,
    /// See [`SEEK_BUF_BYTES`], [`SEEK_BUF_MAX_BYTES`].
    limits: (usize, usize),
}

impl<W: Write + Seek> SeekBuf<W> {
    /// Buffers writes to `inner`, starting at its current position, which
    /// must be the start of the stream for [`crc_of_prefix`](Self::crc_of_prefix).
    pub(crate) fn new(inner: W) -> io::Result<Self> {
        Self::with_limits(inner, SEEK_BUF_BYTES, SEEK_BUF_MAX_BYTES)
    }

    /// [`new`](Self::new) with other limits (for tests).
    fn with_limits(mut inner: W, drain_at: usize, max: usize) -> io::Result<Self> {
        let start = inner.stream_position()?;
        Ok(Self {
            inner,
            buf: Vec::with_capacity(2 * drain_at),
            start,
            pos: start,
            at_end: true,
            crc: (start == 0).then(crc32fast::Hasher::new),
            prev: Vec::with_capacity(2 * drain_at),
            prev_start: start,
            prev_crc: None,
            limits: (drain_at, max),
        })
    }

    /// Hands the held bytes to `inner` (hashing them). On an error the
    /// buffer is emptied all the same: the log is failed and will be
    /// discarded, and a retry must not write the same bytes twice.
    fn drain(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        self.prev_crc = self.crc.clone();
        self.prev_start = self.start;
        let r = to_file(&mut self.inner, &mut self.crc, &mut self.start, &self.buf);
        // Kept as `prev`; its buffer reused for what comes next.
        std::mem::swap(&mut self.buf, &mut self.prev);
        self.buf.clear();
        r
    }

    /// Drops the bytes last handed to the file (the file is about to be
    /// written at `at`, perhaps over them).
    fn forget_prev(&mut self, at: u64) {
        self.prev.clear();
        self.prev_start = at;
        self.prev_crc = None;
    }

    /// Where stream offset `at` is held: in `buf` (true) or `prev`, and its
    /// index there.
    fn locate(&self, at: u64) -> Option<(bool, usize)> {
        if at >= self.start {
            usize::try_from(at - self.start).ok().map(|i| (true, i))
        } else if at >= self.prev_start {
            usize::try_from(at - self.prev_start)
                .ok()
                .map(|i| (false, i))
        } else {
            None
        }
    }

    /// The CRC-32 of the stream's first `len` bytes, if they are all final
    /// and the last of them still held (in the buffer, or among the bytes
    /// last handed to the file); `None` otherwise.
    pub(crate) fn crc_of_prefix(&self, len: u64) -> Option<u32> {
        let (current, i) = self.locate(len)?;
        let (crc, bytes) = if current {
            (&self.crc, &self.buf)
        } else {
            (&self.prev_crc, &self.prev)
        };
        let mut h = crc.clone()?;
        h.update(bytes.get(..i)?);
        Some(h.finalize())
    }

    /// The `n` bytes at stream offset `at`, if they are still held
    /// (either in the buffer or among the bytes last handed to the file).
    pub(crate) fn held(&self, at: u64, n: usize) -> Option<&[u8]> {
        let (current, i) = self.locate(at)?;
        let bytes = if current { &self.buf } else { &self.prev };
        bytes.get(i..i.checked_add(n)?)
    }

    /// Writes `bytes` over the stream at offset `at`, if what is there is
    /// still held ([`held`](Self::held)): in memory, or, for bytes already
    /// handed to the file, in the file too (and the stream's CRC is then
    /// no longer known). False, and nothing written, otherwise.
    pub(crate) fn patch_held(&mut self, at: u64, bytes: &[u8]) -> io::Result<bool> {
        let Some((current, i)) = self.locate(at) else {
            return Ok(false);
        };
        let held = if current {
            &mut self.buf
        } else {
            &mut self.prev
        };
        let Some(held) = held.get_mut(i..i.saturating_add(bytes.len())) else {
            return Ok(false);
        };
        held.copy_from_slice(bytes);
        if !current {
            // The file is at `start`: written at `at`, and back.
            self.inner.seek(SeekFrom::Start(at))?;
            self.inner.write_all(bytes)?;
            self.inner.seek(SeekFrom::Start(self.start))?;
            self.crc = None;
            self.prev_crc = None;
        }
        Ok(true)
    }

    /// The end of the held bytes, as a stream offset.
    fn held_end(&self) -> u64 {
        self.start + self.buf.len() as u64
    }
}

/// Hands `bytes` to the file at stream offset `*start` (`inner`'s
/// position), hashing them, and moves `*start` past them. On an error the
/// offset moves all the same: the log is failed and will be discarded,
/// and a retry must not write the same bytes twice.
fn to_file<W: Write>(
    inner: &mut W,
    crc: &mut Option<crc32fast::Hasher>,
    start: &mut u64,
    bytes: &[u8],
) -> io::Result<()> {
    if let Some(h) = crc {
        h.update(bytes);
    }
    *start += bytes.len() as u64;
    inner.write_all(bytes)
}

impl<W: Write + Seek> Write for SeekBuf<W> {
    #[inline]
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.write_all(data)?;
        Ok(data.len())
    }

    #[inline]
    fn write_all(&mut self, data: &[u8]) -> io::Result<()> {
        if self.pos == self.held_end() && self.buf.len() + data.len() <= self.limits.1 {
            self.buf.extend_from_slice(data);
            self.pos += data.len() as u64;
            Ok(())
        } else {
            self.write_slow(data)
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        let held_end = self.held_end();
        self.drain()?;
        if self.pos != held_end {
            // Flushed while back inside what was held: the file goes on
            // from `pos`, over bytes already hashed.
            self.inner.seek(SeekFrom::Start(self.pos))?;
            self.crc = None;
            self.at_end = false;
            self.start = self.pos;
            self.forget_prev(self.pos);
        }
        self.inner.flush()
    }
}

impl<W: Write + Seek> SeekBuf<W> {
    /// A write over held bytes, or past [`SEEK_BUF_MAX_BYTES`]: out of
    /// line, so that the common case inlines into the `mcap` writer's
    /// calls (it writes each message record in seven small pieces).
    #[cold]
    #[inline(never)]
    fn write_slow(&mut self, data: &[u8]) -> io::Result<()> {
        // Over held bytes: overwritten in memory, the rest appended.
        let i = (self.pos - self.start) as usize;
        let over = data.len().min(self.buf.len() - i);
        self.buf[i..i + over].copy_from_slice(&data[..over]);
        self.pos += over as u64;
        let rest = &data[over..];
        if rest.is_empty() {
            return Ok(());
        }
        if self.buf.len() + rest.len() > self.limits.1 {
            self.drain()?;
            if rest.len() >= self.limits.1 {
                self.pos += rest.len() as u64;
                return to_file(&mut self.inner, &mut self.crc, &mut self.start, rest);
            }
        }
        self.buf.extend_from_slice(rest);
        self.pos += rest.len() as u64;
        Ok(())
    }
}

impl<W: Write + Seek> Seek for SeekBuf<W> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
            SeekFrom::End(d) if self.at_end => self.held_end().checked_add_signed(d),
            SeekFrom::End(_) => None,
        };
        match target {
            // Within what is held (its end included): in memory. At the
            // end, past the drain mark, the held bytes go to the file.
            Some(p) if p >= self.start && p <= self.held_end() => {
                self.pos = p;
                if p == self.held_end() && self.at_end && self.buf.len() >= self.limits.0 {
                    self.drain()?;
                }
                Ok(self.pos)
            }
            _ => {
                // Into the file: after the drain the file's position is
                // `pos`, so a relative seek means what it meant to the
                // caller. Bytes already hashed may be written over.
                self.drain()?;
                if self.pos != self.start {
                    self.inner.seek(SeekFrom::Start(self.pos))?;
                }
                let p = self.inner.seek(to)?;
                if p < self.start {
                    self.crc = None;
                }
                self.forget_prev(p);
                // At the end: after a seek to (or past) the file's end, or
                // past what was the end. Before it, where the end is is
                // the file's to say.
                self.at_end = match to {
                    SeekFrom::End(d) => d >= 0,
                    _ => self.at_end && p >= self.start,
                };
                self.start = p;
                self.pos = p;
                Ok(p)
            }
        }
    }

    fn stream_position(&mut self) -> io::Result<u64> {
        Ok(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// The same writes and seeks through `SeekBuf` and straight into a
    /// cursor give the same bytes and the same positions, across buffer
    /// boundaries, overwrites and relative seeks, whatever the limits; and
    /// the CRC of every prefix, where it is given, is that of the bytes.
    type Op = Box<dyn Fn(&mut dyn WriteSeek) -> io::Result<u64>>;

    // `seek(Current(0))` on purpose: a caller may ask for the position so.
    #[allow(clippy::seek_from_current)]
    fn ops() -> Vec<Op> {
        let big = vec![7u8; SEEK_BUF_BYTES + 3];
        let mut ops: Vec<Op> = vec![
            Box::new(|w| w.write_all(b"header").and_then(|_| w.stream_position())),
            Box::new(|w| w.write_all(&[1; 1000]).and_then(|_| w.stream_position())),
            Box::new(|w| w.seek(SeekFrom::Start(2))),
            Box::new(|w| w.write_all(b"XY").and_then(|_| w.stream_position())),
            Box::new(|w| w.seek(SeekFrom::End(0))),
            Box::new(|w| w.seek(SeekFrom::Current(0))),
            Box::new(|w| w.seek(SeekFrom::Current(-10))),
            Box::new(|w| {
                w.write_all(b"0123456789abc")
                    .and_then(|_| w.stream_position())
            }),
        ];
        ops.push(Box::new(move |w| {
            w.write_all(&big).and_then(|_| w.stream_position())
        }));
        for k in 0..3000 {
            let n = (k % 251) as u8;
            ops.push(Box::new(move |w| {
                w.write_all(&vec![n; usize::from(n) * 3])
                    .and_then(|_| w.stream_position())
            }));
            // Now and then a chunk's header filled in, as the `mcap`
            // writer does: back to a point written a while ago, then to
            // the end; and a seek back far into the file.
            if k % 97 == 96 {
                let back = (k as i64 % 5 + 1) * 300;
                ops.push(Box::new(move |w| w.seek(SeekFrom::Current(-back))));
                ops.push(Box::new(|w| {
                    w.write_all(b"HEADER").and_then(|_| w.stream_position())
                }));
                ops.push(Box::new(|w| w.seek(SeekFrom::End(0))));
            }
            if k == 2500 {
                ops.push(Box::new(|w| w.seek(SeekFrom::Start(100))));
                ops.push(Box::new(|w| {
                    w.write_all(b"far").and_then(|_| w.stream_position())
                }));
                ops.push(Box::new(|w| w.seek(SeekFrom::End(-5))));
                ops.push(Box::new(|w| {
                    w.write_all(b"0123456789").and_then(|_| w.stream_position())
                }));
            }
        }
        ops
    }

    #[test]
    fn behaves_as_the_unbuffered_sink() {
        let limits = [
            (SEEK_BUF_BYTES, SEEK_BUF_MAX_BYTES),
            (64, 256),
            (1, 1),
            (4096, 1 << 16),
        ];
        for (drain_at, max) in limits {
            let mut direct = Cursor::new(Vec::new());
            let mut buffered =
                SeekBuf::with_limits(Cursor::new(Vec::new()), drain_at, max).unwrap();
            let mut given = 0;
            for (k, op) in ops().iter().enumerate() {
                assert_eq!(
                    op(&mut direct).unwrap(),
                    op(&mut buffered).unwrap(),
                    "op {k}, limits {drain_at}, {max}"
                );
                // The CRC of the stream's first bytes as they are now
                // (checked every few ops: each check hashes them all).
                if k % 7 == 0 {
                    let len = buffered.stream_position().unwrap();
                    let now = &direct.get_ref()[..len as usize];
                    if let Some(crc) = buffered.crc_of_prefix(len) {
                        assert_eq!(
                            crc,
                            crc32fast::hash(now),
                            "op {k}, limits {drain_at}, {max}"
                        );
                        given += 1;
                    }
                }
            }
            // With the default limits every seek back but the one far into
            // the file lands in what is held: until then every CRC is
            // known. (With smaller ones the first seek back is already
            // into the file.)
            if drain_at == SEEK_BUF_BYTES {
                assert!(given > 2500 / 7, "{given} CRCs");
            }
            let bytes = direct.into_inner();
            buffered.flush().unwrap();
            assert_eq!(
                bytes,
                buffered.inner.into_inner(),
                "limits {drain_at}, {max}"
            );
        }
    }

    /// Written as the `mcap` writer writes (appends, and seeks back only
    /// into the chunk it is writing), the CRC of the whole stream is known
    /// at the end, and is that of the file's bytes.
    #[test]
    fn the_crc_of_an_mcap_like_stream_is_that_of_its_bytes() {
        for drain_at in [64, 4096, SEEK_BUF_BYTES] {
            mcap_like(drain_at);
        }
    }

    fn mcap_like(drain_at: usize) {
        let mut w = SeekBuf::with_limits(Cursor::new(Vec::new()), drain_at, 1 << 20).unwrap();
        for chunk in 0..50u8 {
            let header_at = w.stream_position().unwrap();
            w.write_all(&[0; 16]).unwrap();
            for k in 0..100u8 {
                w.write_all(&[chunk ^ k; 61]).unwrap();
            }
            w.seek(SeekFrom::Start(header_at)).unwrap();
            w.write_all(&[chunk; 16]).unwrap();
            w.seek(SeekFrom::End(0)).unwrap();
            w.write_all(b"index").unwrap();
        }
        let len = w.stream_position().unwrap();
        let crc = w.crc_of_prefix(len);
        let head = w.crc_of_prefix(len - 5);
        w.flush().unwrap();
        let bytes = w.inner.into_inner();
        assert_eq!(crc, Some(crc32fast::hash(&bytes)));
        assert_eq!(head, Some(crc32fast::hash(&bytes[..bytes.len() - 5])));
    }

    /// A seek into the file before its end, then a short write: the end
    /// is still the file's, not the write's.
    #[test]
    fn a_seek_before_the_end_of_the_file_is_not_its_end() {
        for (drain_at, max) in [(1, 1), (4, 8), (SEEK_BUF_BYTES, SEEK_BUF_MAX_BYTES)] {
            let mut direct = Cursor::new(Vec::new());
            let mut buffered =
                SeekBuf::with_limits(Cursor::new(Vec::new()), drain_at, max).unwrap();
            for w in [&mut direct as &mut dyn WriteSeek, &mut buffered] {
                w.write_all(&[9; 20]).unwrap();
                w.seek(SeekFrom::End(0)).unwrap();
                w.seek(SeekFrom::End(-5)).unwrap();
                w.write_all(b"ab").unwrap();
            }
            assert_eq!(
                direct.seek(SeekFrom::End(0)).unwrap(),
                buffered.seek(SeekFrom::End(0)).unwrap(),
                "limits {drain_at}, {max}"
            );
            buffered.flush().unwrap();
            assert_eq!(direct.into_inner(), buffered.inner.into_inner());
        }
    }

    /// What is still held can be read and patched, in memory or, for the
    /// bytes last handed to the file, in the file too; what is older, or
    /// past the end, cannot, and the patch says so.
    #[test]
    fn only_held_bytes_are_read_and_patched() {
        let mut w = SeekBuf::with_limits(Cursor::new(Vec::new()), 8, 1 << 10).unwrap();
        w.write_all(b"0123456789").unwrap();
        w.seek(SeekFrom::End(0)).unwrap(); // past the drain mark: to the file
        w.write_all(b"abcdef").unwrap();
        assert_eq!(w.held(10, 3), Some(&b"abc"[..]));
        assert_eq!(w.held(2, 3), Some(&b"234"[..]));
        assert_eq!(w.held(9, 3), None); // across the two
        assert_eq!(w.held(14, 3), None);
        assert_eq!(w.crc_of_prefix(4), Some(crc32fast::hash(b"0123")));
        assert!(w.patch_held(12, b"XY").unwrap());
        assert!(w.patch_held(2, b"XY").unwrap());
        assert!(!w.patch_held(15, b"XY").unwrap());
        // Written over in the file: the CRC is no longer known.
        assert_eq!(w.crc_of_prefix(12), None);
        w.flush().unwrap();
        assert_eq!(w.held(2, 3), None);
        assert!(!w.patch_held(2, b"..").unwrap());
        assert_eq!(w.inner.into_inner(), b"01XY456789abXYef");
    }

    trait WriteSeek: Write + Seek {}
    impl<T: Write + Seek> WriteSeek for T {}

    /// A write error reaches the caller, and the bytes that failed are not
    /// written again by the next flush.
    #[test]
    fn a_failed_write_is_reported_once_and_not_repeated() {
        struct Failing(usize);
        impl Write for Failing {
            fn write(&mut self, b: &[u8]) -> io::Result<usize> {
                self.0 += b.len();
                Err(io::Error::other("disk full"))
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        impl Seek for Failing {
            fn seek(&mut self, _: SeekFrom) -> io::Result<u64> {
                Ok(0)
            }
        }
        let mut w = SeekBuf::new(Failing(0)).unwrap();
        w.write_all(b"abc").unwrap();
        assert_eq!(w.flush().unwrap_err().to_string(), "disk full");
        assert!(w.flush().is_ok());
        assert_eq!(w.inner.0, 3);
    }
}
