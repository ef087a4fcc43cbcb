"""The learned occupancy perception's network and its input, shared by scripts/train_fcn.py
(which trains it) and scripts/fcn_vectors.py (which checks the exported graph against it).

A fully convolutional network with a ResNet backbone (BasicBlock encoder, skip-connected
decoder) maps the network input of perception/net_input.hpp -- channel 0 the nearest depth of
each block in metres (0 = missing), channel 1 the target mask -- to one occupancy map per
target aspect ratio in RATIOS, each in [0, 1] after a sigmoid.
"""
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

# the target aspect ratios, one output channel each (X-RAY's one channel per ratio)
RATIOS = [0.5, 1.0, 2.0, 3.0, 4.0]


def to_input(depth_mm, mask):
    """the network input exactly as perception/net_input.hpp builds it"""
    depth = torch.from_numpy(np.asarray(depth_mm, dtype=np.float32) / 1000.0)
    mask = torch.from_numpy(np.asarray(mask, dtype=np.float32))
    return torch.stack([depth, mask], dim=1)


class BasicBlock(nn.Module):
    """ResNet's basic block: two 3x3 convolutions with a residual connection"""

    def __init__(self, cin, cout, stride=1):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.skip = None
        if stride != 1 or cin != cout:
            self.skip = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return F.relu(y + (x if self.skip is None else self.skip(x)))


class Up(nn.Module):
    """decoder step: bilinear x2, concatenate the encoder's skip, 3x3 convolution"""

    def __init__(self, cin, cskip, cout):
        super().__init__()
        self.conv = nn.Sequential(nn.Conv2d(cin + cskip, cout, 3, 1, 1, bias=False),
                                  nn.BatchNorm2d(cout), nn.ReLU(inplace=True))

    def forward(self, x, skip):
        x = F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=False)
        return self.conv(torch.cat([x, skip], dim=1))


class OccupancyFCN(nn.Module):
    """The FCN: input batch norm, a 4-stage BasicBlock encoder (H/2 .. H/16), a bilinear
    decoder with skips, one sigmoid map per aspect ratio at the input's size."""

    def __init__(self, widths=(24, 48, 96, 128), outputs=len(RATIOS)):
        super().__init__()
        c1, c2, c3, c4 = widths
        self.input_norm = nn.BatchNorm2d(2)  # learns the depth scale; a fixed affine once exported
        self.stem = nn.Sequential(nn.Conv2d(2, c1, 3, 2, 1, bias=False), nn.BatchNorm2d(c1),
                                  nn.ReLU(inplace=True))            # H/2
        self.layer1 = BasicBlock(c1, c1)                            # H/2
        self.layer2 = BasicBlock(c1, c2, 2)                         # H/4
        self.layer3 = BasicBlock(c2, c3, 2)                         # H/8
        self.layer4 = BasicBlock(c3, c4, 2)                         # H/16
        self.up3 = Up(c4, c3, c3)
        self.up2 = Up(c3, c2, c2)
        self.up1 = Up(c2, c1, c1)
        self.head = nn.Conv2d(c1, outputs, 1)

    def logits(self, x):
        x = self.input_norm(x)
        s1 = self.layer1(self.stem(x))
        s2 = self.layer2(s1)
        s3 = self.layer3(s2)
        y = self.layer4(s3)
        y = self.up1(self.up2(self.up3(y, s3), s2), s1)
        return F.interpolate(self.head(y), scale_factor=2, mode="bilinear", align_corners=False)

    def forward(self, x):
        return torch.sigmoid(self.logits(x))
