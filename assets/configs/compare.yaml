# compare: the paper's comparison at a reduced but learning scale: the four methods and Depth-CUPRL on
# ground-truth depth (the upper bound), on stage1 over five training seeds and on stage2 over three. The data,
# depth network, agents, task and budget are quick's, the same for every method; each agent is tested on
# 100 episodes. Under 6 hours on a 2-core machine with two one-thread agents side by side, in four parts each
# under 2.5 hours (DCUPRL_PART=N tools/pipeline.sh compare; docs/workflow.md; each part's time in the Runs table
# of docs/results/compare/report/summary.md). Counts and sizes
# are reduced from the paper's, and the report's header says which.
profile: compare
threads: 0                 # thread budget of each process (0: all cores)
collect:
  sequences: 64            # finetune data on the navigation world (as quick since 2026-12-22)
  length: 200              # frames per sequence at most (a crash ends one earlier)
  block_sequences: 16      # sequences per resumable block file
  deflate_level: 1         # HDF5 deflate (0..9); 1 is fast and about 5x smaller than raw
  speed_scale: 3.0         # random flight up to 3 x 0.22 m/s: enough parallax for self-supervised depth
  yaw_scale: 0.4           # yaw rate up to 0.4 x 0.25 rad/s: rotation flow below the parallax (docs, collect)
  lateral_m_s: 0.3         # sideways speed up to this
  forward_mean: 0.3        # OU mean of the normalised forward command
  ou_theta: 0.5            # 1/s, mean reversion of the OU process
  ou_sigma: 0.6            # per sqrt(s)
  avoid_clearance_m: 1.0   # brake and slide along the obstacle below this clearance (0: pure random flight)
  avoid_escape_m_s: 0.3    # the reflex's speed away from the obstacle at the crash clearance
  avoid_slide_m_s: 0.3     # and along it, at least (sideways motion: parallax)
depth:                     # depth_train (SC-SfMLearner, REFERENCE.md)
  layers: 18               # ResNet18 encoder (50 for ResNet50)
  precision: fp32          # fp32 | bf16: autocast where the CPU has AVX512_BF16, else fp32 (docs, Performance)
  inference_graph: eager   # eager | frozen (BatchNorm folded, oneDNN-prepacked weights; fp32 CPU only): how
                           # rl_train, evaluate and depth_train eval run the network (docs/performance.md)
  width: 96                # network input: the 160 x 128 frames resized (docs, depth_train): learns within
  height: 64               # a few hundred iterations where 160 x 128 does not, and 2.6 x faster (docs)
  batch_size: 4
  stride: 4                # snippets (t-4, t, t+4): usable parallax
  scales: 1                # loss at full resolution only, like the released scripts
  val_fraction: 0.1        # sequences held out of training
  checkpoint_every: 250
  log_every: 10
  augment: true            # flip + scale-crop, intrinsics adjusted
  scale: gt_median         # finetune's metric scale: gt_median | none | fixed
  select:                  # snippet selection by the stored poses (0: off)
    min_translation_m: 0.05  # both pairs translate at least this (a static-frame filter)
    max_rotation_rad: 0.1    # and rotate at most this
  pose_warmup_translation_scale: 0.2  # as quick: 5 m units, so that the network can say depths down to 0.45 m
  warmup_trains_pose_net: false  # the warm start runs throughout: PoseNet's poses are never used, so it is not
                           # run (1.7 x faster iterations, the same depth network bit for bit; docs, depth_train)
  pretrain:
    iterations: 300        # quick: far below the paper's scale (200,000)
    learning_rate: 3.0e-4  # paper 1e-4: at 1e-4 the depth learns too little in quick's iterations (docs)
    supervision: 0         # no depth labels (the paper's objective)
    pose_warmup: 300       # throughout: the true poses drive the warp (docs, depth_train; handed to PoseNet
                           # after 150, the depth fell back to the constant's level)
  finetune:
    iterations: 4000       # on stage1, what the agent flies (as quick since 2026-12-22; docs, "The quick pipeline")
    learning_rate: 3.0e-4
    supervision: 0
    pose_warmup: 4000      # throughout: PoseNet's own poses do not hold the depth yet at this budget
