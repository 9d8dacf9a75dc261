"""The distributed drivers (docs/scaling.md): shards mapped over a real
Dask LocalCluster of two worker processes, and the Slurm array and merge
scripts run task by task as Slurm would run them; both give the single
run's measurement vector, byte for byte (apart from time_s and rays)."""

import importlib.util
import os
import subprocess

import radsense
from conftest import ROOT, cli, run_cli, without_timing

SCENE, SENSORS = "scenes/default.json", "sensors/default.json"


def driver():
    spec = importlib.util.spec_from_file_location("radsense_dask", ROOT / "scripts" / "dask" / "radsense_dask.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_dask_local_cluster_merges_to_the_single_run(tmp_path):
    from dask.distributed import Client, LocalCluster

    single = radsense.run(SCENE, SENSORS, spp=400, seed=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            merged = driver().run_sharded(client, SCENE, SENSORS, 400, 5, parts_dir=tmp_path, seed=2, threads=1)
    assert without_timing(merged.json) == without_timing(single.json)
    # The parts it wrote merge with the command line too.
    parts = sorted(tmp_path.glob("part-*-of-5.rsp"))
    assert len(parts) == 5
    out = tmp_path / "m.json"
    p = run_cli("merge", *parts, "-q", "-o", out)
    assert p.returncode == 0, p.stderr
    assert without_timing(out.read_text().rstrip("\n")) == without_timing(single.json)


def test_dask_driver_command_line(tmp_path):
    out = tmp_path / "o.json"
    mod = driver()
    rc = mod.main([SCENE, SENSORS, "--spp", "100", "--shards", "3", "--local-workers", "2", "-o", str(out)])
    assert rc == 0
    single = radsense.run(SCENE, SENSORS, spp=100)
    assert without_timing(out.read_text()) == without_timing(single.json)


def test_slurm_array_and_merge_scripts(tmp_path):
    env = dict(os.environ)
    env.update(
        RADSENSE_BIN=cli(), RADSENSE_SCENE=SCENE, RADSENSE_SENSORS=SENSORS, RADSENSE_SPP="150",
        RADSENSE_PARTS=str(tmp_path / "parts"), RADSENSE_ARGS="--seed 4", RADSENSE_SHARDS="3",
        RADSENSE_OUTPUT=str(tmp_path / "out.json"), SLURM_ARRAY_TASK_COUNT="3", SLURM_CPUS_PER_TASK="1",
    )
    os.makedirs(env["RADSENSE_PARTS"])
    slurm = ROOT / "scripts" / "slurm"
    for k in [2, 0, 1]:
        env["SLURM_ARRAY_TASK_ID"] = str(k)
        p = subprocess.run(["bash", slurm / "radsense-shard.sbatch"], cwd=ROOT, env=env, capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
    # A requeued task resumes from its complete checkpoint: no change.
    p = subprocess.run(["bash", slurm / "radsense-shard.sbatch"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    p = subprocess.run(["bash", slurm / "radsense-merge.sbatch"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    q = run_cli("run", SCENE, "--sensors", SENSORS, "--spp", 150, "--seed", 4, "-q", "-o", tmp_path / "single.json")
    assert q.returncode == 0, q.stderr
    assert without_timing((tmp_path / "out.json").read_text()) == without_timing((tmp_path / "single.json").read_text())
