//! Reading logs back.

use crate::mcap_tail::{
    self, DATA_END_HEAD, DATA_END_LEN, FOOTER_LEN, MAGIC, OP_FOOTER, data_end, footer_at,
    summary_crc,
};
use delta_dyn::Error;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

/// What `inspect` reports.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Inspection {
    /// Per topic: schema name and message count.
    pub channels: BTreeMap<String, (String, u64)>,
    /// First log time, s.
    pub start_s: f64,
    /// Last log time, s.
    pub end_s: f64,
    /// Every metadata record's entries, as `record.key`.
    pub metadata: BTreeMap<String, String>,
    /// RMSE of `q_ref − q` per joint recomputed from `/joint_state`, rad
    /// (none when the log has no such messages of this tool's schema).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rmse_joint_rad: Option<[f64; 3]>,
    /// RMSE of `x_ref − x` per axis recomputed from `/tcp`, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rmse_position_m: Option<[f64; 3]>,
    /// `/joint_state` messages.
    pub samples: u64,
}

/// The run description stored in a log's `run` metadata record: running
/// it again replays the logged run bit for bit.
pub fn spec_from_log(file: &Path) -> Result<delta_dyn::sim::RunSpec, Error> {
    let name = file.display().to_string();
    let ins = inspect(file)?;
    let key = format!("run.{}", crate::metadata::SPEC_KEY);
    let json = ins.metadata.get(&key).ok_or_else(|| Error::Parse {
        path: name.clone(),
        message: "the log has no run description (`run` metadata `spec`); it was written by an older version or another program".into(),
    })?;
    delta_dyn::sim::RunSpec::from_json_str(json).map_err(|e| match e {
        Error::Parse { message, .. } => Error::Parse {
            path: name,
            message: format!("run description: {message}"),
        },
        other => other,
    })
}

/// Reads an MCAP log back: channels, counts, time range, metadata and the
/// metrics recomputed from the logged messages.
pub fn inspect(file: &Path) -> Result<Inspection, Error> {
    check_before_reading(file)?;
    let bytes = delta_dyn::input::read_bounded(file, MAX_LOG_BYTES)?;
    inspect_bytes(&file.display().to_string(), &bytes)
}

/// What can be known of `file` without reading it whole: that it starts
/// and ends with MCAP's magic (16 bytes read: a file of gigabytes that is
/// not a log is refused at once, not read), and that holding it takes no
/// more memory than the system has available (refused with the estimate).
fn check_before_reading(file: &Path) -> Result<(), Error> {
    use std::io::{Seek, SeekFrom};
    let name = file.display().to_string();
    let io = |source| Error::Io {
        path: name.clone(),
        source,
    };
    let mut f = std::fs::File::open(file).map_err(io)?;
    let m = f.metadata().map_err(io)?;
    if !m.is_file() {
        // A FIFO or a device: read as it comes (bounded by the reader).
        return Ok(());
    }
    let not = |message: &str| Error::Parse {
        path: name.clone(),
        message: format!("not an MCAP file ({message})"),
    };
    let len = m.len();
    if len < 2 * MAGIC.len() as u64 {
        return Err(not("too short"));
    }
    let mut head = [0u8; 8];
    f.read_exact(&mut head).map_err(io)?;
    f.seek(SeekFrom::End(-(MAGIC.len() as i64))).map_err(io)?;
    let mut tail = [0u8; 8];
    f.read_exact(&mut tail).map_err(io)?;
    if head[..] != MAGIC[..] {
        return Err(not("no MCAP magic at its start"));
    }
    if tail[..] != MAGIC[..] {
        return Err(not(
            "no MCAP magic at its end: cut short, or still being written",
        ));
    }
    if let Some(free) = delta_files::available_memory()
        && len > free
    {
        return Err(Error::Io {
            path: name.clone(),
            source: std::io::Error::new(
                std::io::ErrorKind::OutOfMemory,
                format!(
                    "reading this log takes about {} of memory, and {} is available",
                    delta_files::space::human(len),
                    delta_files::space::human(free)
                ),
            ),
        });
    }
    Ok(())
}

