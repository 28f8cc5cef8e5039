"""Validation metrics on held-out scenes, with a fixed seed so reruns compare."""

import numpy as np
import torch

from .batches import batch, flat_inputs, usable
from .data import MINED
from .tasks import Task
from .train import forward_scores, vae_loss


def roc_auc(scores: np.ndarray, labels: np.ndarray) -> float:
    """Area under the ROC curve (probability a positive outranks a negative)."""
    pos, neg = scores[labels > 0.5], scores[labels <= 0.5]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    order = np.argsort(np.concatenate([pos, neg]), kind="stable")
    ranks = np.empty(len(order))
    ranks[order] = np.arange(1, len(order) + 1)
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


@torch.no_grad()
def validate(task: Task, model, val_set, config: dict) -> dict:
    """Metrics of `model` on the validation targets."""
    rng = np.random.default_rng(config["seed"] + 1)
    pool = usable(task, val_set)
    m = config["validation"]["grasps_per_target"]
    out = {"targets": len(pool)}
    if not pool:
        return out
    if task.kind == "vae":
        recon = []
        covered, precise = [], []
        n = config["validation"]["samples"]
        for i in range(0, len(pool), 8):
            chunk = pool[i : i + 8]
            b = batch(task, chunk, m, rng)
            recon.append(vae_loss(model, b, 0.0)[1].item())
            f = flat_inputs(task, chunk)
            _, _, glob = model.encoder(f["points"], f["ctr1"], f["idx1"], f["ctr2"], f["idx2"])
            z = torch.from_numpy(rng.standard_normal((len(chunk), n, model.latent)).astype(np.float32))
            _, t = model.decoder(glob.unsqueeze(1).expand(-1, n, -1), z)
            for k, tg in enumerate(chunk):
                pos = tg.grasps[(tg.success == 1) & (tg.category == 0)][:, :3, 3]
                d = np.linalg.norm(pos[:, None] - t[k].numpy()[None], axis=-1)
                covered.append(float((d.min(axis=1) < 0.02).mean()))
                precise.append(float((d.min(axis=0) < 0.02).mean()))
        out |= {
            "reconstruction_m": float(np.mean(recon)),
            "prior_coverage_2cm": float(np.mean(covered)),
            "prior_precision_2cm": float(np.mean(precise)),
        }
        return out
    scores, labels = [], []
    for i in range(0, len(pool), 8):
        chunk = pool[i : i + 8]
        b = batch(task, chunk, m, rng)
        logits = forward_scores(task, model, b, chunk, config)
        scores.append(torch.sigmoid(logits).flatten().numpy())
        labels.append(b["labels"].flatten().numpy())
    s, l = np.concatenate(scores), np.concatenate(labels)
    out |= {
        "accuracy": float(((s > 0.5) == (l > 0.5)).mean()),
        "roc_auc": roc_auc(s, l),
        "positive_rate": float((l > 0.5).mean()),
        "grasps": int(len(l)),
    }
    if task.learns_mined():
        out |= mined_metrics(task, model, pool, config)
    return out


@torch.no_grad()
def mined_metrics(task: Task, model, pool, config: dict) -> dict:
    """The scores of every mined proposal of the validation targets: the grasps the cascade
    asks the network about at run time, as opposed to the balanced draw above."""
    scores, labels = [], []
    for t in pool:
        idx, lab = task.examples(t)
        mined = t.category[idx] == MINED
        idx, lab = idx[mined], lab[mined]
        if len(idx) == 0:
            continue
        b = flat_inputs(task, [t])
        b["grasps"] = torch.from_numpy(t.grasps[idx][None])
        scores.append(torch.sigmoid(forward_scores(task, model, b, [t], config)).flatten().numpy())
        labels.append(lab)
    if not scores:
        return {}
    s, l = np.concatenate(scores), np.concatenate(labels)
    return {
        "mined_accuracy": float(((s > 0.5) == (l > 0.5)).mean()),
        "mined_roc_auc": roc_auc(s, l),
        "mined_positive_rate": float((l > 0.5).mean()),
        "mined_grasps": int(len(l)),
    }
