"""The child interpreter of :func:`pathbench.study.jobs.execute_job_isolated`.

Reads a pickled job on stdin, writes the pickled outcome on stdout.
"""

import pickle
import sys

from pathbench.study.jobs import execute_job

if __name__ == "__main__":
    job = pickle.loads(sys.stdin.buffer.read())
    sys.stdout.buffer.write(pickle.dumps(execute_job(job)))
