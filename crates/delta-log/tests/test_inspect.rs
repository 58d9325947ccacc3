//! `inspect` on damaged, truncated, crafted and foreign files: a flipped
//! byte anywhere is found, a truncated log says so, a chunk declaring
//! gigabytes is refused before anything is allocated, another tool's
//! `/joint_state` is listed but gives no metrics.
use delta_dyn::sim::{Cancel, Preset, RunSpec};
use delta_log::{LogCompression, LogOptions, McapSink, inspect, run_metadata};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("delta-log-inspect-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn a_log(path: &std::path::Path, compression: LogCompression) -> Vec<u8> {
    let spec = RunSpec {
        duration_s: 0.2,
        ..RunSpec::preset(Preset::Sim1)
    };
    let run = spec.clone().validate().unwrap();
    let options = LogOptions {
        metadata: run_metadata(&spec, "test"),
        compression,
        ..LogOptions::for_run(&run)
    };
    let mut sink = McapSink::create(path, options).unwrap();
    run.run(&mut sink, &Cancel::new()).unwrap();
    sink.finish().unwrap();
    std::fs::read(path).unwrap()
}

/// Where the footer record starts: 29 bytes (opcode, length, summary
/// start, summary offset start, summary CRC) before the closing magic.
fn footer(b: &[u8]) -> usize {
    b.len() - 8 - 29
}

/// The footer's summary start (0: no summary).
fn summary_start(b: &[u8]) -> usize {
    let f = footer(b);
    u64::from_le_bytes(b[f + 9..f + 17].try_into().unwrap()) as usize
}

/// A crafted file skips the data section's CRC (0 = not computed): it is
/// the last field of the data end record, just before the summary (or the
/// footer).
fn skip_data_crc(b: &mut [u8]) {
    let end = match summary_start(b) {
        0 => footer(b),
        s => s,
    };
    b[end - 4..end].copy_from_slice(&0u32.to_le_bytes());
}

/// A crafted file skips the summary's CRC, the footer's last field.
fn skip_summary_crc(b: &mut [u8]) {
    let f = footer(b);
    b[f + 25..f + 29].copy_from_slice(&0u32.to_le_bytes());
}

/// `b` written to `dir/name` and inspected: the error it must give.
fn refusal(dir: &std::path::Path, name: &str, b: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, b).unwrap();
    inspect(&p).unwrap_err().to_string()
}

#[test]
fn every_flipped_byte_and_a_truncation_are_found() {
    for (c, name) in LogCompression::ALL {
        flips_and_truncations(c, name);
    }
}

fn flips_and_truncations(c: LogCompression, name: &str) {
    let d = dir(&format!("flip-{name}"));
    let good = a_log(&d.join("good.mcap"), c);
    let ins = inspect(&d.join("good.mcap")).unwrap();
    assert!(ins.rmse_joint_rad.is_some() && ins.samples == 200);
    let m = d.join("m.mcap");
    // Every 61st byte (about 1,000 positions over the file), one bit each.
    for i in (0..good.len()).step_by(61) {
        let mut b = good.clone();
        b[i] ^= 1 << (i % 8);
        std::fs::write(&m, &b).unwrap();
        let r = inspect(&m);
        assert!(
            r.is_err(),
            "{name}: a flip at byte {i} of {} went unnoticed",
            good.len()
        );
    }
    for cut in [0, 7, 100, good.len() / 2, good.len() - 1] {
        std::fs::write(&m, &good[..cut]).unwrap();
        let e = inspect(&m).unwrap_err().to_string();
        assert!(
            e.contains("truncated") || e.contains("not an MCAP file"),
            "{name} {cut}: {e}"
        );
    }
}

#[test]
fn a_chunk_declaring_gigabytes_is_refused_before_decompressing() {
    for (c, name) in LogCompression::ALL {
        crafted(c, name);
    }
}

