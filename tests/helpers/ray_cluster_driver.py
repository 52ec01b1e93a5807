"""Runs a sweep on a real two-node Ray cluster on this machine (ray.cluster_utils), for
tests/sweeps/test_on_ray.py: ``python ray_cluster_driver.py SWEEP OUTDIR SCENARIO``,
SCENARIO being "plain" or "kill" (a worker SIGKILLed once two jobs are in, the second
node removed once six are). Prints the batch's counts and what was done, as JSON."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

os.environ.setdefault("LP_NUM_THREADS", "1")  # each worker a core: a stand-in for a GPU


def _worker_pids() -> list[int]:
    found = subprocess.run(["pgrep", "-f", "SweepWorker"], capture_output=True, text=True)
    return [int(p) for p in found.stdout.split()]


def main(sweep: str, out: str, scenario: str) -> None:
    from ray.cluster_utils import Cluster

    import wgpu_skybox as ws
    from wgpu_skybox.sweeps import manifest

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    second = cluster.add_node(num_cpus=1)
    cluster.wait_for_nodes()
    events = []
    result = {}

    def run() -> None:
        try:
            result["counts"] = ws.batch(sweep, out, ray=cluster.address, workers=2)
        except BaseException as exc:  # the test reads what went wrong
            result["error"] = repr(exc)

    thread = threading.Thread(target=run)
    thread.start()
    if scenario == "kill":
        while thread.is_alive() and len(manifest.read_rows(out)) < 2:
            time.sleep(0.05)
        pids = _worker_pids()
        if pids:
            os.kill(pids[0], signal.SIGKILL)
            events.append("worker killed")
        while thread.is_alive() and len(manifest.read_rows(out)) < 6:
            time.sleep(0.05)
        if thread.is_alive():
            cluster.remove_node(second)
            events.append("node removed")
    thread.join(timeout=600)
    result["events"] = events
    print(json.dumps(result))
    import ray

    ray.shutdown()
    cluster.shutdown()


if __name__ == "__main__":
    main(*sys.argv[1:4])
