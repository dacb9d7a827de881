"""What the example trainers share: slicing rows by the layout JSON, the command line, the
training loop and its falling-loss check (train_mcst.py, train_mlp.py, train_lstm.py,
train_pfnn.py). The data loading itself is mcst_dataset.py.

    blocks = LayoutBlocks(train.layout(), "x")          # the shards' layout attribute
    blocks.require("fine_past", "trajectory_positions")
    x_in = blocks.take(x, TRAJECTORY + ("fine_past",))    # [..., width]: the blocks side by side
    last = blocks.past(x, "fine_past", 1)                # [..., J*6]: past frame i-1 only

Every slice uses the blocks' start/stop/shape, never column numbers, so other skeletons,
past_frames or rotation formats need no change. Works on [B, D] and [B, T, D] tensors.
"""
import argparse
import sys
import time

try:
    import torch
    from torch import nn
except ImportError:  # fail, do not skip: run.sh installs python3-torch
    print("PyTorch is missing; install it with: apt-get install python3-torch (./run.sh installs it)",
          file=sys.stderr)
    sys.exit(1)

# The control signal of the mcst layout, in the MCS-T paper's eq. 3 order.
TRAJECTORY = ("trajectory_positions", "trajectory_directions", "trajectory_heights", "trajectory_gaits")


class LayoutBlocks:
    """The blocks of one side ("x" or "y") of a layout JSON, by name."""

    def __init__(self, layout, side="x"):
        self.layout_name = layout.get("name")
        self.by_name = {b["name"]: b for b in layout[side]}

    def require(self, *names, layout=None, script="this example"):
        if layout is not None and self.layout_name != layout:
            raise SystemExit(f"{script} needs the {layout} layout ([features] layout = \"{layout}\"), "
                             f"this dataset has {self.layout_name!r}")
        missing = [n for n in names if n not in self.by_name]
        if missing:
            raise SystemExit(f"the layout has no block(s) {', '.join(missing)}")

    def __getitem__(self, name):
        return self.by_name[name]

    def width(self, names):
        return sum(self.by_name[n]["stop"] - self.by_name[n]["start"] for n in names)

    def take(self, x, names):
        """The named blocks' columns, side by side in the order given."""
        return torch.cat([x[..., self.by_name[n]["start"]:self.by_name[n]["stop"]] for n in names], dim=-1)

    def past(self, x, name, frames):
        """The first `frames` past frames of a [K, ...] block (k = 0 is the most recent), flattened."""
        b = self.by_name[name]
        k = b["shape"][0]
        if not 1 <= frames <= k:
            raise SystemExit(f"{name} has {k} past frames, {frames} asked")
        per_frame = (b["stop"] - b["start"]) // k
        return x[..., b["start"]:b["start"] + frames * per_frame]


def parser(description, steps=40, batch=64, lr=1e-3):
    """The options every example trainer takes."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("dataset", nargs="+", metavar="DATASET_DIR")
    p.add_argument("--steps", type=int, default=steps)
    p.add_argument("--workers", type=int, default=0, help="DataLoader worker processes (0: read in this process)")
    p.add_argument("--batch", type=int, default=batch)
    p.add_argument("--lr", type=float, default=lr)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads (1: reproducible, CI-friendly)")
    return p


def parse_args(p, argv=None):
    args = p.parse_args(argv)
    if args.steps < 10:
        p.error("--steps must be at least 10 (the check compares the first 5 and the last 5 steps)")
    args.started = time.monotonic()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    torch.use_deterministic_algorithms(True)
    return args


def parameters(model):
    return sum(p.numel() for p in model.parameters())


def batches_forever(loader, rebatch):
    """Mini-batches epoch after epoch (each epoch: a new seeded sampler order). rebatch(items)
    turns one epoch of the loader's items into mini-batches (e.g. mcst_dataset.batches)."""
    epoch = 0
    while True:
        loader.sampler.set_epoch(epoch)
        yield from rebatch(loader)
        epoch += 1


def fit(model, batches, loss_of, steps, lr):
    """Adam for `steps` mini-batches; loss_of(model, batch) -> scalar loss. Prints every step;
    returns the losses."""
    optimiser = torch.optim.Adam(model.parameters(), lr=lr)
    losses = []
    model.train()
    for step, batch in zip(range(1, steps + 1), batches):
        loss = loss_of(model, batch)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(loss.item())
        print(f"step {step:4d}  loss {losses[-1]:.4f}", flush=True)
    return losses


def validate(model, batches, loss_of):
    """Mean loss over the validation batches (weighted by rows), or None without any."""
    total, rows = 0.0, 0
    model.eval()
    with torch.no_grad():
        for batch in batches:
            n = batch[0].shape[0]
            total += loss_of(model, batch).item() * n
            rows += n
    if not rows:
        print("no validation split (a dataset of a single capture has none)")
        return None
    print(f"validation loss {total / rows:.4f} over {rows} rows")
    return total / rows


def falling(script, losses, started):
    """0 if the mean loss of the last 5 steps is below that of the first 5, else 1 (printed)."""
    first, last = sum(losses[:5]) / 5, sum(losses[-5:]) / 5
    print(f"loss: first 5 steps {first:.4f}, last 5 steps {last:.4f} ({last / first:.2f}x) "
          f"in {time.monotonic() - started:.1f} s")
    if not last < first:
        print(f"{script}: FAILED: the loss did not fall", file=sys.stderr)
        return 1
    return 0


def mse(model, batch):
    """The plain MSE on normalised Y of a (x, y, ...) batch: the rows are already normalised."""
    return nn.functional.mse_loss(model(batch[0], *batch[2:]), batch[1])
