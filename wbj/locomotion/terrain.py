"""Terrain for walking: flat ground and seeded LittleDog-terrain-board-like blocks.

Both classes follow the protocol :class:`wbj.sim.World` takes as ``terrain``:

* ``boxes() -> tuple[TerrainBox, ...]``: the static boxes, as data, that every engine builds (the
  world treats foot contacts with them as ground contacts and gives them the ground's contact
  stiffness, damping and friction);
* ``height_at(x, y) -> float``: the terrain's top surface [m] under the world point ``(x, y)``.

:class:`BlockTerrain` is a grid of square blocks (boxes) with seeded random heights, in the spirit
of the LittleDog terrain boards: a flat start pad where the robot stands, then blocks whose tops lie
between 0 and ``max_height`` [m] above the ground plane, so that neighbouring blocks differ by up
to ``max_height`` (2.5 cm by default). Every block reaches below the plane, so there are no holes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Protocol

import numpy as np

from wbj.sim import Terrain, TerrainBox

__all__ = [
    "BLOCK_SIZE",
    "STAIR_INCLINE",
    "STAIR_LANDING",
    "STAIR_RISE",
    "STAIR_START_X",
    "STAIR_STEPS",
    "STAIR_TREAD",
    "TERRAINS",
    "BlockTerrain",
    "FlatTerrain",
    "StairTerrain",
    "Terrain",
    "WalkTerrain",
    "make_terrain",
]

BLOCK_SIZE = 0.05  # [m] side of a square block; the nominal stance width 0.148 m spans 3 blocks
MAX_BLOCK_HEIGHT = 0.025  # [m] highest block top above the plane: steps up to 2.5 cm
HEIGHT_RESOLUTION = 0.001  # [m] block heights are whole millimetres
ROUGH_START_X = 0.10  # [m] the blocks start here; behind it the flat start pad (plane, z = 0)
ROUGH_END_X = 0.60  # [m] end of the blocks along x (24 steps of the default crawl stay on them)
HALF_WIDTH = 0.15  # [m] the blocks cover |y| <= HALF_WIDTH (the feet walk at |y| = 0.074 m)
BLOCK_DEPTH = 0.02  # [m] how far each block reaches below the plane
_RGBA_LOW = np.array([0.55, 0.50, 0.42, 1.0])  # colour of a block at the plane's height
_RGBA_HIGH = np.array([0.86, 0.80, 0.62, 1.0])  # colour of a block at max_height


class WalkTerrain(Terrain, Protocol):
    """What the crawl needs of a terrain beyond the engine's :class:`~wbj.sim.Terrain`: the map
    of its blocks, for footholds on block tops, shin clearance and the figures."""

    name: str
    max_height: float  # [m] the highest block top above the plane
    incline: float  # [rad] the slope the body may pitch to (a flight of stairs'; 0: none)

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...

    def block_at(self, x: float, y: float) -> Block | None: ...

    def blocks(self) -> Sequence[Block]: ...


class FlatTerrain:
    """Flat ground: no bodies beyond the world's own plane; height 0 everywhere."""

    name = "flat"
    max_height = 0.0  # [m] no blocks
    incline = 0.0  # [rad] level

    def boxes(self) -> tuple[TerrainBox, ...]:
        """Nothing to add: the world's plane is the terrain. Returns ``()``."""
        return ()

    def height_at(self, x: float, y: float) -> float:
        """[m] 0.0 for every ``(x, y)``."""
        return 0.0

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """[m] zeros of the shape of ``x`` and ``y``."""
        return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)

    def block_at(self, x: float, y: float) -> None:
        """No block anywhere: ``None``."""
        return None

    def blocks(self) -> list:
        """No blocks: ``[]``."""
        return []


class Block(NamedTuple):
    """One block of a :class:`BlockTerrain` (world frame, SI units)."""

    ix: int  # column index along x
    iy: int  # row index along y
    x_min: float  # [m]
    x_max: float  # [m]
    y_min: float  # [m]
    y_max: float  # [m]
    top: float  # [m] height of the top face above the plane


