"""What a training run counts from batch to batch: frames, updates and episodes (per member), the episodes in
progress, the means of the update scalars between two logs, the loop's pending updates and the evaluation and
checkpoint schedule; and its part of a checkpoint."""

from __future__ import annotations

import time
from typing import Any

from tensordict import TensorDictBase

from rsma_torchrl.trainers.episodes import EpisodeTracker


class RunState:
    """The counters count per member (every member takes each update); ``episodes`` is the number every member
    has finished. ``wall_s`` spans every process the run was resumed through."""

    def __init__(self, num_envs: int, population: int) -> None:
        self.num_envs, self.population = num_envs, population
        self.counters = {"frames": 0, "updates": 0, "episodes": 0}
        self.member_episodes = [0] * population
        self.loop: dict[str, float] = {"pending_updates": 0.0}  # the off-policy loop's fractional updates
        self.tracker = EpisodeTracker(num_envs * population)
        self.update_sums: list[dict[str, float]] = [{} for _ in range(population)]
        self.update_count = 0
        self.last_eval = self.last_checkpoint = 0
        self.wall_before = 0.0  # training wall time of the processes this run resumed from
        self.start_clock()

    def start_clock(self) -> None:
        """Start this process's clock and speeds from the counters as they stand."""
        self.start, self.start_counts = time.perf_counter(), dict(self.counters)

    def count_batch(self, batch: TensorDictBase) -> list[tuple[int, dict[str, float], bool]]:
        """Count a collector batch; each episode it finished as (member, metrics, whether every member has now
        finished one more)."""
        self.counters["frames"] += batch.numel() // self.population
        finished = []
        for env, episode in self.tracker.update(batch):
            member = env // self.num_envs
            self.member_episodes[member] += 1
            advanced = min(self.member_episodes) > self.counters["episodes"]
            if advanced:
                self.counters["episodes"] += 1
            finished.append((member, episode, advanced))
        return finished

    def count_update(self, scalars: list[dict[str, float]], log_interval: int
                     ) -> tuple[list[dict[str, float]], dict[str, float]] | None:
        """Count one gradient step; every ``log_interval`` steps, each member's means of its scalars since the last
        and the speeds (then the sums start anew), else None."""
        self.counters["updates"] += 1
        self.update_count += 1
        for sums, member_scalars in zip(self.update_sums, scalars):
            for key, value in member_scalars.items():
                sums[key] = sums.get(key, 0.0) + value
        if self.update_count < log_interval:
            return None
        elapsed = time.perf_counter() - self.start
        speeds = {f"speed/{name}_per_s": (self.counters[key] - self.start_counts[key]) / elapsed
                  for name, key in (("env_steps", "frames"), ("updates", "updates"))}
        means = [{f"update/{k}": v / self.update_count for k, v in sums.items()} for sums in self.update_sums]
        self.update_sums, self.update_count = [{} for _ in range(self.population)], 0
        return means, speeds

    def logged_steps(self, member: int) -> dict[str, int]:
        """The step each family of member ``member``'s curves is logged at, as the counters stand."""
        counters = self.counters
        return {"train": self.member_episodes[member], "eval": counters["episodes"], "update": counters["updates"],
                "speed": counters["updates"]}

    def crossed(self, last: int, every: int) -> bool:
        """Whether the episode count has passed a multiple of ``every`` since ``last``: the schedule is
        absolute (the first batch end at or after each multiple), so an extra evaluation or checkpoint, as a
        run's end makes, does not shift the later ones, and a run resumed from a budget that is a multiple of
        ``every`` evaluates where the uninterrupted run does, also when a batch holds several episodes (PPO)."""
        return self.counters["episodes"] // every > last // every

    def wall_s(self) -> float:
        """Wall time of the whole run so far, over every process it was resumed through."""
        return self.wall_before + time.perf_counter() - self.start

    def entries(self) -> dict[str, Any]:
        """Its part of a checkpoint (``checkpoint.RESUME_SCHEMA`` names every entry of a full one)."""
        return {"counters": dict(self.counters), "member_episodes": list(self.member_episodes),
                "loop": dict(self.loop), "tracker": self.tracker.state_dict(),
                "update_sums": [dict(sums) for sums in self.update_sums], "update_count": self.update_count,
                "last_eval": self.last_eval, "last_checkpoint": self.last_checkpoint, "wall_s": self.wall_s()}

    def load(self, saved: dict[str, Any]) -> None:
        """Restore ``entries`` from a checkpoint."""
        self.counters = dict(saved["counters"])
        self.member_episodes = list(saved["member_episodes"])
        self.loop = dict(saved["loop"])
        self.tracker.load_state_dict(saved["tracker"])
        self.update_sums, self.update_count = [dict(sums) for sums in saved["update_sums"]], saved["update_count"]
        self.last_eval, self.last_checkpoint = saved["last_eval"], saved["last_checkpoint"]
        self.wall_before = saved.get("wall_s", 0.0)
        self.start_clock()
