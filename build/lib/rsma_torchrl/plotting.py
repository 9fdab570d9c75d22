"""Matplotlib figures: the 3D UAV trajectory over the GT layout."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_trajectory(traj: dict, path: str | Path, title: str = "UAV trajectory", ax=None) -> None:
    """GTs on the ground, the UAV path coloured by slot, and a ring where any GT offloaded in that slot.

    ``traj`` is ``rsma_torchrl.trainers.evaluation.trajectory``'s dict (several can share ``ax``).
    """
    own = ax is None
    if own:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    uav = np.asarray(traj["uav_position"])
    gts = np.asarray(traj["gt_position"])
    offload = np.asarray(traj["offload"]).any(-1)
    slots = np.arange(len(uav))
    ax.scatter(gts[:, 0], gts[:, 1], np.zeros(len(gts)), marker="^", s=80, c="k", label="GT")
    ax.plot(uav[:, 0], uav[:, 1], uav[:, 2], c="0.6", lw=0.8)
    points = ax.scatter(uav[:, 0], uav[:, 1], uav[:, 2], c=slots, cmap="viridis", s=12, label="UAV (by slot)")
    hit = uav[1:][offload]
    ax.scatter(hit[:, 0], hit[:, 1], hit[:, 2], facecolors="none", edgecolors="r", s=40, label="offloading slot")
    if "area" in traj:
        ax.set_xlim(0, traj["area"][0])
        ax.set_ylim(0, traj["area"][1])
        ax.set_zlim(0, traj["area"][2] * 1.05)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("h (m)")
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8)
    if own:
        fig.colorbar(points, ax=ax, shrink=0.6, label="slot")
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
