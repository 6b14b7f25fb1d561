"""Run validated recipes into a dataset root: find the frames still to render (the manifest, and complete
frames on disk that it does not list yet), cut them into units for the pool's workers, record each frame
as it is rendered, export each sequence as soon as its renders are done, then write the dataset-wide
annotations; stop cleanly on SIGINT/SIGTERM."""

from __future__ import annotations

import json
import os
import shutil
import signal
import time
from dataclasses import dataclass
from pathlib import Path

from blendgen import __version__, bpy_version
from blendgen.atomic import confine, file_in_the_way, remove, remove_temporaries
from blendgen.errors import UserError
from blendgen.formats.integrity import IncompleteFile, check_complete
from blendgen.export.dataset import write_annotations
from blendgen.export.sequence import remove_sequence_export, sequence_files
from blendgen.orchestrate.manifest import ANNOTATIONS, Manifest, file_sizes, recipe_hash
from blendgen.orchestrate.pools import LocalPool, RayPool, gpu_count
from blendgen.orchestrate.progress import Progress, RunLog
from blendgen.orchestrate.units import Unit, export_ahead, frame_outputs, render_units
from blendgen.orchestrate.worker import UNWRITABLE

INTERRUPTED = {signal.SIGINT: 130, signal.SIGTERM: 143}  # the shell's exit status for each


@dataclass
class Options:
    workers: int | None = None  # local render processes; default: one per GPU (GPU recipes), else 1
    cluster: str | None = None  # None: local; "ray", "auto", "ray://host:port" or a Ray address
    chunk: int | None = None  # frames per render unit; default: whole sequences, cut to keep every worker busy
    retries: int = 2  # extra attempts for a unit that crashes
    overwrite: bool = False  # re-render sequences made from another recipe (or blendgen/Blender version)
    export: bool = True
    verbose: bool = False  # Blender's output on stderr instead of the unit logs
    cpus_per_unit: int = 1  # Ray: CPUs each unit asks for (and Cycles' threads)


def blender_version() -> str:
    """The bpy wheel's version (this process never starts Blender)."""
    version = bpy_version()
    if version is None:
        raise UserError("the bpy wheel is not installed (pip install bpy)")
    return version


