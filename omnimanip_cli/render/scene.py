"""Offscreen rendering of a perceived scene on MuJoCo's renderer (EGL): meshes posed in the world, the
support plane, any pinhole camera; RGB, depth (metres along the optical axis, 0 = nothing) and per-object ids.

    scene = PerceivedScene(plane_normal, plane_offset)
    scene.add("teapot", vertices_canon, faces, T_world_canon, rgb=(0.8, 0.3, 0.2))
    view = scene.render(K, T_world_cam, width, height)      # view.rgb, view.depth, view.ids (-1 = none)
    scene.set_pose("teapot", T)                             # move an object, render again (no recompile)

primitives renders canonical views for invisible points, rrc renders constraint outcomes, and execute's
tracker renders expected depth: all through this one class.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from omnimanip_cli.geometry.camera import OPENCV_FROM_MUJOCO  # noqa: E402
from omnimanip_cli.geometry.transforms import fmt, quat_from_matrix  # noqa: E402

FAR = 20.0  # m: the renderer's far plane; anything at it is background
PLANE_HALF_SIZE = 1.5  # m


@dataclass
class RenderedView:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres, 0 where nothing was hit
    ids: np.ndarray  # (H, W) int32 object index in the order added, -1 background, -2 the plane


@dataclass
class _Object:
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    T: np.ndarray
    rgb: tuple[float, float, float]


class PerceivedScene:
    """A set of posed meshes over a support plane, compiled into a MuJoCo model on first render."""

    def __init__(self, plane_normal: np.ndarray | None = None, plane_offset: float = 0.0,
                 plane_rgb: tuple[float, float, float] = (0.72, 0.68, 0.6)) -> None:
        self.plane = None if plane_normal is None else (np.asarray(plane_normal, float), float(plane_offset))
        self.plane_rgb = plane_rgb
        self.objects: list[_Object] = []
        self._model: mujoco.MjModel | None = None
        self._data: mujoco.MjData | None = None
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._size: tuple[int, int] = (0, 0)

    def add(self, name: str, vertices: np.ndarray, faces: np.ndarray, T_world_obj: np.ndarray,
            rgb: tuple[float, float, float] = (0.6, 0.6, 0.6)) -> None:
        if any(o.name == name for o in self.objects):
            raise ValueError(f"object {name!r} is already in the scene")
        v = np.asarray(vertices, float)
        f = np.asarray(faces, int)
        if len(v) < 4 or len(f) < 4:
            raise ValueError(f"object {name!r}: a mesh needs at least 4 vertices and 4 faces")
        self.objects.append(_Object(name, v, f, np.asarray(T_world_obj, float).copy(), rgb))
        self._close_model()

    def names(self) -> list[str]:
        return [o.name for o in self.objects]

    def pose(self, name: str) -> np.ndarray:
        return self._object(name).T.copy()

    def set_pose(self, name: str, T_world_obj: np.ndarray) -> None:
        obj = self._object(name)
        obj.T = np.asarray(T_world_obj, float).copy()
        if self._model is not None:
            i = self.names().index(name)
            self._model.body_pos[i + 1] = obj.T[:3, 3]
            self._model.body_quat[i + 1] = quat_from_matrix(obj.T[:3, :3])

    def _object(self, name: str) -> _Object:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(f"no object {name!r} in the rendered scene (objects: {self.names()})")

    # -- model ----------------------------------------------------------------------------------
    def _xml(self, width: int, height: int) -> str:
        assets, bodies = [], []
        for i, o in enumerate(self.objects):
            face = " ".join(map(str, o.faces.ravel()))
            assets.append(f'<mesh name="m{i}" vertex="{fmt(o.vertices)}" face="{face}"/>')
            q = quat_from_matrix(o.T[:3, :3])
            bodies.append(f'<body name="b{i}" pos="{fmt(o.T[:3, 3])}" quat="{fmt(q)}">'
                          f'<geom type="mesh" mesh="m{i}" rgba="{fmt(o.rgb)} 1" contype="0" conaffinity="0"/></body>')
        plane = ""
        if self.plane is not None:
            n, offset = self.plane
            n = n / np.linalg.norm(n)
            centre = -offset * n
            if self.objects:  # under the objects
                c = np.mean([o.T[:3, 3] for o in self.objects], axis=0)
                centre = c - (n @ c + offset) * n
            R = np.eye(3)
            R[:, 2] = n
            R[:, 0] = np.cross([0.0, 1.0, 0.0] if abs(n[0]) > 0.9 else [1.0, 0.0, 0.0], n)
            R[:, 0] /= np.linalg.norm(R[:, 0])
            R[:, 1] = np.cross(R[:, 2], R[:, 0])
            plane = (f'<geom name="plane" type="plane" size="{PLANE_HALF_SIZE} {PLANE_HALF_SIZE} 0.01" '
                     f'pos="{fmt(centre)}" quat="{fmt(quat_from_matrix(R))}" rgba="{fmt(self.plane_rgb)} 1" '
                     f'contype="0" conaffinity="0"/>')
        return f"""<mujoco>
  <visual><global offwidth="{width}" offheight="{height}"/><quality shadowsize="0"/>
    <map znear="0.01" zfar="{FAR}"/><headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5"/></visual>
  <asset>{''.join(assets)}</asset>
  <worldbody>{''.join(bodies)}{plane}
    <camera name="view" pos="0 0 1" resolution="{width} {height}" sensorsize="1 1" focalpixel="1 1"/>
  </worldbody>
