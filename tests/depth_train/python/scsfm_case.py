#!/usr/bin/python3
"""The Python side of tests/depth_train/weight_transfer_test.cc (Debian's python3-torch and torchvision).

    scsfm_case.py torchvision OUT_DIR   a random ResNet18 state_dict as torch.save writes it (resnet18.pth)
                                        and a plain dict of an input and its five encoder feature maps
                                        (features.pth), in SC-SfMLearner's order
    scsfm_case.py disp CHECKPOINT FRAMES OUT
                                        DispResNet in SC-SfMLearner's module names (written here from its
                                        architecture, not its code) loads CHECKPOINT as its test_disp.py
                                        does, and writes the depth of FRAMES' uint8 frames to OUT
"""
import sys

import torch
import torch.nn as nn
import torch.nn.functional as F
import torchvision


def encoder_features(resnet, x):
    f = [resnet.relu(resnet.bn1(resnet.conv1(x)))]
    f.append(resnet.layer1(resnet.maxpool(f[-1])))
    for layer in (resnet.layer2, resnet.layer3, resnet.layer4):
        f.append(layer(f[-1]))
    return f


class Conv3x3(nn.Module):  # reflection pad 1, 3 x 3 convolution: parameters under .conv
    def __init__(self, cin, cout):
        super().__init__()
        self.pad = nn.ReflectionPad2d(1)
        self.conv = nn.Conv2d(cin, cout, 3)

    def forward(self, x):
        return self.conv(self.pad(x))


class ConvBlock(nn.Module):  # Conv3x3 then ELU: parameters under .conv.conv
    def __init__(self, cin, cout):
        super().__init__()
        self.conv = Conv3x3(cin, cout)

    def forward(self, x):
        return F.elu(self.conv(x))


class Decoder(nn.Module):
    def __init__(self, enc):
        super().__init__()
        dec = [16, 32, 64, 128, 256]
        blocks = []
        for i in range(4, -1, -1):
            blocks.append(ConvBlock(enc[-1] if i == 4 else dec[i + 1], dec[i]))
            blocks.append(ConvBlock(dec[i] + (enc[i - 1] if i > 0 else 0), dec[i]))
        blocks += [Conv3x3(dec[s], 1) for s in range(4)]
        self.decoder = nn.ModuleList(blocks)

    def forward(self, features):  # the full-resolution disparity (eval mode)
        x = features[-1]
        for k, i in enumerate(range(4, -1, -1)):
            x = F.interpolate(self.decoder[2 * k](x), scale_factor=2, mode="nearest")
            if i > 0:
                x = torch.cat([x, features[i - 1]], 1)
            x = self.decoder[2 * k + 1](x)
        return 10 * torch.sigmoid(self.decoder[10](x)) + 0.01


class Encoder(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder = torchvision.models.resnet18(weights=None)


class DispResNet(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder = Encoder()
        self.decoder = Decoder([64, 64, 128, 256, 512])

    def forward(self, x):
        return self.decoder(encoder_features(self.encoder.encoder, x))


def plain_save(tensors, path):  # two entries or more: what LibTorch's unpickler reads (tools/torch_weights.py)
    torch.save({"state_dict": tensors, "source": "scsfm_case.py"}, path)


def main(argv):
    torch.manual_seed(3)
    if argv[1] == "torchvision":
        resnet = torchvision.models.resnet18(weights=None)
        for m in resnet.modules():  # running statistics that are not the identity, so eval mode uses them
            if isinstance(m, nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
        resnet.eval()
        torch.save(resnet.state_dict(), argv[2] + "/resnet18.pth")
        x = torch.randn(2, 3, 64, 96)
        with torch.no_grad():
            f = encoder_features(resnet, x)
        plain_save({"input": x, **{f"f{i}": t for i, t in enumerate(f)}}, argv[2] + "/features.pth")
    elif argv[1] == "disp":
        net = DispResNet()
        weights = torch.load(argv[2])
        result = net.load_state_dict(weights["state_dict"], strict=False)
        missing = sorted(set(k.rsplit(".", 1)[0] for k in result.missing_keys))
        scale = float(__import__("json").loads(weights["dcuprl_model"])["scale"])
        frames = torch.load(argv[3])["state_dict"]["frames"]  # [n, h, w, 3] uint8
        net.eval()
        with torch.no_grad():
            x = (frames.permute(0, 3, 1, 2).float() / 255 - 0.45) / 0.225
            depth = scale / net(x)[:, 0]
        print("missing:", " ".join(missing), "unexpected:", " ".join(result.unexpected_keys))
        plain_save({"depth": depth, "frames": frames}, argv[4])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
