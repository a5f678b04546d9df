# paper: the paper's scale (replay sizes, step counts, 1000 evaluation episodes, 3 training seeds; later
# stages add their sections). Days on 2 CPU cores; hours on a GPU.
profile: paper
threads: 0
collect:
  sequences: 400
  length: 500
  block_sequences: 16
  deflate_level: 1
  speed_scale: 3.0
  yaw_scale: 2.0
  lateral_m_s: 0.15
  forward_mean: 0.3
  ou_theta: 0.5
  ou_sigma: 0.6
  avoid_clearance_m: 1.3
