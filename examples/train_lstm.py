#!/usr/bin/python3
"""Trains the LSTM baseline (an RNN over sequences of rows) for a few steps on a mocapforge
dataset (CPU).

Usage: train_lstm.py DATASET_DIR [DATASET_DIR ...] [--length T] [--hidden H] [--steps N]
                     [--workers W] [--batch B] [--lr LR] [--seed S] [--threads T]

A batch is B sequences of T rows (16 x 16): each sequence is T consecutive frames of one clip,
mirrored flag and terrain variant, found from the shards' /clip, /mirrored, /terrain and /frame
datasets by mcst_dataset.SequenceSampler (windows in a seeded random order, each one
hyperslab read). At each step the LSTM sees the pose of frame i-1 (the first past frame of
`fine_past`) and the control signal (the trajectory of frame i), as the RNN baselines of the
MCS-T paper do: the recurrent state, not a window of past poses, carries the history. One
LSTM layer of H units (128) and a linear head predict Y at every step; the loss is the MSE on
normalised Y over all steps. Inputs are sliced by the layout JSON (training.LayoutBlocks).
Exits 1 if the mean loss of the last 5 steps is not below that of the first 5. Needs the
mcst layout.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training  # noqa: E402  (exits with a message when PyTorch is missing)
from mcst_dataset import MocapShards, SequenceSampler, make_loader  # noqa: E402
from training import TRAJECTORY, LayoutBlocks  # noqa: E402

import torch  # noqa: E402
from torch import nn  # noqa: E402


class LSTMController(nn.Module):
    def __init__(self, blocks, y_dim, hidden):
        super().__init__()
        self.blocks = blocks
        self.input_width = blocks.width(TRAJECTORY) + blocks.width(["fine_past"]) // blocks["fine_past"]["shape"][0]
        self.lstm = nn.LSTM(self.input_width, hidden, batch_first=True)
        self.head = nn.Linear(hidden, y_dim)

    def forward(self, x):  # x [B, T, x_dim] -> [B, T, y_dim]
        inputs = torch.cat([self.blocks.past(x, "fine_past", 1), self.blocks.take(x, TRAJECTORY)], -1)
        return self.head(self.lstm(inputs)[0])


def sequences(items, batch, length):
    """The sampler's items (rows of `batch` windows, window after window) as [B, T, D]."""
    for x, y in items:
        yield x.view(batch, length, -1), y.view(batch, length, -1)


def main(argv=None):
    p = training.parser(__doc__.split("\n")[0], batch=16)
    p.add_argument("--length", type=int, default=16, help="rows (frames) per sequence")
    p.add_argument("--hidden", type=int, default=128)
    args = training.parse_args(p, argv)
    train = MocapShards(args.dataset, split="train")
    blocks = LayoutBlocks(train.layout(), "x")
    blocks.require("fine_past", *TRAJECTORY, layout="mcst", script="train_lstm.py")
    sampler = SequenceSampler(train, args.length, args.batch, seed=args.seed)
    if not len(sampler):
        raise SystemExit(f"fewer than {args.batch} sequences of {args.length} consecutive frames")
    model = LSTMController(blocks, train.y_dim, args.hidden)
    print(f"{', '.join(args.dataset)}: {len(train)} training rows in {sampler.runs} runs of consecutive frames "
          f"(clip, mirrored, terrain), {len(sampler.windows)} sequences of {args.length}; "
          f"LSTM on {model.input_width} inputs per step, {training.parameters(model)} parameters")
    loader = make_loader(train, workers=args.workers, sampler=sampler)
    losses = training.fit(model, training.batches_forever(loader, lambda items: sequences(items, args.batch, args.length)),
                          training.mse, args.steps, args.lr)
    val = MocapShards(args.dataset, split="val")
    val_sampler = SequenceSampler(val, args.length, args.batch, shuffle=False)
    training.validate(model, sequences(make_loader(val, sampler=val_sampler), args.batch, args.length), training.mse)
    return training.falling("train_lstm.py", losses, args.started)


if __name__ == "__main__":
    sys.exit(main())
