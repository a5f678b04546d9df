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
  yaw_scale: 0.4
  lateral_m_s: 0.3
  forward_mean: 0.3
  ou_theta: 0.5
  ou_sigma: 0.6
  avoid_clearance_m: 1.0
  avoid_escape_m_s: 0.3
  avoid_slide_m_s: 0.3
depth:
  layers: 18
  precision: fp32          # fp32 | bf16: autocast where the CPU has AVX512_BF16, else fp32 (docs, Performance)
  inference_graph: eager   # eager | frozen (BatchNorm folded, oneDNN-prepacked weights; fp32 CPU only): how
                           # rl_train, evaluate and depth_train eval run the network (docs/performance.md)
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
  select: {min_translation_m: 0.05, max_rotation_rad: 0.1}  # static and fast-turning snippets dropped
  warmup_trains_pose_net: true  # (read only with a pose warm start, which paper does not use)
  pretrain:
    iterations: 200000     # 200 epochs of 1000 iterations (SC-SfMLearner's schedule)
    learning_rate: 1.0e-4
    supervision: 0         # the paper's objective: no depth labels
    pose_warmup: 0         # and no pose labels
  finetune:
    iterations: 50000
    learning_rate: 1.0e-4
    supervision: 0
    pose_warmup: 0
rl:                        # rl_train (CURL-SAC + PER, REFERENCE.md); env 1 of the paper
  steps: 100000            # env 1: 100,000 steps (env 2: ~300,000 with replay 140,000)
  precision: bf16          # fp32 without AVX512_BF16; bf16: within the seeds' spread, 1.4x faster (docs, Performance)
  replay_capacity: 35000
  batch_size: 128          # CURL's code (the paper's table lists 512)
  init_random_steps: 1000
  updates_per_step: 1
  eval_every: 1000         # 10 deterministic episodes every 1000 steps (max return 10.0)
  eval_episodes: 10
  max_episode_steps: 1000
  checkpoint_every: 5000
  obs_size: 100            # 100 x 100 stacks, random 84 x 84 crops
  crop: 84
  discount: 0.99
  init_temperature: 0.1
  actor_lr: 1.0e-3
  critic_lr: 1.0e-3
  encoder_lr: 1.0e-3
  alpha_lr: 1.0e-4
  lr_final_fraction: 1.0   # constant learning rates (CURL's); below 1: a linear decay to that fraction
  policy_average_tau: 0    # the live actor acts in evaluations (CURL's); > 0: a Polyak average of it does (docs)
  critic_tau: 0.01
  encoder_tau: 0.05
  actor_update_every: 2
  target_update_every: 2
  curl_update_every: 1
  per: {alpha: 0.6, beta_start: 0.4, beta_end: 1.0, beta_samplings: 100000, epsilon: 1.0e-5}
evaluate:                  # evaluate run (DESIGN.md, evaluation)
  episodes: 1000           # the paper's tables
  precision: bf16          # fp32 without AVX512_BF16; bf16: within the seeds' spread, 1.4x faster (docs, Performance)
  max_episode_steps: 0     # 0: the world's limit (1000 steps)
  batch: 32                # env instances = fixed network batch
  overlap: false           # true: 2 x batch instances in two waves, one rendering while the other's networks run (docs)
  block_episodes: 50       # resumable block files
  frames_episodes: 3       # RGB + observation frames stored for the first 3 episodes
pipeline:                  # what workflow/Snakefile runs of this profile (no stage reads or records it)
  worlds: [stage1, stage2]  # the four methods on both worlds, three seeds
  # each seed's agents, plus depth_cuprl on ground-truth depth (the upper bound)
  methods: [depth_cuprl, curl_depth, curl_rgb, sac_cnn_prio]
  seeds: [1, 2, 3]         # training seeds (DCUPRL_SEEDS replaces them); the first also seeds the data
  pretrain: {worlds: "procedural:100:200", sequences: 400, length: 500}  # depth pretraining on procedural worlds
  heldout: {sequences: 50, length: 500}  # a held-out stage1 set for the depth metrics
  resources: paper         # each job's memory and time limits (workflow/Snakefile RESOURCES)
