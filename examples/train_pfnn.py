#!/usr/bin/python3
"""Trains a Phase-Functioned Neural Network (Holden, Komura, Saito, SIGGRAPH 2017) for a few
steps on a mocapforge dataset built with the `pfnn` layout (CPU).

Usage: train_pfnn.py DATASET_DIR [DATASET_DIR ...] [--hidden H] [--steps N] [--workers W]
                     [--batch B] [--lr LR] [--seed S] [--threads T]

PFNN's network: three layers (X -> H -> H -> Y, ELU between), whose weights and biases are a
function of the phase p of the row (the shards' /P, cycles in [0, 1)): 4 control sets of every
weight and bias, placed at phases 0, 1/4, 2/4, 3/4 around the cycle, blended by the cubic
Catmull-Rom spline of PFNN's paper (section 5; its `cubic` function):
    k = floor(4p), t = 4p - k, control points k-1, k, k+1, k+2 (mod 4), coefficients
    c0 = -t/2 + t^2 - t^3/2, c1 = 1 - 5/2 t^2 + 3/2 t^3, c2 = t/2 + 2 t^2 - 3/2 t^3, c3 = -t^2/2 + t^3/2.
Blending the outputs of the 4 control layers with these coefficients is the same as blending
their weights (the layer is linear in its weights), and costs 4 matrix products instead of one
per row. H is 128 here (PFNN: 512), no dropout (PFNN: 0.7), so that it trains in seconds.

The inputs are all of X, taken block by block by name from the layout JSON (trajectory
positions, directions, gaits, joint positions and velocities of frame i-1, terrain heights;
docs/features.md), so a column reordering of the layout would not break it. The loss is the
MSE on normalised Y (root velocity, dphase, contacts, future trajectory, pose). Exits 1 if the
mean loss of the last 5 steps is not below that of the first 5.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training  # noqa: E402  (exits with a message when PyTorch is missing)
from mcst_dataset import MocapShards, batches, make_loader  # noqa: E402
from training import LayoutBlocks  # noqa: E402

import torch  # noqa: E402
from torch import nn  # noqa: E402

PFNN_X = ("trajectory_positions", "trajectory_directions", "trajectory_gaits", "joint_positions",
          "joint_velocities", "trajectory_heights")
CONTROL_POINTS = 4


def catmull_rom(phase):
    """[B] phases in cycles -> [B, 4] weights of the 4 control points (rows sum to 1)."""
    scaled = (phase % 1.0) * CONTROL_POINTS
    k = torch.floor(scaled).long() % CONTROL_POINTS
    t = (scaled - torch.floor(scaled)).unsqueeze(1)
    t2, t3 = t * t, t * t * t
    coefficients = torch.cat([-0.5 * t + t2 - 0.5 * t3, 1 - 2.5 * t2 + 1.5 * t3,
                              0.5 * t + 2 * t2 - 1.5 * t3, -0.5 * t2 + 0.5 * t3], dim=1)
    points = (k.unsqueeze(1) + torch.arange(-1, 3)) % CONTROL_POINTS  # k-1, k, k+1, k+2
    weights = torch.zeros(phase.shape[0], CONTROL_POINTS, dtype=coefficients.dtype)
    for j in range(4):  # one-hot products, not scatter_add: deterministic
        weights = weights + coefficients[:, j:j + 1] * nn.functional.one_hot(points[:, j], CONTROL_POINTS)
    return weights


class PhaseLinear(nn.Module):
    """A linear layer with 4 control sets of weights and biases, blended by the phase."""

    def __init__(self, inputs, outputs):
        super().__init__()
        bound = (6.0 / (inputs + outputs)) ** 0.5  # PFNN's uniform initialisation
        self.weight = nn.Parameter(torch.empty(CONTROL_POINTS, inputs, outputs).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.zeros(CONTROL_POINTS, outputs))

    def forward(self, x, blend):  # x [B, in], blend [B, 4] -> [B, out]
        per_point = torch.einsum("bi,mio->bmo", x, self.weight) + self.bias
        return torch.einsum("bm,bmo->bo", blend, per_point)


class PFNN(nn.Module):
    def __init__(self, blocks, y_dim, hidden):
        super().__init__()
        self.blocks = blocks
        self.input_width = blocks.width(PFNN_X)
        self.layers = nn.ModuleList([PhaseLinear(self.input_width, hidden), PhaseLinear(hidden, hidden),
                                     PhaseLinear(hidden, y_dim)])

    def forward(self, x, phase):
        blend = catmull_rom(phase)
        h = self.blocks.take(x, PFNN_X)
        for n, layer in enumerate(self.layers):
            h = layer(h, blend)
            if n + 1 < len(self.layers):
                h = nn.functional.elu(h)
        return h


def main(argv=None):
    p = training.parser(__doc__.split("\n")[0])
    p.add_argument("--hidden", type=int, default=128)
    args = training.parse_args(p, argv)
    train = MocapShards(args.dataset, split="train", extra=("P",))
    layout = train.layout()
    blocks = LayoutBlocks(layout, "x")
    blocks.require(*PFNN_X, layout="pfnn", script="train_pfnn.py")
    if not layout.get("has_phase"):
        raise SystemExit("the shards have no /P (layout has_phase is false)")
    model = PFNN(blocks, train.y_dim, args.hidden)
    print(f"{', '.join(args.dataset)}: {len(train)} training rows; PFNN on {model.input_width} inputs and /P, "
          f"{CONTROL_POINTS} control points, {training.parameters(model)} parameters")
    loader = make_loader(train, seed=args.seed, workers=args.workers)
    losses = training.fit(model, training.batches_forever(loader, lambda items: batches(items, args.batch)),
                          training.mse, args.steps, args.lr)
    val = MocapShards(args.dataset, split="val", extra=("P",))
    training.validate(model, make_loader(val, shuffle=False), training.mse)
    return training.falling("train_pfnn.py", losses, args.started)


if __name__ == "__main__":
    sys.exit(main())
