"""The child interpreter of :func:`pathbench.study.jobs.execute_job_isolated`.

Reads a pickled job on stdin, writes the pickled outcome on stdout, and the
moment its run starts (monotonic seconds and its CPU seconds), then "done"
once the outcome is written, to the pipe whose descriptor is its first
argument. It dies with its parent (the Dask
worker), so a lost worker leaves no job running.
"""

import os
import pickle
import sys
import time

if __name__ == "__main__":
    from pathbench.study._lifeline import become_subreaper, end_children, watch_parent

    watch_parent(int(os.environ.get("PATHBENCH_PARENT_PID", os.getppid())))
    become_subreaper()  # the run's orphans come back here, to be ended with the run
    from pathbench.study.jobs import execute_job, own_cpu_time

    # The parent's timeout counts from the moment written to this pipe (argv[1]).
    starts = os.fdopen(int(sys.argv[1]), "w") if len(sys.argv) > 1 else None

    def started() -> None:
        if starts is not None:
            starts.write(f"{time.monotonic()!r} {own_cpu_time()!r}\n")
            starts.flush()

    job = pickle.loads(sys.stdin.buffer.read())
    outcome = execute_job(job, on_start=started)
    end_children()
    sys.stdout.buffer.write(pickle.dumps(outcome))
    sys.stdout.buffer.flush()
    if starts is not None:
        starts.write("done\n")  # the run is over: the interpreter's exit is not charged
        starts.close()
