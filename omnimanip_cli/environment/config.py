"""Typed configuration of the execute stage (the environment it runs in, closed-loop execution).

Sub-sections: ``tracking`` (the 6D pose tracker), ``sim`` (the simulated backend and its evaluation
devices, off by default).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class TrackingConfig(_Section):
    rate_hz: float = Field(5.0, gt=0, description="tracker updates per second of environment time (each one "
                           "observes every camera)")
    max_width: int = Field(320, ge=32, description="depth images are subsampled to at most this width")
    object_pixels: int | None = Field(2000, ge=100, description="a camera in which the smallest tracked object's "
                                      "box spans more pixels than this reads every n-th pixel of each row and "
                                      "column, n bringing that box down to about this many (a cabinet filling the "
                                      "view); null: every pixel up to max_width")
    voxel: float = Field(0.004, gt=0, description="voxel size of the observed cloud, m")
    model_points: int = Field(1500, ge=50, description="surface samples of each object's mesh (at least)")
    model_spacing: float | None = Field(0.005, gt=0, description="more samples on a large mesh, to keep them about "
                                        "this far apart, m (null: model_points on every mesh)")
    crop_margin: float = Field(0.03, ge=0, description="observed points this far outside an object's predicted "
                               "box are ignored, m")
    correspondence: list[float] = Field([0.02, 0.01, 0.006], min_length=1, description="ICP passes: the "
                                        "largest point-to-plane correspondence distance of each, m")
    iterations: int = Field(12, ge=1, description="ICP iterations per pass")
    recrops: int = Field(3, ge=0, description="crop again around the new estimate this often while it moves")
    min_points: int = Field(25, ge=3, description="fewer observed points than this: the object is not seen")
    max_points: int = Field(600, ge=10, description="at most this many observed points per object and update "
                            "(an even random subset after the voxel grid): ICP's cost stays bounded for a large object")
    min_fitness: float = Field(0.3, ge=0, le=1, description="share of cropped points within the finest "
                               "correspondence distance below which the object is lost (recovery search)")
    min_visible: float = Field(0.4, ge=0, le=1, description="a resting object fitted with fewer inliers than "
                               "this share of its first fit's is hidden: not seen")
    recover_radius: float = Field(0.12, ge=0, description="a lost object (not one in the hand) is searched for "
                                  "this far around its last pose, m (0: no search)")
    recover_clusters: int = Field(3, ge=1, description="the best places found there each seed one fit")
    plane_margin: float = Field(0.004, ge=0, description="points this close to the support plane are the "
                                "table, m")
    smoothing: float = Field(0.5, gt=0, le=1, description="weight of a new measurement that moved less than the "
                             "re-target thresholds (sensor noise); a larger move is taken as it is")


class DisplaceDevice(_Section):
    """Evaluation device: teleport one object horizontally (the target moves under the robot)."""

    enabled: bool = False
    object: str | None = Field(None, description="simulator object name; null: the passive object of the "
                               "stage it fires at (from the task's expected stages)")
    distance: float = Field(0.05, ge=0, description="m")
    direction_deg: float | None = Field(None, description="world azimuth of the push; null: drawn from the "
                                        "scene seed")
    at_time: float | None = Field(None, ge=0, description="fire at this environment time (s)")
    at_stage: int | None = Field(-1, description="fire when this stage starts (-1: the last stage), after "
                                 "after_seconds; used when at_time is null")
    after_seconds: float = Field(0.5, ge=0)


class SlipDevice(_Section):
    """Evaluation device: the held object's friction drops for a while, so it slips in (or out of) the hand."""

    enabled: bool = False
    at_time: float | None = Field(None, ge=0)
    at_stage: int | None = Field(-1, description="fire when this stage starts (-1: the last stage)")
    after_seconds: float = Field(0.5, ge=0)
    friction_scale: float = Field(0.001, gt=0, le=1, description="factor on the held object's friction")
    seconds: float = Field(1.0, gt=0, description="how long the friction stays low")


class SimExecuteConfig(_Section):
    image_size: list[int] | None = Field(None, min_length=2, max_length=2, description="WIDTH, HEIGHT of "
                                         "the rebuilt scene's cameras; null: the capture's")
    depth_noise: str | None = Field(None, description="sensor noise of every observation during the episode: "
                                    "none | realsense | heavy; null: the capture's (RUN/sim/scene.json)")
    displace: DisplaceDevice = DisplaceDevice()
    slip: SlipDevice = SlipDevice()


