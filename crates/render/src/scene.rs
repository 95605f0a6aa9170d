//! Pictures of environment states, MiniGrid-style: one square tile per cell.
//!
//! DoorKey: black floor with grid lines, grey walls, the green goal, keys (a ring and a bit in
//! their colour), doors (locked: filled, with a keyhole; closed: a frame with a handle; open:
//! a thin frame), the agent as a red triangle pointing its way, and its 7×7 view region
//! lightly shaded. OfficeWorld (y upwards, so its top row is drawn first): walls as thick grey
//! lines between cells, rooms `A`–`D`, coffee `F`, mail `M`, office `G` (ISA's letters, as in
//! its text rendering) on coloured tiles, decorations as `*` on red tiles, the agent as a
//! triangle pointing the way it last moved (up before its first move).

use srdqn_env::minigrid::{self, Cell, DIR_TO_VEC};
use srdqn_env::officeworld::{ACTION_VEC, HEIGHT, WIDTH, blocked};
use srdqn_env::{DoorKey, OfficeWorld};

use crate::image::{Image, Rgb};

/// The floor.
pub const FLOOR: Rgb = [0, 0, 0];
/// Lines between tiles.
pub const GRID: Rgb = [56, 56, 56];
/// Walls.
pub const WALL: Rgb = [100, 100, 100];
/// The agent.
pub const AGENT: Rgb = [255, 0, 0];
/// What the 7×7 view region is tinted towards, and by how much.
pub const VIEW_TINT: (Rgb, f64) = ([255, 255, 255], 0.18);

/// MiniGrid's colour of colour code `c` (red, green, blue, purple, yellow, grey).
pub fn color(c: u8) -> Rgb {
    match c {
        0 => [255, 0, 0],
        1 => [0, 255, 0],
        2 => [0, 0, 255],
        3 => [112, 39, 195],
        4 => [255, 255, 0],
        _ => [100, 100, 100],
    }
}

/// `c` darkened to `share` of its brightness.
fn dark(c: Rgb, share: f64) -> Rgb {
    c.map(|v| (v as f64 * share).round() as u8)
}

/// A good tile size for a grid of `cells` cells on its longer side: about 480 pixels in all,
/// tiles of 8 to 96 pixels (a small grid is drawn as wide as a large one, so that its
/// captions have the same room).
pub fn tile_for(cells: usize) -> usize {
    (480 / cells.max(1)).clamp(8, 96)
}

/// The agent's triangle in the tile at `(x0, y0)` of side `t`, pointing along `(dx, dy)`
/// (image coordinates, y down).
fn agent(img: &mut Image, x0: i64, y0: i64, t: i64, (dx, dy): (i32, i32)) {
    let (cx, cy, h) = (
        x0 as f64 + t as f64 / 2.0,
        y0 as f64 + t as f64 / 2.0,
        t as f64,
    );
    let (fx, fy) = (dx as f64, dy as f64);
    let tip = (cx + fx * 0.38 * h, cy + fy * 0.38 * h);
    let back = (cx - fx * 0.32 * h, cy - fy * 0.32 * h);
    // Perpendicular to the heading.
    let (px, py) = (-fy, fx);
    let left = (back.0 + px * 0.3 * h, back.1 + py * 0.3 * h);
    let right = (back.0 - px * 0.3 * h, back.1 - py * 0.3 * h);
    img.fill_triangle(tip, left, right, AGENT);
}

/// One MiniGrid cell's object in the tile at `(x0, y0)` of side `t` (floor already drawn).
fn doorkey_cell(img: &mut Image, cell: Cell, x0: i64, y0: i64, t: i64) {
    let c = color(cell.color);
    let u = (t / 16).max(1); // one "unit" of line thickness
    match cell.object {
        minigrid::WALL => img.fill_rect(x0, y0, t, t, WALL),
        minigrid::GOAL => img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, color(minigrid::GREEN)),
        minigrid::LAVA => img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, [255, 128, 0]),
        minigrid::KEY => {
            let (cx, cy) = (x0 as f64 + t as f64 * 0.5, y0 as f64 + t as f64 * 0.3);
            img.fill_circle(cx, cy, t as f64 * 0.18, c);
            img.fill_circle(cx, cy, t as f64 * 0.08, FLOOR);
            let shaft = (x0 + t / 2 - u, y0 + t * 4 / 10, 2 * u, t * 45 / 100);
            img.fill_rect(shaft.0, shaft.1, shaft.2, shaft.3, c);
            img.fill_rect(x0 + t / 2 + u, y0 + t * 7 / 10, t / 6, 2 * u, c);
            img.fill_rect(x0 + t / 2 + u, y0 + t * 8 / 10, t / 8, 2 * u, c);
        }
        minigrid::DOOR => match cell.state {
            minigrid::LOCKED => {
                img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, c);
                img.stroke_rect(
                    x0 + 3 * u,
                    y0 + 3 * u,
                    t - 6 * u,
                    t - 6 * u,
                    u,
                    dark(c, 0.45),
                );
                img.fill_rect(x0 + t * 3 / 4 - u, y0 + t / 2 - 2 * u, 2 * u, 4 * u, FLOOR);
            }
            minigrid::CLOSED => {
                img.stroke_rect(x0 + 1, y0 + 1, t - 1, t - 1, 2 * u, c);
                img.stroke_rect(x0 + 4 * u, y0 + 4 * u, t - 8 * u, t - 8 * u, u, c);
                img.fill_circle(
                    x0 as f64 + t as f64 * 0.72,
                    y0 as f64 + t as f64 * 0.5,
                    t as f64 * 0.07,
                    c,
                );
            }
            _ => img.stroke_rect(x0 + 1, y0 + 1, t - 1, t - 1, u, c),
        },
        minigrid::BALL => img.fill_circle(
            x0 as f64 + t as f64 / 2.0,
            y0 as f64 + t as f64 / 2.0,
            t as f64 * 0.3,
            c,
        ),
        minigrid::BOX => img.stroke_rect(x0 + 3 * u, y0 + 3 * u, t - 6 * u, t - 6 * u, 2 * u, c),
        _ => {}
    }
}

