"""Latency of plan calls from Python, for `twinstar service-bench --python`.

    python -m twinstar_client.latency NAME QUERIES.json

QUERIES.json holds `{"trivial": [[sx, sy, gx, gy], ...], "typical": [...]}`; each query is
planned once through `Client(NAME)`, and the round trips in microseconds are printed as
JSON in the same shape.
"""

import json
import sys
import time

from . import Client


def main(name: str, queries_file: str) -> None:
    with open(queries_file) as file:
        queries = json.load(file)
    client = Client(name, timeout=60)
    timed = {}
    for kind, pairs in queries.items():
        times = []
        for sx, sy, gx, gy in pairs:
            asked = time.perf_counter_ns()
            # The cells, as a program that follows the path reads them.
            client.plan((sx, sy), (gx, gy)).path
            times.append((time.perf_counter_ns() - asked) / 1000.0)
        timed[kind] = times
    json.dump(timed, sys.stdout)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python -m twinstar_client.latency NAME QUERIES.json")
    main(sys.argv[1], sys.argv[2])
