//! Reading run folders, statistics over seeds, charts and errors, on synthetic runs written into
//! a temporary folder.

use std::fs;
use std::path::{Path, PathBuf};

use srdqn_plot::{
    Band, ChartOptions, Curve, CurveSpec, Metric, PlotError, Run, draw_chart, eval_series,
    group_by_label, train_series,
};

/// Test data: the headers of a run folder's evals.csv and of bench/sb3_dqn.py's CSV.
const EVALS_HEADER: &str = "step,mean_return,std_return,mean_length,success_rate";
const SB3_HEADER: &str = "step,mean_return,success_rate";

const EPISODES_HEADER: &str = "step,episode,return,discounted_return,length,epsilon,mean_loss,\
mean_max_q,terminated,advised_share,followed_share,advisor_ms,wall_time";

/// A fresh, empty folder for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("srdqn-plot-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// Writes a run folder as `srdqn train` does: `evals` as (step, mean_return), `episodes` as
/// (end step, return); mean_loss and mean_max_q are left empty on the first episode.
fn write_run(dir: &Path, name: &str, evals: &[(u64, f64)], episodes: &[(u64, f64)]) -> PathBuf {
    let run = dir.join(name);
    fs::create_dir_all(&run).unwrap();
    let mut e = format!("{EVALS_HEADER}\n");
    for (step, r) in evals {
        e += &format!("{step},{r},0.1,40,0.5\n");
    }
    fs::write(run.join("evals.csv"), e).unwrap();
    let mut t = format!("{EPISODES_HEADER}\n");
    for (i, (step, r)) in episodes.iter().enumerate() {
        let (loss, q) = if i == 0 { ("", "") } else { ("0.01", "0.5") };
        t += &format!(
            "{step},{},{r},0.5,10,0.9,{loss},{q},1,0.5,0.25,0.1,0.01\n",
            i + 1
        );
    }
    fs::write(run.join("episodes.csv"), t).unwrap();
    run
}

fn write_sb3(dir: &Path, name: &str, evals: &[(u64, f64)]) -> PathBuf {
    let path = dir.join(name);
    let mut s = format!("{SB3_HEADER}\n");
    for (step, r) in evals {
        s += &format!("{step},{r},0.5\n");
    }
    fs::write(&path, s).unwrap();
    path
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn eval_mean_and_std_over_seeds() {
    let tmp = TempDir::new("eval-stats");
    let a0 = write_run(tmp.path(), "a0", &[(10, 1.0), (20, 3.0)], &[]);
    let a1 = write_run(tmp.path(), "a1", &[(10, 3.0), (20, 5.0)], &[]);
    let a2 = write_run(tmp.path(), "a2", &[(10, 5.0)], &[]);
    let curve = Curve::load("A", &[a0, a1, a2]).unwrap();
    let s = eval_series(&curve);
    assert_eq!(s.label, "A");
    assert_eq!(s.runs, 3);
    assert_eq!(s.points.len(), 2);
    let p = s.points[0];
    // Step 10: values 1, 3, 5: mean 3, population variance (4 + 0 + 4) / 3.
    assert_eq!((p.step, p.n), (10.0, 3));
    assert!(close(p.mean, 3.0));
    assert!(close(p.std, (8.0f64 / 3.0).sqrt()));
    assert_eq!((p.min, p.max), (1.0, 5.0));
    // Step 20: only two runs got there: 3 and 5.
    let q = s.points[1];
    assert_eq!((q.step, q.n), (20.0, 2));
    assert!(close(q.mean, 4.0) && close(q.std, 1.0));
    // The last step that every run reached is step 10.
    assert_eq!(s.last_complete().map(|p| p.step), Some(10.0));
    // Each run's own points are kept for thin per-run lines.
    assert_eq!(s.per_run[0], [(10.0, 1.0), (20.0, 3.0)]);
    assert_eq!(s.per_run[2], [(10.0, 5.0)]);
}

#[test]
fn runs_are_grouped_by_label_in_order_of_first_appearance() {
    let tmp = TempDir::new("group");
    let x = write_run(tmp.path(), "x", &[(5, 1.0)], &[]);
    let y = write_run(tmp.path(), "y", &[(5, 2.0)], &[]);
    let z = write_sb3(tmp.path(), "z.csv", &[(5, 4.0)]);
    let labelled = vec![
        ("B".to_string(), Run::load(&x).unwrap()),
        ("A".to_string(), Run::load(&z).unwrap()),
        ("B".to_string(), Run::load(&y).unwrap()),
    ];
    let curves = group_by_label(labelled);
    let labels: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["B", "A"]);
    let sources: Vec<&Path> = curves[0].runs.iter().map(|r| r.source.as_path()).collect();
    assert_eq!(sources, [x.as_path(), y.as_path()]);
    assert!(close(eval_series(&curves[0]).points[0].mean, 1.5));
    assert!(close(eval_series(&curves[1]).points[0].mean, 4.0));
}

