"""The error a sweep raises for a problem of its own (not of the study file, not of a case)."""

from __future__ import annotations


class SweepError(RuntimeError):
    """A sweep cannot start or finish: a missing FMU, a folder of another study, missing
    cases at the end. The message says what to do."""
