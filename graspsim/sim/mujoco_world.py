"""The MuJoCo engine (the optional ``graspsim[mujoco]`` extra): the world of
graspsim/sim/engine.py built in code through ``MjSpec``.

The hand is its own URDF (the same collision shapes and inertias PyBullet loads). Its palm
link slides along its own axes, its orientation held rigidly. Every finger joint and palm
slide has a drive that is PyBullet's motor as a constraint: a rotor joint whose speed is set
every step to PyBullet's law (``gain * error``, at most the velocity limit), tied to the joint
by a tendon whose friction loss is the torque cap (the palm's: the palm force, as PyBullet
caps each row of the fixed constraint that holds the palm). A coupled follower has its own
drive aiming at ``ratio * leader target + offset``, as in PyBullet (which ignores
``<mimic>``). The object is built from its spec: primitives natively, meshes as the
convex parts PyBullet collides with. Hand-object and object-table contacts are explicit pairs
carrying PyBullet's friction combination (torsional friction on the pads,
condim 4), and PyBullet's friction law: a no-slip pass so that contacts stick instead of
creeping, and ``FrictionCylinder``, which bounds sliding and torsion apart as PyBullet does on
MuJoCo's elliptic cone. ``pinch_slip_load`` runs the two-pad pinch rig with the same contact
settings. Every value and its reason stand in graspsim/sim/engine_protocol.yaml.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from functools import cache
from importlib.resources import files
from pathlib import Path

import numpy as np
import yaml

from graspsim.errors import DivergenceError, MissingExtraError, SimulationError
from graspsim.model.transforms import matrix_to_quat, rpy_to_matrix
from graspsim.sim.engine import Contact, PhysicsSettings, Pose, Snapshot, pad_torsional_friction

try:
    import mujoco
except ImportError as exc:  # pragma: no cover - the extra is missing
    raise MissingExtraError("the MuJoCo engine needs the mujoco extra: "
                            "pip install 'graspsim[mujoco]'") from exc

__all__ = ["MujocoWorld", "pinch_slip_load", "protocol"]

# collision filter bits: the hand meets the table by default; hand-object and
# object-table contacts are explicit pairs (their friction is pybullet's combination)
_HAND, _TABLE, _OBJECT = 2, 4, 8
_SQRT2 = math.sqrt(2.0)
#: FrictionCylinder rewrites a pair's cone only when its scale moves by more than this (the
#: law holds to 1 %; rewriting every pair every step cost a third of the step rate)
_SCALE_STEP = 0.01
#: the palm's slides (along the palm link's own axes)
_PALM_SLIDES = (("palm_x", (1, 0, 0)), ("palm_y", (0, 1, 0)), ("palm_z", (0, 0, 1)))


@cache
def protocol() -> dict:
    """Both engines' contact and solver settings (graspsim/sim/engine_protocol.yaml)."""
    text = files("graspsim.sim").joinpath("engine_protocol.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def _wxyz(q_xyzw) -> np.ndarray:
    x, y, z, w = q_xyzw
    return np.array([w, x, y, z], dtype=float)


def _matrix(xyz, quat_xyzw) -> np.ndarray:
    t = np.eye(4)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, _wxyz(quat_xyzw))
    t[:3, :3] = mat.reshape(3, 3)
    t[:3, 3] = xyz
    return t


def _pose(frame: np.ndarray) -> Pose:
    return frame[:3, 3].copy(), matrix_to_quat(frame)


def _quat_of_rpy(rpy) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rpy_to_matrix(rpy)
    return _wxyz(matrix_to_quat(t))


def _hand_spec(hand) -> mujoco.MjSpec:
    """The hand's URDF as an MjSpec: static links kept apart, visuals dropped."""
    text = Path(hand.urdf_path).read_text(encoding="utf-8")
    folder = Path(hand.urdf_path).resolve().parent
    options = (f'<mujoco><compiler fusestatic="false" discardvisual="true" '
               f'balanceinertia="true" meshdir="{folder}" strippath="false"/></mujoco>')
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + options, text, count=1)
    if n != 1:
        raise SimulationError(f"{hand.urdf_path}: no <robot> element")
    try:
        return mujoco.MjSpec.from_string(text)
    except ValueError as exc:
        raise SimulationError(f"{hand.urdf_path}: MuJoCo cannot read it: {exc}") from exc


def _set_options(opt, cfg: dict, timestep: float, iterations: int, gravity: float) -> None:
    """The protocol's solver, friction cone, no-slip pass and integrator on an MjSpec option."""
    opt.timestep = timestep
    opt.iterations = iterations
    opt.ls_iterations = int(cfg["ls_iterations"])
    opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{cfg['cone'].upper()}")
    opt.impratio = float(cfg["impratio"])
    opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{cfg['integrator'].upper()}")
    opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{cfg['solver'].upper()}")
    opt.noslip_iterations = int(cfg["noslip_iterations"])
    opt.gravity = (0.0, 0.0, -gravity)


