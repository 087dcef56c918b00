"""Typed configuration of the solve stage (grasps, pose optimisation, trajectory)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GraspParams(_Section):
    samples: int = Field(400, ge=10, description="surface points drawn as first contacts (plus the mesh vertices "
                         "nearest the stage's grasp point)")
    friction: float = Field(0.6, gt=0, description="friction coefficient of the friction cone (pads 1.5 in the sim; "
                            "a conservative value for perceived normals)")
    min_width: float = Field(0.004, ge=0, description="narrowest grasp, m")
    finger_clearance: float = Field(0.012, ge=0, description="opening beyond the grasp width on each side while "
                                    "the fingers come in, m")
    approach_tilts_deg: list[float] = Field([0.0, 30.0, -30.0, 50.0, -50.0, 90.0, -90.0], description="approach "
                                            "directions tried per antipodal pair: tilts about the closing axis from "
                                            "the most downward approach (0 = from above, +-90 = from the side)")
    heat_sigma: float = Field(0.02, gt=0, description="spread of the interaction-point heatmap, m")
    pre_grasp: float = Field(0.08, gt=0, description="back-off along the approach axis before the grasp, m")
    lift: float = Field(0.10, ge=0, description="lift after the grasp (none before an articulated motion), m")
    max_ik_checks: int = Field(40, ge=1, description="best-scored candidates checked for IK reachability")
    next_stage_retries: int = Field(3, ge=0, description="further reachable grasps tried, in rank order, when the "
                                    "object stage after the grasp cannot be planned with the chosen one")
    min_clearance: float = Field(0.001, ge=0, description="the open gripper may come no closer than this to the "
                                 "table and other objects, m")
    max_self_penetration: float = Field(0.003, ge=0, description="how deep the open fingers may cut the grasped "
                                        "object's perceived surface, m (perception noise)")
    observed_extra_opening: float = Field(0.01, ge=0, description="further opening on each side for grasps "
                                          "measured on the observed points, where the open hand clears: the "
                                          "cameras may have seen one side of the part, whose far side then runs "
                                          "past the measured width, m")
    observed_step_deg: float = Field(15.0, gt=0, description="closing directions about the approach tried for "
                                     "grasps measured on the observed points, deg")
    max_skew_deg: float = Field(5.0, gt=0, le=90, description="on a thin, long part at the grasp point (a stem, a "
                                "pen) a closing line this close to square across it scores the square term: the "
                                "part turns square between the pads, out of the planned pose, deg")
    weights: dict[str, float] = Field({"heat": 1.0, "approach": 0.5, "clearance": 0.3, "antipodal": 0.3,
                                       "square": 3.0},
                                      description="score = sum of weight * term (each term 0..1)")


class OptimizerParams(_Section):
    method: Literal["lm", "adam"] = Field("lm", description="torch solver: lm (Levenberg-Marquardt on the loss's "
                                          "residuals, tangent-space updates) | adam (first-order on t and the "
                                          "continuous 6D rotation)")
    cold_starts: int = Field(12, ge=1, description="starts of a cold solve (the current orientation turned about "
                             "the passive direction and world up)")
    cold_iterations: int = Field(60, ge=1, description="LM iterations of a cold solve")
    warm_iterations: int = Field(20, ge=1, description="LM iterations of a warm re-solve")
    adam_iterations: int = Field(300, ge=1, description="Adam iterations (cold and warm)")
    lr: float = Field(0.02, gt=0, description="Adam step size (metres and 6D rotation units)")
    stop_gradient: float = Field(1e-5, gt=0, description="Adam stops when the largest step falls below this")
    stop_gain: float = Field(5e-3, gt=0, description="LM stops a start when its cost falls by less than this "
                             "fraction in an accepted step (what is left is L_path's last millimetres)")
    w_constraint: float = Field(1.0, gt=0, description="weight of L_C (terms are squared errors over tolerances)")
    w_collision: float = Field(2000.0, ge=0, description="weight of L_collision (sum of squared depths, m^2)")
    w_translation: float = Field(0.5, ge=0, description="lambda1 of L_path (m^-2)")
    w_rotation: float = Field(0.05, ge=0, description="lambda2 of L_path (per unit of 3 - trace(R0^T R))")
    collision_tolerance: float = Field(0.004, ge=0, description="deepest point inside d_min accepted, m")
    object_points: int = Field(120, ge=8, description="surface points of the held object in L_collision")
    gripper_points: int = Field(100, ge=8, description="points on the gripper in L_collision")
    obstacle_reach: float = Field(0.05, ge=0, description="objects farther than the held object's and the hand's "
                                  "reach plus this from the goal point are left out of L_collision, m")


class BaselineParams(_Section):
    maxiter: int = Field(200, ge=1, description="SLSQP iterations")
    annealing_maxiter: int = Field(200, ge=1, description="dual_annealing global iterations")
    annealing_maxfun: int = Field(5000, ge=10, description="dual_annealing's budget of objective evaluations "
                                  "(ReKep samples 5000)")
    seed: int = Field(0, description="dual_annealing seed")


class SDFParams(_Section):
    voxel: float = Field(0.008, gt=0, description="grid spacing of an object's signed distance field, m (6 mm "
                         "took twice as long to build on a 90k-face cabinet)")
    padding: float = Field(0.03, gt=0, description="grid margin around the mesh, m")
    max_cells: int = Field(64, ge=8, description="most cells along one axis (coarser voxels for large objects)")


class MotionParams(_Section):
    transit_speed: float = Field(0.25, gt=0, description="free-space TCP speed, m/s")
    approach_speed: float = Field(0.10, gt=0, description="pre-grasp to grasp, pre-target to target, m/s")
    lift_speed: float = Field(0.12, gt=0, description="lifts and carries with an object, m/s")
    contact_speed: float = Field(0.06, gt=0, description="articulated motions and final descents, m/s")
    press_speed: float = Field(0.03, gt=0, description="pressing a button, m/s")
    turn_speed: float = Field(0.8, gt=0, description="TCP rotation speed, rad/s")
    close_seconds: float = Field(0.6, gt=0, description="ramp of the gripper from open to closed")
    close_hold: float = Field(0.4, ge=0, description="wait after closing")
    open_seconds: float = Field(0.5, gt=0, description="releasing")
    settle: float = Field(0.15, ge=0, description="pause at the end of each stop-to-stop move")
    carry_clearance: float = Field(0.08, ge=0, description="carry height above the tallest obstacle, m")
    pre_target: float = Field(0.08, gt=0, description="pre-target above a place/fit/insert target, m")
    pre_contact: float = Field(0.03, gt=0, description="back-off before pushing or pressing, m")
    retreat: float = Field(0.08, gt=0, description="retreat along -approach and up after a release, m")
    insert_floor_gap: float | None = Field(0.025, ge=0, description="after an insert's target the held object goes "
                                           "on down until its lowest point is this far above its container's "
                                           "lowest perceived point, as far as the hand stays insert_hand_clearance "
                                           "clear of the scene, then is released (a flower let go at the rim fell "
                                           "8-10 cm, caught its head on the opening pads and left with the hand); "
                                           "null: release at the solved target, m")
    insert_hand_clearance: float = Field(0.01, ge=0, description="the least distance of the hand from the other "
                                         "objects on that deeper descent, m")
    pour_hold: float = Field(3.5, ge=0, description="hold at the pour tilt, s")
    pour_tilt_step_deg: float = Field(3.0, gt=0, description="orientation step of the pour's tilt path")
    pour_lead: float = Field(0.01, ge=0, description="the pour's active point (a spout's mouth) is held this far "
                             "back from its target against the pour's horizontal direction, m: what leaves a tilted "
                             "mouth moves forward as it falls (the simulated oracle aims 1.2 cm back)")
    strike_depth: float = Field(0.008, ge=0, description="how far a hammer strike goes past the target, m")
    hammer_hold: float = Field(0.3, ge=0, description="the strike stays pressed this long, s (the task is "
                               "judged with the head on the button)")
    arc_step_deg: float = Field(3.0, gt=0, description="waypoint spacing along a hinge arc or a turn")
    line_step: float = Field(0.01, gt=0, description="waypoint spacing along a line motion, m")
    hold: float = Field(0.3, ge=0, description="wait at the end of a lift or a press, s")


class TrajectoryParams(_Section):
    dt: float = Field(0.02, gt=0, description="waypoint spacing in time, s")
    smoothing: bool = Field(True, description="QP-smooth free-space positions (cvxpy + Clarabel)")
    free_tolerance: float = Field(0.03, ge=0, description="how far smoothing may move a free-space waypoint, m")
    contact_tolerance: float = Field(0.0, ge=0, description="... a waypoint in contact (descents, motions), m")
    keepout: float = Field(0.04, ge=0, description="keep-out distance of the TCP from obstacles (linearised "
                           "half-spaces; never more than the unsmoothed path keeps), m")
    resample: float = Field(0.01, gt=0, description="spacing of the smoothed path's points, m")
    workspace_min: list[float] = Field([0.05, -0.7, 0.0], min_length=3, max_length=3,
                                       description="TCP bounds (world, m); z is added to the table height")
    workspace_max: list[float] = Field([0.9, 0.7, 0.8], min_length=3, max_length=3)
    max_joint_speed: float = Field(1.5, gt=0, description="joint speed the timing allows (rad/s); waypoints are "
                                   "inserted where the IK path would be faster (the arm lagged 9 cm behind a pour "
                                   "tilt timed by TCP speeds alone)")
    max_joint_jump: float = Field(0.15, gt=0, description="a joint change this large between inserted waypoints "
                                  "is an IK branch flip: the trajectory is unreachable (rad)")
    posture_fallbacks: list[float] = Field([3e-3], description="when IK cannot follow the trajectory, it is "
                                           "followed again from the start with these posture costs in turn (a "
                                           "stronger pull to the home posture keeps the redundant joints from "
                                           "drifting into a limit on the way; 1e-4 is the default IK's)")


class SolveConfig(_Section):
    backend: str = Field("antipodal", description="grasp source: antipodal (sampled on the perceived mesh) | "
                         "oracle (the simulator's part frames; reads RUN/sim/)")
    optimizer: Literal["torch", "slsqp", "dual_annealing"] = Field(
        "torch", description="end-effector pose optimiser; slsqp and dual_annealing are the ReKep-style baseline")
    collision_margin: float = Field(0.01, ge=0, description="d_min of L_collision, m")
    passive_margin: float = Field(0.0, ge=0, description="d_min against the stage's passive object (the held "
                                  "object comes to rest on or in it), m")
    warm_start: bool = Field(True, description="start from rrc's T_world_active when it has one")
    grasp: GraspParams = GraspParams()
    optimize: OptimizerParams = OptimizerParams()
    baseline: BaselineParams = BaselineParams()
    sdf: SDFParams = SDFParams()
    motion: MotionParams = MotionParams()
    trajectory: TrajectoryParams = TrajectoryParams()
