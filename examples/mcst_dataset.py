"""A PyTorch Dataset over a mocapforge training set (docs/format.md), read by HDF5 chunk.

    from mcst_dataset import MocapShards, batches, make_loader
    train = MocapShards("out/demo", split="train")       # reads manifest.json only
    loader = make_loader(train, seed=1, workers=2)      # one item = the shuffled rows of 4 chunks
    for epoch in range(3):
        loader.sampler.set_epoch(epoch)                 # another order, still seeded
        for x, y in batches(loader, batch_size=64):
            ...                                         # x [64, x_dim], y [64, y_dim] float32

Why by chunk: the shards' /X and /Y are chunked by rows (HDF5 chunks of a few hundred rows).
HDF5 reads (and, with compression, decompresses) whole chunks, so reading random single rows
costs a whole chunk per row. Here the sampler (in the main process) draws a seeded random
order of the chunk-aligned row blocks and, for each group of 4 blocks, a random order of their
rows; a worker reads the blocks (one hyperslab each) and gathers the rows in that order. Every
row is read exactly once per epoch.

Why workers add throughput: a worker writes each item into one of a few shared-memory buffers
that it reuses (_output), so sending an item moves no data and touches no new memory; torch's
default copies every item into a fresh shared-memory segment, whose page faults cost more than
the read itself (that made 2 workers slower than none). The main process only cuts batches.
Keep a batch beyond the next few items only as a clone() (or make_loader(reuse_buffers=False)).

SequenceSampler yields windows of consecutive frames of one clip and terrain variant (for
recurrent models, train_lstm.py).

Why lazily: an open h5py file must not cross a fork (DataLoader workers are forked from the
main process) nor be pickled (the "spawn" start method). So __init__ reads only the manifest,
no h5py handle is kept in the main process, and each process opens its own handles on first
use (keyed by pid; worker_init_fn opens them as soon as a worker starts). Pickling drops them.

The split is the shards' own (manifest "split": train or val; train and val are split by clip
when the dataset is built, never by row). Several dataset directories (e.g. the part-I-of-N
directories of a partitioned build) can be read as one.

Rows are stored normalised: raw = x * /norm/X_std + /norm/X_mean (norm() returns them).
Needs python3-torch, python3-h5py and python3-numpy (Debian 12).
"""
import json
import os

import h5py
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, Sampler, get_worker_info

__all__ = ["MocapShards", "ChunkBlockSampler", "SequenceSampler", "batches", "make_loader", "worker_init_fn"]


_ring = {}  # (pid, shape, dtype) -> [next index, buffers]


def _output(shape, dtype, ring):
    """A tensor for a result. In the main process, plain memory. In a DataLoader worker, one of
    a ring of `ring` tensors in shared memory, reused in turn (ring 0: plain memory, which torch
    then copies into a fresh shared segment). Sending a shared tensor moves no data, and reusing
    it avoids fresh pages: a fresh 4 MB item costs ~14 ms of CPU in page faults on the bench
    machine, a reused one ~0.5 ms for the whole read. A worker has at most prefetch_factor (2)
    items queued and the main process holds one or two (batches()), so with 6 buffers one is
    rewritten only after the main process dropped it, as long as the training loop does not
    keep batches beyond the next few items (clone() them to keep)."""
    shape, dtype = tuple(int(n) for n in shape), np.dtype(dtype)
    if get_worker_info() is None or not np.prod(shape) or not ring:
        return torch.from_numpy(np.empty(shape, dtype))
    key = (os.getpid(), shape, dtype.str)
    slot = _ring.setdefault(key, [0, []])
    if len(slot[1]) < ring:
        slot[1].append(torch.from_numpy(np.empty(shape, dtype)).share_memory_())
    t = slot[1][slot[0] % len(slot[1])]
    slot[0] += 1
    return t