fn crafted(c: LogCompression, name: &str) {
    let d = dir(&format!("crafted-{name}"));
    let mut b = a_log(&d.join("good.mcap"), c);
    // The first chunk record (opcode 0x06) after the header: its
    // uncompressed_size is at +1 (opcode) +8 (length) +16 (times).
    let mut i = 8;
    loop {
        let op = b[i];
        let len = u64::from_le_bytes(b[i + 1..i + 9].try_into().unwrap()) as usize;
        if op == 0x06 {
            break;
        }
        i += 9 + len;
    }
    b[i + 25..i + 33].copy_from_slice(&(4u64 << 30).to_le_bytes());
    skip_data_crc(&mut b);
    let e = refusal(&d, "crafted.mcap", &b);
    assert!(e.contains("MiB"), "{name}: {e}");
}

#[test]
fn a_chunk_inside_a_chunk_is_refused_before_mcap_reads_it() {
    let d = dir("nested");
    let mut b = a_log(&d.join("good.mcap"), LogCompression::None);
    // A chunk (opcode 0x06) whose only record is a chunk declaring a
    // compression name of 1.8 GiB in 32 bytes: `mcap` reserves the
    // declared length of a nested chunk's string before reading it.
    let mut nested = vec![0x06];
    nested.extend_from_slice(&32u64.to_le_bytes());
    nested.extend_from_slice(&[0; 28]);
    nested.extend_from_slice(&0x7000_0000u32.to_le_bytes());
    let mut outer = vec![0x06];
    outer.extend_from_slice(&((16 + 8 + 4 + 4 + 8 + nested.len()) as u64).to_le_bytes());
    outer.extend_from_slice(&[0; 16]);
    outer.extend_from_slice(&(nested.len() as u64).to_le_bytes());
    outer.extend_from_slice(&[0; 4 + 4]);
    outer.extend_from_slice(&(nested.len() as u64).to_le_bytes());
    outer.extend_from_slice(&nested);
    // Right after the header record; the footer's offsets follow, and the
    // crafted file skips the CRCs (0 = not computed).
    let header_len = u64::from_le_bytes(b[9..17].try_into().unwrap()) as usize;
    let at = 8 + 9 + header_len;
    b.splice(at..at, outer.iter().copied());
    let f = footer(&b);
    for field in [f + 9, f + 17] {
        let v = u64::from_le_bytes(b[field..field + 8].try_into().unwrap());
        if v != 0 {
            b[field..field + 8].copy_from_slice(&(v + outer.len() as u64).to_le_bytes());
        }
    }
    skip_summary_crc(&mut b);
    skip_data_crc(&mut b);
    let e = refusal(&d, "nested.mcap", &b);
    assert!(e.contains("a chunk holds another chunk"), "{e}");
}

#[test]
fn a_summary_start_inside_a_record_is_checked_where_mcap_reads_it() {
    // `mcap` reads the summary from the footer's summary start: pointed
    // into a message's bytes, they are read as records the walk from the
    // start of the file saw as one message (the inspect fuzz target found
    // a schema name of 1.9 GB read so).
    let d = dir("summary-start");
    let p = d.join("summary.mcap");
    let mut fake = vec![0x0f];
    fake.extend_from_slice(&4u64.to_le_bytes());
    fake.extend_from_slice(&[0; 4]);
    // A schema record (opcode 0x03) of 6 bytes whose name declares 1.8 GiB.
    fake.push(0x03);
    fake.extend_from_slice(&6u64.to_le_bytes());
    fake.extend_from_slice(&[0; 2]);
    fake.extend_from_slice(&0x7000_0000u32.to_le_bytes());
    {
        let f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .use_chunks(false)
            .create(f)
            .unwrap();
        let ch = w
            .add_channel(0, "/bytes", "application/octet-stream", &BTreeMap::new())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            },
            &fake,
        )
        .unwrap();
        w.finish().unwrap();
    }
    let mut b = std::fs::read(&p).unwrap();
    assert!(inspect(&p).is_ok(), "the log as written is valid");
    let at = b
        .windows(fake.len())
        .position(|w| w == fake.as_slice())
        .unwrap();
    // The summary "starts" at the fake schema record (the data end record
    // just before it is the message's first 13 bytes); the crafted footer
    // skips the summary's CRC.
    let f = footer(&b);
    b[f + 9..f + 17].copy_from_slice(&((at + 13) as u64).to_le_bytes());
    b[f + 17..f + 25].copy_from_slice(&0u64.to_le_bytes());
    skip_summary_crc(&mut b);
    let e = refusal(&d, "summary.mcap", &b);
    assert!(
        e.contains("opcode 0x03") && e.contains("longer than the record"),
        "{e}"
    );
}