#[test]
fn sb3_csv_is_a_run_without_training_episodes() {
    let tmp = TempDir::new("sb3");
    let path = write_sb3(tmp.path(), "sb3-seed0.csv", &[(20000, 0.0), (40000, 0.25)]);
    let run = Run::load(&path).unwrap();
    assert_eq!(run.evals.len(), 2);
    assert_eq!(run.evals[1].step, 40000);
    assert!(close(run.evals[1].mean_return, 0.25));
    assert!(run.episodes.is_empty());
    let curve = Curve::load("SB3", &[path]).unwrap();
    assert!(train_series(&curve, 10).points.is_empty());
}

#[test]
fn training_returns_are_binned_per_run_then_averaged_over_runs() {
    let tmp = TempDir::new("train-bins");
    // Steps 1..=100 in two bins: 1..=50 and 51..=100.
    let r0 = write_run(
        tmp.path(),
        "r0",
        &[(100, 0.0)],
        &[(25, 1.0), (50, 3.0), (75, 5.0), (100, 7.0)],
    );
    let r1 = write_run(tmp.path(), "r1", &[(100, 0.0)], &[(50, 0.0), (100, 2.0)]);
    let curve = Curve::load("T", &[r0, r1]).unwrap();
    let s = train_series(&curve, 2);
    assert_eq!(s.points.len(), 2);
    // Bin 1: run means 2 and 0; bin 2: run means 6 and 2. Points at bin centres.
    let (b0, b1) = (s.points[0], s.points[1]);
    assert_eq!((b0.step, b0.n), (25.0, 2));
    assert!(close(b0.mean, 1.0) && close(b0.std, 1.0));
    assert_eq!((b1.step, b1.n), (75.0, 2));
    assert!(close(b1.mean, 4.0) && close(b1.std, 2.0));
    assert_eq!((b1.min, b1.max), (2.0, 6.0));
    assert_eq!(s.per_run[0], [(25.0, 2.0), (75.0, 6.0)]);
    assert_eq!(s.per_run[1], [(25.0, 0.0), (75.0, 2.0)]);
}

#[test]
fn empty_training_bins_are_left_out() {
    let tmp = TempDir::new("train-gaps");
    let r = write_run(tmp.path(), "r", &[], &[(10, 1.0), (100, 3.0)]);
    let s = train_series(&Curve::load("G", &[r]).unwrap(), 10);
    let steps: Vec<f64> = s.points.iter().map(|p| p.step).collect();
    assert_eq!(steps, [5.0, 95.0]);
    assert_eq!(s.points[0].n, 1);
    assert_eq!(s.points[0].std, 0.0);
}

#[test]
fn a_half_written_last_line_is_skipped() {
    let tmp = TempDir::new("partial");
    let run = write_run(tmp.path(), "r", &[(10, 1.0)], &[]);
    let evals = run.join("evals.csv");
    let mut text = fs::read_to_string(&evals).unwrap();
    text += "20,0.";
    fs::write(&evals, text).unwrap();
    let loaded = Run::load(&run).unwrap();
    assert_eq!(loaded.evals.len(), 1);
}