def _contact_pair(spec, name: str, geom1: str, geom2: str, cfg: dict):
    """An explicit contact pair with the protocol's dimension and softness."""
    pair = spec.add_pair(name=name, geomname1=geom1, geomname2=geom2, condim=int(cfg["condim"]))
    pair.solref = tuple(cfg["contact_solref"])
    pair.solimp = tuple(cfg["contact_solimp"])
    return pair


class FrictionCylinder:
    """pybullet's friction law on MuJoCo's elliptic cone: sliding bounded by mu N and torsion
    by gamma N apart (a cylinder), where one ellipsoid shares a single budget.

    For each step the sliding and torsional coefficients of every pair with torsional
    friction are scaled by ``k = |(u, v)| / max(u, v)`` (1 to sqrt 2), u and v being the
    fractions of mu N and gamma N its contact used at the last update: the ellipsoid reaches
    the cylinder's surface along the load's direction (pure sliding or pure torsion: k = 1,
    MuJoCo's own cone). A pair with several contacts takes the largest k; ``every``: steps
    between updates (the scales hold in between).
    """

    def __init__(self, model, every: int = 1):
        self.every = max(1, int(every))  # steps between updates
        self.rebase(model)

    def rebase(self, model) -> None:
        """Take the model's pair frictions as the unscaled coefficients."""
        self.base = model.pair_friction.copy()
        n = model.ngeom
        self.pair_of = np.full(n * n, -1, dtype=int)  # geom1 * ngeom + geom2 -> pair
        for p in np.flatnonzero((self.base[:, 0] > 0) & (self.base[:, 2] > 0)
                                & (model.pair_dim >= 4)):
            g1, g2 = int(model.pair_geom1[p]), int(model.pair_geom2[p])
            self.pair_of[g1 * n + g2] = self.pair_of[g2 * n + g1] = p
        self.inv_mu = [1.0 / v if v > 0 else 0.0 for v in self.base[:, 0].tolist()]
        self.inv_gamma = [1.0 / v if v > 0 else 0.0 for v in self.base[:, 2].tolist()]
        self.base_rows = [tuple(row) for row in self.base[:, :3].tolist()]
        self.scaled: dict[int, float] = {}

    def save(self) -> dict[int, float]:
        """The pairs' scale factors now (part of the physics state: they shape the next step)."""
        return dict(self.scaled)

    def restore(self, model, saved: dict[int, float]) -> None:
        """Put back the scale factors ``save`` returned, on the current coefficients."""
        model.pair_friction[:] = self.base
        for p, k in saved.items():
            model.pair_friction[p, :3] = self.base[p, :3] * k
        self.scaled = dict(saved)

    def update(self, model, data) -> None:
        """After a step: scale the pair frictions of the next one by this step's use of sliding
        and torsion (so that a saved state holds the cone its next step will use)."""
        # the contacts of torsional pairs picked out in numpy, the few of them in plain
        # Python (numpy's per-call cost on such short arrays outweighs the arithmetic)
        n = data.ncon
        k_of: dict[int, float] = {}
        if n:
            con = data.contact
            pair = self.pair_of[con.geom1[:n] * model.ngeom + con.geom2[:n]]
            mine = np.flatnonzero(pair >= 0)
            if mine.size:
                force = data.efc_force
                for p, a in zip(pair[mine].tolist(), con.efc_address[mine].tolist(),
                                strict=True):
                    if a < 0:
                        continue
                    f1, f2, torque = force[a + 1:a + 4].tolist()
                    u = math.hypot(f1, f2) * self.inv_mu[p]
                    v = abs(torque) * self.inv_gamma[p]
                    top = max(u, v)
                    if top > 0.0:
                        k = min(math.hypot(u, v) / top, _SQRT2)
                        if k > k_of.get(p, 1.0):
                            k_of[p] = k
        friction, base, last = model.pair_friction, self.base_rows, self.scaled
        for p in last.keys() - k_of.keys():
            friction[p, :3] = base[p]
        for p in list(k_of):
            k, was = k_of[p], last.get(p, 1.0)
            if abs(k - was) <= _SCALE_STEP:  # within the step: the cone in force stays
                k_of[p] = was
                continue
            mu, mu2, gamma = base[p]
            friction[p, :3] = (mu * k, mu2 * k, gamma * k)
        self.scaled = {p: k for p, k in k_of.items() if k != 1.0}


def _cylinder(model, cfg: dict) -> FrictionCylinder | None:
    """The protocol's friction law: a FrictionCylinder, or None for MuJoCo's own ellipsoid."""
    law = cfg["friction_law"]
    if law not in ("cylinder", "ellipsoid"):
        raise SimulationError(f"engine_protocol.yaml: friction_law {law!r} is not "
                              f"'cylinder' or 'ellipsoid'")
    return FrictionCylinder(model, cfg["friction_law_every"]) if law == "cylinder" else None


