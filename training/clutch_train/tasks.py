"""What each network learns: its cloud, its point features, which grasps and which label."""

from dataclasses import dataclass

import numpy as np

from .data import Target


@dataclass(frozen=True)
class Task:
    """One network to train."""

    name: str
    kind: str  # "scorer", "vae" or "merged"
    cloud: str  # "object" or "scene"
    mask: bool  # the target mask as a fourth point feature
    description: str

    def features(self) -> int:
        return 4 if self.mask else 3

    def points(self, t: Target) -> np.ndarray:
        if self.cloud == "object":
            return t.object_points
        if self.mask:
            return np.concatenate([t.scene_points, t.mask[:, None]], axis=1)
        return t.scene_points

    def groups(self, t: Target) -> dict:
        return t.object_groups if self.cloud == "object" else t.scene_groups

    def examples(self, t: Target):
        """(indices of the grasps used, their labels) for a scorer; positives for a VAE."""
        if self.kind == "vae":
            idx = np.flatnonzero(t.success == 1)
            return idx, np.ones(len(idx), np.float32)
        if self.name in ("evaluator", "evaluator_merged"):
            idx = np.flatnonzero(t.category <= 2)
            return idx, t.success[idx]
        if self.name == "collision_net":
            return t.balanced, t.collides[t.balanced]
        idx = np.arange(len(t.success))
        return idx, t.success * (1.0 - t.collides)


TASKS = {
    t.name: t
    for t in [
        Task("sampler", "vae", "object", False, "VAE grasp sampler on the target's points"),
        Task("evaluator", "scorer", "object", False, "grasp evaluator P(S | X_o, g)"),
        Task("collision_net", "scorer", "scene", False, "CollisionNet P(C | X, g)"),
        Task("single_stage", "scorer", "scene", True, "single-stage P(S, ¬C | X, g), target mask as a feature"),
        Task("sampler_agnostic", "vae", "scene", False, "instance-agnostic VAE sampler on the scene crop"),
        Task("single_stage_agnostic", "scorer", "scene", False, "instance-agnostic P(S, ¬C | X, g), no mask"),
        Task("evaluator_merged", "merged", "object", False, "the paper's merged-cloud evaluator (reference form)"),
    ]
}
