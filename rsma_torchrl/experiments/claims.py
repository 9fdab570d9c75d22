"""The paper's claims (docs/system_model.md section 8) checked against a profile's aggregated run tables.

Every claim is judged on the final deterministic evaluation of each run, with 95 % t intervals over
seeds; method comparisons are paired by seed (the same seed is the same fixed layout).
"""

from __future__ import annotations

from pathlib import Path

from rsma_torchrl.analysis.stats import mean_ci, paired_difference, summarize
from rsma_torchrl.experiments.aggregate import read_csv

PAPER_GAIN = 0.473


def num(x: float) -> str:
    """Three significant digits without exponents for the magnitudes of this model (rewards, eta, gains)."""
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def fmt(stats: dict, scale: float = 1.0, unit: str = "") -> str:
    """``mean ± half-width`` (95 % CI) with the number of values."""
    mean = stats["mean"] * scale
    if stats["n"] < 2:
        return f"{num(mean)}{unit} (n = 1)"
    half = (stats["ci_high"] - stats["mean"]) * scale
    return f"{num(mean)}{unit} ± {num(half)} (n = {stats['n']})"


def _claim(claim: str, figure: str, measured: str, holds: bool, note: str = "") -> dict:
    return {"claim": claim, "figure": figure, "measured": measured, "holds": "yes" if holds else "no",
            "note": note}


def _significance(diff: dict) -> str:
    if diff["n"] < 2:
        return "one pair: no interval"
    if diff["ci_low"] > 0:
        return "difference significant at 95 %"
    if diff["ci_high"] < 0:
        return "opposite difference significant at 95 %"
    return "95 % CI of the difference includes 0"


def method_claims(rows: list[dict]) -> list[dict]:
    """GDRS's final reward above PPORS, DQNRS and GDRS-Random (Fig. 3), with the reference policies beside."""
    gdrs = mean_ci([r["return"] for r in rows if r["method"] == "gdrs"])
    out = []
    for other, label in (("ppors", "PPORS"), ("dqnrs", "DQNRS"), ("gdrs_random", "GDRS-Random")):
        theirs = mean_ci([r["return"] for r in rows if r["method"] == other])
        diff = paired_difference(rows, "return", {"method": "gdrs"}, {"method": other})
        out.append(_claim(f"GDRS reward > {label}", "fig3_methods",
                          f"GDRS {fmt(gdrs)} vs {label} {fmt(theirs)}; paired diff {fmt(diff)}",
                          diff["mean"] > 0, _significance(diff)))
    for ref in ("hover", "centroid", "dp"):
        values = [r["return"] for r in rows if r["method"] == ref]
        if values:
            diff = paired_difference(rows, "return", {"method": "gdrs"}, {"method": ref})
            out.append(_claim(f"(reference) GDRS reward vs {ref}", "fig3_methods",
                              f"{ref} {fmt(mean_ci(values))}; GDRS - {ref} {fmt(diff)}", diff["mean"] > 0,
                              "not a paper claim: how far the agents are from the reference solvers"))
    return out


def best_value_claim(rows: list[dict], figure: str, key: str, best, label: str, by: str | None = None) -> list[dict]:
    """``best`` of ``key`` gives the highest mean reward (per value of ``by`` when given)."""
    out = []
    for group in sorted({r[by] for r in rows}) if by else [None]:
        sub = [r for r in rows if by is None or r[by] == group]
        stats = sorted(summarize(sub, [key], "return"), key=lambda s: -s["mean"])
        winner, runner_up = stats[0], stats[1]
        where = f" ({by.split('.')[-1]} = {group})" if by else ""
        measured = "; ".join(f"{label} {s[key]:g}: {fmt(s)}" for s in sorted(stats, key=lambda s: s[key]))
        other = runner_up[key] if winner[key] == best else winner[key]
        diff = paired_difference(sub, "return", {key: best}, {key: other})
        note = (f"best: {label} = {winner[key]:g}; paired {label} {best:g} - {label} {other:g}: {fmt(diff)}, "
                + _significance(diff))
        out.append(_claim(f"{label} = {best:g} gives the best reward{where}", figure, measured,
                          winner[key] == best, note))
    return out


