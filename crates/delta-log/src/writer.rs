//! Writing the messages into the MCAP file (on the writer thread of
//! [`McapSink`](crate::sink::McapSink)), and the data section's CRC.

use crate::compression::LogCompression;
use crate::encoder::{Encoded, Encoder, PATH_POSES, Topic};
use crate::errors::{already_finished, mcap_err};
use crate::log_options::LogOptions;
use crate::messages::{self};
use crate::scene::Templates;
use crate::schemas::{DRIVE_TOPICS, TOPICS, schema};
use crate::seek_buf::SeekBuf;
use delta_files::AtomicFile;
use std::collections::{BTreeMap, VecDeque};
use std::io::{Seek, Write};

/// Writes the messages of a run into an MCAP file, on the thread of
/// [`McapSink`]'s writer: the file, its channels and the message counts.
pub(crate) struct McapWriter {
    /// `None` once the log is finished.
    pub(crate) writer: Option<Mcap>,
    pub(crate) file: AtomicFile,
    /// The channels of [`TOPICS`], in their order.
    pub(crate) channels: Channels<{ TOPICS.len() }>,
}

impl McapWriter {
    /// The file with its header, schemas, channels and metadata written,
    /// and the encoder of its messages.
    // Long on purpose: the file's header, schemas, channels and metadata in
    // the order the MCAP file holds them.
    pub(crate) fn create(
        path: &std::path::Path,
        options: LogOptions,
    ) -> Result<(Self, Encoder), delta_dyn::Error> {
        let LogOptions {
            robot,
            dt_s,
            log_rate_hz,
            metadata,
            compression,
            drive,
        } = options;
        let file = AtomicFile::create_seekable(path)?;
        let out = SeekBuf::new(file.handle()?).map_err(mcap_err)?;
        let mut writer = mcap_writer(out, compression)?;
        let wanted = |topic: &str| drive || !DRIVE_TOPICS.contains(&topic);
        let channels = Channels::add(&mut writer, &TOPICS, crate::cdr::schema_text, wanted)?;
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata,
            })
            .map_err(mcap_err)?;
        let steps_per = |hz: f64| ((1.0 / (hz * dt_s)).round() as usize).max(1);
        let every = log_rate_hz.map_or(1, steps_per);
        let encoder = Encoder {
            templates: Templates::new(&robot)?,
            robot,
            every,
            drive,
            scene_every: every.max(steps_per(50.0)),
            path_every: steps_per(5.0).max(every),
            seen: 0,
            last_payload: None,
            last_controller: None,
            path_ref: VecDeque::with_capacity(PATH_POSES + 1),
            path_act: VecDeque::with_capacity(PATH_POSES + 1),
        };
        let writer = Self {
            writer: Some(writer),
            file,
            channels,
        };
        Ok((writer, encoder))
    }

    /// Messages written per topic.
    pub(crate) fn counts(&self) -> BTreeMap<&'static str, u64> {
        self.channels.counts(&TOPICS)
    }

    /// Writes the messages of `batch`.
    pub(crate) fn write_all(&mut self, batch: &Encoded) -> Result<(), delta_dyn::Error> {
        let mut start = 0;
        for &(topic, t, end) in &batch.messages {
            self.write(topic, t, &batch.bytes[start..end])?;
            start = end;
        }
        Ok(())
    }

    /// Writes `data` as a message on `topic` at log time `t`.
    pub(crate) fn write(
        &mut self,
        topic: Topic,
        t: f64,
        data: &[u8],
    ) -> Result<(), delta_dyn::Error> {
        let w = self.writer.as_mut().ok_or_else(already_finished)?;
        self.channels.write(w, topic as usize, t, data)
    }

    /// Writes the summary section, flushes (so that an error of the last
    /// write is reported, not lost in a drop) and renames the file over the
    /// requested path. A second call does nothing.
    pub(crate) fn finish(&mut self) -> Result<(), delta_dyn::Error> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        w.finish().map_err(mcap_err)?;
        let mut out = w.into_inner();
        fill_data_section_crc(&mut out).map_err(mcap_err)?;
        out.flush().map_err(mcap_err)?;
        self.file.commit()
    }

    /// Removes the partial file (the requested path is left untouched).
    pub(crate) fn abandon(self) {
        drop(self.writer);
        self.file.discard();
    }
}

/// The `mcap` writer of a log's file.
pub(crate) type Mcap = mcap::Writer<SeekBuf<std::fs::File>>;

/// A log's channels: each topic's channel id, in the order of its topic
/// list, the next message's sequence number and the messages written per
/// topic. Shared by the Delta's log and the joints log
/// ([`crate::joints_log`]).
pub(crate) struct Channels<const N: usize> {
    /// `None` for a topic not registered.
    ids: [Option<u16>; N],
    seq: u32,
    counts: [u64; N],
}

