"""Mini-batches: several clouds flattened into one point array with offset indices, and a
balanced draw of grasps per cloud."""

import numpy as np
import torch

from .data import MINED, Target
from .tasks import Task


def flat_inputs(task: Task, targets: list[Target]) -> dict:
    """Encoder inputs of several clouds as one flat batch (indices offset per cloud)."""
    pts, c1, i1, c2, i2 = [], [], [], [], []
    for b, t in enumerate(targets):
        p = task.points(t)
        g = task.groups(t)
        n, s1 = p.shape[0], len(g["ctr1"])
        pts.append(p)
        c1.append(g["ctr1"] + b * n)
        i1.append(g["idx1"] + b * n)
        c2.append(g["ctr2"] + b * s1)
        i2.append(g["idx2"] + b * s1)
    cat = lambda xs: torch.from_numpy(np.concatenate(xs))
    return {"points": cat(pts), "ctr1": cat(c1), "idx1": cat(i1), "ctr2": cat(c2), "idx2": cat(i2)}


def draw(task: Task, t: Target, m: int, rng: np.random.Generator, balance: bool, mined_share: float = 0.0):
    """`m` grasps of `t` for `task`: half positive, half negative when `balance`; with a
    `mined_share` (`Task.mined_share`), that share of the `m` is drawn from the mined proposals
    as they come (the labels the cascade's own grasps have at run time), the rest as before
    from the other grasps."""
    idx, labels = task.examples(t)
    lookup = dict(zip(idx.tolist(), labels.tolist()))
    picks = []
    if mined_share > 0:
        mined = t.category[idx] == MINED
        if mined.any():
            # A target whose only examples are mined (none of its own grasps is in this
            # task's categories) draws all of them there.
            k = int(round(m * mined_share)) if (~mined).any() else m
            picks.append(rng.choice(idx[mined], k))
            idx, labels, m = idx[~mined], labels[~mined], m - k
    pos, neg = idx[labels > 0.5], idx[labels <= 0.5]
    if m > 0 and balance and task.kind != "vae" and len(pos) and len(neg):
        k = m // 2
        picks += [rng.choice(pos, k), rng.choice(neg, m - k)]
    elif m > 0:
        picks.append(rng.choice(idx, m))
    pick = np.concatenate(picks)
    lab = np.array([lookup[j] for j in pick.tolist()], np.float32)
    return t.grasps[pick], lab


def usable(task: Task, targets: list[Target]) -> list[Target]:
    """Targets with something to learn from for `task`."""
    out = []
    for t in targets:
        idx, labels = task.examples(t)
        if len(idx) == 0:
            continue
        if task.kind != "vae" and (labels.max() < 0.5 or labels.min() > 0.5):
            continue
        out.append(t)
    return out


def batch(task: Task, targets: list[Target], m: int, rng, balance=True, mined_share: float = 0.0) -> dict:
    """A training batch: flat encoder inputs, grasps (B, M, 4, 4), labels (B, M); `mined_share`
    as in `draw`."""
    gs, ls = zip(*(draw(task, t, m, rng, balance, mined_share) for t in targets))
    out = flat_inputs(task, targets)
    out["grasps"] = torch.from_numpy(np.stack(gs))
    out["labels"] = torch.from_numpy(np.stack(ls))
    return out
