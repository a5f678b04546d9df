#!/usr/bin/python3
"""Times the reference implementations' own code on the project's benchmark shapes, for
compare_reference.sh: CURL's CurlSacAgent.update (curl_sac.py) and SC-SfMLearner's training step and
DispResNet inference (its models/ and loss_functions.py), imported from checkouts the user provides.
Nothing of theirs is copied here; this file only builds inputs and a clock around their calls.

  reference_bench.py curl-update --curl DIR [--batch 128 --channels 3 --obs 100 --crop 84 --hidden 1024]
  reference_bench.py scsfm-step --scsfm DIR [--batch 4 --width 160 --height 128]
  reference_bench.py scsfm-inference --scsfm DIR [--batch 32 --width 160 --height 128]
  every one also takes --precision fp32|bf16: bf16 runs the calls under torch.autocast(device, bfloat16),
  the one line a PyTorch user adds; and --device cpu|cuda (tensors and networks there, the clock read after
  the GPU's queue is drained)

Prints one JSON line: {"work": ..., "precision": ..., "rate": per second, "unit": ..., "iterations": n,
"seconds": s}; where the reference's code fails under autocast, "rate" is null and "error" says why.
"""
import contextlib
import argparse
import json
import sys
import time
import types

import numpy as np
import torch


def synchronize():
    if DEVICE.type == "cuda":
        torch.cuda.synchronize()


def timed(run_once, min_seconds, warmup):
    run_once = autocast_wrapped(run_once)
    for _ in range(warmup):
        run_once()
    synchronize()
    n, start = 0, time.perf_counter()
    while True:
        run_once()
        synchronize()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_seconds:
            return n, elapsed


PRECISION = "fp32"
DEVICE = torch.device("cpu")


def autocast_wrapped(run_once):
    if PRECISION == "fp32":
        return run_once

    def wrapped():
        with torch.autocast(DEVICE.type, dtype=torch.bfloat16):
            run_once()

    return wrapped