impl<const N: usize> Channels<N> {
    /// A schema (once per name) and a channel for each of `topics` (topic,
    /// schema name) that is `wanted`: `ros2msg` / `cdr` where
    /// `definition(topic)` gives a ROS 2 message definition, the JSON
    /// schema of its name ([`schema`]) and `json` otherwise.
    pub(crate) fn add(
        writer: &mut Mcap,
        topics: &[(&str, &str); N],
        definition: impl Fn(&str) -> Option<String>,
        wanted: impl Fn(&str) -> bool,
    ) -> Result<Self, delta_dyn::Error> {
        let mut schemas = BTreeMap::new();
        let mut ids = [None; N];
        for (k, &(topic, name)) in topics.iter().enumerate() {
            if !wanted(topic) {
                continue;
            }
            let (schema_encoding, data, encoding) = match definition(topic) {
                Some(text) => ("ros2msg", text.into_bytes(), "cdr"),
                None => (
                    "jsonschema",
                    serde_json::to_vec(&schema(name)).map_err(mcap_err)?,
                    "json",
                ),
            };
            let id = match schemas.get(name) {
                Some(&id) => id,
                None => {
                    let id = writer
                        .add_schema(name, schema_encoding, &data)
                        .map_err(mcap_err)?;
                    schemas.insert(name, id);
                    id
                }
            };
            ids[k] = Some(
                writer
                    .add_channel(id, topic, encoding, &BTreeMap::new())
                    .map_err(mcap_err)?,
            );
        }
        Ok(Self {
            ids,
            seq: 0,
            counts: [0; N],
        })
    }

    /// Writes `data` as a message on topic number `topic` at log time `t`
    /// (s); a topic not registered is an error.
    pub(crate) fn write(
        &mut self,
        writer: &mut Mcap,
        topic: usize,
        t: f64,
        data: &[u8],
    ) -> Result<(), delta_dyn::Error> {
        let ns = messages::nanos(t);
        let channel_id = self.ids[topic].ok_or_else(|| {
            delta_dyn::Error::Sink(format!("the log has no channel number {topic}"))
        })?;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.seq,
            log_time: ns,
            publish_time: ns,
        };
        self.seq = self.seq.wrapping_add(1);
        writer
            .write_to_known_channel(&header, data)
            .map_err(mcap_err)?;
        self.counts[topic] += 1;
        Ok(())
    }

    /// Messages written per topic of `topics` (the list they were added
    /// with).
    pub(crate) fn counts(&self, topics: &[(&'static str, &str); N]) -> BTreeMap<&'static str, u64> {
        topics
            .iter()
            .zip(self.ids.iter().zip(self.counts))
            .filter(|(_, (id, _))| id.is_some())
            .map(|(t, (_, n))| (t.0, n))
            .collect()
    }
}

/// The `mcap` writer of a log's file, as every log of the project writes
/// it: the chunks compressed as asked, the CRCs left to [`SeekBuf`].
pub(crate) fn mcap_writer(
    out: SeekBuf<std::fs::File>,
    compression: LogCompression,
) -> Result<Mcap, delta_dyn::Error> {
    mcap::WriteOptions::new()
        .compression(match compression {
            LogCompression::None => None,
            LogCompression::Lz4 => Some(mcap::Compression::Lz4),
            LogCompression::Zstd => Some(mcap::Compression::Zstd),
        })
        // Level 1 (zstd) on the writer thread, not the crate's default
        // (level 3 on a pool of compression threads): as fast, a
        // smaller file, and no extra threads per log for sweeps that
        // log every run.
        .compression_level(1)
        .compression_threads(0)
        // The CRCs are `SeekBuf`'s: the crate's hash each piece it
        // writes, seven a message record, where `SeekBuf` hashes large
        // buffers in one pass. The data section's CRC,
        // filled in by `finish`, covers every chunk's bytes (`inspect`
        // checks it: a flipped byte is found); the chunks' own are 0,
        // the MCAP specification's "not computed". (The crate's data
        // section CRC is wrong without its chunk CRCs: 0.26 adds the
        // chunks to it through their hashers.)
        .calculate_chunk_crcs(false)
        .calculate_data_section_crc(false)
        .profile("")
        .create(out)
        .map_err(mcap_err)
}

/// Writes the CRC-32 of the data section into its data end record, from
/// the finished log still held in `out` ([`crate::mcap_tail`]: the footer
/// says where the summary starts, and the data end record ends there).
/// The summary's CRC, which starts after it, does not change. Left 0
/// ("not computed") if any of it is no longer held or the stream's CRC is
/// not known, which the `mcap` writer's appends and seeks within a chunk
/// never cause (the integrity tests of `inspect` fail if they did).
pub(crate) fn fill_data_section_crc<W: Write + Seek>(out: &mut SeekBuf<W>) -> std::io::Result<()> {
    use crate::mcap_tail::{DATA_END_HEAD, DATA_END_LEN, FOOTER_LEN, data_end, footer_at};
    let len = out.stream_position()?;
    let Some(at) = footer_at(len) else {
        return Ok(());
    };
    let Some(footer) = out.held(at, FOOTER_LEN) else {
        return Ok(());
    };
    let end = data_end(at, crate::mcap_tail::summary_start(footer));
    let Some(data_end_at) = end.checked_sub(DATA_END_LEN as u64) else {
        return Ok(());
    };
    if out.held(data_end_at, DATA_END_HEAD.len()) != Some(&DATA_END_HEAD[..]) {
        return Ok(());
    }
    if let Some(crc) = out.crc_of_prefix(data_end_at) {
        out.patch_held(data_end_at + DATA_END_HEAD.len() as u64, &crc.to_le_bytes())?;
    }
    Ok(())
}
