"""Designer server: slider change → updated scene, and many tabs at once (loopback only).

1. Latency: one tab edits ``Step length`` the way a browser does (a GUI
   update message over the websocket); timed until the tab receives the new
   ``/traces/zmp`` (first result) and until the status says the plan is
   ready.  p50 and p95 for each planner.  Aim: first traces within 150 ms
   p95 for ``sway`` on Mk.3.
2. Load: ``--sessions`` tabs (default 30) each change a slider ``--rate``
   times a second (default 2) for ``--seconds`` (default 60); p95 latency
   to the next ``/traces/zmp``, errors (aim: none), and the server's
   resident memory before and after (aim: flat).

The server runs in a child process (``app.server.start_server`` on
127.0.0.1, an OS-chosen port), the tabs are websocket clients in this one.

    python -m benchmarks.bench_server [--planners sway,straight] [--samples 20]
                                      [--sessions 30] [--seconds 60] [--rate 2] [--skip-load] [--distinct]
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import threading
import time

from gait_designer.testing.viser_client import FakeTab

SERVER_CODE = """
import sys, time
if {toy!r}:
    from gait_designer.testing import toy_planner as _toy_planner
    class _Patch:
        def setitem(self, d, k, v): d[k] = v
        def setattr(self, o, k, v): setattr(o, k, v)
    _toy_planner.install(_Patch())
from gait_designer.app.server import start_server
d = start_server(robot={robot!r}, planner={planner!r}, port=0, processes=not {toy!r})
print("PORT", d.port, flush=True)
try:
    sys.stdin.read()
finally:
    d.stop()