class ExecuteConfig(_Section):
    backend: str = Field("sim", description="sim (rebuild RUN/sim/scene.json in MuJoCo) | python (an Environment "
                         "handed in through omnimanip_cli.execute(run_dir, env))")
    closed_loop: bool = Field(True, description="track object poses, re-target and re-plan; false: follow the "
                              "first plan unchanged (open loop)")
    max_replans: int = Field(2, ge=0, description="re-perceive and re-plan a failed stage at most this often")
    control_dt: float = Field(0.02, gt=0, description="seconds between pose commands (waypoints are "
                              "interpolated in between)")
    max_speed: float = Field(0.3, gt=0, description="TCP speed limit, m/s (slower than planned if needed)")
    max_turn_speed: float = Field(1.5, gt=0, description="TCP rotation speed limit, rad/s")
    gripper_seconds: float = Field(0.5, gt=0, description="a full-stroke gripper change is ramped over this")
    gripper_hold: float = Field(0.4, ge=0, description="wait after a gripper change")
    empty_opening: float = Field(0.025, ge=0, le=1, description="a closed gripper this far open or less holds "
                                 "nothing (0..1 of the stroke)")
    retreat: float = Field(0.10, ge=0, description="before re-perceiving, open and rise this far, m")
    settle_seconds: float = Field(0.5, ge=0, description="wait after the last waypoint before judging")
    resolve_translation: float = Field(0.02, gt=0, description="a tracked pose this far from the one the plan "
                                       "assumed, in two updates in a row, re-targets the remaining waypoints, m")
    resolve_rotation_deg: float = Field(15.0, gt=0, description="the same for rotation, degrees (with "
                                        "retarget_rotation)")
    retarget_rotation: bool = Field(False, description="re-target on tracked rotations too; off: positions only "
                                    "(under realsense noise a small object's tracked yaw was off by 20-50 degrees: "
                                    "fit_lid, seed 10001)")
    retarget_visibility: float = Field(0.7, ge=0, le=1, description="only a passive object seen with at least "
                                       "this share of the inliers of its first fit re-targets, both counted per "
                                       "point its mesh could give in the views of the time (a partly hidden one "
                                       "slides along what is left of it)")
    retarget_fitness: float = Field(0.8, ge=0, le=1, description="only a fit whose fitness is at least this share "
                                    "of the object's median fitness at rest re-targets (over the last 20 "
                                    "updates that found it where it was; none before three): a pen holder "
                                    "at 0.75-0.85 slid 2 cm under the hand carrying the pen at 0.47-0.65, the "
                                    "hand's points in its crop, and re-targeted the insertion there (insert_pen "
                                    "10360)")
    retarget_gain: float = Field(0.05, ge=0, le=1, description="only a fit that explains the points it took "
                                 "better by this much (fitness) than the pose the plan assumed does re-target: "
                                 "a cabinet's fit slid up to 4.4 cm along its front, nothing having moved, fitting "
                                 "the points it took at 0.56-0.77 where the unmoved pose fitted them at 0.77-0.85 "
                                 "(close_drawer 10364, 10370); a holder pushed 5 cm, 0.62-0.71 against "
                                 "0.01-0.04 (insert_pen 10341, 10345)")
    correction_speed: float = Field(0.15, gt=0, description="a re-target is blended in at this speed, m/s")
    in_hand_max_shift: float = Field(0.04, gt=0, description="a held object tracked with the point the pads "
                                     "gripped farther than this from them is a tracking error, not a slip (a slip "
                                     "that far drops it), m")
    in_hand_max_swing_deg: float = Field(60.0, gt=0, description="the same for its rotation about the fingers' "
                                         "closing axis, degrees (a teapot held by its handle swung 30-48 degrees "
                                         "about it under its own weight)")
    in_hand_max_turn_deg: float = Field(30.0, gt=0, description="the same for the rest of its rotation, degrees")
    in_hand_min_gain: float | None = Field(0.15, ge=0, le=1, description="a held object whose mesh ICP pins "
                                           "down poorly (in_hand_gate_conditioning) takes its tracked pose in the "
                                           "hand only when it fits this much better (share of points within the "
                                           "finest correspondence distance) than the prediction; null: off. A "
                                           "stem's in-hand pose drifted 2.5-6 cm along and about its axis while "
                                           "the hand turned it (insert_flower 10090, 10097, 10099: the gate fixed "
                                           "all three in replays)")
    in_hand_gate_conditioning: float = Field(0.08, ge=0, le=1, description="the gate applies to held objects whose "
                                             "ICP conditioning (perception.tracking.icp_conditioning) is below "
                                             "this: a flower's 0.008-0.016, not a teapot's 0.21 (whose real swing "
                                             "in the hand the gate left uncorrected: pour_tea 10107)")
    frame_interval: float = Field(0.5, gt=0, description="camera images are kept in log.npz this often (s)")
    tracking: TrackingConfig = TrackingConfig()
    sim: SimExecuteConfig = SimExecuteConfig()

    @model_validator(mode="after")
    def _correspondence_decreasing(self) -> ExecuteConfig:
        c = self.tracking.correspondence
        if any(b > a for a, b in zip(c, c[1:])) or min(c) <= 0:
            raise ValueError("tracking.correspondence must be positive and not increasing")
        return self
