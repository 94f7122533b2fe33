# Ring-Office (designed from the paper: see lsp_aig_mj/worlds/ring.py).
name: ring
environment:
  name: ring
seeds:
  run: [0]
  train: [0, 200]
  eval: [10000, 10100]
planner:
  name: naive
  models:
    lsp: ../models/ring/lsp_gnn.pt
    voi: ../models/ring/voi.pt
  params:  # each planner takes those it declares; these are LSP-GNN's and LSP-AIG's
    max_frontiers: 8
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
controller:
  desired_speed_mps: 0.8
  goal_tolerance_m: 0.6
limits:
  max_sim_time_s: 2400  # Naive walks most of the ring and many rooms (experiments/ring_offices)
logging:
  enabled: true
  map_rate_hz: 1.0
render:
  enabled: false
  backend: egl
datagen:
  cue_first_prob: 0.5  # half the trials see the colour cue first: data where it matters
  # Half the trials are the naive planner's alone: it walks the cut half to the cut and
  # back, a state the switching robot never reaches (README, Results).
  naive_trial_prob: 0.5
  graph:
    subgoal_class_radius_cells: 12  # as jint: frontiers carry the nearest seen floor colour
  voi_maps: 80  # V_I data on the first 80 training maps
  voi_every: 5  # one label per 2 m step (replans are 0.4 m apart)
