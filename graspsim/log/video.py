"""MP4 video from rendered frames (OpenCV, ``mp4v``: the codec the opencv wheel ships)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError


class VideoWriter:
    """Append RGB frames (H, W, 3 uint8, e.g. from the tiny renderer) to an .mp4 file."""

    def __init__(self, path: str | Path, fps: float = 30.0, size: tuple[int, int] | None = None):
        self.path = Path(path)
        self.fps = float(fps)
        self.size = size  # (width, height); taken from the first frame if None
        self.frames = 0
        self._writer = None

    def _open(self, width: int, height: int) -> None:
        import cv2

        self.path.parent.mkdir(parents=True, exist_ok=True)
        writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps,
                                 (width, height))
        if not writer.isOpened():
            raise GraspSimError(f"{self.path}: cannot open an mp4v video for writing")
        self._writer, self.size = writer, (width, height)

    def write(self, rgb: np.ndarray) -> None:
        """Add one frame; RGB or RGBA, resized to the video size if it differs."""
        import cv2

        frame = np.asarray(rgb)
        if frame.ndim != 3 or frame.shape[2] not in (3, 4):
            raise GraspSimError(f"{self.path}: expected an (H, W, 3|4) image, got {frame.shape}")
        frame = np.ascontiguousarray(frame[:, :, :3], dtype=np.uint8)
        if self._writer is None:
            width, height = self.size or (frame.shape[1], frame.shape[0])
            self._open(width, height)
        if (frame.shape[1], frame.shape[0]) != self.size:
            frame = cv2.resize(frame, self.size, interpolation=cv2.INTER_AREA)
        self._writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> None:
        """Finish the file (idempotent)."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