fn curves_for_charts(tmp: &TempDir) -> Vec<Curve> {
    let s0 = write_run(
        tmp.path(),
        "srdqn-seed0",
        &[(100, 0.2), (200, 0.6), (300, 0.9)],
        &[(30, 0.0), (90, 0.3), (160, 0.5), (300, 0.8)],
    );
    let s1 = write_run(
        tmp.path(),
        "srdqn-seed1",
        &[(100, 0.1), (200, 0.5), (300, 0.95)],
        &[(50, 0.1), (120, 0.4), (250, 0.9)],
    );
    let d0 = write_run(
        tmp.path(),
        "dqn-seed0",
        &[(100, 0.0), (200, 0.1), (300, 0.3)],
        &[(60, 0.0), (200, 0.1), (300, 0.2)],
    );
    vec![
        Curve::load("SR-DQN & co", &[s0, s1]).unwrap(),
        Curve::load("Plain DQN", &[d0]).unwrap(),
    ]
}

#[test]
fn png_chart_is_written_atomically_and_is_a_png() {
    let tmp = TempDir::new("png");
    let curves = curves_for_charts(&tmp);
    let out_dir = tmp.path().join("figures");
    fs::create_dir_all(&out_dir).unwrap();
    for metric in [Metric::Eval, Metric::Train] {
        let series: Vec<_> = curves.iter().map(|c| metric.series(c, 100)).collect();
        let out = out_dir.join(format!("{}.png", metric.name()));
        draw_chart(&series, &ChartOptions::for_metric(metric), metric, &out).unwrap();
        let bytes = fs::read(&out).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: width and height as asked.
        assert_eq!(&bytes[12..16], b"IHDR");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 900);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 540);
    }
    // Nothing but the two charts is left behind (no temporary files).
    let mut names: Vec<String> = fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["eval.png", "train.png"]);
}

#[test]
fn svg_chart_has_legend_labels_and_axis_labels() {
    let tmp = TempDir::new("svg");
    let curves = curves_for_charts(&tmp);
    let series: Vec<_> = curves.iter().map(eval_series).collect();
    let out = tmp.path().join("curves.SVG");
    let mut options = ChartOptions::for_metric(Metric::Eval);
    options.title = "Synthetic doorkey".into();
    options.band = Band::MinMax;
    draw_chart(&series, &options, Metric::Eval, &out).unwrap();
    let svg = fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
    // The legend escapes '&' as XML needs.
    assert!(svg.contains("SR-DQN &amp; co (2 runs)"));
    assert!(svg.contains("Plain DQN (1 run)"));
    assert!(svg.contains("Synthetic doorkey"));
    assert!(svg.contains("env steps"));
    assert!(svg.contains("greedy return"));
    assert!(svg.contains("band: min to max"));
    assert!(!svg.contains("thin lines"));
    // With single runs shown: one more line per run (three runs in all).
    options.show_runs = true;
    draw_chart(&series, &options, Metric::Eval, &out).unwrap();
    let with_runs = fs::read_to_string(&out).unwrap();
    assert!(with_runs.contains("thin lines: single runs"));
    assert_eq!(
        with_runs.matches("<polyline").count(),
        svg.matches("<polyline").count() + 3
    );
}

