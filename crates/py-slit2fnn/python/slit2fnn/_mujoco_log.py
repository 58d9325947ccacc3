"""The MCAP log of a :func:`slit2fnn.mujoco.track` run (``mcap=``): the
model's geoms as the shapes of Foxglove's 3-D scene with their poses at
the scene's frames (the robot as it moved, and translucent where the
reference puts the controlled joints), the takeovers and MuJoCo's warnings
as events, and the run's metadata. The file itself is written by
``_native.JointsLog`` (``delta_log::joints_log``): opened before the run,
written whole after it, nothing at the path if the run fails.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Optional, Sequence, Tuple

import mujoco
import numpy as np
import numpy.typing as npt

from . import _native

FloatArray = npt.NDArray[np.float64]

#: A shape of the scene as ``_native.JointsLog.write`` takes it: kind,
#: full extents (m), colour.
Shape = Tuple[str, List[float], List[float]]

#: The extent of a plane MuJoCo draws as infinite (size 0), m.
_INFINITE_PLANE_M = 10.0


def _shape(m: "mujoco.MjModel", g: int) -> Optional[Shape]:
    """Geom ``g`` as Foxglove draws it, or None where MuJoCo hides it by
    default (groups 3 and up, transparent)."""
    rgba = m.mat_rgba[m.geom_matid[g]] if m.geom_matid[g] >= 0 else m.geom_rgba[g]
    if m.geom_group[g] > 2 or rgba[3] == 0:
        return None
    t, s = int(m.geom_type[g]), m.geom_size[g]
    T = mujoco.mjtGeom
    if t == T.mjGEOM_SPHERE:
        kind, size = "sphere", [2 * s[0]] * 3
    elif t == T.mjGEOM_ELLIPSOID:
        kind, size = "sphere", list(2 * s)
    elif t == T.mjGEOM_CAPSULE:
        # A cylinder over the capsule's length, caps included.
        kind, size = "cylinder", [2 * s[0], 2 * s[0], 2 * s[1] + 2 * s[0]]
    elif t == T.mjGEOM_CYLINDER:
        kind, size = "cylinder", [2 * s[0], 2 * s[0], 2 * s[1]]
    elif t == T.mjGEOM_BOX:
        kind, size = "cube", list(2 * s)
    elif t == T.mjGEOM_PLANE:
        kind = "cube"
        size = [2 * s[0] or _INFINITE_PLANE_M, 2 * s[1] or _INFINITE_PLANE_M, 1e-3]
    else:
        # Meshes, height fields and others: their bounding box.
        kind, size = "cube", list(2 * m.geom_aabb[g, 3:])
    return kind, [float(x) for x in size], [float(x) for x in rgba]


def quaternions(xmat: FloatArray) -> FloatArray:
    """Rotation matrices (..., 9, row-major) as unit quaternions (..., 4:
    x, y, z, w): each component's size from the diagonal, its sign from
    the antisymmetric part, all at once."""
    r = xmat.reshape(*xmat.shape[:-1], 3, 3)
    d0, d1, d2 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]

    def half(v: FloatArray) -> FloatArray:
        out: FloatArray = 0.5 * np.sqrt(np.maximum(v, 0.0))
        return out

    w = half(1.0 + d0 + d1 + d2)
    x = np.copysign(half(1.0 + d0 - d1 - d2), r[..., 2, 1] - r[..., 1, 2])
    y = np.copysign(half(1.0 - d0 + d1 - d2), r[..., 0, 2] - r[..., 2, 0])
    z = np.copysign(half(1.0 - d0 - d1 + d2), r[..., 1, 0] - r[..., 0, 1])
    q = np.stack([x, y, z, w], axis=-1)
    out: FloatArray = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return out


class TrackLog:
    """The log of one run, opened at ``path`` before it (a path that cannot
    be written, or that is the model's own file, is refused here): the
    loop hands it the full ``qpos`` at each scene frame (:meth:`frame`),
    then :meth:`write` writes the record. Geoms welded to the world are
    drawn once; the others at every frame."""

    def __init__(
        self,
        path: Any,
        m: "mujoco.MjModel",
        joint_names: Sequence[str],
        dt: float,
        compression: Optional[str],
        model_path: Optional[str],
        metadata: Dict[str, str],
    ) -> None:
        inputs = [("model", model_path)] if model_path is not None else []
        self.native = _native.JointsLog(path, list(joint_names), metadata, compression, inputs)
        self.every = max(1, round(1.0 / (_native.JointsLog.SCENE_RATE_HZ * dt)))
        self.m = m
        shown = [(g, sh) for g in range(m.ngeom) if (sh := _shape(m, g)) is not None]
        fixed = [m.body_weldid[m.geom_bodyid[g]] == 0 for g, _ in shown]
        self.fixed = [g for (g, _), f in zip(shown, fixed) if f]
        self.fixed_shapes = [sh for (_, sh), f in zip(shown, fixed) if f]
        self.moving = [g for (g, _), f in zip(shown, fixed) if not f]
        self.shapes = [sh for (_, sh), f in zip(shown, fixed) if not f]
        self.periods: List[int] = []
        self.qpos: List[FloatArray] = []

    def frame(self, k: int, qpos: FloatArray) -> None:
        """The state at control period ``k``, kept when ``k`` is a scene
        frame."""
        if k % self.every == 0:
            self.periods.append(k)
            self.qpos.append(np.array(qpos))

    def _poses(self, states: List[FloatArray], geoms: List[int]) -> Tuple[FloatArray, FloatArray]:
        """The ``geoms``' positions (frames, geoms, 3) and orientations
        (frames, geoms, 4) at each of the ``states`` (full ``qpos``)."""
        d = mujoco.MjData(self.m)
        pos = np.empty((len(states), len(geoms), 3))
        mat = np.empty((len(states), len(geoms), 9))
        for f, q in enumerate(states):
            d.qpos[:] = q
            mujoco.mj_kinematics(self.m, d)
            pos[f] = d.geom_xpos[geoms]
            mat[f] = d.geom_xmat[geoms]
        return pos, quaternions(mat)

    def write(
        self,
        record: Dict[str, Any],
        gear: FloatArray,
        qpos_index: npt.NDArray[np.intp],
        events: List[Tuple[float, str, str]],
    ) -> Dict[str, int]:
        """Writes the log of the periods in ``record`` (``t``, ``q``,
        ``q_ref``, ... of equal length): the scene's frames among them, the
        robot at ``qpos`` and at the reference."""
        steps = len(record["t"])
        frames = [(k, q) for k, q in zip(self.periods, self.qpos) if k < steps]
        scene: Any = None
        if frames and (self.shapes or self.fixed_shapes):
            states = [q for _, q in frames]
            at_ref = []
            for k, q in frames:
                r = np.array(q)
                r[qpos_index] = record["q_ref"][k]
                at_ref.append(r)
            times = np.array([record["t"][k] for k, _ in frames], dtype=np.float64)
            fp, fo = self._poses(states[:1], self.fixed)
            fixed = (self.fixed_shapes, fp[0], fo[0]) if self.fixed_shapes else None
            scene = (fixed, self.shapes, times, *self._poses(states, self.moving), self._poses(at_ref, self.moving))
        counts: Dict[str, int] = self.native.write(record, [float(g) for g in gear], scene, events)
        return counts


def metadata(
    controller: str,
    model: str,
    plant_names: Sequence[str],
    dt: float,
    duration: float,
    settings: Dict[str, Any],
) -> Dict[str, str]:
    """The log's ``run`` metadata: what ran, on what, how."""
    return {
        "source": "slit2fnn.mujoco.track",
        "controller": controller,
        "model": model,
        "actuators": ",".join(plant_names),
        "dt_s": repr(dt),
        "duration_s": repr(duration),
        "settings": json.dumps(settings, sort_keys=True, default=str),
    }


def events(
    t_end: float, joints: Sequence[str], takeover: Sequence[Optional[float]], warnings: Sequence[str], stopped: bool
) -> List[Tuple[float, str, str]]:
    """The log's events: each joint's takeover, MuJoCo's warnings (at the
    end: MuJoCo does not say when), and an interruption."""
    out = [
        (
            float(x),
            "takeover",
            f"joint {j!r}: the network takes over (|tau_nn| > |tau_pd|, low-passed, from here to the end)",
        )
        for j, x in zip(joints, takeover)
        if x is not None
    ]
    out.extend((t_end, "warning", f"MuJoCo: {w}") for w in warnings)
    if stopped:
        out.append((t_end, "interrupted", "the run was stopped by Ctrl-C here"))
    return sorted(out, key=lambda e: e[0])
