"""Atomic writes, hashing and validating readers for PNG, NPZ, PLY and JSON.

Atomic: write a temp file beside the target, fsync, rename. A process killed mid-write leaves the
previous file (or none), never a truncated one.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from omnimanip_cli.errors import BadInputError


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(path.parent)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def dumps_json(data: Any) -> str:
    return json.dumps(data, indent=2, sort_keys=False, default=_json_default, allow_nan=False) + "\n"


def write_json_atomic(path: Path, data: Any) -> None:
    write_bytes_atomic(path, dumps_json(data).encode())


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def write_npz_atomic(path: Path, **arrays: np.ndarray) -> None:
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    write_bytes_atomic(path, buf.getvalue())


def encode_png(image: np.ndarray) -> bytes:
    import cv2

    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] == 3:
        img = cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
    elif img.ndim == 3 and img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_RGBA2BGRA)
    ok, enc = cv2.imencode(".png", img)
    if not ok:
        raise ValueError("PNG encoding failed")
    return enc.tobytes()


def write_png_atomic(path: Path, image: np.ndarray) -> None:
    write_bytes_atomic(path, encode_png(image))


def write_ply_atomic(path: Path, vertices: np.ndarray, faces: np.ndarray | None = None,
                     colors: np.ndarray | None = None) -> None:
    """Binary PLY of a mesh (faces given) or a point cloud."""
    import trimesh

    v = np.asarray(vertices, dtype=np.float64)
    if faces is not None and len(faces):
        geom = trimesh.Trimesh(vertices=v, faces=np.asarray(faces), vertex_colors=colors, process=False)
    else:
        geom = trimesh.PointCloud(v, colors=colors)
    write_bytes_atomic(path, geom.export(file_type="ply"))


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_json(data: Any) -> str:
    return sha256_bytes(json.dumps(data, sort_keys=True, default=_json_default).encode())


# ---------------------------------------------------------------- readers


def _require_file(path: Path) -> Path:
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file not found")
    return path


def read_json(path: Path) -> Any:
    path = _require_file(path)
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise BadInputError(path, f"not valid JSON ({e})") from e


def read_image(path: Path, *, channels: int | None = 3) -> np.ndarray:
    """PNG or JPEG as RGB uint8 (H, W, 3); with ``channels=None`` the raw image (e.g. 16-bit depth)."""
    import cv2

    path = _require_file(path)
    raw = np.frombuffer(path.read_bytes(), dtype=np.uint8)
    flag = cv2.IMREAD_UNCHANGED if channels is None else cv2.IMREAD_COLOR
    img = cv2.imdecode(raw, flag) if raw.size else None
    if img is None:
        raise BadInputError(path, "cannot decode image (truncated or not a PNG/JPEG)")
    if channels == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    return img


def read_npz(path: Path, key: str, *, ndim: int | None = None, dtype: Any = None,
             shape: tuple[int, ...] | None = None, finite: bool = False) -> np.ndarray:
    """One array from an NPZ file, checked for presence, rank, dtype, shape and finiteness."""
    path = _require_file(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            if key not in z.files:
                raise BadInputError(path, f"missing array (has {sorted(z.files)})", field=key)
            arr = z[key]
    except BadInputError:
        raise
    except Exception as e:  # zipfile.BadZipFile, ValueError, EOFError, ...
        raise BadInputError(path, f"cannot read NPZ ({e})") from e
    check_array(arr, path=path, field=key, ndim=ndim, dtype=dtype, shape=shape, finite=finite)
    return arr


def check_array(arr: np.ndarray, *, path: Path | None, field: str, ndim: int | None = None,
                dtype: Any = None, shape: tuple[int, ...] | None = None, finite: bool = False) -> None:
    if ndim is not None and arr.ndim != ndim:
        raise BadInputError(path, f"expected {ndim} dimensions, got shape {arr.shape}", field=field)
    if dtype is not None and arr.dtype != np.dtype(dtype):
        raise BadInputError(path, f"expected dtype {np.dtype(dtype)}, got {arr.dtype}", field=field)
    if shape is not None and tuple(arr.shape) != tuple(shape):
        raise BadInputError(path, f"expected shape {tuple(shape)}, got {arr.shape}", field=field)
    if finite and arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise BadInputError(path, "contains NaN or infinite values", field=field)


def read_ply(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3) float64, faces (M, 3) int64) of a PLY mesh; faces empty for a cloud."""
    import trimesh

    path = _require_file(path)
    try:
        geom = trimesh.load(path, file_type="ply", process=False, force=None)
    except Exception as e:
        raise BadInputError(path, f"cannot read PLY ({e})") from e
    vertices = np.asarray(getattr(geom, "vertices", np.zeros((0, 3))), dtype=np.float64)
    faces = np.asarray(getattr(geom, "faces", np.zeros((0, 3))), dtype=np.int64).reshape(-1, 3)
    check_array(vertices, path=path, field="vertices", ndim=2, finite=True)
    if len(vertices) == 0:
        raise BadInputError(path, "has no vertices", field="vertices")
    if len(faces) and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise BadInputError(path, "face index out of range", field="faces")
    return vertices, faces
