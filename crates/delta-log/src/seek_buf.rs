//! A write buffer that keeps its own position, for the `mcap` writer.
//!
//! `mcap::Writer` asks its sink for the stream position around every chunk
//! record and message index (about 200 times in a sim-3 log), and
//! [`std::io::BufWriter`]'s `Seek` flushes its buffer and makes an `lseek`
//! system call for each of them, even for `SeekFrom::Current(0)`. Measured
//! on sim 3 (`strace -c`): 1,285 `write` and 210 `lseek` calls a run with
//! an 8 KiB `BufWriter`, 154 and 210 with a 1 MiB one, 32 and 23 with
//! this one. [`SeekBuf`] answers
//! position queries from its own count, and flushes only when its buffer is
//! full, when the writer really seeks (twice a chunk, to fill in the chunk
//! header), and at [`flush`](Write::flush).

use std::io::{self, Seek, SeekFrom, Write};

/// Bytes buffered before a write reaches the file: a handful of system
/// calls per MiB of log.
pub(crate) const SEEK_BUF_BYTES: usize = 1 << 20;

/// A buffered `Write + Seek` whose position queries cost no system call.
///
/// Unlike `BufWriter`, it does not flush on drop: a log dropped before
/// [`flush`](Write::flush) is being abandoned, and its file discarded.
pub(crate) struct SeekBuf<W> {
    inner: W,
    buf: Vec<u8>,
    /// The logical position: where the next byte written will land.
    pos: u64,
}

impl<W: Write + Seek> SeekBuf<W> {
    /// Buffers writes to `inner`, starting at its current position.
    pub(crate) fn new(mut inner: W) -> io::Result<Self> {
        let pos = inner.stream_position()?;
        Ok(Self {
            inner,
            buf: Vec::with_capacity(SEEK_BUF_BYTES),
            pos,
        })
    }

    /// Hands the buffered bytes to `inner`. On an error the buffer is
    /// emptied all the same: the log is failed and will be discarded, and a
    /// retry must not write the same bytes twice.
    fn drain(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let r = self.inner.write_all(&self.buf);
        self.buf.clear();
        r
    }
}

impl<W: Write + Seek> SeekBuf<W> {
    /// A write that does not fit in what is left of the buffer: out of
    /// line, so that the common case inlines into the `mcap` writer's
    /// calls (it writes each message record in seven small pieces).
    #[cold]
    #[inline(never)]
    fn write_past_buffer(&mut self, data: &[u8]) -> io::Result<()> {
        self.drain()?;
        if data.len() >= self.buf.capacity() {
            self.inner.write_all(data)?;
        } else {
            self.buf.extend_from_slice(data);
        }
        self.pos += data.len() as u64;
        Ok(())
    }
}

impl<W: Write + Seek> Write for SeekBuf<W> {
    #[inline]
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.write_all(data)?;
        Ok(data.len())
    }

    #[inline]
    fn write_all(&mut self, data: &[u8]) -> io::Result<()> {
        if data.len() <= self.buf.capacity() - self.buf.len() {
            self.buf.extend_from_slice(data);
            self.pos += data.len() as u64;
            Ok(())
        } else {
            self.write_past_buffer(data)
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        self.drain()?;
        self.inner.flush()
    }
}

impl<W: Write + Seek> Seek for SeekBuf<W> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        if to == SeekFrom::Current(0) {
            return Ok(self.pos);
        }
        // After the drain the file's position is `pos`, so a relative seek
        // means what it meant to the caller.
        self.drain()?;
        self.pos = self.inner.seek(to)?;
        Ok(self.pos)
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
    /// boundaries, overwrites and relative seeks.
    type Op = Box<dyn Fn(&mut dyn WriteSeek) -> io::Result<u64>>;

    // `seek(Current(0))` on purpose: a caller may ask for the position so.
    #[allow(clippy::seek_from_current)]
    #[test]
    fn behaves_as_the_unbuffered_sink() {
        let mut direct = Cursor::new(Vec::new());
        let mut buffered = SeekBuf::new(Cursor::new(Vec::new())).unwrap();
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
        }
        for (k, op) in ops.iter().enumerate() {
            assert_eq!(
                op(&mut direct).unwrap(),
                op(&mut buffered).unwrap(),
                "op {k}"
            );
        }
        buffered.flush().unwrap();
        assert_eq!(direct.into_inner(), buffered.inner.into_inner());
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
