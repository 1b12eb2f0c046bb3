//! Recordings: C3D files written by an independent writer (the `c3d` Python
//! package, see `testdata/make_c3d.py`) against the coordinates it was given,
//! corrupt C3D input, and CSV recordings.

use hfm_io::recording::{
    parse_c3d, parse_csv_recording, read_c3d, read_recording, C3dProblem, CsvOptions, CsvProblem,
    Recording, Units,
};
use hfm_io::Error;
use std::path::PathBuf;

const LABELS: [&str; 4] = ["TCP", "BASE1", "BASE2", "BASE3"];

fn testdata(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("testdata")
        .join(name)
}

/// What the writer was given: metadata from the comment line and, per
/// frame, 4 markers x 3 coordinates in the file's units (NaN: invalid).
struct Expected {
    rate: f64,
    scale: f64,
    units: String,
    frames: usize,
    rows: Vec<[[f64; 3]; 4]>,
}

fn expected(name: &str) -> Expected {
    let text = std::fs::read_to_string(testdata(name)).unwrap();
    let mut lines = text.lines();
    let meta = lines.next().unwrap().trim_start_matches('#');
    let field = |key: &str| -> String {
        meta.split_whitespace()
            .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
            .unwrap()
            .to_string()
    };
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[1], "TCP_x");
    let rows: Vec<[[f64; 3]; 4]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).map(|c| c.parse().unwrap()).collect();
            std::array::from_fn(|m| std::array::from_fn(|a| v[3 * m + a]))
        })
        .collect();
    Expected {
        rate: field("rate").parse().unwrap(),
        scale: field("scale").parse().unwrap(),
        units: field("units"),
        frames: field("frames").parse().unwrap(),
        rows,
    }
}

/// Compare a recording with what its writer was given. `tol` is in metres;
/// `quantized`, for int16 files: the value the writer stored, `trunc(v /
/// scale) * scale` (the c3d package casts to int16, which truncates toward
/// zero), must be met to 1e-12 m.
fn check(rec: &Recording, exp: &Expected, tol: f64, quantized: Option<f64>) {
    let to_m = match exp.units.as_str() {
        "mm" => 1e-3,
        "m" => 1.0,
        u => panic!("units {u}"),
    };
    assert_eq!(rec.rate, exp.rate);
    assert_eq!(rec.len(), exp.frames);
    assert_eq!(exp.rows.len(), exp.frames);
    assert_eq!(rec.labels().collect::<Vec<_>>(), LABELS);
    assert!(rec.torque.is_none());
    for (i, t) in rec.t.iter().enumerate() {
        assert!((t - i as f64 / exp.rate).abs() < 1e-12);
    }
    let mut nan = 0;
    let mut worst: f64 = 0.0;
    for (k, label) in LABELS.iter().enumerate() {
        let m = rec.marker(label).unwrap();
        assert_eq!(m.len(), exp.frames);
        for f in 0..exp.frames {
            let want = exp.rows[f][k];
            let got = [m.x[f], m.y[f], m.z[f]];
            if want[0].is_nan() {
                assert!(got.iter().all(|v| v.is_nan()), "{label} frame {f}: {got:?}");
                assert!(!m.is_present(f));
                nan += 1;
                continue;
            }
            for a in 0..3 {
                let err = (got[a] - want[a] * to_m).abs();
                worst = worst.max(err);
                assert!(
                    err <= tol,
                    "{label} frame {f} axis {a}: {} vs {}",
                    got[a],
                    want[a]
                );
                if let Some(s) = quantized {
                    let stored = (want[a] / s).trunc() * s * to_m;
                    assert!(
                        (got[a] - stored).abs() < 1e-12,
                        "{label} frame {f} axis {a}: {} vs stored {stored}",
                        got[a]
                    );
                }
            }
        }
    }
    // TCP: frames 50-55, 120 and the last; BASE3 frame 0; BASE1 frame 77.
    assert_eq!(nan, 10);
    assert_eq!(rec.marker("TCP").unwrap().missing(), 8);
    assert!(worst > 0.0 || quantized.is_none());
}

