# quick: the README's first command; minutes on a 2-core machine. Counts are reduced from the paper's
# and every report says so.
profile: quick
threads: 0                 # thread budget of each process (0: all cores)
collect:
  sequences: 32            # finetune/eval data on the navigation world
  length: 200              # frames per sequence at most (a crash ends one earlier)
  block_sequences: 16      # sequences per resumable block file
  deflate_level: 1         # HDF5 deflate (0..9); 1 is fast and about 5x smaller than raw
  speed_scale: 3.0         # random flight up to 3 x 0.22 m/s: enough parallax for self-supervised depth
  yaw_scale: 2.0           # yaw rate up to 2 x 0.25 rad/s
  lateral_m_s: 0.15        # sideways speed up to this
  forward_mean: 0.3        # OU mean of the normalised forward command
  ou_theta: 0.5            # 1/s, mean reversion of the OU process
  ou_sigma: 0.6            # per sqrt(s)
  avoid_clearance_m: 1.3   # turn away below this clearance (0: pure random flight)
