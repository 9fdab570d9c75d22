"""Aggregate a figure's multirun again, from its runs' CSVs and eval.json (recipes/experiments.py does
this by itself when its jobs end), and check the paper's claims on a profile's tables.

    python recipes/aggregate.py runs/experiments/fig6_power/quick/<date>        # -> results/quick/fig6_power.*
    python recipes/aggregate.py runs/experiments/fig6_power/quick/<date> --out /tmp/fig6
    python recipes/aggregate.py --claims results/quick      # -> results/quick/claims.{csv,md}
"""

from __future__ import annotations

import argparse
from pathlib import Path

from omegaconf import OmegaConf

from rsma_torchrl.experiments import aggregate
from rsma_torchrl.experiments.aggregate import write_csv
from rsma_torchrl.experiments.claims import check_claims, claims_markdown


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep_dir", nargs="?", help="a sweep directory of recipes/experiments.py")
    parser.add_argument("--out", help="output directory (default: the sweep's results_dir)")
    parser.add_argument("--claims", metavar="RESULTS_DIR", help="check the claims on a profile's tables")
    args = parser.parse_args()
    if args.sweep_dir is None and args.claims is None:
        parser.error("give a sweep directory, --claims RESULTS_DIR, or both")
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


if __name__ == "__main__":
    main()