@dataclass(frozen=True)
class BlockTerrain:
    """A seeded grid of square blocks with random heights (boxes in PyBullet).

    Attributes:
        seed: random seed of the block heights; the same seed gives the same terrain.
        max_height: [m] block tops are uniform in ``[0, max_height]``, rounded to 1 mm.
        block_size: [m] side of each square block.
        x_start, x_end: [m] the blocks cover ``x_start <= x < x_end``; the start pad behind
            ``x_start`` is the flat plane.
        half_width: [m] the blocks cover ``|y| <= half_width``.
        depth: [m] how far each block reaches below the plane.

    Another robot's blocks: :meth:`wbj.locomotion.scale.CrawlScale.terrain` (every length
    scaled to its leg).
    """

    seed: int = 0
    max_height: float = MAX_BLOCK_HEIGHT
    block_size: float = BLOCK_SIZE
    x_start: float = ROUGH_START_X
    x_end: float = ROUGH_END_X
    half_width: float = HALF_WIDTH
    depth: float = BLOCK_DEPTH

    name = "rough"
    incline = 0.0  # [rad] random block tops have no slope for the body to follow

    def __post_init__(self) -> None:
        highest = max(0.1, 2 * self.block_size)  # [m] LittleDog's 0.1 m; two blocks' side
        if not (math.isfinite(self.max_height) and 0.0 <= self.max_height <= highest):
            raise ValueError(f"max_height must be in [0, {highest:g}] m, got {self.max_height}")
        if not (math.isfinite(self.block_size) and 0.01 <= self.block_size <= 0.5):
            raise ValueError(f"block_size must be in [0.01, 0.5] m, got {self.block_size}")
        if not self.x_end > self.x_start:
            raise ValueError(f"x_end must exceed x_start, got {self.x_start}, {self.x_end}")
        if not self.half_width > 0:
            raise ValueError(f"half_width must be > 0 m, got {self.half_width}")
        if not (math.isfinite(self.depth) and self.depth > 0):
            raise ValueError(f"depth must be finite and > 0 m, got {self.depth}")

    # ------------------------------------------------------------------ the map
    @cached_property
    def shape(self) -> tuple[int, int]:
        """(columns along x, rows along y) of the grid."""
        nx = math.ceil((self.x_end - self.x_start) / self.block_size - 1e-9)
        ny = math.ceil(2 * self.half_width / self.block_size - 1e-9)
        return nx, ny

    @cached_property
    def heights(self) -> np.ndarray:
        """(nx, ny) [m] block tops, seeded (``numpy.random.default_rng(seed)``), read-only."""
        rng = np.random.default_rng(self.seed)
        raw = rng.uniform(0.0, self.max_height, size=self.shape)
        tops = np.round(raw / HEIGHT_RESOLUTION) * HEIGHT_RESOLUTION
        tops.setflags(write=False)
        return tops

    @cached_property
    def _y_start(self) -> float:
        return -self.shape[1] * self.block_size / 2

    def block_at(self, x: float, y: float) -> Block | None:
        """The block whose top covers ``(x, y)`` [m], or ``None`` on the flat pad or outside."""
        ix = math.floor((x - self.x_start) / self.block_size)
        iy = math.floor((y - self._y_start) / self.block_size)
        nx, ny = self.shape
        if not (0 <= ix < nx and 0 <= iy < ny):
            return None
        return self._block(ix, iy, self.heights[ix, iy])

    def _block(self, ix: int, iy: int, top: float) -> Block:
        x0 = self.x_start + ix * self.block_size
        y0 = self._y_start + iy * self.block_size
        return Block(ix, iy, x0, x0 + self.block_size, y0, y0 + self.block_size, float(top))

    def blocks(self) -> list[Block]:
        """Every block of the grid, column by column."""
        h = self.heights
        return [
            self._block(ix, iy, h[ix, iy]) for ix in range(h.shape[0]) for iy in range(h.shape[1])
        ]

    @cached_property
    def _rows(self) -> list[list[float]]:
        return self.heights.tolist()

    def height_at(self, x: float, y: float) -> float:
        """[m] top of the block under ``(x, y)``; 0.0 on the flat pad and outside the grid."""
        ix = math.floor((x - self.x_start) / self.block_size)
        iy = math.floor((y - self._y_start) / self.block_size)
        nx, ny = self.shape
        if 0 <= ix < nx and 0 <= iy < ny:
            return self._rows[ix][iy]
        return 0.0

    @cached_property
    def _padded(self) -> np.ndarray:
        """(nx + 2, ny + 2) [m] :attr:`heights` inside a border of zeros (the plane), read-only."""
        padded = np.pad(self.heights, 1)
        padded.setflags(write=False)
        return padded

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """[m] :meth:`height_at` at every point of the arrays ``x``, ``y`` (one shape): a point
        off the grid has its cell index clipped into :attr:`_padded`'s border of zeros."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        ix = np.floor((x - self.x_start) / self.block_size).astype(int)
        iy = np.floor((y - self._y_start) / self.block_size).astype(int)
        nx, ny = self.shape
        # indices into _padded, off the grid clipped onto its border (np.clip's wrapper: ~4 us)
        ix = np.minimum(np.maximum(ix + 1, 0), nx + 1)
        iy = np.minimum(np.maximum(iy + 1, 0), ny + 1)
        return np.array(self._padded[ix, iy], dtype=float)

    # ------------------------------------------------------------------ the engine's bodies
    def boxes(self) -> tuple[TerrainBox, ...]:
        """One static box per block, for the world to build.

        Each box spans from ``depth`` (default :data:`BLOCK_DEPTH`) below the plane to its top;
        its colour shades from dark (low) to light (high). Contact parameters are left to the world.
        """
        out = []
        half = self.block_size / 2
        for b in self.blocks():
            half_z = (b.top + self.depth) / 2
            share = b.top / self.max_height if self.max_height > 0 else 0.0
            rgba = (_RGBA_LOW + share * (_RGBA_HIGH - _RGBA_LOW)).tolist()
            if (b.ix + b.iy) % 2:  # checkerboard shading so that equal neighbours stay visible
                rgba = [0.92 * v for v in rgba[:3]] + [1.0]
            centre = (b.x_min + half, b.y_min + half, b.top - half_z)
            out.append(TerrainBox(centre, (half, half, half_z), tuple(rgba)))
        return tuple(out)


STAIR_RISE = 0.04  # [m] height of each stair
STAIR_TREAD = 0.10  # [m] depth of each stair: longer than the stance's 0.133 m / 2, so that no
# leg pair straddles two rises at once, and a whole number of 5 cm block columns
STAIR_STEPS = 2  # [-] stairs up, then as many down
STAIR_LANDING = 0.15  # [m] the flat top between the flights
STAIR_INCLINE = math.atan2(STAIR_RISE, STAIR_TREAD)  # [rad] the flight's slope, 0.38 rad (21.8 deg)
STAIR_START_X = 0.15  # [m] the first rise: 8 cm ahead of the front feet (a 4 cm rise 3 cm ahead
# of a standing front foot meets its shin as the body shifts forward before the first swing)


@dataclass(frozen=True)
class StairTerrain(BlockTerrain):
    """A flight of :data:`STAIR_STEPS` stairs up and as many down, each ``rise`` high
    (:data:`STAIR_RISE`) and ``tread`` deep (:data:`STAIR_TREAD`), with a ``landing``
    (:data:`STAIR_LANDING`) between, starting at ``x_start`` (:data:`STAIR_START_X` from
    :func:`make_terrain`) after the flat start pad; built from the block grid (the same boxes,
    footholds and edge rules as the rough terrain), every row of a column at the same height.
    Another robot's flight: :meth:`wbj.locomotion.scale.CrawlScale.terrain` (every length
    scaled to its leg).

    ``incline`` (``atan2(rise, tread)``, :data:`STAIR_INCLINE` [rad]) tells the foothold planner
    that the terrain is a slope the body follows
    (:meth:`wbj.locomotion.footholds.FootholdPlanner.pose_for`)."""

    rise: float = STAIR_RISE  # [m] height of each stair
    tread: float = STAIR_TREAD  # [m] depth of each stair
    landing: float = STAIR_LANDING  # [m] the flat top between the flights

    name = "stairs"

    def __post_init__(self) -> None:
        BlockTerrain.__post_init__(self)
        if not (math.isfinite(self.rise) and self.rise > 0):
            raise ValueError(f"rise must be finite and > 0 m, got {self.rise}")
        for length in (self.tread, self.landing):
            cols = length / self.block_size
            if not (math.isfinite(cols) and cols >= 1 and abs(cols - round(cols)) <= 1e-9):
                raise ValueError(f"{length} m must be a whole number of {self.block_size} m blocks")

    @property
    def incline(self) -> float:
        """[rad] the flight's slope, rise over tread (:data:`STAIR_INCLINE`)."""
        return math.atan2(self.rise, self.tread)

    @cached_property
    def heights(self) -> np.ndarray:
        """(nx, ny) [m] the stairs' tops, column by column (the seed is not used)."""
        per_tread = round(self.tread / self.block_size)
        per_landing = round(self.landing / self.block_size)
        profile: list[float] = []
        for k in range(1, STAIR_STEPS + 1):
            profile += [k * self.rise] * per_tread
        profile += [STAIR_STEPS * self.rise] * per_landing
        for k in range(STAIR_STEPS - 1, -1, -1):
            profile += [k * self.rise] * per_tread
        nx, ny = self.shape
        column = np.array((profile + [0.0] * nx)[:nx])
        tops = np.repeat(column[:, None], ny, axis=1)
        tops.setflags(write=False)
        return tops


TERRAINS: tuple[str, ...] = ("flat", "rough", "stairs")
"""The terrain names :func:`make_terrain` knows."""


def make_terrain(
    kind: str, seed: int = 0, max_height: float | None = None
) -> FlatTerrain | BlockTerrain:
    """``"flat"`` -> :class:`FlatTerrain`; ``"rough"`` -> :class:`BlockTerrain` of ``seed`` with
    block tops uniform in ``[0, max_height]`` [m] (default :data:`MAX_BLOCK_HEIGHT`);
    ``"stairs"`` -> :class:`StairTerrain` (``max_height`` must be ``None``)."""
    if kind == "flat":
        return FlatTerrain()
    if kind == "rough":
        height = MAX_BLOCK_HEIGHT if max_height is None else float(max_height)
        return BlockTerrain(seed=int(seed), max_height=height)
    if kind == "stairs":
        if max_height is not None:
            raise ValueError("max_height applies to the rough terrain, not to the stairs")
        return StairTerrain(max_height=STAIR_STEPS * STAIR_RISE, x_start=STAIR_START_X)
    raise ValueError(f"unknown terrain {kind!r}; choose one of {TERRAINS}")
