"""The experiments pipeline: statistics against hand computations, the tidy table, the committed figure
configs, the claims, and the micro profile end to end with the local and the Ray launchers."""

import importlib.util
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from rsma_torchrl.experiments import aggregate, collect_runs, mean_ci, paired_difference, run_experiment, summarize
from rsma_torchrl.experiments.aggregate import read_csv
from rsma_torchrl.experiments.claims import best_value_claim, check_claims, gain_claim, optimum_claims, rising_claim
from rsma_torchrl.experiments.plots import paired_by_seed, plot_sweep
from rsma_torchrl.trainers.curves import CurvesFile

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "recipes" / "conf"
# the paper's figures; figure=study (the learning study) has the study's parts as its profiles
# the paper's figures (the learning study, the generalisation study and the regime map have profiles of their own)
FIGURES = sorted(p.stem for p in (CONF / "figure").glob("*.yaml")
                 if p.stem not in ("study", "generalisation", "regime_map"))
STUDY_PARTS = ("final", "explore", "ablation", "screen")
T_975_2 = 4.302652729911275      # Student t quantile 0.975 with 2 degrees of freedom (tables)
RUN_COLUMNS = {"figure", "profile", "method", "kind", "seed", "return", "eta", "energy", "processed",
               "c2_satisfied", "violations", "wall_s", "run"}


def test_mean_ci_matches_hand_computation():
    s = mean_ci([1.0, 2.0, 3.0])
    assert s["mean"] == 2.0 and s["std"] == pytest.approx(1.0) and s["n"] == 3
    half = T_975_2 * 1.0 / math.sqrt(3)            # 2.48414...
    assert s["ci_low"] == pytest.approx(2.0 - half) and s["ci_high"] == pytest.approx(2.0 + half)
    one = mean_ci([5.0])
    assert one["mean"] == 5.0 and math.isnan(one["ci_low"]) and math.isnan(one["std"])
    with pytest.raises(ValueError, match="at least one"):
        mean_ci([])


def test_summarize_and_paired_difference():
    rows = [{"method": m, "seed": s, "eta": v} for m, vals in (("a", (4.0, 6.0, 8.0)), ("b", (2.0, 3.0, 4.0)))
            for s, v in enumerate(vals)]
    by = {r["method"]: r for r in summarize(rows, ["method"], "eta")}
    assert by["a"]["mean"] == 6.0 and by["a"]["std"] == pytest.approx(2.0)
    assert by["a"]["ci_high"] == pytest.approx(6.0 + T_975_2 * 2.0 / math.sqrt(3))
    diff = paired_difference(rows, "eta", {"method": "a"}, {"method": "b"})   # 2, 3, 4
    assert diff["mean"] == pytest.approx(3.0) and diff["ci_low"] == pytest.approx(3.0 - T_975_2 / math.sqrt(3))
    gain = paired_difference(rows, "eta", {"method": "a"}, {"method": "b"}, relative=True)   # 1, 1, 1
    assert gain["mean"] == pytest.approx(1.0) and gain["std"] == pytest.approx(0.0)
    with pytest.raises(ValueError, match="no"):
        paired_difference(rows, "eta", {"method": "a"}, {"method": "c"})


def test_a_sweep_of_one_x_value_is_drawn_paired_by_seed(tmp_path):
    figure = {"series": ["env.access"], "metric": "eta", "x": "env.p_max_mw", "x_label": "P_max (mW)",
              "y_label": "eta", "title": "one x"}
    rows = [{"env.access": a, "seed": s, "eta": v, "env.p_max_mw": 5.0}
            for a, values in (("rsma", (3.0, 4.0)), ("noma", (2.0, 5.0)), ("fdma", (1.0,)))
            for s, v in enumerate(values)]
    keys, by_seed = paired_by_seed(figure, rows)
    assert keys == [("rsma",), ("noma",), ("fdma",)]
    assert by_seed[0] == [3.0, 2.0, 1.0] and by_seed[1][:2] == [4.0, 5.0] and math.isnan(by_seed[1][2])
    plot_sweep(figure, rows, tmp_path / "one_x.png")
    assert (tmp_path / "one_x.png").stat().st_size > 0


