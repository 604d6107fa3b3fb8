"""navspace: navigable free space from sparse, noisy SLAM map points.

Map points and the trajectory the robot drove become a chain of overlapping convex regions
{x | A x <= b}, each certified free of every kept map point, ready for planning::

    import navspace
    pts = navspace.read_points("points.ply")
    traj = navspace.read_trajectory("trajectory.tum")
    m = navspace.build_free_space(pts, traj, unknown="occupied")
    idx = navspace.RegionIndex(m, robot_radius=0.05)
    idx.contains(states)                   # (N, 3) -> (N,) bool
    path = navspace.plan(m, start, goal)   # path.waypoints, path.status, path.regions
    navspace.save_map(m, "out"); m2 = navspace.load_map("out")

Options are keyword arguments named as in the C++ options (``navspace::BuildOptions``): the
top-level ones directly (``seed_spacing=0.3``, ``unknown="free"``), nested ones as a dict
(``filters={"swept_radius": 0.2}``) or dotted (``**{"inflation.margin": 0.05}``). A length left
at None is auto: a multiple of the map's own scale.

Errors: bad data raises InputError (a ValueError; InputFileError, also an OSError, for a file
that cannot be opened), an option out of range OptionError (a ValueError), a result that cannot
be written OutputError (an OSError); the messages are the C++ library's, naming file, line,
field, value and rule. Long calls release the GIL.
"""

from . import _navspace
from ._navspace import (
    BuildOptions,
    Certificate,
    Ellipsoid,
    EvaluationOptions,
    FilterOptions,
    FreeSpaceMap,
    GroundTruth,
    IncrementalUpdate,
    InflationOptions,
    InputError,
    InputFileError,
    MapPoints,
    MvieOptions,
    ObservedFreeOptions,
    OccupancyGrid,
    OptionError,
    OutputError,
    Region,
    RegionGraph,
    RegionIndex,
    RegionPath,
    Trajectory,
    VerticalOptions,
    World,
    load_map,
    make_world,
    occupancy_grid,
    plan,
    read_map_with_poses,
    read_points,
    read_trajectory,
    region_graph_json,
    regions_obj,
    save_map,
    world_names,
)

__all__ = [
    "BuildOptions", "Certificate", "Ellipsoid", "EvaluationOptions", "FilterOptions",
    "FreeSpaceMap", "GroundTruth", "IncrementalBuilder", "IncrementalUpdate", "InflationOptions",
    "InputError", "InputFileError", "MapPoints", "MvieOptions", "ObservedFreeOptions",
    "OccupancyGrid", "OptionError", "OutputError", "Region", "RegionGraph", "RegionIndex", "RegionPath",
    "Trajectory", "VerticalOptions", "World", "build_free_space", "build_options", "evaluate",
    "load_map", "make_world", "occupancy_grid", "plan", "read_map_with_poses", "read_points",
    "read_trajectory",
    "region_graph_json", "regions_obj", "save_map",
    "world_names",
]

_OPTION_TYPES = (BuildOptions, FilterOptions, VerticalOptions, ObservedFreeOptions,
                 InflationOptions, MvieOptions, EvaluationOptions)


def _options_repr(self):
    fields = ", ".join(f"{name}={getattr(self, name)!r}" for name in type(self)._fields)
    return f"{type(self).__name__}({fields})"


for _t in _OPTION_TYPES:
    _t.__repr__ = _options_repr
del _t


def _set_options(options, values, where, prefix=""):
    """Sets `values` (a dict of option names, dotted or nested) on `options` in place."""
    for key, value in values.items():
        target, parts = options, key.split(".")
        for part in parts[:-1]:
            if part not in type(target)._fields or not isinstance(
                    getattr(target, part), _OPTION_TYPES):
                raise TypeError(f"{where}() got an unknown option '{prefix}{key}'")
            target = getattr(target, part)
        name = parts[-1]
        if name not in type(target)._fields:
            known = ", ".join(type(target)._fields)
            raise TypeError(f"{where}() got an unknown option '{prefix}{key}' "
                            f"(options of {type(target).__name__}: {known})")
        current = getattr(target, name)
        if isinstance(current, _OPTION_TYPES) and isinstance(value, dict):
            _set_options(current, value, where, prefix=f"{prefix}{key}.")
            continue
        try:
            setattr(target, name, value)
        except TypeError:
            kind = type(current).__name__ if current is not None else "a number or None"
            error = OptionError(f"{prefix}{key} = {value!r}. Violated constraint: {kind}")
            error.field = f"{prefix}{key}"
            raise error from None


def build_options(options=None, **kwargs):
    """A BuildOptions: a copy of `options` (or the defaults) with the keyword options set.

    Raises TypeError for an unknown name, OptionError for a value of the wrong type; ranges are
    checked by BuildOptions.validate() and by the build.
    """
    return _options_from(options, kwargs, "build_options")


def _options_from(options, kwargs, where):
    result = BuildOptions()
    if options is not None:
        if not isinstance(options, BuildOptions):
            raise TypeError(f"{where}() options: expected a navspace.BuildOptions, got "
                            f"{type(options).__name__}")
        _copy_into(result, options)
    _set_options(result, kwargs, where)
    return result


def _copy_into(target, source):
    for name in type(source)._fields:
        value = getattr(source, name)
        if isinstance(value, _OPTION_TYPES):
            _copy_into(getattr(target, name), value)
        else:
            setattr(target, name, value)


def build_free_space(points, trajectory, options=None, **kwargs):
    """Certified free space from map points and the trajectory that saw them.

    points: a MapPoints (read_points; its observations serve the occupied policy) or an (N, 3)
    array. trajectory: a Trajectory (read_trajectory) or an (N, 3) array of positions.
    options: a BuildOptions; keyword options override it (names as in the C++ options).
    Returns a FreeSpaceMap with the build's report (``m.report``, ``m.summary``).
    """
    opts = _options_from(options, kwargs, "build_free_space")
    return _navspace._build_free_space(points, trajectory, opts)


def evaluate(map, truth, **kwargs):
    """Metrics of `map` against a world's ground truth (navspace eval): boundary error per wall,
    coverage and unsafe volume, as a dict (format navspace.evaluation/1). Keyword options:
    cell_length, samples, seed, deep_unsafe_depth."""
    options = EvaluationOptions()
    _set_options(options, kwargs, "evaluate")
    return _navspace._evaluate(map, truth, options)


class IncrementalBuilder(_navspace.IncrementalBuilder):
    """Free space for a robot that is still mapping: add(poses, points, observations) or
    add_keyframe(pose, points, seen_again) as keyframes arrive.

    Options as for build_free_space. The first `warmup_keyframes` keyframes are gathered, then the
    auto lengths are fixed from them (``options``); from then on the map equals build_free_space
    on everything so far with those options. The body frame is detected again on every build;
    up is held while its estimate stays within its own wander, and floor and ceiling planes while
    their fit stays within two plane tolerances (``options`` carries what was held; an update's
    ``structure_changed`` says where they moved).
    """

    def __init__(self, options=None, warmup_keyframes=20, **kwargs):
        super().__init__(_options_from(options, kwargs, "IncrementalBuilder"), warmup_keyframes)
