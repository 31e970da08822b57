"""Walking beyond the paper: a statically stable crawl over flat and rough terrain on the same
whole-body controllers (issue 10).

* :mod:`~wbj.locomotion.terrain` — flat ground and seeded block terrain (the World's protocol);
* :mod:`~wbj.locomotion.footholds` — footholds on the known terrain map, on the block tops;
* :mod:`~wbj.locomotion.gait` — the crawl: sequence, COM placement, swing path, touchdown;
* :mod:`~wbj.locomotion.step` — one step under feedback (one tick per stance set);
* :mod:`~wbj.locomotion.feedforward`, :mod:`~wbj.locomotion.potential` — the paper's two
  proposals, as options;
* :mod:`~wbj.locomotion.walk` — the walking loop; :mod:`~wbj.locomotion.measures` — its measures;
"""

from wbj.locomotion.gait import CRAWL_SEQUENCE, DEFAULT_GAIT, GaitParams
from wbj.locomotion.step import OPTIONS
from wbj.locomotion.terrain import BlockTerrain, FlatTerrain, make_terrain
from wbj.locomotion.walk import WALK_CONTROLLERS, WalkResult, walk

__all__ = [
    "CRAWL_SEQUENCE",
    "DEFAULT_GAIT",
    "OPTIONS",
    "WALK_CONTROLLERS",
    "BlockTerrain",
    "FlatTerrain",
    "GaitParams",
    "WalkResult",
    "make_terrain",
    "walk",
]
