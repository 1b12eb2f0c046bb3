//! Every figure function writes a non-empty file of the right size, and the
//! SVGs hold what the figure promises: the title, the legend labels, the
//! paths, and an ideal-workspace circle that is round (equal aspect).

use hfm_core::analysis::{trace, CyclePath, Raster, TraceOptions};
use hfm_core::control::evaluate::{evaluate, ControlOutcome, ControlScenario};
use hfm_core::control::montecarlo::Bands;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{Gains, LoopOptions};
use hfm_core::{Chain, State};
use hfm_plot::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn chain() -> Chain {
    Chain::paper_rig()
}

fn paths() -> &'static [CyclePath] {
    static P: OnceLock<Vec<CyclePath>> = OnceLock::new();
    P.get_or_init(|| {
        [0.03, 0.06, 0.09]
            .iter()
            .map(|&t| {
                trace(
                    &chain(),
                    &State::straight(3, 0.0),
                    t,
                    &TraceOptions::default(),
                )
                .unwrap()
            })
            .collect()
    })
}

fn control() -> &'static ControlOutcome {
    static C: OnceLock<ControlOutcome> = OnceLock::new();
    C.get_or_init(|| {
        evaluate(&ControlScenario {
            nominal: chain(),
            start: State::straight(3, 0.0),
            tau0: 0.04,
            desired_torque: 0.05,
            gains: Gains::DEFAULT,
            engage_angle: DEFAULT_ENGAGE_ANGLE,
            hold_angle: DEFAULT_HOLD_ANGLE,
            uncertainty: Uncertainty::paper(),
            seed: 1,
            loop_options: LoopOptions::default(),
            target: None,
            watch_angle: Some(150f64.to_radians()),
            threshold: 2e-3,
        })
        .unwrap()
    })
}

/// A raster covering the upper half disk.
fn half_disk() -> Raster {
    let mut r = Raster::new(100, chain().reach());
    let big = 2.0 * r.radius;
    r.fill_triangle([-big, 0.0], [big, 0.0], [0.0, big]);
    r
}

fn out(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

fn svg(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(80)]);
    s
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn count(s: &str, pat: &str) -> usize {
    s.matches(pat).count()
}

