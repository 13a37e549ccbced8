"""The PyBullet engine's one door to pybullet: the module imported quietly, a quiet DIRECT
connection, and the few scene operations the PyBullet-only tools need (the tiny renderer of
graspsim/sim/render.py, the URDF checks of graspsim/sim/inspect.py, the friction rig of
graspsim/sim/pinch_rig.py), so that no module but this one and the engine's World
(graspsim/sim/world.py) touches pybullet.

pybullet writes a "pybullet build time" banner through C stdio when it is imported (on
stderr with this wheel; other builds print on stdout, or at connect). Noise on either stream
spoils machine-readable output and CLI messages, so this module imports pybullet, and
``connect_direct`` connects, with file descriptors 1 and 2 pointed at /dev/null, flushing C
stdio before giving them back.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from typing import NamedTuple

import numpy as np

__all__ = ["pybullet", "pybullet_data", "connect_direct", "load_urdf", "quiet_output",
           "quiet_stdout", "verbose", "vhacd", "JointInfo", "disconnect", "load_fixed_urdf",
           "add_plane", "joint_infos", "reset_joints", "joint_angle", "link_frames",
           "link_mass", "detect_collisions", "deepest_penetration", "camera_image",
           "render_view", "pinch_slip_load"]


def _libc_fflush() -> None:
    """Flush every C stdio stream (pybullet writes through printf)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask: nothing buffered there to flush
        return


@contextlib.contextmanager
def quiet_output():
    """Redirect the process-level stdout and stderr to /dev/null inside the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        _libc_fflush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_output():
    import pybullet
    import pybullet_data  # noqa: F401  (re-exported for callers that need plane.urdf etc.)


def connect_direct() -> int:
    """Open a new headless physics client and return its id."""
    with quiet_output():
        client = pybullet.connect(pybullet.DIRECT)
    if client < 0:
        from graspsim.errors import SimulationError

        raise SimulationError("pybullet could not open a DIRECT client")
    return client


def verbose() -> bool:
    """True when the user asked for the engine's own messages (``graspsim -v``)."""
    return os.environ.get("GRASPSIM_VERBOSE", "") not in ("", "0")


def load_urdf(*args, **kwargs) -> int:
    """``pybullet.loadURDF`` without its ``b3Warning`` lines ("No inertial data for link")
    on the user's terminal, unless verbose."""
    if verbose():
        return pybullet.loadURDF(*args, **kwargs)
    with quiet_output():
        return pybullet.loadURDF(*args, **kwargs)


def vhacd(source: str, target: str, log: str, resolution: int) -> None:
    """pybullet's V-HACD: the convex parts of the OBJ mesh ``source`` written to ``target``."""
    with quiet_output():
        pybullet.vhacd(source, target, log, resolution=resolution, maxNumVerticesPerCH=64,
                       concavity=0.0025, pca=0, mode=0, convexhullApproximation=1)


#: Older name of :func:`quiet_output`.
quiet_stdout = quiet_output


# ---------------------------------------------------------------- scenes of the PyBullet tools
class JointInfo(NamedTuple):
    """A URDF joint as pybullet loaded it."""

    name: str
    child_link: str
    lower: float
    upper: float


def disconnect(client: int) -> None:
    """Close a physics client."""
    pybullet.disconnect(physicsClientId=client)


def load_fixed_urdf(client: int, path: str, xyz=(0.0, 0.0, 0.0), quat=(0.0, 0.0, 0.0, 1.0),
                    inertia_from_file: bool = False) -> int:
    """Load a URDF with a fixed base at a pose; returns the body id (negative on failure)."""
    flags = pybullet.URDF_USE_INERTIA_FROM_FILE if inertia_from_file else 0
    return load_urdf(str(path), list(xyz), list(quat), useFixedBase=True, flags=flags,
                     physicsClientId=client)


def add_plane(client: int, rgba=None) -> int:
    """A table plane at z = 0: pybullet_data's checkered plane.urdf, or a flat ``rgba`` one."""
    if rgba is None:
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        return load_urdf("plane.urdf", physicsClientId=client)
    plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
    look = pybullet.createVisualShape(pybullet.GEOM_PLANE, rgbaColor=list(rgba),
                                      physicsClientId=client)
    return pybullet.createMultiBody(0, plane, look, physicsClientId=client)


def joint_infos(client: int, body: int) -> list[JointInfo]:
    """Every joint of a body (pybullet's joint index order)."""
    out = []
    for i in range(pybullet.getNumJoints(body, physicsClientId=client)):
        info = pybullet.getJointInfo(body, i, physicsClientId=client)
        out.append(JointInfo(info[1].decode(), info[12].decode(), float(info[8]),
                             float(info[9])))
    return out


def reset_joints(client: int, body: int, values: dict[int, float]) -> None:
    """Teleport joints (by pybullet index) to angles."""
    for idx, value in values.items():
        pybullet.resetJointState(body, idx, float(value), physicsClientId=client)


def joint_angle(client: int, body: int, idx: int) -> float:
    """The angle of a joint (by pybullet index)."""
    return float(pybullet.getJointState(body, idx, physicsClientId=client)[0])


def link_frames(client: int, body: int, links: list[int]) -> list[tuple[np.ndarray, np.ndarray]]:
    """URDF frames (position, quaternion xyzw) of links (by index), kinematics up to date."""
    states = pybullet.getLinkStates(body, links, computeForwardKinematics=True,
                                    physicsClientId=client)
    return [(np.array(s[4]), np.array(s[5])) for s in states]


