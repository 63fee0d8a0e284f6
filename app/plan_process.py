"""Planning in a child process, so that planners and the web server do not share one interpreter lock.

:class:`PlannerProcess` starts ``python -m gait_designer.app.plan_process`` and talks to it
over two pipes with length-prefixed pickle frames.  Parent → child:
``("job", id, robot_folder, planner, values, stream, delay_first_stream)``,
``("simulate", id, robot_folder, plan, rate_hz, compensation)`` (a physics
check of a plan's exported table, :func:`app.physics_check.check_in_physics`,
answered with a ``result`` carrying the ``PhysicsCheck``; see :mod:`app.sim_jobs`),
``("cancel", id)`` and ``("stream", id, on)`` (intermediate plans wanted or
not: other requests are waiting); child → parent: ``("progress", id, fraction, message,
iteration, zmp_error)``, ``("partial", id, plan)`` (an evaluated
intermediate motion, :mod:`app.streaming`), ``("result", id, plan)``, ``("cancelled", id)``,
``("error", id, exception)``.  The child plans one job at a time; a reader
thread in the child sets the job's cancel flag as soon as a cancel arrives,
and the planner stops at its next :meth:`PlanContext.check`.  The child
exits when its input closes (the parent stopped or died).

Only the robot folder, the planner name and the parameter values cross the
pipe; the child loads the robot itself (cached), so a browser's request
never names a file.
"""
from __future__ import annotations

import os
import pickle
import queue
import select
import struct
import subprocess
import sys
import threading
from collections.abc import Callable
from typing import Any, BinaryIO

from gait_designer import planners
from gait_designer.app.streaming import MotionStream
from gait_designer.planners import GaitPlan, Progress
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.errors import PlanCancelled, PlannerError
from gait_designer.robots import Robot, load_robot, preload_kernels

_HEADER = struct.Struct("<Q")


class PlanProcessError(PlannerError):
    """The planning process stopped or answered with something unreadable."""


def write_frame(stream: BinaryIO, obj: Any) -> None:
    """One length-prefixed pickle frame."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def _read_exact(stream: BinaryIO, size: int) -> bytes:
    chunks, got = [], 0
    while got < size:
        chunk = stream.read(size - got)
        if not chunk:
            raise EOFError
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def read_frame(stream: BinaryIO) -> Any:
    """The next frame, or raise EOFError when the pipe closed."""
    (size,) = _HEADER.unpack(_read_exact(stream, _HEADER.size))
    return pickle.loads(_read_exact(stream, size))


class PlannerProcess:
    """One child process that plans; :meth:`plan` has the signature of :func:`planners.plan` plus streaming."""

    def __init__(self, *, stream_interval: float = 0.3):
        self.stream_interval = float(stream_interval)
        self._next_id = 0
        self._lock = threading.Lock()
        self.proc: subprocess.Popen | None = None
        self._closed = False
        self._start()

    def _start(self) -> None:
        read_fd, write_fd = os.pipe()                  # child → parent frames (stdout stays free for prints)
        env = dict(os.environ)
        env.setdefault("OPENBLAS_NUM_THREADS", "1")    # one planning thread per process: no oversubscribed cores
        env.setdefault("OMP_NUM_THREADS", "1")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "gait_designer.app.plan_process", str(write_fd), str(self.stream_interval)],
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, pass_fds=(write_fd,), env=env)
        os.close(write_fd)
        self._out = os.fdopen(read_fd, "rb", buffering=0)    # unbuffered: select() sees every waiting frame

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def plan(self, robot: Robot, planner: Planner | str, values: dict[str, Any], *, cancel: Any = None,
             on_progress: Callable[[Progress], None] | None = None,
             on_partial: Callable[[GaitPlan], None] | None = None, delay_first_stream: bool = False,
             busy: Callable[[], bool] | None = None) -> GaitPlan:
        """Plan in the child; progress and evaluated intermediate plans are relayed to the callbacks.

        ``cancel`` (an Event-like ``is_set()``) is polled every 20 ms and
        forwarded; ``busy()`` true tells the child to skip streaming
        intermediate plans (other requests are waiting).
        """
        name = planner if isinstance(planner, str) else planner.name
        stream = on_partial is not None
        with self._lock:
            job = self._submit(("job", str(robot.folder), name, dict(values), stream, bool(delay_first_stream)))
            return self._await(job, cancel=cancel, on_progress=on_progress, on_partial=on_partial,
                               busy=busy if stream else None)

    def simulate(self, robot: Robot, plan: GaitPlan, *, rate_hz: float = 50.0, compensation: bool = True) -> Any:
        """The ``PhysicsCheck`` of ``plan``'s table at ``rate_hz`` (:func:`app.physics_check.check_in_physics`)."""
        with self._lock:
            job = self._submit(("simulate", str(robot.folder), plan, float(rate_hz), bool(compensation)))
            return self._await(job)

    def _submit(self, message: tuple) -> int:
        """Send a job (``message`` without its id) to the child, (re)started if need be; returns the job's id."""
        if self._closed:
            raise PlanProcessError("the planning process was closed")
        if not self.alive():
            self._start()
        self._next_id += 1
        job = self._next_id
        try:
            write_frame(self.proc.stdin, (message[0], job) + tuple(message[1:]))
        except (BrokenPipeError, OSError):
            self._restart()
            raise PlanProcessError("the planning process stopped; try again") from None
        return job

    def _await(self, job: int, *, cancel: Any = None, on_progress: Callable[[Progress], None] | None = None,
               on_partial: Callable[[GaitPlan], None] | None = None, busy: Callable[[], bool] | None = None) -> Any:
        """Relay the child's frames of ``job`` until its result (returned), cancellation or error (raised)."""
        cancel_sent = False
        streaming = True
        fd = self._out.fileno()
        while True:
            ready, _, _ = select.select([fd], [], [], 0.02)
            if cancel is not None and not cancel_sent and cancel.is_set():
                self._send(("cancel", job))
                cancel_sent = True
            if busy is not None and busy() == streaming:
                streaming = not streaming
                self._send(("stream", job, streaming))
            if not ready:
                if not self.alive():
                    self._restart()
                    raise PlanProcessError("the planning process stopped unexpectedly; try again")
                continue
            try:
                frame = read_frame(self._out)
            except (EOFError, pickle.UnpicklingError, OSError):
                self._restart()
                raise PlanProcessError("the planning process stopped unexpectedly; try again") from None
            kind, fid = frame[0], frame[1]
            if fid != job:
                continue
            if kind == "progress":
                if on_progress is not None:
                    on_progress(Progress(*frame[2:6]))
            elif kind == "partial":
                if on_partial is not None:
                    on_partial(frame[2])
            elif kind == "result":
                return frame[2]
            elif kind == "cancelled":
                raise PlanCancelled()
            elif kind == "error":
                raise frame[2]

    def _send(self, message: tuple) -> None:
        try:
            write_frame(self.proc.stdin, message)
        except (BrokenPipeError, OSError):
            pass

    def _restart(self) -> None:
        self.stop()
        if not self._closed:
            self._start()

    def close(self) -> None:
        """Stop the child for good: a later job raises :class:`PlanProcessError` instead of starting another."""
        self._closed = True
        self.stop()

    def stop(self, timeout: float = 3.0) -> None:
        """Close the child's input (it exits) and wait; kill it if it does not."""
        proc = self.proc
        if proc is None:
            return
        try:
            proc.stdin.close()
        except OSError:
            pass
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=timeout)
        try:
            self._out.close()
        except OSError:
            pass
        self.proc = None


