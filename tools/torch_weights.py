#!/usr/bin/python3
"""Rewrites a PyTorch weights file as a plain dict of tensors, the form depth_train import reads.

    tools/torch_weights.py IN OUT

IN: anything torch.save wrote, in either of PyTorch's file formats: a state_dict (torchvision's
resnet18-*.pth), or a checkpoint dict holding one under 'state_dict' (SC-SfMLearner's dispnet_*.pth.tar,
exp_pose_*.pth.tar). OUT: {'state_dict': {name: tensor}, 'source': IN} with a DataParallel 'module.'
prefix removed; written to OUT.partial and renamed. Needs Debian's python3-torch (apt-get install python3-torch).
"""
import os
import sys


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stdout if len(argv) == 2 else sys.stderr)
        return 0 if len(argv) == 2 else 2
    source, target = argv[1], argv[2]
    try:
        import torch
    except ImportError:
        print("torch_weights.py: needs PyTorch (Debian: apt-get install python3-torch)", file=sys.stderr)
        return 1
    try:
        loaded = torch.load(source, map_location="cpu")
    except Exception as e:  # any unreadable file: say which, and why
        print(f"torch_weights.py: {source}: not a file torch.load reads: {e}", file=sys.stderr)
        return 2
    state = loaded.get("state_dict", loaded) if isinstance(loaded, dict) else None
    # LibTorch's unpickler lacks the opcode Python pickles a one-entry dict with (SETITEM): the output's
    # dicts have two entries or more, and a network has more than one tensor.
    if not isinstance(state, dict) or len(state) < 2:
        print(f"torch_weights.py: {source}: neither a state_dict nor a dict holding 'state_dict'", file=sys.stderr)
        return 2
    plain = {}
    for name, value in state.items():
        if not torch.is_tensor(value):
            print(f"torch_weights.py: {source}: '{name}' is not a tensor", file=sys.stderr)
            return 2
        plain[name[len("module."):] if name.startswith("module.") else name] = value.detach().contiguous()
    partial = target + ".partial"
    torch.save({"state_dict": plain, "source": os.path.basename(source)}, partial)
    os.replace(partial, target)
    print(f"{target}: {len(plain)} tensors from {source}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