def write_fake_run(run_dir: Path, method: str, seed: int, params: dict, ret: float, kind: str = "train") -> None:
    run_dir.mkdir(parents=True)
    (run_dir / "experiment.json").write_text(json.dumps(
        {"figure": "figx", "profile": "micro", "method": method, "kind": kind, "seed": seed, "params": params}))
    metrics = {"return": ret, "eta": ret / 100, "energy": 1.0, "processed": 1.0, "c2_satisfied": 1.0,
               "violations": 0.0}
    (run_dir / "eval.json").write_text(json.dumps({"agent": method, "wall_s": 0.5, **metrics}))
    if kind == "train":
        curves = CurvesFile(run_dir)
        for e in (1, 2, 3):
            curves.log({"train/return": ret * e / 3}, e)
        curves.flush()


def test_tidy_table_and_summary_from_fixed_runs(tmp_path):
    sweep = tmp_path / "sweep"
    values = {("gdrs", 1.0): (10.0, 20.0, 30.0), ("gdrs", 2.0): (40.0, 40.0, 40.0), ("ppors", 1.0): (5.0, 5.0, 8.0)}
    job = 0
    for (method, p), rets in values.items():
        for seed, ret in enumerate(rets):
            write_fake_run(sweep / str(job), method, seed, {"env.p_max_mw": p, "env.task_data_range": [1.0, 3.0]}, ret)
            job += 1
    runs = collect_runs(sweep)
    assert len(runs) == 9 and RUN_COLUMNS | {"env.p_max_mw", "env.task_data_range_mid"} <= set(runs[0])
    assert runs[0]["env.task_data_range"] == "1-3" and runs[0]["env.task_data_range_mid"] == 2.0
    figure = {"name": "figx", "kind": "sweep", "metric": "return", "x": "env.p_max_mw", "x_label": "P (mW)",
              "y_label": "reward", "title": "t", "series": ["method"], "params": ["env.p_max_mw"]}
    paths = aggregate(sweep, tmp_path / "out", figure)
    assert paths["figure"].stat().st_size > 0
    table = read_csv(paths["runs"])
    assert len(table) == 9 and {r["seed"] for r in table} == {0, 1, 2}
    summary = {(r["method"], r["env.p_max_mw"]): r for r in read_csv(paths["summary"]) if r["metric"] == "return"}
    assert summary[("gdrs", 1.0)]["mean"] == pytest.approx(20.0)
    assert summary[("gdrs", 1.0)]["ci_high"] == pytest.approx(20.0 + T_975_2 * 10.0 / math.sqrt(3))
    assert summary[("gdrs", 2.0)]["ci_low"] == pytest.approx(40.0)
    curve_figure = figure | {"kind": "curve", "x_label": "episode", "smooth": 2}
    curves = read_csv(aggregate(sweep, tmp_path / "curves", curve_figure)["curves"])
    assert len(curves) == 27 and {r["episode"] for r in curves} == {1, 2, 3}


def test_aggregate_names_an_unfinished_job(tmp_path):
    write_fake_run(tmp_path / "0", "gdrs", 0, {}, 1.0)
    (tmp_path / "0" / "eval.json").unlink()
    with pytest.raises(FileNotFoundError, match="did not finish"):
        collect_runs(tmp_path)
    with pytest.raises(FileNotFoundError, match="no experiment.json"):
        collect_runs(tmp_path / "0" / "gdrs")


