"""How much the SIC decoding order matters at the exact optimum: eta under decoding='optimal' (the env searches
every order each slot, and so does the DP) against Proposition 1's priority order and between access schemes,
paired by layout (seeds 0-4), from the committed tables of results/optimum/.

    python studies/decoding_at_the_optimum.py   # -> results/optimum/decoding_order_pairs.{csv,png}, and a table
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rsma_torchrl.analysis.stats import paired_difference
from rsma_torchrl.experiments.aggregate import read_csv, write_csv

OPTIMUM = Path(__file__).resolve().parents[1] / "results" / "optimum"
PRIORITY_BY_K = {2: "decoding_priority_k2", 3: "fig6_power", 4: "fig6_power"}  # P_max = 5 mW, N = 100 in each
OPTIMAL_BY_K = {2: "decoding_optimal_k2", 3: "decoding_optimal_noma", 4: "decoding_optimal_noma"}


def rows_of(name: str, k: int) -> list[dict]:
    """The rows of one table at K GTs, P_max = 5 mW (the default, where the table sweeps it)."""
    return [row for row in read_csv(OPTIMUM / f"{name}.csv")
            if int(row.get("env.num_gts", k)) == k
            and float(row.get("env.p_max_mw", 5.0)) == 5.0]


def comparisons() -> list[dict]:
    """One row per comparison: the relative eta difference a / b - 1 over the layouts, with its 95 % interval."""
    out = []

    def add(label: str, k: int, a: tuple[str, str], b: tuple[str, str]) -> None:
        (name_a, access_a), (name_b, access_b) = a, b
        rows = ([r | {"side": "a"} for r in rows_of(name_a, k) if r["env.access"] == access_a]
                + [r | {"side": "b"} for r in rows_of(name_b, k) if r["env.access"] == access_b])
        diff = paired_difference(rows, "eta", {"side": "a"}, {"side": "b"}, relative=True)
        eta = {(r["side"], r["seed"]): r["eta"] for r in rows}
        layouts = {f"layout_{s}": eta["a", s] / eta["b", s] - 1 for s in sorted({r["seed"] for r in rows})}
        out.append({"comparison": label, "num_gts": k}
                   | {key: diff[key] for key in ("mean", "ci_low", "ci_high", "n")} | layouts)

    add("rsma optimal - noma optimal", 2, (OPTIMAL_BY_K[2], "rsma"), (OPTIMAL_BY_K[2], "noma"))
    add("rsma optimal - rsma priority", 2, (OPTIMAL_BY_K[2], "rsma"), (PRIORITY_BY_K[2], "rsma"))
    add("rsma priority - noma priority", 2, (PRIORITY_BY_K[2], "rsma"), (PRIORITY_BY_K[2], "noma"))
    add("noma optimal - fdma", 2, (OPTIMAL_BY_K[2], "noma"), (PRIORITY_BY_K[2], "fdma"))
    for k in (2, 3, 4):
        add("noma optimal - noma priority", k, (OPTIMAL_BY_K[k], "noma"), (PRIORITY_BY_K[k], "noma"))
    return out


def plot(rows: list[dict], path: Path) -> None:
    """Each comparison's per-layout differences (dots) and their mean with the 95 % interval, in %."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, row in enumerate(rows):
        values = [100 * v for key, v in row.items() if key.startswith("layout_")]
        ax.scatter([i] * len(values), values, color="0.6", s=14, zorder=2)
        ax.errorbar(i, 100 * row["mean"], yerr=[[100 * (row["mean"] - row["ci_low"])],
                                                [100 * (row["ci_high"] - row["mean"])]], fmt="o", color="C0",
                    capsize=4, zorder=3)
    ax.axhline(0, color="k", linewidth=0.8)
    ax.set_xticks(range(len(rows)), [r["comparison"].replace(" - ", "\nvs ") + f"\nK = {r['num_gts']}" for r in rows],
                  fontsize=7)
    ax.set_ylabel("eta a / b - 1 (%)")
    ax.set_title("Decoding order at the exact optimum (5 layouts, P_max = 5 mW, N = 100)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    rows = comparisons()
    write_csv(rows, OPTIMUM / "decoding_order_pairs.csv")
    plot(rows, OPTIMUM / "decoding_order_pairs.png")
    print("| comparison | K | eta a / b - 1, mean [95 % CI] over layouts | n |")
    print("|---|---|---|---|")
    for row in rows:
        print(f"| {row['comparison']} | {row['num_gts']} | {100 * row['mean']:+.3f} % "
              f"[{100 * row['ci_low']:+.3f}, {100 * row['ci_high']:+.3f}] | {row['n']} |")


if __name__ == "__main__":
    main()