# -- the child ------------------------------------------------------------------

class _Child:
    """The child's side: a reader thread takes jobs, cancels and streaming switches; the main thread plans."""

    def __init__(self, out_fd: int, stream_interval: float):
        self.out = os.fdopen(out_fd, "wb")
        self.stream_interval = stream_interval
        self.jobs: queue.Queue = queue.Queue()
        self.cancelled: set[int] = set()
        self.streaming: dict[int, bool] = {}
        self._write_lock = threading.Lock()

    def send(self, obj: Any) -> None:
        with self._write_lock:
            write_frame(self.out, obj)

    def read(self, stdin: BinaryIO) -> None:
        try:
            while True:
                frame = read_frame(stdin)
                if frame[0] in ("job", "simulate"):
                    self.jobs.put(frame)
                elif frame[0] == "cancel":
                    self.cancelled.add(frame[1])
                elif frame[0] == "stream":
                    self.streaming[frame[1]] = bool(frame[2])
        except (EOFError, OSError):
            self.jobs.put(None)

    def run(self, stdin: BinaryIO) -> None:
        """Plan the jobs one at a time until the input closes (the compiled kernels load meanwhile: this process
        plans many times)."""
        preload_kernels(background=True)
        threading.Thread(target=self.read, args=(stdin,), daemon=True).start()
        while True:
            frame = self.jobs.get()
            if frame is None:
                return
            kind, job = frame[0], frame[1]
            self.streaming[job] = True
            try:
                result = simulate(*frame[2:]) if kind == "simulate" else self.plan(job, *frame[2:])
                self.send(("result", job, result))
            except PlanCancelled:
                self.send(("cancelled", job))
            except BaseException as exc:  # every failure goes back to the parent, which shows it
                self.send(("error", job, _picklable(exc)))
            finally:
                self.cancelled.discard(job)
                self.streaming.pop(job, None)

    def plan(self, job: int, folder: str, planner: str, values: dict[str, Any], stream: bool,
             delay_first: bool) -> GaitPlan:
        robot = load_robot(folder)
        spec = planners.get_planner(planner)
        motions = MotionStream(robot, spec, values, lambda plan: self.send(("partial", job, plan)),
                               interval=self.stream_interval, delay_first=delay_first,
                               enabled=lambda: self.streaming.get(job, True)) if stream else None

        def relay(p: Progress) -> None:
            self.send(("progress", job, p.fraction, p.message, p.iteration, p.zmp_error))
            if motions is not None:
                motions.offer(p.motion)

        return planners.plan(robot, spec, values, on_progress=relay, cancel=_CancelFlag(self.cancelled, job))


def simulate(folder: str, plan: GaitPlan, rate_hz: float, compensation: bool) -> Any:
    """A physics check in the child (MuJoCo is imported with the first one)."""
    from gait_designer.app.physics_check import check_in_physics

    return check_in_physics(load_robot(folder), plan, rate_hz=rate_hz, compensation=compensation)


class _CancelFlag:
    """``is_set()`` once the parent cancelled ``job``."""

    def __init__(self, cancelled: set[int], job: int):
        self.cancelled, self.job = cancelled, job

    def is_set(self) -> bool:
        return self.job in self.cancelled


def _picklable(exc: BaseException) -> BaseException:
    """``exc`` if it survives the pipe, else a :class:`PlanProcessError` with its message."""
    try:
        pickle.dumps(exc)
        return exc
    except Exception:
        return PlanProcessError(f"{type(exc).__name__}: {exc}")


if __name__ == "__main__":
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C stops the server, which then closes our input
    sys.stdout = sys.stderr                        # prints go to the server's error stream
    _Child(int(sys.argv[1]), float(sys.argv[2])).run(sys.stdin.buffer)
