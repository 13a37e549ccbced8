"""A rerun recording (.rrd) of hands, objects, contacts, joint angles, probabilities and results.

Entity layout (``<scene>`` is one hand's world, usually the hand name):

- ``world/<scene>/links/<link>``: link transform (world from link) over time; the link's
  visual mesh is a static child ``…/visual`` in the link frame.
- ``world/<scene>/object``: object pose over time; ``…/object/mesh`` the object's mesh,
  logged when the object is set (so a scene can change objects between trials).
- ``world/<scene>/contacts``: contact points and normal-force arrows (sparse, immediate).
- ``joints/<group>/<joint>``: joint angles (rad) as scalars; ``group`` is a hand name
  (e.g. ``human`` next to ``sah``) so human and robot curves sit side by side.
- ``classifier/<grasp_type>``: class probabilities; ``results/<scene>/…``: trial scalars.
- ``log``: phases, recognised grasps and results as text.

Time-series data is buffered and sent with ``send_columns`` on :meth:`RerunWriter.flush`
(call it at the end of each trial; :meth:`close` flushes too) — far cheaper than one
``log`` call per step (facts.md §8). Timelines: ``step`` (sequence) and ``sim_time`` (s).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from graspsim.errors import GraspSimError
from graspsim.log.geometry import urdf_link_meshes
from graspsim.log.live import LiveStream, LiveTarget, attach_sinks
from graspsim.model.transforms import matrix_to_quat

_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-+]")


def entity_part(name: str) -> str:
    """A name made safe as one entity-path part (no '/', spaces or other specials)."""
    return _UNSAFE.sub("_", str(name)) or "_"


def _rgba8(rgba: Sequence[float]) -> list[int]:
    return [int(round(255 * min(1.0, max(0.0, float(c))))) for c in rgba]


def _pose_rows(values: Sequence) -> np.ndarray:
    """(K, 7) rows [x, y, z, qx, qy, qz, qw] from 4x4 matrices or (position, quat) pairs."""
    if isinstance(values, np.ndarray) and values.ndim == 3 and values.shape[1:] == (4, 4):
        return np.concatenate([values[:, :3, 3], matrix_to_quat(values)], axis=1)
    rows = np.empty((len(values), 7))
    for k, value in enumerate(values):
        if isinstance(value, np.ndarray) and value.shape == (4, 4):
            rows[k, :3] = value[:3, 3]
            rows[k, 3:] = matrix_to_quat(value)
        else:
            rows[k, :3], rows[k, 3:] = value[0], value[1]
    return rows


class _Group:
    """Buffered rows of a group of entities logged together: one array per time step."""

    __slots__ = ("entities", "steps", "times", "rows")

    def __init__(self, entities: tuple[str, ...]) -> None:
        self.entities = entities
        self.steps: list[int] = []
        self.times: list[float] = []
        self.rows: list[np.ndarray] = []


class RerunWriter:
    """Writes one recording: static geometry, buffered per-trial columns, text and a blueprint.

    The recording goes to the .rrd at ``path`` and/or to a live viewer (``live``, see
    graspsim.log.live); with both, the file holds exactly what it would hold alone.
    """

    def __init__(self, path: str | Path | None, recording_id: str | None = None,
                 application_id: str = "graspsim", max_rows: int = 200_000,
                 live: LiveTarget | None = None):
        self.path = Path(path) if path is not None else None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self.recording_id = recording_id
        self.max_rows = int(max_rows)
        self._rec = rr.RecordingStream(application_id, recording_id=recording_id)
        #: where the live copy goes (None: file only)
        self.live: LiveStream | None = attach_sinks(self._rec, self.path, live)
        self._step, self._time = 0, 0.0
        self._transforms: dict[tuple, _Group] = {}  # rows: (K, 4, 4) matrices or (K, 7)
        self._scalars: dict[tuple, _Group] = {}  # rows: (K,)
        self._time_sent = True
        self._rows = 0
        self._scenes: list[str] = []
        self._joint_groups: list[str] = []
        self._blueprint_sent: tuple | None = None  # the scenes and groups it was sent for
        self._closed = False

    # ------------------------------------------------------------------ time
    def set_time(self, step: int, sim_time: float) -> None:
        """Set the current step and simulated time (s) for everything logged next."""
        self._step, self._time = int(step), float(sim_time)
        self._time_sent = False  # sent to rerun only before an immediate log (cheap buffering)

    def _send_time(self) -> None:
        if not self._time_sent:
            self._rec.set_time("step", sequence=self._step)
            self._rec.set_time("sim_time", duration=self._time)
            self._time_sent = True

    # ------------------------------------------------------------------ static geometry
    def add_hand(self, scene: str, urdf_path: str | Path) -> tuple[str, ...]:
        """Log a hand's link meshes (static, from its URDF visuals); returns the link names."""
        scene = self._scene(scene)
        links = []
        for mesh in urdf_link_meshes(urdf_path):
            entity = f"world/{scene}/links/{entity_part(mesh.link)}/visual"
            self._rec.log(entity, rr.Mesh3D(vertex_positions=mesh.vertices,
                                            triangle_indices=mesh.faces,
                                            vertex_normals=mesh.normals,
                                            albedo_factor=_rgba8(mesh.rgba)), static=True)
            links.append(mesh.link)
        return tuple(links)

    def set_object(self, scene: str, obj, rgba: Sequence[float] | None = None) -> None:
        """Log the object of a scene (an ObjectSpec or a trimesh) from the current time on."""
        scene = self._scene(scene)
        self._send_time()
        mesh = obj.trimesh() if hasattr(obj, "trimesh") else obj
        color = rgba or getattr(obj, "color", (0.8, 0.5, 0.2, 1.0))
        self._rec.log(f"world/{scene}/object/mesh", rr.Mesh3D(
            vertex_positions=np.asarray(mesh.vertices, dtype=np.float32),
            triangle_indices=np.asarray(mesh.faces, dtype=np.uint32),
            vertex_normals=np.asarray(mesh.vertex_normals, dtype=np.float32),
            albedo_factor=_rgba8(color)))

    # ------------------------------------------------------------------ buffered columns
    def link_poses(self, scene: str, poses: Mapping[str, object]) -> None:
        """Buffer world-from-link poses (4x4 or (position, quat xyzw)) at the current time."""
        links = tuple(poses)
        values = list(poses.values())
        try:
            row = np.asarray(values, dtype=float)  # (K, 4, 4): quaternions in bulk at flush
        except ValueError:  # ragged: (position, quaternion) pairs
            row = None
        if row is None or row.shape[1:] != (4, 4):
            row = _pose_rows(values)
        self._buffer(self._transforms, ("links", self._scene(scene), links), row)

    def object_pose(self, scene: str, position, quaternion) -> None:
        """Buffer the object pose (position, quaternion xyzw) at the current time."""
        row = np.concatenate([np.asarray(position, float), np.asarray(quaternion, float)])
        self._buffer(self._transforms, ("object", self._scene(scene), ("object",)), row[None])

    def declare_joint_group(self, group: str) -> None:
        """Give ``group`` its joint-angle view in the blueprint before any angle is logged."""
        group = entity_part(group)
        if group not in self._joint_groups:
            self._joint_groups.append(group)

    def joint_angles(self, group: str, names: Sequence[str], values) -> None:
        """Buffer joint angles (rad) of one hand under joints/<group>/<joint>."""
        group = entity_part(group)
        if group not in self._joint_groups:
            self._joint_groups.append(group)
        values = np.array(values, dtype=float).reshape(-1)
        if len(values) != len(names):
            raise GraspSimError(f"joint_angles: {len(names)} names but {len(values)} values")
        self._buffer(self._scalars, ("joints", group, tuple(names)), values)

    def probabilities(self, probs: Mapping[str, float]) -> None:
        """Buffer class probabilities under classifier/<label>."""
        self._buffer(self._scalars, ("classifier", "", tuple(probs)),
                     np.fromiter(probs.values(), dtype=float, count=len(probs)))

    def scalar(self, entity: str, value: float) -> None:
        """Buffer any scalar time series at ``entity``."""
        self._buffer(self._scalars, ("", "", (entity,)), np.array([float(value)]))

    # ------------------------------------------------------------------ whole trajectories
    def link_pose_columns(self, scene: str, steps, sim_times,
                          poses: Mapping[str, np.ndarray]) -> None:
        """Send a whole trajectory at once: ``poses`` maps link -> (N, 4, 4) world-from-link."""
        scene = self._scene(scene)
        indexes = self._time_columns(steps, sim_times)
        links = list(poses)
        if not links:
            return
        stacked = np.stack([np.asarray(poses[k], dtype=float).reshape(-1, 4, 4) for k in links])
        n_links, n = stacked.shape[:2]
        rows = _pose_rows(stacked.reshape(n_links * n, 4, 4)).reshape(n_links, n, 7)  # one call
        for k, link in enumerate(links):
            self._rec.send_columns(f"world/{scene}/links/{entity_part(link)}", indexes=indexes,
                                   columns=rr.Transform3D.columns(translation=rows[k, :, :3],
                                                                  quaternion=rows[k, :, 3:]))

    def joint_angle_columns(self, group: str, names: Sequence[str], steps, sim_times,
                            values) -> None:
        """Send a whole joint trajectory at once: ``values`` is (N, len(names)) in radians."""
        group = entity_part(group)
        if group not in self._joint_groups:
            self._joint_groups.append(group)
        values = np.asarray(values, dtype=float).reshape(len(steps), len(names))
        indexes = self._time_columns(steps, sim_times)
        for k, name in enumerate(names):
            self._rec.send_columns(f"joints/{group}/{entity_part(name)}", indexes=indexes,
                                   columns=rr.Scalars.columns(scalars=values[:, k]))

    # ------------------------------------------------------------------ immediate
    def contacts(self, scene: str, points, normals, forces, newtons_per_metre: float = 50.0
                 ) -> None:
        """Log contact points and normal-force arrows (length = force / newtons_per_metre)."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        normals = np.asarray(normals, dtype=float).reshape(-1, 3)
        forces = np.asarray(forces, dtype=float).reshape(-1)
        vectors = normals * (forces / newtons_per_metre)[:, None]
        entity = f"world/{self._scene(scene)}/contacts"
        self._send_time()
        self._rec.log(entity, rr.Points3D(points, radii=0.002, colors=[255, 40, 40]),
                      rr.Arrows3D(origins=points, vectors=vectors, colors=[255, 200, 0]))

    def text(self, message: str, level: str = "INFO") -> None:
        """Log a line to the text log (phases, recognised grasps, results)."""
        self._send_time()
        self._rec.log("log", rr.TextLog(str(message), level=level))

    def result(self, scene: str, result) -> None:
        """Log a trial result (a TrialResult or a dict) as a text line plus scalars."""
        data = result if isinstance(result, Mapping) else _as_dict(result)
        scene = self._scene(scene)
        success = bool(data.get("success"))
        reason = data.get("reason")
        quality = data.get("quality") or {}
        line = (f"{scene}: {data.get('grasp_type', '?')} on {data.get('object', '?')} -> "
                f"{'success' if success else 'failed'}" + (f" ({reason})" if reason else ""))
        self.text(line, level="INFO" if success else "WARN")
        self.scalar(f"results/{scene}/success", 1.0 if success else 0.0)
        if "epsilon" in quality:
            self.scalar(f"results/{scene}/epsilon", float(quality["epsilon"]))

    # ------------------------------------------------------------------ output
    def flush(self) -> None:
        """Send every buffered column (one send_columns per entity) and empty the buffers."""
        for key in sorted(self._transforms):
            group = self._transforms[key]
            indexes = self._indexes(group)
            if all(r.shape[1:] == (4, 4) for r in group.rows):  # one bulk conversion
                stacked = np.stack(group.rows)
                n, k = stacked.shape[:2]
                data = _pose_rows(stacked.reshape(n * k, 4, 4)).reshape(n, k, 7)
            else:
                data = np.stack([r if r.shape[1:] == (7,) else _pose_rows(r)
                                 for r in group.rows])  # (N, K, 7)
            for k, entity in enumerate(self._entities(key)):
                self._rec.send_columns(entity, indexes=indexes, columns=rr.Transform3D.columns(
                    translation=data[:, k, :3], quaternion=data[:, k, 3:]))
        for key in sorted(self._scalars):
            group = self._scalars[key]
            indexes = self._indexes(group)
            data = np.stack(group.rows)  # (N, K)
            for k, entity in enumerate(self._entities(key)):
                self._rec.send_columns(entity, indexes=indexes,
                                       columns=rr.Scalars.columns(scalars=data[:, k]))
        self._transforms.clear()
        self._scalars.clear()
        self._rows = 0
        if self.live is not None and self._blueprint_sent is not None \
                and self._blueprint_sent != self._layout():
            self.send_blueprint()  # a viewer watching live sees new views as they appear

    def blueprint(self) -> rrb.Blueprint:
        """The layout: a 3D view per scene; joint angles, probabilities and the text log."""
        views3d = [rrb.Spatial3DView(origin=f"world/{s}", name=s) for s in self._scenes]
        joints = [rrb.TimeSeriesView(origin=f"joints/{g}", name=f"{g} joint angles")
                  for g in self._joint_groups]
        right = rrb.Vertical(
            rrb.Vertical(*joints, name="joint angles: human vs robots") if joints
            else rrb.TimeSeriesView(origin="joints", name="joint angles"),
            rrb.TimeSeriesView(origin="classifier", name="class probabilities"),
            rrb.TextLogView(origin="log", name="phases and results"),
            row_shares=[3, 2, 2],
        )
        left = rrb.Grid(*views3d) if views3d else rrb.Spatial3DView(origin="world", name="world")
        return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]),
                             collapse_panels=False)

    def send_blueprint(self) -> None:
        """Send the layout now (close() sends it again if scenes or groups were added since)."""
        self._rec.send_blueprint(self.blueprint())
        self._blueprint_sent = self._layout()

    def _layout(self) -> tuple:
        return tuple(self._scenes), tuple(self._joint_groups)

    def close(self) -> None:
        """Flush, send the blueprint and disconnect so the file is complete (idempotent)."""
        if self._closed:
            return
        self.flush()
        if self._blueprint_sent != self._layout():
            self.send_blueprint()
        self._rec.flush()
        self._rec.disconnect()
        self._closed = True

    def __enter__(self) -> RerunWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ internals
    def _scene(self, scene: str) -> str:
        scene = entity_part(scene)
        if scene not in self._scenes:
            self._scenes.append(scene)
        return scene

    def _buffer(self, store: dict[tuple, _Group], key: tuple, row: np.ndarray) -> None:
        if self._closed:
            raise GraspSimError(f"{self.path or 'live stream'}: the rerun recording is "
                                f"already closed")
        group = store.get(key)
        if group is None:
            group = store[key] = _Group(key[2])
        elif len(row) != len(group.entities):
            raise GraspSimError(f"{key[0]} {key[1]}: {len(row)} values for "
                                f"{len(group.entities)} names")
        group.steps.append(self._step)
        group.times.append(self._time)
        group.rows.append(row)
        self._rows += len(row)
        if self._rows >= self.max_rows:
            self.flush()

    @staticmethod
    def _entities(key: tuple) -> list[str]:
        kind, owner, names = key
        if kind == "links":
            return [f"world/{owner}/links/{entity_part(n)}" for n in names]
        if kind == "object":
            return [f"world/{owner}/object"]
        if kind == "joints":
            return [f"joints/{owner}/{entity_part(n)}" for n in names]
        if kind == "classifier":
            return [f"classifier/{entity_part(n)}" for n in names]
        return list(names)

    @staticmethod
    def _time_columns(steps, sim_times) -> list:
        steps = np.asarray(steps, dtype=np.int64).reshape(-1)
        times = np.asarray(sim_times, dtype=float).reshape(-1)
        if len(steps) != len(times):
            raise GraspSimError(f"{len(steps)} steps but {len(times)} sim times")
        return [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("sim_time", duration=times)]

    def _indexes(self, group: _Group) -> list:
        return self._time_columns(group.steps, group.times)


def _as_dict(result) -> dict:
    from dataclasses import asdict, is_dataclass

    if is_dataclass(result):
        return asdict(result)
    raise GraspSimError(f"RerunWriter.result: expected a dataclass or a mapping, got {result!r}")

