//! The link: every message survives the wire, every single-bit error and
//! every lost frame is detected, and the board's session refuses what is
//! out of order.
use it2fnn::{Config, GuardStats, Params, TrapezoidIt2};
use pil_link::LinkError;
use pil_link::device::{Action, Controllers, Session};
use pil_link::message::*;
use pil_link::wire::{Decoder, MAX_FRAME, MAX_PAYLOAD, encode};

fn frame(kind: u8, seq: u32, payload: &[u8]) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    let n = encode(kind, seq, payload, &mut buf).unwrap();
    buf[..n].to_vec()
}

/// A frame's kind, number and payload, owned.
type Owned = (u8, u32, Vec<u8>);

/// Every result the decoder gives for these bytes, frames as owned copies.
fn decode_all(bytes: &[u8]) -> Vec<Result<Owned, LinkError>> {
    let mut rx = Decoder::new();
    let mut out = Vec::new();
    for &b in bytes {
        if let Some(r) = rx.push(b) {
            out.push(r.map(|f| (f.kind, f.seq, f.payload.to_vec())));
        }
    }
    out
}

fn hello() -> Hello {
    Hello {
        config: Config {
            kp: 81.0,
            beta: 2.5,
            ..Config::default()
        },
        type1: true,
        dt: 1e-3,
    }
}

fn measure() -> Measure {
    Measure {
        e: [0.01, -0.02, 3e-5],
        de: [0.1, -0.0, -0.3],
        saturated: [true, false, true],
        tau_fb: Some([1.5, -2.0, 0.25]),
    }
}

fn joint_state() -> JointState {
    let mf = |k: f32| TrapezoidIt2 {
        c_lower: k,
        c_upper: k + 0.1,
        alpha_lower: k / 10.0,
        alpha_upper: k / 9.0,
    };
    JointState {
        joint: 2,
        params: Params {
            mf_e: [mf(1.0), mf(2.0)],
            mf_de: [mf(3.0), mf(4.0)],
            f: [[-1.0, 2.0], [3.5, -4.25]],
            q: 0.375,
        },
        stats: GuardStats {
            q_regularized: 1,
            q_clamped: 2,
            alpha_projected: 3,
            c_bounded: 4,
            fou_repaired: 5,
            breakpoint: 6,
            f_bounded: 7,
            saturation_frozen: u64::MAX,
        },
    }
}

/// A message through a frame and back, and its payload within the limit.
fn through<T: PartialEq + std::fmt::Debug>(
    kind: u8,
    payload: &[u8],
    decode: fn(&[u8]) -> Result<T, LinkError>,
    want: &T,
) {
    assert!(payload.len() <= MAX_PAYLOAD, "{} bytes", payload.len());
    let got = decode_all(&frame(kind, 41, payload));
    assert_eq!(got.len(), 1);
    let (k, seq, p) = got[0].clone().unwrap();
    assert_eq!((k, seq), (kind, 41));
    assert_eq!(&decode(&p).unwrap(), want);
    // One byte short or long is refused by the message.
    assert!(decode(&p[..p.len() - 1]).is_err());
    let mut longer = p.clone();
    longer.push(0);
    assert_eq!(
        decode(&longer).unwrap_err(),
        LinkError::Payload {
            kind,
            len: longer.len() as u32
        }
    );
}

#[test]
fn every_message_survives_the_wire() {
    let h = hello();
    through(KIND_HELLO, h.encode().as_slice(), Hello::decode, &h);
    let r = Ready {
        core_hz: 25_000_000,
        period_ticks: 25_000,
    };
    through(KIND_READY, r.encode().as_slice(), Ready::decode, &r);
    for m in [
        measure(),
        Measure {
            tau_fb: None,
            ..measure()
        },
    ] {
        through(KIND_MEASURE, m.encode().as_slice(), Measure::decode, &m);
    }
    let t = Torque {
        tau: [1.0, f32::MIN_POSITIVE, -0.0],
        tau_pd: [2.0, 3.0, 4.0],
        tau_nn: [1.0, -1.0, f32::EPSILON],
    };
    through(KIND_TORQUE, t.encode().as_slice(), Torque::decode, &t);
    let j = joint_state();
    through(KIND_JOINT, j.encode().as_slice(), JointState::decode, &j);
    let s = Stats {
        interrupts: 8000,
        isr_ticks_sum: 1 << 40,
        isr_ticks_max: 70,
        latency_ticks_max: 1,
        calib_ticks: 50_000,
        calib_instructions: 2_000_000,
        stack_bytes: 460,
        rx_bytes: 12345,
        tx_bytes: 67890,
    };
    through(KIND_STATS, s.encode().as_slice(), Stats::decode, &s);
    for error in [
        LinkError::Stray { byte: 0x42 },
        LinkError::Length { len: 9999 },
        LinkError::Checksum { seq: 17 },
        LinkError::Payload { kind: 3, len: 24 },
        LinkError::Sequence {
            expected: 5,
            got: 7,
        },
        LinkError::Unexpected { kind: 4 },
        LinkError::Refused { seq: 3 },
        LinkError::Header,
    ] {
        let f = Fault {
            expected_seq: 5,
            error,
        };
        through(KIND_FAULT, f.encode().as_slice(), Fault::decode, &f);
    }
}

