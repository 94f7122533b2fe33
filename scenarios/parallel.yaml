# Parallel-Hallway with a map room (REFERENCE: 200 x 210 cells, 3 hallways).
name: parallel
environment:
  name: parallel
seeds:
  run: [0]
  train: [0, 500]
  eval: [10000, 10250]
planner:
  name: lsp_aig  # the main job: LSP-AIG (needs both models below; README, Results)
  models:
    lsp: models/parallel/lsp_gnn.pt
    voi: models/parallel/voi.pt
robot:
  radius_m: 0.22
  wheel_base_m: 0.34
  wheel_radius_m: 0.06
  max_speed_mps: 1.0
  max_omega_radps: 2.0
lidar:
  num_beams: 360
  fov_deg: 360
  range_m: 12.0
  floor_rings: 12
  floor_beams: 120
rates:
  physics_dt_s: 0.002
  control_hz: 20
  lidar_hz: 10
  replan_hz: 2
planning:
  inflation_m: 0.75
  min_frontier_size_m: 0.8
  max_frontiers: 8
  # Keep the last frontier until another's expected cost Q is 10 m better: the
  # network's Q of the two hallway directions swings by tens of metres between
  # replans, and with no margin the robot walked back and forth (README, Results).
  switch_margin_m: 10
controller:
  desired_speed_mps: 0.8
  goal_tolerance_m: 0.6
limits:
  max_sim_time_s: 1200
logging:
  enabled: true
  map_rate_hz: 1.0
render:
  enabled: false
  backend: egl
datagen:
  voi_maps: 200  # V_I data on the first 200 training maps (on 60 the net was no better than the mean)
  voi_every: 5  # one label per 2 m step, as ring
