"""The bench's timed worker: ``python -m ffcontrol.bench --worker SPEC`` runs one measurement in this
fresh process and prints it as JSON (:func:`ffcontrol.bench.worker._worker`)."""

import json
import sys

from ffcontrol.bench.worker import _worker

if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _worker(json.loads(sys.argv[2]))
    else:
        sys.exit("ffcontrol bench: run it as `ffcontrol bench` (this module's own entry is its timed worker)")