/// As [`inspect`], for a log in memory named `name` in messages.
// Long on purpose: the log's checks in the order a reader meets them
// (magic, footer, summary, CRC, records), each refusing a damaged log.
pub fn inspect_bytes(name: &str, bytes: &[u8]) -> Result<Inspection, Error> {
    let name = name.to_string();
    // What the checks before `mcap` reads anything find.
    let damaged = |message: String| Error::Parse {
        path: name.clone(),
        message,
    };
    check_integrity(bytes).map_err(damaged)?;
    let bad = |e: mcap::McapError| damaged(format!("not a valid MCAP file: {e}"));
    let summary = mcap::Summary::read(bytes).map_err(bad)?;
    let mut channels = BTreeMap::new();
    let (mut start, mut end) = (u64::MAX, 0u64);
    let (mut se_q, mut se_x, mut nq, mut nx) = ([0.0f64; 3], [0.0f64; 3], 0u64, 0u64);
    let stream =
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::ValidateChunkCrcs.into())
            .map_err(bad)?;
    for m in stream {
        let m = m.map_err(bad)?;
        start = start.min(m.log_time);
        end = end.max(m.log_time);
        let schema = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        channels
            .entry(m.channel.topic.clone())
            .or_insert((schema, 0))
            .1 += 1;
        let get = |v: &serde_json::Value, k: &str| -> Option<[f64; 3]> {
            let a = v.get(k)?.as_array()?;
            Some([
                a.first()?.as_f64()?,
                a.get(1)?.as_f64()?,
                a.get(2)?.as_f64()?,
            ])
        };
        // Only this tool's messages count (another tool's /joint_state is
        // listed, not decoded).
        // A joints log's sequences (`crate::joints_log`) are listed too.
        let ours = m.channel.schema.as_ref().is_some_and(|s| {
            crate::schemas::TOPICS.contains(&(m.channel.topic.as_str(), s.name.as_str()))
        }) || m.channel.message_encoding == "json";
        if ours && (m.channel.topic == "/joint_state" || m.channel.topic == "/tcp") {
            let joints = m.channel.topic == "/joint_state";
            // Logs before 0.1's CDR channels hold JSON.
            let (x, r) = if m.channel.message_encoding == "cdr" {
                (crate::cdr::vec3(&m.data, 0), crate::cdr::vec3(&m.data, 1))
            } else {
                let v: serde_json::Value =
                    serde_json::from_slice(&m.data).map_err(|e| Error::Parse {
                        path: name.clone(),
                        message: format!("bad JSON on {}: {e}", m.channel.topic),
                    })?;
                let (a, b) = if joints {
                    ("q", "q_ref")
                } else {
                    ("x", "x_ref")
                };
                (get(&v, a), get(&v, b))
            };
            if let (Some(x), Some(r)) = (x, r) {
                let se = if joints {
                    nq += 1;
                    &mut se_q
                } else {
                    nx += 1;
                    &mut se_x
                };
                for i in 0..3 {
                    se[i] += (r[i] - x[i]).powi(2);
                }
            }
        }
    }
    let mut metadata = BTreeMap::new();
    if let Some(sm) = &summary {
        let mut names = std::collections::BTreeSet::new();
        for idx in &sm.metadata_indexes {
            check_metadata_index(bytes, idx).map_err(damaged)?;
            let m = mcap::read::metadata(bytes, idx).map_err(bad)?;
            // Two records of one name: which one holds the run would be a
            // guess (this tool writes each once).
            if !names.insert(m.name.clone()) {
                return Err(damaged(format!(
                    "two metadata records are named {:?}: which one describes the log is ambiguous",
                    m.name
                )));
            }
            for (k, v) in m.metadata {
                metadata.insert(format!("{}.{k}", m.name), v);
            }
        }
    }
    let out = Inspection {
        channels,
        start_s: if start == u64::MAX {
            0.0
        } else {
            start as f64 * 1e-9
        },
        end_s: end as f64 * 1e-9,
        metadata,
        rmse_joint_rad: rmse(se_q, nq),
        rmse_position_m: rmse(se_x, nx),
        samples: nq,
    };
    Ok(out)
}

/// RMSE of `n` squared errors summed in `se`: none without samples, or
/// when they do not give a number.
fn rmse(se: [f64; 3], n: u64) -> Option<[f64; 3]> {
    let r = se.map(|s| (s / n as f64).sqrt());
    (n > 0 && r.iter().all(|x| x.is_finite())).then_some(r)
}

/// The largest log `inspect` reads (it holds the file in memory): 4 GiB.
pub const MAX_LOG_BYTES: u64 = 4 << 30;
/// The largest chunk it decompresses: 64 MiB (this tool writes chunks of
/// under 1 MiB; a larger declared size is a damaged or crafted file).
const MAX_CHUNK_BYTES: u64 = 64 << 20;

