"""Aggregate a figure's multirun again, from its runs' curves.csv and eval.json (recipes/experiments.py does
this by itself when its jobs end), rebuild a part of the learning study, and check the paper's claims.

    python recipes/aggregate.py runs/experiments/fig6_power/quick/<date>        # -> results/quick/fig6_power.*
    python recipes/aggregate.py runs/experiments/fig6_power/quick/<date> --out /tmp/fig6
    python recipes/aggregate.py --claims results/quick      # -> results/quick/claims.{csv,md}
    python recipes/aggregate.py --study final               # -> results/learning/final/{runs,summary}.csv, curves.png
    python recipes/aggregate.py --headline                  # -> results/learning/headline.{csv,md} (RESULTS.md)
    python recipes/aggregate.py --generalisation generalise # -> results/generalisation/generalise/*.csv, held_out.png
    python recipes/aggregate.py --demonstrations            # -> results/demonstrations/*.csv, held_out.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from rsma_torchrl.analysis.row_tables import RowTables
from rsma_torchrl.analysis.study import Headline, write_headline, write_part
from rsma_torchrl.experiments import aggregate
from rsma_torchrl.experiments.aggregate import write_csv
from rsma_torchrl.experiments.claims import check_claims, claims_markdown
from rsma_torchrl.experiments.generalisation import write_generalisation
from rsma_torchrl.imitation.comparison import (
    warm_start_comparisons,
    warm_start_rows,
    warm_start_summary,
    write_comparison,
    write_scenario_comparison,
)

CONF = Path(__file__).resolve().parent / "conf"
RESULTS = Path(__file__).resolve().parents[1] / "results"
LEARNING = RESULTS / "learning"


def row_tables() -> RowTables:
    """Every table entry of the study's rows (their method.tables)."""
    return RowTables.read(CONF / "row")


def beside_rows() -> dict:
    """The tables' members that are not study rows (conf/tables.yaml)."""
    return yaml.safe_load((CONF / "tables.yaml").read_text())


def study_part(part: str) -> dict[str, Path]:
    """Rebuild ``results/learning/<part>/``'s tables from its committed runs, with the part's profile."""
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=["figure=study", f"profile={part}"])
    figure = OmegaConf.to_container(cfg.figure, resolve=True)
    return write_part(LEARNING / part, row_tables(), cfg.episodes, cfg.population, figure["pairs"],
                      figure["references"])


def generalisation_part(profile: str) -> dict[str, Path]:
    """Rebuild ``results/generalisation/<profile>/``'s tables and figure from its committed runs."""
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=["figure=generalisation", f"profile={profile}"])
    figure = OmegaConf.to_container(cfg.figure, resolve=True)
    return write_generalisation(RESULTS / "generalisation" / profile, LEARNING, figure["per_layout"], figure["title"])


def imitation_runs(directory: Path) -> dict[str, list[Path]]:
    """The imitation runs under ``directory``: ``imitation-<name>/seed_<i>/``, name -> its runs by training seed."""
    return {d.name: sorted(d.glob("seed_*"), key=lambda s: int(s.name.split("_")[1]))
            for d in sorted(directory.glob("imitation-*")) if d.is_dir()}


def demonstrations() -> dict[str, Path]:
    """Rebuild ``results/demonstrations/``: the imitation runs (``imitation-<actor>/seed_<i>/``) beside the
    generalisation part's cross-layout RL policies and the centroid, on the same 20 held-out layouts."""
    out, beside, tables = RESULTS / "demonstrations", beside_rows()["demonstrations"], row_tables()
    paths = write_comparison(out, imitation_runs(out), RESULTS / "generalisation" / beside["generalisation"],
                             beside["methods"],
                             "one policy for every layout, 20 held-out layouts: % of each layout's DP optimum")
    k5 = out / "k5"
    if k5.is_dir():
        title = "one policy for every layout, K = 5, 20 held-out layouts: % of each layout's DP optimum"
        k5_paths = write_scenario_comparison(k5, imitation_runs(k5), title)
        paths |= {f"k5_{name}": path for name, path in k5_paths.items()}
    rows = warm_start_rows(LEARNING / "final", [e.row for e in tables.table("warm_start")])
    paths |= {"warm_start": out / "warm_start.csv", "warm_start_summary": out / "warm_start_summary.csv",
              "warm_start_comparisons": out / "warm_start_comparisons.csv"}
    write_csv(rows, paths["warm_start"])
    write_csv(warm_start_summary(rows), paths["warm_start_summary"])
    pairs = [(e.row, e["compare_with"]) for e in tables.table("warm_start_comparisons")]
    write_csv(warm_start_comparisons(rows, pairs), paths["warm_start_comparisons"])
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep_dir", nargs="?", help="a sweep directory of recipes/experiments.py")
    parser.add_argument("--out", help="output directory (default: the sweep's results_dir)")
    parser.add_argument("--claims", metavar="RESULTS_DIR", help="check the claims on a profile's tables")
    parser.add_argument("--study", metavar="PART", help="rebuild a part of the learning study (final, explore, ...)")
    parser.add_argument("--headline", action="store_true", help="write RESULTS.md's first table")
    parser.add_argument("--generalisation", metavar="PROFILE", help="rebuild a generalisation part's tables")
    parser.add_argument("--demonstrations", action="store_true", help="rebuild results/demonstrations/'s tables")
    args = parser.parse_args()
    if not (args.sweep_dir or args.claims or args.study or args.headline or args.generalisation
            or args.demonstrations):
        parser.error("give a sweep directory, --claims RESULTS_DIR, --study PART, --headline, --generalisation or "
                     "--demonstrations")
    torch.set_num_threads(1)
    if args.sweep_dir:
        multirun = Path(args.sweep_dir) / "multirun.yaml"
        if not multirun.is_file():
            parser.error(f"{multirun} not found: sweep_dir must be a sweep directory of recipes/experiments.py")
        cfg = OmegaConf.load(multirun)
        paths = aggregate(args.sweep_dir, args.out or cfg.results_dir, OmegaConf.to_container(cfg.figure))
        print("\n".join(f"{k}: {v}" for k, v in paths.items()))
    if args.claims:
        claims = check_claims(args.claims)
        write_csv(claims, Path(args.claims) / "claims.csv")
        (Path(args.claims) / "claims.md").write_text(claims_markdown(claims))
        print(claims_markdown(claims))
    if args.study:
        print("\n".join(f"{k}: {v}" for k, v in study_part(args.study).items()))
    if args.headline:
        print(write_headline(LEARNING, Headline.of(row_tables(), beside_rows()["headline"])))
    if args.generalisation:
        print("\n".join(f"{k}: {v}" for k, v in generalisation_part(args.generalisation).items()))
    if args.demonstrations:
        print("\n".join(f"{k}: {v}" for k, v in demonstrations().items()))


if __name__ == "__main__":
    main()
