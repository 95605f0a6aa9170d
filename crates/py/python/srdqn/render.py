"""RGB renderings of the environments: flat-coloured tiles, drawn with NumPy.

A simple rendering of this package's own (MiniGrid's pixels are not reproduced): one
``tile x tile`` square per cell, objects in MiniGrid's colours by name, the agent as a red
triangle pointing where it faces.
"""

from __future__ import annotations

import numpy as np

# MiniGrid colour index -> RGB (red, green, blue, purple, yellow, grey).
PALETTE = np.array(
    [[230, 40, 40], [40, 200, 80], [50, 90, 230], [120, 60, 200], [240, 210, 20], [110, 110, 110]],
    dtype=np.uint8,
)
_FLOOR = np.array([20, 20, 20], dtype=np.uint8)
_GRID_LINE = np.array([45, 45, 45], dtype=np.uint8)

EMPTY, WALL, DOOR, KEY, BALL, BOX, GOAL = 1, 2, 4, 5, 6, 7, 8


def _triangle(tile: int, direction: int) -> np.ndarray:
    """Boolean mask of a triangle pointing right (0), down (1), left (2) or up (3), MiniGrid's
    headings: rows are y (down), columns x (right)."""
    c = (np.arange(tile) + 0.5) / tile
    y, x = np.meshgrid(c, c, indexing="ij")
    # Pointing right: the base on the left edge (x = 0.15), the tip at x = 0.85.
    mask = (x >= 0.15) & (np.abs(y - 0.5) <= (0.85 - x) * 0.5 / 0.7) & (x <= 0.85)
    # A quarter turn clockwise on the screen per heading (np.rot90 turns counter-clockwise).
    return np.rot90(mask, k=-direction)


def _tile(code, tile: int) -> np.ndarray:
    obj, color, state = (int(v) for v in code)
    out = np.empty((tile, tile, 3), dtype=np.uint8)
    out[:] = _FLOOR
    out[0, :] = _GRID_LINE
    out[:, 0] = _GRID_LINE
    rgb = PALETTE[color % 6]
    lo, hi = tile // 4, tile - tile // 4
    if obj == WALL:
        out[:] = rgb
    elif obj == GOAL:
        out[1:, 1:] = rgb
    elif obj == KEY:
        out[lo:hi, tile // 2 - max(1, tile // 8) : tile // 2 + max(1, tile // 8)] = rgb
        out[lo : lo + max(2, tile // 4), lo:hi] = rgb
    elif obj == DOOR:
        if state == 2:  # locked: filled, with a dark keyhole
            out[1:, 1:] = rgb
            out[tile // 2 - 1 : tile // 2 + 1, hi - 2 : hi] = 0
        elif state == 1:  # closed: outline
            out[1:, 1:] = rgb
            out[3:-2, 3:-2] = _FLOOR
        else:  # open: a thin strip along the edge
            out[1:, 1:3] = rgb
    elif obj == BALL:  # a disc
        c = (np.arange(tile) + 0.5) / tile
        y, x = np.meshgrid(c, c, indexing="ij")
        out[(x - 0.5) ** 2 + (y - 0.5) ** 2 <= 0.09] = rgb
    elif obj == BOX:  # an outlined square
        out[lo:hi, lo:hi] = rgb
        out[lo + 2 : hi - 2, lo + 2 : hi - 2] = _FLOOR
    return out


def doorkey_rgb(core, tile: int = 16) -> np.ndarray:
    """The world of a native ``DoorKey`` (or ``MiniGridFamily``) as an
    ``(height*tile, width*tile, 3)`` image."""
    grid = core.grid()
    width, height = grid.shape[:2]
    image = np.zeros((height * tile, width * tile, 3), dtype=np.uint8)
    cache = {}
    for x in range(width):
        for y in range(height):
            code = tuple(grid[x, y])
            if code not in cache:
                cache[code] = _tile(code, tile)
            image[y * tile : (y + 1) * tile, x * tile : (x + 1) * tile] = cache[code]
    ax, ay = core.agent_pos
    cell = image[ay * tile : (ay + 1) * tile, ax * tile : (ax + 1) * tile]
    cell[_triangle(tile, core.agent_dir)] = PALETTE[0]
    return image


# OfficeWorld colours: decoration, coffee, mail, office, rooms A-D.
_OFFICE = {
    "decoration": np.array([140, 90, 40], dtype=np.uint8),
    "coffee": np.array([110, 60, 20], dtype=np.uint8),
    "mail": np.array([240, 240, 240], dtype=np.uint8),
    "office": np.array([40, 200, 80], dtype=np.uint8),
    "rooms": PALETTE[[0, 2, 3, 4]],
}


def office_rgb(core, tile: int = 16) -> np.ndarray:
    """The map of a native ``OfficeWorld`` as a ``(9*tile, 12*tile, 3)`` image, top row
    (y = 8) first, walls drawn as grey lines."""
    width, height = 12, 9
    image = np.empty((height * tile, width * tile, 3), dtype=np.uint8)
    image[:] = _FLOOR
    agent, coffees, mail, office, rooms, decorations = core.map_cells()

    def box(pos, rgb, inset):
        x, y = pos
        top = (height - 1 - y) * tile
        image[top + inset : top + tile - inset, x * tile + inset : (x + 1) * tile - inset] = rgb

    for p in decorations:
        box(p, _OFFICE["decoration"], 1)
    for r, p in enumerate(rooms):
        box(p, _OFFICE["rooms"][r], 1)
    box(office, _OFFICE["office"], 1)
    for p in coffees:
        box(p, _OFFICE["coffee"], tile // 4)
    box(mail, _OFFICE["mail"], tile // 3)
    wall = PALETTE[5]
    for x in range(width):
        for y in range(height):
            top = (height - 1 - y) * tile
            if core.blocked(x, y, 0):  # wall above
                image[top : top + 1, x * tile : (x + 1) * tile] = wall
            if core.blocked(x, y, 2):  # wall below
                image[top + tile - 1 : top + tile, x * tile : (x + 1) * tile] = wall
            if core.blocked(x, y, 3):  # wall left
                image[top : top + tile, x * tile : x * tile + 1] = wall
            if core.blocked(x, y, 1):  # wall right
                image[top : top + tile, (x + 1) * tile - 1 : (x + 1) * tile] = wall
    ax, ay = core.agent_pos
    top = (height - 1 - ay) * tile
    cell = image[top : top + tile, ax * tile : (ax + 1) * tile]
    c = (np.arange(tile) + 0.5) / tile
    yy, xx = np.meshgrid(c, c, indexing="ij")
    cell[(yy - 0.5) ** 2 + (xx - 0.5) ** 2 <= 0.09] = PALETTE[0]
    return image
