//! The exit contract on a table of bad and edge inputs across every
//! subcommand (`tests/edge_inputs.txt`): the exit code, one `error:` line that
//! holds every needle (the flag, the value, the file), no panic or abort, no
//! runaway (each case is killed after a deadline), every pre-existing output
//! untouched, and no temporary file left behind.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The pre-existing outputs (content `precious`), which no failure may touch.
const KEEP: [&str; 6] = [
    "keep.csv",
    "keep.png",
    "keep.gif",
    "keep.xml",
    "keep.toml",
    "file",
];

/// A case gets this long; a bad input is refused before any work.
const DEADLINE: Duration = Duration::from_secs(60);

struct Case {
    line: usize,
    code: i32,
    needles: Vec<String>,
    args: Vec<String>,
}

fn cases() -> Vec<Case> {
    let text = include_str!("edge_inputs.txt");
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|(i, l)| {
            let parts: Vec<&str> = l.splitn(3, " | ").collect();
            assert_eq!(parts.len(), 3, "edge_inputs.txt:{}: {l}", i + 1);
            Case {
                line: i + 1,
                code: parts[0].trim().parse().expect("an exit code"),
                needles: parts[1]
                    .split('&')
                    .map(str::trim)
                    .filter(|n| !n.is_empty())
                    .map(String::from)
                    .collect(),
                args: parts[2].split_whitespace().map(String::from).collect(),
            }
        })
        .collect()
}

/// The files every case starts with; `keep.*` must survive every failure.
fn fixtures(dir: &Path) {
    let recording = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/recordings/rig_tau0.05.csv"
    );
    fs::copy(recording, dir.join("rec.csv")).unwrap();
    let rec = fs::read_to_string(recording).unwrap();
    // One coordinate of 1e308 in the first data row.
    let mut lines: Vec<String> = rec.lines().map(String::from).collect();
    let header = lines[0].split(',').position(|c| c == "x").unwrap_or(1);
    let row = lines.iter().position(|l| !l.starts_with('#')).unwrap() + 1;
    let mut cells: Vec<String> = lines[row].split(',').map(String::from).collect();
    cells[header] = "1e308".into();
    lines[row] = cells.join(",");
    fs::write(dir.join("huge.csv"), lines.join("\n") + "\n").unwrap();
    fs::write(dir.join("empty.csv"), "").unwrap();
    fs::write(
        dir.join("nan.csv"),
        "torque,start,t,x,y,phi\n0.05,0,0,NaN,0.1,0\n0.05,0,0.1,inf,0.2,0.1\n",
    )
    .unwrap();
    fs::write(dir.join("targets_nan.csv"), "x,y\n0.05,-0.1\n0.1,\n").unwrap();
    fs::write(dir.join("targets_header.csv"), "x,y\n").unwrap();
    fs::write(dir.join("bad_type.toml"), "[chain]\nlinks = \"three\"\n").unwrap();
    fs::write(dir.join("unknown.toml"), "[chain]\nlenght = 0.06\n").unwrap();
    fs::write(
        dir.join("pegs.toml"),
        "[[obstacle]]\nx = 0.1\ny = 0.1\nradius = 0.01\n",
    )
    .unwrap();
    for keep in KEEP {
        fs::write(dir.join(keep), "precious\n").unwrap();
    }
    fs::create_dir(dir.join("adir")).unwrap();
    fs::create_dir(dir.join("adir.png")).unwrap();
}

/// Every path under `dir`, relative.
fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p.clone());
            }
            out.push(p.strip_prefix(dir).unwrap().to_path_buf());
        }
    }
    out.sort();
    out
}

/// Run one case; `Err` says what broke the contract.
fn check(case: &Case) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    fixtures(dir.path());
    let before = listing(dir.path());
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(&case.args)
        .current_dir(dir.path())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain the pipes while waiting, so a chatty case cannot block.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out_pipe.read_to_end(&mut v);
        v
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err_pipe.read_to_string(&mut s);
        s
    });
    let clock = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if clock.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("runaway: still running after {DEADLINE:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = out_reader.join().unwrap();
    let stderr = err_reader.join().unwrap();
    let mut problems = Vec::new();
    if stderr.contains("panicked") || stderr.contains("memory allocation") {
        problems.push("panic or abort".to_string());
    }
    match status.code() {
        Some(c) if c == case.code => {}
        other => problems.push(format!("exit {other:?}, expected {}", case.code)),
    }
    if case.code != 0 {
        let lines: Vec<&str> = stderr.lines().collect();
        if lines.len() != 1 || !lines[0].starts_with("error: ") {
            problems.push("not one `error:` line".into());
        }
        for n in &case.needles {
            if !stderr.contains(n.as_str()) {
                problems.push(format!("does not name `{n}`"));
            }
        }
        if !stdout.is_empty() {
            problems.push("wrote on stdout".into());
        }
        // Nothing created or removed, nothing overwritten.
        let after = listing(dir.path());
        if after != before {
            problems.push(format!("files changed: {before:?} -> {after:?}"));
        }
        for keep in KEEP {
            if fs::read_to_string(dir.path().join(keep)).ok().as_deref() != Some("precious\n") {
                problems.push(format!("{keep} was touched"));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{}; stderr: {}",
            problems.join(", "),
            stderr.trim()
        ))
    }
}

#[test]
fn every_bad_input_is_refused_by_the_contract() {
    let cases = cases();
    assert!(cases.len() >= 300, "{} cases", cases.len());
    let workers = 2;
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let cases = &cases;
                s.spawn(move || {
                    cases
                        .iter()
                        .skip(w)
                        .step_by(workers)
                        .filter_map(|c| {
                            check(c).err().map(|e| {
                                format!(
                                    "edge_inputs.txt:{} `hfm {}`: {e}",
                                    c.line,
                                    c.args.join(" ")
                                )
                            })
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} cases broke the contract:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
