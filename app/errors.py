"""Exceptions raised by the app package (export, replay, the designer), and how a failure is put in words.

:class:`AppError` is a request that cannot be carried out as asked (bad
input: the command line exits 2).  :class:`ExportViolationError` is a request
that was understood but whose result is unsafe to use (exit 3): it carries
the violations so that they can be listed.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any


class AppError(ValueError):
    """A request of the app that cannot be carried out as asked; the message says how to mend it."""


class ExportError(AppError):
    """An export request is malformed (unknown format, bad rate, a plan that does not fit the robot)."""


class ReplayError(AppError):
    """A replay cannot be written (a plan that does not fit the robot, a bad frame rate)."""


class ExploreError(AppError):
    """A sweep or a tuning request is malformed (an unknown key, an empty or inverted range, too many points)."""


class ClusterError(ExploreError):
    """The distributed cluster named by ``--cluster`` cannot be reached or used."""


class ExportViolationError(Exception):
    """The joint table breaks a servo's angle, range or speed limit.

    ``violations`` lists every offending frame (``app.export.Violation``);
    nothing was written.  Not a ``ValueError`` on purpose: it is not bad input.
    """

    def __init__(self, violations: Sequence[Any]):
        self.violations = list(violations)
        joints = sorted({v.joint for v in self.violations})
        super().__init__(
            f"the joint table breaks servo limits: {len(self.violations)} violation(s) in "
            f"{', '.join(joints) or 'no joint'}; slow the walk or shorten the steps, fix the servo map, "
            f"or export with allow_violations")


def describe_error(exc: BaseException) -> str:
    """A one-line message for a failure, without a traceback: the message of bad input, else the type too."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    if isinstance(exc, ValueError) and text:      # the planners', robots' and app's errors are ValueErrors
        return text
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