/// The checks `mcap`'s readers leave out: the magic at both ends (a
/// truncated log said only "bad magic number"), the data section's and
/// the summary's CRCs (a flipped byte anywhere is found), and the declared
/// size of every chunk before anything is decompressed.
fn check_integrity(b: &[u8]) -> Result<(), String> {
    if b.len() < 8 || &b[..8] != MAGIC {
        return Err("not an MCAP file (it does not start with the MCAP magic)".into());
    }
    let f = match footer_at(b.len() as u64).map(|f| f as usize) {
        Some(f) if f >= 8 && &b[b.len() - 8..] == MAGIC && b[f] == OP_FOOTER => f,
        _ => {
            return Err(format!(
                "the log is truncated or damaged at its end ({} bytes, no MCAP footer): a run killed while writing leaves such a file",
                b.len()
            ));
        }
    };
    let footer = &b[f..f + FOOTER_LEN];
    let summary_start = mcap_tail::summary_start(footer) as usize;
    let summary_crc = summary_crc(footer);
    if summary_start > f {
        return Err("damaged MCAP footer (summary past the end)".into());
    }
    if summary_start != 0 && summary_crc != 0 {
        let got = crc32fast::hash(&b[summary_start..f + 25]);
        if got != summary_crc {
            return Err(format!(
                "damaged log: the summary's CRC is {got:08x}, the footer says {summary_crc:08x}"
            ));
        }
    }
    // The data end record just before the summary (or the footer).
    let end = data_end(f as u64, summary_start as u64) as usize;
    if end < 8 + DATA_END_LEN || b[end - DATA_END_LEN] != DATA_END_HEAD[0] {
        return Err("damaged log: no data end record before the summary".into());
    }
    let data_crc = u32::from_le_bytes(b[end - 4..end].try_into().unwrap_or([0; 4]));
    if data_crc != 0 {
        let got = crc32fast::hash(&b[..end - DATA_END_LEN]);
        if got != data_crc {
            return Err(format!(
                "damaged log: the data section's CRC is {got:08x}, the log says {data_crc:08x}"
            ));
        }
    }
    // Every declared length, before anything is read or decompressed.
    check_lengths(b, summary_start)?;
    Ok(())
}

/// Checks every length prefix of every record (strings, byte arrays,
/// maps; inside uncompressed or zstd chunks too) against the bytes the
/// record has, before `mcap` reads any: its reader reserves a field's
/// declared length before reading it, so a 4-byte length in a crafted
/// file would otherwise ask for gigabytes. `mcap` reads the file twice,
/// from the start and from where the footer says the summary starts (0:
/// none), so both walks are checked: a summary start inside a record
/// (found by the inspect fuzz target: a message's bytes read as a schema
/// of 1.9 GB) is read at another alignment than the first walk's.
fn check_lengths(b: &[u8], summary_start: usize) -> Result<(), String> {
    records(&b[8..b.len() - 8], true)?;
    if summary_start != 0 {
        records(&b[summary_start..b.len() - 8], true)?;
    }
    Ok(())
}

/// Checks what a metadata index points at as the file's records are
/// checked: `mcap::read::metadata` reads the record at the index's offset
/// and length, a third place it reads from, adding the two unchecked (a
/// crafted index would overflow, or be read at an alignment neither walk
/// of [`check_lengths`] saw).
fn check_metadata_index(b: &[u8], idx: &mcap::records::MetadataIndex) -> Result<(), String> {
    let end = idx
        .offset
        .checked_add(idx.length)
        .filter(|&e| e <= b.len() as u64)
        .ok_or("damaged log: a metadata index points past the end of the file")?;
    records(&b[idx.offset as usize..end as usize], true)
}

/// A bounded reader over one record's body.
struct Body<'a> {
    b: &'a [u8],
    what: u8,
}

impl<'a> Body<'a> {
    fn err(&self, field: &str) -> String {
        format!(
            "damaged log: a record (opcode 0x{:02x}) declares a {field} longer than the record",
            self.what
        )
    }
    fn take(&mut self, n: u64, field: &str) -> Result<&'a [u8], String> {
        if n > self.b.len() as u64 {
            return Err(self.err(field));
        }
        let (h, t) = self.b.split_at(n as usize);
        self.b = t;
        Ok(h)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let h = self.take(4, "field")?;
        Ok(u32::from_le_bytes(h.try_into().unwrap_or([0; 4])))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let h = self.take(8, "field")?;
        Ok(u64::from_le_bytes(h.try_into().unwrap_or([0; 8])))
    }
    fn skip(&mut self, n: u64) -> Result<(), String> {
        self.take(n, "field").map(drop)
    }
    /// A u32-length-prefixed string or byte array.
    fn string(&mut self) -> Result<&'a [u8], String> {
        let n = self.u32()?;
        self.take(u64::from(n), "string")
    }
    /// A u32-byte-length map of string to string.
    fn string_map(&mut self) -> Result<(), String> {
        let n = self.u32()?;
        let mut m = Body {
            b: self.take(u64::from(n), "map")?,
            what: self.what,
        };
        while !m.b.is_empty() {
            m.string()?;
            m.string()?;
        }
        Ok(())
    }
    /// A u32-byte-length array or map of fixed-size entries.
    fn fixed(&mut self) -> Result<(), String> {
        let n = self.u32()?;
        self.skip(u64::from(n))
    }
}

