//! The layouts of the 12 ids, each MiniGrid's `_gen_grid` in its order of draws (fact sheet
//! `minigrid-family.md` §4): `unlock.py`, `unlockpickup.py`, `blockedunlockpickup.py`,
//! `keycorridor.py` and `obstructedmaze.py`.

use crate::minigrid::{BALL, BLUE, BOX, Cell, GREEN, GREY, KEY};

use super::room_grid::{Draws, RoomGrid};
use super::world::{ObjectId, World};
use super::{MiniGridId, Mission};

/// What a generated layout asks for: the mission and the object whose pickup (or, for a door,
/// opening) ends the episode.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Task {
    pub(crate) mission: Mission,
    pub(crate) target: ObjectId,
    pub(crate) target_pos: (usize, usize),
}

/// Builds `id`'s layout into `world` from `draws`.
pub(crate) fn generate(
    id: MiniGridId,
    rooms: &mut RoomGrid,
    world: &mut World,
    draws: &mut Draws,
) -> Task {
    rooms.generate(world, draws);
    match id {
        MiniGridId::Unlock => unlock(rooms, world, draws),
        MiniGridId::UnlockPickup => unlock_pickup(rooms, world, draws, false),
        MiniGridId::BlockedUnlockPickup => unlock_pickup(rooms, world, draws, true),
        MiniGridId::KeyCorridorS3R1
        | MiniGridId::KeyCorridorS3R2
        | MiniGridId::KeyCorridorS3R3
        | MiniGridId::KeyCorridorS4R3
        | MiniGridId::KeyCorridorS5R3
        | MiniGridId::KeyCorridorS6R3 => key_corridor(rooms, world, draws, id.rows()),
        MiniGridId::ObstructedMaze1Dl => obstructed_maze(rooms, world, draws, false, false),
        MiniGridId::ObstructedMaze1Dlh => obstructed_maze(rooms, world, draws, true, false),
        MiniGridId::ObstructedMaze1Dlhb => obstructed_maze(rooms, world, draws, true, true),
    }
}

/// `UnlockEnv._gen_grid`: a locked door of a drawn colour on room (0, 0)'s right wall, its key
/// in room (0, 0), the agent in room (0, 0).
fn unlock(rooms: &mut RoomGrid, world: &mut World, draws: &mut Draws) -> Task {
    let (door, door_cell, door_pos) = rooms.add_door(world, draws, (0, 0), 0, None, true);
    rooms.add_object(world, draws, (0, 0), KEY, Some(door_cell.color));
    rooms.place_agent(world, draws, (0, 0));
    Task {
        mission: Mission::OpenTheDoor,
        target: door,
        target_pos: door_pos,
    }
}

/// `UnlockPickupEnv._gen_grid` (and `BlockedUnlockPickupEnv`'s with `blocked`): an empty box of
/// a drawn colour in room (1, 0) (placed while the agent is at the default pose), the locked
/// door, [a ball of a drawn colour right in front of the door,] the key, the agent.
fn unlock_pickup(
    rooms: &mut RoomGrid,
    world: &mut World,
    draws: &mut Draws,
    blocked: bool,
) -> Task {
    let (target, box_cell, target_pos) = rooms.add_object(world, draws, (1, 0), BOX, None);
    let (_, door_cell, (door_x, door_y)) = rooms.add_door(world, draws, (0, 0), 0, None, true);
    if blocked {
        let color = draws.color();
        world.put_new(door_x - 1, door_y, Cell::ball(color), None);
    }
    rooms.add_object(world, draws, (0, 0), KEY, Some(door_cell.color));
    rooms.place_agent(world, draws, (0, 0));
    Task {
        mission: Mission::PickUp {
            object: BOX,
            color: box_cell.color,
        },
        target,
        target_pos,
    }
}

/// `KeyCorridorEnv._gen_grid` with `rows` rows of 3 rooms: the middle column one hallway, a
/// locked door into right-column room `room_idx` with the ball behind it, the key in a
/// left-column room, the agent in the hallway, then `connect_all`.
fn key_corridor(rooms: &mut RoomGrid, world: &mut World, draws: &mut Draws, rows: usize) -> Task {
    for j in 1..rows {
        rooms.remove_wall(world, (1, j), 3);
    }
    let room_idx = draws.int(0, rows);
    let (_, door_cell, _) = rooms.add_door(world, draws, (2, room_idx), 2, None, true);
    let (target, ball, target_pos) = rooms.add_object(world, draws, (2, room_idx), BALL, None);
    let key_row = draws.int(0, rows);
    rooms.add_object(world, draws, (0, key_row), KEY, Some(door_cell.color));
    rooms.place_agent(world, draws, (1, rows / 2));
    rooms.connect_all(world, draws);
    Task {
        mission: Mission::PickUp {
            object: BALL,
            color: ball.color,
        },
        target,
        target_pos,
    }
}

/// `ObstructedMaze_1Dlhb._gen_grid` with its two switches: the door colours drawn
/// (`_rand_subset`, only the first used), the locked door, [a green ball in front of it,] its
/// key [in a grey box] in room (0, 0), the blue ball in room (1, 0), the agent in room (0, 0).
fn obstructed_maze(
    rooms: &mut RoomGrid,
    world: &mut World,
    draws: &mut Draws,
    key_in_box: bool,
    blocked: bool,
) -> Task {
    let door_colors = draws.color_permutation();
    let (_, door_cell, (door_x, door_y)) =
        rooms.add_door(world, draws, (0, 0), 0, Some(door_colors[0]), true);
    if blocked {
        // The blocking ball is COLOR_NAMES[1], green.
        world.put_new(door_x - 1, door_y, Cell::ball(GREEN), None);
    }
    let key = Cell::key(door_cell.color);
    if key_in_box {
        // The box is COLOR_NAMES[2], grey.
        rooms.place_in_room(world, draws, (0, 0), Cell::box_of(GREY), Some(key));
    } else {
        rooms.place_in_room(world, draws, (0, 0), key, None);
    }
    // The ball to find is COLOR_NAMES[0], blue.
    let (target, _, target_pos) = rooms.add_object(world, draws, (1, 0), BALL, Some(BLUE));
    rooms.place_agent(world, draws, (0, 0));
    Task {
        mission: Mission::PickUp {
            object: BALL,
            color: BLUE,
        },
        target,
        target_pos,
    }
}
