"""Typed configuration of the perception stages (segment, mesh, canonicalize)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GeometricSegmentParams(_Section):
    voxel_size: float = Field(0.004, gt=0, description="fused-cloud voxel size, m")
    plane_distance: float = Field(0.006, gt=0, description="RANSAC inlier distance to the support plane, m")
    min_height: float = Field(0.008, ge=0, description="points lower than this above the plane are the table")
    cluster_eps: float = Field(0.012, gt=0, description="DBSCAN neighbourhood, m")
    min_points: int = Field(30, ge=1, description="clusters with fewer points are skipped and listed")


class GroundedSamParams(_Section):
    grounding_dino_path: str | None = Field(None, description="local folder of a GroundingDINO checkpoint "
                                            "(transformers format)")
    sam_path: str | None = Field(None, description="local folder of a SAM checkpoint (transformers format)")
    prompt: str = "object."
    box_threshold: float = 0.3
    text_threshold: float = 0.25


class SegmentConfig(_Section):
    backend: str = Field("geometric", description="geometric | oracle | grounded_sam")
    geometric: GeometricSegmentParams = GeometricSegmentParams()
    grounded_sam: GroundedSamParams = GroundedSamParams()


class CompletionMeshParams(_Section):
    symmetry_tolerance: float = Field(0.25, gt=0, description="max relative radius spread to call an object "
                                      "rotationally symmetric")


class GeneratorMeshParams(_Section):
    weights_path: str | None = Field(None, description="local folder of a TripoSR-style checkpoint")


class MeshConfig(_Section):
    backend: str = Field("completion", description="completion | oracle | triposr")
    completion: CompletionMeshParams = CompletionMeshParams()
    triposr: GeneratorMeshParams = GeneratorMeshParams()


class CanonicalizeConfig(_Section):
    backend: str = Field("geometric", description="geometric | oracle | genpose")
    genpose_weights_path: str | None = None