def test_claims_on_fixed_tables():
    fig9 = [{"method": m, "seed": s, "env.f_uav": 500.0, "env.bandwidth_hz": 1e5, "eta": v}
            for m, vals in (("gdrs", (1.5, 3.0, 4.5)), ("ppors", (1.0, 2.0, 3.0))) for s, v in enumerate(vals)]
    gain = gain_claim(fig9)
    assert gain["holds"] == "yes" and "50 %" in gain["measured"]
    lr = [{"method": "gdrs", "seed": s, "optim.lr_actor": x, "return": r}
          for x, base in ((1e-4, 1.0), (5e-4, 3.0), (1e-3, 2.0)) for s, r in enumerate((base, base + 0.1))]
    assert best_value_claim(lr, "fig4_lr", "optim.lr_actor", 5e-4, "lr")[0]["holds"] == "yes"
    assert best_value_claim(lr, "fig4_lr", "optim.lr_actor", 1e-3, "lr")[0]["holds"] == "no"
    power = [{"method": "gdrs", "seed": s, "env.p_max_mw": p, "eta": p + s} for p in (1.0, 3.0, 5.0) for s in (0, 1)]
    assert rising_claim(power, "fig6_power", "env.p_max_mw", "P_max")["holds"] == "yes"
    falling = [r | {"eta": -r["eta"]} for r in power]
    assert rising_claim(falling, "fig6_power", "env.p_max_mw", "P_max")["holds"] == "no"


def test_the_system_claims_at_the_optimum_on_a_fixed_table(tmp_path):
    """RSMA equal to NOMA (as at equal split ratios), NOMA above FDMA, eta rising with N except under FDMA."""
    rows = [{"method": "dp", "seed": s, "env.access": a, "env.num_slots": n,
             "eta": n * (1.0 if a != "fdma" else 0.5) * (1 + 0.1 * s) * (1 if a != "fdma" or n < 100 else 0.1)}
            for a in ("rsma", "noma", "fdma") for n in (50, 100) for s in range(5)]
    claims = {(c["claim"]): c for c in optimum_claims(rows, "fig7_subslots")}
    assert claims["eta rises with N (dp, access = rsma)"]["holds"] == "yes"
    assert claims["eta rises with N (dp, access = fdma)"]["holds"] == "no"
    assert claims["RSMA > NOMA (eta of the optimum)"]["holds"] == "no"
    assert "above at 0, below at 0 of 2 grid points" in claims["RSMA > NOMA (eta of the optimum)"]["note"]
    noma_fdma = claims["NOMA > FDMA (eta of the optimum)"]
    assert noma_fdma["holds"] == "yes" and "above at 2, below at 0 of 2" in noma_fdma["note"]
    keys = ["method", "seed", "env.access", "env.num_slots", "eta"]
    (tmp_path / "fig7_subslots.csv").write_text("\n".join([",".join(keys)] + [",".join(str(r[k]) for k in keys)
                                                                              for r in rows]) + "\n")
    assert [c["claim"] for c in check_claims(tmp_path)] == list(claims)


@pytest.mark.parametrize("figure", ["fig6_power", "fig7_subslots", "fig8_task", "fig9_fu_b"])
def test_the_optimum_profile_solves_each_figures_grid_under_every_access_scheme(figure):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=[f"figure={figure}", "profile=optimum"], return_hydra_config=True)
        quick = compose("experiments", overrides=[f"figure={figure}", "profile=quick"], return_hydra_config=True)
    params = cfg.hydra.sweeper.params
    assert params.method == "dp" and str(params["env.access"]).split(",") == ["rsma", "noma", "fdma"]
    assert cfg.figure.series == ["env.access"] and "env.access" in cfg.figure.params and cfg.population == 5
    assert cfg.results_dir == "results/optimum" and cfg.eval.episodes == 1
    assert "dp" in str(quick.hydra.sweeper.params.method).split(",") and quick.eval.optimality  # the optimum beside


