//! Pictures of hand-built states and a GIF of a short episode, decoded again.

use srdqn_env::minigrid::{self, Cell};
use srdqn_env::officeworld::{HEIGHT, WIDTH};
use srdqn_env::{ActionSet, DoorKey, DoorKeyConfig, Environment, OfficeWorld, OfficeWorldConfig};
use srdqn_render::{GifFile, Image, scene};

fn doorkey() -> DoorKey {
    DoorKey::new(DoorKeyConfig {
        size: 6,
        actions: ActionSet::Minigrid,
        ..DoorKeyConfig::default()
    })
    .unwrap()
}

#[test]
fn a_gif_of_a_short_episode_decodes_frame_for_frame() {
    let mut env = doorkey();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(11), &mut obs);
    let start = env.agent_pos();
    let tile = 20;
    let path = std::env::temp_dir().join(format!("srdqn-render-{}.gif", std::process::id()));
    let first = scene::doorkey(&env, tile);
    let mut gif = GifFile::create(&path, first.width(), first.height(), 10).unwrap();
    gif.push(&first).unwrap();
    // Turn left, turn right, forward, forward.
    let actions = [0, 1, 2, 2];
    for a in actions {
        env.step(a, &mut obs);
        gif.push(&scene::doorkey(&env, tile)).unwrap();
    }
    // A frame of another size is refused, by file and frame.
    let wrong = Image::new(3, 3, [0, 0, 0]);
    let e = gif.push(&wrong).unwrap_err().to_string();
    assert!(e.contains("frame 5") && e.contains(".gif"), "{e}");
    assert_eq!(gif.finish().unwrap(), 5);

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&path).unwrap())
        .unwrap();
    assert_eq!((decoder.width(), decoder.height()), (6 * 20, 6 * 20));
    let mut frames = Vec::new();
    while let Some(f) = decoder.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), actions.len() + 1);
    let at = |frame: &[u8], x: usize, y: usize| {
        let i = (y * 6 * 20 + x) * 4;
        [frame[i], frame[i + 1], frame[i + 2]]
    };
    // The agent's triangle at the centre of its first cell; the colours are exact (the
    // picture has fewer than 256 of them, so no quantisation).
    assert_eq!(
        at(&frames[0], start.0 * 20 + 10, start.1 * 20 + 10),
        scene::AGENT
    );
    for (frame, k) in frames.iter().zip(0..) {
        assert_eq!(frame.len(), 6 * 20 * 6 * 20 * 4, "frame {k}");
    }
    std::fs::remove_file(&path).unwrap();
    assert!(!path.with_extension("gif.tmp").exists());
}

#[test]
fn doorkey_pictures_show_walls_the_view_and_the_heading() {
    let mut env = doorkey();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(2), &mut obs);
    let t = 16;
    let img = scene::doorkey(&env, t);
    assert_eq!((img.width(), img.height()), (6 * t, 6 * t));
    // The top-left cell is a wall (tinted when in view).
    let corner = img.pixel(1, 1).unwrap();
    assert!(
        corner == scene::WALL || corner[0] > scene::WALL[0],
        "{corner:?}"
    );
    // The triangle's tip: one pixel ahead of the centre is red; behind the back edge is not.
    let (ax, ay) = env.agent_pos();
    let (dx, dy) = srdqn_env::minigrid::DIR_TO_VEC[env.agent_dir() as usize];
    let centre = ((ax * t + t / 2) as i64, (ay * t + t / 2) as i64);
    let ahead = (centre.0 + dx as i64 * 4, centre.1 + dy as i64 * 4);
    let behind = (centre.0 - dx as i64 * 7, centre.1 - dy as i64 * 7);
    assert_eq!(
        img.pixel(ahead.0 as usize, ahead.1 as usize),
        Some(scene::AGENT)
    );
    assert_ne!(
        img.pixel(behind.0 as usize, behind.1 as usize),
        Some(scene::AGENT)
    );
    // The view's origin: facing +x, the view starts at the agent's column, 3 rows up.
    assert_eq!(scene::view_origin((2, 4), 0), (2, 1));
    assert_eq!(scene::view_origin((4, 4), 3), (1, -2));
    assert_eq!(scene::doorkey_status(&env), "carrying nothing, door locked");
}

#[test]
fn the_doorkey_status_tells_whether_the_carried_key_opens_the_door() {
    let mut env = doorkey();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(Some(3), &mut obs);
    let layout = env.layout();
    let door = *layout
        .cells
        .iter()
        .find(|c| c.object == minigrid::DOOR)
        .unwrap();
    let config = env.config().clone();
    let other = (door.color + 1) % 6;
    for (color, door_state, want) in [
        (door.color, minigrid::LOCKED, "the door's), door locked"),
        (other, minigrid::LOCKED, "not the door's), door locked"),
        (door.color, minigrid::OPEN, "the door's), door open"),
    ] {
        let mut l = layout.clone();
        for c in &mut l.cells {
            if c.object == minigrid::DOOR {
                c.state = door_state;
            }
        }
        l.carrying = Some(Cell::new(minigrid::KEY, color, 0));
        let env = DoorKey::from_layout(config.clone(), l).unwrap();
        let status = scene::doorkey_status(&env);
        assert!(status.starts_with("carrying "), "{status}");
        let stage = scene::doorkey_stage(&env);
        assert!(
            stage.ends_with(&want[want.find(')').unwrap() + 1..]),
            "{stage}"
        );
        let opens = if color == door.color {
            "the door's key"
        } else {
            "a key not the door's"
        };
        assert!(stage.contains(opens), "{stage}");
        assert!(status.ends_with(want), "{status}");
        assert!(
            status.contains(minigrid::COLOR_NAMES[color as usize]),
            "{status}"
        );
    }
}