/// Points of every `<polyline>` with this stroke colour and width.
fn polylines(s: &str, stroke: &str, width: &str) -> Vec<Vec<(f64, f64)>> {
    s.split("<polyline")
        .skip(1)
        .filter(|p| {
            p.contains(&format!("stroke=\"{stroke}\""))
                && p.contains(&format!("stroke-width=\"{width}\""))
        })
        .map(|p| {
            let a = p.find("points=\"").unwrap() + 8;
            let e = a + p[a..].find('"').unwrap();
            p[a..e]
                .split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

#[test]
fn paths_figure_has_title_legend_paths_and_a_round_rim() {
    let dir = tempfile::tempdir().unwrap();
    let o = Options::with_caption(chain_caption(&chain()));
    let p = out(dir.path(), "paths.svg");
    paths_figure(&p, paths(), chain().reach(), &o).unwrap();
    let s = svg(&p);
    assert!(s.contains("First-cycle TCP paths, 3 constant torques from 0.03 N m to 0.09 N m"));
    assert!(s.contains("N = 3, L = 6 cm, m = 13 g"));
    for label in [
        ">\n0.03 N m\n<",
        ">\n0.06 N m\n<",
        ">\n0.09 N m\n<",
        "ideal workspace, R = 18 cm",
        "motor axis",
        "start",
        "x (cm)",
        "y (cm)",
    ] {
        assert!(s.contains(label), "missing {label}");
    }
    assert!(count(&s, "<polyline") > 10);
    // The rim (grey, 2 px) spans as many pixels across as up and down.
    let rims = polylines(&s, "#5A5A5A", "2");
    let rim = rims.iter().max_by_key(|r| r.len()).expect("a rim polyline");
    let (x0, x1) = rim
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = rim
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    assert!(x1 - x0 > 300.0, "{}", x1 - x0);
    assert!(
        ((x1 - x0) - (y1 - y0)).abs() <= 2.0,
        "rim {} x {} px",
        x1 - x0,
        y1 - y0
    );

    let png = out(dir.path(), "paths.png");
    paths_figure(
        &png,
        paths(),
        chain().reach(),
        &Options {
            size: Some((800, 700)),
            ..o
        },
    )
    .unwrap();
    assert_eq!(png_size(&png), (800, 700));
}

#[test]
fn many_paths_get_a_colour_bar_and_mirroring_flips_x() {
    let dir = tempfile::tempdir().unwrap();
    let many: Vec<CyclePath> = (0..14)
        .map(|i| {
            let mut p = paths()[i % 3].clone();
            p.torque = 0.01 * (i + 1) as f64;
            p
        })
        .collect();
    let p = out(dir.path(), "many.svg");
    paths_figure(&p, &many, chain().reach(), &Options::default()).unwrap();
    let s = svg(&p);
    assert!(s.contains("torque (N m)") && !s.contains(">\n0.05 N m\n<"));
    let plain = out(dir.path(), "plain.svg");
    let mirrored = out(dir.path(), "mirrored.svg");
    paths_figure(&plain, &paths()[..1], chain().reach(), &Options::default()).unwrap();
    let m = Options {
        mirror: true,
        ..Options::default()
    };
    paths_figure(&mirrored, &paths()[..1], chain().reach(), &m).unwrap();
    assert_ne!(svg(&plain), svg(&mirrored));
}

#[test]
fn workspace_panels_state_their_coverage() {
    let dir = tempfile::tempdir().unwrap();
    let r = half_disk();
    let expected = format!("{:.1} %", 100.0 * r.coverage());
    let tcp = start_tcp(&chain(), &State::straight(3, 0.0));
    let panels = vec![
        WorkspacePanel {
            raster: &r,
            label: "a) start 0 deg".into(),
            starts: vec![tcp],
            pegs: vec![],
        },
        WorkspacePanel {
            raster: &r,
            label: "b) again".into(),
            starts: vec![],
            pegs: vec![[-0.012, 0.09, 0.005]],
        },
    ];
    let p = out(dir.path(), "ws.svg");
    workspace_figure(&p, &panels, &Options::default()).unwrap();
    let s = svg(&p);
    assert!(
        s.contains(&format!("a) start 0 deg: coverage {expected}")),
        "{expected}"
    );
    assert!(s.contains("b) again: coverage"));
    assert!(s.contains("covered (100x100 cells)"));
    // The peg of panel b, filled in its colour, and its legend key.
    assert_eq!(count(&s, "#784820"), 2, "the peg and its key");
    assert!(s.contains(">\npeg\n<"));
    assert!(count(&s, "<rect") > 50);
    let png = out(dir.path(), "ws.png");
    workspace_figure(&png, &panels, &Options::default()).unwrap();
    assert_eq!(png_size(&png), (1120, 680));
}

#[test]
fn polar_figure_draws_bands_and_the_window_marker() {
    let dir = tempfile::tempdir().unwrap();
    let base = &paths()[1];
    let step = 1f64.to_radians();
    let mean: Vec<[f64; 2]> = base.profile_points(step);
    let bands = Bands {
        phi: (0..mean.len()).map(|k| k as f64 * step).collect(),
        spread: vec![2e-3; mean.len()],
        mean,
        max_spread: 2e-3,
        mean_spread: 2e-3,
        runs: vec![],
    };
    let mut series: Vec<PolarSeries> = paths().iter().map(PolarSeries::from_path).collect();
    series.push(PolarSeries::from_bands(
        "0.06 N m, 50 runs",
        Some(0.06),
        &bands,
    ));
    let p = out(dir.path(), "polar.svg");
    polar_figure(
        &p,
        &series,
        chain().reach(),
        Some(177f64.to_radians()),
        &Options::default(),
    )
    .unwrap();
    let s = svg(&p);
    for label in [
        "mean ± spread",
        "0.06 N m, 50 runs",
        "non-intersecting up to 177°",
        "± spread",
        "polar angle swept φ (deg)",
        "TCP radius r (cm)",
        ">\n360\n<",
    ] {
        assert!(s.contains(label), "missing {label}");
    }
    assert!(count(&s, "<polygon") >= 1 && count(&s, "<polyline") >= 4);
    let png = out(dir.path(), "polar.png");
    polar_figure(&png, &series, chain().reach(), None, &Options::default()).unwrap();
    assert_eq!(png_size(&png), (1240, 720));
}

/// A negative torque's curve lies on its mirror's (issue 14: Fig. 7 showed
/// only one of each pair): it is drawn dashed, as many short segments.
#[test]
fn polar_figure_draws_negative_torques_dashed_over_their_mirror() {
    let dir = tempfile::tempdir().unwrap();
    let lines = |torque: f64| {
        let solid = PolarSeries::from_path(&paths()[1]);
        let mirror = PolarSeries {
            label: format!("{torque} N m"),
            torque: Some(torque),
            ..solid.clone()
        };
        let p = out(dir.path(), &format!("polar{torque}.svg"));
        polar_figure(
            &p,
            &[solid, mirror],
            chain().reach(),
            None,
            &Options::default(),
        )
        .unwrap();
        count(&svg(&p), "<polyline")
    };
    let (both_solid, one_dashed) = (lines(0.07), lines(-0.07));
    assert!(
        one_dashed > both_solid + 20,
        "dashed: {one_dashed} polylines, solid: {both_solid}"
    );
}

#[test]
fn control_figure_with_and_without_details() {
    let dir = tempfile::tempdir().unwrap();
    let c = control();
    let view = ControlView {
        closed: &c.closed_record,
        open: Some(&c.open_record),
        desired: &c.desired,
        target: Some([0.1, 0.0]),
        radius: chain().reach(),
        details: true,
    };
    let p = out(dir.path(), "control.svg");
    control_figure(&p, &view, &Options::default()).unwrap();
    let s = svg(&p);
    for label in [
        "Closed loop vs desired path (0.05 N m), feed-forward 0.04 N m, target (10, 0) cm",
        "desired",
        "closed loop",
        "open loop",
        "radial error (mm)",
        "torque (N m)",
        "time t (s)",
    ] {
        assert!(s.contains(label), "missing {label}");
    }
    let png = out(dir.path(), "control.png");
    let simple = ControlView {
        details: false,
        open: None,
        ..view
    };
    control_figure(&png, &simple, &Options::default()).unwrap();
    assert_eq!(png_size(&png), (860, 900));
}

#[test]
fn a_narrow_figure_wraps_its_title_and_legend() {
    let dir = tempfile::tempdir().unwrap();
    let c = control();
    let view = ControlView {
        closed: &c.closed_record,
        open: Some(&c.open_record),
        desired: &c.desired,
        target: Some([0.1, 0.0]),
        radius: chain().reach(),
        details: false,
    };
    let p = out(dir.path(), "narrow.svg");
    let o = Options {
        size: Some((520, 640)),
        ..Options::default()
    };
    control_figure(&p, &view, &o).unwrap();
    let s = svg(&p);
    // Every legend label is drawn, and no text starts outside the image.
    for label in [
        "desired",
        "closed loop",
        "open loop",
        "target",
        "motor axis",
    ] {
        assert!(s.contains(&format!(">\n{label}\n<")), "missing {label}");
    }
    for t in s.split("<text x=\"").skip(1) {
        let x: f64 = t[..t.find('"').unwrap()].parse().unwrap();
        assert!((0.0..=520.0).contains(&x), "text at x = {x}");
    }
    // The title was split over lines (this figure has no other bold text).
    assert!(count(&s, "font-weight=\"bold\"") >= 2);
    let png = out(dir.path(), "narrow.png");
    control_figure(&png, &view, &o).unwrap();
    assert_eq!(png_size(&png), (520, 640));
    if let Ok(keep) = std::env::var("HFM_PLOT_KEEP") {
        std::fs::copy(&png, Path::new(&keep).join("narrow.png")).unwrap();
    }
}

#[test]
fn snapshots_animation_and_frames() {
    let dir = tempfile::tempdir().unwrap();
    let ch = chain();
    let times: Vec<f64> = (0..5).map(|k| 0.03 * k as f64).collect();
    // The data comes from the core (hfm-plot draws data only).
    let start = State::straight(3, 0.0);
    let solver = hfm_core::SolverOptions::default();
    let frames = hfm_core::analysis::frames_at(&ch, &start, 0.05, &times, &solver).unwrap();
    let th0 = vec![start.theta.clone()];
    assert_eq!(joint_positions(&ch, &th0).unwrap()[0], frames[0]);
    assert_eq!(frames.len(), 5);
    assert!(frames.iter().all(|f| f.len() == 4 && f[0] == [0.0, 0.0]));
    // The last joint is the TCP: at t = 0 the chain hangs straight down.
    assert!((frames[0][3][1] + ch.reach()).abs() < 1e-12);
    let path: Vec<[f64; 2]> = frames.iter().map(|f| f[3]).collect();
    let snaps = Snapshots {
        frames: &frames,
        times: Some(&times),
        path: Some(&path),
        target: Some([0.05, -0.1]),
        radius: ch.reach(),
    };
    let p = out(dir.path(), "snap.svg");
    snapshots_figure(&p, &snaps, &Options::default()).unwrap();
    let s = svg(&p);
    assert!(s.contains("5 overlaid snapshots of the chain, t = 0 to 0.12 s"));
    assert!(s.contains("target") && s.contains("TCP path"));
    // Joints as circles (2 inner joints x 5 frames, fill and edge), faded.
    assert!(count(&s, "<circle") >= 20);
    assert!(s.contains("opacity=\"0.18"));
    let png = out(dir.path(), "snap.png");
    snapshots_figure(&png, &snaps, &Options::default()).unwrap();
    assert_eq!(png_size(&png), (1040, 860));
    // The scene's pegs: none without them, each filled in its colour with a
    // legend key with them (and likewise on the paths figure).
    assert_eq!(count(&s, "#784820"), 0);
    let pegged = Options {
        pegs: vec![[-0.012, 0.09, 0.005], [0.05, 0.05, 0.004]],
        ..Options::default()
    };
    let pp = out(dir.path(), "snap_pegs.svg");
    snapshots_figure(&pp, &snaps, &pegged).unwrap();
    let sp = svg(&pp);
    assert_eq!(count(&sp, "#784820"), 3, "two pegs and the key");
    assert!(sp.contains(">\npeg\n<"));
    let pa = out(dir.path(), "paths_pegs.svg");
    paths_figure(&pa, &paths()[..1], ch.reach(), &pegged).unwrap();
    assert_eq!(count(&svg(&pa), "#784820"), 3);

    let anim = Animation {
        frames: &frames,
        times: Some(&times),
        desired: Some(&path),
        target: None,
        radius: ch.reach(),
        frame_delay_ms: 50,
    };
    let gif = out(dir.path(), "a.gif");
    animation_gif(
        &gif,
        &anim,
        &Options {
            size: Some((320, 340)),
            ..Options::default()
        },
    )
    .unwrap();
    let b = std::fs::read(&gif).unwrap();
    assert_eq!(&b[..6], b"GIF89a");
    assert_eq!(u16::from_le_bytes([b[6], b[7]]), 320);
    // One image descriptor (preceded by a graphic control extension) per frame.
    assert_eq!(b.windows(3).filter(|w| w == &[0x21, 0xF9, 0x04]).count(), 5);
    let written = frame_sequence(
        dir.path().join("frames"),
        "f",
        Format::Svg,
        &anim,
        &Options::default(),
    )
    .unwrap();
    assert_eq!(written.len(), 5);
    assert!(written[4].ends_with("f_0004.svg"));
    assert!(svg(&written[2]).contains("t = 0.060 s"));
}

#[test]
fn fit_figure_shows_both_panels() {
    let dir = tempfile::tempdir().unwrap();
    let p = &paths()[0];
    let t: Vec<f64> = p.t.iter().step_by(10).copied().collect();
    let fitted: Vec<[f64; 2]> = (0..p.len()).step_by(10).map(|i| [p.x[i], p.y[i]]).collect();
    let mut recorded: Vec<[f64; 2]> = fitted
        .iter()
        .enumerate()
        .map(|(k, q)| [q[0] + 1e-3 * ((k % 7) as f64 - 3.0) / 3.0, q[1]])
        .collect();
    recorded[5] = [f64::NAN; 2];
    let series = [FitSeries {
        label: "0.03 N m",
        t: &t,
        recorded: &recorded,
        fitted: &fitted,
    }];
    let f = out(dir.path(), "fit.svg");
    fit_figure(&f, &series, &Options::with_caption("b = 1.5e-4")).unwrap();
    let s = svg(&f);
    for label in [
        "Identification: 1 recording against the fitted model",
        "recorded 0.03 N m",
        "fitted model",
        "residual (mm)",
        "rms residual",
    ] {
        assert!(s.contains(label), "missing {label}");
    }
    let png = out(dir.path(), "fit.png");
    fit_figure(&png, &series, &Options::default()).unwrap();
    assert_eq!(png_size(&png), (1440, 760));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let r = chain().reach();
    assert!(matches!(
        paths_figure(out(dir.path(), "x.jpg"), paths(), r, &Options::default()),
        Err(PlotError::UnsupportedFormat { .. })
    ));
    assert!(matches!(
        paths_figure(out(dir.path(), "x.svg"), &[], r, &Options::default()),
        Err(PlotError::NoData { .. })
    ));
    assert!(matches!(
        paths_figure(out(dir.path(), "x.svg"), paths(), -1.0, &Options::default()),
        Err(PlotError::InvalidOption {
            field: "radius",
            ..
        })
    ));
    let bad = PolarSeries {
        label: "bad".into(),
        torque: None,
        phi: vec![0.0, 1.0],
        r: vec![0.1],
        spread: None,
    };
    assert!(matches!(
        polar_figure(
            out(dir.path(), "p.svg"),
            &[bad],
            r,
            None,
            &Options::default()
        ),
        Err(PlotError::SizeMismatch {
            field: "PolarSeries.r",
            got: 1,
            expected: 2
        })
    ));
    let frames = vec![vec![[0.0, 0.0], [0.0, -r]]];
    let anim = Animation {
        frames: &frames,
        times: None,
        desired: None,
        target: None,
        radius: r,
        frame_delay_ms: 50,
    };
    assert!(matches!(
        animation_gif(out(dir.path(), "a.png"), &anim, &Options::default()),
        Err(PlotError::UnsupportedFormat { .. })
    ));
    assert!(matches!(
        joint_positions(&chain(), &[vec![0.0; 2]]),
        Err(PlotError::SizeMismatch {
            field: "theta",
            got: 2,
            expected: 3
        })
    ));
    assert!(matches!(
        paths_figure(
            out(dir.path(), "x.png"),
            paths(),
            r,
            &Options {
                size: Some((0, 10)),
                ..Options::default()
            }
        ),
        Err(PlotError::InvalidOption { field: "size", .. })
    ));
    // A missing directory is reported, not a panic.
    assert!(paths_figure(
        dir.path().join("no/such/dir/x.svg"),
        paths(),
        r,
        &Options::default()
    )
    .is_err());
}

/// The RGB pixels of a PNG file, with its width.
fn png_pixels(bytes: &[u8]) -> (usize, Vec<[u8; 3]>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    let px = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width as usize, px)
}

fn hex(c: &str) -> [u8; 3] {
    let v = |i: usize| u8::from_str_radix(&c[1 + 2 * i..3 + 2 * i], 16).unwrap();
    [v(0), v(1), v(2)]
}

/// Issue 14: the PNGs were drawn by plotters' bitmap backend without
/// anti-aliasing (Figs. 3, 6, 7 stair-stepped). Now the PNG is the SVG
/// rasterized: beside a path's vertices (from the SVG) there are pixels
/// that blend the path's colour with the white background.
#[test]
fn png_lines_are_anti_aliased_like_the_svg() {
    let one = &paths()[1..2];
    let o = Options {
        size: Some((900, 800)),
        ..Options::default()
    };
    let view = PathsView {
        paths: one,
        radius: chain().reach(),
    };
    let s = String::from_utf8(render(&view, Format::Svg, &o).unwrap()).unwrap();
    let png = render(&view, Format::Png, &o).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let (w, px) = png_pixels(&png);
    assert_eq!((w, px.len() / w), (900, 800));
    // The path: the longest 2-px polyline that is neither grey nor black.
    let lines: Vec<(String, Vec<(f64, f64)>)> = s
        .split("<polyline")
        .skip(1)
        .filter(|p| p.contains("stroke-width=\"2\""))
        .filter_map(|p| {
            let a = p.find("stroke=\"#")? + 8;
            let c = p[a..a + 7].to_owned();
            let [r, g, b] = hex(&c);
            (r != g || g != b).then(|| (c.clone(), polylines(&s, &c, "2").concat()))
        })
        .collect();
    let (colour, pts) = lines.iter().max_by_key(|l| l.1.len()).expect("a path");
    assert!(pts.len() > 50, "{} points", pts.len());
    let c = hex(colour);
    // Is `p` the colour `a c + (1 - a) white` for some a in (0.15, 0.85)?
    let blend = |p: [u8; 3]| -> bool {
        let a: Vec<f64> = (0..3)
            .filter(|&k| c[k] < 200)
            .map(|k| (255.0 - p[k] as f64) / (255.0 - c[k] as f64))
            .collect();
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        (0.15..0.85).contains(&mean)
            && (0..3).all(|k| {
                let want = mean * c[k] as f64 + (1.0 - mean) * 255.0;
                (p[k] as f64 - want).abs() <= 6.0
            })
    };
    let solid = |p: [u8; 3]| (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= 2);
    let (mut with_blend, mut with_solid) = (0, 0);
    for &(x, y) in pts.iter() {
        let (x, y) = (x.round() as i64, y.round() as i64);
        let near: Vec<[u8; 3]> = (-3..=3)
            .flat_map(|dy| (-3..=3).map(move |dx| (x + dx, y + dy)))
            .filter(|&(i, j)| i >= 0 && j >= 0 && (i as usize) < w && (j as usize) < 800)
            .map(|(i, j)| px[j as usize * w + i as usize])
            .collect();
        with_blend += near.iter().any(|p| blend(*p)) as usize;
        with_solid += near.iter().any(|p| solid(*p)) as usize;
    }
    let n = pts.len();
    assert!(
        with_solid * 10 >= n * 9,
        "the line is drawn: {with_solid} of {n}"
    );
    assert!(
        with_blend * 10 >= n * 8,
        "anti-aliased edges beside {with_blend} of {n} vertices"
    );
}

/// Issue 14: Fig. 7 showed a stray fragment at phi = 0 near the rim: the
/// backward dip at the start of each path, clipped at 0 deg. The series now
/// begins on the main forward sweep, whose radius near 0 deg is far inside
/// the rim (the chain is folded back there; MODEL.md: 6-10 cm for these torques).
#[test]
fn polar_paths_start_on_the_forward_sweep_without_the_backward_dip() {
    let r_max = chain().reach();
    for p in paths() {
        let s = PolarSeries::from_path(p);
        let near_rim_at_start = s
            .phi
            .iter()
            .zip(&s.r)
            .filter(|(a, r)| a.to_degrees() < 10.0 && **r > 0.9 * r_max)
            .count();
        assert_eq!(near_rim_at_start, 0, "torque {}", p.torque);
        assert!(s.phi[0] <= 0.0, "starts at its least angle: {}", s.phi[0]);
    }
}