/// The cells of the agent's 7×7 view: its top-left corner in grid coordinates (the agent
/// stands in the middle of the view's edge behind it, facing across it).
pub fn view_origin(pos: (usize, usize), dir: u8) -> (i64, i64) {
    let (x, y) = (pos.0 as i64, pos.1 as i64);
    let (half, full) = (minigrid::VIEW as i64 / 2, minigrid::VIEW as i64 - 1);
    match dir % 4 {
        0 => (x, y - half),
        1 => (x - half, y),
        2 => (x - full, y - half),
        _ => (x - half, y - full),
    }
}

/// A DoorKey state with tiles of `tile` pixels.
pub fn doorkey(env: &DoorKey, tile: usize) -> Image {
    minigrid_picture(
        (env.width(), env.height()),
        |x, y| env.cell(x, y),
        env.agent_pos(),
        env.agent_dir(),
        tile,
    )
}

/// `carrying red ball`, `carrying nothing`: what a picture of a MiniGrid world does not show.
pub fn carried(cell: Option<Cell>) -> String {
    let name = |table: &[&'static str], code: u8| *table.get(code as usize).unwrap_or(&"?");
    match cell {
        Some(c) => format!(
            "carrying {} {}",
            name(&minigrid::COLOR_NAMES, c.color),
            name(&minigrid::OBJECT_NAMES, c.object)
        ),
        None => "carrying nothing".into(),
    }
}

/// Any MiniGrid-coded world of `(width, height)` cells (`cell(x, y)`), the agent at `pos`
/// facing `dir`, its 7×7 view tinted: DoorKey's picture, and that of every other MiniGrid
/// environment.
pub fn minigrid_picture(
    (w, h): (usize, usize),
    cell: impl Fn(i64, i64) -> Cell,
    pos: (usize, usize),
    dir: u8,
    tile: usize,
) -> Image {
    let t = tile as i64;
    let mut img = Image::new(w * tile, h * tile, GRID);
    for y in 0..h {
        for x in 0..w {
            let (x0, y0) = (x as i64 * t, y as i64 * t);
            img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, FLOOR);
            doorkey_cell(&mut img, cell(x as i64, y as i64), x0, y0, t);
        }
    }
    let (vx, vy) = view_origin(pos, dir);
    let v = minigrid::VIEW as i64;
    img.tint_rect(vx * t, vy * t, v * t, v * t, VIEW_TINT.0, VIEW_TINT.1);
    let heading = DIR_TO_VEC[(dir % 4) as usize];
    agent(&mut img, pos.0 as i64 * t, pos.1 as i64 * t, t, heading);
    img
}

