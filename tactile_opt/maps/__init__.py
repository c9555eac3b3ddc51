"""The map as a product: the wall behind the tip-centre fits, a file another program can load,
and the mapping of a touch log recorded elsewhere.

* :mod:`~tactile_opt.maps.wall` — fitted tip-centre surfaces offset by the tip radius;
* :mod:`~tactile_opt.maps.fitted` — :class:`FittedMap`, the final map in plain values;
* :mod:`~tactile_opt.maps.map_file` — the map in the environment TOML format (``--map-out``);
* :mod:`~tactile_opt.maps.touch_log` — CSV / ``.npy`` touch logs with typed row errors;
* :mod:`~tactile_opt.maps.mapping` — :func:`map_touches`, the map of a touch log;
* :mod:`~tactile_opt.maps.summary` — the map's text and JSON reports.
"""

from tactile_opt.maps.fitted import FittedMap, MapSurface
from tactile_opt.maps.map_file import dumps_map, load_map, loads_map, save_map
from tactile_opt.maps.mapping import map_touches
from tactile_opt.maps.summary import map_json, map_lines
from tactile_opt.maps.touch_log import TouchLog, read_touch_log
from tactile_opt.maps.wall import WallMap, free_side, wall_points, wall_primitive

__all__ = [
    "FittedMap",
    "MapSurface",
    "TouchLog",
    "WallMap",
    "dumps_map",
    "free_side",
    "load_map",
    "loads_map",
    "map_json",
    "map_lines",
    "map_touches",
    "read_touch_log",
    "save_map",
    "wall_points",
    "wall_primitive",
]