def pinch_slip_load(rig, load: str, rate: float, max_time: float, spin: float, slide: float,
                    hold: float = 0.0) -> float:
    """The two-pad pinch rig of graspsim/sim/pinch_rig.py (``rig``: its PinchRig) in MuJoCo,
    with the world's contact protocol; the ramped load at which the plate slips (``inf``: it
    never does). ``hold``: a constant load of the other kind (N m under a force ramp, N under
    a torque ramp) held on the plate from the start of the ramp."""
    cfg = protocol()["mujoco"]
    spec = mujoco.MjSpec()
    _set_options(spec.option, cfg, rig.timestep, rig.solver_iterations, 0.0)
    half, r = rig.plate_size[0] / 2.0, rig.pad_radius
    sphere = mujoco.mjtGeom.mjGEOM_SPHERE
    spec.worldbody.add_geom(name="pad_a", type=sphere, size=(r, 0, 0), pos=(-half - r, 0, 0),
                            contype=0, conaffinity=0)
    plate = spec.worldbody.add_body(name="plate")
    plate.add_freejoint(name="plate")
    plate.add_geom(name="plate", type=mujoco.mjtGeom.mjGEOM_BOX, contype=0, conaffinity=0,
                   size=tuple(v / 2.0 for v in rig.plate_size), mass=rig.plate_mass)
    slider = spec.worldbody.add_body(name="slider", pos=(half + r, 0, 0))
    slider.add_joint(name="slider", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=(-1, 0, 0))
    slider.add_geom(name="pad_b", type=sphere, size=(r, 0, 0), mass=0.05, contype=0,
                    conaffinity=0)
    mu = rig.pad_friction * rig.plate_friction
    gamma = pad_torsional_friction(rig.pad_spinning, rig.pad_friction, rig.plate_spinning,
                                   rig.plate_friction)
    for pad in ("pad_a", "pad_b"):
        _contact_pair(spec, pad, pad, "plate", cfg).friction = _pair_friction(mu, gamma, 0.0)
    m = spec.compile()
    d = mujoco.MjData(m)
    law = _cylinder(m, cfg)
    press = m.joint("slider").dofadr[0]
    free, body = m.joint("plate").dofadr[0], m.body("plate").id
    for _ in range(240):  # press (a constant force of normal_force) and settle
        d.qfrc_applied[press] = rig.normal_force
        mujoco.mj_step(m, d)
        if law is not None:
            law.update(m, d)
    d.qvel[free:free + 6] = 0.0
    for k in range(1, int(round(max_time / rig.timestep)) + 1):
        value = rate * k * rig.timestep
        torque, force = (value, hold) if load == "torque" else (hold, value)
        d.xfrc_applied[body] = (0.0, force, 0.0, torque, 0.0, 0.0)
        mujoco.mj_step(m, d)
        if law is not None and k % law.every == 0:
            law.update(m, d)
        lin, ang = d.qvel[free:free + 3], d.qvel[free + 3:free + 6]
        if load == "torque" and abs(ang[0]) > spin:
            return value
        if load == "force" and float(np.linalg.norm(lin)) > slide:
            return value
    return float("inf")


def _pair_friction(mu: float, torsional: float, rolling: float) -> tuple[float, ...]:
    """A contact pair's five coefficients: sliding twice, torsional, rolling twice."""
    return (mu, mu, torsional, rolling, rolling)


