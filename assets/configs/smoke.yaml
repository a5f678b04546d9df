# smoke: seconds; what the tests and a first look use. No learning is expected at this scale.
profile: smoke
threads: 0                 # 0: all cores
collect:
  sequences: 4
  length: 20
depth:
  batch_size: 1
  precision: fp32          # fp32 | bf16: autocast where the CPU has AVX512_BF16, else fp32 (docs, Performance)
  inference_graph: eager   # eager | frozen (BatchNorm folded, oneDNN-prepacked weights; fp32 CPU only): how
                           # rl_train, evaluate and depth_train eval run the network (docs/performance.md)
  checkpoint_every: 2
  log_every: 1
  calibration_frames: 8
  pretrain: {iterations: 2}
  finetune: {iterations: 2}
rl:
  steps: 60
  precision: fp32          # fp32 | bf16: autocast where the CPU has AVX512_BF16, else fp32 (docs, Performance)
  batch_size: 8
  replay_capacity: 200
  init_random_steps: 20
  eval_every: 30
  eval_episodes: 2
  max_episode_steps: 20
  checkpoint_every: 30
evaluate:
  episodes: 4
  precision: fp32          # fp32 | bf16: autocast where the CPU has AVX512_BF16, else fp32 (docs, Performance)
  max_episode_steps: 20
  batch: 2
  overlap: false
  block_episodes: 2
  frames_episodes: 1
pipeline:                  # what workflow/Snakefile runs of this profile (no stage reads or records it)
  worlds: [stage1, stage2]  # all four methods on both worlds, at tiny sizes: a check of every stage
  # each seed's agents, plus depth_cuprl on ground-truth depth (the upper bound)
  methods: [depth_cuprl, curl_depth, curl_rgb, sac_cnn_prio]
  seeds: [1]               # training seeds (DCUPRL_SEEDS replaces them); the first also seeds the data
  parts: [{stage1: [1]}, {stage2: [1]}]  # DCUPRL_PART=1, 2: the run in two parts (the workflow test's)
  pretrain: {worlds: "procedural:100:2", sequences: 2, length: 12}  # depth pretraining on procedural worlds
  heldout: {sequences: 1, length: 12}  # a held-out stage1 set for the depth metrics
  resources: smoke         # each job's memory and time limits (workflow/Snakefile RESOURCES)