def rising_claim(rows: list[dict], figure: str, key: str, label: str, method: str = "gdrs",
                 where: dict | None = None) -> dict:
    """``method``'s eta rises with ``key``: means increase step by step; the paired change from the lowest
    to the highest value is reported with its interval."""
    where = where or {}
    sub = [r for r in rows if r["method"] == method and all(r[k] == v for k, v in where.items())]
    stats = sorted(summarize(sub, [key], "eta"), key=lambda s: s[key])
    means = [s["mean"] for s in stats]
    rising = all(b > a for a, b in zip(means, means[1:]))
    low, high = stats[0][key], stats[-1][key]
    diff = paired_difference(sub, "eta", {key: high}, {key: low})
    cond = "".join(f", {k.split('.')[-1]} = {v:.7g}" if isinstance(v, int | float) else f", {k.split('.')[-1]} = {v}"
                   for k, v in where.items())
    measured = (" -> ".join(f"{num(s['mean'])}" for s in stats)
                + f" kbit/J; paired change {low:.7g} -> {high:.7g}: {fmt(diff)}")
    steps = "means rise at every step" if rising else "means do not rise at every step"
    return _claim(f"eta rises with {label} ({method}{cond})", figure, measured, rising,
                  f"{steps}; {_significance(diff)} (lowest to highest)")


def access_claim(rows: list[dict]) -> dict:
    """RSMA (GDRS) > NOMA (GDNO) > FDMA (GDFD) in eta over every N, paired by (seed, N)."""
    pair = ("seed", "env.num_slots")
    rsma_noma = paired_difference(rows, "eta", {"method": "gdrs"}, {"method": "gdno"}, pair_on=pair)
    noma_fdma = paired_difference(rows, "eta", {"method": "gdno"}, {"method": "gdfd"}, pair_on=pair)
    means = {m: mean_ci([r["eta"] for r in rows if r["method"] == m]) for m in ("gdrs", "gdno", "gdfd")}
    measured = (f"RSMA {fmt(means['gdrs'])}, NOMA {fmt(means['gdno'])}, FDMA {fmt(means['gdfd'])} kbit/J; "
                f"RSMA - NOMA {fmt(rsma_noma)}, NOMA - FDMA {fmt(noma_fdma)}")
    note = ("with equal mu = (0.5, 0.5) RSMA's rates equal NOMA's exactly (docs/system_model.md section 9), "
            "so RSMA - NOMA is training noise; " + _significance(rsma_noma) + " (RSMA - NOMA), "
            + _significance(noma_fdma) + " (NOMA - FDMA)")
    return _claim("RSMA > NOMA > FDMA (eta, over N)", "fig7_subslots", measured,
                  rsma_noma["mean"] > 0 and noma_fdma["mean"] > 0, note)


def gain_claim(rows: list[dict], f_uav: float = 500.0, bandwidth: float = 1e5) -> dict:
    """GDRS's eta gain over PPORS at f_u = 500, B = 0.1 MHz (the paper: about 47.3 %), paired by seed."""
    where = {"env.f_uav": f_uav, "env.bandwidth_hz": bandwidth}
    gain = paired_difference(rows, "eta", {"method": "gdrs", **where}, {"method": "ppors", **where}, relative=True)
    within = gain["n"] >= 2 and gain["ci_low"] <= PAPER_GAIN <= gain["ci_high"]
    return _claim("GDRS's eta about 47.3 % above PPORS at f_u = 500, B = 0.1 MHz", "fig9_fu_b",
                  f"gain {fmt(gain, 100, ' %')}", gain["mean"] > 0,
                  f"GDRS above PPORS: {'yes' if gain['mean'] > 0 else 'no'}; 47.3 % inside the 95 % CI: "
                  f"{'yes' if within else 'no'}")


ACCESS = ("rsma", "noma", "fdma")
# the optimum profile's figures: (x, its label, the column of panels or None) of each trend claim
OPTIMUM_TRENDS = {
    "fig6_power": [("env.p_max_mw", "P_max", "env.num_gts")],
    "fig7_subslots": [("env.num_slots", "N", None)],
    "fig8_task": [("env.task_data_range_mid", "task data size", None)],
    "fig9_fu_b": [("env.f_uav", "f_u", "env.bandwidth_hz"), ("env.bandwidth_hz", "B", "env.f_uav")],
}


def optimum_access_claims(rows: list[dict], figure: str, grid: list[str]) -> list[dict]:
    """RSMA > NOMA > FDMA in the DP optimum's eta: the paired difference (same layout, same grid point) at each
    grid point, counted, and over all of them."""
    out = []
    for better, worse in (("rsma", "noma"), ("noma", "fdma")):
        points = sorted({tuple(r[k] for k in grid) for r in rows})
        diffs = [paired_difference([r for r in rows if tuple(r[k] for k in grid) == point], "eta",
                                   {"env.access": better}, {"env.access": worse}, relative=True) for point in points]
        above = sum(d["ci_low"] > 0 for d in diffs)
        below = sum(d["ci_high"] < 0 for d in diffs)
        pooled = paired_difference(rows, "eta", {"env.access": better}, {"env.access": worse}, relative=True,
                                   pair_on=("seed", *grid))
        largest = max(abs(d["mean"]) for d in diffs)
        out.append(_claim(f"{better.upper()} > {worse.upper()} (eta of the optimum)", figure,
                          f"relative difference over all {len(points)} grid points x layouts {fmt(pooled, 100, ' %')}; "
                          f"largest mean at a point {100 * largest:.3g} %",
                          above == len(points),
                          f"significantly above at {above}, below at {below} of {len(points)} grid points (5 layouts "
                          "each, paired)"))
    return out


