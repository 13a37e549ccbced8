"""Still pictures with PyBullet's tiny renderer (CPU, headless).

``camera_image`` is the raw orbit camera (videos). The readable pictures: ``hand_picture``
(a hand alone at a posture), ``grasp_picture`` / ``trial_picture`` (a hand holding an object,
rebuilt from a trial's trace at the end of the squeeze) and ``object_picture`` (an object on
the table) are cropped on their subject; ``panel`` centres one in a frame with a title band
and a scale bar, ``sheet`` puts panels side by side.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import SimulationError
from graspsim.sim import bullet


def camera_image(client: int, target, distance: float, yaw: float = 35.0, pitch: float = -30.0,
                 width: int = 640, height: int = 480) -> np.ndarray:
    """An RGB image (H, W, 3) uint8 of the client's scene, orbit camera around ``target``."""
    return bullet.camera_image(client, target, distance, yaw, pitch, width, height)


def _urdf_with_absolute_meshes(urdf_path: str | Path, folder: Path) -> Path:
    """A copy of the URDF in ``folder`` whose mesh filenames are absolute.

    PyBullet looks a relative mesh filename up in the current directory before the URDF's
    own folder, so a same-named file there (say, the original mesh in millimetres one just
    imported) silently replaces the object's mesh.
    """
    import re

    urdf_path = Path(urdf_path).resolve()

    def absolute(match: re.Match) -> str:
        name = match.group(2)
        if "://" in name or Path(name).is_absolute():
            return match.group(0)
        return f'{match.group(1)}"{(urdf_path.parent / name).resolve()}"'

    text = re.sub(r'(filename\s*=\s*)"([^"]+)"', absolute, urdf_path.read_text())
    out = folder / urdf_path.name
    out.write_text(text)
    return out


def object_picture(spec, size: int = 1024) -> Picture:
    """An object at its resting pose on the table, cropped on it and the table around it.

    Raises SimulationError when the object shows no pixels (a mesh that did not load, or
    one far off the size its object.yaml states), instead of writing an empty table.
    """
    import tempfile

    xyz, quat = spec.rest_pose
    client = bullet.connect_direct()
    try:
        bullet.add_plane(client)
        with tempfile.TemporaryDirectory() as tmp:
            body = bullet.load_fixed_urdf(
                client, str(_urdf_with_absolute_meshes(spec.urdf_path, Path(tmp))), xyz, quat)
        extent = max(float(max(spec.size)), 0.01)
        centre = np.array([xyz[0], xyz[1], xyz[2] * 0.8])
        eye, up = _orbit_eye(centre, extent * 0.75, np.array([1.0, -0.8, 0.45]))
        picture = _look(client, eye, centre, up, size, (body,))
        seg_free = _look_mask_count(client, eye, centre, up, body)
    finally:
        bullet.disconnect(client)
    if seg_free == 0:
        raise SimulationError(f"{spec.name}: the object does not show in the render (its "
                              f"URDF {spec.urdf_path} draws nothing around the resting pose)")
    return picture


def _look_mask_count(client: int, eye, target, up, body: int, size: int = 96) -> int:
    """How many pixels of a small render show ``body``."""
    seg = bullet.render_view(client, eye, target, up, size, FOV_DEG)[1].reshape(-1)
    return int(np.count_nonzero((seg >= 0) & ((seg & ((1 << 24) - 1)) == body)))


# ---------------------------------------------------------------------- readable pictures
#: Background of pictures (RGB): the tiny renderer's own sky is replaced by this.
BACKGROUND = (246, 246, 244)
#: Vertical field of view of every camera here (deg).
FOV_DEG = 45.0
#: Scale-bar lengths (m) to choose from.
SCALE_BARS = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
_TITLE_H = 34