"""


class ChildServer:
    """The designer in a child process; ``.port``, ``.rss_mb()``, ``.stop()``."""

    def __init__(self, robot: str, planner: str, *, toy: bool = False):
        code = SERVER_CODE.format(toy=toy, robot=robot, planner=planner)
        self.proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.port = 0
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            if line.startswith("PORT"):
                self.port = int(line.split()[1])
                break
        if not self.port:
            self.stop()
            raise RuntimeError("the designer server did not start: " + (self.proc.stderr.read() or "")[-2000:])
        self.stderr: list[str] = []
        threading.Thread(target=self._read_stderr, daemon=True).start()

    def _read_stderr(self) -> None:
        for line in self.proc.stderr:
            self.stderr.append(line)

    def rss_mb(self) -> float:
        """Resident memory [MB] of the server and its planning processes."""
        return sum(_rss_mb(pid) for pid in [self.proc.pid] + _children(self.proc.pid))

    def stop(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=20)
            except Exception:
                self.proc.kill()
                self.proc.wait(timeout=5)


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def _children(pid: int) -> list[int]:
    """Child processes of ``pid`` (started by any of its threads)."""
    out: list[int] = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as f:
                out += [int(x) for x in f.read().split()]
    except OSError:
        pass
    return out


class Probe:
    """Watches one tab for ``/traces/zmp`` updates and the status line."""

    def __init__(self, tab: FakeTab):
        self.tab = tab
        self.trace_times: list[float] = []
        self.ready_times: list[float] = []
        self.failures = 0
        self._cv = threading.Condition()
        tab.watchers.append(self._watch)

    def _watch(self, msg: dict, now: float) -> None:
        kind = msg.get("type", "")
        if msg.get("name") == "/traces/zmp" and (kind == "LineSegmentsMessage" or (
                kind == "SceneNodeUpdateMessage" and "points" in (msg.get("updates") or {}))):
            with self._cv:
                self.trace_times.append(now)
                self._cv.notify_all()
        elif kind == "GuiUpdateMessage":
            content = (msg.get("updates") or {}).get("_markdown")
            if isinstance(content, str):
                if "Plan ready" in content:
                    with self._cv:
                        self.ready_times.append(now)
                        self._cv.notify_all()
                elif "Could not plan" in content:
                    self.failures += 1

    def wait(self, which: str, after: float, timeout: float) -> float | None:
        """The first time in ``which`` ("trace" | "ready") after ``after``, or None."""
        series = self.trace_times if which == "trace" else self.ready_times
        deadline = time.perf_counter() + timeout
        with self._cv:
            while True:
                later = [t for t in series if t > after]
                if later:
                    return later[0]
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    return None
                self._cv.wait(remaining)


def _pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def latency(planner: str, samples: int, *, toy: bool = False) -> tuple[list[float], list[float]]:
    """First-trace and plan-ready latencies [s] of ``samples`` Step-length edits."""
    server = ChildServer("mk3", planner, toy=toy)
    tab = FakeTab(server.port)
    probe = Probe(tab)
    try:
        tab.wait_for_label("Step length", timeout=60)
        probe.wait("ready", 0.0, 120)
        first, ready = [], []
        for k in range(samples + 1):
            value = 0.03 + 0.002 * (k % 10)
            t0 = time.perf_counter()
            tab.set_value("Step length", value)
            t_trace = probe.wait("trace", t0, 60)
            t_ready = probe.wait("ready", t0, 120)
            if k == 0:
                continue                  # warm-up
            if t_trace is not None:
                first.append(t_trace - t0)
            if t_ready is not None:
                ready.append(t_ready - t0)
            time.sleep(0.05)
        return first, ready
    finally:
        tab.close()
        server.stop()


def load(planner: str, sessions: int, seconds: float, rate: float, *, toy: bool = False,
         distinct: bool = False) -> dict:
    """Many tabs editing at ``rate`` Hz for ``seconds``: latencies, errors, memory.  The tabs step through ten
    step lengths (a class moving the same slider), or with ``distinct`` each tab through its own."""
    server = ChildServer("mk3", planner, toy=toy)
    tabs: list[FakeTab] = []
    probes: list[Probe] = []
    try:
        for _ in range(sessions):
            tab = FakeTab(server.port)
            tabs.append(tab)
            probes.append(Probe(tab))
        for probe in probes:
            probe.tab.wait_for_label("Step length", timeout=120)
            probe.wait("ready", 0.0, 180)
        time.sleep(1.0)
        rss_before = server.rss_mb()
        latencies: list[float] = []
        missed = 0
        lock = threading.Lock()
        stop_at = time.perf_counter() + seconds

        def drive(k: int, probe: Probe) -> None:
            nonlocal missed
            period = 1.0 / rate
            next_t = time.perf_counter() + period * (k / max(1, sessions))
            n = 0
            while True:
                now = time.perf_counter()
                if now >= stop_at:
                    return
                if now < next_t:
                    time.sleep(next_t - now)
                t0 = time.perf_counter()
                own = 0.0001 * (k + 1) if distinct else 0.0
                probe.tab.set_value("Step length", 0.03 + 0.002 * ((n + k) % 10) + 0.001 + own)
                n += 1
                next_t += period
                t_trace = probe.wait("trace", t0, max(0.0, next_t - time.perf_counter()) + 5 * period)
                with lock:
                    if t_trace is None:
                        missed += 1
                    else:
                        latencies.append(t_trace - t0)

        threads = [threading.Thread(target=drive, args=(k, p)) for k, p in enumerate(probes)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        time.sleep(3.0)
        rss_after = server.rss_mb()
        for tab in tabs:
            tab.close()
        tabs.clear()
        time.sleep(3.0)
        rss_closed = server.rss_mb()
        errors = sum(p.failures for p in probes) + sum("Traceback" in line for line in server.stderr)
        return {"latencies": latencies, "missed": missed, "errors": errors, "rss_before": rss_before,
                "rss_after": rss_after, "rss_closed": rss_closed, "edits": len(latencies) + missed}
    finally:
        for tab in tabs:
            tab.close()
        server.stop()


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_server")
    parser.add_argument("--planners", default="sway,straight")
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--sessions", type=int, default=30)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--rate", type=float, default=2.0)
    parser.add_argument("--skip-load", action="store_true")
    parser.add_argument("--distinct", action="store_true",
                        help="every tab edits to values of its own (no plan another tab made can answer it)")
    parser.add_argument("--toy", action="store_true", help="use the test stand-in planner (plumbing only)")
    args = parser.parse_args(sys.argv[1:] if argv is None and __name__ == "__main__" else (argv or []))
    from gait_designer.planners import available_planners

    names = ["toy"] if args.toy else [p for p in args.planners.split(",") if p]
    missing = [p for p in names if p != "toy" and p not in available_planners()]
    if missing:
        print(f"skipped (not installed): {', '.join(missing)}")
    names = [p for p in names if p not in missing]
    print(f"machine: {os.cpu_count()} cores; loopback; robot mk3")
    print("slider change → updated scene [ms]")
    print(f"  {'planner':<10} {'first p50':>10} {'first p95':>10} {'ready p50':>10} {'ready p95':>10}  n")
    for name in names:
        first, ready = latency(name, args.samples, toy=args.toy)
        if not first or not ready:
            print(f"  {name:<10} no answer (first {len(first)}, ready {len(ready)} of {args.samples})")
            continue
        print(f"  {name:<10} {1000 * statistics.median(first):10.0f} {1000 * _pct(first, 0.95):10.0f} "
              f"{1000 * statistics.median(ready):10.0f} {1000 * _pct(ready, 0.95):10.0f}  {len(first)}")
    if args.skip_load or not names:
        return
    name = names[0]
    print(f"load: {args.sessions} tabs × {args.rate:g} edits/s × {args.seconds:g} s, planner {name}, "
          f"{'each tab its own values' if args.distinct else 'ten values shared by the tabs'}")
    r = load(name, args.sessions, args.seconds, args.rate, toy=args.toy, distinct=args.distinct)
    lat = r["latencies"]
    print(f"  edits {r['edits']}, answered {len(lat)}, not answered in time {r['missed']}, errors {r['errors']}")
    if lat:
        print(f"  latency to the next /traces/zmp: p50 {1000 * statistics.median(lat):.0f} ms, "
              f"p95 {1000 * _pct(lat, 0.95):.0f} ms, max {1000 * max(lat):.0f} ms")
    print(f"  server memory (with its planning processes): {r['rss_before']:.0f} MB before, "
          f"{r['rss_after']:.0f} MB after, {r['rss_closed']:.0f} MB once the tabs closed")


if __name__ == "__main__":
    main()