class MocapShards(Dataset):
    """The rows of one split of one or more mocapforge dataset directories.

    dataset[i] -> (X[i], Y[i]); dataset[range(a, b)] (or slice, or a list of indices) -> (X, Y)
    of shape [n, x_dim], [n, y_dim], read with one h5py call per shard touched. With
    return_index=True a third tensor holds the global row numbers (int64).
    """

    def __init__(self, roots, split="train", return_index=False, extra=()):
        if isinstance(roots, (str, os.PathLike)):
            roots = [roots]
        self.roots = [os.fspath(r) for r in roots]
        self.split = split
        self.return_index = return_index
        self.extra = tuple(extra)  # per-row datasets returned after X and Y, e.g. ("P",) for pfnn
        self.paths, self.root_of, rows = [], [], []
        dims = set()
        for root_index, root in enumerate(self.roots):
            manifest_path = os.path.join(root, "manifest.json")
            if not os.path.exists(manifest_path):  # docs/format.md: complete iff the manifest exists
                raise FileNotFoundError(f"{manifest_path}: no manifest; the dataset is not built or not complete")
            with open(manifest_path, encoding="utf-8") as f:
                manifest = json.load(f)
            if manifest.get("format") != "mocapforge-dataset" or manifest.get("format_version") != 1:
                raise ValueError(f"{manifest_path}: not a mocapforge dataset of format_version 1")
            dims.add((manifest["layout"]["name"], manifest["layout"]["x_dim"], manifest["layout"]["y_dim"]))
            for shard in manifest["shards"]:
                if shard["split"] == split:
                    self.paths.append(os.path.join(root, shard["name"]))
                    self.root_of.append(root_index)  # clip ids are per directory
                    rows.append(int(shard["rows"]))
        if len(dims) != 1:
            raise ValueError(f"the directories have different layouts: {sorted(dims)}")
        self.layout_name, self.x_dim, self.y_dim = dims.pop()
        self.rows = rows
        self.starts = np.cumsum([0] + rows)  # global row number of each shard's first row
        self._files, self._pid = None, None  # per-process h5py handles, opened on first use
        self._chunk_rows = None
        self.ring = 0  # shared result buffers reused per worker (make_loader sets it; see _output)

    # --- sizes and metadata (no handle is kept: safe before the DataLoader forks) -------------
    def __len__(self):
        return int(self.starts[-1])

    def chunk_rows(self):
        """Rows per HDF5 chunk of /X in each shard (the whole shard if /X is not chunked)."""
        if self._chunk_rows is None:
            self._chunk_rows = []
            for path, n in zip(self.paths, self.rows):
                with h5py.File(path, "r") as f:  # metadata only, closed at once
                    chunks = f["X"].chunks
                self._chunk_rows.append(int(chunks[0]) if chunks else max(n, 1))
        return self._chunk_rows

    def blocks(self):
        """Chunk-aligned row blocks [start, stop) in global row numbers, each inside one shard."""
        out = []
        for start, n, chunk in zip(self.starts, self.rows, self.chunk_rows()):
            for a in range(0, n, chunk):
                out.append((int(start + a), int(start + min(a + chunk, n))))
        return out

    def layout(self):
        """The layout JSON of the shards (dict with "x" and "y" block lists)."""
        if not self.paths:
            raise ValueError(f"no {self.split} shards in {self.roots}")
        with h5py.File(self.paths[0], "r") as f:
            return json.loads(f.attrs["layout"])

    def norm(self):
        """(X_mean, X_std, Y_mean, Y_std) as float32 tensors: raw = normalised * std + mean."""
        with h5py.File(self.paths[0], "r") as f:
            return tuple(torch.from_numpy(f["norm"][k][:]) for k in ("X_mean", "X_std", "Y_mean", "Y_std"))

    # --- per-process file handles ---------------------------------------------------------------
    def open(self):
        """Opens this process's handles (once per process; a forked copy reopens its own)."""
        if self._pid != os.getpid():
            # rdcc_nbytes=0: no chunk cache. A shard's chunk (just under 1 MiB) fits h5py's default
            # 1 MiB cache, so HDF5 would read every chunk into a freshly allocated cache slot and
            # copy it out; without the cache it reads an uncompressed block straight into our
            # buffer: ~10x less CPU per row (bench/read/). Whole blocks need no cache anyway.
            self._files = [h5py.File(p, "r", rdcc_nbytes=0) for p in self.paths]
            self._pid = os.getpid()

    def close(self):
        if self._files is not None and self._pid == os.getpid():
            for f in self._files:
                f.close()
        self._files, self._pid = None, None

    def __getstate__(self):  # pickled for "spawn" workers: never ship an open handle
        state = self.__dict__.copy()
        state["_files"], state["_pid"] = None, None
        return state

    # --- reading ----------------------------------------------------------------------------
    def __getitem__(self, index):
        self.open()
        if isinstance(index, (int, np.integer)):
            i = int(index) + (len(self) if index < 0 else 0)
            if not 0 <= i < len(self):
                raise IndexError(index)
            out = self._read_rows(np.array([i], dtype=np.int64))
            return tuple(t[0] for t in out)
        if isinstance(index, slice):
            index = range(*index.indices(len(self)))
        if isinstance(index, range) and index.step == 1:
            rows = np.arange(index.start, index.stop, dtype=np.int64)
        else:
            rows = np.asarray(index, dtype=np.int64).ravel()
        return self._read_rows(rows)

    def _read_rows(self, rows):
        """Rows in the order given: one hyperslab read per run of consecutive rows (per dataset),
        into one buffer, then a gather. A chunk block is a single run: one read, no gather."""
        if rows.size and (rows.min() < 0 or rows.max() >= len(self)):
            raise IndexError(f"row numbers outside [0, {len(self)})")
        unique, inverse = np.unique(rows, return_inverse=True)
        shard = np.searchsorted(self.starts, unique, side="right") - 1
        cut = np.nonzero((np.diff(unique) != 1) | (np.diff(shard) != 0))[0] + 1
        names = ("X", "Y") + self.extra
        files = self._files[0] if self._files else None
        if files is None:  # a split without shards
            shapes, dtypes = [(0, self.x_dim), (0, self.y_dim)] + [(0,)] * len(self.extra), [np.float32] * len(names)
        else:
            shapes = [(unique.size,) + files[name].shape[1:] for name in names]
            dtypes = [files[name].dtype for name in names]
        in_order = unique.size == rows.size and np.array_equal(unique, rows)
        if in_order:  # read straight into the result: no gather follows
            out = [_output(shape, dtype, self.ring) for shape, dtype in zip(shapes, dtypes)]
            bufs = [t.numpy() for t in out]
        else:
            bufs = [np.empty(shape, dtype) for shape, dtype in zip(shapes, dtypes)]
        for a, b in zip(np.r_[0, cut], np.r_[cut, unique.size]):
            f = self._files[shard[a]]
            lo = int(unique[a] - self.starts[shard[a]])
            for name, buf in zip(names, bufs):
                f[name].read_direct(buf, np.s_[lo:lo + b - a], np.s_[a:b])
        if not in_order:  # gather into the order asked (in a worker: into shared memory)
            out = [_output((rows.size,) + buf.shape[1:], buf.dtype, self.ring) for buf in bufs]
            for buf, t in zip(bufs, out):
                np.take(buf, inverse, axis=0, out=t.numpy())
        if self.return_index:
            out.append(torch.from_numpy(rows.copy()))
        return tuple(out)

    def row_keys(self):
        """(source, clip, mirrored, terrain, frame) of every row, in global row order (numpy arrays;
        source is the index of the row's dataset directory, since clip ids are per directory)."""
        keys = {name: [] for name in ("clip", "mirrored", "terrain", "frame")}
        source = []
        for path, root_index, n in zip(self.paths, self.root_of, self.rows):
            with h5py.File(path, "r") as f:  # small contiguous datasets, read whole; closed at once
                for name in keys:
                    keys[name].append(f[name][:].astype(np.int64))
            source.append(np.full(n, root_index, dtype=np.int64))
        cat = (lambda parts: np.concatenate(parts) if parts else np.zeros(0, np.int64))
        return (cat(source),) + tuple(cat(keys[name]) for name in ("clip", "mirrored", "terrain", "frame"))