#[test]
fn int16_c3d_matches_the_writer_input() {
    let rec = read_c3d(testdata("tcp_int.c3d")).unwrap();
    let exp = expected("tcp_int.expected.csv");
    assert_eq!(exp.units, "mm");
    assert_eq!(exp.rate, 1000.0);
    assert_eq!(exp.frames, 200);
    assert!(exp.scale > 0.0);
    // The scale as the file stores it (float32).
    let s = f64::from(exp.scale as f32);
    // Truncation (not rounding) by the writer: within one step of |scale|.
    check(&rec, &exp, s * 1e-3, Some(s));
    // Generous upper bound on the quantization: 0.02 mm.
    assert!(s * 1e-3 <= 2.0001e-5);
}

#[test]
fn float_c3d_matches_the_writer_input() {
    let rec = read_c3d(testdata("tcp_float.c3d")).unwrap();
    let exp = expected("tcp_float.expected.csv");
    assert_eq!(exp.units, "m");
    assert!(exp.scale < 0.0);
    assert_eq!(exp.rate, 250.0);
    check(&rec, &exp, 1e-6, None);
}

fn same(a: &Recording, b: &Recording) {
    assert_eq!(a.rate, b.rate);
    assert_eq!(a.t, b.t);
    assert_eq!(a.markers.len(), b.markers.len());
    for (p, q) in a.markers.iter().zip(&b.markers) {
        assert_eq!(p.label, q.label);
        for (u, v) in [(&p.x, &q.x), (&p.y, &q.y), (&p.z, &q.z)] {
            assert_eq!(u.len(), v.len());
            for (s, t) in u.iter().zip(v.iter()) {
                assert!(s.to_bits() == t.to_bits() || (s.is_nan() && t.is_nan()));
            }
        }
    }
}

#[test]
fn mips_and_dec_variants_decode_like_intel() {
    let int = read_c3d(testdata("tcp_int.c3d")).unwrap();
    same(&read_c3d(testdata("tcp_int_mips.c3d")).unwrap(), &int);
    let float = read_c3d(testdata("tcp_float.c3d")).unwrap();
    same(&read_c3d(testdata("tcp_float_mips.c3d")).unwrap(), &float);
    // DEC: the floats (scale, rate, data) are re-encoded exactly, so the
    // values are the same too.
    same(&read_c3d(testdata("tcp_float_dec.c3d")).unwrap(), &float);
    // The processor bytes really differ.
    for (name, byte) in [
        ("tcp_int.c3d", 84),
        ("tcp_float_dec.c3d", 85),
        ("tcp_float_mips.c3d", 86),
    ] {
        let bytes = std::fs::read(testdata(name)).unwrap();
        let p = (usize::from(bytes[0]) - 1) * 512;
        assert_eq!(bytes[p + 3], byte, "{name}");
    }
}

#[test]
fn read_recording_dispatches_on_the_extension() {
    let rec = read_recording(testdata("tcp_int.c3d"), &CsvOptions::default()).unwrap();
    assert_eq!(rec.len(), 200);
    assert_eq!(rec.marker("tcp").unwrap().label, "TCP");
}

/// End of the point data of a file: the header's data start block plus
/// frames x frame size (the file is zero-padded to a block after that).
fn data_end(bytes: &[u8]) -> usize {
    let w = |i: usize| usize::from(u16::from_le_bytes([bytes[2 * i], bytes[2 * i + 1]]));
    let points = w(1);
    let analog = w(2);
    let frames = w(4) - w(3) + 1;
    let scale = f32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]);
    let size = if scale < 0.0 { 4 } else { 2 };
    (w(8) - 1) * 512 + frames * (4 * points + analog) * size
}

