#!/usr/bin/python3
"""Trains the MLP baselines of the MCS-T paper for a few steps on a mocapforge dataset (CPU).

Usage: train_mlp.py DATASET_DIR [DATASET_DIR ...] [--past P] [--hidden H] [--steps N]
                    [--workers W] [--batch B] [--lr LR] [--seed S] [--threads T]

The inputs are the control signal (the trajectory of frame i: positions, directions, terrain
heights, gaits) and the pose of the past frames from the `fine_past` block: --past 1 (the
default) uses one past pose, frame i-1, as a PFNN-style controller without phase does;
--past 0 uses all K past frames of the layout (past_frames, default 1, 10, 20, 30, 40), the
"MLP with K past poses" baseline. Three ELU layers of H units (256) predict Y. Inputs are
sliced by the layout JSON of the shards (training.LayoutBlocks), rows are read by
mcst_dataset.py; the loss is the MSE on normalised Y. Exits 1 if the mean loss of the last 5
steps is not below that of the first 5. Needs the mcst layout.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training  # noqa: E402  (exits with a message when PyTorch is missing)
from mcst_dataset import MocapShards, batches, make_loader  # noqa: E402
from training import TRAJECTORY, LayoutBlocks  # noqa: E402

import torch  # noqa: E402
from torch import nn  # noqa: E402


class MLP(nn.Module):
    def __init__(self, blocks, past, y_dim, hidden):
        super().__init__()
        self.blocks, self.past = blocks, past
        width = blocks.width(TRAJECTORY) + blocks.width(["fine_past"]) * past // blocks["fine_past"]["shape"][0]
        self.net = nn.Sequential(nn.Linear(width, hidden), nn.ELU(), nn.Linear(hidden, hidden), nn.ELU(),
                                 nn.Linear(hidden, y_dim))
        self.input_width = width

    def inputs(self, x):
        return torch.cat([self.blocks.past(x, "fine_past", self.past), self.blocks.take(x, TRAJECTORY)], -1)

    def forward(self, x):
        return self.net(self.inputs(x))


def main(argv=None):
    p = training.parser(__doc__.split("\n")[0])
    p.add_argument("--past", type=int, default=1, help="past frames of fine_past used (0: all K)")
    p.add_argument("--hidden", type=int, default=256)
    args = training.parse_args(p, argv)
    train = MocapShards(args.dataset, split="train")
    blocks = LayoutBlocks(train.layout(), "x")
    blocks.require("fine_past", *TRAJECTORY, layout="mcst", script="train_mlp.py")
    past = args.past or blocks["fine_past"]["shape"][0]
    model = MLP(blocks, past, train.y_dim, args.hidden)
    print(f"{', '.join(args.dataset)}: {len(train)} training rows; MLP on {past} past pose(s) + trajectory: "
          f"{model.input_width} inputs, {training.parameters(model)} parameters")
    loader = make_loader(train, seed=args.seed, workers=args.workers)
    losses = training.fit(model, training.batches_forever(loader, lambda items: batches(items, args.batch)),
                          training.mse, args.steps, args.lr)
    training.validate(model, make_loader(MocapShards(args.dataset, split="val"), shuffle=False), training.mse)
    return training.falling("train_mlp.py", losses, args.started)


if __name__ == "__main__":
    sys.exit(main())
