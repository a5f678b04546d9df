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
depth:
  layers: 18
  width: 160
  height: 128
  batch_size: 4
  stride: 4
  scales: 1
  val_fraction: 0.1
  checkpoint_every: 1000
  log_every: 50
  augment: true
  scale: gt_median
  pretrain:
    iterations: 200000     # 200 epochs of 1000 iterations (SC-SfMLearner's schedule)
    learning_rate: 1.0e-4
  finetune:
    iterations: 50000
    learning_rate: 1.0e-4