/// What a DoorKey picture does not show at a glance: what the agent carries, whether that key
/// opens the door, and the door's state, e.g. `carrying blue key (not the door's), door
/// locked`. With the paper's five actions there is no `drop`: a key that is not the door's,
/// once picked up, ends every chance of the episode.
pub fn doorkey_status(env: &DoorKey) -> String {
    let name = |table: &[&'static str], code: u8| *table.get(code as usize).unwrap_or(&"?");
    let (carried, door) = (env.carrying(), doorkey_door(env));
    let carried = match carried {
        Some(c) => format!(
            "carrying {} {}{}",
            name(&minigrid::COLOR_NAMES, c.color),
            name(&minigrid::OBJECT_NAMES, c.object),
            match key_opens(c, door) {
                Some(true) => " (the door's)",
                Some(false) => " (not the door's)",
                None => "",
            }
        ),
        None => "carrying nothing".into(),
    };
    with_door_state(carried, door)
}

/// [`doorkey_status`] without colours: the stage of the task the agent is at, e.g. `carrying
/// a key not the door's, door locked` (what `srdqn eval` sorts its loops by).
pub fn doorkey_stage(env: &DoorKey) -> String {
    let door = doorkey_door(env);
    let carried = match env.carrying() {
        Some(c) => match key_opens(c, door) {
            Some(true) => "carrying the door's key".to_string(),
            Some(false) => "carrying a key not the door's".to_string(),
            None => format!(
                "carrying a {}",
                minigrid::OBJECT_NAMES
                    .get(c.object as usize)
                    .unwrap_or(&"?")
            ),
        },
        None => "carrying nothing".into(),
    };
    with_door_state(carried, door)
}

/// DoorKey's one door, if the map has one.
fn doorkey_door(env: &DoorKey) -> Option<Cell> {
    (0..env.height() as i64)
        .flat_map(|y| (0..env.width() as i64).map(move |x| (x, y)))
        .map(|(x, y)| env.cell(x, y))
        .find(|c| c.object == minigrid::DOOR)
}

/// Whether the carried object is a key of the door's colour (`None`: not a key, or no door).
fn key_opens(carried: Cell, door: Option<Cell>) -> Option<bool> {
    (carried.object == minigrid::KEY).then_some(door?.color == carried.color)
}

fn with_door_state(carried: String, door: Option<Cell>) -> String {
    match door {
        Some(d) => {
            let state = match d.state {
                minigrid::OPEN => "open",
                minigrid::LOCKED => "locked",
                _ => "closed",
            };
            format!("{carried}, door {state}")
        }
        None => carried,
    }
}

/// Office tiles: rooms, coffee, mail, office, decoration.
pub const ROOM: Rgb = [40, 70, 140];
/// Coffee.
pub const COFFEE: Rgb = [120, 72, 32];
/// Mail.
pub const MAIL: Rgb = [20, 120, 120];
/// The office.
pub const OFFICE: Rgb = [112, 39, 195];
/// Decorations.
pub const DECORATION: Rgb = [150, 20, 20];

/// An OfficeWorld state with tiles of `tile` pixels; `last_move` (an action id: up, right,
/// down, left) is where the agent's triangle points (up when `None`).
pub fn officeworld(env: &OfficeWorld, last_move: Option<usize>, tile: usize) -> Image {
    let t = tile as i64;
    let mut img = Image::new(WIDTH * tile, HEIGHT * tile, GRID);
    let map = env.map();
    let row = |y: usize| (HEIGHT - 1 - y) as i64;
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let (x0, y0) = (x as i64 * t, row(y) * t);
            img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, FLOOR);
            let mut labels: Vec<(Rgb, String)> = Vec::new();
            if let Some(r) = map.rooms.iter().position(|&p| p == (x, y)) {
                labels.push((ROOM, ["A", "B", "C", "D"][r].into()));
            }
            if map.coffees.contains(&(x, y)) {
                labels.push((COFFEE, "F".into()));
            }
            if map.mail == (x, y) {
                labels.push((MAIL, "M".into()));
            }
            if map.office == (x, y) {
                labels.push((OFFICE, "G".into()));
            }
            if map.decorations.contains(&(x, y)) {
                labels.push((DECORATION, "*".into()));
            }
            if let Some((bg, _)) = labels.first() {
                img.fill_rect(x0 + 1, y0 + 1, t - 1, t - 1, *bg);
                let text: String = labels.iter().map(|(_, s)| s.as_str()).collect();
                let scale = ((t - 4) / (Image::text_width(&text, 1) + 1)).clamp(1, 3);
                let (tw, th) = (Image::text_width(&text, scale) - scale, 7 * scale);
                img.text(
                    x0 + (t - tw) / 2,
                    y0 + (t - th) / 2,
                    &text,
                    scale,
                    [255, 255, 255],
                );
            }
        }
    }
    // Walls: a thick line on every blocked side (map borders included).
    let w = (t / 8).max(2);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let (x0, y0) = (x as i64 * t, row(y) * t);
            for (d, &(dx, dy)) in ACTION_VEC.iter().enumerate() {
                if !blocked((x, y), d) {
                    continue;
                }
                match (dx, dy) {
                    (0, 1) => img.fill_rect(x0 - w / 2, y0 - w / 2, t + w, w, WALL),
                    (0, _) => img.fill_rect(x0 - w / 2, y0 + t - w / 2, t + w, w, WALL),
                    (1, _) => img.fill_rect(x0 + t - w / 2, y0 - w / 2, w, t + w, WALL),
                    _ => img.fill_rect(x0 - w / 2, y0 - w / 2, w, t + w, WALL),
                }
            }
        }
    }
    let (ax, ay) = env.agent_pos();
    let (dx, dy) = last_move
        .and_then(|a| ACTION_VEC.get(a))
        .copied()
        .unwrap_or((0, 1));
    // Image rows grow downwards, the map's y upwards.
    agent(&mut img, ax as i64 * t, row(ay) * t, t, (dx, -dy));
    img
}

/// What an OfficeWorld picture does not show: what the agent carries and the room flags.
pub fn officeworld_status(env: &OfficeWorld) -> String {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let rooms: Vec<&str> = ["A", "B", "C", "D"]
        .iter()
        .zip(env.visited())
        .filter(|(_, v)| *v)
        .map(|(r, _)| *r)
        .collect();
    format!(
        "coffee {} mail {} visited {}",
        yes(env.has_coffee()),
        yes(env.has_mail()),
        if rooms.is_empty() {
            "none".to_string()
        } else {
            rooms.join(",")
        }
    )
}