#[test]
fn truncated_c3d_is_an_error_at_every_length() {
    for (name, layout) in [
        ("tcp_int.c3d", "tcp_int.c3d"),
        ("tcp_float.c3d", "tcp_float.c3d"),
        ("tcp_int_mips.c3d", "tcp_int.c3d"),
        ("tcp_float_dec.c3d", "tcp_float.c3d"),
    ] {
        let bytes = std::fs::read(testdata(name)).unwrap();
        // The big-endian and DEC files have the layout of their originals.
        let end = data_end(&std::fs::read(testdata(layout)).unwrap());
        assert!(end <= bytes.len() && end > bytes.len() - 512, "{name}");
        assert!(parse_c3d(&bytes[..end], name).is_ok());
        for len in (0..end)
            .step_by(7)
            .chain([1, 2, 511, 512, 515, 516, end - 1])
        {
            match parse_c3d(&bytes[..len], name) {
                Err(Error::C3d {
                    problem: C3dProblem::Truncated { len: l, .. },
                    path,
                }) => {
                    assert_eq!(l, len);
                    assert_eq!(path, PathBuf::from(name));
                }
                other => panic!("{name} cut at {len}: {other:?}"),
            }
        }
    }
}

#[test]
fn corrupt_c3d_headers_are_typed_errors() {
    let bytes = std::fs::read(testdata("tcp_int.c3d")).unwrap();
    let problem = |b: &[u8]| match parse_c3d(b, "x.c3d") {
        Err(Error::C3d { problem, .. }) => problem,
        other => panic!("{other:?}"),
    };
    let mut b = bytes.clone();
    b[1] ^= 0xff;
    assert_eq!(problem(&b), C3dProblem::BadKey { found: 0x50 ^ 0xff });
    let msg = parse_c3d(&b, "x.c3d").unwrap_err().to_string();
    assert!(msg.contains("x.c3d") && msg.contains("0xaf"), "{msg}");

    let p = (usize::from(bytes[0]) - 1) * 512;
    let mut b = bytes.clone();
    b[p + 3] = 99;
    assert_eq!(problem(&b), C3dProblem::UnknownProcessor(99));

    let mut b = bytes.clone();
    b[0] = 0;
    assert_eq!(problem(&b), C3dProblem::BadParameterBlock(0));

    let mut b = bytes.clone();
    b[0] = 200; // parameter section past the end
    assert!(matches!(problem(&b), C3dProblem::Truncated { .. }));

    // Not C3D at all.
    assert!(matches!(
        problem(b"t,x,y\n0,1,2\n"),
        C3dProblem::Truncated { .. }
    ));
    assert!(matches!(
        problem(&[0u8; 600]),
        C3dProblem::BadKey { found: 0 }
    ));
    assert!(Error::C3d {
        path: "x".into(),
        problem: C3dProblem::NoData
    }
    .is_input());
}

/// Flip bytes of the header and parameter section at pseudo-random places:
/// the reader may accept or reject the result but must never panic (or
/// allocate without bound).
#[test]
fn fuzzed_c3d_never_panics() {
    for name in ["tcp_int.c3d", "tcp_float.c3d", "tcp_float_dec.c3d"] {
        let bytes = std::fs::read(testdata(name)).unwrap();
        let data_start = (usize::from(u16::from_le_bytes([bytes[16], bytes[17]])) - 1) * 512;
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..20_000 {
            let mut b = bytes.clone();
            for _ in 0..1 + next() % 4 {
                let at = (next() as usize) % (data_start + 64);
                b[at] = next() as u8;
            }
            let cut = if next() % 4 == 0 {
                (next() as usize) % b.len()
            } else {
                b.len()
            };
            let _ = parse_c3d(&b[..cut], name);
        }
    }
}

// ---------------------------------------------------------------- CSV ---

fn csv(text: &str, opts: &CsvOptions) -> Recording {
    parse_csv_recording(text, "rec.csv", opts).unwrap()
}

