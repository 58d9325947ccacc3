//! JSON messages written from a template: the text of one message
//! serialized once, cut where its changing numbers (and its time stamp)
//! go, and filled in for each message.
//!
//! The 3-D scene of a sim-3 log formats 112 numbers a message, and about
//! 80 of them (colours, sizes, the base, the shoulders, the unrotated
//! orientations) are the same in every message; serde also escapes every
//! key again. Written from a template, a scene message formats only its
//! 24 changing numbers, with serde_json's own float formatting, so the
//! bytes are those serde writes (`tests` below, and the golden MCAP log).

use crate::messages::Stamp;
use serde::Serialize;

/// What goes into a cut of the template.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hole {
    /// The message's time stamp.
    Stamp,
    /// Number `k` of those passed to [`JsonTemplate::write`].
    Number(usize),
}

/// A message's JSON text with holes for `N` numbers (each may appear
/// several times) and, optionally, a time stamp.
#[derive(Debug, Clone)]
pub(crate) struct JsonTemplate<const N: usize> {
    /// The text between the holes: one more part than holes.
    parts: Vec<Vec<u8>>,
    holes: Vec<Hole>,
}

/// The placeholder of number `k` when a template is made: a value no
/// message holds (of the order of 1e-300), different for every `k`.
pub(crate) fn placeholder(k: usize) -> f64 {
    -1.234_567_890_123_4e-300 * (k as f64 + 1.0)
}

/// Where the placeholders stand in `text` as whole JSON values (after `:`,
/// `,` or `[`, before `,`, `}` or `]`), in one pass: `(start, end, hole)`
/// in order, none overlapping. `numbers[k]` is the text of
/// [`placeholder`]`(k)`, `stamp` that of [`Stamp::PLACEHOLDER`].
fn holes_in(text: &[u8], numbers: &[Vec<u8>], stamp: Option<&[u8]>) -> Vec<(usize, usize, Hole)> {
    let ends_value = |b: u8| matches!(b, b',' | b'}' | b']');
    let mut cuts = Vec::new();
    let mut i = 1;
    while i < text.len() {
        if !matches!(text[i - 1], b':' | b',' | b'[') {
            i += 1;
            continue;
        }
        let rest = &text[i..];
        let whole = |len: usize| rest.get(len).is_some_and(|&b| ends_value(b));
        let hole = match stamp {
            Some(p) if rest.starts_with(p) && whole(p.len()) => Some((p.len(), Hole::Stamp)),
            _ => {
                let len = rest
                    .iter()
                    .position(|&b| ends_value(b))
                    .unwrap_or(rest.len());
                let token = &rest[..len];
                numbers
                    .iter()
                    .position(|p| p[..] == *token)
                    .map(|k| (len, Hole::Number(k)))
            }
        };
        match hole {
            Some((len, hole)) => {
                cuts.push((i, i + len, hole));
                i += len;
            }
            None => i += 1,
        }
    }
    cuts
}

impl<const N: usize> JsonTemplate<N> {
    /// The template of `msg`, a message built with [`placeholder`]`(k)`
    /// for the numbers to fill in and, if `with_stamp`,
    /// [`Stamp::PLACEHOLDER`] for its time stamp.
    ///
    /// `None` if a placeholder does not appear in the text as a whole
    /// value: a message the template cannot reproduce.
    pub(crate) fn new(msg: &impl Serialize, with_stamp: bool) -> Option<Self> {
        let text = serde_json::to_vec(msg).ok()?;
        let numbers = (0..N)
            .map(|k| serde_json::to_vec(&placeholder(k)).ok())
            .collect::<Option<Vec<_>>>()?;
        let stamp = if with_stamp {
            Some(serde_json::to_vec(&Stamp::PLACEHOLDER).ok()?)
        } else {
            None
        };
        let cuts = holes_in(&text, &numbers, stamp.as_deref());
        let found = |h: Hole| cuts.iter().any(|&(.., c)| c == h);
        if !((0..N).all(|k| found(Hole::Number(k))) && (!with_stamp || found(Hole::Stamp))) {
            return None;
        }
        let mut parts = Vec::with_capacity(cuts.len() + 1);
        let mut from = 0;
        for &(at, end, _) in &cuts {
            parts.push(text[from..at].to_vec());
            from = end;
        }
        parts.push(text[from..].to_vec());
        Some(Self {
            parts,
            holes: cuts.into_iter().map(|(.., hole)| hole).collect(),
        })
    }

    /// Appends the message with `numbers` and `stamp` filled in to `out`.
    pub(crate) fn write(
        &self,
        out: &mut Vec<u8>,
        stamp: Stamp,
        numbers: &[f64; N],
    ) -> Result<(), serde_json::Error> {
        for (part, hole) in self.parts.iter().zip(&self.holes) {
            out.extend_from_slice(part);
            match *hole {
                Hole::Stamp => serde_json::to_writer(&mut *out, &stamp)?,
                // `k < N`: the holes were made from `0..N`.
                Hole::Number(k) => serde_json::to_writer(&mut *out, &numbers[k])?,
            }
        }
        if let Some(last) = self.parts.last() {
            out.extend_from_slice(last);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::stamp;

    #[derive(Serialize)]
    struct Msg {
        timestamp: Stamp,
        a: f64,
        fixed: [f64; 2],
        nested: Vec<[f64; 2]>,
        again: f64,
        name: &'static str,
    }

    fn msg(t: f64, [a, b]: [f64; 2]) -> Msg {
        Msg {
            timestamp: stamp(t),
            a,
            fixed: [0.0, 1.5],
            nested: vec![[b, -0.25], [a, 1e-7]],
            again: b,
            name: "x:1,",
        }
    }

    /// Filled in, the template writes the bytes serde writes, for numbers
    /// of every form serde_json gives (integers, exponents, negative
    /// zero, non-finite values as `null`) and any stamp.
    #[test]
    fn writes_what_serde_writes() {
        let tpl = JsonTemplate::<2>::new(
            &Msg {
                timestamp: Stamp::PLACEHOLDER,
                ..msg(0.0, [placeholder(0), placeholder(1)])
            },
            true,
        )
        .expect("a template");
        let values = [
            [0.0, -0.0],
            [1.0, 2.5],
            [-1e-300, 1.7976931348623157e308],
            [f64::NAN, f64::INFINITY],
            [0.1 + 0.2, -123456.789],
            [5e-324, 1e21],
        ];
        for (k, v) in values.iter().enumerate() {
            let t = k as f64 * 1.37;
            let mut out = b"prefix".to_vec();
            tpl.write(&mut out, stamp(t), v).unwrap();
            let mut want = b"prefix".to_vec();
            serde_json::to_writer(&mut want, &msg(t, *v)).unwrap();
            assert_eq!(
                String::from_utf8(out).unwrap(),
                String::from_utf8(want).unwrap()
            );
        }
    }

    /// A message that lacks one of the placeholders gives no template.
    #[test]
    fn a_missing_placeholder_gives_none() {
        let m = msg(0.0, [placeholder(0), 3.0]);
        assert!(JsonTemplate::<2>::new(&m, false).is_none());
        assert!(
            JsonTemplate::<1>::new(&m, true).is_none(),
            "no stamp placeholder"
        );
        assert!(JsonTemplate::<1>::new(&m, false).is_some());
    }
}