@pytest.mark.parametrize("part", STUDY_PARTS)
def test_every_part_of_the_study_lists_defined_rows_and_writes_them_into_its_results(part):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=["figure=study", f"profile={part}"], return_hydra_config=True)
    rows = str(cfg.hydra.sweeper.params.row).split(",")
    assert rows and all((CONF / "row" / f"{row}.yaml").is_file() for row in rows)
    assert cfg.results_dir == f"results/learning/{part}" and cfg.eval.optimality and cfg.chunk_episodes >= 1
    assert cfg.figure.kind == "optimality" and cfg.hydra.sweep.subdir == cfg.method.name  # a directory per row


@pytest.mark.parametrize("figure", FIGURES)
@pytest.mark.parametrize("profile", ["quick", "paper"])
def test_every_figure_has_a_committed_grid(figure, profile):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=[f"figure={figure}", f"profile={profile}"], return_hydra_config=True)
    params = cfg.hydra.sweeper.params
    methods = str(params.method).split(",")
    assert all((CONF / "method" / f"{m}.yaml").is_file() for m in methods)
    seeds = str(params.seed).split(",")
    assert cfg.figure.name == figure and cfg.profile.name == profile
    assert cfg.mish == "fast" and (cfg.population > 1 or figure == "fig10_trajectories")  # one layout in fig10
    if profile == "paper":
        assert cfg.episodes == 500 and cfg.optim.updates_per_transition == 1.0
        assert len(seeds) * cfg.population >= 5 or figure == "fig10_trajectories"  # seeds x members per job
    for key in cfg.figure.params:
        assert OmegaConf.select(cfg, key) is not None, key


def test_run_experiment_rejects_bad_fields(tmp_path):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=["figure=fig3_methods", "profile=micro", "method=hover"])
    bad_kind = cfg.copy()
    bad_kind.method.kind = "magic"
    with pytest.raises(ValueError, match="method.kind='magic'"):
        run_experiment(bad_kind, tmp_path)
    bad_param = cfg.copy()
    bad_param.figure.params = ["env.no_such_field"]
    with pytest.raises(ValueError, match="env.no_such_field"):
        run_experiment(bad_param, tmp_path)
    bad_threads = cfg.copy()
    bad_threads.threads = 0
    with pytest.raises(ValueError, match="threads=0"):
        run_experiment(bad_threads, tmp_path)
    random_dp = cfg.copy()
    random_dp.method = {"name": "dp", "kind": "reference", "discount": 1.0}
    random_dp.env.layout = "random"
    with pytest.raises(ValueError, match="env.layout"):
        run_experiment(random_dp, tmp_path)


def run_micro(tmp_path: Path, figure: str, *extra: str, env: dict | None = None, cwd: Path = ROOT) -> Path:
    """Run a figure's micro profile; from the repository into ``tmp_path/sweep``, or from ``cwd`` into the
    default sweep directory under it."""
    out = tmp_path / "results"
    sweep = [f"hydra.sweep.dir={tmp_path / 'sweep'}"] if cwd == ROOT else []
    cmd = [sys.executable, str(ROOT / "recipes" / "experiments.py"), f"figure={figure}", "profile=micro",
           *sweep, f"results_dir={out}", "threads=1", *extra]
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1", **(env or {})})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return out


def assert_micro_results(out: Path, figure: str, methods: set[str], seeds: set[int]) -> list[dict]:
    table = read_csv(out / f"{figure}.csv")
    assert len(table) == len(methods) * len(seeds)
    assert {r["method"] for r in table} == methods and {r["seed"] for r in table} == seeds
    assert RUN_COLUMNS <= set(table[0])
    assert all(math.isfinite(r["eta"]) and r["energy"] > 0 for r in table)
    assert (out / f"{figure}.png").stat().st_size > 5_000  # a drawn figure (palette PNG)
    return table


