"""A slide along a wall, by exact geometry (numpy only; used by
:meth:`~tactile_opt.probing.GeometricProbe.move_slide`).

An impedance-controlled arm can keep its tip on a wall while it moves: the commanded tip
position lies ``press`` beyond the wall, the wall pushes back, and the tip follows the wall.
Where the wall is not within ``press`` of where the map predicts it (an opening, a branch's
mouth), nothing pushes back and the tip gives way: the contact is lost there, which the arm
senses as its tip reaching the commanded position. A wall that stands across the path stops
the tip with a contact.

:func:`follow_wall` models this on the free space of an environment: at each commanded point
``P_k`` (on the predicted tip-centre wall, normal ``N_k`` into the wall) a ray from
``P_k − standoff·N_k`` along ``N_k`` finds the true wall within ``standoff + press``; the tip
moves between consecutive wall points lifted ``lift`` into the free space, and a wall crossed
on the way is a contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray

__all__ = ["SlideTrace", "follow_wall"]


@dataclass(frozen=True, eq=False)
class SlideTrace:
    """How a slide went (ground truth of the simulator; :meth:`move_slide` turns it into a
    :class:`~tactile_opt.probing.ProbeResult`).

    Parameters
    ----------
    status : {"slid", "departed", "contact", "workspace"}
        The whole path followed; the wall lost; a wall across the path; the workspace left.
    held : int
        Number of commanded points at which the tip was held on the wall.
    wall : (held, 3) ndarray
        True tip centres on the wall at those points [m].
    stop : (3,) ndarray or None
        The contact point (``"contact"``) or the commanded point where the wall gave way
        (``"departed"``) [m].
    normal : (3,) ndarray or None
        The true wall normal at a contact, into the wall.
    label : str or None
        The label of the wall met (``"contact"``).
    direction : (3,) ndarray or None
        Direction of travel at a contact.
    """

    status: str
    held: int
    wall: FloatArray
    stop: FloatArray | None = None
    normal: FloatArray | None = None
    label: str | None = None
    direction: FloatArray | None = None


def follow_wall(
    free,
    workspace,
    start: FloatArray,
    points: FloatArray,
    normals: FloatArray,
    *,
    press: float,
    standoff: float = 0.01,
    lift: float = 0.001,
    block: int = 10,
    max_slope: float = 0.001,
) -> SlideTrace:
    """Slide from the wall point ``start`` (3,) along ``points`` (K, 3) with ``normals``
    (K, 3) into the wall (module docstring).

    The tip follows the wall it is on, not the map: the commanded path is shifted along the
    normals by the offset of the wall from the map's, extrapolated from the blocks of
    ``block`` points already held, so a map millimetres off far from its touches does not
    read as an opening; only a wall that gives way by more than ``press`` from where it was
    does.

    Parameters
    ----------
    free : Environment
        The free space the tip centre moves in (eroded by the tip radius).
    workspace : Workspace
        The reachable set; the slide ends where its next point leaves it.
    start : (3,) ndarray
        Tip centre on the wall where the slide begins [m].
    points, normals : (K, 3) ndarray
        Commanded tip-centre path on the predicted wall [m] and unit normals into it.
    press : float
        Commanded depth beyond the wall [m].
    standoff : float
        How far in front of the wall the true wall is still found [m] (a wall nearer than
        that is an obstacle).
    lift : float
        Height above the wall of the chords checked for walls across the path [m].
    block : int
        Points per update of the offset.
    max_slope : float
        Largest change of the offset per commanded point [m] (0.2 m per metre at 5 mm
        steps).
    """
    # the offset of the wall from the map along the path, extrapolated from the last two
    # blocks (the median depth of each, so that a few points on a branch's wall past an
    # opening's rim do not move it): a map millimetres off varies slowly along the path
    known = [(0.0, float((start - points[0]) @ normals[0]))]
    last = points[0] + (min(known[0][1], 0.0) - lift) * normals[0]
    walls: list[FloatArray] = []
    for i in range(0, len(points), block):
        idx = np.arange(i, min(i + block, len(points)), dtype=float)
        offset = _extrapolate(known, idx, max_slope)
        pts = points[i : i + block] + offset[:, None] * normals[i : i + block]
        nrm = normals[i : i + block]
        k, wall, event = _follow_block(free, workspace, last, pts, nrm, press, standoff, lift)
        walls.append(wall[:k])
        if event is not None:
            held = np.vstack(walls)
            return SlideTrace(event[0], i + k, held, *event[1:])
        depth = np.einsum("ij,ij->i", wall - points[i : i + block], nrm)
        known = [known[-1], (float(np.mean(idx)), float(np.median(depth)))]
        last = pts[-1] + (min(float((wall[-1] - pts[-1]) @ nrm[-1]), 0.0) - lift) * nrm[-1]
    return SlideTrace("slid", len(points), np.vstack(walls))


def _extrapolate(known: list[tuple[float, float]], idx: FloatArray, max_slope: float):
    """Offsets at path indices ``idx`` on the line through the last two ``(index, offset)``
    pairs, its slope clipped to ``max_slope`` per point."""
    (i0, e0), (i1, e1) = known[0], known[-1]
    slope = 0.0 if i1 <= i0 else float(np.clip((e1 - e0) / (i1 - i0), -max_slope, max_slope))
    return e1 + slope * (idx - i1)


def _follow_block(free, workspace, last, points, normals, press, standoff, lift):
    """One block of :func:`follow_wall`: ``(points held, wall (K, 3), event)`` with the event
    ``(status, stop, normal, label, direction)`` or None."""
    a = points - standoff * normals
    free_a = free.contains(a)
    hits = free.cast_rays(a, normals, max_distance=standoff + press)
    on = free_a & np.asarray(hits.hit, dtype=bool)
    wall = np.where(on[:, None], np.asarray(hits.points, dtype=float), np.nan)
    # the chords run lift in front of the wall, or of the commanded path where the wall lies
    # beyond it (a branch's wall just past an opening's rim): a wall in front of the path is
    # met, an opening's rim is not cut
    depth = np.minimum(np.einsum("ij,ij->i", wall - points, normals), 0.0)
    lifted = points + (np.where(on, depth, 0.0) - lift)[:, None] * normals
    target = lifted
    origin = np.vstack([last, lifted[:-1]])
    # a chord from a point off the wall (after an opening or an obstacle) is never used
    origin = np.where(np.isfinite(origin).all(axis=1)[:, None], origin, points - lift * normals)
    step = target - origin
    length = np.linalg.norm(step, axis=1)
    ok = length > 1e-12
    direction = np.where(ok[:, None], step / np.where(ok, length, 1.0)[:, None], normals)
    chord = free.cast_rays(origin, direction, max_distance=np.maximum(length, 1e-9))
    blocked = np.asarray(chord.hit, dtype=bool) & ok
    inside = workspace.contains(np.where(on[:, None], wall, points))
    events = blocked | ~on | ~inside
    if not np.any(events):
        return len(points), wall, None
    k = int(np.argmax(events))
    if blocked[k]:
        stop = np.asarray(chord.points[k], dtype=float)
        normal = np.asarray(chord.normals[k], dtype=float)
        return k, wall, ("contact", stop, normal, chord.labels[k], direction[k])
    if not inside[k]:
        return k, wall, ("workspace", None, None, None, None)
    if free_a[k]:  # no wall within press of where it was: the tip gave way
        return k, wall, ("departed", points[k] + press * normals[k], None, None, None)
    # rock ahead that the chord did not cross: it began on that wall (a corner met exactly);
    # cast again from a little way back
    back = origin[k] - 2.0 * lift * direction[k]
    again = free.cast_rays(back[None], direction[k][None], max_distance=length[k] + 2.0 * lift)
    if bool(again.hit[0]):
        stop = np.asarray(again.points[0], dtype=float)
        normal = np.asarray(again.normals[0], dtype=float)
        return k, wall, ("contact", stop, normal, again.labels[0], direction[k])
    return k, wall, ("slid", None, None, None, None)
