"""Adapter: GroundingDINO boxes + SAM masks (Hugging Face ``transformers``) lifted into the scene.

The models run on the first camera (the third-person view); each mask is back-projected, its
points above the support plane become an instance, and every other camera is labelled by the same
nearest-point rule the geometric backend uses. Needs local checkpoints in transformers format:
``segment.grounded_sam.grounding_dino_path`` (e.g. IDEA-Research/grounding-dino-tiny) and
``segment.grounded_sam.sam_path`` (e.g. facebook/sam-vit-base); nothing is downloaded at run time.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.config import GeometricSegmentParams, GroundedSamParams
from omnimanip_cli.perception.errors import NothingOnPlaneError
from omnimanip_cli.perception.masks import label_image
from omnimanip_cli.perception.plane import fit_support_plane
from omnimanip_cli.perception.pointcloud import camera_cloud, fuse, voxel_downsample
from omnimanip_cli.perception.segmentation import SceneSegmentation, describe, instance_cloud

DOWNLOAD_HINT = ("download GroundingDINO (e.g. IDEA-Research/grounding-dino-tiny) and SAM (e.g. facebook/sam-vit-base) "
                 "in transformers format to local folders and set segment.grounded_sam.grounding_dino_path and "
                 "segment.grounded_sam.sam_path; `pip install omnimanip[models]` installs transformers")


def _require(params: GroundedSamParams) -> tuple[Path, Path]:
    from omnimanip_cli.errors import NotBuiltError

    for key, value in (("grounding_dino_path", params.grounding_dino_path), ("sam_path", params.sam_path)):
        if not value:
            raise NotBuiltError(f"segment: grounded_sam needs segment.grounded_sam.{key}: {DOWNLOAD_HINT}")
        if not (Path(value) / "config.json").is_file():
            raise NotBuiltError(f"segment: {value} (segment.grounded_sam.{key}) holds no transformers checkpoint "
                                f"(config.json missing): {DOWNLOAD_HINT}")
    try:
        import transformers  # noqa: F401
    except ImportError as e:
        raise NotBuiltError(f"segment: transformers is not installed: {DOWNLOAD_HINT}") from e
    return Path(params.grounding_dino_path), Path(params.sam_path)  # type: ignore[arg-type]


def load_models(params: GroundedSamParams) -> dict[str, Any]:
    """Processors and models from the local folders (local_files_only: never a download)."""
    from transformers import AutoModelForZeroShotObjectDetection, AutoProcessor, SamModel, SamProcessor

    dino_path, sam_path = _require(params)
    return {
        "dino_processor": AutoProcessor.from_pretrained(dino_path, local_files_only=True),
        "dino": AutoModelForZeroShotObjectDetection.from_pretrained(dino_path, local_files_only=True)
        .to(params.device).eval(),
        "sam_processor": SamProcessor.from_pretrained(sam_path, local_files_only=True),
        "sam": SamModel.from_pretrained(sam_path, local_files_only=True).to(params.device).eval(),
    }


def detect(models: dict[str, Any], rgb: np.ndarray, params: GroundedSamParams
           ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """(boxes xyxy (N, 4) in pixels, scores (N,), phrases) for the text prompt."""
    import torch
    from PIL import Image

    image = Image.fromarray(np.asarray(rgb, np.uint8))
    proc = models["dino_processor"]
    inputs = proc(images=image, text=prompt_text(params.prompt), return_tensors="pt").to(params.device)
    with torch.no_grad():
        outputs = models["dino"](**inputs)
    result = proc.post_process_grounded_object_detection(
        outputs, inputs["input_ids"], threshold=params.box_threshold, text_threshold=params.text_threshold,
        target_sizes=[image.size[::-1]])[0]
    labels = result["text_labels"] if "text_labels" in result else result.get("labels", [])
    h, w = np.asarray(rgb).shape[:2]
    boxes = result["boxes"].cpu().numpy().reshape(-1, 4).astype(np.float64)
    boxes[:, [0, 2]] = boxes[:, [0, 2]].clip(0, w - 1)  # queries near the border overhang it
    boxes[:, [1, 3]] = boxes[:, [1, 3]].clip(0, h - 1)
    return boxes, result["scores"].cpu().numpy().astype(np.float64), [clean_phrase(str(x)) for x in labels]


def clean_phrase(phrase: str) -> str:
    """The decoded tokens of a box without special tokens ([SEP], [CLS], ...) or the trailing period."""
    words = re.sub(r"\[[A-Z]+\]", " ", phrase).split()
    return " ".join(words).strip(" .")


def segment_boxes(models: dict[str, Any], rgb: np.ndarray, boxes: np.ndarray, params: GroundedSamParams) -> np.ndarray:
    """Boolean masks (N, H, W), SAM's best-scoring mask per box."""
    import torch
    from PIL import Image

    if len(boxes) == 0:
        return np.zeros((0,) + rgb.shape[:2], bool)
    image = Image.fromarray(np.asarray(rgb, np.uint8))
    proc = models["sam_processor"]
    inputs = proc(image, input_boxes=[boxes.tolist()], return_tensors="pt").to(params.device)
    with torch.no_grad():
        outputs = models["sam"](**inputs)
    masks = proc.image_processor.post_process_masks(outputs.pred_masks.cpu(), inputs["original_sizes"].cpu(),
                                                    inputs["reshaped_input_sizes"].cpu())[0]
    best = outputs.iou_scores.cpu()[0].argmax(dim=-1)
    return np.stack([masks[i, int(best[i])].numpy().astype(bool) for i in range(len(boxes))])


