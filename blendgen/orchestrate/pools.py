"""Where units run: local worker processes, or Ray tasks on a cluster. Both start a worker process per
unit (blendgen.orchestrate.worker) and deliver its events, then its exit, as ``(unit, event)`` pairs.

Local: ``workers`` render units at a time (each with its own GPU when there are GPUs: the slot's
``CUDA_VISIBLE_DEVICES``) and one export at a time beside them. Ray: every unit is a task asking for
``num_cpus`` (and one GPU for GPU renders); Ray places them, and Ray's task process starts the worker.
"""

from __future__ import annotations

import os
import queue
import signal
import socket
import subprocess
import threading

from blendgen.errors import UserError
from blendgen.orchestrate import worker


def gpu_count() -> int:
    """The NVIDIA GPUs this process may use (``CUDA_VISIBLE_DEVICES``, else ``nvidia-smi -L``)."""
    visible = os.environ.get("CUDA_VISIBLE_DEVICES")
    if visible is not None:
        return len([d for d in visible.split(",") if d.strip() and d.strip() != "-1"])
    try:
        listing = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        return 0
    return sum(line.startswith("GPU ") for line in listing.stdout.splitlines()) if listing.returncode == 0 else 0


class LocalPool:
    def __init__(self, workers: int, gpus: int):
        self.workers = workers  # render units at a time
        self.slots = list(range(workers))  # free render slots
        self.gpus = gpus
        # Cycles' CPU threads per render unit: the cores shared out (None: all of them)
        self.threads = None if workers == 1 else max(1, len(os.sched_getaffinity(0)) // workers)
        self.exporting = False
        self.spare = None  # an export worker started ahead (keep_spare), its imports done when its unit comes
        self.events: queue.Queue = queue.Queue()
        self.processes: dict = {}  # unit -> worker process

    def keep_spare(self) -> None:
        """Have an export worker started and waiting: an export due soon skips its process start."""
        if self.spare is None:
            self.spare = worker.start(None)

    def can_start(self, unit) -> bool:
        return not self.exporting if unit.kind == "export" else bool(self.slots)

    def start(self, unit, spec: dict) -> None:
        env = dict(os.environ)
        slot = None
        if unit.kind == "export":
            self.exporting = True
        else:
            slot = self.slots.pop(0)
            if self.gpus:
                env["CUDA_VISIBLE_DEVICES"] = str(slot % self.gpus)
        if unit.kind == "export" and self.spare is not None:
            process, self.spare = self.spare, None
            worker.send(process, spec)
        else:
            process = worker.start(spec, env)
        self.processes[unit] = process

        def follow():
            for event in worker.events(process):
                self.events.put((unit, event))
            self.events.put((unit, {"event": "exit", "status": process.wait(), "slot": slot}))

        threading.Thread(target=follow, daemon=True).start()

    def next_event(self, timeout: float):
        try:
            unit, event = self.events.get(timeout=timeout)
        except queue.Empty:
            return None
        if event["event"] == "exit":
            self.processes.pop(unit, None)
            if unit.kind == "export":
                self.exporting = False
            else:
                self.slots.append(event["slot"])
        return unit, event

    def stop(self) -> None:
        """Kill every running worker (and what it started) at once."""
        self.close()
        for process in list(self.processes.values()):
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for process in list(self.processes.values()):
            process.wait()

    def close(self) -> None:
        """End the spare worker, if any: the run needs no more."""
        if self.spare is not None:
            self.spare.kill()
            self.spare.wait()
            self.spare = None


def _ray_unit(spec: dict, events, key) -> tuple[int, str]:
    """A Ray task: run the unit's worker process on this node, forwarding its events."""
    process = worker.start(spec)
    for event in worker.events(process):
        events.put((key, event))
    return process.wait(), socket.gethostname()


class RayPool:
    def __init__(self, address: str, cpus_per_unit: int, gpu: bool):
        try:
            import ray
            from ray.util.queue import Queue
        except ImportError:
            raise UserError("--cluster needs Ray: pip install 'blendgen[ray]'") from None
        self.ray = ray
        if address == "ray":  # a Ray of its own on this machine
            ray.init(log_to_driver=False, include_dashboard=False)
        else:
            ray.init(address=address, log_to_driver=False)
        remote = ray.remote(_ray_unit)
        self.task = remote.options(num_cpus=cpus_per_unit, num_gpus=1 if gpu else 0, max_retries=0)
        self.export_task = remote.options(num_cpus=1, num_gpus=0, max_retries=0)
        self.queue = Queue()
        self.threads = cpus_per_unit
        resources = ray.cluster_resources()  # render units at a time, when the cluster has room for nothing else
        self.workers = max(1, int(resources.get("GPU", 0) if gpu else resources.get("CPU", 0) // cpus_per_unit))
        self.refs: dict = {}  # ObjectRef -> unit
        self.units: dict = {}  # unit key -> unit

    def can_start(self, unit) -> bool:
        return True  # Ray queues the tasks until a node has room

    def start(self, unit, spec: dict) -> None:
        task = self.export_task if unit.kind == "export" else self.task
        self.units[unit.key] = unit
        self.refs[task.remote(spec, self.queue, unit.key)] = unit

    def next_event(self, timeout: float):
        if not self.queue.empty():
            key, event = self.queue.get()
            return self.units[tuple(key)], event
        ready, _ = self.ray.wait(list(self.refs), num_returns=1, timeout=0)
        if ready:
            if not self.queue.empty():  # the task's last events come before its exit
                key, event = self.queue.get()
                return self.units[tuple(key)], event
            unit = self.refs.pop(ready[0])
            try:
                status, host = self.ray.get(ready[0])
            except self.ray.exceptions.RayError as error:  # the task's process or node died
                return unit, {"event": "exit", "status": 1, "error": str(error).splitlines()[0]}
            return unit, {"event": "exit", "status": status, "host": host}
        try:
            key, event = self.queue.get(timeout=timeout)
        except Exception:  # ray.util.queue.Empty
            return None
        return self.units[tuple(key)], event

    def keep_spare(self) -> None:
        """Nothing: a Ray task starts its worker where Ray places it."""

    def stop(self) -> None:
        for ref in list(self.refs):
            self.ray.cancel(ref, force=True)
        self.refs.clear()
        self.close()

    def close(self) -> None:
        self.ray.shutdown()
