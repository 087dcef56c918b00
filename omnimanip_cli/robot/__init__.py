"""The project's robot model (a Franka Panda from its published kinematics) and its TCP inverse kinematics.

Used by the simulator (to build the world) and by the pipeline (reachability in rrc and solve); it
knows nothing of tasks or ground truth.
"""