class _StubModule(types.ModuleType):
    """A module whose every attribute is a placeholder class (gym.Wrapper as a base class, view_as_windows)."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return type(name, (), {})


def stub_modules(names):
    """Modules the references import at top level but the timed calls never use (CURL's utils imports gym
    and scikit-image for its environments and replay buffer)."""
    for name in names:
        try:
            __import__(name)
        except ImportError:
            parts = name.split(".")
            for i in range(1, len(parts) + 1):
                sys.modules.setdefault(".".join(parts[:i]), _StubModule(".".join(parts[:i])))


class CropSampler:
    """sample_cpc() as CURL's replay buffer returns it (anchor and positive: independent random crops of the
    same stored observations; next observation cropped too), drawn from a fixed store of random uint8
    stacks; crops by NumPy indexing, so the sampling cost is in the reference's time as PER and the crops
    are in ours."""

    def __init__(self, batch, channels, obs, crop, capacity=10000, seed=0):
        self.rng = np.random.default_rng(seed)
        self.store = self.rng.integers(0, 256, size=(capacity, channels, obs, obs), dtype=np.uint8)
        self.batch, self.obs, self.crop = batch, obs, crop

    def _crops(self, x):
        n = x.shape[0]
        w = self.obs - self.crop + 1
        ox, oy = self.rng.integers(0, w, n), self.rng.integers(0, w, n)
        idx = np.arange(self.crop)
        rows = (oy[:, None] + idx)[:, None, :, None]
        cols = (ox[:, None] + idx)[:, None, None, :]
        return x[np.arange(n)[:, None, None, None], np.arange(x.shape[1])[None, :, None, None], rows, cols]

    def sample_cpc(self):
        i = self.rng.integers(0, self.store.shape[0] - 1, self.batch)
        obs, next_obs = self.store[i], self.store[i + 1]
        anchor, pos, nxt = self._crops(obs), self._crops(obs), self._crops(next_obs)
        # CURL's buffer hands floats on its device to the encoder (/255 inside)
        t = lambda a: torch.as_tensor(a, dtype=torch.float32, device=DEVICE)
        action = torch.as_tensor(self.rng.uniform(-1, 1, (self.batch, 2)), dtype=torch.float32, device=DEVICE)
        reward = torch.full((self.batch, 1), 0.01, device=DEVICE)
        not_done = torch.ones(self.batch, 1, device=DEVICE)
        cpc = dict(obs_anchor=t(anchor), obs_pos=t(pos), time_anchor=None, time_pos=None)
        return t(anchor), action, reward, t(nxt), not_done, cpc


class SilentLogger:
    """CURL's Logger, silent: log, log_histogram, log_param, log_image ... (never reached from step 1 on with
    log_interval 10^9)."""

    def __getattr__(self, name):
        return lambda *args, **kwargs: None


def curl_update(a):
    sys.path.insert(0, a.curl)
    stub_modules(["gym", "skimage", "skimage.util", "skimage.util.shape"])
    from curl_sac import CurlSacAgent  # the reference's own agent

    torch.manual_seed(0)
    agent = CurlSacAgent(obs_shape=(a.channels, a.crop, a.crop), action_shape=(2,), device=DEVICE,
                         hidden_dim=a.hidden, encoder_feature_dim=50, critic_tau=0.01, encoder_tau=0.05,
                         actor_update_freq=2, critic_target_update_freq=2, init_temperature=0.1,
                         log_interval=10**9)
    sampler, log = CropSampler(a.batch, a.channels, a.obs, a.crop), SilentLogger()
    step = [1]  # step 0 would log (step % log_interval == 0)

    def once():
        agent.update(sampler, log, step[0])
        step[0] += 1

    n, s = timed(once, a.min_seconds, 3)
    return {"work": work_name(a), "rate": n / s, "unit": "updates/s", "iterations": n, "seconds": s}


def scsfm_networks(a, training):
    sys.path.insert(0, a.scsfm)
    import models  # the reference's DispResNet / PoseResNet (torchvision ResNet18 encoders)

    torch.manual_seed(0)
    disp = models.DispResNet(18, False)
    pose = models.PoseResNet(18, False) if training else None
    return disp.to(DEVICE), pose.to(DEVICE) if pose is not None else None


def normalized(batch, height, width):
    return ((torch.rand(batch, 3, height, width) - 0.45) / 0.225).to(DEVICE)  # SC-SfMLearner's Normalize(0.45, 0.225)


def scsfm_step(a):
    disp, pose = scsfm_networks(a, True)
    import loss_functions  # the reference's photometric + geometry and smoothness losses

    disp.train()
    pose.train()
    adam = torch.optim.Adam([{"params": disp.parameters()}, {"params": pose.parameters()}], lr=1e-4, betas=(0.9, 0.999))
    B, H, W = a.batch, a.height, a.width
    tgt, refs = normalized(B, H, W), [normalized(B, H, W), normalized(B, H, W)]
    K = torch.tensor([[W / 2, 0, W / 2], [0, W / 2, H / 2], [0, 0, 1.0]]).expand(B, 3, 3).contiguous().to(DEVICE)

    def once():  # the loop body of SC-SfMLearner's train(): depth of all three images, poses both ways, losses, Adam
        tgt_depth = [1 / d for d in disp(tgt)]
        ref_depths = [[1 / d for d in disp(r)] for r in refs]
        poses = [pose(tgt, r) for r in refs]
        poses_inv = [pose(r, tgt) for r in refs]
        photo, geometry = loss_functions.compute_photo_and_geometry_loss(
            tgt, refs, K, tgt_depth, ref_depths, poses, poses_inv, 1, 1, 1, 0, "zeros")
        smooth = loss_functions.compute_smooth_loss(tgt_depth, tgt, ref_depths, refs)
        loss = photo + 0.1 * smooth + 0.5 * geometry
        adam.zero_grad()
        loss.backward()
        adam.step()

    n, s = timed(once, a.min_seconds, 2)
    return {"work": work_name(a), "rate": n / s, "unit": "it/s", "iterations": n, "seconds": s}


def scsfm_inference(a):
    disp, _ = scsfm_networks(a, False)
    disp.eval()
    x = normalized(a.batch, a.height, a.width)

    def once():
        with torch.no_grad():
            disp(x)

    n, s = timed(once, a.min_seconds, 2)
    return {"work": work_name(a), "rate": n * a.batch / s, "unit": "frames/s", "iterations": n, "seconds": s}


def work_name(a):
    if a.work == "curl-update":
        return f"CURL CurlSacAgent.update, batch {a.batch}, {a.channels} x {a.crop} x {a.crop}"
    if a.work == "scsfm-step":
        return f"SC-SfMLearner train step, batch {a.batch}, {a.width} x {a.height}"
    return f"SC-SfMLearner DispResNet inference, batch {a.batch}, {a.width} x {a.height}"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("work", choices=["curl-update", "scsfm-step", "scsfm-inference"])
    p.add_argument("--curl", help="CURL checkout (holds curl_sac.py)")
    p.add_argument("--scsfm", help="SC-SfMLearner checkout (holds models/ and loss_functions.py)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--batch", type=int)
    p.add_argument("--channels", type=int, default=3)
    p.add_argument("--obs", type=int, default=100)
    p.add_argument("--crop", type=int, default=84)
    p.add_argument("--hidden", type=int, default=1024)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=128)
    p.add_argument("--min-seconds", type=float, default=10.0)
    p.add_argument("--precision", choices=["fp32", "bf16"], default="fp32")
    p.add_argument("--device", choices=["cpu", "cuda"], default="cpu")
    a = p.parse_args()
    global PRECISION, DEVICE
    PRECISION = a.precision
    DEVICE = torch.device(a.device)
    torch.set_num_threads(a.threads)
    if a.work == "curl-update":
        if not a.curl:
            p.error("curl-update needs --curl")
        a.batch = a.batch or 128
        run = curl_update
    else:
        if not a.scsfm:
            p.error(a.work + " needs --scsfm")
        a.batch = a.batch or (4 if a.work == "scsfm-step" else 32)
        run = scsfm_step if a.work == "scsfm-step" else scsfm_inference
    try:
        out = run(a)
    except RuntimeError as e:  # the reference's code does not run this way (CURL's LayerNorm under autocast)
        if PRECISION == "fp32":
            raise
        first = str(e).strip().splitlines()[0]
        out = {"work": work_name(a), "rate": None, "error": first}
    out["precision"] = a.precision
    out["threads"] = a.threads
    out["device"] = a.device if a.device == "cpu" else torch.cuda.get_device_name()
    out["torch"] = torch.__version__
    print(json.dumps(out))


if __name__ == "__main__":
    main()