rl:                        # rl_train (CURL-SAC + PER, REFERENCE.md); reduced, same algorithm; quick's agent
  steps: 12000             # agent decisions (x action_repeat = 48,000 control periods; paper 100,000 periods)
  precision: fp32          # as quick (a bf16 agent was 1.08x faster and learned less: docs/experiments.md)
  action_repeat: 4         # each action held for 4 x 0.2 s (CURL's action repeat; paper 1): a crash is 4 x fewer
                           # decisions from the turn that avoids it (docs, rl_train: 0/10 -> 7/10 in 5,000)
  replay_capacity: 12000   # paper: 35,000 (all of this run's decisions)
  batch_size: 128          # the paper code's
  init_random_steps: 500   # CURL: 1000
  updates_per_step: 1
  eval_every: 1000         # deterministic episodes on validation seeds (never evaluate's test seeds)
  eval_episodes: 20        # paper 10: 20 choose best/ more surely (docs/experiments.md)
  best_by: moving_success  # best/ = the evaluation with the most moving successes, then return (paper: none)
  max_episode_steps: 500   # control periods (100 s; paper 1000): 10 m of path needs half the top speed
  checkpoint_every: 1000
  obs_size: 32             # 32 x 32 stacks cropped to 28 (paper 100 / 84): 3 x cheaper updates than 48 / 40
  crop: 28
  hidden: 256              # paper 1024: 1.7 x cheaper updates at 28 px (docs, rl_train)
  init_temperature: 0.01   # CURL's constructor default; the paper's 0.1 drowns the +0.01-a-step reward
  reset_every: 4000        # paper (CURL): 0. After every 4,000th update the actor's and the Q MLPs are drawn anew
                           # (Nikishin et al. 2022): over five seeds moving success 90-98 % but seed 5's 76 %, IQM
                           # 94.0, where without resets 32-96 %, IQM 83.3 (docs/experiments.md)
  reward:                  # the task, over the world's reward block (rl_train and evaluate)
    kind: speed            # the alive reward x forward speed / maximum: hovering earns nothing (paper: kind
                           # paper, which stationary wins by hovering; docs, rl_train)
    crash: -3              # paper -1: at -1 the agent trades safety for speed and its last policy crashes (docs)
    near_clearance_m: 1.0  # paper: none. As quick: each period ending nearer than 1 m costs up to 0.05 (README,
    near_penalty: 0.05     # rl_train "A near penalty")
evaluate:                  # evaluate run: 100 test episodes per agent and baseline (paper: 1000)
  episodes: 100
  precision: fp32          # as the agents trained
  max_episode_steps: 500   # as in training (paper: 1000)
  batch: 10                # env instances = fixed network batch (an instance whose episode ends starts the next)
  overlap: false           # true: 2 x batch instances in two waves, one rendering while the other's networks run (docs)
  block_episodes: 50
  frames_episodes: 2
pipeline:                  # what workflow/Snakefile runs of this profile (no stage reads or records it)
  worlds: [stage1, stage2]  # the four methods on both worlds
  # each seed's agents, plus depth_cuprl on ground-truth depth (the upper bound)
  methods: [depth_cuprl, curl_depth, curl_rgb, sac_cnn_prio]
  seeds: {stage1: [1, 2, 3, 4, 5], stage2: [1, 2, 3]}  # training seeds per world (DCUPRL_SEEDS: these on both);
                           # stage1's first also seeds the data
  parts:                   # DCUPRL_PART=N runs part N (the data and depth first, on a fresh runs folder: ~25 min)
    - {stage1: [1, 2]}     # about 40 min a world and seed with one-thread agents side by side (part 1: 38)
    - {stage1: [3, 4]}
    - {stage1: [5], stage2: [1]}
    - {stage2: [2, 3]}
  agent_threads: 1         # rl_train and evaluate jobs: two one-thread agents side by side on 2 cores did 1.4-1.6 x
                           # the decisions of one 2-thread agent (docs/performance.md); the depth jobs keep 2 threads
  pretrain: {worlds: "procedural:100:16", sequences: 32, length: 100}  # depth pretraining on procedural worlds
  heldout: {sequences: 8, length: 100}  # a held-out stage1 set for the depth metrics
  stage1_set: [collect.avoid_clearance_m=0.75]  # as quick: the finetune data comes nearer than 1.0 m (docs)
  checkpoint: best         # the test episodes fly best/, chosen on the validation seeds (paper: the last)
  resources: small         # each job's memory and time limits (workflow/Snakefile RESOURCES)