#[test]
fn officeworld_pictures_show_rooms_decorations_and_the_last_move() {
    let mut env = OfficeWorld::new(OfficeWorldConfig::default()).unwrap();
    let mut obs = vec![0u8; env.spec().obs_len()];
    env.reset(None, &mut obs);
    let t = 20;
    let img = scene::officeworld(&env, Some(1), t);
    assert_eq!((img.width(), img.height()), (WIDTH * t, HEIGHT * t));
    let tile_corner = |(x, y): (usize, usize)| img.pixel(x * t + 3, (HEIGHT - 1 - y) * t + 3);
    let map = env.map().clone();
    assert_eq!(tile_corner(map.rooms[0]), Some(scene::ROOM));
    assert_eq!(tile_corner(map.decorations[0]), Some(scene::DECORATION));
    assert_eq!(tile_corner(map.office), Some(scene::OFFICE));
    // The agent at its start, pointing right (its last move): red right of centre.
    let (ax, ay) = env.agent_pos();
    let (cx, cy) = (ax * t + t / 2, (HEIGHT - 1 - ay) * t + t / 2);
    assert_eq!(img.pixel(cx + 5, cy), Some(scene::AGENT));
    assert_ne!(img.pixel(cx, cy - 7), Some(scene::AGENT));
    assert_eq!(
        scene::officeworld_status(&env),
        "coffee no mail no visited none"
    );
    // Captions go below, cut to the width.
    let long = vec!["x".repeat(500)];
    let framed = img.with_caption(&long, 1);
    assert_eq!(framed.height(), img.height() + 12);
}

/// Captions under the picture of a 5x5 grid: whole, with their apostrophes, in a band whose
/// height depends only on the number of lines (a GIF's frames keep one size): a line too long
/// at the caption's scale is drawn smaller, wrapped into two rows if need be.
#[test]
fn long_captions_are_shrunk_to_fit_a_small_grid() {
    let env = DoorKey::new(DoorKeyConfig {
        size: 5,
        ..DoorKeyConfig::default()
    })
    .unwrap();
    let img = scene::doorkey(&env, scene::tile_for(5));
    assert_eq!(img.width(), 480);
    let status = "carrying yellow key (not the door's), door locked";
    let words = vec!["word"; 20].join(" ");
    let short: Vec<String> = ["episode 1 step 0", "action: left", "advice: none"]
        .map(String::from)
        .to_vec();
    let long = vec!["episode 1 step 0".to_string(), status.to_string(), words];
    let (a, b) = (img.with_caption(&short, 2), img.with_caption(&long, 2));
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    // The rightmost column of caption text in a band of rows (None: no text there).
    let right = |framed: &Image, top: usize, rows: usize| {
        (top..top + rows)
            .flat_map(|y| (0..framed.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| framed.pixel(x, y) == Some(srdqn_render::CAPTION_FG))
            .map(|(x, _)| x)
            .max()
    };
    // Each line has 20 pixels at scale 2, from 4 pixels below the picture; a character is 6
    // pixels wide per font pixel, the glyph's last lit column the 5th for `0` and `d` (1-pixel
    // margin on the left).
    let line = |k: usize| img.height() + 4 + 20 * k;
    let ends = |chars: usize, scale: usize| scale + (chars - 1) * 6 * scale + 5 * scale - 1;
    assert_eq!(
        right(&b, line(0), 20),
        Some(ends(16, 2)),
        "episode 1 step 0"
    );
    // 49 characters do not fit 40 at scale 2: one row at scale 1, whole.
    assert_eq!(right(&b, line(1), 10), Some(ends(status.len(), 1)));
    assert_eq!(right(&b, line(1) + 10, 10), None);
    // 99 characters: two rows at scale 1, 16 words then 4.
    assert_eq!(right(&b, line(2), 10), Some(ends(79, 1)));
    assert_eq!(right(&b, line(2) + 10, 10), Some(ends(19, 1)));
    // The apostrophe has a glyph of its own, not the `?` of characters without one.
    let mut apostrophe = Image::new(6, 7, [0, 0, 0]);
    apostrophe.text(0, 0, "'", 1, [255, 255, 255]);
    let mut question = Image::new(6, 7, [0, 0, 0]);
    question.text(0, 0, "?", 1, [255, 255, 255]);
    assert_ne!(apostrophe, question);
}
