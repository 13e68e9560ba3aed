"""The child interpreter of :func:`pathbench.study.jobs.execute_job_isolated`.

Reads a pickled job on stdin, writes the pickled outcome on stdout, and the
moment its run starts (monotonic seconds and its CPU seconds) to the pipe
whose descriptor is its first argument. It dies with its parent (the Dask
worker), so a lost worker leaves no job running.
"""

import os
import pickle
import sys
import time

if __name__ == "__main__":
    from pathbench.study._lifeline import watch_parent

    watch_parent(int(os.environ.get("PATHBENCH_PARENT_PID", os.getppid())))
    from pathbench.study.jobs import execute_job, own_cpu_time

    # The parent's timeout counts from the moment written to this pipe (argv[1]).
    starts = os.fdopen(int(sys.argv[1]), "w") if len(sys.argv) > 1 else None

    def started() -> None:
        if starts is not None:
            starts.write(f"{time.monotonic()!r} {own_cpu_time()!r}\n")
            starts.flush()

    job = pickle.loads(sys.stdin.buffer.read())
    outcome = execute_job(job, on_start=started)
    if starts is not None:
        starts.close()
    sys.stdout.buffer.write(pickle.dumps(outcome))