#[test]
fn every_single_bit_error_is_detected() {
    let m = frame(KIND_MEASURE, 1234, measure().encode().as_slice());
    let next = frame(KIND_MEASURE, 1235, measure().encode().as_slice());
    for bit in 0..8 * m.len() {
        let mut bad = m.clone();
        bad[bit / 8] ^= 1 << (bit % 8);
        bad.extend_from_slice(&next);
        let got = decode_all(&bad);
        // The first thing the receiver learns is an error, and the
        // corrupted frame never comes out as a frame.
        assert!(
            got.first().is_some_and(|r| r.is_err()),
            "bit {bit}: {got:?}"
        );
        assert!(
            got.iter().all(|r| r.as_ref().map_or(true, |f| f.1 != 1234)),
            "bit {bit}"
        );
        // And the receiver finds the next frame whole.
        assert_eq!(
            got.last().and_then(|r| r.as_ref().ok()).map(|f| f.1),
            Some(1235),
            "bit {bit}: {got:?}"
        );
    }
}

#[test]
fn the_decoder_finds_the_next_frame_after_noise() {
    let mut bytes = vec![0x00, 0xa5, 0x13];
    bytes.extend(frame(KIND_TORQUE, 9, Torque::default().encode().as_slice()));
    let got = decode_all(&bytes);
    assert_eq!(got.len(), 3, "{got:?}");
    assert_eq!(got[0], Err(LinkError::Stray { byte: 0x00 }));
    // A start byte not followed by the second one.
    assert_eq!(got[1], Err(LinkError::Stray { byte: 0x13 }));
    assert_eq!(got[2].as_ref().map(|f| f.1), Ok(9));
}

/// Feeds a session one encoded frame.
fn feed(s: &mut Session, kind: u8, seq: u32, payload: &[u8]) -> Action {
    let bytes = frame(kind, seq, payload);
    let mut rx = Decoder::new();
    let mut action = None;
    for &b in &bytes {
        if let Some(r) = rx.push(b) {
            action = Some(s.on_frame(r));
        }
    }
    action.unwrap()
}

#[test]
fn the_session_refuses_lost_repeated_and_misplaced_frames() {
    let h = hello();
    let m = measure();
    let (hp, mp) = (h.encode(), m.encode());

    // A measurement before the hello.
    let mut s = Session::new();
    assert_eq!(
        feed(&mut s, KIND_MEASURE, 0, mp.as_slice()),
        Action::Stop(Fault {
            expected_seq: 0,
            error: LinkError::Unexpected { kind: KIND_MEASURE }
        })
    );

    // The run in order; a second hello is refused.
    let mut s = Session::new();
    assert_eq!(feed(&mut s, KIND_HELLO, 0, hp.as_slice()), Action::Start(h));
    assert_eq!(
        feed(&mut s, KIND_MEASURE, 1, mp.as_slice()),
        Action::Step(m)
    );
    assert_eq!(
        feed(&mut s, KIND_MEASURE, 2, mp.as_slice()),
        Action::Step(m)
    );
    assert_eq!(feed(&mut s, KIND_END, 3, &[]), Action::Finish);
    assert_eq!(s.expected(), 4);
    let mut s2 = Session::new();
    feed(&mut s2, KIND_HELLO, 0, hp.as_slice());
    assert!(matches!(
        feed(&mut s2, KIND_HELLO, 1, hp.as_slice()),
        Action::Stop(Fault {
            error: LinkError::Unexpected { kind: KIND_HELLO },
            ..
        })
    ));

    // Frame 2 lost: frame 3 is refused, naming both.
    let mut s = Session::new();
    feed(&mut s, KIND_HELLO, 0, hp.as_slice());
    feed(&mut s, KIND_MEASURE, 1, mp.as_slice());
    let stop = feed(&mut s, KIND_MEASURE, 3, mp.as_slice());
    assert_eq!(
        stop,
        Action::Stop(Fault {
            expected_seq: 2,
            error: LinkError::Sequence {
                expected: 2,
                got: 3
            }
        })
    );
    let Action::Stop(f) = stop else {
        unreachable!()
    };
    assert_eq!(
        f.error.to_string(),
        "frame 3 arrived where frame 2 was expected (a frame lost or repeated)"
    );

    // Frame 1 repeated.
    let mut s = Session::new();
    feed(&mut s, KIND_HELLO, 0, hp.as_slice());
    feed(&mut s, KIND_MEASURE, 1, mp.as_slice());
    assert!(matches!(
        feed(&mut s, KIND_MEASURE, 1, mp.as_slice()),
        Action::Stop(Fault {
            error: LinkError::Sequence {
                expected: 2,
                got: 1
            },
            ..
        })
    ));
}

#[test]
fn the_controllers_keep_tau_as_pd_minus_nn_and_refuse_bad_inputs() {
    let mut own = Controllers::new(&hello()).unwrap();
    let mut beside = own.clone();
    for k in 0..200 {
        let x = k as f32 * 1e-3;
        let m = Measure {
            e: [x.sin() * 0.01, -x, 0.02],
            de: [x.cos() * 0.1, -1.0, 0.0],
            saturated: [k % 7 == 0, false, false],
            tau_fb: None,
        };
        let t = own.step(&m).unwrap();
        for j in 0..JOINTS {
            assert_eq!(t.tau[j], t.tau_pd[j] - t.tau_nn[j]);
        }
        let fb = Measure {
            tau_fb: Some(t.tau_pd),
            ..m
        };
        let b = beside.step(&fb).unwrap();
        assert_eq!(b.tau_pd, [0.0; JOINTS]);
        for j in 0..JOINTS {
            assert_eq!(b.tau[j], -b.tau_nn[j]);
        }
    }
    let bad = Measure {
        e: [f32::NAN, 0.0, 0.0],
        ..Measure::default()
    };
    assert!(own.step(&bad).is_err());
    let bad_dt = Hello { dt: 0.0, ..hello() };
    assert!(Controllers::new(&bad_dt).is_err());
}