@pytest.mark.long(37)
def test_micro_profile_local_launcher(tmp_path):
    out = run_micro(tmp_path, "fig3_methods")
    assert_micro_results(out, "fig3_methods", {"gdrs"}, {0, 1})
    curves = read_csv(out / "fig3_methods_curves.csv")
    assert len(curves) == 4 and {r["episode"] for r in curves} == {1, 2}
    again = tmp_path / "again"
    proc = subprocess.run([sys.executable, str(ROOT / "recipes" / "aggregate.py"), str(tmp_path / "sweep"),
                           "--out", str(again)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (again / "fig3_methods.csv").read_text() == (out / "fig3_methods.csv").read_text()


def test_micro_profile_as_population_jobs_equals_the_members_files(tmp_path):
    """The micro grid's two seeds as one population job per method: the aggregation finds every member as a
    run of its own seed, and a member's numbers are those its evaluation checkpoint gives again."""
    out = run_micro(tmp_path, "fig3_methods", "population=2", "hydra.sweeper.params.seed=0", "method=gdrs,hover")
    table = assert_micro_results(out, "fig3_methods", {"gdrs", "hover"}, {0, 1})
    for row in table:
        run = ROOT / row["run"]
        assert run.name == f"member_{row['seed']}"
        assert json.loads((run / "experiment.json").read_text())["seed"] == row["seed"]
    gdrs = [ROOT / r["run"] for r in table if r["method"] == "gdrs"]
    assert all((run / "checkpoint.pt").is_file() for run in gdrs) and (gdrs[0].parent / "checkpoint.pt").is_file()
    assert len(read_csv(out / "fig3_methods_curves.csv")) == 4


@pytest.mark.long(32)
def test_fig3_reports_optimality_and_draws_curves_in_percent_of_the_optimum(tmp_path):
    """On a small area (a DP of seconds) with eval.optimality=true: the run table, the summary and the curves
    carry the optimality, and the training return of every curve is divided by its run's own optimum."""
    out = run_micro(tmp_path, "fig3_methods", "method=gdrs,hover", "eval.optimality=true", "env.area_x=60",
                    "env.area_y=60")
    table = assert_micro_results(out, "fig3_methods", {"gdrs", "hover"}, {0, 1})
    assert all(math.isfinite(r["optimality"]) and r["optimality"] <= 1 + 1e-6 for r in table)
    assert {r["metric"] for r in read_csv(out / "fig3_methods_summary.csv")} >= {"optimality", "return"}
    for row in read_csv(out / "fig3_methods_curves.csv"):
        run = next(r for r in table if r["method"] == row["method"] and r["seed"] == row["seed"])
        optimum = json.loads((ROOT / run["run"] / "eval.json").read_text())["optimum"]
        assert row["optimality"] == pytest.approx(row["return"] / optimum)


@pytest.mark.long(37)
def test_micro_trajectory_figure_parallel_launcher(tmp_path):
    out = run_micro(tmp_path, "fig10_trajectories", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    table = assert_micro_results(out, "fig10_trajectories", {"gdrs", "hover"}, {0})
    paths = json.loads((out / "fig10_trajectories_trajectories.json").read_text())
    assert sorted(p["method"] for p in paths.values()) == ["gdrs", "hover"]
    for row in table:
        traj = json.loads((ROOT / row["run"] / "trajectory.json").read_text())
        assert len(traj["uav_position"]) == 11 and len(traj["gt_position"]) == 3


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.long(96)
@pytest.mark.skipif(importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is None,
                    reason="needs the ray extra: pip install -e '.[ray]'")
def test_micro_profile_on_a_two_node_ray_cluster(tmp_path):
    """A head and a worker node (one CPU each) on this machine: the four jobs land on both nodes, the
    aggregation finds every run, and the numbers equal the local launcher's; the cluster also solves allocation
    tables into the DP cache (solvers.parallel)."""
    ray = str(Path(sys.executable).parent / "ray")
    port = free_port()
    ray_tmp = tempfile.mkdtemp(prefix="ray", dir="/tmp")      # Ray's socket paths must stay under 107 bytes
    env = {**os.environ, "RAY_AUTH_TOKEN": os.urandom(32).hex(), "RAY_TMPDIR": ray_tmp,
           "RAY_ADDRESS": f"127.0.0.1:{port}"}
    common = ["--node-ip-address=127.0.0.1", "--num-cpus=1", "--disable-usage-stats"]
    head = [ray, "start", "--head", f"--port={port}", "--include-dashboard=false", *common]
    worker = [ray, "start", f"--address=127.0.0.1:{port}", *common]
    methods = ["method=gdrs,hover"]
    try:
        for cmd in (head, worker):
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
            assert proc.returncode == 0, proc.stderr[-3000:]
        out = run_micro(tmp_path, "fig3_methods", "hydra/launcher=ray_cluster", *methods, env=env, cwd=tmp_path)
        table = assert_micro_results(out, "fig3_methods", {"gdrs", "hover"}, {0, 1})
        records = [json.loads((tmp_path / row["run"] / "experiment.json").read_text()) for row in table]
        assert len({record["node"] for record in records}) == 2, records
        cache = tmp_path / "dp-cache"  # the cluster solves allocation tables into the one DP cache, as Ray tasks
        solve = ("from rsma_torchrl.envs import ScenarioConfig\n"
                 "from rsma_torchrl.imitation.demonstrations import layouts_placements\n"
                 "from rsma_torchrl.solvers.parallel import solve_tables\n"
                 "jobs = layouts_placements(ScenarioConfig(num_gts=2), [21, 22])\n"
                 f"print(solve_tables(jobs, ray_address='127.0.0.1:{port}'))")
        proc = subprocess.run([sys.executable, "-c", solve], env={**env, "RSMA_TORCHRL_CACHE": str(cache)},
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0 and proc.stdout.strip().endswith("2"), proc.stderr[-3000:]
        assert len(list((cache / "table").glob("*.pt"))) == 2
    finally:
        subprocess.run([ray, "stop", "--force"], env=env, capture_output=True, timeout=120)
        shutil.rmtree(ray_tmp, ignore_errors=True)
    local = run_micro(tmp_path / "local", "fig3_methods", *methods)
    assert [r["return"] for r in table] == [r["return"] for r in read_csv(local / "fig3_methods.csv")]


def test_reference_methods_write_eval_and_trajectory(tmp_path):
    """hover, centroid and the DP optimum as experiment jobs on a tiny area; the DP is the best of them."""
    results = {}
    for method in ("hover", "centroid", "dp"):
        with initialize_config_dir(config_dir=str(CONF), version_base=None):
            cfg = compose("experiments", overrides=["figure=fig10_trajectories", "profile=micro", f"method={method}",
                                                    "env.area_x=50", "env.area_y=50", "env.num_slots=5"])
        run_dir = tmp_path / method
        results[method] = run_experiment(cfg, run_dir)
        record = json.loads((run_dir / "experiment.json").read_text())
        assert record["method"] == method and record["kind"] == cfg.method.kind
        assert len(json.loads((run_dir / "trajectory.json").read_text())["uav_position"]) == 6
        assert json.loads((run_dir / "eval.json").read_text())["eta"] == pytest.approx(results[method]["eta"])
    assert results["dp"]["return"] >= max(r["return"] for r in results.values()) - 1e-4


def test_the_committed_claims_at_the_optimum_are_those_of_its_committed_tables():
    """results/optimum/claims.csv is what check_claims reads from the committed tables beside it."""
    committed = read_csv(ROOT / "results" / "optimum" / "claims.csv")
    claims = check_claims(ROOT / "results" / "optimum")
    assert [(c["claim"], c["figure"], c["holds"]) for c in claims] == [
        (c["claim"], c["figure"], c["holds"]) for c in committed]
    assert len(claims) == 47 and all(c["figure"] in {"fig6_power", "fig7_subslots", "fig8_task", "fig9_fu_b"}
                                     for c in claims)