@dataclass(frozen=True)
class Picture:
    """A render cropped to what it shows, and its scale at the subject (pixels per metre)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    px_per_m: float


def _look(client: int, eye: np.ndarray, target: np.ndarray, up: np.ndarray, size: int,
          keep_bodies: tuple[int, ...] | None = None) -> Picture:
    """Render ``size`` x ``size`` from ``eye``; crop on the pixels of ``keep_bodies``."""
    distance = float(np.linalg.norm(eye - target))
    rgb, seg = bullet.render_view(client, eye, target, up, size, FOV_DEG,
                                  light=eye - target + np.array([0.0, 0.0, distance]))
    body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
    mask = body >= 0 if keep_bodies is None else np.isin(body, keep_bodies)
    rgb[seg < 0] = BACKGROUND
    px_per_m = (size / 2) / np.tan(np.radians(FOV_DEG) / 2) / distance
    if not mask.any():
        return Picture(rgb, px_per_m)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    pad = max(4, size // 40)
    r0, r1 = max(0, rows[0] - pad), min(size, rows[-1] + 1 + pad)
    c0, c1 = max(0, cols[0] - pad), min(size, cols[-1] + 1 + pad)
    return Picture(rgb[r0:r1, c0:c1].copy(), px_per_m)


def _orbit_eye(centre: np.ndarray, radius: float, view_dir: np.ndarray) -> tuple:
    """Eye and up vector looking at ``centre`` mostly along -``view_dir``, a little from above."""
    view_dir = view_dir / max(np.linalg.norm(view_dir), 1e-9)
    up = np.array([0.0, 0.0, 1.0]) if abs(view_dir[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    side = np.cross(up, view_dir)
    side /= max(np.linalg.norm(side), 1e-9)
    direction = 0.8 * view_dir + 0.45 * side + 0.35 * up
    direction /= np.linalg.norm(direction)
    return centre + 2.6 * radius * direction, up


def hand_picture(hand, q, size: int = 1024) -> Picture:
    """The hand alone at joint angles ``q``, seen from its palm side, cropped on the hand."""
    from graspsim.hands.kinematics import HandKinematics
    from graspsim.model.transforms import transform
    from graspsim.sim.inspect import LoadedHand

    poses = HandKinematics(hand).link_poses(np.asarray(q, dtype=float))
    pts = np.array([p[:3, 3] for p in poses.values()])
    lo, hi = pts.min(axis=0) - 0.02, pts.max(axis=0) + 0.02
    centre, radius = (lo + hi) / 2.0, float(np.linalg.norm(hi - lo)) / 2.0
    palm = transform(*hand.palm_frame)
    view_dir = palm[:3, :3] @ np.asarray(hand.approach_axis, dtype=float)
    eye, up = _orbit_eye(centre, radius, view_dir)
    with LoadedHand(hand) as loaded:
        loaded.set_joints(q)
        return _look(loaded.client, eye, centre, up, size, (loaded.body,))


def grasp_picture(hand, q, base: np.ndarray, obj, object_pose: np.ndarray,
                  size: int = 1024) -> Picture:
    """A hand (base link at ``base``, 4x4) holding ``obj`` (at ``object_pose``) on the table."""
    from graspsim.model.transforms import matrix_to_quat

    client = bullet.connect_direct()
    try:
        bullet.add_plane(client, rgba=(0.82, 0.8, 0.76, 1))
        hand_id = bullet.load_fixed_urdf(client, str(hand.urdf_path), base[:3, 3],
                                         matrix_to_quat(base))
        by_name = {info.name: i for i, info in enumerate(bullet.joint_infos(client, hand_id))}
        bullet.reset_joints(client, hand_id, {
            by_name[name]: value
            for name, value in zip(hand.joint_names, np.asarray(q, dtype=float), strict=False)})
        obj_id = bullet.load_fixed_urdf(client, str(obj.urdf_path), object_pose[:3, 3],
                                        matrix_to_quat(object_pose))
        from graspsim.hands.kinematics import HandKinematics
        from graspsim.model.transforms import transform

        links = HandKinematics(hand).link_poses(np.asarray(q, dtype=float))
        pts = np.array([(base @ m)[:3, 3] for m in links.values()] + [object_pose[:3, 3]])
        r_obj = float(getattr(obj, "max_radius", 0.03))
        lo = np.minimum(pts.min(axis=0), object_pose[:3, 3] - r_obj) - 0.02
        hi = np.maximum(pts.max(axis=0), object_pose[:3, 3] + r_obj) + 0.02
        centre, radius = (lo + hi) / 2.0, float(np.linalg.norm(hi - lo)) / 2.0
        # look across the approach direction, a little from above: fingers around the object
        approach = (base @ transform(*hand.palm_frame))[:3, :3] @ np.asarray(
            hand.approach_axis, dtype=float)
        across = np.cross(approach, [0.0, 0.0, 1.0])
        if np.linalg.norm(across) < 0.3:
            across = np.array([1.0, -0.4, 0.0])
        across /= np.linalg.norm(across)
        eye, up = _orbit_eye(centre, radius, across + np.array([0.0, 0.0, 0.5]))
        return _look(client, eye, centre, up, size, (hand_id, obj_id))
    finally:
        bullet.disconnect(client)


def _nice_bar(px_per_m: float, width: int) -> float:
    """The scale-bar length (m) closest to a fifth of ``width``."""
    want = width / 5 / px_per_m
    return min(SCALE_BARS, key=lambda m: abs(np.log(m / want)))


def panel(picture: Picture, width: int, height: int, title: str,
          px_per_m: float | None = None) -> np.ndarray:
    """The picture centred in a ``width`` x ``height`` panel with a title and a scale bar.

    ``px_per_m`` fixes the scale (panels of one sheet share it); by default the subject
    fills the panel.
    """
    import cv2

    body_h = height - _TITLE_H - 30
    h, w = picture.rgb.shape[:2]
    fit = min((width - 16) / w, body_h / h)
    factor = fit if px_per_m is None else px_per_m / picture.px_per_m
    scaled = cv2.resize(picture.rgb, (max(1, round(w * factor)), max(1, round(h * factor))),
                        interpolation=cv2.INTER_AREA if factor < 1 else cv2.INTER_CUBIC)
    out = np.empty((height, width, 3), dtype=np.uint8)
    out[:] = BACKGROUND
    sh, sw = scaled.shape[:2]
    top, left = _TITLE_H + (body_h - sh) // 2, (width - sw) // 2
    # paste, clipped to the panel body
    y0, x0 = max(top, _TITLE_H), max(left, 0)
    y1, x1 = min(top + sh, _TITLE_H + body_h), min(left + sw, width)
    out[y0:y1, x0:x1] = scaled[y0 - top:y1 - top, x0 - left:x1 - left]
    out[:_TITLE_H] = (255, 255, 255)
    _text(out, title, (10, 23), 0.55, (20, 20, 20))
    scale = picture.px_per_m * factor
    bar = _nice_bar(scale, width)
    length = int(round(bar * scale))
    y = height - 14
    cv2.line(out, (12, y), (12 + length, y), (0, 0, 0), 3)
    for x in (12, 12 + length):
        cv2.line(out, (x, y - 6), (x, y + 5), (0, 0, 0), 2)
    label = f"{bar * 100:g} cm" if bar >= 0.01 else f"{bar * 1000:g} mm"
    _text(out, label, (20 + length, y + 5), 0.5, (0, 0, 0))
    return out


def sheet(panels: list[np.ndarray], title: str | None = None) -> np.ndarray:
    """Panels side by side (same height), with an optional title band over them."""
    row = np.concatenate(panels, axis=1)
    for k in range(1, len(panels)):  # thin separators
        x = sum(p.shape[1] for p in panels[:k])
        row[:, x - 1:x + 1] = (200, 200, 200)
    if not title:
        return row
    band = np.full((_TITLE_H + 4, row.shape[1], 3), 255, dtype=np.uint8)
    _text(band, title, (10, 26), 0.65, (0, 0, 0))
    return np.concatenate([band, row], axis=0)


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float, color) -> None:
    import cv2

    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, color, 1, cv2.LINE_AA)


def write_png(path: str | Path, rgb: np.ndarray) -> Path:
    """Write an RGB image; GraspSimError when the file cannot be written."""
    import cv2

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise SimulationError(f"{path}: not a .png file name (pictures are written as PNG)")
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise SimulationError(f"{path}: cannot write the image")
    return path


def squeeze_end_sample(trace, result) -> int:
    """Index of the trace sample at the end of the squeeze (the last one if it never ran)."""
    if len(trace.steps) == 0:
        raise SimulationError(f"{trace.hand} on {trace.object}: the trial was not traced")
    through = 0
    for name, stats in result.phases.items():
        through += stats.steps
        if name == "squeeze":
            break
    else:
        return len(trace.steps) - 1
    start = int(trace.steps[0]) - 1  # the first sample is taken on the trial's first step
    at = int(np.searchsorted(trace.steps, start + through, side="right")) - 1
    return max(0, min(at, len(trace.steps) - 1))


def trial_picture(hand, obj, trace, result, size: int = 1024) -> Picture:
    """The grasp at the end of the squeeze, rebuilt from a trial's trace (``trial --png``)."""
    from graspsim.model.transforms import transform

    k = squeeze_end_sample(trace, result)
    base = trace.palm[k] @ np.linalg.inv(transform(*hand.palm_frame))
    return grasp_picture(hand, trace.joints[k], base, obj, trace.object_pose[k], size)