class Run:
    def __init__(self, recipes: list[dict], root, options: Options, progress_stream=None):
        self.recipes = {r["name"]: r for r in recipes}
        self.root, self.options = Path(root), options
        self.versions = {"blendgen": __version__, "blender": blender_version()}
        self.manifest = Manifest.load(self.root)
        self.log = RunLog(self.root)
        self.progress_stream = progress_stream
        self.stop_status = 0
        self.failed: list[str] = []
        self.trusted: set[str] = set()  # sequences whose files on disk were made as this run makes them
        self.named_logs: set[str] = set()  # the unit logs that failure messages name
        self.rendered: dict[str, set[int]] = {}  # {sequence: its frames rendered}, kept by record_frame

    def made(self, sequence: str) -> dict:
        return {"recipe": recipe_hash(self.recipes[sequence]), **self.versions}

    def check_origins(self) -> None:
        """Refuse (or with --overwrite clear) sequences already made from something else, before any work."""
        for name in self.recipes:
            folder = self.root / "renders" / name
            earlier = self.manifest.sequence_origin(name)
            metadata = folder / "metadata.json"
            if earlier is None and metadata.is_file():  # rendered without a manifest line
                earlier = {**self.made(name), "recipe": recipe_hash(json.loads(metadata.read_text())["recipe"])}
            if earlier is None or earlier == self.made(name):
                if earlier is not None:
                    self.trusted.add(name)
                continue
            if not self.options.overwrite:
                what = "a different recipe" if earlier["recipe"] != self.made(name)["recipe"] else \
                    f"blendgen {earlier['blendgen']} with Blender {earlier['blender']}"
                raise UserError(f"{folder}: already rendered from {what}; use --overwrite to render it again")
            if folder.exists() or folder.is_symlink():
                remove(folder)
            remove_sequence_export(self.root, name)
            self.manifest.record({"kind": "reset", "sequence": name})

    def record_frame(self, sequence: str, frame: int, check: bool = False) -> bool:
        """Record a rendered frame if all its files are there (``check``: and whole); returns whether it is
        recorded."""
        files = frame_outputs(self.root, self.recipes[sequence], frame)
        try:
            for path in files if check else ():
                if path.suffix in (".exr", ".png"):  # the others are written whole or not at all
                    check_complete(path)
            sizes = file_sizes(self.root, files)
        except (OSError, IncompleteFile):
            return False
        self.manifest.record({"kind": "frame", "sequence": sequence, "frame": frame, **self.made(sequence),
                              "files": sizes})
        self.rendered.setdefault(sequence, set()).add(frame)
        return True

    def frame_done(self, sequence: str, frame: int) -> bool:
        """Whether a frame is rendered: recorded, or complete on disk (made as this run makes it: its worker
        was stopped before it was recorded), which records it now."""
        return self.manifest.done(("frame", sequence, frame), self.made(sequence)) or \
            sequence in self.trusted and self.record_frame(sequence, frame, check=True)

    def missing(self) -> dict[str, list[int]]:
        """{sequence: its frames still to render}."""
        return {name: [f for f in range(1, recipe["frames"] + 1) if not self.frame_done(name, f)]
                for name, recipe in self.recipes.items()}

    def exported(self, sequence: str) -> dict[int, dict]:
        """{frame: its recorded state} of the sequence's frames exported already (made as this run makes
        them, their files in place)."""
        made = self.made(sequence)
        return {f: self.manifest.entries[("export", sequence, f)]["state"]
                for f in range(1, self.recipes[sequence]["frames"] + 1)
                if self.manifest.done(("export", sequence, f), made)}

    def exports(self, missing: dict[str, list[int]]) -> list[Unit]:
        if not self.options.export:
            return []
        return [Unit("export", name) for name in self.recipes if missing[name] or
                not self.manifest.done(("export", name), self.made(name)) or
                len(self.exported(name)) < self.recipes[name]["frames"]]

    def record_exported(self, sequence: str, event: dict) -> None:
        """Record an exported frame (unless this machine does not see its files: it is exported again)."""
        try:
            sizes = file_sizes(self.root, event["files"])
        except OSError:
            return
        self.manifest.record({"kind": "export", "sequence": sequence, "frame": event["frame"], **self.made(sequence),
                              "files": sizes, "state": event["state"]})
        self.exported_frames[sequence].add(event["frame"])

    def export_ahead(self, sequence: str) -> None:
        """Queue an export of the frames of a sequence still rendering that can be exported now (units.export_ahead),
        unless an export of the sequence is queued or running."""
        whole = Unit("export", sequence)
        if whole not in self.blocked or any(u.kind == "export" and u.sequence == sequence
                                            for u in [*self.pending, *self.running]):
            return
        frames, exported = self.recipes[sequence]["frames"], self.exported_frames[sequence]
        first = self.ahead_from[sequence]
        while first in exported:
            first += 1
        self.ahead_from[sequence] = first
        stretch = export_ahead(frames, self.rendered.get(sequence, set()), exported, first)
        if stretch is not None:
            unit = Unit("export", sequence, *stretch)
            self.pending.insert(0, unit)
            self.progress.move(whole, unit, unit.frames)

    def record_export(self, sequence: str) -> None:
        """Record a finished export with the sequence's own files: those that its frames' lines do not list."""
        frames = {name for frame in range(1, self.recipes[sequence]["frames"] + 1)
                  for name in self.manifest.entries.get(("export", sequence, frame), {"files": {}})["files"]}
        own = [p for p in sequence_files(self.root, sequence) if p.relative_to(self.root).as_posix() not in frames]
        self.manifest.record({"kind": "export", "sequence": sequence, **self.made(sequence),
                              "files": file_sizes(self.root, own)})

    def spec(self, unit: Unit, threads: int | None) -> dict:
        log = None if self.options.verbose else str(self.root / "logs" / f"{unit.stem}.log")
        if unit.kind == "export":  # a retry, too, exports only the frames not recorded yet
            done = {str(frame): state for frame, state in self.exported(unit.sequence).items()}
            return {"kind": "export", "root": str(self.root), "sequence": unit.sequence, "done": done,
                    "frames": [unit.first, unit.last] if unit.last else None, "log": log}
        frames = [f for f in range(unit.first, unit.last + 1) if not self.frame_done(unit.sequence, f)]  # a retry:
        return {"kind": "render", "root": str(self.root), "recipe": self.recipes[unit.sequence],  # those left
                "frames": frames, "threads": threads, "blender": self.versions["blender"], "log": log}

    def unseen(self, unit: Unit) -> list[Path]:
        """The files of a unit that ended well that this machine does not see (a render's frames are all
        recorded by now, those not reported yet included); an empty export is unseen."""
        if unit.kind == "export":
            expected = sequence_files(self.root, unit.sequence)
            return [p for p in expected if not p.is_file()] if expected else [self.root / "training"]
        for frame in range(unit.first, unit.last + 1):
            if not self.frame_done(unit.sequence, frame) and not self.record_frame(unit.sequence, frame):
                return [p for p in frame_outputs(self.root, self.recipes[unit.sequence], frame) if not p.is_file()]
        return []

    def remove_temporaries(self, sequence: str) -> None:
        """Delete what killed or crashed writers left half-written in a sequence's renders, once no unit
        writes there (a unit's temporary files are not told apart from another's)."""
        if not any(u.kind == "render" and u.sequence == sequence for u in self.running):
            remove_temporaries(self.root / "renders" / sequence)

    def pool(self):
        gpu = any(r["render"]["device"] == "gpu" for r in self.recipes.values())
        if self.options.cluster:
            return RayPool(self.options.cluster, self.options.cpus_per_unit, gpu)
        gpus = gpu_count() if gpu else 0
        return LocalPool(self.options.workers or max(gpus, 1), gpus)

    def _interrupt(self, signum, frame):
        self.stop_status = INTERRUPTED[signum]

    def execute(self) -> int:
        self.check_origins()
        missing = self.missing()
        self.rendered = {name: set(range(1, recipe["frames"] + 1)) - set(missing[name])
                         for name, recipe in self.recipes.items()}
        exports = self.exports(missing)
        self.exported_frames = {name: set(self.exported(name)) for name in self.recipes}
        self.ahead_from = dict.fromkeys(self.recipes, 1)  # no frame before it is left to export ahead
        self.attempts, self.started, self.devices, self.running = {}, {}, {}, set()
        self.progress = Progress({}, self.progress_stream)
        previous = {s: signal.signal(s, self._interrupt) for s in INTERRUPTED}
        pool = None
        try:
            if exports or any(missing.values()):
                pool = self.pool()
            units = render_units({n: f for n, f in missing.items() if f}, self.options.chunk,
                                 pool.workers if pool else 1) + exports
            self.waiting = {name: {u for u in units if u.kind == "render" and u.sequence == name}
                            for name in self.recipes}
            self.pending = [u for u in units if u.kind == "render" or not self.waiting[u.sequence]]
            self.blocked = [u for u in units if u not in self.pending]  # exports whose renders are still to come
            frames = {u: u.frames if u.kind == "render" else self.recipes[u.sequence]["frames"] -
                      len(self.exported_frames[u.sequence]) for u in units}
            self.progress = Progress(frames, self.progress_stream)
            if not units:
                self.progress.message(f"blendgen: {self.root}: every unit is done already")
            while (self.pending or self.running) and not self.stop_status:
                self.start_ready(pool)
                if any(u.kind == "export" for u in [*self.pending, *self.blocked]):
                    pool.keep_spare()  # its imports overlap the renders
                item = pool.next_event(timeout=0.2)
                if item is not None:
                    self.handle(*item)
        finally:
            if pool is not None:
                pool.stop() if self.stop_status or self.running else pool.close()
            for unit in list(self.running):
                self.running.discard(unit)
                self.cleanup(unit)
                self.log.write(unit, "killed")
            for s, handler in previous.items():
                signal.signal(s, handler)
            if self.stop_status in INTERRUPTED.values():
                self.progress.message("blendgen: interrupted; the same command resumes the run")
            self.progress.close()
        if self.stop_status:
            return self.stop_status
        if self.options.export and not self.nothing_made():
            self.annotate()
        return 1 if self.failed else 0

    def start_ready(self, pool) -> None:
        for unit in list(self.pending):
            if unit.kind == "export" and any(u.kind == "export" and u.sequence == unit.sequence for u in self.running):
                continue  # one export of a sequence at a time
            if pool.can_start(unit):
                self.pending.remove(unit)
                self.attempts[unit] = self.attempts.get(unit, 0) + 1
                if unit.kind == "render":  # what a killed attempt left (an export clears its own files first)
                    self.remove_temporaries(unit.sequence)
                self.started[unit] = time.monotonic()
                self.running.add(unit)
                pool.start(unit, self.spec(unit, pool.threads))

    def handle(self, unit: Unit, event: dict) -> None:
        kind, progress = event["event"], self.progress
        if kind == "start":
            self.log.write(unit, "start", host=event["host"], pid=event["pid"], attempt=self.attempts[unit])
        elif kind == "frame":
            if unit.kind == "render":  # recorded first: a frame shown as done is never made again
                self.record_frame(unit.sequence, event["frame"])
            else:
                self.record_exported(unit.sequence, event)
            progress.frame(unit, event["frame"], event["seconds"])
            if unit.kind == "render":
                self.export_ahead(unit.sequence)
        elif kind == "done":
            self.devices[unit] = event["device"]
            self.log.write(unit, "done", device=event["device"])
        elif kind == "warning":
            progress.message(f"{event['message']} ({unit.name})")
        elif kind == "error":
            progress.message(f"blendgen: error: {unit.name}: {event['message']}")
            self.named_logs.update([event["log"]] if event.get("log") else [])
            self.log.write(unit, "error", message=event["message"])
        elif kind == "exit":
            self.running.discard(unit)
            outcome = self.finish(unit, event, round(time.monotonic() - self.started[unit], 3))
            if outcome == "retry":
                self.pending.insert(0, unit)
            elif outcome == "done" and unit.last and unit.kind == "export":
                self.export_ahead(unit.sequence)  # the renders went on meanwhile
            elif outcome == "done" and unit.kind == "render":
                self.waiting[unit.sequence].discard(unit)
                if not self.waiting[unit.sequence]:
                    for export in [u for u in self.blocked if u.sequence == unit.sequence]:
                        self.blocked.remove(export)
                        self.pending.insert(0, export)  # exports overlap the other sequences' renders

    def nothing_made(self) -> bool:
        """Whether the manifest records nothing at all: every unit failed on a fresh root."""
        return not self.manifest.entries

    def annotate(self) -> None:
        """The dataset-wide COCO, YOLO and torchvision files, unless those on disk cover the exported sequences
        already."""
        covers = {"covers": self.manifest.exported()}
        if self.manifest.done(ANNOTATIONS, covers):
            return
        write_annotations(self.root, log=lambda message: None)
        files = [p for p in [self.root / "annotations" / "coco_instances.json", *(self.root / "yolo").rglob("*"),
                             *(self.root / "torchvision").rglob("*")] if p.is_file()]
        self.manifest.record({"kind": ANNOTATIONS[0], "sequence": ANNOTATIONS[1], **covers,
                              "files": file_sizes(self.root, files)})

    def cleanup(self, unit: Unit) -> None:
        """Remove what a killed or failed unit left half-written (an export removes its own when it resumes)."""
        self.remove_temporaries(unit.sequence)

    def finish(self, unit: Unit, event: dict, seconds: float) -> str:
        """Record a unit that exited: "done", "retry" or "failed"."""
        attempt, progress = self.attempts[unit], self.progress
        status, log_path = event["status"], self.root / "logs" / f"{unit.stem}.log"
        if status == 0:
            unseen = self.unseen(unit)
            if not unseen:
                if unit.kind == "render":
                    self.remove_temporaries(unit.sequence)  # an earlier attempt's, once its sequence is quiet
                elif not unit.last:  # the sequence's export (one ahead of the renders records only its frames)
                    self.record_export(unit.sequence)
                self.log.write(unit, "end", seconds=seconds, attempt=attempt)
                progress.message(f"{unit.name}: done in {seconds:.1f} s on the {self.devices.get(unit)}")
                return "done"
            progress.message(f"blendgen: error: {unit.name} finished, but its files are not visible from this "
                             f"machine (e.g. {unseen[0]}): the output root must be on a file system that every "
                             "node shares")
        retry = status not in (0, 2, UNWRITABLE) and attempt <= self.options.retries  # 2: bad input
        self.log.write(unit, "retry" if retry else "fail", status=status, seconds=seconds, attempt=attempt,
                       log=str(log_path), **({"error": event["error"]} if "error" in event else {}))
        self.cleanup(unit)
        if status == UNWRITABLE:  # a full disk or the like (its line is out): the other units would fail too
            self.stop_status = 2
            self.failed.append(unit.name)
            return "failed"
        if retry:
            progress.message(f"blendgen: {unit.name} exited with status {status}; attempt {attempt + 1} "
                             f"(log: {log_path})")
            return "retry"
        if unit.kind == "export" and unit.last:  # ahead of the renders: the sequence's export does its frames
            progress.message(f"blendgen: {unit.name} failed (exit status {status}; log: {log_path}): the "
                             "sequence's export does its frames")
            progress.move(unit, Unit("export", unit.sequence), progress.work[unit] - progress.counted[unit])
            self.ahead_from[unit.sequence] = self.recipes[unit.sequence]["frames"] + 1  # none again
            return "failed"
        if status != 2:  # bad input was reported in one line already
            progress.message(f"blendgen: {unit.name} failed (exit status {status}); log: {log_path}")
            self.named_logs.add(str(log_path))
        progress.fail(unit)
        self.failed.append(unit.name)
        return "failed"


