//! `srdqn eval --gif`: a short greedy episode written as an animated GIF, decoded again.

use std::process::Command;

use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment};

#[test]
fn eval_gif_has_one_frame_per_step_and_the_agent_where_it_starts() {
    let dir = std::env::temp_dir().join(format!("srdqn-gif-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = dir.join("run");
    let srdqn = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    // DoorKey-5x5 with 6-step episodes: too short to reach the goal, so the greedy episode
    // is 6 steps, and the GIF 7 frames (the first state and one per step).
    srdqn(&[
        "train",
        "--seed",
        "3",
        "--set",
        "budget.total_timesteps=600",
        "--set",
        "agent.learning_starts=200",
        "--set",
        "eval.eval_freq=600",
        "--set",
        "env.max_steps=6",
        "--out",
        run.to_str().unwrap(),
    ]);
    let file = dir.join("episode.gif");
    let printed = srdqn(&[
        "eval",
        "--checkpoint",
        run.to_str().unwrap(),
        "--episodes",
        "1",
        "--guided",
        "--gif",
        file.to_str().unwrap(),
    ]);
    assert!(printed.contains("(7 frames)"), "{printed}");

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&file).unwrap())
        .unwrap();
    // 5 tiles of 96 pixels; below, 4 caption lines (episode and step, what is carried, the
    // action, the advice) of 10 font pixels, plus 2, at 2 pixels per font pixel.
    let (width, height) = (5 * 96, 5 * 96 + (4 * 10 + 2) * 2);
    assert_eq!((decoder.width(), decoder.height()), (width, height));
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (width, height));
        frames.push(frame.buffer.to_vec());
    }
    assert_eq!(frames.len(), 7);

    // Where the agent starts in the evaluation episode: the centre of its tile is the red of
    // its triangle; the tile's corner is the view's tinted floor or a lighter shade.
    let mut env = DoorKey::new(DoorKeyConfig {
        size: 5,
        actions: ActionSet::Paper,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(srdqn_dqn::eval_seed(3, 0)), &mut obs);
    let (ax, ay) = env.agent_pos();
    let pixel = |x: usize, y: usize| {
        let i = (y * width as usize + x) * 4;
        [frames[0][i], frames[0][i + 1], frames[0][i + 2]]
    };
    assert_eq!(pixel(ax * 96 + 48, ay * 96 + 48), [255, 0, 0]);
    assert_eq!(
        pixel(ax * 96 + 3, ay * 96 + 3),
        [46, 46, 46],
        "tinted floor"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `srdqn` with `args`.
fn srdqn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(args)
        .output()
        .unwrap()
}

/// A fresh folder `srdqn-gif-NAME-PID` with a tiny DoorKey-5x5 run of 6-step episodes in
/// `run/`: (the folder, the run).
fn tiny_run(name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("srdqn-gif-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = dir.join("run");
    let o = srdqn(&[
        "train",
        "--set",
        "budget.total_timesteps=600",
        "--set",
        "agent.learning_starts=200",
        "--set",
        "eval.eval_freq=600",
        "--set",
        "env.max_steps=6",
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (dir, run)
}

#[test]
fn an_unguided_gif_shows_no_advice() {
    // Without --guided the advisor only looks on: three caption lines (episode and step, what
    // is carried, the action), no advice line.
    let (dir, run) = tiny_run("unguided");
    let file = dir.join("episode.gif");
    let args = [
        "eval",
        "--checkpoint",
        run.to_str().unwrap(),
        "--episodes",
        "1",
        "--gif",
    ];
    let o = srdqn(&[&args[..], &[file.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(&file).unwrap())
        .unwrap();
    assert_eq!(
        (decoder.width(), decoder.height()),
        (5 * 96, 5 * 96 + (3 * 10 + 2) * 2)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_gif_that_cannot_be_written_is_one_error_naming_it_and_only_gif_files_are_written() {
    let (dir, run) = tiny_run("errors");
    let eval_gif = |gif: &std::path::Path| {
        let args = [
            "eval",
            "--checkpoint",
            run.to_str().unwrap(),
            "--episodes",
            "1",
            "--gif",
        ];
        srdqn(&[&args[..], &[gif.to_str().unwrap()]].concat())
    };
    let o = eval_gif(&dir.join("nodir/x/out.gif"));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("out.gif") && !err.contains("out.gif.tmp"),
        "{err}"
    );
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    // A picture file name other than .gif is refused before anything is played or written.
    let png = dir.join("out.png");
    let o = eval_gif(&png);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains(".gif"));
    assert!(!png.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
