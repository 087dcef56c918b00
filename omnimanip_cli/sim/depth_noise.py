"""Sensor noise for the simulator's RGB-D cameras: what a D435-class active stereo camera gives.

MuJoCo renders exact depth; a camera a user owns does not. ``apply_noise`` turns an exact frame into
a plausible one, seeded per capture and camera. Levels: ``none`` (the exact render), ``realsense``
(published D435 figures) and ``heavy`` (twice the noise, larger holes).

How ``realsense`` was set (figures from Intel's D400 datasheet and its depth-tuning white paper):
- axial noise of stereo: sigma_z = z^2 * sigma_d / (f * B), with the D435's baseline B = 50 mm, its
  depth imager's focal length at 1280x720, f = 640 px, and an RMS sub-pixel disparity error sigma_d =
  0.13 px (the white paper quotes 0.05-0.1 for well-textured scenes, more on plain surfaces; the
  projector's dots are the only texture here): 1.0 mm at 0.5 m, 4.1 mm at 1 m, 9.1 mm at 1.5 m. Half
  of the variance is spatially correlated over about 3 native pixels (the matching window), so it does
  not average away over a patch;
- the invalid band left of a near object: background pixels the right imager cannot see (left-imager
  depth, right imager 50 mm to the right), computed from the rendered disparities;
- flying pixels and dropout along depth discontinuities (steps over 2 percent of the distance), where
  the matching window straddles two depths: a pixel on the far side takes a depth between the two surfaces (30 percent)
  or fails the left-right check and loses its reading (30 percent); the near side, which dominates
  the window, loses 10 percent;
- missing readings on surfaces seen at grazing angles: the chance of losing a reading rises from 0 at
  75 degrees of incidence to 90 percent at 89 degrees;
- no reading closer than the minimum range (0.18 m at 640x480) and small random holes (speckle);
- 1 mm quantisation (the D435's default depth unit);
- RGB: read noise of 1.5 DN and shot noise (variance 0.04 x intensity) per channel.
``heavy`` doubles sigma_d, the flying and edge-dropout rates and the RGB noise, starts grazing
dropout at 60 degrees, and adds four times as many, three times larger holes.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace
from typing import Literal

import cv2
import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.sim.errors import SimConfigError

NoiseLevel = Literal["none", "realsense", "heavy"]
NOISE_LEVELS: tuple[str, ...] = ("none", "realsense", "heavy")
DEFAULT_NOISE: NoiseLevel = "realsense"


@dataclass(frozen=True)
class DepthNoiseModel:
    """Parameters of an active-stereo depth camera (spatial scales in the native imager's pixels)."""

    baseline_m: float = 0.050
    focal_px: float = 640.0
    subpixel_rms: float = 0.13
    correlated_share: float = 0.5  # share of the disparity-noise variance that is spatially correlated
    correlation_px: float = 3.0
    min_range_m: float = 0.18
    edge_jump: float = 0.02  # a depth step of this share of the distance is a discontinuity
    flying_prob: float = 0.30
    edge_dropout_prob: float = 0.30  # far side of an edge
    near_edge_dropout_prob: float = 0.10
    grazing_start_deg: float = 75.0
    grazing_end_deg: float = 89.0
    grazing_max_dropout: float = 0.9
    hole_rate: float = 2e-4  # hole seeds per native pixel
    hole_radius_px: float = 2.0
    quantum_m: float = 0.001
    rgb_read_sigma: float = 1.5
    rgb_shot_gain: float = 0.04

    def axial_sigma(self, z: np.ndarray | float) -> np.ndarray:
        """Standard deviation of the depth reading at distance ``z`` (metres)."""
        return np.asarray(z, float) ** 2 * self.subpixel_rms / (self.focal_px * self.baseline_m)


REALSENSE = DepthNoiseModel()
HEAVY = replace(REALSENSE, subpixel_rms=2 * REALSENSE.subpixel_rms, flying_prob=2 * REALSENSE.flying_prob,
                edge_dropout_prob=2 * REALSENSE.edge_dropout_prob,
                near_edge_dropout_prob=2 * REALSENSE.near_edge_dropout_prob, grazing_start_deg=60.0,
                hole_rate=4 * REALSENSE.hole_rate, hole_radius_px=3 * REALSENSE.hole_radius_px,
                rgb_read_sigma=2 * REALSENSE.rgb_read_sigma, rgb_shot_gain=4 * REALSENSE.rgb_shot_gain)
MODELS: dict[str, DepthNoiseModel | None] = {"none": None, "realsense": REALSENSE, "heavy": HEAVY}


def noise_model(level: str) -> DepthNoiseModel | None:
    if level not in MODELS:
        raise SimConfigError(f"depth noise: {level!r} is not one of {', '.join(NOISE_LEVELS)}")
    return MODELS[level]


def frame_rng(seed: int, camera: str, index: int = 0) -> np.random.Generator:
    """The generator of one camera's noise in one capture: same seed and camera, same noise."""
    return np.random.default_rng([int(seed), zlib.crc32(camera.encode()), int(index), 8])


def _smooth_unit_noise(shape: tuple[int, int], sigma_px: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian noise blurred over ``sigma_px`` pixels, rescaled to unit variance."""
    white = rng.standard_normal(shape).astype(np.float32)
    if sigma_px < 0.3:
        return white
    blurred = cv2.GaussianBlur(white, (0, 0), sigmaX=float(sigma_px), borderType=cv2.BORDER_REFLECT)
    return blurred / max(float(blurred.std()), 1e-6)


def occlusion_shadow(depth: np.ndarray, disparity_scale: float) -> np.ndarray:
    """Pixels the right imager cannot see: a nearer pixel to the right covers them in its image.

    ``disparity_scale`` = f_render * baseline (pixels x metres); no reading counts as infinitely far.
    """
    d = np.where(depth > 0, disparity_scale / np.maximum(depth, 1e-6), 0.0)
    spread = int(np.ceil(min(float(d.max() - d.min()), 64.0))) if d.size else 0
    shadow = np.zeros(depth.shape, bool)
    for k in range(1, spread + 1):
        shadow[:, :-k] |= (d[:, k:] - d[:, :-k]) >= k
    return shadow & (depth > 0)


def incidence_deg(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Angle between each pixel's viewing ray and its surface normal (from depth gradients), degrees."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    z = depth.astype(np.float64)
    P = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], axis=-1)
    du = np.gradient(P, axis=1)
    dv = np.gradient(P, axis=0)
    n = np.cross(du, dv)
    n_norm = np.linalg.norm(n, axis=-1)
    p_norm = np.linalg.norm(P, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.abs(np.einsum("ijk,ijk->ij", n, P)) / (n_norm * p_norm)
    return np.degrees(np.arccos(np.clip(np.nan_to_num(c, nan=1.0), 0.0, 1.0)))


def _shifted(a: np.ndarray, step: int, axis: int) -> np.ndarray:
    """``a`` moved by one pixel along ``axis`` (out[i] = a[i - step]), the border pixel repeated."""
    out = np.roll(a, step, axis=axis)
    index = [slice(None)] * a.ndim
    index[axis] = slice(0, 1) if step == 1 else slice(-1, None)
    out[tuple(index)] = a[tuple(index)]
    return out


def depth_edges(depth: np.ndarray, jump: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(far side, near side, the nearer depth across) of every depth discontinuity between 4-neighbours.

    Inverse depth is linear in the pixel coordinates on a plane, so a step in it that the pixel's other
    side does not continue is a discontinuity, not a surface seen at a grazing angle. ``jump`` is the
    step as a share of the inverse depth (0.02: 2 cm at 1 m); no reading counts as infinitely far.
    """
    w = np.where(depth > 0, 1.0 / np.maximum(depth, 1e-6), 0.0)
    far, near = np.zeros(depth.shape, bool), np.zeros(depth.shape, bool)
    nearer = np.zeros(depth.shape, np.float32)
    for axis in (0, 1):
        for step in (1, -1):
            across, behind = _shifted(w, step, axis), _shifted(w, -step, axis)
            d = w - across  # > 0: this pixel is the nearer one
            scale = jump * np.maximum(w, across)
            edge = (np.abs(d) > scale) & (np.abs(d - (behind - w)) > scale) & (w > 0)
            far |= edge & (d < 0)
            near |= edge & (d > 0)
            nearer = np.where(edge & (d < 0), 1.0 / np.maximum(across, 1e-6), nearer).astype(np.float32)
    return far, near, nearer


def noisy_depth(depth: np.ndarray, K: np.ndarray, model: DepthNoiseModel, rng: np.random.Generator) -> np.ndarray:
    """A depth image (float32 metres, 0 = no reading) as the modelled camera would return it."""
    depth = np.asarray(depth, np.float32)
    K = np.asarray(K, float)
    scale = float(K[0, 0]) / model.focal_px  # render pixels per native pixel
    valid = depth > 0
    # axial noise: white and window-correlated parts of the disparity error
    white = rng.standard_normal(depth.shape).astype(np.float32)
    smooth = _smooth_unit_noise(depth.shape, model.correlation_px * scale, rng)
    unit = np.sqrt(1.0 - model.correlated_share) * white + np.sqrt(model.correlated_share) * smooth
    out = depth + model.axial_sigma(depth).astype(np.float32) * unit
    # flying pixels between the two surfaces of an edge, and edge dropout
    far, near, nearer = depth_edges(depth, model.edge_jump)
    flying = far & (rng.random(depth.shape) < model.flying_prob)
    t = rng.random(depth.shape).astype(np.float32)
    out = np.where(flying, t * depth + (1.0 - t) * nearer.astype(np.float32), out)
    u = rng.random(depth.shape)
    drop = (far & ~flying & (u < model.edge_dropout_prob)) | (near & (u < model.near_edge_dropout_prob))
    # stereo occlusion band, grazing angles, minimum range, speckle holes
    drop |= occlusion_shadow(depth, float(K[0, 0]) * model.baseline_m)
    # (the slope across an edge is no surface: edge pixels have their own dropout above)
    ramp = (incidence_deg(depth, K) - model.grazing_start_deg) / (model.grazing_end_deg - model.grazing_start_deg)
    drop |= ~(far | near) & (rng.random(depth.shape) < model.grazing_max_dropout * np.clip(ramp, 0.0, 1.0))
    drop |= depth < model.min_range_m
    seeds = rng.random(depth.shape) < model.hole_rate / max(scale * scale, 1e-6)
    radius = model.hole_radius_px * scale
    if seeds.any() and radius >= 0.5:
        size = 2 * int(np.ceil(radius)) + 1
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
        seeds = cv2.dilate(seeds.astype(np.uint8), kernel).astype(bool)
    drop |= seeds
    out = np.round(out / model.quantum_m) * model.quantum_m
    out[~valid | drop | (out <= 0)] = 0.0
    return out.astype(np.float32)


def noisy_rgb(rgb: np.ndarray, model: DepthNoiseModel, rng: np.random.Generator) -> np.ndarray:
    """Read and shot noise on an 8-bit RGB image."""
    img = np.asarray(rgb, np.float32)
    sigma = np.sqrt(model.rgb_read_sigma ** 2 + model.rgb_shot_gain * img)
    return np.clip(np.round(img + sigma * rng.standard_normal(img.shape)), 0, 255).astype(np.uint8)


def apply_noise(frame: CameraFrame, level: str, seed: int, index: int = 0) -> CameraFrame:
    """``frame`` as the camera of noise level ``level`` would see it (a new frame; 'none' returns it)."""
    model = noise_model(level)
    if model is None:
        return frame
    rng = frame_rng(seed, frame.name, index)
    depth = noisy_depth(frame.depth, frame.K, model, rng)
    rgb = noisy_rgb(frame.rgb, model, rng)
    # every other field (the camera model, the robot's model depth: a render, not a reading) stays exact
    return replace(frame, rgb=rgb, depth=depth)


def noisy_observation(obs: Observation, level: str, seed: int, index: int = 0) -> Observation:
    """Every camera of ``obs`` through :func:`apply_noise` (``index`` tells repeated captures apart)."""
    noise_model(level)
    cameras = {name: apply_noise(f, level, seed, index) for name, f in obs.cameras.items()}
    return Observation(instruction=obs.instruction, cameras=cameras, time=obs.time, extra=dict(obs.extra))
