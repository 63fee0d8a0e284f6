"""Run the benchmarks: ``python -m benchmarks [name-filter]``.

Every module ``benchmarks/bench_*.py`` whose name contains the filter (all
when none is given) is imported and its ``main()`` called with default
settings, in name order.  Run one module directly to pass it options, e.g.
``python -m benchmarks.bench_kinematics --repeat 30``.
"""
from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    pattern = args[0] if args else ""
    names = sorted(p.stem for p in Path(__file__).resolve().parent.glob("bench_*.py"))
    chosen = [n for n in names if pattern in n]
    if not chosen:
        print(f"no benchmark matches '{pattern}'; there are: {', '.join(names) or 'none'}", file=sys.stderr)
        return 2
    for name in chosen:
        print(f"== {name}")
        module = importlib.import_module(f"benchmarks.{name}")
        # the filter is ours, not the benchmark's: give a main() that reads arguments an empty list
        if inspect.signature(module.main).parameters:
            module.main([])
        else:
            module.main()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