</mujoco>"""

    def _ensure(self, width: int, height: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
        big_enough = self._size[0] >= width and self._size[1] >= height
        if self._model is None or not big_enough:
            self._close_model()
            size = (max(width, self._size[0]), max(height, self._size[1]))
            self._model = mujoco.MjModel.from_xml_string(self._xml(*size))
            self._data = mujoco.MjData(self._model)
            self._size = size
        assert self._data is not None
        return self._model, self._data

    def _renderer(self, model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(model, height=height, width=width)
        return self._renderers[key]

    # -- rendering ------------------------------------------------------------------------------
    def render(self, K: np.ndarray, T_world_cam: np.ndarray, width: int, height: int) -> RenderedView:
        """RGB, depth and object ids from a pinhole camera (K, OpenCV axes pose) of ``width`` x ``height``."""
        model, data = self._ensure(width, height)
        K = np.asarray(K, float)
        T = np.asarray(T_world_cam, float)
        model.cam_resolution[0] = (width, height)
        # MuJoCo's intrinsic camera: sensor size 1 x 1 length units; focal and principal point in those units
        model.cam_sensorsize[0] = (width, height)
        model.cam_intrinsic[0] = (K[0, 0], K[1, 1], (width - 1) / 2.0 - K[0, 2], (height - 1) / 2.0 - K[1, 2])
        model.cam_pos[0] = T[:3, 3]
        model.cam_quat[0] = quat_from_matrix(T[:3, :3] @ OPENCV_FROM_MUJOCO)
        mujoco.mj_forward(model, data)
        r = self._renderer(model, width, height)
        r.update_scene(data, camera=0)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(data, camera=0)
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(data, camera=0)
        seg = r.render()
        r.disable_segmentation_rendering()
        geom = seg[:, :, 0].astype(np.int64)
        is_geom = (seg[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (geom >= 0)
        # geom -> object index: object i is body i + 1; world geoms (the plane) -> -2
        lut = np.where(model.geom_bodyid > 0, model.geom_bodyid - 1, -2).astype(np.int32)
        ids = np.full(geom.shape, -1, np.int32)
        ids[is_geom] = lut[geom[is_geom]]
        depth[(depth >= 0.99 * FAR) | (ids == -1)] = 0.0
        return RenderedView(rgb, depth, ids)

    def _close_model(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers = {}
        self._model, self._data = None, None
        self._size = (0, 0)

    def close(self) -> None:
        self._close_model()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