// Long on purpose: one pass over the records, one arm a record kind,

// each bounded against a hostile log.
fn records(mut b: &[u8], top: bool) -> Result<(), String> {
    while !b.is_empty() {
        if b.len() < 9 {
            return Err("damaged log: a record is cut short".into());
        }
        let op = b[0];
        let len = u64::from_le_bytes(b[1..9].try_into().unwrap_or([0; 8]));
        if len > (b.len() - 9) as u64 {
            return Err(format!(
                "damaged log: a record (opcode 0x{op:02x}) declares {len} bytes, more than the file has"
            ));
        }
        let mut r = Body {
            b: &b[9..9 + len as usize],
            what: op,
        };
        b = &b[9 + len as usize..];
        match op {
            0x01 => {
                r.string()?;
                r.string()?;
            }
            0x03 => {
                r.skip(2)?;
                r.string()?;
                r.string()?;
                r.string()?;
            }
            0x04 => {
                r.skip(4)?;
                r.string()?;
                r.string()?;
                r.string_map()?;
            }
            // The MCAP specification puts only schemas, channels and
            // messages in a chunk; `mcap` would still parse a chunk found
            // there, reserving its compression name's declared length
            // (found by the inspect fuzz target: 1.9 GB from a 27 KB file).
            0x06 if !top => {
                return Err(
                    "damaged log: a chunk holds another chunk (a chunk holds schemas, channels and messages only)"
                        .into(),
                );
            }
            0x06 => {
                r.skip(16)?;
                let size = r.u64()?;
                r.skip(4)?;
                let compression = r.string()?.to_vec();
                let n = r.u64()?;
                let data = r.take(n, "chunk")?;
                if size > MAX_CHUNK_BYTES {
                    return Err(format!(
                        "damaged log: a chunk declares {} MiB uncompressed (this tool reads at most {} MiB per chunk)",
                        size >> 20,
                        MAX_CHUNK_BYTES >> 20
                    ));
                }
                let inner = match compression.as_slice() {
                    b"" => std::borrow::Cow::Borrowed(data),
                    b"zstd" => std::borrow::Cow::Owned(
                        zstd::bulk::decompress(data, size as usize).map_err(|e| {
                            format!("damaged log: a chunk does not decompress: {e}")
                        })?,
                    ),
                    b"lz4" => {
                        // At most the declared size (and one byte more, to
                        // see a chunk that lies about it).
                        let mut out = Vec::with_capacity(size as usize);
                        lz4::Decoder::new(data)
                            .and_then(|d| d.take(size + 1).read_to_end(&mut out))
                            .map_err(|e| {
                                format!("damaged log: a chunk does not decompress: {e}")
                            })?;
                        if out.len() as u64 != size {
                            return Err(format!(
                                "damaged log: a chunk decompresses to {} bytes, not the {size} it declares",
                                out.len()
                            ));
                        }
                        std::borrow::Cow::Owned(out)
                    }
                    other => {
                        return Err(format!(
                            "a chunk is compressed with `{}`: inspect reads lz4, zstd and uncompressed chunks",
                            String::from_utf8_lossy(other)
                        ));
                    }
                };
                records(&inner, false)?;
            }
            0x07 => {
                r.skip(2)?;
                r.fixed()?;
            }
            0x08 => {
                r.skip(32)?;
                r.fixed()?;
                r.skip(8)?;
                r.string()?;
            }
            0x09 => {
                r.skip(16)?;
                r.string()?;
                r.string()?;
                let n = r.u64()?;
                r.skip(n)?;
            }
            0x0a => {
                r.skip(40)?;
                r.string()?;
                r.string()?;
            }
            0x0b => {
                r.skip(8 + 2 + 4 * 4 + 16)?;
                r.fixed()?;
            }
            0x0c => {
                r.string()?;
                r.string_map()?;
            }
            0x0d => {
                r.skip(16)?;
                r.string()?;
            }
            // Messages (payload is the rest), footer, summary offsets,
            // data end, and records of later versions: fixed fields or none.
            _ => {}
        }
    }
    Ok(())
}
