"""Building blocks of the progress model: the per-frame CNN, the ensemble of heads, and their reduction.

Every block works on each row of its batch alone (no batch norm, no attention across rows), which is what
makes the model causal by construction: the output at frame t is a function of the rows it is given for t.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

POOLED = 4  # the CNN's last feature map is pooled to POOLED x POOLED cells, keeping coarse layout


class FrameEncoder(nn.Module):
    """One camera frame -> a feature vector: stride-2 convolutions, ReLU, adaptive pooling, a linear layer.

    Input (N, 3, H, W) float in [0, 1] (any H, W: resized to ``image_size``); output (N, frame_dim).
    """

    def __init__(self, image_size: int, channels: tuple[int, ...], frame_dim: int) -> None:
        super().__init__()
        self.image_size = image_size
        layers: list[nn.Module] = []
        width = 3
        for i, c in enumerate(channels):
            kernel = 5 if i == 0 else 3
            layers += [nn.Conv2d(width, c, kernel, stride=2, padding=kernel // 2), nn.ReLU()]
            width = c
        self.convs = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(POOLED)
        self.out = nn.Sequential(nn.Linear(width * POOLED * POOLED, frame_dim), nn.ReLU())

    def forward(self, frames: Tensor) -> Tensor:
        if frames.shape[-2:] != (self.image_size, self.image_size):
            frames = F.interpolate(
                frames, size=(self.image_size, self.image_size), mode="bilinear", align_corners=False
            )
        x = self.convs((frames - 0.5) * 4.0)  # roughly zero-mean, unit-scale pixels
        return self.out(self.pool(x).flatten(1))


class EnsembleHeads(nn.Module):
    """``n_heads`` independent MLPs on the same input, evaluated as one batched matmul per layer.

    Input (N, in_dim); output (N, n_heads) logits. Each head has its own random initialisation, so the
    heads disagree where the training data did not pin them down.
    """

    def __init__(self, in_dim: int, hidden: tuple[int, ...], n_heads: int) -> None:
        super().__init__()
        widths = [in_dim, *hidden, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(widths[:-1], widths[1:], strict=True):
            w = torch.empty(n_heads, fan_in, fan_out)
            b = torch.empty(n_heads, 1, fan_out)
            bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's default initialisation, per head
            nn.init.uniform_(w, -bound, bound)
            nn.init.uniform_(b, -bound, bound)
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(b))

    def forward(self, x: Tensor) -> Tensor:
        h = x.unsqueeze(0).expand(len(self.weights[0]), -1, -1)  # (E, N, in)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = torch.baddbmm(b, h, w)
            if i < last:
                h = torch.relu(h)
        return h.squeeze(-1).transpose(0, 1)  # (N, E)


def mean_and_spread(probs: Tensor) -> tuple[Tensor, Tensor]:
    """(N, E) head probabilities -> progress (N,) = their mean, uncertainty (N,) = their population std.

    The spread is computed on differences to the first head, so heads that agree give exactly 0 (a plain
    two-pass std can leave a rounding residue of ~1e-8 there), and any disagreement gives > 0.
    """
    d = probs - probs[:, :1]
    spread = (d - d.mean(dim=1, keepdim=True)).square().mean(dim=1).sqrt()
    return probs.mean(dim=1), spread
