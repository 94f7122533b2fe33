# Parallel-Hallway with the lab's view blocks (block_margin_cells: 7, as
# scenarios/parallel_blocked.yaml); start at column <= 50 in the top (map room's)
# hallway half the time, else in another; goal at column >= 140 in a hallway other
# than the start's (start: any_hallway). An experiment
# (experiments/parallel_balance/README.md); its models are trained on this world.
name: parallel_any_hallway
environment:
  name: parallel
  params:
    block_margin_cells: 7
    start: any_hallway
seeds:
  run: [0]
  train: [0, 500]
  eval: [10000, 10250]
planner:
  name: lsp_aig  # needs both models below
  models:
    # Networks on goal-offset graphs, trained on this world
    # (experiments/parallel_balance/train_{lsp,voi}.yaml).
    lsp: experiments/parallel_balance/models/lsp_gnn.pt
    voi: experiments/parallel_balance/models/voi.pt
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
  # replans, and with no margin the robot walks back and forth (README, Results).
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
  voi_maps: 120  # V_I data on the first 120 training maps (as experiments/parallel_balance/models/voi.pt)
  voi_every: 5  # one label per 2 m step, as ring
  graph:
    # Each node's (dx, dy) from the goal: which side of the goal's row a room
    # lies on (below the bottom hallway: always a dead end). The paper's 7
    # features without it: --set datagen.graph.goal_offset_features=false.
    goal_offset_features: true
