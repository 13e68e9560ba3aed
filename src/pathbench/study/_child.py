"""The child interpreter of :func:`pathbench.study.jobs.execute_job_isolated`.

Reads a pickled job on stdin, writes the pickled outcome on stdout. It dies
with its parent (the Dask worker), so a lost worker leaves no job running.
"""

import os
import pickle
import sys

if __name__ == "__main__":
    from pathbench.study._lifeline import watch_parent

    watch_parent(int(os.environ.get("PATHBENCH_PARENT_PID", os.getppid())))
    from pathbench.study.jobs import execute_job

    job = pickle.loads(sys.stdin.buffer.read())
    sys.stdout.buffer.write(pickle.dumps(execute_job(job)))
