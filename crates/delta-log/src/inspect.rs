//! Reading logs back.

use delta_dyn::Error;
use std::collections::BTreeMap;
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
    /// RMSE of `q_ref − q` per joint recomputed from `/joint_state`, rad.
    pub rmse_joint_rad: [f64; 3],
    /// RMSE of `x_ref − x` per axis recomputed from `/tcp`, m.
    pub rmse_position_m: [f64; 3],
    /// `/joint_state` messages.
    pub samples: u64,
}

/// The run description stored in a log's `run` metadata record: running
/// it again replays the logged run bit for bit.
pub fn spec_from_log(file: &Path) -> Result<delta_dyn::RunSpec, Error> {
    let name = file.display().to_string();
    let ins = inspect(file)?;
    let key = format!("run.{}", crate::SPEC_KEY);
    let json = ins.metadata.get(&key).ok_or_else(|| Error::Parse {
        path: name.clone(),
        message: "the log has no run description (`run` metadata `spec`); it was written by an older version or another program".into(),
    })?;
    delta_dyn::RunSpec::from_json_str(json).map_err(|e| match e {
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
    let name = file.display().to_string();
    let bytes = std::fs::read(file).map_err(|source| Error::Io {
        path: name.clone(),
        source,
    })?;
    let bad = |e: mcap::McapError| Error::Parse {
        path: name.clone(),
        message: format!("not a valid MCAP file: {e}"),
    };
    let summary = mcap::Summary::read(&bytes).map_err(bad)?;
    let mut channels = BTreeMap::new();
    let (mut start, mut end) = (u64::MAX, 0u64);
    let (mut se_q, mut se_x, mut nq, mut nx) = ([0.0f64; 3], [0.0f64; 3], 0u64, 0u64);
    for m in mcap::MessageStream::new(&bytes).map_err(bad)? {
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
        if m.channel.topic == "/joint_state" || m.channel.topic == "/tcp" {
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
        for idx in &sm.metadata_indexes {
            let m = mcap::read::metadata(&bytes, idx).map_err(bad)?;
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
        rmse_joint_rad: se_q.map(|s| (s / nq.max(1) as f64).sqrt()),
        rmse_position_m: se_x.map(|s| (s / nx.max(1) as f64).sqrt()),
        samples: nq,
    };
    Ok(out)
}
