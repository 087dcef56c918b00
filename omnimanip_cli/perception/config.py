"""Typed configuration of the perception stages (segment, mesh, canonicalize)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GeometricSegmentParams(_Section):
    voxel_size: float = Field(0.004, gt=0, description="fused-cloud voxel size, m")
    plane_distance: float = Field(0.006, gt=0, description="RANSAC inlier distance to the support plane, m")
    plane_iterations: int = Field(400, ge=10, description="RANSAC iterations of the plane fit")
    up_prior: list[float] | None = Field([0.0, 0.0, 1.0], description="expected world up; the support plane's "
                                         "normal must lie within up_tolerance_deg of it (null: largest plane)")
    up_tolerance_deg: float = Field(30.0, gt=0, le=90)
    min_height: float = Field(0.008, ge=0, description="points lower than this above the plane are the table")
    max_height: float = Field(0.6, gt=0, description="points higher than this above the plane are ignored")
    mask_min_height: float = Field(0.006, ge=0, description="pixels this high above the plane may join a "
                                   "mask (the foot of an object below min_height)")
    colour_min_height: float = Field(0.002, ge=0, description="readings between this height above the plane and "
                                     "mask_min_height may join an instance and its mask where their colour is "
                                     "unlike the table's and they lie on no far edge (a thin stem lying on the "
                                     "table stands within the depth noise of it); >= mask_min_height: off, m")
    table_colour_sigmas: float = Field(5.0, gt=0, description="a reading is table-coloured within this many robust "
                                       "deviations of the table's median chromaticity")
    table_colour_min: float = Field(0.02, ge=0, description="the least chromaticity distance that is unlike the "
                                    "table")
    colour_min_saturation: float = Field(0.03, ge=0, description="readings nearer grey than this chromaticity "
                                         "distance never join by colour (a shadow on the table, the shaded foot "
                                         "of a white object)")
    cluster_eps: float = Field(0.022, gt=0, description="clustering neighbourhood, m")
    merge_gap: float = Field(0.07, ge=0, description="clusters of one colour this close join when no camera saw "
                             "through the gap between them (one object seen in pieces); 0: never, m")
    merge_colour_gap: float = Field(0.06, ge=0, description="clusters of different colour (a laptop's dark screen "
                                    "and its white base seen apart from a level camera) this close join when the "
                                    "gap is hidden from every camera (at most merge_colour_free of its samples "
                                    "seen through) and their chroma differs by at most merge_colour_chroma; "
                                    "0: never, m")
    merge_colour_chroma: float = Field(0.22, ge=0, description="merge_colour_gap: the largest chroma step between "
                                       "the two (objects apart differed by 0.24 and more in development captures)")
    merge_colour_free: float = Field(0.08, ge=0, le=1, description="merge_colour_gap: the largest share of gap "
                                     "samples some camera saw through")
    merge_margin: float = Field(0.01, ge=0, description="a gap sample counts as seen through when a camera's "
                                "depth reading lies this far behind it, m")
    min_points: int = Field(30, ge=1, description="clusters with fewer points are skipped and listed")
    join_fragments: bool = Field(True, description="pieces smaller than min_points join into one cluster where "
                                 "readings under min_height coloured unlike the table link them and their colours "
                                 "agree (a pen lying on the table breaks where its readings dip into the noise)")
    join_collinear: bool = Field(True, description="a thin part lying on the table joins the part past its end "
                                 "where the two make one thin line and readings coloured unlike the table link "
                                 "them (a lying flower whose stem sank under min_height midway)")
    collinear_thin_width: float = Field(0.025, gt=0, description="join_collinear: the thin part's most width and "
                                        "height, m (a 1 cm stem seen under depth noise from the wrist camera "
                                        "measures up to 2.3 cm)")
    collinear_max_width: float = Field(0.05, gt=0, description="join_collinear: the two parts' most width together "
                                       "across their common axis, m")
    max_extent: float = Field(0.6, gt=0, description="clusters larger than this (robot arm, background) are "
                              "skipped, m")
    workspace_min: list[float] | None = Field(None, description="optional world-frame box the objects stand "
                                              "in, lower corner (null: no box; the support plane bounds them)")
    workspace_max: list[float] | None = Field(None, description="upper corner of that box")
    workspace_from_plane: bool = Field(True, description="objects stand on the support plane's region: what "
                                       "stands beyond its seen edge, and structures reaching from there across "
                                       "its border (walls, rims, a robot pedestal), are removed before clustering")
    border_margin: float = Field(0.01, ge=0, description="a footprint this far outside the support region "
                                 "is beyond it, m")
    border_band: float = Field(0.03, ge=0, description="a structure reaching beyond the region's edge is "
                               "removed this far inside its border too (a wall's inner face), m")
    absent_margin: float = Field(0.05, gt=0, description="the plane is seen absent at a place when a camera's "
                                 "reading lies this far behind it (a ray past the edge; depth noise is less), m")
    absent_reach: float = Field(0.08, gt=0, description="beyond the region means within this of a place "
                                "where a camera saw the plane absent (the table's edge seen), m")
    height_cap_margin: float = Field(0.02, ge=0, description="points this close below max_height mark a "
                                     "structure that rises above it (a robot's links): never an object, m")
    height_cap_band: float = Field(0.4, ge=0, description="points up to this far above max_height show what a "
                                   "cluster reaching the limit connects to (an arm's links above its gripper), m")
    exclude_robot: bool = Field(True, description="remove a robot in view: the parts of a cluster that reach the "
                                "height limit, float into the view from the image border or from beyond the "
                                "plane's edge, or rise out of view, with the small floating parts on them")
    robot_part_size: float = Field(0.12, gt=0, description="floating parts touching the robot no larger than "
                                   "this (fingers, pads) are the robot's; larger ones are objects it touches, m")
    keep_floating: bool = Field(True, description="keep a floating cluster that is no robot part (a held or "
                                "hanging object, a marker), flagged; False skips it")
    marker_size: float = Field(0.1, gt=0, description="a kept floating cluster no larger than this is flagged as "
                               "a marker or held object (no mesh); a larger one is an object, m")
    max_float_height: float = Field(0.03, gt=0, description="a cluster whose lowest point is higher than this "
                                    "above the plane does not stand on it (gripper, arm) and is skipped, m")
    hidden_support_max_free: float = Field(0.4, ge=0, le=1, description="a floating cluster stands on the "
                                           "plane after all when no more than this share of the space below it "
                                           "was seen through by a camera (its lower part hidden by its top)")
    attach_distance: float = Field(0.05, ge=0, description="a floating cluster this close to an object joins it "
                                   "(an open drawer seen apart from its cabinet), m")
    attach_beside: float = Field(0.03, ge=0, description="a floating cluster this close to the side of an object "
                                 "within its height and no larger than it joins it even where a camera saw "
                                 "through the gap (a drawer's handle standing off its front, an open drawer), m")
    drop_cut_by_border: bool = Field(False, description="skip clusters cut by the image border in every camera "
                                     "that sees them; False keeps them, flagged as partly out of view (the "
                                     "workspace box already keeps the robot base out)")
    split_stacked: bool = Field(True, description="split an object from the thin, wider, differently coloured "
                                "support it stands on (cup on a dish)")
    min_mask_pixels: int = Field(20, ge=1, description="an instance seen by fewer pixels in every camera is "
                                 "flagged")


class SelfFilterParams(_Section):
    enabled: bool = Field(True, description="remove the readings on the robot's own body where the "
                          "observation carries its model depth (robot_depth_<cam>.npz) before any backend")
    tolerance: float = Field(0.02, ge=0, description="a reading this close to the robot's model depth is the "
                             "robot, m (sensor noise and calibration error)")
    window_px: int = Field(2, ge=0, description="compare against the model's depths within this many pixels "
                           "(the silhouette's mixed readings)")


class GroundedSamParams(_Section):
    grounding_dino_path: str | None = Field(None, description="local folder of a GroundingDINO checkpoint "
                                            "(transformers format)")
    sam_path: str | None = Field(None, description="local folder of a SAM checkpoint (transformers format)")
    prompt: str = "object."
    box_threshold: float = 0.3
    text_threshold: float = 0.25
    device: str = Field("cpu", description="torch device of both models")


class SegmentConfig(_Section):
    backend: str = Field("geometric", description="geometric | oracle | grounded_sam")
    self_filter: SelfFilterParams = SelfFilterParams()
    geometric: GeometricSegmentParams = GeometricSegmentParams()
    grounded_sam: GroundedSamParams = GroundedSamParams()


class CompletionMeshParams(_Section):
    symmetry_tolerance: float = Field(0.08, gt=0, description="max relative radius deviation (80th percentile) "
                                      "to call an object rotationally symmetric about the up axis")
    voxel_size: float = Field(0.003, gt=0, description="voxel size of the volumetric surface, m")
    min_points: int = Field(50, ge=4, description="instances with fewer fused points get no mesh (flagged)")
    free_space_margin: float = Field(0.006, ge=0, description="a completed point this far in front of the "
                                     "observed depth contradicts the view and is dropped, m")
    sweep_missing_is_free: bool = Field(False, description="a rotational sweep's point where a camera has no "
                                        "depth reading counts as seen through (dropped); off: such a pixel tells "
                                        "nothing about the body's own surface (a stereo camera loses what it "
                                        "sees at grazing angles, e.g. a jar's side seen from above). Mirror "
                                        "copies and the support fill are always dropped there")
    smoothing: float = Field(0.8, ge=0, description="Gaussian smoothing of the occupancy, in voxels")
    support_gap: float = Field(0.03, ge=0, description="an instance whose lowest seen point is higher than this "
                               "above the support plane was seen without its foot (from above, or behind "
                               "another object): the unseen space under its body, down to the plane, is filled "
                               "where no camera saw through it and no other instance lies beneath, m")
    support_fill: bool = Field(True, description="fill under an instance seen without its foot (support_gap)")


class GeneratorMeshParams(_Section):
    weights_path: str | None = Field(None, description="local folder of a TripoSR-style checkpoint")
    device: str = "cpu"


class MeshConfig(_Section):
    backend: str = Field("completion", description="completion | oracle | triposr")
    completion: CompletionMeshParams = CompletionMeshParams()
    triposr: GeneratorMeshParams = GeneratorMeshParams()


class GeometricCanonicalParams(_Section):
    surface_samples: int = Field(4000, ge=100, description="mesh surface samples for axes and sign rules")
    rotational_tolerance: float = Field(0.07, gt=0, description="max relative radius deviation of a "
                                        "rotationally symmetric object")
    bilateral_tolerance: float = Field(0.02, gt=0, description="max extra mean distance of the mirrored "
                                       "surface (over sampling noise), relative to the object size")


class GenPoseParams(_Section):
    weights_path: str | None = Field(None, description="local folder of a GenPose++-style checkpoint")
    device: str = "cpu"


class CanonicalizeConfig(_Section):
    backend: str = Field("geometric", description="geometric | oracle | genpose")
    geometric: GeometricCanonicalParams = GeometricCanonicalParams()
    genpose: GenPoseParams = GenPoseParams()