TIE = 1e-6  # relative steps of eta below this are float32 noise of the replayed optimum, neither rise nor fall


def _per_layout_trend(rows: list[dict], key: str, where: dict) -> str:
    """How many layouts' eta rises at every step of ``key``, and how many never falls (the optimum is exact, so
    a layout's trend is a fact, not a sample)."""
    sub = [r for r in rows if all(r[k] == v for k, v in where.items())]
    trends = []
    for seed in sorted({r["seed"] for r in sub}):
        etas = [r["eta"] for r in sorted((r for r in sub if r["seed"] == seed), key=lambda r: r[key])]
        steps = [b - a for a, b in zip(etas, etas[1:])]
        trends.append((all(s > TIE * abs(a) for s, a in zip(steps, etas)),
                       all(s >= -TIE * abs(a) for s, a in zip(steps, etas))))
    rising, never_falls = sum(t[0] for t in trends), sum(t[1] for t in trends)
    return f"per layout: rises at every step on {rising} of {len(trends)}, never falls on {never_falls}"


def optimum_claims(rows: list[dict], figure: str) -> list[dict]:
    """The paper's system claims of ``figure`` judged on the DP optimum (the optimum profile's table): each trend
    per access scheme (and panel), then the access ordering."""
    out = []
    for key, label, panel in OPTIMUM_TRENDS[figure]:
        for access in ACCESS:
            for value in sorted({r[panel] for r in rows}) if panel else [None]:
                where = {"env.access": access, **({panel: value} if panel else {})}
                claim = rising_claim(rows, figure, key, label, method="dp", where=where)
                out.append(claim | {"note": f"{claim['note']}; {_per_layout_trend(rows, key, where)}"})
    grid = sorted({k for key, _, panel in OPTIMUM_TRENDS[figure] for k in (key, panel) if k})
    return out + optimum_access_claims(rows, figure, grid)


def check_claims(results_dir: str | Path) -> list[dict]:
    """Every claim whose figure's table ``<results_dir>/<figure>.csv`` exists, in the paper's order; on the
    optimum profile's tables (every run the DP's), the system claims at the optimum."""
    results_dir = Path(results_dir)

    def table(name: str) -> list[dict] | None:
        path = results_dir / f"{name}.csv"
        return read_csv(path) if path.is_file() else None

    optimum = [(name, rows) for name in OPTIMUM_TRENDS if (rows := table(name)) is not None]
    if optimum and all(r["method"] == "dp" for _, rows in optimum for r in rows):
        return [claim for name, rows in optimum for claim in optimum_claims(rows, name)]
    out = []
    if (rows := table("fig3_methods")) is not None:
        out += method_claims(rows)
    if (rows := table("fig4_lr")) is not None:
        out += best_value_claim(rows, "fig4_lr", "optim.lr_actor", 5e-4, "lr")
    if (rows := table("fig5_denoising")) is not None:
        out += best_value_claim(rows, "fig5_denoising", "actor.denoising_steps", 20, "T", by="env.num_gts")
    if (rows := table("fig6_power")) is not None:
        out.append(rising_claim(rows, "fig6_power", "env.p_max_mw", "P_max"))
    if (rows := table("fig7_subslots")) is not None:
        out.append(rising_claim(rows, "fig7_subslots", "env.num_slots", "N"))
        out.append(access_claim(rows))
    if (rows := table("fig8_task")) is not None:
        out.append(rising_claim(rows, "fig8_task", "env.task_data_range_mid", "task data size"))
    if (rows := table("fig9_fu_b")) is not None:
        for bandwidth in sorted({r["env.bandwidth_hz"] for r in rows}):
            out.append(rising_claim(rows, "fig9_fu_b", "env.f_uav", "f_u", where={"env.bandwidth_hz": bandwidth}))
        for f_uav in sorted({r["env.f_uav"] for r in rows}):
            out.append(rising_claim(rows, "fig9_fu_b", "env.bandwidth_hz", "B", where={"env.f_uav": f_uav}))
        out.append(gain_claim(rows))
    return out


def claims_markdown(claims: list[dict]) -> str:
    lines = ["| claim | figure | measured (mean ± 95 % CI half-width) | holds | note |", "|---|---|---|---|---|"]
    lines += [f"| {c['claim']} | {c['figure']} | {c['measured']} | {c['holds']} | {c['note']} |" for c in claims]
    return "\n".join(lines) + "\n"
