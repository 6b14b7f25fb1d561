"""One unit of work in a process of its own: ``python -m blendgen.orchestrate.worker`` reads the unit's
spec (JSON) on stdin, runs it, and reports on stdout, one JSON event per line:

    {"event": "start", "host": ..., "pid": ...}
    {"event": "frame", "frame": 3, "seconds": 1.9}        (after each frame rendered or exported; an export's
                                                          with its "files" and "state", ExportedFrame)
    {"event": "warning", "message": "blendgen: warning: ..."}
    {"event": "done", "device": "CPU"}                   (exit status 0)
    {"event": "error", "message": "..."}                 (bad input: exit status 2, not worth a retry;
                                                          exit status 3: the output cannot be written, e.g.
                                                          a full disk: the whole run must stop)

Bad input is a UserError, or an exception that blendgen's own code raises (the same input fails the same
way again: input that validation should have refused); its one line names the recipe key it came from
when blendgen.errors.recipe_key knows it, and its traceback stays in the log.

Everything else the process prints, Blender's chatter included, goes to the unit's log file (or to
stderr with ``verbose``). A crash (exit status 1, or a signal) leaves its traceback in that log.
The parent starts it with ``start``, or starts a spare export worker ahead (``start(None)``: it imports
the exporters while the renders run, then waits for its spec, ``send``); in a session of its own, so that
a Ctrl-C on the terminal reaches the parent only, and bound to die with it (Linux ``PR_SET_PDEATHSIG``),
so that killing the parent, even with SIGKILL, never leaves a Blender rendering on.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import io
import json
import os
import signal
import socket
import subprocess
import sys
import traceback

PR_SET_PDEATHSIG = 1
UNWRITABLE = 3  # exit status: the output cannot be written (full disk, quota, read-only, file too large)
WRITE_FAILURES = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EFBIG, errno.EACCES}


def start(spec: dict | None, env: dict | None = None) -> subprocess.Popen:
    """Start a worker for ``spec``; read its events with ``events``. ``spec`` None: a spare export worker,
    which imports the exporters now and waits for its spec (``send``)."""
    parent = os.getpid()

    def die_with_parent():
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent:  # the parent died before prctl took effect
            os._exit(1)

    spare = [] if spec is not None else ["--spare"]
    process = subprocess.Popen([sys.executable, "-m", "blendgen.orchestrate.worker", *spare], stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, env=env, start_new_session=True,
                               preexec_fn=die_with_parent, text=True)
    if spec is not None:
        send(process, spec)
    return process


def send(process: subprocess.Popen, spec: dict) -> None:
    """Give a started worker its spec (one that died meanwhile is reported by its exit status)."""
    try:
        process.stdin.write(json.dumps(spec))
        process.stdin.close()
    except BrokenPipeError:
        pass


def events(process: subprocess.Popen):
    """The worker's events as dicts, until it exits (a line cut short by its death is dropped)."""
    for line in process.stdout:
        try:
            yield json.loads(line)
        except json.JSONDecodeError:
            continue


def _run(spec: dict, emit) -> str:
    """Run the unit; returns the device it ran on."""

    def on_frame(frame, seconds, exported=None):
        emit("frame", frame=frame, seconds=round(seconds, 3),
             **({} if exported is None else {"files": [str(p) for p in exported.files], "state": exported.state}))

    if spec["kind"] == "export":
        from blendgen.export.sequence import export_sequence

        root = spec["root"]
        export_sequence(os.path.join(root, "renders", spec["sequence"]), root, on_frame=on_frame,
                        done={int(frame): state for frame, state in spec["done"].items()},
                        frames=tuple(spec["frames"]) if spec["frames"] else None)
        return "CPU"
    import bpy

    from blendgen.blender.render import device_name
    from blendgen.blender.run import render_sequence
    from blendgen.errors import UserError

    here = ".".join(map(str, bpy.app.version))
    if here != spec["blender"]:
        raise UserError(f"{socket.gethostname()}: Blender {here} here, {spec['blender']} where the batch "
                        "started: every node needs the same bpy")
    frames = spec["frames"]
    render_sequence(spec["recipe"], spec["root"], frames=frames, setup=1 in frames, threads=spec["threads"],
                    on_frame=on_frame)
    return device_name(bpy.context.scene)


def _own_fault(error: Exception) -> str | None:
    """Where blendgen's own code raised ``error`` (path:line), or None where something else did."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    innermost = traceback.extract_tb(error.__traceback__)[-1]
    path = os.path.abspath(innermost.filename)
    if isinstance(error, MemoryError) or not path.startswith(package + os.sep):
        return None
    return f"{os.path.relpath(path, os.path.dirname(package))}:{innermost.lineno}"


def _import_exporters() -> None:
    """A spare worker's imports while it waits for its spec: quiet, and any error is left to the unit (the
    import is tried again when it runs, and fails where its log catches it)."""
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            import blendgen.export.sequence  # noqa: F401
        except Exception:
            pass


def main() -> int:
    if sys.argv[1:] == ["--spare"]:
        _import_exporters()
    text = sys.stdin.read()
    if not text:  # a spare that no unit needed: its parent is done
        return 0
    spec = json.loads(text)
    report = os.fdopen(os.dup(1), "w", buffering=1)
    if spec.get("log"):
        os.makedirs(os.path.dirname(spec["log"]), exist_ok=True)
    chatter = os.open(spec["log"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644) if spec.get("log") else 2
    os.dup2(chatter, 1)  # print(), Blender's C-level output and tracebacks go to the log (or stderr)
    os.dup2(chatter, 2)
    sys.stdout.reconfigure(line_buffering=True)  # a killed worker's log is complete up to its last line

    def emit(event, **data):
        report.write(json.dumps({"event": event, **data}) + "\n")

    emit("start", host=socket.gethostname(), pid=os.getpid())
    from blendgen.atomic import WriteFailed, confine
    from blendgen.errors import UserError, report_warnings

    report_warnings(lambda line: emit("warning", message=line))

    try:
        with confine(spec["root"]):
            device = _run(spec, emit)
    except WriteFailed as error:
        emit("error", message=str(error))
        return UNWRITABLE
    except UserError as error:
        emit("error", message=str(error))
        return 2
    except OSError as error:
        if error.errno not in WRITE_FAILURES:
            traceback.print_exc()
            return 1
        emit("error", message=f"{error.filename}: {error.strerror}" if error.filename else str(error))
        return UNWRITABLE
    except Exception as error:
        traceback.print_exc()
        where = _own_fault(error)
        if where is None:
            return 1
        key = f"{error.recipe_key}: " if hasattr(error, "recipe_key") else ""
        reason = (str(error).strip().splitlines() or [""])[0]
        emit("error", message=f"{key}{type(error).__name__}: {reason} ({where}: validation let this recipe through, "
             f"a bug to report; traceback in {spec.get('log') or 'the output above'})", log=spec.get("log"))
        return 2
    emit("done", device=device)
    return 0


if __name__ == "__main__":
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # no interpreter teardown: bpy 4.5's static destructors can deadlock at exit (a thread waiting on a
    # file-closing thread), and every file is written and closed by now
    os._exit(status)
