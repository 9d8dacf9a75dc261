#!/usr/bin/env python3
"""Shards of one radsense run mapped over a Dask distributed cluster, then
merged: the single run's measurement vector, bit for bit
(docs/scaling.md, "Dask").

    python scripts/dask/radsense_dask.py SCENE SENSORS --spp N --shards M \
        [--scheduler tcp://host:8786 | --local-workers W] [-o out.json]

Every worker needs the radsense package (`pip install .`) and must be able
to read the scene and sensor files (and the glTF files, buffers and
textures they name) at the same paths; scenes given as dicts travel with
the task instead. Each task returns its part's bytes (the checkpoint
format, a few kB for patch grids; 480 bytes per pixel of a camera over the
replicates it holds), the client merges them. With --parts-dir the parts
are also written there, for `radsense merge`.

Dask schedules and retries; this file only says what a task is.
"""

from __future__ import annotations

import argparse
import os
import sys


def shard_task(scene, sensors, spp, k, m, options):
    """One shard, on a worker: the part's bytes. Threads: the worker's
    (options["threads"], default all cores of the worker)."""
    import radsense

    part = radsense.run(scene, sensors, spp=spp, shard=(k, m), **options)
    return part.data


def run_sharded(client, scene, sensors, spp, shards, parts_dir=None, **options):
    """Map `shards` shards of the run over `client`'s workers and merge
    them; the :class:`radsense.Result` of the single run. `options` are
    those of radsense.run (estimator, seed, threads, mis, sampler,
    max_depth)."""
    import radsense

    if isinstance(scene, os.PathLike):
        scene = os.fspath(scene)
    if isinstance(sensors, os.PathLike):
        sensors = os.fspath(sensors)
    futures = [
        client.submit(shard_task, scene, sensors, spp, k, shards, options, pure=False, key=f"radsense-shard-{k}-of-{shards}")
        for k in range(shards)
    ]
    datas = client.gather(futures)
    parts = [radsense.Part(d, f"shard {k}/{shards}") for k, d in enumerate(datas)]
    if parts_dir is not None:
        os.makedirs(parts_dir, exist_ok=True)
        for k, p in enumerate(parts):
            p.save(os.path.join(parts_dir, f"part-{k}-of-{shards}.rsp"))
    kw = {}
    if not isinstance(scene, (str, bytes)):
        kw = {"scene": scene, "sensors": sensors}
    return radsense.merge(parts, **kw)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("sensors")
    ap.add_argument("--spp", type=int, required=True)
    ap.add_argument("--shards", type=int, required=True)
    ap.add_argument("--scheduler", help="address of a running Dask scheduler")
    ap.add_argument("--local-workers", type=int, default=2, help="without --scheduler: a LocalCluster of W workers")
    ap.add_argument("--threads", type=int, default=None, help="threads per shard (default: the worker's cores)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--estimator", default="bdpt")
    ap.add_argument("--parts-dir")
    ap.add_argument("-o", "--output")
    a = ap.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    import radsense

    if a.scheduler:
        client = Client(a.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=a.local_workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        r = run_sharded(client, a.scene, a.sensors, a.spp, a.shards, parts_dir=a.parts_dir,
                        seed=a.seed, estimator=a.estimator, threads=a.threads)
    except radsense.InputError as e:
        print(f"radsense: error: {e}", file=sys.stderr)
        return 2
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    if a.output:
        tmp = f"{a.output}.tmp-{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(r.json)
        os.replace(tmp, a.output)
    else:
        sys.stdout.write(r.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