def prompt_text(prompt: str) -> str:
    """GroundingDINO wants lower case phrases each ending with a period."""
    phrases = [p.strip().lower() for p in prompt.replace(",", ".").split(".") if p.strip()]
    return " ".join(f"{p}." for p in phrases) or "object."


def dedupe(masks: np.ndarray, scores: np.ndarray, max_overlap: float = 0.7) -> list[int]:
    """Indices of masks kept after dropping any that mostly repeats a higher-scoring one."""
    kept: list[int] = []
    for i in np.argsort(-scores):
        m = masks[i]
        if m.sum() == 0:
            continue
        if all((m & masks[j]).sum() / max(1, min(m.sum(), masks[j].sum())) < max_overlap for j in kept):
            kept.append(int(i))
    return kept


def lift_masks(frames: Sequence[CameraFrame], masks: np.ndarray, phrases: list[str], geo: GeometricSegmentParams
               ) -> SceneSegmentation:
    """Instances from masks of ``frames[0]``: their points above the plane, labelled in every camera."""
    fused = fuse(frames)
    ds = voxel_downsample(fused.points, geo.voxel_size)
    plane = fit_support_plane(fused.points[ds], distance=geo.plane_distance, iterations=geo.plane_iterations,
                              up_prior=None if geo.up_prior is None else np.asarray(geo.up_prior),
                              up_tolerance_deg=geo.up_tolerance_deg)
    first = camera_cloud(frames[0])
    pts, ids, names, skipped = [], [], {}, []
    for k, m in enumerate(masks):
        hit = m.reshape(-1)[first.pixels]
        p = first.points[hit]
        p = p[plane.height(p) > geo.mask_min_height]
        if len(p) < geo.min_points:
            skipped.append(f"mask {k} ({phrases[k]}): {len(p)} points above the plane")
            continue
        iid = len(names) + 1
        names[iid] = phrases[k] or None
        pts.append(p)
        ids.append(np.full(len(p), iid, np.int32))
    if not pts:
        raise NothingOnPlaneError("grounded_sam found no object standing on the support plane"
                                  + (f" ({'; '.join(skipped)})" if skipped else ""))
    points, point_ids = np.concatenate(pts), np.concatenate(ids)
    labels = {f.name: label_image(camera_cloud(f), (f.height, f.width), plane, points, point_ids,
                                  eps=max(1.5 * geo.voxel_size, 0.006), min_height=geo.mask_min_height) for f in frames}
    instances = []
    for iid, name in names.items():
        p, c, v = instance_cloud(fused, frames, labels, iid)
        pixels = {cam: int((lab == iid).sum()) for cam, lab in labels.items()}
        instances.append(describe(iid, p, c, v, plane, pixels, geo.voxel_size, label=name, frames=frames))
    return SceneSegmentation(plane=plane, instances=instances, labels=labels, skipped=skipped)


def grounded_sam_segmentation(frames: Sequence[CameraFrame], params: GroundedSamParams,
                              geo: GeometricSegmentParams) -> SceneSegmentation:
    models = load_models(params)
    boxes, scores, phrases = detect(models, frames[0].rgb, params)
    masks = segment_boxes(models, frames[0].rgb, boxes, params)
    keep = dedupe(masks, scores)
    return lift_masks(frames, masks[keep], [phrases[i] for i in keep], geo)