#[test]
fn a_metadata_index_is_checked_before_mcap_reads_what_it_points_at() {
    // `mcap::read::metadata` reads at the index's offset + length, added
    // unchecked: an offset near 2^64 overflowed (a panic), one inside a
    // message was read at an alignment no check had seen.
    let d = dir("metadata-index");
    let good = a_log(&d.join("good.mcap"), LogCompression::None);
    // The first metadata index record (opcode 0x0d) of the summary.
    let mut i = summary_start(&good);
    while good[i] != 0x0d {
        i += 9 + u64::from_le_bytes(good[i + 1..i + 9].try_into().unwrap()) as usize;
    }
    for (offset, needle) in [
        (u64::MAX - 4, "points past the end"),
        // Inside the header record's library string: read as a record
        // there, its bytes declare more than the index's length holds.
        (8 + 9 + 4 + 2, "damaged log"),
    ] {
        let mut b = good.clone();
        b[i + 9..i + 17].copy_from_slice(&offset.to_le_bytes());
        skip_summary_crc(&mut b);
        let e = refusal(&d, "index.mcap", &b);
        assert!(e.contains(needle), "{offset}: {e}");
    }
}

#[test]
fn another_tools_joint_state_gives_no_metrics() {
    let d = dir("foreign");
    let p = d.join("foreign.mcap");
    {
        let f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::Writer::new(f).unwrap();
        let schema = w
            .add_schema(
                "sensor_msgs/msg/JointState",
                "ros2msg",
                b"float64[] position",
            )
            .unwrap();
        let ch = w
            .add_channel(schema, "/joint_state", "cdr", &BTreeMap::new())
            .unwrap();
        for k in 0..10u64 {
            let data = [0xffu8; 64];
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: k as u32,
                    log_time: k * 1_000_000,
                    publish_time: k * 1_000_000,
                },
                &data,
            )
            .unwrap();
        }
        w.finish().unwrap();
    }
    let ins = inspect(&p).unwrap();
    assert_eq!(ins.channels["/joint_state"].1, 10);
    assert_eq!(ins.rmse_joint_rad, None);
    assert_eq!(ins.rmse_position_m, None);
    let json = serde_json::to_string(&ins).unwrap();
    assert!(!json.contains("null") && !json.contains("inf"), "{json}");
}

#[test]
fn every_compression_holds_the_same_messages() {
    let d = dir("compressions");
    let runs: Vec<_> = LogCompression::ALL
        .iter()
        .map(|&(c, name)| {
            let p = d.join(format!("{name}.mcap"));
            let bytes = a_log(&p, c);
            (name, bytes.len(), inspect(&p).unwrap())
        })
        .collect();
    let (_, _, first) = &runs[0];
    for (name, _, ins) in &runs {
        assert_eq!(ins.samples, first.samples, "{name}");
        assert_eq!(ins.rmse_joint_rad, first.rmse_joint_rad, "{name}");
        assert_eq!(ins.channels, first.channels, "{name}");
        assert_eq!(ins.rmse_position_m, first.rmse_position_m, "{name}");
    }
    // Compression does what it is for.
    assert!(
        runs[1].1 < runs[0].1 && runs[2].1 < runs[1].1,
        "{:?}",
        runs.iter().map(|r| r.1).collect::<Vec<_>>()
    );
    assert_eq!("zstd".parse::<LogCompression>(), Ok(LogCompression::Zstd));
    assert!(
        "gzip"
            .parse::<LogCompression>()
            .unwrap_err()
            .contains("none, lz4 or zstd")
    );
}
