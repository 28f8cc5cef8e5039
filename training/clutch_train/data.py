"""`clutch dataset` exports (docs/dataset-format.md) read into memory: each target's clouds
centred on the target's centroid, their grouping indices, and its labelled grasps."""

import json
import os
from dataclasses import dataclass

import numpy as np

from .grouping import group


@dataclass
class Target:
    """One exported target: centred clouds, grouping, grasps (centred frame) and labels."""

    scene: int
    centre: np.ndarray
    object_points: np.ndarray
    scene_points: np.ndarray
    mask: np.ndarray
    object_groups: dict
    scene_groups: dict
    grasps: np.ndarray
    success: np.ndarray
    collides: np.ndarray
    category: np.ndarray
    balanced: np.ndarray


def centre_of(object_points: np.ndarray) -> np.ndarray:
    """The centring point: the mean of the target's points, summed in order in f64 and rounded
    to f32 (planner/src/grasp/learned/cloud_input.rs computes the same)."""
    total = np.cumsum(object_points.astype(np.float64), axis=0)[-1]
    return (total / len(object_points)).astype(np.float32)


def centred_grasps(grasps: np.ndarray, centre: np.ndarray) -> np.ndarray:
    out = grasps.astype(np.float32).copy()
    out[:, :3, 3] -= centre
    return out


MINED = 4  # the category of the sampler's own proposals labelled by `clutch mine`
ROUNDS = (("mined.json", "mined_"), ("mined2.json", "mined2_"))  # `clutch mine`'s rounds: record, prefix


def mined_rounds(root: str, rounds: int = len(ROUNDS)) -> list[tuple[str, str]]:
    """The first `rounds` rounds of `clutch mine` finished on the dataset at `root` (their
    record written), in order, as (record, array prefix); a round after a missing one is not
    used."""
    done = []
    for record, prefix in ROUNDS[:rounds]:
        if not os.path.exists(os.path.join(root, record)):
            break
        done.append((record, prefix))
    return done


def load(root: str, specs: dict, mined: list[tuple[str, str]], limit: int | None = None, log=print) -> list[Target]:
    """Every target of the dataset at `root` (at most `limit`), grouped for the object and the
    scene encoders; grouping is cached next to the arrays. The grasps of each round of `clutch
    mine` in `mined` (from `mined_rounds`) follow the target's own as category 4."""
    with open(os.path.join(root, "manifest.json")) as f:
        manifest = json.load(f)
    entries = manifest["entries"][:limit] if limit else manifest["entries"]
    key = json.dumps([specs["object"], specs["scene"]], sort_keys=True)
    out = []
    for n, e in enumerate(entries):
        d = os.path.join(root, e["dir"])
        arr = lambda name: np.load(os.path.join(d, name))
        obj = arr("object_points.npy").astype(np.float32)
        centre = centre_of(obj)
        obj = obj - centre
        scene = arr("scene_points.npy").astype(np.float32) - centre
        cache = os.path.join(d, "groups.npz")
        groups = None
        if os.path.exists(cache):
            z = np.load(cache, allow_pickle=False)
            if str(z["key"]) == key:
                groups = {k: z[k] for k in z.files if k != "key"}
        if groups is None:
            og = group(obj, specs["object"])
            sg = group(scene, specs["scene"])
            groups = {f"o_{k}": v for k, v in og.items()} | {f"s_{k}": v for k, v in sg.items()}
            tmp = cache + ".part.npz"
            np.savez(tmp, key=np.array(key), **groups)
            os.replace(tmp, cache)
        grasps = arr("grasps.npy")
        success, collides, category = arr("success.npy"), arr("collides.npy"), arr("category.npy")
        for _, prefix in mined:
            g = arr(prefix + "grasps.npy").reshape(-1, 4, 4)
            grasps = np.concatenate([grasps, g])
            success = np.concatenate([success, arr(prefix + "success.npy")])
            collides = np.concatenate([collides, arr(prefix + "collides.npy")])
            category = np.concatenate([category, np.full(len(g), MINED, category.dtype)])
        out.append(
            Target(
                scene=int(e["scene_seed"]) % 100_000,
                centre=centre,
                object_points=obj,
                scene_points=scene,
                mask=(arr("scene_labels.npy") == e["target_label"]).astype(np.float32),
                object_groups={k[2:]: v for k, v in groups.items() if k.startswith("o_")},
                scene_groups={k[2:]: v for k, v in groups.items() if k.startswith("s_")},
                grasps=centred_grasps(grasps, centre),
                success=success.astype(np.float32),
                collides=collides.astype(np.float32),
                category=category,
                balanced=arr("balanced_collision.npy").astype(np.int64),
            )
        )
        if (n + 1) % 200 == 0:
            log(f"  loaded {n + 1}/{len(entries)} targets")
    return out


def split(targets: list[Target], every: int = 10):
    """Train/validation split by scene: every `every`-th scene is held out for validation."""
    train = [t for t in targets if t.scene % every != every - 1]
    val = [t for t in targets if t.scene % every == every - 1]
    return train, val