#[test]
fn a_chart_with_no_data_is_an_error_and_writes_nothing() {
    let tmp = TempDir::new("nodata");
    let sb3 = write_sb3(tmp.path(), "sb3.csv", &[(10, 1.0)]);
    let curve = Curve::load("SB3", &[sb3]).unwrap();
    let out = tmp.path().join("train.png");
    let err = draw_chart(
        &[train_series(&curve, 100)],
        &ChartOptions::for_metric(Metric::Train),
        Metric::Train,
        &out,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            PlotError::NoData {
                metric: "train",
                ..
            }
        ),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn unknown_extension_and_tiny_size_are_errors() {
    let tmp = TempDir::new("options");
    let curves = curves_for_charts(&tmp);
    let series = vec![eval_series(&curves[0])];
    let options = ChartOptions::for_metric(Metric::Eval);
    let jpg = tmp.path().join("c.jpg");
    let err = draw_chart(&series, &options, Metric::Eval, &jpg).unwrap_err();
    assert!(err.to_string().contains(".png or .svg"), "{err}");
    let tiny = ChartOptions {
        width: 10,
        ..options
    };
    let err = draw_chart(&series, &tiny, Metric::Eval, &tmp.path().join("c.png")).unwrap_err();
    assert!(err.to_string().contains("10x540"), "{err}");
}

#[test]
fn a_bad_number_names_file_line_and_column() {
    let tmp = TempDir::new("bad-number");
    let run = write_run(tmp.path(), "r", &[(10, 1.0), (20, 2.0)], &[]);
    let evals = run.join("evals.csv");
    let text = fs::read_to_string(&evals)
        .unwrap()
        .replace("20,2,", "20,two,");
    fs::write(&evals, text).unwrap();
    let err = Run::load(&run).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}:3:2: mean_return \"two\"", evals.display())),
        "{msg}"
    );
    assert!(matches!(
        err,
        PlotError::Field {
            line: 3,
            column: 2,
            ..
        }
    ));
}

#[test]
fn a_bad_episode_line_names_episodes_csv() {
    let tmp = TempDir::new("bad-episodes");
    let run = write_run(tmp.path(), "r", &[(10, 1.0)], &[(5, 1.0), (10, 0.5)]);
    let episodes = run.join("episodes.csv");
    let mut text = fs::read_to_string(&episodes).unwrap();
    text += "15,3,0.5\n";
    fs::write(&episodes, text).unwrap();
    let msg = Run::load(&run).unwrap_err().to_string();
    assert_eq!(
        msg,
        format!("{}:4: 3 fields, the header has 13", episodes.display())
    );
    // A negative step is not a step count.
    let text = fs::read_to_string(&episodes)
        .unwrap()
        .replace("15,3,0.5\n", "-15,3,0.5,0,1,0,,,0,0,0,0,0\n");
    fs::write(&episodes, text).unwrap();
    let msg = Run::load(&run).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:4:1: step \"-15\"", episodes.display())),
        "{msg}"
    );
}

#[test]
fn non_finite_values_are_rejected() {
    let tmp = TempDir::new("nan");
    let path = tmp.path().join("sb3.csv");
    fs::write(&path, format!("{SB3_HEADER}\n10,0.5,0\n20,NaN,0\n")).unwrap();
    let msg = Run::load(&path).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:3:2:", path.display())),
        "{msg}"
    );
}

#[test]
fn unknown_headers_and_non_runs_are_errors() {
    let tmp = TempDir::new("headers");
    let path = tmp.path().join("other.csv");
    fs::write(&path, "time,value\n1,2\n").unwrap();
    let msg = Run::load(&path).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:1: no column \"step\"", path.display())),
        "{msg}"
    );
    let empty = tmp.path().join("empty.csv");
    fs::write(&empty, "").unwrap();
    let msg = Run::load(&empty).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}:1: empty file", empty.display())),
        "{msg}"
    );
    let folder = tmp.path().join("not-a-run");
    fs::create_dir_all(&folder).unwrap();
    let err = Run::load(&folder).unwrap_err();
    assert!(matches!(err, PlotError::NotARun { .. }), "{err}");
    let missing = tmp.path().join("missing");
    assert!(matches!(
        Run::load(&missing).unwrap_err(),
        PlotError::Io { .. }
    ));
}