class ChunkBlockSampler(Sampler):
    """Yields groups of `group` chunk-aligned row blocks, as arrays of global row numbers.

    The blocks are permuted with torch.Generator(seed + epoch), cut into consecutive groups of
    `group` blocks, and (with shuffle) the rows of each group are permuted with the same
    generator: so one item is ~group x chunk rows from `group` random places of the dataset, in
    random order. The order is the same for the same (seed, epoch) whatever the number of
    workers; set_epoch() changes it. Every row is in exactly one item per epoch. The sampler
    runs in the main process and only draws numbers; the workers read (one hyperslab per block)
    and gather the rows in this order (MocapShards._read_rows).
    """

    def __init__(self, dataset, shuffle=True, seed=0, group=4):
        self.blocks = dataset.blocks()
        self.shuffle, self.seed, self.epoch, self.group = shuffle, int(seed), 0, int(group)

    def set_epoch(self, epoch):
        self.epoch = int(epoch)

    def order(self):
        """The block order of this epoch (list of block indices)."""
        if not self.shuffle:
            return list(range(len(self.blocks)))
        g = torch.Generator().manual_seed(self.seed + self.epoch)
        return torch.randperm(len(self.blocks), generator=g).tolist()

    def __iter__(self):
        order = self.order()
        g = torch.Generator().manual_seed(self.seed + self.epoch + 1_000_003)
        for a in range(0, len(order), self.group):
            rows = np.concatenate([np.arange(*self.blocks[b], dtype=np.int64) for b in order[a:a + self.group]])
            if self.shuffle:
                rows = rows[torch.randperm(rows.size, generator=g).numpy()]
            yield rows

    def __len__(self):
        return -(-len(self.blocks) // self.group)


class SequenceSampler(Sampler):
    """Yields windows of `length` rows of one clip, mirrored flag and terrain variant with
    consecutive frames (from /clip, /mirrored, /terrain, /frame), as arrays of global row numbers
    in frame order, `batch` windows at a time ([batch, length] int64: dataset[w] reads them and
    x.view(batch, length, -1) makes sequences). Windows start every `stride` rows of a run
    (default: length, no overlap); a run shorter than length gives none. Seeded order as in
    ChunkBlockSampler; the rows of a window are stored contiguously (the shards keep a clip's
    rows per variant by frame), so each window is one hyperslab read.
    """

    def __init__(self, dataset, length, batch, stride=None, shuffle=True, seed=0, drop_last=True):
        self.length, self.batch, self.drop_last = int(length), int(batch), drop_last
        self.shuffle, self.seed, self.epoch = shuffle, int(seed), 0
        source, clip, mirrored, terrain, frame = dataset.row_keys()
        order = np.lexsort((frame, terrain, mirrored, clip, source))  # by sequence, then by frame
        same = np.ones(max(order.size - 1, 0), dtype=bool)
        for key in (source, clip, mirrored, terrain):
            same &= np.diff(key[order]) == 0
        same &= np.diff(frame[order]) == 1
        cut = np.nonzero(~same)[0] + 1
        starts = [a + o for a, b in zip(np.r_[0, cut], np.r_[cut, order.size])
                  for o in range(0, b - a - self.length + 1, int(stride or length))]
        self.windows = (order[np.asarray(starts, dtype=np.int64)[:, None] + np.arange(self.length)]
                        if starts else np.zeros((0, self.length), np.int64))
        self.runs = cut.size + 1 if order.size else 0

    def set_epoch(self, epoch):
        self.epoch = int(epoch)

    def __iter__(self):
        n = len(self.windows)
        if self.shuffle:
            perm = torch.randperm(n, generator=torch.Generator().manual_seed(self.seed + self.epoch)).numpy()
        else:
            perm = np.arange(n)
        for a in range(0, len(self) * self.batch, self.batch):
            yield self.windows[perm[a:a + self.batch]]

    def __len__(self):
        n = len(self.windows)
        return n // self.batch if self.drop_last else -(-n // self.batch)


def worker_init_fn(worker_id):
    """DataLoader worker start: one thread, and this worker's own h5py handles."""
    torch.set_num_threads(1)
    get_worker_info().dataset.open()


def make_loader(dataset, seed=0, workers=0, shuffle=True, multiprocessing_context=None, sampler=None, group=4,
                reuse_buffers=True):
    """A DataLoader whose items are the shuffled rows of `group` chunk blocks (x [n, x_dim],
    y [n, y_dim]; ChunkBlockSampler), or what `sampler` yields (e.g. a SequenceSampler's windows).

    batch_size=None: the sampler's row arrays go to dataset[rows] as they are, so each worker
    reads whole chunks and does the shuffling gather itself, into shared memory; the main
    process only cuts batches (batches()). Workers persist across epochs (sampler.set_epoch
    still applies: the sampler runs in the main process). Items come back in sampler order
    whatever the worker count.

    reuse_buffers (with workers): each worker writes its items into a ring of 6 shared-memory
    buffers, reused in turn (what makes workers faster than none, see _output). Consume items
    as they come (a training step per batch, as batches() and the examples do); to keep an item
    or batch beyond the next few, clone() it, or pass reuse_buffers=False.
    """
    dataset.ring = 6 if reuse_buffers and workers > 0 else 0
    if workers > 0:
        dataset.close()  # no handle of this process may be inherited by the forked workers
    sampler = sampler if sampler is not None else ChunkBlockSampler(dataset, shuffle=shuffle, seed=seed, group=group)
    return DataLoader(dataset, sampler=sampler,
                      batch_size=None, num_workers=workers,
                      worker_init_fn=worker_init_fn if workers > 0 else None,
                      persistent_workers=workers > 0,
                      multiprocessing_context=multiprocessing_context if workers > 0 else None)


def batches(items, batch_size, drop_last=True):
    """Cuts the loader's items (already shuffled rows, see ChunkBlockSampler) into mini-batches
    of batch_size rows: views of the items, except one batch per item that joins the rest of
    the previous item to its start. Every row is yielded once, except that drop_last drops the
    final partial batch (< batch_size rows). Costs the main process almost nothing."""
    rest = None
    for item in items:
        if rest is not None:
            need = batch_size - rest[0].shape[0]
            head = tuple(torch.cat([r, t[:need]]) for r, t in zip(rest, item))
            item = tuple(t[need:] for t in item)
            if head[0].shape[0] < batch_size:
                rest = head
                continue
            yield head
        n = item[0].shape[0]
        full = n - n % batch_size
        for a in range(0, full, batch_size):
            yield tuple(t[a:a + batch_size] for t in item)
        rest = tuple(t[full:] for t in item) if full < n else None
    if rest is not None and not drop_last:
        yield rest