def upright_hand_picture(hand, q, size: int = 1024) -> Picture:
    """As :func:`hand_picture`, with the palm frame's z (the fingers) up in the picture, so
    hands whose URDFs point their fingers along other axes show alike (``--grasp all``)."""
    from graspsim.hands.kinematics import HandKinematics
    from graspsim.model.transforms import transform
    from graspsim.sim.inspect import LoadedHand

    poses = HandKinematics(hand).link_poses(np.asarray(q, dtype=float))
    pts = np.array([p[:3, 3] for p in poses.values()])
    lo, hi = pts.min(axis=0) - 0.02, pts.max(axis=0) + 0.02
    centre, radius = (lo + hi) / 2.0, float(np.linalg.norm(hi - lo)) / 2.0
    palm = transform(*hand.palm_frame)
    view_dir = palm[:3, :3] @ np.asarray(hand.approach_axis, dtype=float)
    view_dir /= max(np.linalg.norm(view_dir), 1e-9)
    up = palm[:3, 2] - view_dir * float(palm[:3, 2] @ view_dir)
    up /= max(np.linalg.norm(up), 1e-9)
    side = np.cross(up, view_dir)
    direction = 0.8 * view_dir + 0.45 * side + 0.35 * up
    eye = centre + 2.6 * radius * direction / np.linalg.norm(direction)
    with LoadedHand(hand) as loaded:
        loaded.set_joints(q)
        return _look(loaded.client, eye, centre, up, size, (loaded.body,))