#[test]
fn curve_specs_list_paths_and_expand_prefixes() {
    let tmp = TempDir::new("spec");
    let dir = tmp.path();
    write_run(dir, "srdqn-seed1", &[(1, 0.0)], &[]);
    write_run(dir, "srdqn-seed0", &[(1, 0.0)], &[]);
    write_run(dir, "dqn-seed0", &[(1, 0.0)], &[]);
    fs::write(dir.join("srdqn-seed0.log"), "log").unwrap();
    fs::create_dir_all(dir.join("srdqn-seed2")).unwrap(); // started, no evals.csv yet
    write_sb3(dir, "srdqn-sb3.csv", &[(1, 0.0)]);
    let d = dir.display();

    let spec = CurveSpec::parse(&format!("SR-DQN={d}/srdqn-seed*")).unwrap();
    assert_eq!(spec.label, "SR-DQN");
    assert_eq!(
        spec.paths,
        [dir.join("srdqn-seed0"), dir.join("srdqn-seed1")]
    );

    let spec = CurveSpec::parse(&format!("S={d}/srdqn*,{d}/dqn-seed0")).unwrap();
    assert_eq!(
        spec.paths,
        [
            dir.join("srdqn-sb3.csv"),
            dir.join("srdqn-seed0"),
            dir.join("srdqn-seed1"),
            dir.join("dqn-seed0"),
        ]
    );

    let spec = CurveSpec::parse("A=x,y").unwrap();
    assert_eq!(spec.paths, [PathBuf::from("x"), PathBuf::from("y")]);

    // `*` anywhere in the last component.
    let spec = CurveSpec::parse(&format!("A={d}/*seed0")).unwrap();
    assert_eq!(spec.paths, [dir.join("dqn-seed0"), dir.join("srdqn-seed0")]);

    for bad in [
        "no-label".to_string(),
        "=x".to_string(),
        "A=x,,y".to_string(),
        format!("A={d}/ppo*"),
        format!("A={d}/*/seed*"),
    ] {
        assert!(
            matches!(CurveSpec::parse(&bad), Err(PlotError::Spec { .. })),
            "{bad}"
        );
    }
}

