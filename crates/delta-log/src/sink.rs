//! The MCAP log of a run as a [`Sink`]: the run's thread encodes each
//! sample's messages and hands them to a writer thread of its own in
//! batches; the file is written under a temporary name and renamed over
//! the requested path only when it is complete.

use crate::encoder::{Encoded, Encoder};
use crate::errors::{already_finished, writer_stopped};
use crate::log_options::LogOptions;
use crate::writer::McapWriter;
use delta_dyn::sim::{Sample, Sink};
use std::collections::BTreeMap;
/// Samples whose messages are handed to the writer thread at a time.
pub(crate) const BATCH: usize = 256;

/// Batches in flight at most (the simulation waits beyond: bounded memory,
/// about 2.6 MB at sim 3's 1.1 KB of messages a sample).
pub(crate) const IN_FLIGHT: usize = 8;

/// What the writer thread gives back: the writer and its first error.
pub(crate) type Written = (McapWriter, Result<(), delta_dyn::Error>);

/// Streams a run into an MCAP file on a writer thread of its own: the
/// run's thread serializes each sample's messages and hands them over in
/// batches, the writer thread writes (and compresses) them, so a logged
/// run takes about the longer of the two, not their sum
/// (`docs/PERFORMANCE.md`).
///
/// The file is written to a temporary file beside the requested path and
/// renamed over it by [`finish`](Sink::finish); dropped without it (or
/// [`abandon`](Self::abandon)ed), nothing appears at the path. A write
/// error on the writer thread stops the run at its next sample.
pub struct McapSink {
    pub(crate) encoder: Encoder,
    pub(crate) batch: Encoded,
    pub(crate) to_writer: Option<std::sync::mpsc::SyncSender<Encoded>>,
    /// Batches the writer has written, emptied, for reuse (their buffers
    /// keep their capacity: no allocation per batch).
    pub(crate) recycled: std::sync::mpsc::Receiver<Encoded>,
    pub(crate) worker: Option<std::thread::JoinHandle<Written>>,
    pub(crate) failed: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The writer, back from its thread.
    pub(crate) done: Option<McapWriter>,
    pub(crate) counts: BTreeMap<&'static str, u64>,
    /// The path the user gave (for messages).
    pub(crate) path: std::path::PathBuf,
}

impl McapSink {
    /// A log at `path` (written to a temporary file beside it) of a run as
    /// `options` describe it. The file and its first records are written
    /// before this returns, so a path that cannot be written is an error
    /// here.
    pub fn create(path: &std::path::Path, options: LogOptions) -> Result<Self, delta_dyn::Error> {
        Self::start(path, options).map_err(|e| e.at_output(path))
    }

    /// [`create`](Self::create) before its error names the log.
    pub(crate) fn start(
        path: &std::path::Path,
        options: LogOptions,
    ) -> Result<Self, delta_dyn::Error> {
        use std::sync::atomic::{AtomicBool, Ordering};
        let (mut writer, encoder) = McapWriter::create(path, options)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Encoded>(IN_FLIGHT);
        let (give_back, recycled) = std::sync::mpsc::channel::<Encoded>();
        let failed = std::sync::Arc::new(AtomicBool::new(false));
        let flag = failed.clone();
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                for mut batch in rx {
                    if let Err(e) = writer.write_all(&batch) {
                        flag.store(true, Ordering::Release);
                        return (writer, Err(e));
                    }
                    batch.clear();
                    // The run may be over and the receiver gone: then the
                    // buffer is simply dropped.
                    let _ = give_back.send(batch);
                }
                (writer, Ok(()))
            })
            .map_err(|e| delta_dyn::Error::Sink(format!("cannot start the log writer: {e}")))?;
        Ok(Self {
            encoder,
            batch: Encoded::default(),
            to_writer: Some(tx),
            recycled,
            worker: Some(worker),
            failed,
            done: None,
            counts: BTreeMap::new(),
            path: path.to_path_buf(),
        })
    }

    /// Sends what is batched, stops the writer thread and takes the writer
    /// back with its error, if any.
    pub(crate) fn join(&mut self) -> Result<(), delta_dyn::Error> {
        if let Some(tx) = self.to_writer.take() {
            if !self.batch.messages.is_empty() {
                // A closed channel means the writer stopped: its error is
                // returned below.
                let _ = tx.send(std::mem::take(&mut self.batch));
            }
        }
        let Some(worker) = self.worker.take() else {
            return match self.done {
                Some(_) => Ok(()),
                None => Err(writer_stopped()),
            };
        };
        match worker.join() {
            Ok((w, result)) => {
                self.counts = w.counts();
                self.done = Some(w);
                result
            }
            Err(_) => Err(writer_stopped()),
        }
    }

    /// The writer's error once it has stopped (joined for it).
    pub(crate) fn stopped_error(&mut self) -> delta_dyn::Error {
        self.join().err().unwrap_or_else(writer_stopped)
    }

    /// Messages written per topic, once the log is finished (empty
    /// before).
    pub fn counts(&self) -> BTreeMap<&'static str, u64> {
        self.counts.clone()
    }

    /// Completes the file and renames it over the requested path (the
    /// same as [`Sink::finish`], for an owned log).
    pub fn finish(mut self) -> Result<(), delta_dyn::Error> {
        Sink::finish(&mut self)
    }

    /// Removes the partial file (the requested path is left untouched).
    pub fn abandon(mut self) {
        let _ = self.join();
        if let Some(w) = self.done.take() {
            w.abandon();
        }
    }

    /// [`Sink::record`] before its error names the log.
    pub(crate) fn push_sample(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
        if self.failed.load(std::sync::atomic::Ordering::Acquire) {
            return Err(self.stopped_error());
        }
        let Some(tx) = &self.to_writer else {
            return Err(already_finished());
        };
        self.encoder.record(s, &mut self.batch)?;
        if self.batch.samples == BATCH {
            // A batch the writer is done with, or one as large as this one
            // (allocated once, not grown by doubling).
            let next = self.recycled.try_recv().unwrap_or_else(|_| Encoded {
                bytes: Vec::with_capacity(self.batch.bytes.len()),
                messages: Vec::with_capacity(self.batch.messages.len()),
                samples: 0,
            });
            let full = std::mem::replace(&mut self.batch, next);
            if tx.send(full).is_err() {
                return Err(self.stopped_error());
            }
        }
        Ok(())
    }

    /// [`Sink::finish`] before its error names the log.
    pub(crate) fn complete(&mut self) -> Result<(), delta_dyn::Error> {
        self.join()?;
        match self.done.as_mut() {
            Some(w) => w.finish(),
            None => Ok(()),
        }
    }
}

impl Sink for McapSink {
    /// Encodes a sample; an error (the writer's, the encoder's) names the
    /// log.
    fn record(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
        self.push_sample(s).map_err(|e| e.at_output(&self.path))
    }

    /// Waits for the writer thread, writes the summary section, flushes
    /// (so that an error of the last write is reported, not lost in a
    /// drop) and renames the file over the requested path; an error names
    /// the log. A second call does nothing.
    fn finish(&mut self) -> Result<(), delta_dyn::Error> {
        self.complete().map_err(|e| e.at_output(&self.path))
    }
}

impl Drop for McapSink {
    /// Stops the writer thread; the writer then drops its temporary file.
    fn drop(&mut self) {
        let _ = self.join();
    }
}