class MujocoWorld:
    """One MuJoCo model and data with a table plane at z = 0, a hand and an object.

    ``on_step``: an optional observer called with the world at the end of every ``step()``
    call (after all the steps of that call, divergence checked); None costs nothing.
    """

    on_step: Callable[[MujocoWorld], None] | None = None
    engine = "mujoco"

    def __init__(self, settings: PhysicsSettings | None = None):
        self.settings = settings or PhysicsSettings()
        self.steps = 0
        self.hand = None
        self.object = None
        self.hand_id: int | None = None
        self.object_id: int | None = None
        self.object_friction = (1.0, 0.0, 0.0)
        self.model = None
        self.data = None
        self._gravity_on = True
        self._base: Snapshot | None = None
        self._build()

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Free the model and data (idempotent)."""
        self.model = self.data = None

    def __enter__(self) -> MujocoWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def set_gravity(self, on: bool) -> None:
        """Switch gravity (along -z) on or off."""
        self._gravity_on = bool(on)
        if self.model is not None:
            self.model.opt.gravity[:] = (0.0, 0.0, -self.settings.gravity if on else 0.0)

    # ------------------------------------------------------------------ building
    def _build(self) -> None:
        """Compile the spec of the table, hand and object loaded so far (state starts anew)."""
        cfg, s = protocol()["mujoco"], self.settings
        spec = _hand_spec(self.hand) if self.hand is not None else mujoco.MjSpec()
        _set_options(spec.option, cfg, s.timestep, s.solver_iterations, s.gravity)
        table = spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                        size=(0, 0, 1), contype=_TABLE, conaffinity=_HAND)
        table.friction = (protocol()["table_friction"], 0.0, 0.0)
        table.solref, table.solimp = tuple(cfg["contact_solref"]), tuple(cfg["contact_solimp"])
        if self.hand is not None:
            self._add_hand_parts(spec, cfg)
        if self.object is not None:
            self._add_object_parts(spec, cfg)
        try:
            self.model = spec.compile()
        except ValueError as exc:
            where = self.hand.urdf_path if self.hand is not None else "the MuJoCo world"
            raise SimulationError(f"{where}: MuJoCo cannot compile it: {exc}") from exc
        self.data = mujoco.MjData(self.model)
        self._friction_law = _cylinder(self.model, cfg)
        self._index_model()
        self.set_gravity(self._gravity_on)

    def _add_hand_parts(self, spec, cfg) -> None:
        hand = self.hand
        palm = spec.body(hand.palm_link)
        if palm is None:
            raise SimulationError(f"{hand.urdf_path}: no palm link {hand.palm_link!r}")
        # the palm slides along its own x, y, z (the body's orientation is the target's,
        # set in the model: rigid, as pybullet's 500 N m cap on the constraint's angular
        # rows is in practice); each slide has a drive capped at palm_max_force, as
        # pybullet caps each row of its fixed constraint
        for name, axis in _PALM_SLIDES:
            palm.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
            self._add_drive(spec, cfg, name, mujoco.mjtJoint.mjJNT_SLIDE)
        for eq in list(spec.equalities):  # the URDF's <mimic> tags: followers get drives
            if eq.type == mujoco.mjtEq.mjEQ_JOINT:
                spec.delete(eq)
        for j in hand.joints:
            joint = spec.joint(j.name)
            if joint is None:
                raise SimulationError(f"{hand.urdf_path}: joint {j.name!r} not in the URDF")
            joint.armature = float(cfg["armature"])
            self._add_drive(spec, cfg, j.name, joint.type)

    @staticmethod
    def _add_drive(spec, cfg, joint: str, kind) -> None:
        """pybullet's motor as a constraint: a rotor joint whose speed the world sets every
        step, tied to ``joint`` by a tendon whose friction loss (the torque cap) is the only
        thing that can make the two turn at different speeds."""
        rotor = spec.worldbody.add_body(name=f"drive__{joint}", gravcomp=1.0)
        rotor.explicitinertial = True
        rotor.mass, rotor.inertia = 1.0, (1.0, 1.0, 1.0)
        rotor.add_joint(name=f"drive__{joint}", type=kind, axis=(0, 0, 1),
                        armature=float(cfg["drive_armature"]))
        tendon = spec.add_tendon(name=f"drive__{joint}")
        tendon.wrap_joint(joint, 1.0)
        tendon.wrap_joint(f"drive__{joint}", -1.0)
        tendon.solref_friction = tuple(cfg["drive_solref"])
        tendon.solimp_friction = tuple(cfg["drive_solimp"])

        for g in spec.geoms:
            if g.parent.name != "world":
                g.contype, g.conaffinity = _HAND, _TABLE
                g.condim = 3
                g.solref, g.solimp = tuple(cfg["contact_solref"]), tuple(cfg["contact_solimp"])

    def _add_object_parts(self, spec, cfg) -> None:
        obj = self.object
        body = spec.worldbody.add_body(name="object", pos=(0, 0, 0.2))
        body.add_freejoint(name="object_free")
        body.explicitinertial = True
        body.mass = float(obj.mass)
        body.ipos = tuple(float(v) for v in obj.com)
        inertia = np.asarray(obj.inertia, dtype=float)
        body.fullinertia = (inertia[0, 0], inertia[1, 1], inertia[2, 2],
                            inertia[0, 1], inertia[0, 2], inertia[1, 2])
        for k, g in enumerate(obj.collision):
            kwargs = dict(name=f"object_{k}", pos=tuple(float(v) for v in g.xyz),
                          quat=tuple(_quat_of_rpy(g.rpy)), contype=_OBJECT, conaffinity=0,
                          condim=int(cfg["condim"]), density=0.0)
            if g.type == "box":
                geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX,
                                     size=tuple(0.5 * float(v) for v in g.size), **kwargs)
            elif g.type == "sphere":
                geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                     size=(float(g.radius), 0, 0), **kwargs)
            elif g.type in ("cylinder", "capsule"):
                kind = mujoco.mjtGeom.mjGEOM_CYLINDER if g.type == "cylinder" else \
                    mujoco.mjtGeom.mjGEOM_CAPSULE
                geom = body.add_geom(type=kind, size=(float(g.radius), 0.5 * float(g.length), 0),
                                     **kwargs)
            else:  # a convex part (MuJoCo collides with a mesh's convex hull)
                mesh = spec.add_mesh(name=f"object_mesh_{k}",
                                     file=str(Path(g.mesh_path).resolve()),
                                     scale=tuple(float(v) for v in g.scale))
                geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name,
                                     **kwargs)
            del geom
        pads = {f.tip_link for f in self.hand.fingers} if self.hand is not None else set()
        hand_geoms = [g for g in spec.geoms if g.parent.name not in ("world", "object")]
        for k in range(len(obj.collision)):
            _contact_pair(spec, f"table__object_{k}", "table", f"object_{k}", cfg)
            for h, g in enumerate(hand_geoms):
                if not g.name:
                    g.name = f"hand_geom_{h}"
                kind = "pad" if g.parent.name in pads else "link"
                pair = spec.add_pair(name=f"{kind}__{g.name}__object_{k}", geomname1=g.name,
                                     geomname2=f"object_{k}", condim=int(cfg["condim"]))
                pair.solref = tuple(cfg["contact_solref"])
                pair.solimp = tuple(cfg["contact_solimp"])

    def _index_model(self) -> None:
        m = self.model
        self._table_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        self._body_name = {i: m.body(i).name for i in range(m.nbody)}
        if self.hand is not None:
            hand = self.hand
            self.hand_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, hand.palm_link)
            self._hand_bodies = set()
            for i in range(m.nbody):
                b = i
                while b > 0 and b != self.hand_id:
                    b = m.body_parentid[b]
                if b == self.hand_id:
                    self._hand_bodies.add(i)
            jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in hand.joint_names]
            self._qadr = np.array([m.jnt_qposadr[j] for j in jids])
            self._dadr = np.array([m.jnt_dofadr[j] for j in jids])
            self._jids = np.array(jids)
            first = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, _PALM_SLIDES[0][0])
            self._hand_q, self._hand_v = m.jnt_qposadr[first], m.jnt_dofadr[first]
            # the drives, palm slides first: the driven joints' and the rotors' addresses
            driven = [n for n, _ in _PALM_SLIDES] + list(hand.joint_names)
            jnt = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in driven]
            rot = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"drive__{n}") for n in driven]
            self._drive_q = np.array([m.jnt_qposadr[j] for j in jnt])
            self._rotor_v = np.array([m.jnt_dofadr[j] for j in rot])
            self._drive_tendon = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON,
                                                             f"drive__{n}") for n in driven])
            cfg = protocol()["mujoco"]
            self._drive_gain = np.concatenate([np.full(3, float(cfg["palm_rate"])),
                                               np.full(len(hand.joint_names),
                                                       float(protocol()["motor_gain"]))])
            self._drive_vmax = np.concatenate([np.full(3, np.inf), self._velocity])
            self._drive_target = np.zeros(len(driven))
            self._link_id = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n)
                             for n in hand.link_names}
            floor = self.settings.min_link_inertia
            for i in self._hand_bodies:
                if i != self.hand_id and floor > 0:
                    m.body_inertia[i] = np.maximum(m.body_inertia[i], floor)
            mujoco.mj_setConst(m, self.data)
        if self.object is not None:
            self.object_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
            free = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object_free")
            self._obj_q, self._obj_v = m.jnt_qposadr[free], m.jnt_dofadr[free]
            self._obj_geoms = {i for i in range(m.ngeom) if m.geom_bodyid[i] == self.object_id}

    def add_hand(self, hand, palm_pose: Pose | None = None) -> int:
        """Load a HandSpec held at its palm by drives toward a moved target; returns its body id."""
        if self.hand is not None:
            raise SimulationError("this world already holds a hand")
        self._invalidate()
        self.hand = hand
        self.joint_names = tuple(hand.joint_names)
        self.finger_names = tuple(f.name for f in hand.fingers)
        self._effort = np.array([j.effort for j in hand.joints], dtype=float)
        self._velocity = np.array([j.velocity for j in hand.joints], dtype=float)
        xyz, rpy = hand.palm_frame
        self._link_from_palm = np.eye(4)
        self._link_from_palm[:3, :3] = rpy_to_matrix(rpy)
        self._link_from_palm[:3, 3] = xyz
        self._palm_from_link = np.linalg.inv(self._link_from_palm)
        self._build()
        self._rebuilt(palm_pose)
        if self.object is not None:
            self.set_object_friction(self.object_friction)
            self.place_object(self.object.rest_pose)
        return self.hand_id

    def add_object(self, obj, pose: Pose | None = None,
                   friction: tuple[float, float, float] | None = None) -> int:
        """Build an ObjectSpec into the world at ``pose`` (its rest pose by default)."""
        if self.object is not None:
            raise SimulationError("this world already holds an object")
        self._invalidate()
        palm = self.palm_target if self.hand is not None else None
        self.object = obj
        self._build()
        if self.hand is not None:
            self._rebuilt(palm)
        self.set_object_friction(friction or obj.friction)
        self.place_object(pose or obj.rest_pose)
        return self.object_id

    def _rebuilt(self, palm_pose: Pose | None) -> None:
        n = len(self.joint_names)
        self._joint_targets = np.zeros(n)
        self._joint_forces = self._effort.copy()
        pose = palm_pose or (np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
        self._palm_target = (np.asarray(pose[0], float), np.asarray(pose[1], float))
        self.teleport_hand(*self._palm_target)
        self.set_joint_positions(np.zeros(n))
        self.set_joint_targets(np.zeros(n))

    def set_object_friction(self, friction: tuple[float, float, float]) -> None:
        """Set the object's lateral, spinning and rolling friction (pair frictions follow)."""
        lateral, spinning, rolling = (float(v) for v in friction)
        self.object_friction = (lateral, spinning, rolling)
        m, s = self.model, self.settings
        mu_hand, mu_table = s.hand_friction, float(protocol()["table_friction"])
        for p in range(m.npair):
            name = m.pair(p).name
            if name.startswith("table__"):
                mu, spin = mu_table * lateral, pad_torsional_friction(0.0, mu_table, spinning,
                                                                      lateral)
            else:
                pad = s.hand_spinning_friction if name.startswith("pad__") else 0.0
                mu, spin = mu_hand * lateral, pad_torsional_friction(pad, mu_hand, spinning,
                                                                     lateral)
            m.pair_friction[p] = _pair_friction(mu, spin, rolling)
        if self._friction_law is not None:
            self._friction_law.rebase(m)

    # ------------------------------------------------------------------ state
    def _invalidate(self) -> None:
        self._base = None

    def reset(self) -> None:
        """Return to the state saved at the first reset after loading."""
        if self._base is None:
            self._base = self.save()
        else:
            self.restore(self._base)
        self.set_gravity(True)

    def save(self) -> Snapshot:
        """Save the physics state (with the friction law's scaled pair frictions) and the
        current targets."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        law = self._friction_law.save() if self._friction_law is not None else None
        return Snapshot((state, law), self._joint_targets.copy(), self._joint_forces.copy(),
                        (self._palm_target[0].copy(), self._palm_target[1].copy()))

    def restore(self, snap: Snapshot) -> None:
        """Restore a snapshot and its motor and palm targets."""
        state, law = snap.state
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        if law is not None and self._friction_law is not None:
            self._friction_law.restore(self.model, law)
        self.set_joint_targets(snap.joint_targets, forces=snap.joint_forces)
        self.set_palm_target(*snap.palm_target)
        mujoco.mj_forward(self.model, self.data)

    def forget(self, snap: Snapshot) -> None:
        """Nothing to free: a MuJoCo snapshot is an array."""

    # ------------------------------------------------------------------ actuation
    def _link_pose(self, xyz, quat) -> tuple[np.ndarray, np.ndarray]:
        link = _matrix(xyz, quat) @ self._palm_from_link
        return link[:3, 3], _wxyz(matrix_to_quat(link))

    def _palm_rotation(self) -> np.ndarray:
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, self.model.body_quat[self.hand_id])
        return mat.reshape(3, 3)

    def set_palm_target(self, xyz, quat, max_force: float | None = None) -> None:
        """Move the target of the palm's capped slide drives (a new orientation turns the
        hand at once: the palm's orientation is held rigidly)."""
        self._palm_target = (np.asarray(xyz, float), np.asarray(quat, float))
        pos, q = self._link_pose(xyz, quat)
        m = self.model
        if not np.allclose(m.body_quat[self.hand_id], q, atol=1e-12):
            now = self._palm_rotation() @ self.data.qpos[self._hand_q:self._hand_q + 3]
            m.body_quat[self.hand_id] = q  # the palm keeps its world position, turned
            self.data.qpos[self._hand_q:self._hand_q + 3] = self._palm_rotation().T @ now
        cap = float(max_force or self.settings.palm_max_force)
        m.tendon_frictionloss[self._drive_tendon[:3]] = cap
        self._drive_target[:3] = self._palm_rotation().T @ pos

    def teleport_hand(self, xyz, quat) -> None:
        """Put the palm frame at a pose at once (and its target with it), at rest."""
        pos, q = self._link_pose(xyz, quat)
        d = self.data
        self.model.body_quat[self.hand_id] = q
        d.qpos[self._hand_q:self._hand_q + 3] = self._palm_rotation().T @ pos
        d.qvel[self._hand_v:self._hand_v + 3] = 0.0
        self.set_palm_target(xyz, quat)
        mujoco.mj_forward(self.model, d)

    def full_posture(self, posture: Mapping[str, float] | np.ndarray) -> np.ndarray:
        """A vector over joint_names: from independent joint values (couplings applied) or as is."""
        if isinstance(posture, Mapping):
            return self.hand.expand(posture)
        q = np.asarray(posture, dtype=float)
        if q.shape == (len(self.joint_names),):
            return np.clip(q, self.hand.lower, self.hand.upper)
        return self.hand.expand(q)

    def set_joint_positions(self, posture) -> None:
        """Teleport the joints to a posture (at rest); targets are not changed."""
        q = self.full_posture(posture)
        self.data.qpos[self._qadr] = q
        self.data.qvel[self._dadr] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_joint_targets(self, posture, forces: np.ndarray | None = None,
                          effort_scale: float = 1.0) -> None:
        """Send position targets to every joint, with torque caps (default: the spec's effort
        limits times ``effort_scale``); each joint's speed is capped at its velocity limit."""
        q = self.full_posture(posture)
        f = self._effort * effort_scale if forces is None else np.asarray(forces, float)
        self._joint_targets, self._joint_forces = q.copy(), f.copy()
        self.model.tendon_frictionloss[self._drive_tendon[3:]] = np.maximum(f, 0.0)
        self._drive_target[3:] = q

    @property
    def palm_target(self) -> Pose:
        """The palm-frame pose the palm's drives pull toward."""
        return self._palm_target[0].copy(), self._palm_target[1].copy()

    @property
    def joint_targets(self) -> np.ndarray:
        """The position targets in force, over joint_names."""
        return self._joint_targets.copy()

    @property
    def joint_forces(self) -> np.ndarray:
        """The motor force limits in force, over joint_names."""
        return self._joint_forces.copy()

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1, object_force: np.ndarray | None = None) -> None:
        """Advance n steps (optionally pushing the object's CoM with a world-frame force)."""
        m, d = self.model, self.data
        if self.object_id is not None:
            d.xfrc_applied[self.object_id, :3] = 0.0 if object_force is None else object_force
        law, dt = self._friction_law, m.opt.timestep
        gain, vmax, target = self._drive_gain, self._drive_vmax, self._drive_target
        for _ in range(n):
            # pybullet's motor law, every step: speed gain * error, at most the velocity limit
            # (np.minimum/np.maximum: np.clip's per-call cost shows at MuJoCo's step rate)
            speed = gain * (target - d.qpos[self._drive_q])
            d.qvel[self._rotor_v] = np.minimum(np.maximum(speed, -vmax), vmax)
            mujoco.mj_step(m, d)
            if law is not None and round(d.time / dt) % law.every == 0:
                law.update(m, d)  # the cone of the next steps
        if self.object_id is not None:
            d.xfrc_applied[self.object_id, :3] = 0.0
        mujoco.mj_kinematics(m, d)
        self.steps += n
        self.check_divergence()
        if self.on_step is not None:
            self.on_step(self)

    def check_divergence(self) -> None:
        """Raise DivergenceError on NaN, runaway speed or an object below the table."""
        s, d = self.settings, self.data
        bodies = (("object", self.object_id, getattr(self, "_obj_v", 0)),
                  ("hand", self.hand_id, getattr(self, "_hand_v", 0)))
        for name, body, v in bodies:
            if body is None:
                continue
            pos = d.xpos[body]
            vel = d.qvel[v:v + 3]
            if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
                raise DivergenceError(f"{name} state is not finite after {self.steps} steps")
            speed = math.sqrt(float(vel @ vel))
            if speed > s.max_speed:
                raise DivergenceError(
                    f"{name} speed {speed:.1f} m/s exceeds {s.max_speed} m/s "
                    f"after {self.steps} steps")
            if name == "object" and d.xipos[body][2] < -s.floor_margin:
                raise DivergenceError(f"object fell through the table "
                                      f"(z = {d.xipos[body][2]:.3f} m) after {self.steps} steps")

    # ------------------------------------------------------------------ readouts
    def joint_positions(self) -> dict[str, float]:
        """Joint angles by name (radians)."""
        return dict(zip(self.joint_names, self.joint_array(), strict=True))

    def joint_array(self) -> np.ndarray:
        """Joint angles over joint_names."""
        return self.data.qpos[self._qadr].copy()

    def joint_velocities(self) -> np.ndarray:
        """Joint velocities over joint_names (rad/s)."""
        return self.data.qvel[self._dadr].copy()

    def _body_matrix(self, body: int) -> np.ndarray:
        t = np.eye(4)
        t[:3, :3] = self.data.xmat[body].reshape(3, 3)
        t[:3, 3] = self.data.xpos[body]
        return t

    def palm_pose(self) -> Pose:
        """World pose of the hand's palm frame."""
        return _pose(self.palm_matrix())

    def palm_matrix(self) -> np.ndarray:
        """World-from-palm-frame 4x4 transform."""
        return self._body_matrix(self.hand_id) @ self._link_from_palm

    def fingertip_positions(self) -> dict[str, np.ndarray]:
        """World positions of each finger's tip point, by finger name."""
        out = {}
        for f in self.hand.fingers:
            t = self._body_matrix(self._link_id[f.tip_link])
            out[f.name] = t[:3, :3] @ np.asarray(f.tip_point, float) + t[:3, 3]
        return out

    def link_positions(self) -> dict[str, np.ndarray]:
        """World positions of every hand link frame (URDF link origins), by link name."""
        return {n: self.data.xpos[i].copy() for n, i in self._link_id.items() if i >= 0}

    def object_matrix(self) -> np.ndarray:
        """World-from-object-frame 4x4 transform."""
        return self._body_matrix(self.object_id)

    def object_pose(self) -> Pose:
        """World pose of the object frame (xyz, quaternion xyzw)."""
        return _pose(self.object_matrix())

    def object_com(self) -> np.ndarray:
        """World position of the object's centre of mass."""
        return self.data.xipos[self.object_id].copy()

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear (m/s, of the centre of mass) and angular (rad/s) velocity of the object."""
        res = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY,
                                 self.object_id, res, 0)
        return res[3:].copy(), res[:3].copy()

    def object_aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box of the object's collision shapes."""
        m, d = self.model, self.data
        corners = []
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        for g in sorted(self._obj_geoms):
            centre, half = m.geom_aabb[g][:3], m.geom_aabb[g][3:]
            local = centre + signs * half
            corners.append(local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g])
        pts = np.concatenate(corners)
        return pts.min(axis=0), pts.max(axis=0)

    def place_object(self, pose) -> None:
        """Put the object frame at a pose, at rest."""
        d = self.data
        d.qpos[self._obj_q:self._obj_q + 3] = np.asarray(pose[0], float)
        d.qpos[self._obj_q + 3:self._obj_q + 7] = _wxyz(pose[1])
        d.qvel[self._obj_v:self._obj_v + 6] = 0.0
        mujoco.mj_forward(self.model, d)

    def _hand_object(self):
        """(contact index, hand geom, sign) of every hand-object contact."""
        m, d = self.model, self.data
        hand, obj, out = self._hand_bodies, self._obj_geoms, []
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            if g2 in obj and m.geom_bodyid[g1] in hand:
                out.append((i, g1, 1.0))
            elif g1 in obj and m.geom_bodyid[g2] in hand:
                out.append((i, g2, -1.0))
        return out

    def contacts(self) -> list[Contact]:
        """Hand-object contact points with the hand link name and normal force."""
        m, d = self.model, self.data
        out, force = [], np.zeros(6)
        for i, g, sign in self._hand_object():
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, force)
            link = self._body_name[int(m.geom_bodyid[g])]
            out.append(Contact(link, np.array(c.pos), sign * np.array(c.frame[:3]),
                               float(force[0])))
        return out

    def has_contact(self) -> bool:
        """True when any hand link touches the object."""
        return bool(self._hand_object())

    def hand_table_contact(self) -> bool:
        """True when the hand touches the table."""
        m, d = self.model, self.data
        for i in range(d.ncon):
            g1, g2 = (int(v) for v in d.contact[i].geom)
            other = g2 if g1 == self._table_geom else g1 if g2 == self._table_geom else None
            if other is not None and m.geom_bodyid[other] in self._hand_bodies:
                return True
        return False

    def joint_axes(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World origin and unit axis of every joint in joint_names."""
        d = self.data
        return {n: (d.xanchor[j].copy(), d.xaxis[j].copy())
                for n, j in zip(self.joint_names, self._jids, strict=True)}

    def link_coms(self, links: list[str]) -> list[np.ndarray]:
        """World centre-of-mass positions of hand links, by link name."""
        return [self.data.xipos[self._link_id[n]].copy() for n in links]

    def link_masses(self, links: list[str]) -> list[float]:
        """Masses (kg) of hand links, by link name."""
        return [float(self.model.body_mass[self._link_id[n]]) for n in links]

    def set_link_contact(self, spinning_friction: float | None = None,
                         stiffness: float | None = None, damping: float | None = None) -> None:
        """Set the finger pads' torsional friction (stiffness and damping: pybullet only)."""
        if stiffness is not None or damping is not None:
            raise SimulationError("the MuJoCo engine sets contact softness in "
                                  "engine_protocol.yaml, not per link")
        if spinning_friction is not None:
            from dataclasses import replace

            self.settings = replace(self.settings, hand_spinning_friction=spinning_friction)
            self.set_object_friction(self.object_friction)

    def object_mass(self) -> float:
        """The object's mass as simulated (kg)."""
        return float(self.model.body_mass[self.object_id])

    def camera_image(self, target, distance: float, width: int = 320,
                     height: int = 240) -> np.ndarray:
        """Images come from the PyBullet engine's renderer only."""
        raise SimulationError("the MuJoCo engine renders no camera images "
                              "(run with --engine pybullet for pictures)")
