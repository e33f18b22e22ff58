"""The fresh-interpreter side of `comparisons.run.runner` (``mode="fresh"``).

``python -m comparisons.run.child JOB_FD RESULT_FD``: reads one pickled `Job` from JOB_FD, runs
it (`runner.serve`) and sends its progress and result on RESULT_FD.  Whatever the environment
it was started with puts first on the path (an engine version's layer) is what the job imports.
"""

from __future__ import annotations

import os
import pickle
import sys
from multiprocessing.connection import Connection


def main(argv: list[str]) -> int:
    job_fd, result_fd = (int(a) for a in argv)
    with os.fdopen(job_fd, "rb") as f:
        job = pickle.load(f)
    from .runner import serve

    serve(job, Connection(result_fd, readable=False))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