#[test]
fn curve_specs_expand_stars_in_the_middle_of_a_path() {
    // A sweep's folders: OUT/VARIANT/AXES/seedN (docs/sweeps.md).
    let tmp = TempDir::new("spec-mid");
    let dir = tmp.path();
    for axes in ["agent.gamma=0.9", "agent.gamma=0.99"] {
        for variant in ["dqn", "srdqn"] {
            for seed in ["seed0", "seed1"] {
                write_run(&dir.join(variant).join(axes), seed, &[(1, 0.0)], &[]);
            }
        }
    }
    write_run(&dir.join("srdqn/.hidden"), "seed0", &[(1, 0.0)], &[]);
    fs::write(dir.join("srdqn/notes.txt"), "not a folder").unwrap();
    let d = dir.display();
    let spec = CurveSpec::parse(&format!("SR-DQN={d}/srdqn/*/seed*")).unwrap();
    let g = |axes: &str, seed: &str| dir.join("srdqn").join(axes).join(seed);
    assert_eq!(
        spec.paths,
        [
            g("agent.gamma=0.9", "seed0"),
            g("agent.gamma=0.9", "seed1"),
            g("agent.gamma=0.99", "seed0"),
            g("agent.gamma=0.99", "seed1"),
        ]
    );
    // Stars in several components, and a fixed last component.
    let spec = CurveSpec::parse(&format!("S={d}/*/agent.gamma=0.9*/seed1")).unwrap();
    assert_eq!(spec.paths.len(), 4, "{:?}", spec.paths);
    assert!(spec.paths.iter().all(|p| p.ends_with("seed1")));
    let spec = CurveSpec::parse(&format!("S={d}/*/agent.gamma=0.99/seed0")).unwrap();
    assert_eq!(
        spec.paths,
        [
            dir.join("dqn/agent.gamma=0.99/seed0"),
            dir.join("srdqn/agent.gamma=0.99/seed0"),
        ]
    );
    match CurveSpec::parse(&format!("S={d}/ppo/*/seed*")) {
        Err(PlotError::Spec { message, .. }) => {
            assert!(message.contains("matches no run"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_curve_keeps_its_colour_when_an_earlier_curve_has_no_data() {
    let tmp = TempDir::new("colours");
    let sb3 = write_sb3(tmp.path(), "sb3.csv", &[(10, 1.0)]);
    let run = write_run(tmp.path(), "r", &[(10, 1.0)], &[(5, 1.0), (10, 0.5)]);
    let curves = [
        Curve::load("SB3", &[sb3]).unwrap(),
        Curve::load("srdqn", &[run]).unwrap(),
    ];
    let svg_of = |metric: Metric| {
        let series: Vec<_> = curves.iter().map(|c| metric.series(c, 10)).collect();
        let out = tmp.path().join(format!("{}.svg", metric.name()));
        draw_chart(&series, &ChartOptions::for_metric(metric), metric, &out).unwrap();
        fs::read_to_string(out).unwrap().to_ascii_uppercase()
    };
    // The second palette colour (orange) in both charts; the first (blue) only where SB3 is drawn.
    let (eval, train) = (svg_of(Metric::Eval), svg_of(Metric::Train));
    assert!(eval.contains("#1F77B4") && eval.contains("#FF7F0E"));
    assert!(!train.contains("#1F77B4") && train.contains("#FF7F0E"));
}

#[test]
fn discounted_training_returns_come_from_their_own_column() {
    let tmp = TempDir::new("train-discounted");
    // write_run gives every episode discounted return 0.5 and the listed returns.
    let r0 = write_run(tmp.path(), "r0", &[(100, 0.0)], &[(25, 1.0), (75, 7.0)]);
    let curve = Curve::load("T", &[r0]).unwrap();
    let s = srdqn_plot::Metric::TrainDiscounted.series(&curve, 2);
    assert_eq!(s.points.len(), 2);
    for p in &s.points {
        assert!(close(p.mean, 0.5) && close(p.std, 0.0), "{p:?}");
    }
    let plain = train_series(&curve, 2);
    assert!(close(plain.points[1].mean, 7.0));
}

#[test]
fn the_std_band_stays_within_the_runs_values() {
    // Returns 0, 0, 0, 1: mean 0.25, std 0.433 — an unclipped band would reach −0.18.
    let p = srdqn_plot::BandPoint::of(1.0, &[0.0, 0.0, 0.0, 1.0]).unwrap();
    let (lo, hi) = Band::Std.bounds(&p);
    assert_eq!(lo, 0.0);
    assert!((hi - (0.25 + 0.75f64.sqrt() / 2.0)).abs() < 1e-12, "{hi}");
    assert_eq!(Band::MinMax.bounds(&p), (0.0, 1.0));
}

#[test]
fn smoothing_averages_each_run_over_its_window_then_over_runs() {
    let series = srdqn_plot::Series {
        label: "x".into(),
        runs: 2,
        points: Vec::new(),
        per_run: vec![
            vec![(1.0, 0.0), (2.0, 3.0), (3.0, 6.0), (4.0, 0.0)],
            vec![(1.0, 1.0), (2.0, 1.0), (3.0, 1.0)],
        ],
    };
    let s = series.smoothed(3);
    // Run 0: (0+3)/2, (0+3+6)/3, (3+6+0)/3, (6+0)/2; run 1 stays 1.
    assert_eq!(
        s.per_run[0],
        vec![(1.0, 1.5), (2.0, 3.0), (3.0, 3.0), (4.0, 3.0)]
    );
    assert_eq!(s.per_run[1], vec![(1.0, 1.0), (2.0, 1.0), (3.0, 1.0)]);
    let steps: Vec<f64> = s.points.iter().map(|p| p.step).collect();
    assert_eq!(steps, [1.0, 2.0, 3.0, 4.0]);
    assert!(close(s.points[1].mean, 2.0) && close(s.points[1].std, 1.0));
    assert_eq!((s.points[3].n, s.points[3].mean), (1, 3.0));
    assert_eq!((s.points[0].min, s.points[0].max), (1.0, 1.5));
    // A window of 1 changes nothing but recomputes the band from the runs.
    assert_eq!(series.smoothed(1).per_run, series.per_run);
    // An even window: one point more before than after.
    assert_eq!(series.smoothed(2).per_run[0][2], (3.0, 4.5));
}
