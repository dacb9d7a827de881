#!/usr/bin/python3
"""Trains a small MCS-T-shaped model for a few steps on a mocapforge dataset (CPU).

Usage: train_mcst.py DATASET_DIR [DATASET_DIR ...] [--steps N] [--workers W] [--batch B]
                     [--lr LR] [--seed S] [--threads T]

DATASET_DIR is the output.dir of a finished `mocapforge build` with the `mcst` layout (the
default; samples/demo.toml builds out/demo). Several directories (the part-I-of-N directories
of a partitioned build) are read as one dataset.

The model follows the structure of MCS-T (Wang et al., "Multi-Scale Control Signal-Aware
Transformer for Motion Synthesis without Phase", AAAI 2023) at toy size:
  * the past motion at two scales: fine tokens (one per past frame i-k: all J joints'
    position + velocity, J*6 values) and coarse tokens (one per past frame: the G body-part
    groups, G*6 values), each scale with its own transformer encoder;
  * the control signal, the trajectory of frame i (positions, directions, terrain heights,
    gaits: the paper's eq. 3 order), embedded as a query that attends to the encoded past
    tokens of both scales (the control-signal-aware decoder);
  * an MLP head with ELU activations predicting Y (root velocity, contacts, future trajectory,
    pose of frame i), as in MCS-T and PFNN.
No phase input: MCS-T's point is that the past motion tokens replace PFNN's phase.

X is sliced and reshaped by the layout JSON stored in the shards (block names, start, stop,
shape), never by hard-coded column numbers. The rows are already normalised (docs/format.md),
so the loss is a plain MSE on normalised Y. Prints the loss per step; exits 1 if the mean of
the last 5 steps is not below the mean of the first 5. Deterministic for a given seed.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training  # noqa: E402  (exits with a message when PyTorch is missing)
from mcst_dataset import MocapShards, batches, make_loader  # noqa: E402
from training import TRAJECTORY, LayoutBlocks  # noqa: E402

import torch  # noqa: E402
from torch import nn  # noqa: E402


class LayoutSlicer:
    """Cuts a batch of X rows [B, x_dim] into the model's inputs, using the layout's blocks."""

    def __init__(self, layout):
        self.blocks = LayoutBlocks(layout, "x")
        self.blocks.require("fine_past", "coarse_past", *TRAJECTORY, layout="mcst", script="train_mcst.py")
        k_fine, self.joints, c_fine = self.blocks["fine_past"]["shape"]      # [K, J, 6]
        k_coarse, self.groups, c_coarse = self.blocks["coarse_past"]["shape"]  # [K, G, 6]
        assert c_fine == 6 and c_coarse == 6 and k_fine == k_coarse, "past blocks are not [K, *, 6]"
        self.past_frames = k_fine
        self.fine_width = self.joints * 6
        self.coarse_width = self.groups * 6
        self.trajectory_width = self.blocks.width(TRAJECTORY)

    def __call__(self, x):
        batch = x.shape[0]
        fine = self.blocks.take(x, ["fine_past"]).reshape(batch, self.past_frames, self.fine_width)
        coarse = self.blocks.take(x, ["coarse_past"]).reshape(batch, self.past_frames, self.coarse_width)
        return fine, coarse, self.blocks.take(x, TRAJECTORY)


class PastEncoder(nn.Module):
    """One scale of the past motion: tokens -> d_model, + a learned embedding per past frame,
    then a transformer encoder (self-attention across the K past frames)."""

    def __init__(self, token_width, past_frames, d_model, heads, layers):
        super().__init__()
        self.embed = nn.Linear(token_width, d_model)
        self.position = nn.Parameter(torch.zeros(1, past_frames, d_model))
        layer = nn.TransformerEncoderLayer(d_model, heads, dim_feedforward=2 * d_model, dropout=0.0,
                                           batch_first=True)
        self.encoder = nn.TransformerEncoder(layer, layers)

    def forward(self, tokens):  # [B, K, width] -> [B, K, d_model]
        return self.encoder(self.embed(tokens) + self.position)


class TrajectoryQueryDecoder(nn.Module):
    """The control-signal-aware decoder: the trajectory embedding is the query of a cross-
    attention over the encoded past tokens of both scales, then a feed-forward block."""

    def __init__(self, d_model, heads):
        super().__init__()
        self.attention = nn.MultiheadAttention(d_model, heads, batch_first=True)
        self.norm1 = nn.LayerNorm(d_model)
        self.feed_forward = nn.Sequential(nn.Linear(d_model, 2 * d_model), nn.ELU(), nn.Linear(2 * d_model, d_model))
        self.norm2 = nn.LayerNorm(d_model)

    def forward(self, query, memory):  # query [B, 1, d], memory [B, 2K, d] -> [B, d]
        attended, _ = self.attention(query, memory, memory, need_weights=False)
        h = self.norm1(query + attended)
        h = self.norm2(h + self.feed_forward(h))
        return h[:, 0]


class MCST(nn.Module):
    def __init__(self, slicer, y_dim, d_model=64, heads=4, layers=1, hidden=256):
        super().__init__()
        self.slicer = slicer
        # Multi-scale past motion: one encoder per scale (joint level, body-part level).
        self.fine = PastEncoder(slicer.fine_width, slicer.past_frames, d_model, heads, layers)
        self.coarse = PastEncoder(slicer.coarse_width, slicer.past_frames, d_model, heads, layers)
        self.scale = nn.Parameter(torch.zeros(2, d_model))  # tells the decoder which scale a token is
        # Control signal: the whole trajectory of frame i -> one query vector.
        self.trajectory = nn.Sequential(nn.Linear(slicer.trajectory_width, d_model), nn.ELU(),
                                        nn.Linear(d_model, d_model))
        self.decoder = TrajectoryQueryDecoder(d_model, heads)
        # Output MLP with ELU; the query is fed again beside the decoded vector.
        self.head = nn.Sequential(nn.Linear(2 * d_model, hidden), nn.ELU(), nn.Linear(hidden, hidden), nn.ELU(),
                                  nn.Linear(hidden, y_dim))

    def forward(self, x):
        fine, coarse, trajectory = self.slicer(x)
        memory = torch.cat([self.fine(fine) + self.scale[0], self.coarse(coarse) + self.scale[1]], dim=1)
        query = self.trajectory(trajectory).unsqueeze(1)
        decoded = self.decoder(query, memory)
        return self.head(torch.cat([decoded, query[:, 0]], dim=1))


def main(argv=None):
    args = training.parse_args(training.parser(__doc__.split("\n")[0]), argv)
    train = MocapShards(args.dataset, split="train")
    if len(train) < args.batch:
        raise SystemExit(f"only {len(train)} training rows, fewer than one batch of {args.batch}")
    slicer = LayoutSlicer(train.layout())
    model = MCST(slicer, train.y_dim)
    loader = make_loader(train, seed=args.seed, workers=args.workers)
    print(f"{', '.join(args.dataset)}: {len(train)} training rows in {len(train.paths)} shard(s), "
          f"{len(loader)} items of {loader.sampler.group} chunk blocks; x_dim {train.x_dim}, y_dim {train.y_dim}")
    print(f"tokens: {slicer.past_frames} fine x {slicer.fine_width} ({slicer.joints} joints x 6), "
          f"{slicer.past_frames} coarse x {slicer.coarse_width} ({slicer.groups} groups x 6), "
          f"trajectory query {slicer.trajectory_width}; {training.parameters(model)} parameters")

    losses = training.fit(model, training.batches_forever(loader, lambda items: batches(items, args.batch)),
                          training.mse, args.steps, args.lr)
    training.validate(model, make_loader(MocapShards(args.dataset, split="val"), shuffle=False), training.mse)
    return training.falling("train_mcst.py", losses, args.started)


if __name__ == "__main__":
    sys.exit(main())
