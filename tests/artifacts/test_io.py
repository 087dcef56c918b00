from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.io import (
    read_image,
    read_json,
    read_npz,
    read_ply,
    sha256_file,
    write_json_atomic,
    write_npz_atomic,
    write_ply_atomic,
    write_png_atomic,
)
from omnimanip_cli.errors import BadInputError


def test_json_roundtrip_and_no_temp_left(tmp_path: Path) -> None:
    p = tmp_path / "a" / "x.json"
    write_json_atomic(p, {"a": np.float32(1.5), "b": np.arange(3)})
    assert read_json(p) == {"a": 1.5, "b": [0, 1, 2]}
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]


def test_json_refuses_nan(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        write_json_atomic(tmp_path / "x.json", {"a": float("nan")})
    assert not (tmp_path / "x.json").exists()


def test_corrupt_json_names_file(tmp_path: Path) -> None:
    p = tmp_path / "m.json"
    p.write_text("{not json")
    with pytest.raises(BadInputError, match="m.json.*not valid JSON"):
        read_json(p)


def test_png_roundtrip_and_truncated(tmp_path: Path) -> None:
    img = (np.arange(12 * 10 * 3) % 256).astype(np.uint8).reshape(12, 10, 3)
    p = tmp_path / "i.png"
    write_png_atomic(p, img)
    assert np.array_equal(read_image(p), img)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 3])
    with pytest.raises(BadInputError, match="cannot decode"):
        read_image(p)


def test_npz_checks(tmp_path: Path) -> None:
    p = tmp_path / "d.npz"
    write_npz_atomic(p, depth=np.ones((4, 5), np.float32))
    assert read_npz(p, "depth", ndim=2, dtype=np.float32).shape == (4, 5)
    with pytest.raises(BadInputError, match=r"\[rgb\]"):
        read_npz(p, "rgb")
    with pytest.raises(BadInputError, match="expected 3 dimensions"):
        read_npz(p, "depth", ndim=3)
    write_npz_atomic(p, depth=np.full((2, 2), np.nan, np.float32))
    with pytest.raises(BadInputError, match="NaN"):
        read_npz(p, "depth", finite=True)
    p.write_bytes(b"garbage")
    with pytest.raises(BadInputError, match="cannot read NPZ"):
        read_npz(p, "depth")


def test_ply_roundtrip(tmp_path: Path) -> None:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    p = tmp_path / "m.ply"
    write_ply_atomic(p, v, f)
    v2, f2 = read_ply(p)
    assert np.allclose(v2, v) and f2.shape == (4, 3)
    assert len(sha256_file(p)) == 64
