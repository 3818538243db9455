"""The graph navigator's construction against the number of training pairs: the
told-goal navigator's fit (scalers, destinations, the memory) and the graph
navigator's (the same, plus the route graph, its landmarks and the particle
filter's match grid), on the example aliasing arena with 4 to 48 demonstrations
per route, one location per pair, one thread, best of three. Prints a markdown
table; never fails on time.

    .venv/bin/python benches/bench_graph_fit.py
"""

from __future__ import annotations

import time

import psdm
from psdm.experiments.suites import builtin_arena


def best_of(n: int, fn) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    arena = psdm.Arena.load(builtin_arena("aliasing"))
    print("| demonstrations per route | training pairs | fit, told the goal (s) | fit, graph (s) | graph's share |")
    print("|---|---|---|---|---|")
    with psdm.threads(1):
        for per_route in (4, 12, 24, 48):
            demos = [arena.record(r, noise=True, seed=s) for r in arena.route_names for s in range(per_route)]
            pairs = sum(len(d.motor) for d in demos)

            def fit(destination: str, pairs: int = pairs, demos: list = demos) -> None:  # type: ignore[type-arg]
                memory = psdm.PredictiveSDM(locations=pairs, history=8, beta=0.2, init="samples-current", seed=0)
                psdm.Navigator.fit(memory, demos, destination=destination)

            goal, graph = best_of(3, lambda: fit("goal")), best_of(3, lambda: fit("graph"))
            share = (graph - goal) / graph
            print(f"| {per_route} | {pairs:,} | {goal:.3f} | {graph:.3f} | {100 * share:.0f}% |")


if __name__ == "__main__":
    main()