fn csv_err(text: &str, opts: &CsvOptions) -> (usize, CsvProblem, String) {
    match parse_csv_recording(text, "rec.csv", opts) {
        Err(e @ Error::RecordingCsv { .. }) => {
            let msg = e.to_string();
            let Error::RecordingCsv { line, problem, .. } = e else {
                unreachable!()
            };
            (line, problem, msg)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn csv_tcp_with_gaps_torque_and_mm() {
    let text = "# a comment\nt,x,y,z,tau,other\n\
                0.000,100,0,1,0.02,a\n\
                0.001,,5,1,0.02,b\n\
                0.002,NaN,5,1,,c\n\
                0.003,98,12,2,0.03,d\n";
    let opts = CsvOptions {
        units: Units::Millimetres,
        ..CsvOptions::default()
    };
    let rec = csv(text, &opts);
    assert!((rec.rate - 1000.0).abs() < 1e-9);
    assert_eq!(rec.t, vec![0.0, 0.001, 0.002, 0.003]);
    let tcp = rec.marker("TCP").unwrap();
    assert_eq!(tcp.position(0), Some([0.1, 0.0, 0.001]));
    assert!(!tcp.is_present(1) && !tcp.is_present(2));
    assert!(tcp.y[1].is_nan() && tcp.z[2].is_nan()); // a gap in all three
    assert_eq!(tcp.position(3), Some([0.098, 0.012, 0.002]));
    let tau = rec.torque.unwrap();
    assert_eq!(tau[..2], [0.02, 0.02]);
    assert!(tau[2].is_nan());
    assert_eq!(tau[3], 0.03);
}

#[test]
fn csv_planar_without_time_or_torque() {
    let opts = CsvOptions {
        rate: Some(250.0),
        ..CsvOptions::default()
    };
    let rec = csv("x,y\n0.1,0\n0.1,0.01\n\n0.09,0.02\n", &opts);
    assert_eq!(rec.rate, 250.0);
    assert_eq!(rec.t, vec![0.0, 0.004, 0.008]);
    assert_eq!(rec.markers[0].z, vec![0.0; 3]);
    assert!(rec.torque.is_none());
    let (line, p, _) = csv_err("x,y\n0.1,0\n", &CsvOptions::default());
    assert_eq!((line, p), (1, CsvProblem::NoTime("t".into())));
    let (_, p, _) = csv_err("t,x,y\n0,1,2\n", &CsvOptions::default());
    assert_eq!(p, CsvProblem::TooFewRows);
    // A single row is fine with the rate given.
    assert_eq!(csv("t,x,y\n0,1,2\n", &opts).len(), 1);
}

#[test]
fn csv_custom_columns() {
    let opts = CsvOptions {
        time: "Time".into(),
        x: "X".into(),
        y: "Y".into(),
        z: None,
        torque: Some("torque".into()),
        label: "tip".into(),
        delimiter: ';',
        ..CsvOptions::default()
    };
    let rec = csv(
        "Time;X;Y;torque\n1.0;0.1;0.2;0.05\n1.5;0.1;0.3;0.06\n",
        &opts,
    );
    assert_eq!(rec.rate, 2.0);
    assert_eq!(rec.t, vec![1.0, 1.5]);
    assert_eq!(rec.marker("tip").unwrap().y, vec![0.2, 0.3]);
    assert_eq!(rec.torque, Some(vec![0.05, 0.06]));
}

#[test]
fn csv_multi_marker() {
    let text = "t,TCP_x,TCP_y,TCP_z,BASE1_x,BASE1_y,BASE1_z,Rig:B2_X,Rig:B2_Y\n\
                0,1,2,3,4,5,6,7,8\n\
                0.5,1,2,,4,5,6,7,8\n";
    let rec = csv(text, &CsvOptions::default());
    assert_eq!(rec.labels().collect::<Vec<_>>(), ["TCP", "BASE1", "Rig:B2"]);
    assert_eq!(rec.rate, 2.0);
    assert_eq!(
        rec.marker("TCP").unwrap().position(0),
        Some([1.0, 2.0, 3.0])
    );
    assert_eq!(rec.marker("TCP").unwrap().position(1), None);
    assert_eq!(rec.marker("B2").unwrap().position(1), Some([7.0, 8.0, 0.0]));
    assert_eq!(rec.marker("BASE1").unwrap().missing(), 0);

    // x, y plus labelled markers; the TCP label may not be used twice.
    let rec = csv(
        "t,x,y,A_x,A_y\n0,1,2,3,4\n1,1,2,3,4\n",
        &CsvOptions::default(),
    );
    assert_eq!(rec.labels().collect::<Vec<_>>(), ["TCP", "A"]);
    let (_, p, _) = csv_err("t,x,y,TCP_x,TCP_y\n0,1,2,3,4\n", &CsvOptions::default());
    assert_eq!(p, CsvProblem::DuplicateMarker("TCP".into()));
    let (line, p, _) = csv_err("t,A_x,A_z\n0,1,2\n", &CsvOptions::default());
    assert_eq!(
        (line, p),
        (
            1,
            CsvProblem::IncompleteMarker {
                have: "A_x".into(),
                missing: "A_y".into()
            }
        )
    );
}

#[test]
fn csv_reads_the_c3d_expectation_like_the_c3d_file() {
    // The expected-coordinates file is itself a multi-marker CSV in mm.
    let opts = CsvOptions {
        time: "frame".into(),
        units: Units::Millimetres,
        ..CsvOptions::default()
    };
    let from_csv = hfm_io::read_csv_recording(testdata("tcp_int.expected.csv"), &opts).unwrap();
    let from_c3d = read_c3d(testdata("tcp_int.c3d")).unwrap();
    assert_eq!(from_csv.rate, 1.0); // one per frame number
    assert_eq!(
        from_csv.labels().collect::<Vec<_>>(),
        from_c3d.labels().collect::<Vec<_>>()
    );
    for (a, b) in from_csv.markers.iter().zip(&from_c3d.markers) {
        for f in 0..a.len() {
            match (a.position(f), b.position(f)) {
                (None, None) => {}
                (Some(p), Some(q)) => {
                    for k in 0..3 {
                        assert!((p[k] - q[k]).abs() <= 2e-5);
                    }
                }
                other => panic!("{} frame {f}: {other:?}", a.label),
            }
        }
    }
}

#[test]
fn csv_bad_values_name_line_column_and_value() {
    let d = CsvOptions::default();
    let (line, p, msg) = csv_err("t,x,y\n0,1,2\n0.1,1,abc\n", &d);
    assert_eq!(line, 3);
    assert_eq!(
        p,
        CsvProblem::BadValue {
            column: "y".into(),
            value: "abc".into(),
            reason: "not a number"
        }
    );
    assert!(
        msg.starts_with("rec.csv:3:") && msg.contains("`abc`"),
        "{msg}"
    );
    let (line, p, _) = csv_err("t,x,y\n0,1,inf\n", &d);
    assert_eq!(line, 2);
    assert!(matches!(
        p,
        CsvProblem::BadValue {
            reason: "not finite",
            ..
        }
    ));
    let (line, p, _) = csv_err("t,x,y\n0,1,2\n,1,2\n", &d);
    assert_eq!(line, 3);
    assert!(matches!(p, CsvProblem::BadValue { ref column, .. } if column == "t"));
    let (line, p, _) = csv_err("t,x,y\n0,1,2\n1,2\n", &d);
    assert_eq!(
        (line, p),
        (
            3,
            CsvProblem::FieldCount {
                expected: 3,
                found: 2
            }
        )
    );
    assert_eq!(csv_err("", &d).1, CsvProblem::NoHeader);
    assert_eq!(csv_err("t,x,y\n", &d).1, CsvProblem::NoRows);
    assert_eq!(
        csv_err("t,x,x\n0,1,2\n", &d).1,
        CsvProblem::DuplicateColumn("x".into())
    );
    assert!(matches!(
        csv_err("t,a,b\n0,1,2\n", &d).1,
        CsvProblem::NoMarkers { .. }
    ));
    assert!(matches!(
        csv_err("t,x\n0,1\n", &d).1,
        CsvProblem::IncompleteMarker { .. }
    ));
    let bad_rate = CsvOptions {
        rate: Some(0.0),
        ..CsvOptions::default()
    };
    assert_eq!(
        csv_err("t,x,y\n0,1,2\n", &bad_rate).1,
        CsvProblem::BadRate(0.0)
    );
}

#[test]
fn csv_steps_of_whole_nominal_steps_are_missing_samples() {
    // A rig log writes one row for a run of skipped deadlines: two missed
    // samples between t = 0.01 and 0.04 (a step of three nominal steps).
    let text = "t,x,y,tau\n0,1,2,0.1\n0.01,1,2,0.2\n0.04,3,4,0.3\n0.05,3,4,0.3\n";
    let rec = csv(text, &CsvOptions::default());
    assert_eq!(rec.t.len(), 6);
    for (i, t) in rec.t.iter().enumerate() {
        assert!((t - 0.01 * i as f64).abs() < 1e-12, "t[{i}] = {t}");
    }
    let tcp = rec.marker("TCP").unwrap();
    assert!(tcp.is_present(1) && tcp.is_present(4));
    assert!(
        !tcp.is_present(2) && !tcp.is_present(3),
        "the missed samples are missing"
    );
    // The command in force is held over them.
    assert_eq!(rec.torque.unwrap(), vec![0.1, 0.2, 0.2, 0.2, 0.3, 0.3]);
    assert!((rec.rate - 100.0).abs() < 1e-9);
}

#[test]
fn csv_time_must_increase_uniformly() {
    let d = CsvOptions::default();
    let (line, p, msg) = csv_err("t,x,y\n0,1,2\n0.01,1,2\n0.01,1,2\n", &d);
    assert_eq!(line, 4);
    assert_eq!(
        p,
        CsvProblem::NonIncreasingTime {
            row: 3,
            t: 0.01,
            previous: 0.01
        }
    );
    assert!(msg.contains("row 3"), "{msg}");
    // A step of 1.5 nominal steps is no whole number of missing samples.
    let (line, p, _) = csv_err("# c\nt,x,y\n0,1,2\n0.01,1,2\n0.025,1,2\n0.035,1,2\n", &d);
    assert_eq!(line, 5);
    assert!(
        matches!(p, CsvProblem::NonUniformTime { row: 3, .. }),
        "{p:?}"
    );
    // Against a given rate.
    let at_50 = CsvOptions {
        rate: Some(50.0),
        ..CsvOptions::default()
    };
    let (_, p, _) = csv_err("t,x,y\n0,1,2\n0.01,1,2\n", &at_50);
    assert!(matches!(p, CsvProblem::NonUniformTime { row: 2, .. }));
    // Rounded time stamps within the tolerance are fine.
    let rec = csv("t,x,y\n0,1,2\n0.0010000001,1,2\n0.002,1,2\n", &d);
    assert!((rec.rate - 1000.0).abs() < 1e-6);
}

#[test]
fn csv_files_and_their_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    std::fs::write(&path, "t,x,y\r\n0,1,2\r\n0.5,1,oops\r\n").unwrap();
    let err = read_recording(&path, &CsvOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("run.csv:3:") && msg.contains("oops"), "{msg}");
    assert!(err.is_input());
    let missing = dir.path().join("none.c3d");
    let err = read_recording(&missing, &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, Error::ReadRecording { .. }));
    assert!(err.to_string().contains("none.c3d"));
}
