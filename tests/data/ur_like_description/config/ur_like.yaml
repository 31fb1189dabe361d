# The panel task on ur_like (see docs/reference/arm.md, "Another arm"): the model and
# its package, its frames, where it stands, and differential IK. Paths are
# relative to the folder roledrake runs in (here the repository root).
task: !ArmTaskConfig
  arm_model: tests/data/ur_like_description/urdf/ur_like.urdf
  model_packages: [tests/data/ur_like_description]
  base_frame: base_link
  flange_frame: tool0
  base_pose: [0.6, -0.35, 0.0, 0.0, 0.0, 0.0]
  ik: differential
