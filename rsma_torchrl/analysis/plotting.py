"""Matplotlib figures: the 3D UAV trajectory over the GT layout."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402  (matplotlib's own dependency)


def save_png(fig, path: str | Path, **kwargs) -> None:
    """Save ``fig`` as a 256-colour palette PNG: line plots look the same at about a third of the bytes,
    which keeps the committed figures small."""
    fig.savefig(path, format="png", **kwargs)
    image = Image.open(path)
    image.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
        path, optimize=True)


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
        save_png(fig, path, dpi=120)
        plt.close(fig)


def plot_diagnosis(report: dict, path: str | Path) -> None:
    """``trainers.diagnosis.diagnose_member``'s report: critic error against Q*, per-branch agreement with the
    optimum and policy entropy over training (one point per snapshot), and the final return lost per branch."""
    points = report["over_training"]
    episodes = [p["episodes"] for p in points]
    sources = [name for name in ("dp_path", "replay") if name in points[0]]
    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    for name in sources:
        if "critic" in points[0][name]:
            kind = points[0][name]["critic"]["kind"]
            axes[0].plot(episodes, [p[name]["critic"]["rmse"] for p in points], "o-", label=f"{name} RMSE")
            axes[0].plot(episodes, [p[name]["critic"]["bias"] for p in points], "s--", label=f"{name} bias")
            axes[0].set_title(f"critic {kind} - {kind}* (gamma = {report['gamma']:g})")
        if points[0][name]["entropy"] is not None:
            axes[2].plot(episodes, [p[name]["entropy"] for p in points], "o-", label=name)
    source = sources[-1]
    for branch in points[0][source]["agreement"]:
        axes[1].plot(episodes, [p[source]["agreement"][branch] for p in points], "o-", label=branch)
    axes[1].set_title(f"mode = optimum's option ({source} states)")
    axes[1].set_ylim(-0.05, 1.05)
    axes[2].set_title("policy entropy (nats)")
    lost = report["return_lost"]
    axes[3].bar(range(len(lost)), list(lost.values()))
    axes[3].set_xticks(range(len(lost)), list(lost), rotation=60)
    axes[3].set_title(f"return gained with the optimum's branch (agent {report['return']:.1f}, "
                      f"optimum {report['optimum']:.1f})", fontsize=9)
    for ax in axes[:3]:
        ax.set_xlabel("episodes")
        ax.legend(fontsize=7)
    fig.suptitle(f"{report['agent']}, layout seed {report['seed']}: {100 * report['optimality']:.1f} % of the optimum")
    fig.tight_layout()
    save_png(fig, path, dpi=110)
    plt.close(fig)


def plot_optimality_curves(curves: dict[str, list[list[tuple[int, float]]]], centroid: float, path: str | Path,
                           panel_of=lambda name: name, title: str = "", secondary=lambda name: False) -> None:
    """Learning curves in % of the DP optimum, one panel per ``panel_of(configuration name)`` (an agent): per
    configuration the mean over its layouts (members) of the deterministic evaluations,
    with the range over layouts shaded; the centroid heuristic and 100 % as lines. The curves that
    ``secondary(name)`` marks (e.g. references, other weights of a run) are dashed, without the range, and
    each panel's legend lies below it, so that many configurations stay readable."""
    agents = list(dict.fromkeys(panel_of(name) for name in curves))
    fig, axes = plt.subplots(1, len(agents), figsize=(5 * len(agents), 4.5), squeeze=False, sharey=True)
    for ax, agent in zip(axes[0], agents):
        for name, members in curves.items():
            if panel_of(name) != agent:
                continue
            length = min(len(member) for member in members)
            episodes = [step for step, _ in members[0][:length]]
            values = np.array([[100 * value for _, value in member[:length]] for member in members])
            label = f"{name} ({len(members)} layouts)"
            if secondary(name):
                ax.plot(episodes, values.mean(0), "--", lw=1, label=label)
                continue
            line, = ax.plot(episodes, values.mean(0), "o-", markersize=3, label=label)
            ax.fill_between(episodes, values.min(0), values.max(0), color=line.get_color(), alpha=0.15)
        ax.axhline(100, color="black", lw=1, label="DP optimum")
        ax.axhline(100 * centroid, color="grey", ls="--", lw=1, label=f"centroid ({100 * centroid:.1f} %)")
        ax.set_xlabel("training episodes")
        ax.set_title(agent)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    axes[0][0].set_ylabel("return, % of the DP optimum")
    fig.suptitle(title)
    save_png(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)