def link_mass(client: int, body: int, link: int) -> float:
    """The mass of a link (-1: the base) as pybullet sees it."""
    return float(pybullet.getDynamicsInfo(body, link, physicsClientId=client)[0])


def detect_collisions(client: int) -> None:
    """Bring the client's contact and distance queries up to date with its poses."""
    pybullet.performCollisionDetection(physicsClientId=client)


def deepest_penetration(client: int, body: int, link_a: int, link_b: int) -> float:
    """The most negative distance (m) between two links of a body (0 when apart; call
    :func:`detect_collisions` after moving it)."""
    points = pybullet.getClosestPoints(body, body, 0.0, link_a, link_b, physicsClientId=client)
    return float(min((p[8] for p in points), default=0.0))


def camera_image(client: int, target, distance: float, yaw: float = 35.0, pitch: float = -30.0,
                 width: int = 640, height: int = 480) -> np.ndarray:
    """An RGB image (H, W, 3) uint8 of the client's scene, orbit camera around ``target``."""
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(target), distance=distance, yaw=yaw, pitch=pitch, roll=0,
        upAxisIndex=2)
    near = max(0.005, distance / 50)
    proj = pybullet.computeProjectionMatrixFOV(fov=45, aspect=width / height, nearVal=near,
                                               farVal=distance * 10)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0], shadow=1, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def render_view(client: int, eye, target, up, size: int, fov_deg: float,
                light=None) -> tuple[np.ndarray, np.ndarray]:
    """A ``size`` x ``size`` tiny-renderer view from ``eye``: RGB (uint8) and the segmentation
    mask (body id per pixel, -1 for the sky)."""
    distance = float(np.linalg.norm(np.asarray(eye, float) - np.asarray(target, float)))
    view = pybullet.computeViewMatrix(list(eye), list(target), list(up), physicsClientId=client)
    proj = pybullet.computeProjectionMatrixFOV(fov_deg, 1.0, max(0.002, distance / 50),
                                               distance * 20, physicsClientId=client)
    kwargs = {} if light is None else {"lightDirection": list(light), "shadow": 0}
    _, _, rgba, _, seg = pybullet.getCameraImage(size, size, view, proj,
                                                 renderer=pybullet.ER_TINY_RENDERER,
                                                 physicsClientId=client, **kwargs)
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[:, :, :3].copy()
    return rgb, np.asarray(seg).reshape(size, size)


def pinch_slip_load(rig, load: str, rate: float, max_time: float, spin: float,
                    slide: float, hold: float = 0.0) -> float:
    """Run the two-pad pinch rig of graspsim/sim/pinch_rig.py (``rig``: its PinchRig) in a new
    client; the ramped load at which the plate slips (``inf``: it never does). ``hold``: a
    constant load of the other kind (N m under a force ramp, N under a torque ramp) held on
    the plate from the start of the ramp."""
    cid = connect_direct()
    p, kw = pybullet, {"physicsClientId": cid}
    try:
        p.setPhysicsEngineParameter(fixedTimeStep=rig.timestep,
                                    numSolverIterations=rig.solver_iterations, **kw)
        p.setGravity(0, 0, 0, **kw)
        half, r = rig.plate_size[0] / 2.0, rig.pad_radius
        sphere = p.createCollisionShape(p.GEOM_SPHERE, radius=r, **kw)
        pad_a = p.createMultiBody(0, sphere, basePosition=[-half - r, 0, 0], **kw)
        box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in rig.plate_size],
                                     **kw)
        plate = p.createMultiBody(rig.plate_mass, box, basePosition=[0, 0, 0], **kw)
        slider = p.createMultiBody(
            0, -1, basePosition=[half + r + 0.01, 0, 0],
            linkMasses=[0.05], linkCollisionShapeIndices=[sphere],
            linkVisualShapeIndices=[-1], linkPositions=[[0, 0, 0]],
            linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
            linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
            linkJointTypes=[p.JOINT_PRISMATIC], linkJointAxis=[[-1, 0, 0]], **kw)
        for body, link in ((pad_a, -1), (slider, 0)):
            p.changeDynamics(body, link, lateralFriction=rig.pad_friction,
                             spinningFriction=rig.pad_spinning, **kw)
        p.changeDynamics(plate, -1, lateralFriction=rig.plate_friction,
                         spinningFriction=rig.plate_spinning, linearDamping=0,
                         angularDamping=0, **kw)
        p.setJointMotorControl2(slider, 0, p.VELOCITY_CONTROL, targetVelocity=0.05,
                                force=rig.normal_force, **kw)
        for _ in range(240):  # press and settle
            p.stepSimulation(**kw)
        p.resetBaseVelocity(plate, [0, 0, 0], [0, 0, 0], **kw)
        steps = int(round(max_time / rig.timestep))
        for k in range(1, steps + 1):
            value = rate * k * rig.timestep
            torque, force = (value, hold) if load == "torque" else (hold, value)
            pos = p.getBasePositionAndOrientation(plate, **kw)[0]
            if torque:
                p.applyExternalTorque(plate, -1, [torque, 0, 0], p.WORLD_FRAME, **kw)
            if force:
                p.applyExternalForce(plate, -1, [0, force, 0], pos, p.WORLD_FRAME, **kw)
            p.stepSimulation(**kw)
            lin, ang = p.getBaseVelocity(plate, **kw)
            if load == "torque" and abs(ang[0]) > spin:
                return value
            if load == "force" and float(np.linalg.norm(lin)) > slide:
                return value
        return float("inf")
    finally:
        p.disconnect(**kw)
