"""Orchestration: run recipes into a dataset root at scale, on top of the stages.

Each unit of work (a range of a sequence's frames to render, cut so that every worker has work; a
sequence's export) runs in a process of its own (``worker``), locally N at a time or as Ray tasks on a
cluster (``pools``). The dataset's manifest (``manifest``) records every rendered frame and finished
export, so a rerun of the same command does only what is missing; a sequence's export starts as soon
as its renders are done; Ctrl-C and SIGTERM stop everything within moments (``runner``); one progress view and a JSON-lines run log follow it all
(``progress``). See docs/scaling.md. ``blendgen.orchestrate.runner.run`` is the entry point (not
imported here: a worker process imports this package too, and needs none of it).
"""
