"""rerun logging: a thin recorder that stages call to log what they wrote under /<stage>/...

Domain-free: it takes arrays, never reads a run directory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


class Recorder:
    """Writes one .rrd recording (``save``) or streams to a viewer (``spawn``)."""

    def __init__(self, path: Path | None = None, *, spawn: bool = False, recording_id: str = "omnimanip") -> None:
        import rerun as rr

        self._rr = rr
        self.stream = rr.RecordingStream("omnimanip", recording_id=recording_id)
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            self.stream.save(str(path))
        elif spawn:
            self.stream.spawn()
        self.stream.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    def image(self, entity: str, rgb: np.ndarray, static: bool = True) -> None:
        self.stream.log(entity, self._rr.Image(np.asarray(rgb)), static=static)

    def segmentation(self, entity: str, labels: np.ndarray) -> None:
        self.stream.log(entity, self._rr.SegmentationImage(np.asarray(labels)), static=True)

    def depth(self, entity: str, depth: np.ndarray) -> None:
        self.stream.log(entity, self._rr.DepthImage(np.asarray(depth, np.float32), meter=1.0), static=True)

    def camera(self, entity: str, K: np.ndarray, T_world_cam: np.ndarray, width: int, height: int) -> None:
        """A pinhole frustum at its pose; images logged under ``entity`` appear in it."""
        rr = self._rr
        T = np.asarray(T_world_cam, float)
        self.stream.log(entity, rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=True)
        self.stream.log(entity, rr.Pinhole(image_from_camera=np.asarray(K, float), width=width, height=height,
                                           camera_xyz=rr.ViewCoordinates.RDF), static=True)

    def points(self, entity: str, xyz: np.ndarray, colors: np.ndarray | None = None, radius: float = 0.002) -> None:
        self.stream.log(entity, self._rr.Points3D(np.asarray(xyz, np.float32), colors=colors, radii=radius),
                        static=True)

    def mesh(self, entity: str, vertices: np.ndarray, faces: np.ndarray, color: tuple[int, int, int] | None = None
             ) -> None:
        kwargs = {}
        if color is not None:
            kwargs["albedo_factor"] = [c / 255 for c in color] + [1.0]
        self.stream.log(entity, self._rr.Mesh3D(vertex_positions=np.asarray(vertices, np.float32),
                                                triangle_indices=np.asarray(faces, np.uint32), **kwargs), static=True)

    def arrows(self, entity: str, origins: np.ndarray, vectors: np.ndarray, colors: np.ndarray | None = None,
               labels: list[str] | None = None) -> None:
        self.stream.log(entity, self._rr.Arrows3D(origins=np.asarray(origins, np.float32),
                                                  vectors=np.asarray(vectors, np.float32), colors=colors,
                                                  labels=labels), static=True)

    def frame(self, entity: str, T: np.ndarray, length: float = 0.05, static: bool = True) -> None:
        """A coordinate frame as three arrows (x red, y green, z blue)."""
        T = np.asarray(T, float)
        o = np.repeat(T[None, :3, 3], 3, axis=0)
        self.stream.log(entity, self._rr.Arrows3D(origins=o.astype(np.float32),
                                                  vectors=(T[:3, :3].T * length).astype(np.float32),
                                                  colors=np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255]])),
                        static=static)

    # -- the timeline (an episode as it ran) ----------------------------------------------------
    def set_time(self, seconds: float, timeline: str = "sim_time") -> None:
        """Later non-static logs belong to ``seconds`` on ``timeline``."""
        self.stream.set_time(timeline, duration=float(seconds))

    def transform(self, entity: str, T: np.ndarray, static: bool = False) -> None:
        """Place ``entity`` (and what is logged below it) at pose T."""
        T = np.asarray(T, float)
        self.stream.log(entity, self._rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=static)

    def scalar(self, entity: str, value: float) -> None:
        self.stream.log(entity, self._rr.Scalars(float(value)))

    def text(self, entity: str, text: str, static: bool = True) -> None:
        self.stream.log(entity, self._rr.TextDocument(text, media_type="text/markdown"), static=static)

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()


def recording_entity_paths(path: Path) -> list[str]:
    """Entity paths stored in an .rrd file (used by tests and `omnimanip validate`)."""
    from rerun.chunk import RrdReader

    return list(RrdReader(str(path)).stream().collect().schema().entity_paths())