def output_root(root) -> Path:
    """The output folder, created if need be; one-line UserErrors where it cannot be one."""
    root = Path(root)
    blocked = file_in_the_way(root)
    if blocked is not None:
        raise UserError(f"{root}: expected a folder to write the dataset into, but {blocked} is a file")
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UserError(f"{root}: cannot create the output folder ({e.strerror})") from None
    if not os.access(root, os.W_OK | os.X_OK):
        raise UserError(f"{root}: cannot write into the output folder (read-only or not yours)")
    return root


def run(recipes: list[dict], root, options: Options | None = None, progress_stream=None) -> int:
    """Render (and export) ``recipes`` into ``root``; returns the exit status: 0, 1 (a unit failed),
    130/143 (interrupted). Bad input raises UserError before anything runs; nothing is written
    outside ``root``."""
    root = Path(root)
    fresh = next((p for p in [*root.parents][::-1] + [root] if not p.exists()), None)  # the first folder made
    root = output_root(root)
    with confine(root):
        job = Run(recipes, root, options or Options(), progress_stream)
        status = job.execute()
        if fresh is not None and status == 1 and job.nothing_made():
            _leave_only(root, fresh, job.named_logs)
    return status


def _leave_only(root: Path, fresh: Path, logs: set[str]) -> None:
    """Remove what a run that made nothing wrote into the folders it created, but the logs it named."""
    if not logs:
        shutil.rmtree(fresh)
        return
    for path in sorted(root.rglob("*"), reverse=True):  # a folder's files before the folder
        if str(path) not in logs and not (path.is_dir() and any(path.iterdir())):
            remove(path)
